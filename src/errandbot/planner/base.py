"""What a planner backend is asked and what it must answer.

A backend receives a ``PlanRequest`` that already carries everything the plan may mention (the
action verbs, the place names, the instruction's own variables, retrieved examples, and the reasons
a previous attempt failed) and returns plain step sentences. Decision: the request is a plain data
object built by the caller, so every backend (local model, OpenAI-compatible server) sees the same
facts and can be tested alone. Rejected alternative: backends that read the skill library and the
place map themselves, which would tie each backend to those modules and hide what the model saw.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol


@dataclass(frozen=True)
class ActionSpec:
    """One action a step may start with: the verb, the kind of argument it takes, a description.

    ``argument`` is ``"place"``, ``"object"``, ``"item"``, ``"person"``, ``"text"`` or ``None``
    (the verb stands alone, as in "Pass").
    """

    verb: str
    argument: str | None
    description: str


@dataclass
class PlanRequest:
    """Everything a backend needs to plan one instruction (and, optionally, to repair a plan)."""

    instruction: str
    variables: list[str]
    actions: list[ActionSpec]
    places: list[str]
    examples: list[tuple[str, list[str]]] = field(default_factory=list)
    feedback: list[str] = field(default_factory=list)
    correction: str | None = None
    previous: list[str] | None = None
    example_source: Callable[[], list[tuple[str, list[str]]]] | None = None
    shops: list[str] = field(default_factory=list)
    """Names (of ``places``) of places that sell things: "get X" there is a purchase."""
    stock: dict[str, str] = field(default_factory=dict)
    """What the world's closed stores hold (a fridge's drinks): "name|description" of an item
    (lower case) to the name of its place, for an errand that names the thing but not where."""
    sold: dict[str, str] = field(default_factory=dict)
    """What the world's shops sell: "name|description" (lower case) to the shop's name, for a
    purchase that names the thing but not the shop."""
    user_place: str | None = None
    """Where the person who asked said they are ("I'm on the sofa"), as said; None: at their
    usual place (``@user@``)."""
    people: dict[str, str] = field(default_factory=dict)
    """Where the people the instruction names usually are: a person's name (lower case, no
    title) to the name of their place, which is also among ``places``."""
    absent: list[str] = field(default_factory=list)
    """People (lower case) not to be handed the thing ("not to Inoue herself"): a thing
    brought to their desk is left there."""
    positions: dict[str, list[tuple[str, float, float]]] = field(default_factory=dict)
    """Where each place in ``places`` and each store is (floor, x, y in metres), by name or
    alias (as ``norm`` gives it; a name several places share has each): a store far from
    where the robot was sent is not there."""
    stores: list[str] = field(default_factory=list)
    """Every name and alias of the world's stores (places with a container: the fridge, "the
    refrigerator"), as ``norm`` gives it: what is put in one is put inside it."""
    nearby_m: float = 6.0
    """How close a store is to a place to be at it (the fridge is in the kitchen)."""

    def retrieved(self) -> list[tuple[str, list[str]]]:
        """The retrieved examples, fetched from ``example_source`` on first use: a plan the
        parser reads alone never embeds the instruction or opens the task library."""
        if self.example_source is not None:
            self.examples = [*self.examples, *self.example_source()]
            self.example_source = None
        return self.examples


@dataclass(frozen=True)
class NotDone:
    """A part of the instruction the plan does not do, in the person's words, and why."""

    text: str
    reason: str

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (``plan --json``'s and the run report's ``not_done`` entries)."""
        return {"text": self.text, "reason": self.reason}


class PlanBackend(Protocol):
    """A planner backend: started once, then asked for the steps of many requests."""

    name: str

    def start(self) -> None:
        """Load models or open connections; never done in the constructor."""

    def plan_steps(self, request: PlanRequest) -> list[str]:
        """The plan's steps as plain sentences, without numbering."""
