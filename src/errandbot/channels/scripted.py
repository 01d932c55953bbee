"""Answers given up front (``--yes``, ``--choose VAR=TEXT``, the demo's scripted person).

When an answer is missing the channel raises ``WaitingForAnswer``: a scripted person never
invents a choice. Rejected alternative: picking the first option, which would make an unanswered
question indistinguishable from an answered one. A choice given up front is a choice among what
is read; when a look finds nothing usable, the question (look again, type a value, cancel) is
answered only from ``nothing_found``, else the run waits for the person.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from errandbot.channels.base import Decision, Event, Question
from errandbot.errors import WaitingForAnswer

if TYPE_CHECKING:
    from errandbot.planner.base import NotDone


class ScriptedChannel:
    """A channel whose person answers from a dict given up front."""

    source = "up-front"
    """How answers from this channel are labelled in a run's answers log."""

    def __init__(
        self,
        approve: bool = True,
        choices: dict[str, str] | None = None,
        on_event: Callable[[Event], None] | None = None,
        nothing_found: dict[str, str] | None = None,
    ) -> None:
        self.approve = approve
        self.choices = dict(choices or {})
        self.nothing_found = dict(nothing_found or {})
        self.on_event = on_event
        self.asked: list[Question] = []

    def confirm(self, instruction: str, steps: list[str], eus: str,
                not_done: Sequence[NotDone] = ()) -> Decision:
        """Approve if told to up front, otherwise wait for the person. (Whether a plan that
        leaves part of the errand undone may be approved up front is ``errand()``'s rule:
        ``--yes`` alone refuses it, ``--allow-partial`` lets it run.)"""
        if self.approve:
            return Decision("approve")
        raise WaitingForAnswer("the plan needs approval (use --yes)")

    def choose(self, question: Question) -> str:
        """The scripted answer for the question's variable, or wait."""
        self.asked.append(question)
        if question.typed:
            if question.variable in self.nothing_found:
                return self.nothing_found[question.variable]
            raise WaitingForAnswer(
                f"nothing usable was found for @{question.variable}@: answer 'look again', "
                f"'cancel' or a value to use")
        if question.variable in self.choices:
            return self.choices[question.variable]
        raise WaitingForAnswer(f"a choice for @{question.variable}@ is needed")

    def notify(self, event: Event) -> None:
        """Forward progress to the callback, if any."""
        if self.on_event is not None:
            self.on_event(event)
