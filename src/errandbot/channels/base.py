"""The channel interface: confirm a plan, choose an option, see progress.

A channel returns the person's words, not an option object: matching a typed answer against the
options is the runtime's job, so that every channel (terminal, scripted, web) is checked the same
way. A channel that cannot reach a person raises ``WaitingForAnswer`` instead of guessing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

from errandbot.options import Option


@dataclass
class Decision:
    """The person's answer to a plan: approve, reject, or correct it in words."""

    action: Literal["approve", "reject", "correct"]
    text: str | None = None


@dataclass
class Question:
    """A choice the person must make for one variable.

    ``typed``: the look found nothing usable; the options are controls ("look again",
    "cancel") and the person may instead type the value (checked by ``options.typed_value``).
    """

    variable: str
    prompt: str
    options: list[Option]
    image_path: str | None = None
    typed: bool = False

    def to_dict(self) -> dict[str, Any]:
        """JSON form (used in ``run --json`` when a run waits)."""
        return {
            "variable": self.variable,
            "prompt": self.prompt,
            "options": [o.to_dict() for o in self.options],
            "image": self.image_path,
            "typed": self.typed,
        }


@dataclass
class Event:
    """Something a person following the run can see: a kind and its data."""

    kind: str
    data: dict[str, Any] = field(default_factory=dict)


class Channel(Protocol):
    """How errandbot reaches the person."""

    def confirm(self, instruction: str, steps: list[str], eus: str) -> Decision:
        """Show the plan and its script; return the person's decision."""

    def choose(self, question: Question) -> str:
        """Show the options; return the person's answer (an option's name, or words)."""

    def notify(self, event: Event) -> None:
        """Show progress."""
