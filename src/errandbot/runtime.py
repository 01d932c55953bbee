"""The runtime: run a task script step by step on a robot, expanding variables as they come.

Every call is checked again against the skill library and the world right before the robot
moves (registered skill, declared parameters, known place, no unbound variable), even though
the compiler made it: a stored script may be old, edited, or recalled from another world.
Variables are bound lazily, at the step that needs them, because what is on the menu is only
known in front of the menu. Rejected alternative: expanding every variable before the robot
leaves, which would ask the person about a menu the robot has not seen. When a look finds
nothing the image backs (a closed fridge, a blank board), the robot says so and asks the person
to look again, type a value (checked, and only ever the variable's binding) or cancel.

Durability goes through a ``Journal`` (``errandbot.runs.RunJournal`` keeps it in the database):
a step is recorded before the robot acts and after, the robot's own state (its action log with
the idempotency keys) right after each action, the options as soon as they are read, and an
answer before it is applied. A resumed run skips the finished steps, re-issues an unfinished
one with the same key (the robot replays it if it had already done it) and reuses stored
options and answers instead of looking and asking again.
"""

from __future__ import annotations

import dataclasses
import math
import re
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

from errandbot.channels.base import Channel, Event, Question
from errandbot.errors import ChoiceError, ErrandError, InputError, RobotError, WaitingForAnswer
from errandbot.expansion import Expander, Looked
from errandbot.options import (
    Option,
    match_option,
    nothing_found_options,
    resolve_nothing_found,
    stored_choice,
    typed_option,
)
from errandbot.places import PlaceMap, Pose, UnknownPlaceError
from errandbot.reports import is_report, report_of
from errandbot.robot.base import ACTIONS, ActionResult, Robot
from errandbot.script import Call, TaskScript
from errandbot.skills import Expansion, SkillLibrary
from errandbot.status import RunStatus
from errandbot.template import USER, VARIABLE, is_variable, var_name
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
    options: dict[str, list[Option]] = field(default_factory=dict)
    """The options read for each variable (and a value typed after a look found nothing)."""
    bindings: dict[str, str] = field(default_factory=dict)
    trace: list[TraceEntry] = field(default_factory=list)
    status: RunStatus = RunStatus.RUNNING
    error: str | None = None
    question: dict[str, Any] | None = None
    recall: dict[str, Any] | None = None
    looks: list[dict[str, Any]] = field(default_factory=list)
    not_done: list[dict[str, str]] = field(default_factory=list)
    """What the plan does not do of the instruction: ``{"text", "reason"}`` each."""

    def options_json(self) -> dict[str, list[dict[str, Any]]]:
        """The options in their JSON form (the store's and the report's)."""
        return {variable: [o.to_dict() for o in read] for variable, read in self.options.items()}

    @staticmethod
    def options_from(stored: dict[str, Any]) -> dict[str, list[Option]]:
        """The options from their JSON form (``options_json``)."""
        return {variable: [Option.from_dict(o) for o in read]
                for variable, read in stored.items()}

    def to_dict(self) -> dict[str, Any]:
        """The JSON report."""
        data: dict[str, Any] = {
            "run_id": self.run_id,
            "instruction": self.instruction,
            "reused": self.reused,
            "plan": self.plan,
            "script": self.script,
            "not_done": self.not_done,
            "options": self.options_json(),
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


class Journal(Protocol):
    """Where a run records its progress as it goes, so that it can be resumed after a crash."""

    def step_started(self, index: int, call: Call) -> None:
        """Step ``index`` is about to run (before any robot action of it)."""

    def acted(self, index: int, robot_state: dict[str, Any] | None) -> None:
        """The robot finished an action of step ``index``; ``robot_state`` is its state now."""

    def looked(self, variable: str, report: RunReport,
               robot_state: dict[str, Any] | None) -> None:
        """The options for ``variable`` were read (they are in ``report.options``)."""

    def stored_answer(self, question: Question, index: int) -> str | None:
        """Register ``question`` as asked at step ``index``; if it was answered, the item the
        answer picked (matched once, when the answer was accepted)."""

    def answered(self, question: Question, text: str, item: str, source: str) -> None:
        """Store the person's answer ``text`` (the option ``item``); returns once committed."""

    def stored_approval(self, index: int, prompt: str) -> str | None:
        """Register the approval question of step ``index``; its stored answer, if any."""

    def approved(self, index: int, prompt: str, item: str, source: str) -> None:
        """Store the person's answer (``approve`` or ``reject``) to that question."""

    def step_finished(self, index: int, entry: TraceEntry, report: RunReport) -> None:
        """Step ``index`` ended as ``entry`` (with the bindings made so far)."""

    def ended(self, report: RunReport) -> None:
        """The run stopped: succeeded, failed, cancelled or waiting for an answer."""

    def cancel_requested(self) -> bool:
        """Whether someone asked to cancel the run (checked at each safe point)."""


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


class _Cancelled(Exception):
    """Raised inside a step when a cancel request is seen before asking the person."""


MAX_LOOKS = 3
"""Pictures a step may take for one variable when the person asks to look again."""


Guard = Callable[[Call, Call, "RunReport"], "str | None"]
"""``guard(call, resolved, report)``: why an approval-level step of a run approved by a
standing approval needs the person after all, or None (``errandbot.approvals``)."""


@dataclass(frozen=True)
class Usual:
    """The person's usual choice for a variable of the task, and whether to make it unasked
    when it is among the verified options (``errandbot.usual``)."""

    item: str
    skip: bool = False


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
        journal: Journal | None = None,
        reader: Vision | None = None,
        placements: dict[str, dict[str, Any]] | None = None,
        guard: Guard | None = None,
        usual: dict[str, Usual] | None = None,
    ) -> None:
        """``reader`` verifies a vision backend that returns no text boxes (default: the
        offline reader, loaded only if needed); ``placements`` are the poses the person placed
        chosen objects at (variable -> frame, x, y, z, yaw, item; the web's spatial view);
        ``guard`` checks each approval-level step of a run under a standing approval;
        ``usual`` is the person's usual choice per variable."""
        self.guard = guard
        self.usual = dict(usual or {})
        self.journal = journal
        self.placements = dict(placements or {})
        self.robot = robot
        self.skills = skills
        self.world = world
        self.channel = channel
        self.user_place = user_place or world.user_place
        self.images_dir = images_dir
        self.expander = Expander(robot, vision, images_dir, reader=reader)
        self.on_look = on_look
        self._opened_at: str | None = None  # where the runtime last opened a container

    def run(
        self,
        script: TaskScript,
        report: RunReport | None = None,
        bindings: dict[str, str] | None = None,
    ) -> RunReport:
        """Run ``script`` to the end, a failure, a cancel, or a question nobody can answer now.

        Steps already in ``report.trace`` (a resumed run) are finished and are not run again.
        """
        if report is None:
            report = RunReport(
                run_id=uuid.uuid4().hex[:12],
                instruction=script.instruction,
                reused=False,
                plan=list(script.plan),
                script=[c.to_dict() for c in script.calls],
            )
        report.bindings.update(bindings or {})
        report.status = RunStatus.RUNNING
        report.error = None
        for index, call in enumerate(script.calls):
            if index < len(report.trace):
                continue
            if self._cancelled(report, script, index):
                return report
            self.channel.notify(Event("step", {"index": index, "skill": call.skill,
                                               "args": call.args}))
            if self.journal is not None:
                self.journal.step_started(index, call)
            try:
                resolved = self._bind(call, index, report)
                check_call(resolved, self.skills, self.world)
                self._guarded(call, resolved, index, report)
                opened = self._open_first(call, resolved, f"{report.run_id}:{index}")
                result = opened if opened is not None and not opened.ok else self._act(
                    resolved, f"{report.run_id}:{index}", self._placement(resolved, report))
                if opened is not None and opened.ok:
                    result = replace(result, detail={**result.detail, "opened": opened.detail})
                if self.journal is not None:
                    self.journal.acted(index, self._robot_state())
            except WaitingForAnswer as exc:
                report.status = RunStatus.WAITING
                report.error = str(exc)
                self._end(report)
                return report
            except _Cancelled:
                self._cancel(report, script, index)
                return report
            except ChoiceError as exc:
                self._fail(report, script, index, call, str(exc))
                raise
            except (InputError, RobotError, CallRejected) as exc:
                self._fail(report, script, index, call, str(exc), skip_rest=False)
                return report
            entry = TraceEntry(resolved.skill, dict(resolved.args),
                               "done" if result.ok else "failed", dict(result.detail))
            if not result.ok:
                entry.detail["error"] = result.error
            report.trace.append(entry)
            if self.journal is not None:
                self.journal.step_finished(index, entry, report)
            self.channel.notify(Event("action", entry.to_dict()))
            if not result.ok:
                report.status = RunStatus.FAILED
                report.error = f"step {index + 1} ({call.skill}) failed: {result.error}"
                self._skip_rest(report, script, index)
                self._end(report)
                return report
        report.status = RunStatus.SUCCEEDED
        report.question = None
        report.error = None
        self._end(report)
        self.channel.notify(Event("done", {"status": report.status}))
        return report

    def _robot_state(self) -> dict[str, Any] | None:
        return self.robot.state()

    def _end(self, report: RunReport) -> None:
        if self.journal is not None:
            self.journal.ended(report)

    def _skip_rest(self, report: RunReport, script: TaskScript, index: int) -> None:
        for rest_index in range(index + 1, len(script.calls)):
            rest = script.calls[rest_index]
            entry = TraceEntry(rest.skill, dict(rest.args), "skipped")
            report.trace.append(entry)
            if self.journal is not None:
                self.journal.step_finished(rest_index, entry, report)

    def _fail(self, report: RunReport, script: TaskScript, index: int, call: Call,
              error: str, skip_rest: bool = True) -> None:
        entry = TraceEntry(call.skill, dict(call.args), "failed", {"error": error})
        report.trace.append(entry)
        if self.journal is not None:
            self.journal.step_finished(index, entry, report)
        report.status = RunStatus.FAILED
        report.error = error
        if skip_rest:
            self._skip_rest(report, script, index)
        self._end(report)

    def _cancelled(self, report: RunReport, script: TaskScript, index: int) -> bool:
        """At a safe point (before a step): end the run as cancelled if that was asked."""
        if self.journal is None or not self.journal.cancel_requested():
            return False
        self._cancel(report, script, index)
        return True

    def _cancel(self, report: RunReport, script: TaskScript, index: int) -> None:
        report.status = RunStatus.CANCELLED
        report.error = f"cancelled before step {index + 1} ({script.calls[index].skill})"
        report.question = None
        for rest_index in range(index, len(script.calls)):
            rest = script.calls[rest_index]
            entry = TraceEntry(rest.skill, dict(rest.args), "skipped")
            report.trace.append(entry)
            if self.journal is not None:
                self.journal.step_finished(rest_index, entry, report)
        self._end(report)
        self.channel.notify(Event("done", {"status": report.status}))

    def _bind(self, call: Call, index: int, report: RunReport) -> Call:
        """The call with every variable argument bound, expanding on site where needed."""
        skill = self.skills.get(call.skill)
        args: dict[str, str] = {}
        for name, value in call.args.items():
            if not is_variable(value) and skill.param(name).kind == "text":
                if skill.robot == "say" and is_report(value):  # "Say how many there are"
                    args[name] = report_of(report.trace, lambda s: self.skills.get(s).robot,
                                           self._place_name)
                    continue
                args[name] = self._fill_words(value, call, index, report)
                continue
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

    def _fill_words(self, text: str, call: Call, index: int, report: RunReport) -> str:
        """Words to say with each variable in them replaced by what an earlier step bound it
        to ("could I have @drink@, please"); one bound by no earlier step is refused, never
        said as "@drink@"."""

        def bound(match: re.Match[str]) -> str:
            variable = var_name(match.group(0))
            if variable not in report.bindings:
                raise InputError(f"@{variable}@ in step {index + 1} ({call.skill}) is in the "
                                 "words to say, but no step before found it")
            return report.bindings[variable]

        return VARIABLE.sub(bound, text)

    def _place_name(self, symbol: str) -> str:
        """A map symbol's name as said ("the fridge"); the symbol where the map has none."""
        try:
            return self.world.get(symbol).name
        except UnknownPlaceError:
            return symbol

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
        if variable not in report.options:
            self._look(variable, spec, index, report)
        while True:
            looks = [lk for lk in report.looks if lk.get("variable") == variable]
            image = looks[-1].get("image") if looks else None
            read = list(report.options[variable])
            choosable = [o for o in read if o.verified]
            if choosable:
                return self._choose(variable, index, report, choosable, image)
            action, item = self._nothing_found(variable, index, report, len(looks), read, image)
            if action == "look":
                self._look(variable, spec, index, report)
            elif action == "cancel":
                raise _Cancelled()
            else:
                return item

    def _look(self, variable: str, spec: Expansion, index: int, report: RunReport) -> None:
        """Take a picture for ``variable`` and read its options into the report (stored)."""
        attempt = 1 + sum(lk.get("variable") == variable for lk in report.looks)
        tag = f"{report.run_id}-{index}" + (f"-{attempt}" if attempt > 1 else "")
        looked = self.expander.look(variable, spec, tag=tag)
        report.options[variable] = list(looked.options)
        report.looks.append({"variable": variable, "prompt": looked.prompt,
                             "answer": looked.answer, "image": looked.image_path,
                             "actions": looked.actions, **looked.files()})
        if self.journal is not None:
            self.journal.looked(variable, report, self._robot_state())
        if self.on_look is not None:
            self.on_look(looked)

    def _answer(self, question: Question, index: int, report: RunReport) -> tuple[str, bool]:
        """The person's answer to ``question``: the item a stored answer picked (True), or
        the channel's words, to be matched (False)."""
        report.question = question.to_dict()
        answer = self.journal.stored_answer(question, index) if self.journal else None
        if answer is not None:
            return answer, True
        if self.journal is not None and self.journal.cancel_requested():
            raise _Cancelled()
        return self.channel.choose(question), False

    def _guarded(self, call: Call, resolved: Call, index: int, report: RunReport) -> None:
        """Before an approval-level step of a run under a standing approval: go on if the
        guard finds it within the approval, else ask the person as for a plan (the stored
        answer on resume); anything but an approval cancels the run here."""
        if self.guard is None or self.skills.get(resolved.skill).approval == "none":
            return
        reason = self.guard(call, resolved, report)
        if reason is None:
            return
        what = ", ".join(resolved.args.values())
        prompt = f"{reason}: {resolved.skill} {what}?"
        item = self.journal.stored_approval(index, prompt) if self.journal else None
        if item is None:
            if self.journal is not None and self.journal.cancel_requested():
                raise _Cancelled()
            decision = self.channel.confirm(report.instruction, [prompt], "", ())
            item = "approve" if decision.action == "approve" else "reject"
            if self.journal is not None:
                self.journal.approved(index, prompt, item,
                                      getattr(self.channel, "source", "channel"))
        if item != "approve":
            raise _Cancelled()

    def _choose(self, variable: str, index: int, report: RunReport, choosable: list[Option],
                image: str | None) -> str:
        """Ask the person to pick one of the options the image backs; the item chosen. The
        person's usual choice, when it is among them, is offered first and marked; with its
        skip setting on it is chosen without asking, and the robot says so."""
        usual = self.usual.get(variable)
        mine = [o for o in choosable if usual is not None and o.item == usual.item]
        if mine:
            marked = dataclasses.replace(mine[0], usual=True)
            choosable = [marked] + [o for o in choosable if o is not mine[0]]
        question = Question(variable=variable, prompt=f"Which {variable.replace('_', ' ')}?",
                            options=choosable, image_path=image)
        if mine and usual is not None and usual.skip:
            return self._usual_chosen(question, index, report, choosable[0])
        answer, stored = self._answer(question, index, report)
        chosen = stored_choice(choosable, answer) if stored else match_option(choosable, answer)
        if not stored and self.journal is not None:
            self.journal.answered(question, answer, chosen.item,
                                  getattr(self.channel, "source", "channel"))
        report.question = None
        self.channel.notify(Event("chosen", {"variable": variable, "item": chosen.item}))
        return chosen.item

    def _usual_chosen(self, question: Question, index: int, report: RunReport,
                      usual: Option) -> str:
        """Choose the usual option for the person (skip-choice on): stored as the answer
        (source ``usual``, not the person's action), said aloud and shown."""
        stored = self.journal.stored_answer(question, index) if self.journal else None
        if stored is None and self.journal is not None:
            self.journal.answered(question, "the usual", usual.item, "usual")
        name = question.variable.replace("_", " ")
        price = f" ({usual.price})" if usual.price else ""
        self.robot.say(f"I chose {usual.item}{price}, your usual {name}.",
                       key=f"{report.run_id}:{index}:usual")
        if self.journal is not None:
            self.journal.acted(index, self._robot_state())
        self.channel.notify(Event("chosen", {"variable": question.variable,
                                             "item": usual.item, "usual": True}))
        return usual.item

    def _nothing_found(self, variable: str, index: int, report: RunReport, looks: int,
                       read: list[Option], image: str | None) -> tuple[str | None, str]:
        """The look found nothing the image backs: the robot says so and asks the person to
        look again, type a value, or cancel. Returns ``(action, item)``: "look" or "cancel",
        or None with the typed value, which is checked (``typed_value``), binds only this
        variable, and gets a price only if one was read for it (``typed_option``)."""
        name = variable.replace("_", " ")
        options = nothing_found_options(looks, MAX_LOOKS)
        question = Question(
            variable=variable,
            prompt=(f"I could not find any {name} I can read here. Answer "
                    + ("'look again', " if options[0].action == "look" else "")
                    + f"'cancel', or type the {name} to use."),
            options=options, image_path=image, typed=True)
        self.robot.say(f"I could not find any {name} here.",
                       key=f"{report.run_id}:{index}:none" + (f":{looks}" if looks > 1 else ""))
        if self.journal is not None:
            self.journal.acted(index, self._robot_state())
        answer, stored = self._answer(question, index, report)
        if stored:
            item = answer
            action = next((o.action for o in options if o.action and o.item == item), None)
        else:
            action, item = resolve_nothing_found(options, answer)
        if not stored and self.journal is not None:
            self.journal.answered(question, answer, item,
                                  getattr(self.channel, "source", "channel"))
        report.question = None
        if action is None:
            typed = typed_option(item, read)
            if not any(o.typed and o.item == typed.item for o in report.options[variable]):
                report.options[variable].append(replace(typed, typed=True))
            self.channel.notify(Event("chosen", {"variable": variable, "item": item,
                                                 "typed": True}))
        else:
            self.channel.notify(Event("nothing-found", {"variable": variable,
                                                        "answer": action}))
        return action, item

    def _open_first(self, call: Call, resolved: Call, key: str) -> ActionResult | None:
        """Open the container here before a named thing is looked for or picked in it, as
        a look for a variable does (the skill's expansion says it opens the container): a
        plan for "a Boss Coffee from the fridge" would otherwise reach into a closed fridge.
        Once per visit; None when there is nothing to open. (Alternative rejected: an open
        step written into every plan, which the person would read and approve for each fetch
        though the skill already says how it is done.)"""
        skill = self.skills.get(resolved.skill)
        here = self.robot.location()
        if skill.robot in {"navigate", "close", "guide", "follow", "bring"}:
            self._opened_at = None  # somewhere else next, or shut: open again when back
        if skill.robot == "open":
            self._opened_at = here
        if skill.robot not in {"find", "pick"}:
            return None
        try:
            place = self.world.get(here)
        except UnknownPlaceError:
            return None  # somewhere the map does not name: no container known there
        if place.container is None or self._opened_at == here:
            return None
        named = [p for p in skill.params if p.kind == "object"]
        if not named or any(is_variable(str(call.args.get(p.name, ""))) for p in named):
            return None  # a variable: the look opens the container
        self._opened_at = here
        return self.robot.open(None, key=f"{key}-open")

    def _act(self, call: Call, key: str, pose: Pose | None = None) -> ActionResult:
        """Carry out a checked call: the skill's robot method, its parameters in order (and,
        for a hand-over, where the person placed the object)."""
        skill = self.skills.get(call.skill)
        method = ACTIONS.get(skill.robot)
        if method is None:
            raise CallRejected(f"refused call {call.skill}: the robot cannot {skill.robot}")
        extra = {"pose": pose} if pose is not None else {}
        return method(self.robot)(*[call.args.get(p.name) for p in skill.params], key=key,
                                  **extra)

    def _placement(self, call: Call, report: RunReport) -> Pose | None:
        """The pose the person placed the object of a hand-over at, if they placed the chosen
        item on the surface of the place the robot is at; else None (an ordinary hand-over)."""
        if not self.placements or self.skills.get(call.skill).robot != "hand_over":
            return None
        here = self.robot.location()
        for variable, pose in self.placements.items():
            if pose.get("frame") == here and report.bindings.get(variable) == pose.get("item"):
                return self._checked_pose(here, pose)
        return None

    def _checked_pose(self, here: str, stored: dict[str, Any]) -> Pose:
        """The stored placement as a ``Pose`` if it lies on the surface of the place ``here``
        (checked again here, before the robot moves, whoever stored it); ``CallRejected``
        otherwise."""
        try:
            if "yaw" not in stored:
                raise InputError("no yaw")
            pose = Pose.from_dict(stored)
        except InputError:
            raise CallRejected(f"refused placement {stored!r}: x, y and yaw are needed") from None
        if not math.isfinite(pose.yaw) or not self.world.get(here).on_surface(pose.x, pose.y):
            raise CallRejected(f"refused placement at ({pose.x}, {pose.y}) on {here}: "
                               "not on its surface")
        return pose
