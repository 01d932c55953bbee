"""The command line: it parses arguments, calls the errand flow or one stage, and prints.

Each stage of the flow has its own subcommand (plan, compile, perceive, export, library, run) so
that it can be run, tested and benchmarked alone; ``run`` and ``demo`` go through the errand flow
of ``errandbot.errands``, and ``runs`` answers, resumes and cancels the durable runs that ``run``
leaves in the database. The parts are built by ``errandbot.app`` from the configuration and
started only when a command needs them (the model is not loaded for ``compile``). Rejected
alternative: a click/typer app, one more dependency for what argparse does with subcommands
already.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from errandbot.app import App
from errandbot.config import ROBOTS, data_dir, load_config, masked
from errandbot.errands import approve_task, cancel, errand, local_person, recall, resume
from errandbot.errors import ChoiceError, ErrandError, InputError
from errandbot.status import FINISHED, RunStatus
from errandbot.template import USER, Template

if TYPE_CHECKING:
    # Imported where they are used, so that ``--help``, ``compile`` and a plan the parser reads
    # do not pay for SQLAlchemy, NumPy, Pillow, rich, OCR or llama.cpp (tests/test_cli_cold.py).
    from errandbot.channels.base import Channel
    from errandbot.library import StoredTask
    from errandbot.runs import RunRecord
    from errandbot.runtime import RunReport
    from errandbot.transcript import Transcript

EXIT_WAITING = 4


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
        if not text.strip():
            raise InputError(f"--choose {name}=: give the text to choose (VAR=TEXT)")
        choices[name] = text.strip()
    return choices


def _make_channel(app: App, args: argparse.Namespace, choices: dict[str, str],
                  transcript: Transcript | None) -> Channel:
    """The terminal when there is one to ask on (and not ``--auto``), else the answers given
    up front."""
    interactive = sys.stdin.isatty() and not getattr(args, "auto", False)
    name = "terminal" if interactive and transcript is not None else "scripted"
    return app.channel(name, choices, approve=getattr(args, "yes", False), transcript=transcript)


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
    channel = _make_channel(app, args, choices, transcript)
    holder: list[RunReport] = []
    try:
        report = errand(app, args.instruction, channel, transcript, choices, reports=holder,
                        approve=args.yes, allow_partial=args.allow_partial,
                        person=_person(args))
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
    if report.status in (RunStatus.WAITING, RunStatus.WAITING_EXPIRED):
        if not as_json:
            q = report.question or {}
            names = ", ".join(o["item"] for o in q.get("options", []))
            print(f"run {report.run_id} is {report.status}: {report.error}; options: {names}")
        return EXIT_WAITING
    return 0 if report.status == RunStatus.SUCCEEDED else 1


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
    script, _ = recall(app, args.instruction)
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
    from errandbot.interventions import summary as effort_summary
    from errandbot.runs import APPROVE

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
        done = store.interventions(record.run_id)
        data["interventions"] = [one.to_dict() for one in done]
        data["intervention_count"] = len(done)
        data["effort"] = effort_summary(done)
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
        record = cancel(app, args.run_id, wait=args.wait)
        if args.json:
            print(json.dumps(_run_summary(app, record), ensure_ascii=False))
        elif record.status == RunStatus.CANCELLED:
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
                    lambda choices: _make_channel(app, args, choices, transcript), transcript)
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
            channel = _make_channel(app, args, choices, transcript)
            report = errand(app, instruction, channel, transcript, choices, approve=args.yes)
            transcript.summary(report.to_dict())
            reports.append(report)
        ok = all(r.status == RunStatus.SUCCEEDED for r in reports)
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
    from errandbot.web import require_web

    require_web()
    from errandbot.web.channel import Turns
    from errandbot.web.limits import RateLimiter, rates_from_env
    from errandbot.web.server import allowed_origins, bind, create_app, serve
    from errandbot.web.service import Wiring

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
    turns = Turns()
    app.share_between_threads(turns)
    wiring = Wiring(app=app, user_place=app.config.user_place or app.world.user_place,
                    images_dir=data_dir() / "images")
    web = create_app(wiring, origins, limiter=limits, workers=workers, turns=turns,
                     max_body=settings.max_body, plan_budget=settings.plan_budget,
                     grace=settings.grace)
    shown = f"[{host}]" if ":" in host else host
    print(f"errandbot: serving http://{shown}:{port}/ (a token: errandbot users add NAME)",
          file=sys.stderr, flush=True)
    if host not in ("127.0.0.1", "localhost", "::1"):
        print("errandbot: listening beyond this machine over plain HTTP; put TLS in front "
              "(tokens travel in every request)", file=sys.stderr, flush=True)
    serve(web, sock, log_level=args.log_level, forwarded_allow_ips=settings.forwarded_allow_ips)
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
    if args.assistant and args.action != "token":
        raise InputError(f"users {args.action} --assistant: --assistant goes with "
                         f"users token {args.name} --assistant")
    kind = "assistant" if args.assistant else "person"
    if args.action == "add":
        user, token = store.add(args.name)
        AuditLog(app.database).record(None, "user", outcome="added", name=user.name)
    else:
        token = store.new_token(args.name, kind)
        AuditLog(app.database).record(None, "user", outcome="new-token", name=args.name,
                                      kind=kind)
    if args.json:
        print(json.dumps({"name": args.name, "token": token, "kind": kind}))
    else:
        what = "assistant token (only for /api/mcp/)" if args.assistant else "token"
        print(f"user {args.name}: {what} (shown once, stored hashed): {token}")
    return 0


def _person(args: argparse.Namespace) -> str:
    person = getattr(args, "person", None)
    if person is not None and not person.strip():
        raise InputError("--person '': give the person's name")
    return person.strip() if person else local_person()


def _task_id(value: str | None, what: str) -> int:
    if not value or not value.isdigit():
        raise InputError(f"{what} needs a task id (a number; errandbot library list shows them)")
    return int(value)


def cmd_approvals(args: argparse.Namespace) -> int:
    """``errandbot approvals list|add|revoke``: standing approvals of stored tasks."""
    from errandbot.approvals import Approvals

    app = _app(args)
    approvals = Approvals(app.database)
    person = _person(args)
    if args.action == "add":
        if args.max_price is not None and not (math.isfinite(args.max_price)
                                               and args.max_price > 0):
            raise InputError(f"--max-price {args.max_price}: a price above 0")
        found = approve_task(app, person, _task_id(args.arg, "approvals add"), args.max_price)
        shown = [found]
    elif args.action == "revoke":
        if not args.arg or not args.arg.isdigit():
            raise InputError("approvals revoke needs an approval id (approvals list shows them)")
        shown = [approvals.revoke(int(args.arg), person)]
    else:
        shown = approvals.list(None if args.all else person)
    if args.json:
        print(json.dumps([a.to_dict() for a in shown], ensure_ascii=False))
        return 0
    for a in shown:
        limit = f"up to {a.max_price:g}" if a.max_price is not None else "no price limit"
        state = "revoked" if a.revoked_at is not None else "active"
        print(f"{a.id}	{a.person}	task {a.task_id}	{state}	{limit}	"
              f"{', '.join(a.skills)}	{', '.join(a.places)}")
    return 0


def cmd_usual(args: argparse.Namespace) -> int:
    """``errandbot usual list|skip|ask``: the person's usual choices and skip-choice."""
    from errandbot.usual import Usuals

    app = _app(args)
    usuals = Usuals(app.database)
    person = _person(args)
    if args.action in ("skip", "ask"):
        task_id = _task_id(args.arg, f"usual {args.action}")
        app.library.get(task_id)
        usuals.set_skip(person, task_id, args.action == "skip")
        print(f"task {task_id}: " + ("the usual is chosen unasked when it is on the menu"
                                     if args.action == "skip" else "the choice is asked"))
        return 0
    found = usuals.list(person)
    if args.json:
        print(json.dumps([u.to_dict() for u in found], ensure_ascii=False))
        return 0
    for u in found:
        print(f"task {u.task_id}	@{u.variable}@	{u.item}	{u.times} times	"
              f"{'skip' if u.skip else 'ask'}")
    return 0


def cmd_mcp(args: argparse.Namespace) -> int:
    """``errandbot mcp``: the MCP server over stdio, for the person's assistant."""
    from errandbot.mcp_server import serve_stdio

    return serve_stdio(_app(args), _person(args))


def _app(args: argparse.Namespace) -> App:
    db, timeout = getattr(args, "db", None), getattr(args, "answer_timeout", None)
    if db is not None and not db.strip():
        raise InputError("--db '': give a SQLite file path or a postgresql:// URL")
    if timeout is not None and not (math.isfinite(timeout) and timeout > 0):
        raise InputError(f"--answer-timeout {timeout}: a number of seconds above 0")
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
    p.add_argument("--person", help="who sends it (default: ERRANDBOT_PERSON or the login)")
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
    p = add("approvals", cmd_approvals, "standing approvals of stored tasks: list, add, revoke",
            db=True)
    p.add_argument("action", choices=["list", "add", "revoke"])
    p.add_argument("arg", nargs="?", metavar="ID", help="add: a task id; revoke: an approval id")
    p.add_argument("--max-price", type=float, metavar="PRICE",
                   help="add: the highest price it may buy at")
    p.add_argument("--person", help="whose approvals (default: ERRANDBOT_PERSON or the login)")
    p.add_argument("--all", action="store_true", help="list: everyone's")
    p.add_argument("--json", action="store_true")
    p = add("usual", cmd_usual, "the person's usual choices: list, skip TASK, ask TASK", db=True)
    p.add_argument("action", choices=["list", "skip", "ask"])
    p.add_argument("arg", nargs="?", metavar="TASK")
    p.add_argument("--person", help="whose (default: ERRANDBOT_PERSON or the login)")
    p.add_argument("--json", action="store_true")
    p = add("mcp", cmd_mcp, "errands from an assistant: the MCP server over stdio", db=True,
            robot=True)
    p.add_argument("--person", help="whose assistant (default: ERRANDBOT_PERSON or the login)")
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
    p.add_argument("--assistant", action="store_true",
                   help="users token: a token for the person's assistant, good only for the "
                        "MCP tools at /api/mcp/")
    p = sub.add_parser("sim-ros", add_help=False,
                       help="serve the simulated world as ROS nodes (errandbot sim-ros --help)")
    p.set_defaults(func=lambda _args: _sim_ros([]))
    p = sub.add_parser("sim-ros2", add_help=False,
                       help="serve the simulated world as ROS 2 nodes (errandbot sim-ros2 --help)")
    p.set_defaults(func=lambda _args: _sim_ros2([]))
    return parser


def _sim_ros(argv: list[str]) -> int:
    """``errandbot sim-ros``: its own options and ROS remappings go to the simulator node."""
    from errandbot.robot.sim_ros import main as sim_ros_main

    return sim_ros_main(argv)


def _sim_ros2(argv: list[str]) -> int:
    """``errandbot sim-ros2``: its own options go to the simulator node."""
    from errandbot.robot.sim_ros2 import main as sim_ros2_main

    return sim_ros2_main(argv)


def main(argv: list[str] | None = None) -> int:
    """Entry point: run a subcommand; errors are one line on stderr with the exit code."""
    raw = sys.argv[1:] if argv is None else list(argv)
    for arg in raw:
        try:
            arg.encode("utf-8")
        except UnicodeEncodeError:  # bytes that are not UTF-8 (Python keeps them as surrogates)
            shown = arg.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
            print(f"errandbot: argument '{shown[:80]}' is not UTF-8 text", file=sys.stderr)
            return 2
    if raw[:1] == ["sim-ros"]:
        return _sim_ros(raw[1:])
    if raw[:1] == ["sim-ros2"]:
        return _sim_ros2(raw[1:])
    parser = build_parser()
    args = parser.parse_args(raw)
    from errandbot.redact import mask_logs

    mask_logs()  # no URL password in any log line either
    try:
        code: int = args.func(args)
        return code
    except ErrandError as exc:
        from errandbot.redact import redacted

        print(f"errandbot: {redacted(str(exc))}", file=sys.stderr)  # no password of a URL
        return exc.exit_code
    except KeyboardInterrupt:
        print("errandbot: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
