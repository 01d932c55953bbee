"""Errors by audience, each with the exit code the command line uses.

A user's mistake (bad instruction, unknown place, malformed file) is an ``InputError`` with one
line naming what is wrong and where. The model's mistakes are retried inside the planner and only
surface as ``PlanError`` once the retries are spent. A question for the person is not an error:
the runtime asks it through a channel, or stops with ``WaitingForAnswer`` when nobody can answer.
"""

from __future__ import annotations


class ErrandError(Exception):
    """Base of every error errandbot reports to a person; ``exit_code`` is what the CLI returns."""

    exit_code = 1


class InputError(ErrandError):
    """The user's input (instruction, option, file) is wrong; nothing was changed."""

    exit_code = 2


class CompileError(InputError):
    """A plan step that does not map to a registered skill with resolved arguments."""

    def __init__(self, step: str, reason: str, index: int | None = None) -> None:
        where = f"step {index + 1} " if index is not None else "step "
        super().__init__(f"{where}{step!r}: {reason}")
        self.step = step
        self.reason = reason
        self.index = index


class ChoiceError(ErrandError):
    """A choice given for a variable is not among the options shown."""

    exit_code = 3


class PlanError(ErrandError):
    """The planner could not produce a plan that passes the checks."""

    exit_code = 5


class RobotError(ErrandError):
    """The robot backend failed an action; the message says which and why."""

    exit_code = 6


class WaitingForAnswer(ErrandError):
    """A question is pending and no channel can ask the person now; the run is kept waiting."""

    exit_code = 4
