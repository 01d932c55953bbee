"""The channel interface: confirm a plan, choose an option, see progress.

A channel returns the person's words, not an option object: matching a typed answer against the
options is the runtime's job, so that every channel (terminal, scripted, web) is checked the same
way. A channel that cannot reach a person raises ``WaitingForAnswer`` instead of guessing.
``confirm`` is also given what the plan does not do of the instruction (``not_done``), which
the channel shows beside the plan, so that the person approves knowing it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, Protocol

if TYPE_CHECKING:
    from errandbot.options import Option  # Pillow and the reader: only where options are made
    from errandbot.planner.base import NotDone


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

    def confirm(self, instruction: str, steps: list[str], eus: str,
                not_done: Sequence[NotDone] = ()) -> Decision:
        """Show the plan, its script and what it does not do; return the person's decision."""

    def choose(self, question: Question) -> str:
        """Show the options; return the person's answer (an option's name, or words)."""

    def notify(self, event: Event) -> None:
        """Show progress."""


def not_done_line(item: NotDone | dict[str, Any]) -> str:
    """How a part the plan does not do is shown: ``Not done: 'wash it' — no skill washes
    things`` (one line, whatever the person typed)."""
    text = item.get("text", "") if isinstance(item, dict) else item.text
    reason = item.get("reason", "") if isinstance(item, dict) else item.reason
    line = f"Not done: '{' '.join(str(text).split())}'"
    reason = " ".join(str(reason).split())
    return f"{line} — {reason}" if reason else line
