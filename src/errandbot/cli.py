"""The command line, and the only place that wires the parts together from configuration.

Each stage of the flow has its own subcommand (plan, compile, perceive, export, library, run) so
that it can be run, tested and benchmarked alone; ``run`` and ``demo`` chain them, and ``runs``
answers, resumes and cancels the durable runs that ``run`` leaves in the database. Backends are
created here by name from the configuration and started only when a command needs them (the
model is not loaded for ``compile``). Rejected alternative: a click/typer app, one more
dependency for what argparse does with subcommands already.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from errandbot.config import ROBOTS, Config, data_dir, default_db, load_config, masked
from errandbot.errors import ChoiceError, ErrandError, InputError, PlanError, WaitingForAnswer
from errandbot.template import USER, Template

if TYPE_CHECKING:
    # Imported where they are used, so that ``--help``, ``compile`` and a plan the parser reads
    # do not pay for SQLAlchemy, NumPy, Pillow, rich, OCR or llama.cpp (tests/test_cli_cold.py).
    from errandbot.channels.base import Channel, Decision
    from errandbot.library import RecallHit, StoredTask, TaskLibrary
    from errandbot.places import PlaceMap
    from errandbot.planner.base import NotDone
    from errandbot.planner.checker import Plan, Planner
    from errandbot.runs import RunRecord, RunStore
    from errandbot.runtime import RunReport
    from errandbot.script import TaskScript
    from errandbot.skills import SkillLibrary
    from errandbot.store import Database
    from errandbot.transcript import Transcript

EXIT_WAITING = 4


@dataclass
class App:
    """The parts of errandbot, built from configuration and started lazily."""

    config: Config
    db: str | None = None
    world_name: str | None = None
    answer_timeout: float | None = None
    _world: PlaceMap | None = None
    _skills: SkillLibrary | None = None
    _planner: Planner | None = None
    _database: Database | None = None
    _library: TaskLibrary | None = None
    _runs: RunStore | None = None
    _vision: Any = None
    _embedder: Any = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def world(self) -> PlaceMap:
        """The world model."""
        if self._world is None:
            from errandbot.places import PlaceMap

            self._world = PlaceMap.named(self.world_name or self.config.world)
        return self._world

    @property
    def skills(self) -> SkillLibrary:
        """The skill library."""
        if self._skills is None:
            from errandbot.skills import SkillLibrary

            self._skills = (SkillLibrary.load(self.config.skills) if self.config.skills
                            else SkillLibrary.builtin())
        return self._skills

    @property
    def embedder(self) -> Any:
        """The sentence embedder shared by recall."""
        if self._embedder is None:
            from errandbot.embed import Embedder

            self._embedder = Embedder()
        return self._embedder

    @property
    def database(self) -> Database:
        """The database of tasks and runs: ``--db``, the configuration, or the default file."""
        if self._database is None:
            from errandbot.store import Database

            self._database = Database(self.db or self.config.db or str(default_db()))
            self._database.open()
        return self._database

    @property
    def library(self) -> TaskLibrary:
        """The task library, in the database."""
        if self._library is None:
            from errandbot.library import TaskLibrary

            self._library = TaskLibrary(self.database, self.embedder)
            self._library.open()
        return self._library

    @property
    def runs(self) -> RunStore:
        """The durable runs, in the database."""
        if self._runs is None:
            from errandbot.runs import RunStore

            self._runs = RunStore(self.database)
        return self._runs

    @property
    def timeout(self) -> float:
        """Seconds a question may stay unanswered before its run is ``waiting-expired``."""
        from errandbot.runs import answer_timeout

        return answer_timeout(self.answer_timeout)

    @property
    def planner(self) -> Planner:
        """The checked planner over the configured backend (``[planner] backend``), started."""
        if self._planner is None:
            from errandbot.planner.checker import Planner
            from errandbot.planner.factory import make_backend

            backend = make_backend(self.config.planner)
            backend.start()
            self._planner = Planner(backend, self.skills, self.world, examples=self._examples)
        return self._planner

    @property
    def vision(self) -> Any:
        """The configured vision backend (``[vision] backend``), started."""
        if self._vision is None:
            cfg = self.config.vision
            if cfg.backend == "openai":
                from errandbot.vision.openai import OpenAIVision

                assert cfg.base_url is not None  # validate() refuses openai without it
                self._vision = OpenAIVision(cfg.base_url, model=cfg.model,
                                            api_key_env=cfg.api_key_env, timeout=cfg.timeout,
                                            retries=cfg.retries, max_side=cfg.max_side)
            else:
                from errandbot.vision.reader import ReaderVision

                self._vision = ReaderVision()
            self._vision.start()
        return self._vision

    def places_in(self, text: str) -> list[str]:
        """Symbols of the places a sentence mentions (for place-aware recall)."""
        return [p.symbol for p in self.world.mentions(text)]

    def _examples(self, instruction: str) -> list[tuple[str, list[str]]]:
        """Approved tasks most similar to ``instruction``, as few-shot examples."""
        hits = self.library.candidates(instruction, k=3)
        return [(h.task.instruction, h.task.plan) for h in hits if h.score >= 0.5]

    def robot(self, state: dict[str, Any] | None = None,
              on_progress: Callable[[dict[str, Any]], None] | None = None) -> Any:
        """The configured robot, connected: the simulated one fresh at the world's start or as a
        run left it (``state``), or a ROS 1 robot (which keeps its own state)."""
        robot: Any
        if self.config.robot == "ros1":
            from errandbot.robot.ros1 import Ros1Robot

            site = self.config.ros_site
            robot = (Ros1Robot.from_state(self.world, state, site, on_progress=on_progress)
                     if state else Ros1Robot(self.world, site, on_progress=on_progress))
        else:
            from errandbot.robot.sim import SimRobot

            robot = SimRobot.from_state(self.world, state) if state else SimRobot(self.world)
        robot.connect()
        return robot


class _LazyVision:
    """The app's vision backend, started only when a run first looks at something (a resumed
    run whose options are stored never loads OCR)."""

    def __init__(self, app: App) -> None:
        self.app = app

    @property
    def name(self) -> str:
        """The configured backend's name (``[vision] backend``), for the run's record."""
        return str(self.app.config.vision.backend)

    def start(self) -> None:
        """Start the backend."""
        self.app.vision.start()

    def ask(self, image: Any, prompt: str) -> Any:
        """Ask the backend, starting it first."""
        return self.app.vision.ask(image, prompt)


def _parse_choices(pairs: list[str], template: Template) -> dict[str, str]:
    choices: dict[str, str] = {}
    for pair in pairs:
        if "=" not in pair:
            raise InputError(f"--choose {pair!r}: expected VAR=TEXT")
        name, text = pair.split("=", 1)
        name = name.strip().strip("@")
        if name not in template.variables and name != USER:
            known = ", ".join(f"@{v}@" for v in template.variables) or "none"
            raise InputError(f"--choose {name}: the instruction has no @{name}@ (it has {known})")
        choices[name] = text.strip()
    return choices


def _recall(app: App, instruction: str) -> tuple[TaskScript | None, RecallHit | None]:
    from errandbot.library import rename_script
    from errandbot.script import TaskScript

    hit = app.library.recall(instruction, places=app.places_in)
    if hit is None:
        return None, None
    data = rename_script(hit.task.script, hit.renames)
    data["instruction"] = instruction
    return TaskScript.from_dict(data), hit


def plan_and_confirm(app: App, instruction: str, channel: Channel,
                     transcript: Transcript | None,
                     correction: tuple[str, list[str]] | None = None
                     ) -> tuple[TaskScript, Plan, bool]:
    """Plan, show, and loop on the person's corrections until approved or rejected.

    Returns the script, the plan and whether it was approved; ``False`` means nobody can be
    asked now (the run is kept waiting for ``errandbot runs approve``). ``correction`` (the
    person's words and the steps they corrected) makes the first plan a corrected one.
    """
    app.planner.clarify = getattr(channel, "clarify", None)  # a person who can be asked
    plan = (app.planner.plan(instruction, correction=correction[0], previous=correction[1])
            if correction else app.planner.plan(instruction))
    while True:
        script = plan.script()
        eus = script.to_eus(app.skills, app.config.receiver)
        if transcript:
            transcript.plan(plan.steps, plan.attempts)
            transcript.eus(eus)
        try:
            decision: Decision = channel.confirm(instruction, plan.steps, eus,
                                                 not_done=plan.not_done)
        except WaitingForAnswer:
            return script, plan, False
        if decision.action == "approve":
            return script, plan, True
        if decision.action == "reject":
            raise InputError("plan rejected; nothing was stored and the robot did not move")
        plan = app.planner.plan(instruction, correction=decision.text, previous=plan.steps)


def _confirm_recalled(app: App, instruction: str, script: TaskScript, channel: Channel,
                      transcript: Transcript | None,
                      defer: bool) -> tuple[TaskScript, bool, bool]:
    """Ask the person to approve a recalled script (or leave the run waiting when ``defer`` or
    nobody can be asked now); returns the script, whether it is approved, and whether the person
    corrected it (then it is planned afresh and is no longer a recall)."""
    if defer:
        return script, False, False
    try:
        decision = channel.confirm(instruction, list(script.plan),
                                   script.to_eus(app.skills, app.config.receiver),
                                   not_done=script.not_done)
    except WaitingForAnswer:
        return script, False, False
    if decision.action == "reject":
        raise InputError("plan rejected; nothing was stored and the robot did not move")
    if decision.action == "correct":
        planned, _, approved = plan_and_confirm(app, instruction, channel, transcript,
                                                (decision.text or "", list(script.plan)))
        return planned, approved, True
    return script, True, False


def _report_for(run_id: str, instruction: str, script: TaskScript, reused: bool,
                recall: dict[str, Any] | None) -> RunReport:
    from errandbot.runtime import RunReport

    return RunReport(run_id=run_id, instruction=instruction, reused=reused,
                     plan=list(script.plan), script=[c.to_dict() for c in script.calls],
                     recall=recall, not_done=[n.to_dict() for n in script.not_done])


def partial_refusal(not_done: list[NotDone]) -> PlanError:
    """The one-line refusal of a plan approved up front (``--yes``) that leaves part of the
    errand undone: it names the first such part and says that ``--allow-partial`` runs the rest."""
    first = not_done[0]
    text = " ".join(first.text.split())
    reason = " ".join(first.reason.split())
    more = f" (and {len(not_done) - 1} more part{'s' if len(not_done) > 2 else ''})" \
        if len(not_done) > 1 else ""
    because = f": {reason}" if reason else ""
    return PlanError(f"the plan does not do '{text}'{because}{more}; nothing was run "
                     "(--allow-partial runs the rest)")


def errand(app: App, instruction: str, channel: Channel, transcript: Transcript | None,
           choices: dict[str, str], robot: Any | None = None,
           reports: list[RunReport] | None = None, approve: bool = False,
           run_id: str | None = None, confirm_recalled: bool = False,
           correction: tuple[str, list[str]] | None = None,
           allow_partial: bool = False) -> RunReport:
    """One errand: recall or plan, confirm, store the run, run it. The caller handles exit codes.

    The run is in the database before the robot moves; answers given up front (``choices``,
    ``approve``) are stored with it, so ``errandbot runs resume`` uses them after a crash.
    ``confirm_recalled`` makes a recalled script with an approval-level skill (buy, pass) wait
    for the person's approval like a planned one (the web server); ``correction`` plans afresh
    with the person's correction of an earlier plan instead of recalling. A plan (planned or
    recalled) that leaves part of the instruction undone (``not_done``) is shown to the person
    before they approve it; approved up front (``approve``), it is refused with ``PlanError``
    before anything is stored, unless ``allow_partial``.
    """
    if not instruction.strip():
        raise InputError("empty instruction")
    Template.parse(instruction)
    script, hit = (None, None) if correction else _recall(app, instruction)
    recall_info = None
    approved = True
    if script is not None and hit is not None:
        recall_info = {"task_id": hit.task.id, "score": round(hit.score, 3), "reason": hit.reason}
        if transcript:
            transcript.instruction(instruction, recall_info)
            transcript.plan(script.plan)
            transcript.eus(script.to_eus(app.skills, app.config.receiver))
        if not approve and (script.not_done or any(app.skills.get(c.skill).approval != "none"
                                                   for c in script.calls)):
            # A recalled script that buys or hands over, or that leaves part of the errand
            # undone, still needs this person's approval.
            script, approved, corrected = _confirm_recalled(app, instruction, script, channel,
                                                            transcript, confirm_recalled)
            if corrected:
                hit, recall_info = None, None
    else:
        if transcript:
            transcript.instruction(instruction)
        script, _, approved = plan_and_confirm(app, instruction, channel, transcript,
                                               correction)
    if approve and script.not_done and not allow_partial:
        raise partial_refusal(script.not_done)
    robot = robot if robot is not None else app.robot(
        on_progress=transcript.progress if transcript else None)
    run_id = run_id or os.urandom(6).hex()
    report = _report_for(run_id, instruction, script, hit is not None, recall_info)
    if reports is not None:
        reports.append(report)
    state = robot.state() if callable(getattr(robot, "state", None)) else None
    from errandbot.runs import RunRecord

    record = RunRecord(
        run_id=run_id, instruction=instruction, status="running" if approved else "waiting",
        script=script.to_dict(), world=app.world.name, reused=hit is not None,
        task_id=hit.task.id if hit is not None else None, recall=recall_info,
        bindings={USER: choices[USER]} if USER in choices else {},
        approve=approve or approved, choices=dict(choices), robot_state=state,
        answer_timeout=app.timeout,
    )
    app.runs.create(record)
    if hit is not None and hit.task.id is not None:
        app.library.mark_used(hit.task.id)
    if not approved:
        report.status = "waiting"
        report.error = f"the plan needs approval (errandbot runs approve {run_id})"
        app.runs.set_status(run_id, "waiting", report.error)
        report.question = app.runs.ask_approval(run_id, app.timeout)
        return report
    return execute(app, record, report, channel, transcript, robot)


def execute(app: App, record: RunRecord, report: RunReport, channel: Channel,
            transcript: Transcript | None, robot: Any) -> RunReport:
    """Run (or go on running) a stored run on ``robot``, recording as it goes; stores the
    task in the library once the run has got somewhere, if it was planned for this run."""
    from errandbot.library import StoredTask
    from errandbot.runtime import Runner

    script = record.task_script()
    images = data_dir() / "images"
    runner = Runner(robot, _LazyVision(app), app.skills, app.world, channel,
                    user_place=app.config.user_place, images_dir=images,
                    on_look=transcript.look if transcript else None,
                    journal=app.runs.journal(record.run_id),
                    placements=app.runs.placements(record.run_id))
    runner.run(script, report, dict(record.bindings))
    if report.status == "waiting":
        report.question = app.runs.question(record.run_id) or report.question
    if not record.reused and record.task_id is None and (
            report.status != "failed" or report.trace):
        task = StoredTask(instruction=record.instruction, variables=script.variables,
                          plan=list(script.plan), script=script.to_dict(), approved=True)
        record.task_id = app.library.save(task)
        app.runs.set_task(record.run_id, record.task_id)
    return report


def resume(app: App, run_id: str, channel_for: Callable[[dict[str, str]], Channel],
           transcript: Transcript | None) -> RunReport:
    """Resume a stored run where it stopped (after a crash, an answer, or an expired question)."""
    from errandbot.runs import APPROVE, FINISHED

    record = app.runs.claim(run_id)
    if record.status in FINISHED:
        return app.runs.report(record.run_id)
    report = app.runs.report(record.run_id)
    if not record.approve:
        decision = app.runs.approval(record.run_id)
        if decision is None:
            report.status = "waiting"
            report.error = f"the plan needs approval (errandbot runs approve {record.run_id})"
            app.runs.set_status(record.run_id, "waiting", report.error)
            report.question = app.runs.ask_approval(record.run_id, app.timeout)
            return report
        if decision != APPROVE:
            # Release the claim first: a run this process holds would only get a cancel request.
            app.runs.set_status(record.run_id, "waiting")
            app.runs.cancel(record.run_id)
            return app.runs.report(record.run_id)
    if transcript:
        transcript.instruction(record.instruction, record.recall)
        transcript.heading(f"Resuming run {record.run_id} at step {len(report.trace) + 1}")
    robot = app.robot(record.robot_state,
                      on_progress=transcript.progress if transcript else None)
    return execute(app, record, report, channel_for(record.choices), transcript, robot)


def _make_channel(args: argparse.Namespace, choices: dict[str, str],
                  transcript: Transcript | None) -> Channel:
    interactive = sys.stdin.isatty() and not getattr(args, "auto", False)
    if interactive and transcript is not None:
        from errandbot.channels.terminal import TerminalChannel

        return TerminalChannel(transcript, choices, approve=getattr(args, "yes", False))
    from errandbot.channels.scripted import ScriptedChannel

    return ScriptedChannel(approve=getattr(args, "yes", False), choices=choices,
                           on_event=transcript.event if transcript else None)


def cmd_run(args: argparse.Namespace) -> int:
    """``errandbot run``: one errand, end to end."""
    from rich.console import Console

    from errandbot.transcript import Transcript

    app = _app(args)
    template = Template.parse(args.instruction)
    if not args.instruction.strip():
        raise InputError("empty instruction")
    choices = _parse_choices(args.choose, template)
    console = Console(stderr=args.json, soft_wrap=True)
    transcript = None if args.json else Transcript(console, app.world)
    channel = _make_channel(args, choices, transcript)
    holder: list[RunReport] = []
    try:
        report = errand(app, args.instruction, channel, transcript, choices, reports=holder,
                        approve=args.yes, allow_partial=args.allow_partial)
    except ChoiceError:
        if args.json and holder:
            print(json.dumps(holder[0].to_dict(), ensure_ascii=False))
        raise
    return _finish(report, args.json, transcript)


def _finish(report: RunReport, as_json: bool, transcript: Transcript | None,
            extra: dict[str, Any] | None = None) -> int:
    """Print the report and return the exit code of ``run``: 0 succeeded, 4 waiting, else 1."""
    data = report.to_dict()
    if extra:
        data.update(extra)
    if as_json:
        print(json.dumps(data, ensure_ascii=False))
    elif transcript is not None:
        transcript.summary(data)
    if report.status in ("waiting", "waiting-expired"):
        if not as_json:
            q = report.question or {}
            names = ", ".join(o["item"] for o in q.get("options", []))
            print(f"run {report.run_id} is {report.status}: {report.error}; options: {names}")
        return EXIT_WAITING
    return 0 if report.status == "succeeded" else 1


def cmd_plan(args: argparse.Namespace) -> int:
    """``errandbot plan``: the checked plan only."""
    app = _app(args)
    plan = app.planner.plan(args.instruction)
    if args.json:
        print(json.dumps({"steps": plan.steps, "variables": plan.variables,
                          "not_done": [n.to_dict() for n in plan.not_done]},
                         ensure_ascii=False))
    else:
        from errandbot.channels.base import not_done_line

        for i, step in enumerate(plan.steps, 1):
            print(f"{i}. {step}")
        for item in plan.not_done:
            print(not_done_line(item))
    return 0


def cmd_compile(args: argparse.Namespace) -> int:
    """``errandbot compile``: steps to calls, without a model."""
    from errandbot.compiler import Compiler

    app = _app(args)
    calls = Compiler(app.skills, app.world).compile_all(args.steps)
    if args.json:
        print(json.dumps([c.to_dict() for c in calls]))
    else:
        for call in calls:
            print(call.skill, json.dumps(call.args, ensure_ascii=False))
    return 0


def cmd_perceive(args: argparse.Namespace) -> int:
    """``errandbot perceive``: the vision stage on one image file."""
    from PIL import Image, UnidentifiedImageError

    from errandbot.options import perceive
    from errandbot.vision.reader import ReaderVision

    app = _app(args)
    skill = app.skills.get(args.skill)
    specs = [p for p in skill.params if p.expand is not None]
    if not specs:
        raise InputError(f"skill {args.skill!r} has no parameter that is expanded on site")
    try:
        image = Image.open(args.image)
        image.load()
    except (OSError, UnidentifiedImageError) as exc:
        raise InputError(f"{args.image}: cannot read image ({exc})") from exc
    spec = specs[0].expand
    assert spec is not None
    prompt = spec.render_prompt(args.var)
    seen = perceive(app.vision, image, prompt, spec.keys, reader=ReaderVision())
    answer, options = seen.answer, seen.options
    out = {"prompt": prompt, "answer": answer.text, "options": [o.to_dict() for o in options]}
    if args.json:
        print(json.dumps(out, ensure_ascii=False))
    else:
        print(f"prompt: {prompt}\nanswer:\n{answer.text}")
        for o in options:
            print(f"- {o.item} {o.price or ''} {'' if o.verified else '(unverified)'}")
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    """``errandbot export``: the script of an instruction, recalled or planned."""
    app = _app(args)
    Template.parse(args.instruction)
    script, _ = _recall(app, args.instruction)
    if script is None:
        script = app.planner.plan(args.instruction).script()
    if args.format == "eus":
        sys.stdout.write(script.to_eus(app.skills, app.config.receiver))
    else:
        print(script.to_json())
    return 0


def cmd_library(args: argparse.Namespace) -> int:
    """``errandbot library list|show|recall|forget``."""
    app = _app(args)
    lib = app.library
    if args.action == "list":
        tasks = lib.list()
        if args.json:
            print(json.dumps([_task_dict(t) for t in tasks], ensure_ascii=False))
        else:
            for t in tasks:
                print(f"{t.id}\t{'approved' if t.approved else 'draft'}\t{t.instruction}")
        return 0
    if args.action in {"show", "forget"}:
        if not args.arg or not args.arg.isdigit():
            raise InputError(f"library {args.action} needs a task id (a number)")
        if args.action == "forget":
            lib.forget(int(args.arg))
            print(f"forgot task {args.arg}")
            return 0
        task = lib.get(int(args.arg))
        print(json.dumps(_task_dict(task), ensure_ascii=False, indent=None if args.json else 2))
        return 0
    if not args.arg:
        raise InputError("library recall needs an instruction")
    hits = lib.candidates(args.arg, k=5, places=app.places_in)
    if args.json:
        print(json.dumps([{"task_id": h.task.id, "instruction": h.task.instruction,
                           "score": round(h.score, 4), "accepted": h.accepted,
                           "reason": h.reason} for h in hits], ensure_ascii=False))
    else:
        for h in hits:
            print(f"{h.score:.3f}\t{'hit' if h.accepted else 'no'}\t{h.task.id}\t{h.reason}")
    return 0


def _task_dict(task: StoredTask) -> dict[str, Any]:
    return {"id": task.id, "instruction": task.instruction, "variables": task.variables,
            "plan": task.plan, "script": task.script, "approved": task.approved,
            "created_at": task.created_at, "uses": task.uses}


def _run_summary(app: App, record: RunRecord) -> dict[str, Any]:
    question = app.runs.question(record.run_id)
    return {"run_id": record.run_id, "status": record.status,
            "instruction": record.instruction, "created_at": record.created_at,
            "updated_at": record.updated_at, "error": record.error,
            "question": question}


def cmd_runs(args: argparse.Namespace) -> int:
    """``errandbot runs list|show|answer|approve|resume|cancel``: the durable runs."""
    from errandbot.runs import APPROVE, FINISHED

    app = _app(args)
    store = app.runs
    if args.action == "list":
        records = store.list(limit=args.limit)
        if args.json:
            print(json.dumps([_run_summary(app, r) for r in records], ensure_ascii=False))
        else:
            for r in records:
                when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(r.created_at))
                print(f"{r.run_id}\t{r.status:15}\t{when}\t{r.instruction}")
        return 0
    if not args.run_id:
        raise InputError(f"runs {args.action} needs a run id (errandbot runs list shows them)")
    if args.action == "show":
        record = store.get(args.run_id)
        data = store.report(record.run_id).to_dict()
        data["robot_log"] = store.robot_log(record.run_id)
        data["questions"] = store.questions(record.run_id)
        data["answers"] = store.answers(record.run_id)
        print(json.dumps(data, ensure_ascii=False, indent=None if args.json else 2))
        return 0
    if args.action in ("answer", "approve"):
        if args.action == "approve":
            if args.pairs:
                raise InputError("runs approve takes only a run id")
            results = [store.answer(args.run_id, None, APPROVE, args.options_hash,
                                    kind="approve")]
        else:
            if not args.pairs:
                raise InputError("runs answer needs VAR=TEXT")
            results = []
            for pair in args.pairs:
                if "=" not in pair:
                    raise InputError(f"runs answer {pair!r}: expected VAR=TEXT")
                name, text = pair.split("=", 1)
                results.append(store.answer(args.run_id, name.strip().strip("@"),
                                            text.strip(), args.options_hash))
        if args.json:
            print(json.dumps([{"outcome": a.outcome, "question_id": a.question_id,
                               "variable": a.variable, "item": a.item,
                               "message": a.message} for a in results], ensure_ascii=False))
        else:
            for a in results:
                print(a.message)
        return 0
    if args.action == "cancel":
        record = store.cancel(args.run_id)
        deadline = time.monotonic() + args.wait
        while record.status not in FINISHED and time.monotonic() < deadline:
            time.sleep(0.2)
            record = store.get(record.run_id)
        if args.json:
            print(json.dumps(_run_summary(app, record), ensure_ascii=False))
        elif record.status == "cancelled":
            print(f"run {record.run_id} cancelled")
        elif record.status in FINISHED:
            print(f"run {record.run_id} had already ended: {record.status}")
        else:
            print(f"run {record.run_id}: cancel requested; it stops at its next safe point")
        return 0
    from rich.console import Console

    from errandbot.transcript import Transcript

    console = Console(stderr=args.json, soft_wrap=True)
    transcript = None if args.json else Transcript(console, app.world)
    report = resume(app, args.run_id,
                    lambda choices: _make_channel(args, choices, transcript), transcript)
    return _finish(report, args.json, transcript)


DEMO_ERRANDS: list[tuple[str, dict[str, str]]] = [
    ("Go to the Subway and buy @food@.", {"food": "Chili Chicken"}),
    ("Go to the fridge and give me @drink@.", {"drink": "Georgia"}),
]


def cmd_demo(args: argparse.Namespace) -> int:
    """``errandbot demo``: the paper's two errands in the simulated world."""
    import tempfile
    from pathlib import Path

    from rich.console import Console

    from errandbot.transcript import Transcript

    console = Console(soft_wrap=True)
    args.yes = args.auto or not sys.stdin.isatty()
    with tempfile.TemporaryDirectory(prefix="errandbot-demo-") as tmp:
        app = _app(args)
        app.db = args.db or str(Path(tmp) / "demo.sqlite3")
        transcript = Transcript(console, app.world)
        reports = []
        for n, (instruction, choices) in enumerate(DEMO_ERRANDS, 1):
            transcript.heading(f"Errand {n}")
            channel = _make_channel(args, choices, transcript)
            report = errand(app, instruction, channel, transcript, choices, approve=args.yes)
            transcript.summary(report.to_dict())
            reports.append(report)
        ok = all(r.status == "succeeded" for r in reports)
        transcript.heading("Summary")
        for r in reports:
            console.print(f"  {r.status:10} {r.instruction}  "
                          + ", ".join(f"@{k}@={v}" for k, v in r.bindings.items()),
                          highlight=False)
    return 0 if ok else 1


def cmd_skills(args: argparse.Namespace) -> int:
    """``errandbot skills list|show NAME|check FILE``."""
    if args.action == "check":
        if not args.arg:
            raise InputError("skills check needs a file")
        from errandbot.skills import SkillLibrary

        lib = SkillLibrary.load(args.arg)
        print(f"{args.arg}: {len(lib.skills)} skills ok")
        return 0
    app = _app(args)
    if args.action == "show":
        if not args.arg:
            raise InputError("skills show needs a skill name")
        print(json.dumps(app.skills.get(args.arg).model_dump(), indent=2))
        return 0
    for skill in app.skills:
        print(f"{skill.name:10} {skill.verb:8} {skill.description}")
    return 0


def cmd_world(args: argparse.Namespace) -> int:
    """``errandbot world show|check FILE``."""
    from errandbot.places import PlaceMap

    world = PlaceMap.load(args.arg) if args.arg else _app(args).world
    if args.action == "check":
        print(f"{args.arg or world.name}: {len(world.places())} places ok")
        return 0
    for place in world.places():
        print(f"{place.symbol:45} {place.floor:3} {', '.join(place.aliases)}")
    return 0


def cmd_config(args: argparse.Namespace) -> int:
    """``errandbot config show``: the effective configuration."""
    cfg = load_config(args.config)
    print(json.dumps(masked(cfg), indent=2))
    return 0


def cmd_serve(args: argparse.Namespace) -> int:
    """``errandbot serve``: the chat page, the spatial view, the HTTP API and live events."""
    import threading

    from errandbot.web import require_web

    require_web()
    from errandbot.web.channel import Turns
    from errandbot.web.limits import RateLimiter, rates_from_env
    from errandbot.web.server import allowed_origins, bind, create_app, serve
    from errandbot.web.service import OnOneThread, Serialized, Wiring

    app = _app(args)
    settings = app.config.serve
    host = args.host if args.host is not None else settings.host
    workers = args.workers if args.workers is not None else settings.workers
    if workers < 1:
        raise InputError(f"--workers {workers}: at least 1")
    limits = RateLimiter(rates_from_env({"errands": settings.rate_errands,
                                         "answers": settings.rate_answers,
                                         "auth": settings.rate_auth}))
    sock = bind(host, args.port if args.port is not None else settings.port)
    port = int(sock.getsockname()[1])
    origins = allowed_origins(host, port, settings.allowed_origins + args.allow_origin)
    app.embedder.start()
    # Worker threads share these; the library's in-memory index is not thread-safe.
    app._library = Serialized(app.library, threading.RLock())  # type: ignore[assignment]
    # The models run on threads of their own at a lower CPU priority than answers and events;
    # a job waiting for one lends its turn at background work to another.
    turns = Turns()
    app._planner = OnOneThread(lambda: app.planner, "planner", turns)  # type: ignore[assignment]
    app._vision = OnOneThread(lambda: app.vision, "vision", turns)

    def start(run_id: str, instruction: str, channel: Channel,
              correction: tuple[str, list[str]] | None) -> RunReport:
        return errand(app, instruction, channel, None, {}, run_id=run_id,
                      confirm_recalled=True, correction=correction)

    def go_on(run_id: str, channel: Channel) -> RunReport:
        return resume(app, run_id, lambda _choices: channel, None)

    wiring = Wiring(runs=app.runs, database=app.database, world=app.world, skills=app.skills,
                    user_place=app.config.user_place or app.world.user_place,
                    images_dir=data_dir() / "images", start=start, resume=go_on)
    web = create_app(wiring, origins, limiter=limits, workers=workers, turns=turns)
    shown = f"[{host}]" if ":" in host else host
    print(f"errandbot: serving http://{shown}:{port}/ (a token: errandbot users add NAME)",
          file=sys.stderr, flush=True)
    if host not in ("127.0.0.1", "localhost", "::1"):
        print("errandbot: listening beyond this machine over plain HTTP; put TLS in front "
              "(tokens travel in every request)", file=sys.stderr, flush=True)
    serve(web, sock, log_level=args.log_level)
    return 0


def cmd_users(args: argparse.Namespace) -> int:
    """``errandbot users add|list|revoke|token|audit``: who may use ``errandbot serve``."""
    from errandbot.web.audit import AuditLog
    from errandbot.web.auth import UserStore

    app = _app(args)
    store = UserStore(app.database)
    if args.action == "list":
        found = store.list()
        if args.json:
            print(json.dumps([{"name": u.name, "created_at": u.created_at,
                               "revoked": u.revoked_at is not None} for u in found]))
        else:
            for u in found:
                print(f"{u.name}\t{'revoked' if u.revoked_at else 'active'}")
        return 0
    if args.action == "audit":
        entries = AuditLog(app.database).entries(user=args.name, limit=args.limit)
        if args.json:
            print(json.dumps([e.to_dict() for e in entries], ensure_ascii=False))
        else:
            for e in entries:
                when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(e.at))
                print(f"{when}\t{e.user or '-'}\t{e.action}\t{e.outcome}\t{e.run_id or '-'}\t"
                      + json.dumps(e.detail, ensure_ascii=False))
        return 0
    if not args.name:
        raise InputError(f"users {args.action} needs a user name")
    if args.action == "revoke":
        store.revoke(args.name)
        AuditLog(app.database).record(None, "user", outcome="revoked", name=args.name)
        print(json.dumps({"name": args.name, "revoked": True}) if args.json
              else f"user {args.name}: token revoked")
        return 0
    if args.action == "add":
        user, token = store.add(args.name)
        AuditLog(app.database).record(None, "user", outcome="added", name=user.name)
    else:
        token = store.new_token(args.name)
        AuditLog(app.database).record(None, "user", outcome="new-token", name=args.name)
    if args.json:
        print(json.dumps({"name": args.name, "token": token}))
    else:
        print(f"user {args.name}: token (shown once, stored hashed): {token}")
    return 0


def _app(args: argparse.Namespace) -> App:
    cfg = load_config(getattr(args, "config", None))
    if getattr(args, "robot", None):
        cfg.robot = args.robot
    return App(cfg, db=getattr(args, "db", None), world_name=getattr(args, "world", None),
               answer_timeout=getattr(args, "answer_timeout", None))


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = argparse.ArgumentParser(prog="errandbot", description=__doc__.splitlines()[0])
    parser.add_argument("--config", help="configuration file (TOML)")
    sub = parser.add_subparsers(dest="command", required=True)

    def add(name: str, func: Callable[[argparse.Namespace], int], help_: str,
            db: bool = False, world: bool = True, robot: bool = False) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_)
        p.set_defaults(func=func)
        if robot:
            p.add_argument("--robot", choices=ROBOTS,
                           help="robot backend (default: the configuration's, else sim)")
        if db:
            p.add_argument("--db", metavar="PATH_OR_URL",
                           help="tasks and runs: a SQLite file path or a postgresql:// URL")
        if world:
            p.add_argument("--world", help="world name (eng2) or a world YAML file")
        return p

    p = add("run", cmd_run, "run an errand", db=True, robot=True)
    p.add_argument("instruction")
    p.add_argument("--yes", action="store_true", help="approve the plan")
    p.add_argument("--allow-partial", action="store_true",
                   help="with --yes: run a plan that leaves part of the errand undone "
                        "(its not_done); without it such a plan exits 5")
    p.add_argument("--choose", action="append", default=[], metavar="VAR=TEXT")
    p.add_argument("--json", action="store_true")
    p.add_argument("--answer-timeout", type=float, metavar="SECONDS",
                   help="how long a question waits before the run is waiting-expired "
                        "(default: ERRANDBOT_ANSWER_TIMEOUT or 3600)")
    p = add("runs", cmd_runs, "durable runs: list, show, answer, approve, resume, cancel",
            db=True, robot=True)
    p.add_argument("action", choices=["list", "show", "answer", "approve", "resume", "cancel"])
    p.add_argument("run_id", nargs="?")
    p.add_argument("pairs", nargs="*", metavar="VAR=TEXT")
    p.add_argument("--json", action="store_true")
    p.add_argument("--options-hash", metavar="HASH",
                   help="answer only if the options still have this hash (runs show gives it)")
    p.add_argument("--answer-timeout", type=float, metavar="SECONDS")
    p.add_argument("--limit", type=int, default=100, help="runs list: how many")
    p.add_argument("--wait", type=float, default=10.0,
                   help="runs cancel: seconds to wait for a running run to stop")
    p.add_argument("--auto", action="store_true", help=argparse.SUPPRESS)
    p = add("plan", cmd_plan, "plan an instruction")
    p.add_argument("instruction")
    p.add_argument("--json", action="store_true")
    p = add("compile", cmd_compile, "compile plan steps to calls")
    p.add_argument("steps", nargs="+")
    p.add_argument("--json", action="store_true")
    p = add("perceive", cmd_perceive, "read options from an image")
    p.add_argument("image")
    p.add_argument("--skill", required=True)
    p.add_argument("--var", required=True)
    p.add_argument("--json", action="store_true")
    p = add("export", cmd_export, "print the script of an instruction", db=True)
    p.add_argument("instruction")
    p.add_argument("--format", choices=["eus", "json"], default="eus")
    p = add("library", cmd_library, "stored tasks", db=True)
    p.add_argument("action", choices=["list", "show", "recall", "forget"])
    p.add_argument("arg", nargs="?")
    p.add_argument("--json", action="store_true")
    p = add("demo", cmd_demo, "the paper's two errands", db=True)
    p.add_argument("--auto", action="store_true", help="script the person's answers")
    p = add("skills", cmd_skills, "the skill library", world=False)
    p.add_argument("action", choices=["list", "show", "check"])
    p.add_argument("arg", nargs="?")
    p = add("world", cmd_world, "the world model", world=True)
    p.add_argument("action", choices=["show", "check"])
    p.add_argument("arg", nargs="?")
    p = add("config", cmd_config, "the configuration", world=False)
    p.add_argument("action", choices=["show"])
    p = add("serve", cmd_serve, "the web chat and spatial view (HTTP API, WebSocket)",
            db=True, robot=True)
    p.add_argument("--host", help="address to listen on (default: serve.host, 127.0.0.1)")
    p.add_argument("--port", type=int,
                   help="port (default: serve.port, 8000; 0: any free one)")
    p.add_argument("--allow-origin", action="append", default=[], metavar="ORIGIN",
                   help="another allowed page origin (also serve.allowed_origins, "
                        "ERRANDBOT_ALLOWED_ORIGINS)")
    p.add_argument("--workers", type=int,
                   help="threads that run errands (default: serve.workers, 16)")
    p.add_argument("--log-level", default="info",
                   choices=["critical", "error", "warning", "info", "debug"])
    p.add_argument("--answer-timeout", type=float, metavar="SECONDS")
    p = add("users", cmd_users, "who may use errandbot serve: add, list, revoke, token, audit",
            db=True, world=False)
    p.add_argument("action", choices=["add", "list", "revoke", "token", "audit"])
    p.add_argument("name", nargs="?")
    p.add_argument("--json", action="store_true")
    p.add_argument("--limit", type=int, default=100, help="users audit: how many entries")
    p = sub.add_parser("sim-ros", add_help=False,
                       help="serve the simulated world as ROS nodes (errandbot sim-ros --help)")
    p.set_defaults(func=lambda _args: _sim_ros([]))
    return parser


def _sim_ros(argv: list[str]) -> int:
    """``errandbot sim-ros``: its own options and ROS remappings go to the simulator node."""
    from errandbot.robot.sim_ros import main as sim_ros_main

    return sim_ros_main(argv)


def main(argv: list[str] | None = None) -> int:
    """Entry point: run a subcommand; errors are one line on stderr with the exit code."""
    raw = sys.argv[1:] if argv is None else list(argv)
    if raw[:1] == ["sim-ros"]:
        return _sim_ros(raw[1:])
    parser = build_parser()
    args = parser.parse_args(raw)
    try:
        code: int = args.func(args)
        return code
    except ErrandError as exc:
        print(f"errandbot: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("errandbot: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
