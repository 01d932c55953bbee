"""The robot interface every backend implements (simulated world, ROS 1 later).

Actions return an ``ActionResult`` rather than raising, because a failed pick is an outcome the
runtime reports and may ask the person about, not a crash. Each action takes an optional
``key`` (idempotency key: run id and step index) so that a backend can refuse to do a finished
action twice after a resume. ``connect()`` is the only place a backend may open connections.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

from PIL import Image


@dataclass
class ActionResult:
    """The outcome of one robot action: ``ok``, a human-readable ``detail`` dict, an ``error``."""

    ok: bool
    detail: dict[str, Any] = field(default_factory=dict)
    error: str | None = None


class Robot(Protocol):
    """What the runtime may ask of a robot. Every method is one physical action or one look."""

    def connect(self) -> None:
        """Open connections / load the world; never done in the constructor."""

    def location(self) -> str:
        """The map symbol where the robot is now."""

    def navigate(self, symbol: str, key: str | None = None) -> ActionResult:
        """Go to a place; ``detail["route"]`` lists the legs, elevator rides included."""

    def capture(self, view: str | None = None) -> Image.Image:
        """An image of what is in front of the robot (``view`` names a thing there, or None)."""

    def open(self, target: str | None = None, key: str | None = None) -> ActionResult:
        """Open a container or door here (``None``: the one at the current place)."""

    def close(self, target: str | None = None, key: str | None = None) -> ActionResult:
        """Close a container or door here."""

    def pick(self, item: str, key: str | None = None) -> ActionResult:
        """Pick ``item`` from what is here; fails with a reason if it is not here."""

    def place(self, target: str | None = None, item: str | None = None,
              key: str | None = None) -> ActionResult:
        """Put what the robot holds (``item``, if named) down here, on ``target`` if given."""

    def hand_over(self, person: str | None = None, key: str | None = None,
                  pose: dict[str, Any] | None = None) -> ActionResult:
        """Hand what the robot holds to the person in front of it; with ``pose`` (where the
        person placed it in the spatial view: ``frame`` the place here, ``x``/``y`` metres from
        the surface's centre, ``z`` its height, ``yaw`` degrees), set it down there instead."""

    def buy(self, item: str, key: str | None = None) -> ActionResult:
        """Buy ``item`` from the shop here (the robot asks the staff, pays, and holds it)."""

    def say(self, text: str, person: str | None = None, key: str | None = None) -> ActionResult:
        """Say ``text`` aloud (to ``person`` if given)."""

    def find(self, thing: str, key: str | None = None) -> ActionResult:
        """Look for an object or a person here; ``detail["found"]`` says whether it was seen."""
