"""The robot interface every backend implements (the simulated world, ROS 1).

``Robot`` declares every method a skill can name (``robot:`` in ``data/skills.yaml``), plus
what the runtime and the run store need: ``location``, ``capture``, ``state`` (saved with the
run after every action), ``from_state`` (the robot as a run left it) and ``cancel``. ``ACTIONS``
maps a skill's ``robot`` name to that method, so the runtime calls a skill through a typed
table rather than looking a name up on the object (``tests/test_robot_common.py`` checks that
every skill's method is in it).

Actions return an ``ActionResult`` rather than raising, because a failed pick is an outcome the
runtime reports and may ask the person about, not a crash. Each action takes an optional
``key`` (idempotency key: run id and step index) so that a backend can refuse to do a finished
action twice after a resume (``robot.common.ActionLog``). ``connect()`` is the only place a
backend may open connections.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from PIL import Image

    from errandbot.places import PlaceMap, Pose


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
                  pose: Pose | None = None) -> ActionResult:
        """Hand what the robot holds to the person in front of it; with ``pose`` (where the
        person placed it in the spatial view: ``frame`` the place here, ``x``/``y`` metres from
        the surface's centre, ``z`` its height, ``yaw`` degrees), set it down there instead."""

    def buy(self, item: str, key: str | None = None) -> ActionResult:
        """Buy ``item`` from the shop here (the robot asks the staff, pays, and holds it)."""

    def say(self, text: str, person: str | None = None, key: str | None = None) -> ActionResult:
        """Say ``text`` aloud (to ``person`` if given)."""

    def find(self, thing: str, key: str | None = None) -> ActionResult:
        """Look for an object or a person here; ``detail["found"]`` says whether it was seen."""

    def find_person(self, person: str, key: str | None = None) -> ActionResult:
        """Look for ``person`` here; ``detail["found"]`` says whether they were seen."""

    def greet(self, person: str | None = None, key: str | None = None) -> ActionResult:
        """Greet ``person`` (or everyone here)."""

    def answer(self, question: str | None = None, key: str | None = None) -> ActionResult:
        """Listen for a question (``question``, if known) and answer it."""

    def observe(self, thing: str, key: str | None = None) -> ActionResult:
        """Look at ``thing`` here and report what is there: ``detail["seen"]`` (the names
        seen) or ``detail["description"]`` (a sentence), which a later report says aloud."""

    def count(self, thing: str, key: str | None = None) -> ActionResult:
        """Count the things here that match ``thing``: ``detail["count"]``, an int."""

    def follow(self, person: str | None = None, place: str | None = None,
               key: str | None = None) -> ActionResult:
        """Follow ``person``; with ``place``, the robot ends up there."""

    def guide(self, person: str | None, place: str, key: str | None = None) -> ActionResult:
        """Lead ``person`` to ``place``; the robot ends up there."""

    def bring(self, thing: str, place: str | None = None, key: str | None = None) -> ActionResult:
        """Fetch ``thing`` (from ``place``, if given) and hold it."""

    def state(self) -> dict[str, Any]:
        """What a resumed run needs to go on with this robot (JSON-ready; its ``log`` is the
        action log)."""

    @classmethod
    def from_state(cls, world: PlaceMap, state: dict[str, Any]) -> Robot:
        """The robot as ``state()`` left it; call ``connect()`` before acting."""

    def cancel(self) -> int:
        """Stop what the robot is doing now (the step fails as cancelled); returns how many
        actions were stopped."""


Action = Callable[..., ActionResult]
"""A robot method a skill calls: the skill's parameters in order, then ``key=`` (and, for a
hand-over, ``pose=``)."""

ACTIONS: dict[str, Callable[[Robot], Action]] = {
    "navigate": lambda r: r.navigate,
    "open": lambda r: r.open,
    "close": lambda r: r.close,
    "pick": lambda r: r.pick,
    "place": lambda r: r.place,
    "hand_over": lambda r: r.hand_over,
    "buy": lambda r: r.buy,
    "say": lambda r: r.say,
    "find": lambda r: r.find,
    "find_person": lambda r: r.find_person,
    "greet": lambda r: r.greet,
    "answer": lambda r: r.answer,
    "observe": lambda r: r.observe,
    "count": lambda r: r.count,
    "follow": lambda r: r.follow,
    "guide": lambda r: r.guide,
    "bring": lambda r: r.bring,
}
"""Every robot method a skill may name (``robot:`` in a skills file), by that name."""
