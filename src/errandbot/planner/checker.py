"""Checked planning: every plan a person sees has kept its variables and compiles.

The backend proposes steps; this module checks them (each instruction variable appears, none is
invented except ``@user@``, every step compiles to a registered skill) and sends a failing plan
back with the reasons, at most ``max_retries`` times. A place the instruction names that the
world does not know is the user's mistake, not the model's: it is refused at once rather than
retried, so that a retry cannot quietly swap "the moon" for a place that exists. Rejected
alternative: trusting the grammar alone, which constrains the form of a step but not its sense.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from errandbot.compiler import Compiler
from errandbot.errors import CompileError, InputError, PlanError
from errandbot.places import AmbiguousPlaceError, PlaceMap, UnknownPlaceError
from errandbot.planner.base import ActionSpec, NotDone, PlanBackend, PlanRequest
from errandbot.planner.parse.reading import read
from errandbot.script import Call, TaskScript
from errandbot.skills import SkillLibrary
from errandbot.template import USER, Template, variables_in

Examples = Callable[[str], list[tuple[str, list[str]]]]


@dataclass
class Plan:
    """A checked plan: its steps, the compiled calls, and how many attempts it took."""

    instruction: str
    steps: list[str]
    calls: list[Call]
    variables: list[str]
    attempts: int = 1
    rejected: list[list[str]] = field(default_factory=list)
    not_done: list[NotDone] = field(default_factory=list)

    def script(self) -> TaskScript:
        """The task script this plan compiles to."""
        return TaskScript(instruction=self.instruction, plan=list(self.steps), calls=self.calls,
                          not_done=list(self.not_done))


def action_specs(skills: SkillLibrary) -> list[ActionSpec]:
    """The planner's view of the skill library: verb, argument kind, description."""
    specs = []
    for skill in skills:
        if not skill.planner:
            continue
        required = [p for p in skill.params if p.required]
        arg = required[0].kind if required else None
        specs.append(ActionSpec(verb=skill.verb, argument=arg, description=skill.description))
    return specs


def shop_names(world: PlaceMap, text: str) -> list[str]:
    """Names and aliases of the places ``text`` mentions that have a menu (shops)."""
    names: list[str] = []
    for place in world.mentions(text):
        if place.menu is not None:
            names += [n for n in (place.name, *place.aliases) if n and n not in names]
    return names


def place_names(world: PlaceMap, text: str | None = None) -> list[str]:
    """Names people use for places (names and aliases), without repeats.

    With ``text``, only the places that text mentions: the grammar then offers a handful of
    places instead of every alias in the building, which keeps constrained decoding fast and
    keeps the model from sending the robot somewhere the person never named.
    """
    places = world.mentions(text) if text is not None else world.places()
    names: list[str] = []
    for place in places:
        for name in (place.name, *place.aliases):
            if place.aliases and name and name not in names:
                names.append(name)
    return names


class Planner:
    """Plans an instruction with a backend and checks the plan before anyone sees it."""

    def __init__(
        self,
        backend: PlanBackend,
        skills: SkillLibrary,
        world: PlaceMap,
        examples: Examples | None = None,
        max_retries: int = 2,
    ) -> None:
        self.backend = backend
        self.skills = skills
        self.world = world
        self.compiler = Compiler(skills, world)
        self.examples = examples
        self.max_retries = max_retries

    def plan(
        self, instruction: str, correction: str | None = None, previous: list[str] | None = None
    ) -> Plan:
        """A checked plan for ``instruction``; ``PlanError`` lists the reasons if none passes."""
        if not instruction.strip():
            raise InputError("empty instruction")
        template = Template.parse(instruction)
        reading = read(instruction)
        if not reading.clauses:
            parts = "; ".join(f"'{n.text}': {n.reason}" for n in reading.not_done)
            raise PlanError(f"nothing in {instruction.strip()!r} can be done"
                            + (f": {parts}" if parts else ""))
        doable = reading.text
        variables = [v for v in template.variables if v not in reading.released]
        mentioned = f"{doable} {correction or ''}"
        request = PlanRequest(
            instruction=doable,
            variables=variables,
            actions=action_specs(self.skills),
            places=place_names(self.world, mentioned),
            example_source=self._examples_for(doable),
            correction=correction,
            previous=previous,
            shops=shop_names(self.world, mentioned),
        )
        rejected: list[list[str]] = []
        reasons: list[str] = []
        for attempt in range(1, self.max_retries + 2):
            steps = self.backend.plan_steps(request)
            calls, reasons = self.check(doable, variables, steps)
            if not reasons:
                return Plan(instruction.strip(), steps, calls, variables, attempts=attempt,
                            rejected=rejected, not_done=list(reading.not_done))
            rejected.append(steps)
            request.feedback = reasons
            request.previous = steps
        raise PlanError(
            f"no valid plan for {instruction.strip()!r} after {self.max_retries + 1} attempts: "
            + "; ".join(reasons)
        )

    def _examples_for(self, instruction: str) -> Callable[[], list[tuple[str, list[str]]]] | None:
        """A deferred look-up of the stored examples for ``instruction`` (None without any)."""
        source = self.examples
        if source is None:
            return None
        return lambda: source(instruction)

    def check(
        self, instruction: str, variables: list[str], steps: list[str]
    ) -> tuple[list[Call], list[str]]:
        """Compile and check ``steps``; returns the calls and the reasons the plan fails."""
        reasons: list[str] = []
        if not steps:
            return [], ["the plan has no steps"]
        used = {name for step in steps for name in variables_in(step)}
        for name in variables:
            if name not in used:
                reasons.append(f"variable @{name}@ of the instruction is not used by any step")
        for name in sorted(used - set(variables) - {USER}):
            reasons.append(f"variable @{name}@ is not in the instruction")
        calls: list[Call] = []
        for i, step in enumerate(steps):
            try:
                calls.append(self.compiler.compile(step, calls, i))
            except CompileError as exc:
                cause = exc.__cause__
                if isinstance(cause, UnknownPlaceError | AmbiguousPlaceError) and \
                        _named_in(step, instruction):
                    raise InputError(f"{cause}") from exc
                reasons.append(str(exc))
        return calls, reasons


def _named_in(step: str, instruction: str) -> bool:
    """Whether the place words of ``step`` come from the instruction itself."""
    words = [w.strip(".,!?").lower() for w in step.split()[2:]]
    content = [w for w in words if w not in {"the", "a", "an", "to", "my"}]
    text = instruction.lower()
    return bool(content) and all(w in text for w in content)
