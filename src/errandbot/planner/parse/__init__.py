"""A deterministic parser for errands whose plan the wording decides, before any model runs.

Most errands are imperative clauses a grammar reads exactly: a verb ("bring", "take", "find",
"guide", "tell me how many"), a thing or a person, and places after prepositions that the world
knows ("from the shelf", "to Tanaka in the lobby"). ``parse_plan`` cuts the errand into clauses,
reads each clause's verb from a fixed lexicon, finds the known places in it (only places the
world names, so "the moon" is never invented as a place; a motion verb's own object is kept as
said and the checker refuses it if the world does not know it), and writes the steps with the
skills the request offers, tracking where the robot is, what it holds and whom it has found.
When any clause is not understood it returns None and the model plans the whole errand, so a
plan is never half rules and half guesses. ``RulesFirst`` wraps a model backend that way.

The package follows the reading: ``reading`` (before any backend: what is taken back,
corrected, conditional or beyond the skills), ``clauses`` (the verb lexicon and the cut into
clauses), ``writer`` (places in a clause, and the plan so far) and ``handlers`` (one handler per
concept, in the ``HANDLERS`` table). English words shared with the compiler, recall and the
simulator are in ``errandbot.lexicon``.

Decision: rules decide only what the words settle (who, what, where, in which order), and the
step sentences use the request's own action verbs, so the compiler and the checker judge them
exactly like a model's plan. Rejected alternatives: a statistical parser or a larger model,
which would need data or memory the default configuration does not have, and letting rules fill
in part of a plan for the model to finish, which makes failures hard to explain to a person.
"""

from __future__ import annotations

import re

from errandbot.errors import PlanError
from errandbot.planner.base import PlanBackend, PlanRequest
from errandbot.planner.parse.clauses import split
from errandbot.planner.parse.handlers import clause_steps
from errandbot.planner.parse.writer import Unparsed, Writer


def parse_plan(request: PlanRequest) -> list[str] | None:
    """The plan's steps when every clause of the errand is read by the rules, else None.

    Corrections and repairs are left to the backend behind (None): the rules would only write
    the same plan again.
    """
    if request.correction is not None or request.feedback:
        return None
    w = Writer(request)
    try:
        clauses = split(request.instruction)
        for i, clause in enumerate(clauses):
            w.state.next = clauses[i + 1] if i + 1 < len(clauses) else ""
            clause_steps(w, clause)
        w.flush()
    except Unparsed:
        return None
    steps = _without_idle_finds(w.state.steps)
    used = {v for s in steps for v in re.findall(r"@([A-Za-z0-9_-]+)@", s)}
    if not steps or not set(request.variables) <= used:
        return None
    return steps


_WITH_A_PERSON = re.compile(r"^(?:pass|give|hand|say|tell|greet|follow|guide|answer|ask|"
                            r"introduce|escort|lead|accompany)\b", re.IGNORECASE)


def _without_idle_finds(steps: list[str]) -> list[str]:
    """``steps`` without a visit to a person that nothing is done with before the plan comes
    back to them ("find Inoue and hand her a tea from the fridge": the tea first, then
    Inoue once), so the robot does not look for someone only to leave."""
    out = list(steps)
    i = 1
    while i < len(out):
        if out[i].lower().startswith("find the ") and out[i - 1].lower().startswith("go "):
            later = [j for j in range(i + 2, len(out))
                     if out[j] == out[i] and out[j - 1] == out[i - 1]]
            if later and not any(_WITH_A_PERSON.match(s) for s in out[i + 1: later[0] - 1]):
                del out[i - 1: i + 1]
                continue
        i += 1
    return out


class RulesFirst:
    """A backend that plans with ``parse_plan`` and asks ``backend`` (a model) only for what
    the rules do not read, and for corrections and repairs, when ``fallback``; without it, such
    an errand is refused (``PlanError``) and a correction is read by the rules with the
    instruction (the checked planner does that: ``corrects`` is False)."""

    def __init__(self, backend: PlanBackend, fallback: bool = True) -> None:
        self.backend = backend
        self.name = backend.name
        self.fallback = fallback
        self.corrects = fallback
        self.last_source = ""

    def start(self) -> None:
        """Start the backend behind, unless starting it is costly (``costly_start``: loading a
        model), which waits for the first errand the rules do not read: a parser-planned
        errand never loads the model, and a missing key still shows at start."""
        if not getattr(self.backend, "costly_start", False):
            self.backend.start()

    def plan_steps(self, request: PlanRequest) -> list[str]:
        """The rules' plan, or the backend's; ``last_source`` says which ("rules"/"model")."""
        steps = parse_plan(request)
        if steps is not None:
            self.last_source = "rules"
            return steps
        if not self.fallback:
            self.last_source = "rules"
            raise PlanError(_NOT_READ)
        self.last_source = "model"
        self.backend.start()
        return self.backend.plan_steps(request)


_NOT_READ = ("the parser does not read this errand whole (say it in plainer steps, or set "
             "planner.fallback = true to let the local model try)")
