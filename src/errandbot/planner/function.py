"""A planner backend that is a function of the request: for tests and for embedding errandbot.

``FunctionPlanner(fn)`` plans ``fn(request)``: a test states what the model would answer,
and the checked planner, the compiler and the runtime run for real around it (compare
pydantic-ai's ``FunctionModel``). Decision: a plain callable, not a scripted list of answers, so
a double can look at the request (its variables, the checker's feedback on a retry). Rejected
alternative: patching the local model's methods, which tests a copy of the code, not the code.
"""

from __future__ import annotations

from collections.abc import Callable

from errandbot.planner.base import PlanRequest


class FunctionPlanner:
    """Plans ``fn(request)``; ``calls`` keeps every request it was given, in order."""

    name = "function"

    def __init__(self, fn: Callable[[PlanRequest], list[str]]) -> None:
        self.fn = fn
        self.calls: list[PlanRequest] = []

    def start(self) -> None:
        """Nothing to load."""

    def plan_steps(self, request: PlanRequest) -> list[str]:
        """The steps ``fn`` gives for ``request``."""
        self.calls.append(request)
        return list(self.fn(request))
