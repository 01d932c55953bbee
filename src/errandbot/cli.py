"""The command line, and the only place that wires the parts together from configuration.

Each stage of the flow has its own subcommand (plan, compile, perceive, export, library, run) so
that it can be run, tested and benchmarked alone; ``run`` and ``demo`` chain them. Backends are
created here by name from the configuration and started only when a command needs them (the
model is not loaded for ``compile``). Rejected alternative: a click/typer app, one more
dependency for what argparse does with subcommands already.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rich.console import Console

from errandbot.channels.base import Channel, Decision
from errandbot.channels.scripted import ScriptedChannel
from errandbot.config import Config, data_dir, default_db, load_config
from errandbot.errors import ChoiceError, ErrandError, InputError
from errandbot.library import RecallHit, StoredTask, TaskLibrary, rename_script
from errandbot.places import PlaceMap
from errandbot.planner.checker import Plan, Planner
from errandbot.runtime import Runner, RunReport
from errandbot.script import TaskScript
from errandbot.skills import SkillLibrary
from errandbot.template import USER, Template
from errandbot.transcript import Transcript

EXIT_WAITING = 4


@dataclass
class App:
    """The parts of errandbot, built from configuration and started lazily."""

    config: Config
    db: str | None = None
    world_name: str | None = None
    _world: PlaceMap | None = None
    _skills: SkillLibrary | None = None
    _planner: Planner | None = None
    _library: TaskLibrary | None = None
    _vision: Any = None
    _embedder: Any = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def world(self) -> PlaceMap:
        """The world model."""
        if self._world is None:
            self._world = PlaceMap.named(self.world_name or self.config.world)
        return self._world

    @property
    def skills(self) -> SkillLibrary:
        """The skill library."""
        if self._skills is None:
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
    def library(self) -> TaskLibrary:
        """The task library (SQLite file)."""
        if self._library is None:
            path = self.db or self.config.db or str(default_db())
            if "://" in path:
                raise InputError(f"database URL {path!r} is not supported yet; give a file path")
            self._library = TaskLibrary(path, self.embedder)
            self._library.open()
        return self._library

    @property
    def planner(self) -> Planner:
        """The checked planner over the configured backend."""
        if self._planner is None:
            from errandbot.planner.local import LocalModel, LocalPlanner

            backend = LocalPlanner(LocalModel(self.config.planner.model_path,
                                              n_ctx=self.config.planner.n_ctx))
            backend.start()
            self._planner = Planner(backend, self.skills, self.world, examples=self._examples)
        return self._planner

    @property
    def vision(self) -> Any:
        """The configured vision backend, started."""
        if self._vision is None:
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

    def robot(self) -> Any:
        """A fresh simulated robot at the world's start."""
        from errandbot.robot.sim import SimRobot

        robot = SimRobot(self.world)
        robot.connect()
        return robot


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
    hit = app.library.recall(instruction, places=app.places_in)
    if hit is None:
        return None, None
    data = rename_script(hit.task.script, hit.renames)
    data["instruction"] = instruction
    return TaskScript.from_dict(data), hit


def plan_and_confirm(app: App, instruction: str, channel: Channel,
                     transcript: Transcript | None) -> tuple[TaskScript, Plan]:
    """Plan, show, and loop on the person's corrections until approved or rejected."""
    plan = app.planner.plan(instruction)
    while True:
        script = plan.script()
        eus = script.to_eus(app.skills, app.config.receiver)
        if transcript:
            transcript.plan(plan.steps, plan.attempts)
            transcript.eus(eus)
        decision: Decision = channel.confirm(instruction, plan.steps, eus)
        if decision.action == "approve":
            return script, plan
        if decision.action == "reject":
            raise InputError("plan rejected; nothing was stored and the robot did not move")
        plan = app.planner.plan(instruction, correction=decision.text, previous=plan.steps)


def errand(app: App, instruction: str, channel: Channel, transcript: Transcript | None,
           choices: dict[str, str], robot: Any | None = None,
           reports: list[RunReport] | None = None) -> RunReport:
    """One errand: recall or plan, confirm, run, store. The caller handles exit codes."""
    if not instruction.strip():
        raise InputError("empty instruction")
    Template.parse(instruction)
    script, hit = _recall(app, instruction)
    recall_info = None
    if script is not None and hit is not None:
        recall_info = {"task_id": hit.task.id, "score": round(hit.score, 3), "reason": hit.reason}
        if transcript:
            transcript.instruction(instruction, recall_info)
            transcript.plan(script.plan)
            transcript.eus(script.to_eus(app.skills, app.config.receiver))
    else:
        if transcript:
            transcript.instruction(instruction)
        script, _ = plan_and_confirm(app, instruction, channel, transcript)
    robot = robot if robot is not None else app.robot()
    images = data_dir() / "images"
    runner = Runner(robot, app.vision, app.skills, app.world, channel,
                    user_place=app.config.user_place,
                    images_dir=images, on_look=transcript.look if transcript else None)
    report = RunReport(run_id=os.urandom(6).hex(), instruction=instruction,
                       reused=hit is not None, plan=list(script.plan),
                       script=[c.to_dict() for c in script.calls], recall=recall_info)
    bindings = {USER: choices[USER]} if USER in choices else {}
    if reports is not None:
        reports.append(report)
    runner.run(script, report, bindings)
    if hit is not None and hit.task.id is not None:
        app.library.mark_used(hit.task.id)
    elif report.status != "failed" or report.trace:
        app.library.save(StoredTask(instruction=instruction, variables=script.variables,
                                    plan=list(script.plan), script=script.to_dict(),
                                    approved=True))
    return report


def _make_channel(args: argparse.Namespace, choices: dict[str, str],
                  transcript: Transcript | None) -> Channel:
    interactive = sys.stdin.isatty() and not getattr(args, "auto", False)
    if interactive and transcript is not None:
        from errandbot.channels.terminal import TerminalChannel

        return TerminalChannel(transcript, choices, approve=getattr(args, "yes", False))
    return ScriptedChannel(approve=getattr(args, "yes", False), choices=choices,
                           on_event=transcript.event if transcript else None)


def cmd_run(args: argparse.Namespace) -> int:
    """``errandbot run``: one errand, end to end."""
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
        report = errand(app, args.instruction, channel, transcript, choices, reports=holder)
    except ChoiceError:
        if args.json and holder:
            print(json.dumps(holder[0].to_dict(), ensure_ascii=False))
        raise
    data = report.to_dict()
    if args.json:
        print(json.dumps(data, ensure_ascii=False))
    else:
        assert transcript is not None
        transcript.summary(data)
    if report.status == "waiting":
        if not args.json:
            q = report.question or {}
            names = ", ".join(o["item"] for o in q.get("options", []))
            print(f"run {report.run_id} is waiting: {report.error}; options: {names}")
        return EXIT_WAITING
    return 0 if report.status == "succeeded" else 1


def cmd_plan(args: argparse.Namespace) -> int:
    """``errandbot plan``: the checked plan only."""
    app = _app(args)
    plan = app.planner.plan(args.instruction)
    if args.json:
        print(json.dumps({"steps": plan.steps, "variables": plan.variables}))
    else:
        for i, step in enumerate(plan.steps, 1):
            print(f"{i}. {step}")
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

    from errandbot.options import format_options, verify_options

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
    answer = app.vision.ask(image, prompt)
    options = verify_options(format_options(answer, spec.keys), answer.boxes)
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


DEMO_ERRANDS: list[tuple[str, dict[str, str]]] = [
    ("Go to the Subway and buy @food@.", {"food": "Chili Chicken"}),
    ("Go to the fridge and give me @drink@.", {"drink": "Georgia"}),
]


def cmd_demo(args: argparse.Namespace) -> int:
    """``errandbot demo``: the paper's two errands in the simulated world."""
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
            report = errand(app, instruction, channel, transcript, choices)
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
    print(json.dumps(cfg.to_dict(), indent=2))
    return 0


def _app(args: argparse.Namespace) -> App:
    cfg = load_config(getattr(args, "config", None))
    return App(cfg, db=getattr(args, "db", None), world_name=getattr(args, "world", None))


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = argparse.ArgumentParser(prog="errandbot", description=__doc__.splitlines()[0])
    parser.add_argument("--config", help="configuration file (TOML)")
    sub = parser.add_subparsers(dest="command", required=True)

    def add(name: str, func: Callable[[argparse.Namespace], int], help_: str,
            db: bool = False, world: bool = True) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_)
        p.set_defaults(func=func)
        if db:
            p.add_argument("--db", help="task library: a SQLite file path")
        if world:
            p.add_argument("--world", help="world name (eng2) or a world YAML file")
        return p

    p = add("run", cmd_run, "run an errand", db=True)
    p.add_argument("instruction")
    p.add_argument("--yes", action="store_true", help="approve the plan")
    p.add_argument("--choose", action="append", default=[], metavar="VAR=TEXT")
    p.add_argument("--json", action="store_true")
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
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point: run a subcommand; errors are one line on stderr with the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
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
