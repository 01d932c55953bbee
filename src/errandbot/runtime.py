"""The runtime: run a task script step by step on a robot, expanding variables as they come.

Every call is checked again against the skill library and the world right before the robot
moves (registered skill, declared parameters, known place, no unbound variable), even though
the compiler made it: a stored script may be old, edited, or recalled from another world.
Variables are bound lazily, at the step that needs them, because what is on the menu is only
known in front of the menu. Rejected alternative: expanding every variable before the robot
leaves, which would ask the person about a menu the robot has not seen.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from errandbot.channels.base import Channel, Event
from errandbot.errors import ChoiceError, ErrandError, InputError, RobotError, WaitingForAnswer
from errandbot.expansion import Expander, Looked
from errandbot.options import Option, match_option
from errandbot.places import PlaceMap
from errandbot.robot.base import ActionResult, Robot
from errandbot.script import Call, TaskScript
from errandbot.skills import SkillLibrary
from errandbot.template import USER, is_variable, var_name
from errandbot.vision.base import Vision


class CallRejected(ErrandError):
    """A call that fails the runtime's own check; the robot did not move."""

    exit_code = 6


@dataclass
class TraceEntry:
    """One executed (or failed, or skipped) step."""

    skill: str
    args: dict[str, str]
    status: str
    detail: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON form for the report."""
        return {"skill": self.skill, "args": self.args, "status": self.status,
                "detail": self.detail}


@dataclass
class RunReport:
    """The outcome of one errand, in the shape of ``errandbot run --json``."""

    run_id: str
    instruction: str
    reused: bool
    plan: list[str]
    script: list[dict[str, Any]]
    options: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    bindings: dict[str, str] = field(default_factory=dict)
    trace: list[TraceEntry] = field(default_factory=list)
    status: str = "running"
    error: str | None = None
    question: dict[str, Any] | None = None
    recall: dict[str, Any] | None = None
    looks: list[dict[str, Any]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """The JSON report."""
        data: dict[str, Any] = {
            "run_id": self.run_id,
            "instruction": self.instruction,
            "reused": self.reused,
            "plan": self.plan,
            "script": self.script,
            "options": self.options,
            "bindings": self.bindings,
            "trace": [t.to_dict() for t in self.trace],
            "status": self.status,
            "error": self.error,
        }
        if self.question is not None:
            data["question"] = self.question
        if self.recall is not None:
            data["recall"] = self.recall
        data["looks"] = self.looks
        return data


def check_call(call: Call, skills: SkillLibrary, world: PlaceMap) -> None:
    """Refuse a call that is not a registered skill with declared, resolved arguments."""
    if call.skill not in skills:
        raise CallRejected(f"refused call: {call.skill!r} is not a registered skill")
    skill = skills.get(call.skill)
    declared = {p.name: p for p in skill.params}
    for name, value in call.args.items():
        if name not in declared:
            raise CallRejected(f"refused call {call.skill}: undeclared argument {name!r}")
        if is_variable(value):
            raise CallRejected(f"refused call {call.skill}: {value} is not bound")
        if not value.isprintable() or len(value) > 200:
            raise CallRejected(f"refused call {call.skill}: argument {name!r} is not plain text")
        if declared[name].kind == "place":
            world.get(value)
    for param in skill.params:
        if param.required and param.name not in call.args:
            raise CallRejected(f"refused call {call.skill}: missing argument {param.name!r}")


class Runner:
    """Runs scripts on one robot, asking the person through one channel."""

    def __init__(
        self,
        robot: Robot,
        vision: Vision,
        skills: SkillLibrary,
        world: PlaceMap,
        channel: Channel,
        user_place: str | None = None,
        images_dir: Path | None = None,
        on_look: Callable[[Looked], None] | None = None,
    ) -> None:
        self.robot = robot
        self.skills = skills
        self.world = world
        self.channel = channel
        self.user_place = user_place or world.user_place
        self.images_dir = images_dir
        self.expander = Expander(robot, vision, images_dir)
        self.on_look = on_look

    def run(
        self,
        script: TaskScript,
        report: RunReport | None = None,
        bindings: dict[str, str] | None = None,
    ) -> RunReport:
        """Run ``script`` to the end, a failure, or a question nobody can answer now."""
        if report is None:
            report = RunReport(
                run_id=uuid.uuid4().hex[:12],
                instruction=script.instruction,
                reused=False,
                plan=list(script.plan),
                script=[c.to_dict() for c in script.calls],
            )
        report.bindings.update(bindings or {})
        report.status = "running"
        for index, call in enumerate(script.calls):
            self.channel.notify(Event("step", {"index": index, "skill": call.skill,
                                               "args": call.args}))
            try:
                resolved = self._bind(call, index, report)
                check_call(resolved, self.skills, self.world)
                result = self._act(resolved, f"{report.run_id}:{index}")
            except WaitingForAnswer as exc:
                report.status = "waiting"
                report.error = str(exc)
                return report
            except ChoiceError as exc:
                report.status = "failed"
                report.error = str(exc)
                report.trace.append(TraceEntry(call.skill, dict(call.args), "failed",
                                               {"error": str(exc)}))
                for rest in script.calls[index + 1:]:
                    report.trace.append(TraceEntry(rest.skill, dict(rest.args), "skipped"))
                raise
            except (InputError, RobotError, CallRejected) as exc:
                report.trace.append(TraceEntry(call.skill, dict(call.args), "failed",
                                               {"error": str(exc)}))
                report.status = "failed"
                report.error = str(exc)
                return report
            entry = TraceEntry(resolved.skill, dict(resolved.args),
                               "done" if result.ok else "failed", dict(result.detail))
            if not result.ok:
                entry.detail["error"] = result.error
            report.trace.append(entry)
            self.channel.notify(Event("action", entry.to_dict()))
            if not result.ok:
                report.status = "failed"
                report.error = f"step {index + 1} ({call.skill}) failed: {result.error}"
                for rest in script.calls[index + 1:]:
                    report.trace.append(TraceEntry(rest.skill, dict(rest.args), "skipped"))
                return report
        report.status = "succeeded"
        report.question = None
        report.error = None
        self.channel.notify(Event("done", {"status": report.status}))
        return report

    def _bind(self, call: Call, index: int, report: RunReport) -> Call:
        """The call with every variable argument bound, expanding on site where needed."""
        skill = self.skills.get(call.skill)
        args: dict[str, str] = {}
        for name, value in call.args.items():
            if not is_variable(value):
                args[name] = value
                continue
            variable = var_name(value)
            if variable not in report.bindings:
                report.bindings[variable] = self._expand(call, name, variable, index, report)
            bound = report.bindings[variable]
            if skill.param(name).kind == "place" and variable == USER:
                bound = self._user_symbol(bound)
                report.bindings[variable] = bound
            args[name] = bound
        return Call(call.skill, args, call.step)

    def _user_symbol(self, text: str) -> str:
        """The place of ``@user@``: a symbol, or a person's place chosen by name."""
        people = self.world.people_places()
        for place in people:
            if text == place.symbol:
                return text
        options = [Option(item=p.name, description=p.symbol) for p in people]
        chosen = match_option(options, text)
        return str(chosen.description)

    def _expand(self, call: Call, param_name: str, variable: str, index: int,
                report: RunReport) -> str:
        if variable == USER:
            return self.user_place
        skill = self.skills.get(call.skill)
        spec = skill.param(param_name).expand
        if spec is None:
            raise InputError(
                f"@{variable}@ in step {index + 1} ({call.skill}) cannot be looked up on site"
            )
        looked = self.expander.look(variable, spec, tag=f"{report.run_id}-{index}")
        report.options[variable] = [
            {"item": o.item, "price": o.price, "description": o.description,
             "verified": o.verified, "reason": o.reason, "box": o.box}
            for o in looked.options
        ]
        report.looks.append({"variable": variable, "prompt": looked.prompt,
                             "answer": looked.answer, "image": looked.image_path,
                             "actions": looked.actions})
        if self.on_look is not None:
            self.on_look(looked)
        choosable = looked.choosable()
        if not choosable:
            self.robot.say(f"I could not find any {variable.replace('_', ' ')} here.",
                           key=f"{report.run_id}:{index}:none")
            raise RobotError(f"no {variable} found on site at step {index + 1} ({call.skill})")
        question = looked.question()
        question.options = choosable
        report.question = question.to_dict()
        answer = self.channel.choose(question)
        chosen = match_option(choosable, answer)
        report.question = None
        self.channel.notify(Event("chosen", {"variable": variable, "item": chosen.item}))
        return chosen.item

    def _act(self, call: Call, key: str) -> ActionResult:
        """Carry out a checked call: the skill's robot method, its parameters in order."""
        skill = self.skills.get(call.skill)
        method = getattr(self.robot, skill.robot, None)
        if method is None:
            raise CallRejected(f"refused call {call.skill}: the robot cannot {skill.robot}")
        result: ActionResult = method(*[call.args.get(p.name) for p in skill.params], key=key)
        return result
