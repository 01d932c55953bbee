"""The terminal channel: the person confirms the plan and chooses options at a prompt.

Answers given up front (``--choose``) are used first so that a person can script some choices and
be asked the rest. Rejected alternative: a full-screen TUI, which would not survive being run
over ssh on a robot's computer or piped into a log.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from rich.console import Console
from rich.prompt import Prompt

from errandbot.channels.base import Decision, Event, Question, not_done_line
from errandbot.transcript import Transcript

if TYPE_CHECKING:
    from errandbot.planner.base import NotDone


class TerminalChannel:
    """Asks on the terminal; shows progress through a transcript."""

    source = "terminal"
    """How answers from this channel are labelled in a run's answers log."""

    def __init__(self, transcript: Transcript, choices: dict[str, str] | None = None,
                 approve: bool = False, console: Console | None = None) -> None:
        self.transcript = transcript
        self.choices = dict(choices or {})
        self.approve = approve
        self.console = console or transcript.console

    def confirm(self, instruction: str, steps: list[str], eus: str,
                not_done: Sequence[NotDone] = ()) -> Decision:
        """Show what the plan does not do, then ask to approve, reject or correct the plan."""
        for item in not_done:
            # The person's words, printed as text (no rich markup in them is interpreted).
            self.console.print(not_done_line(item), style="yellow", markup=False,
                               highlight=False)
        if self.approve:
            return Decision("approve")
        answer = Prompt.ask(
            "Run this plan? [bold]y[/]es / [bold]n[/]o / or type a correction",
            console=self.console, default="y",
        ).strip()
        if answer.lower() in {"y", "yes", "ok", ""}:
            return Decision("approve")
        if answer.lower() in {"n", "no", "reject"}:
            return Decision("reject")
        return Decision("correct", answer)

    def choose(self, question: Question) -> str:
        """Show the numbered options and read a number or a name (or, when the look found
        nothing usable, a control or a typed value; an up-front choice does not answer that)."""
        if question.variable in self.choices and not question.typed:
            return self.choices[question.variable]
        if question.typed:
            self.console.print(question.prompt, markup=False)
        for i, option in enumerate(question.options, 1):
            price = f"  {option.price}" if option.price else ""
            desc = f"  ({option.description})" if option.description else ""
            usual = "  [green]← the usual[/]" if option.usual else ""
            self.console.print(f"  [bold]{i}[/]. {option.item}{price}{desc}{usual}")
        ask = (f"Which {question.variable}? (number or name)" if not question.typed
               else f"{question.variable}: a number above, or type the value")
        answer = Prompt.ask(ask, console=self.console).strip()
        if answer.isdigit() and 1 <= int(answer) <= len(question.options):
            return question.options[int(answer) - 1].item
        return answer

    def clarify(self, phrase: str, candidates: list[str]) -> str | None:
        """Ask which of several places ``phrase`` means; the chosen name, or None (cancel)."""
        self.console.print(f"{phrase!r} could mean several places:", markup=False)
        for i, name in enumerate(candidates, 1):
            self.console.print(f"  {i}. {name}", markup=False, highlight=False)
        try:
            answer = Prompt.ask("Which one? (number, or n to cancel)",
                                console=self.console).strip()
        except EOFError:
            return None
        if answer.isdigit() and 1 <= int(answer) <= len(candidates):
            return candidates[int(answer) - 1]
        return next((c for c in candidates if c.lower() == answer.lower()), None)

    def notify(self, event: Event) -> None:
        """Print progress."""
        self.transcript.event(event)
