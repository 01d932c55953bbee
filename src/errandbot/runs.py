"""Durable runs: the run, its steps, the questions put to the person and every answer received.

A run lives in the database from the moment the robot may act until it ends, so that a process
can die at any point and ``errandbot runs resume`` carries on where the database says it was:
finished steps are not run again, an unfinished step is re-issued with the same idempotency key
(the robot backend replays an action it already did), stored options and answers are reused, and
the simulated world comes back from the robot state stored after its last action.

A question is stored with its options and a hash of them. An answer is checked against the
question it is for (still pending, same options, among the options) inside one write
transaction, and whatever the outcome it is written to ``answers``; the caller tells the person
only after the commit. A second identical answer is a duplicate and changes nothing; a question
not answered within the run's answer timeout expires, the run becomes ``waiting-expired`` with
the robot idle, and ``resume`` asks again.

Design decision: one row per step and per question, updated in place, plus an append-only
answers log. Rejected alternative: an event log replayed into state on every read, which would
make "what is pending now" a fold over history for every ``runs list``.
"""

from __future__ import annotations

import builtins
import hashlib
import json
import os
import time
import uuid
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from sqlalchemy import Connection, insert, select, update

from errandbot import interventions as effort
from errandbot.channels.base import Question
from errandbot.errors import ChoiceError, InputError
from errandbot.options import Option, match_option, resolve_nothing_found, takes_typed_value
from errandbot.runtime import RunReport, TraceEntry
from errandbot.script import Call, TaskScript
from errandbot.status import FINISHED, WAITING, RunStatus
from errandbot.store import Database, owner_id
from errandbot.store.models import (
    answers,
    placements,
    questions,
    run_steps,
    runs,
    users,
    web_runs,
)

DEFAULT_ANSWER_TIMEOUT = 3600.0
"""Seconds a question stays open before the run becomes ``waiting-expired``."""

ANSWER_TIMEOUT_ENV = "ERRANDBOT_ANSWER_TIMEOUT"
"""Environment variable overriding ``DEFAULT_ANSWER_TIMEOUT`` (seconds)."""

APPROVE = "approve"
REJECT = "reject"


class AnswerRejected(InputError):
    """An answer that cannot be applied: no such question, no longer pending, options changed."""


def answer_timeout(value: float | str | None = None) -> float:
    """The answer timeout in seconds: ``value``, else ``ERRANDBOT_ANSWER_TIMEOUT``, else 1 hour."""
    raw = value if value is not None else os.environ.get(ANSWER_TIMEOUT_ENV)
    if raw is None or raw == "":
        return DEFAULT_ANSWER_TIMEOUT
    try:
        seconds = float(raw)
    except ValueError:
        raise InputError(f"answer timeout {raw!r}: expected seconds, e.g. 600") from None
    if seconds <= 0:
        raise InputError(f"answer timeout {raw!r}: must be more than 0 seconds")
    return seconds


def options_hash(options: builtins.list[dict[str, Any]]) -> str:
    """A short hash of what the person is offered (item, price, description of each option)."""
    canon = [[o.get("item"), o.get("price"), o.get("description")] for o in options]
    return hashlib.sha256(json.dumps(canon, ensure_ascii=False).encode()).hexdigest()[:16]


def plan_options(script: dict[str, Any]) -> builtins.list[dict[str, Any]]:
    """The two options of a plan-approval question; their hash covers the plan and calls."""
    detail = json.dumps({"plan": script.get("plan"), "calls": script.get("calls")},
                        ensure_ascii=False, sort_keys=True)
    return [{"item": APPROVE, "price": None, "description": detail},
            {"item": REJECT, "price": None, "description": None}]


def _alive(owner: str | None) -> bool:
    """Whether the process ``host:pid`` that owns a run is still running (other hosts: assumed)."""
    if not owner:
        return False
    host, _, pid = owner.rpartition(":")
    if host != os.uname().nodename:
        return True
    if not pid.isdigit():
        return False
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True


@dataclass
class RunRecord:
    """One run as stored."""

    run_id: str
    instruction: str
    status: RunStatus
    script: dict[str, Any]
    world: str
    reused: bool = False
    task_id: int | None = None
    recall: dict[str, Any] | None = None
    bindings: dict[str, str] = field(default_factory=dict)
    options: dict[str, builtins.list[dict[str, Any]]] = field(default_factory=dict)
    looks: builtins.list[dict[str, Any]] = field(default_factory=list)
    approve: bool = False
    choices: dict[str, str] = field(default_factory=dict)
    error: str | None = None
    robot_state: dict[str, Any] | None = None
    owner: str | None = None
    cancel_requested: bool = False
    answer_timeout: float = DEFAULT_ANSWER_TIMEOUT
    created_at: float = 0.0
    updated_at: float = 0.0
    person: str | None = None
    """Who sent the errand (standing approvals and the usual are theirs)."""
    sent_at: float | None = None
    """When the errand was sent (before planning), for the person's waiting time."""

    def task_script(self) -> TaskScript:
        """The run's script as a ``TaskScript``."""
        return TaskScript.from_dict(self.script)


@dataclass(frozen=True)
class RunState:
    """Where a run stands, without the rest of its record (for lists of many runs)."""

    status: RunStatus
    error: str | None
    updated_at: float


_BATCH = 500
"""Run ids per query in ``RunStore.statuses`` (below every database's parameter limit)."""


@dataclass
class AnswerResult:
    """What became of an answer: ``applied`` or ``duplicate`` (already applied, nothing done)."""

    outcome: str
    question_id: str
    variable: str | None
    item: str
    message: str


def _load(value: str | None, default: Any) -> Any:
    return json.loads(value) if value else default


def _record(row: Any) -> RunRecord:
    return RunRecord(
        run_id=row.run_id, instruction=row.instruction, status=RunStatus(row.status),
        script=json.loads(row.script), world=row.world, reused=bool(row.reused),
        task_id=row.task_id, recall=_load(row.recall, None),
        bindings=_load(row.bindings, {}), options=_load(row.options, {}),
        looks=_load(row.looks, []), approve=bool(row.approve), choices=_load(row.choices, {}),
        error=row.error, robot_state=_load(row.robot_state, None), owner=row.owner,
        cancel_requested=bool(row.cancel_requested), answer_timeout=float(row.answer_timeout),
        created_at=float(row.created_at), updated_at=float(row.updated_at),
        person=row.person, sent_at=float(row.sent_at) if row.sent_at is not None else None,
    )


def _question_dict(row: Any) -> dict[str, Any]:
    options = json.loads(row.options)
    return {
        "id": row.id, "kind": row.kind, "variable": row.variable, "step": row.step,
        "prompt": row.prompt, "options": options,
        "options_hash": row.options_hash, "image": row.image, "status": row.status,
        "asked_at": row.asked_at, "expires_at": row.expires_at,
        "typed": takes_typed_value(options),
    }


def _item_for(options: builtins.list[Option], text: str) -> str:
    """The item an answer ``text`` picks: an option (``match_option``), or, for the question
    of a look that found nothing, a control named exactly or a checked typed value."""
    if takes_typed_value(options):
        return resolve_nothing_found(options, text)[1]
    return match_option(options, text).item


class RunStore:
    """The runs in one database."""

    def __init__(self, db: Database, clock: Callable[[], float] = time.time) -> None:
        """Use ``db`` (opened on first use); ``clock`` gives the time (seconds since the epoch)
        every record is stamped with and every question expires by."""
        self.db = db
        self.clock = clock

    # ------------------------------------------------------------------ create and read

    def create(self, record: RunRecord, approval_timeout: float | None = None) -> RunRecord:
        """Store a new run (status as given, owner: this process) and return it; with
        ``approval_timeout``, its plan-approval question too, in the same transaction, so that
        no reader sees a waiting run with nothing to answer."""
        now = self.clock()
        record.created_at = record.updated_at = now
        if record.status == RunStatus.RUNNING:
            record.owner = owner_id()
        with self.db.write() as conn:
            conn.execute(insert(runs).values(
                run_id=record.run_id, instruction=record.instruction, status=record.status,
                task_id=record.task_id, reused=record.reused,
                recall=json.dumps(record.recall) if record.recall is not None else None,
                script=json.dumps(record.script), bindings=json.dumps(record.bindings),
                options=json.dumps(record.options), looks=json.dumps(record.looks),
                approve=record.approve, choices=json.dumps(record.choices), error=record.error,
                world=record.world,
                robot_state=json.dumps(record.robot_state) if record.robot_state else None,
                owner=record.owner, cancel_requested=False,
                answer_timeout=record.answer_timeout, created_at=now, updated_at=now,
                person=record.person, sent_at=record.sent_at,
            ))
            if approval_timeout is not None:
                self._put_approval(conn, record.run_id, record.script, approval_timeout)
        return record

    def interventions(self, run_id: str) -> builtins.list[effort.Intervention]:
        """Every action the person took for the run, oldest first."""
        with self.db.read() as conn:
            return effort.of_run(conn, run_id)

    def record_interventions(self, run_id: str,
                             done: Iterable[effort.Intervention]) -> None:
        """Store actions the person took before the run was stored (a plan approved, corrected
        or rejected while it was planned), with their own times."""
        with self.db.write() as conn:
            for one in done:
                effort.add(conn, run_id, one.kind, one.source, one.asked_at, one.at,
                           one.question_id, one.variable, one.item, waited=one.waited)

    def _resolve(self, conn: Connection, run_id: str) -> str:
        """The full id of ``run_id`` (or of the one run whose id starts with it)."""
        if conn.execute(select(runs.c.run_id).where(runs.c.run_id == run_id)).first():
            return run_id
        if len(run_id) >= 4:
            found = conn.execute(select(runs.c.run_id)
                                 .where(runs.c.run_id.startswith(run_id, autoescape=True))
                                 .limit(2)).scalars().all()
            if len(found) == 1:
                return str(found[0])
        raise InputError(f"no run with id {run_id!r} (errandbot runs list shows them)")

    def _expire(self, conn: Connection, run_id: str | None = None) -> None:
        """Expire the pending questions whose time is up, and their runs."""
        now = self.clock()
        query = select(questions.c.id, questions.c.run_id).where(
            questions.c.status == "pending", questions.c.expires_at.is_not(None),
            questions.c.expires_at < now)
        if run_id is not None:
            query = query.where(questions.c.run_id == run_id)
        due = conn.execute(query).all()
        for qid, rid in due:
            conn.execute(update(questions).where(questions.c.id == qid).values(status="expired"))
            conn.execute(update(runs).where(runs.c.run_id == rid,
                                            runs.c.status == RunStatus.WAITING)
                         .values(status=RunStatus.WAITING_EXPIRED, updated_at=now,
                                 error="the question was not answered in time; the robot is"
                                       " idle (errandbot runs resume asks again)"))

    def _due(self, conn: Connection, run_id: str | None = None) -> bool:
        """Whether a pending question (of ``run_id``, or of any run) is past its time."""
        query = select(questions.c.id).where(
            questions.c.status == "pending", questions.c.expires_at.is_not(None),
            questions.c.expires_at < self.clock())
        if run_id is not None:
            query = query.where(questions.c.run_id == run_id)
        return conn.execute(query.limit(1)).first() is not None

    def _has_due(self, run_id: str | None = None) -> bool:
        with self.db.read() as conn:
            return self._due(conn, run_id)

    def expire_due(self, run_id: str | None = None) -> None:
        """Move runs whose question timed out to ``waiting-expired`` (cheap when none did)."""
        if self._has_due(run_id):
            with self.db.write() as conn:
                self._expire(conn, run_id)

    def get(self, run_id: str) -> RunRecord:
        """The run ``run_id`` (a unique prefix will do); ``InputError`` when there is none."""
        with self.db.read() as conn:
            full = self._resolve(conn, run_id)
            if not self._due(conn, full):
                return _record(conn.execute(select(runs).where(runs.c.run_id == full)).one())
        self.expire_due(full)
        with self.db.read() as conn:
            row = conn.execute(select(runs).where(runs.c.run_id == full)).one()
        return _record(row)

    def list(self, limit: int = 100) -> builtins.list[RunRecord]:
        """The newest runs first."""
        self.expire_due()
        with self.db.read() as conn:
            rows = conn.execute(select(runs).order_by(runs.c.created_at.desc(),
                                                      runs.c.run_id).limit(limit)).all()
        return [_record(r) for r in rows]

    def question(self, run_id: str) -> dict[str, Any] | None:
        """The run's open question (pending, or expired while the run waits), if any."""
        with self.db.read() as conn:
            return self._question(conn, run_id)

    @staticmethod
    def _question(conn: Connection, run_id: str) -> dict[str, Any] | None:
        row = conn.execute(
            select(questions).where(questions.c.run_id == run_id,
                                    questions.c.status.in_(("pending", "expired")))
            .order_by(questions.c.asked_at.desc()).limit(1)).first()
        status = conn.execute(select(runs.c.status).where(runs.c.run_id == run_id)).scalar()
        if row is None or status not in WAITING | {RunStatus.RUNNING}:
            return None
        if row.status == "expired" and status != RunStatus.WAITING_EXPIRED:
            return None
        return _question_dict(row)

    def questions(self, run_id: str) -> builtins.list[dict[str, Any]]:
        """Every question of the run, oldest first, with its answer."""
        with self.db.read() as conn:
            rows = conn.execute(select(questions).where(questions.c.run_id == run_id)
                                .order_by(questions.c.asked_at)).all()
        return [{**_question_dict(r), "answer": r.answer, "item": r.item,
                 "answered_at": r.answered_at} for r in rows]

    def answers(self, run_id: str) -> builtins.list[dict[str, Any]]:
        """Every answer received for the run, in order, with what became of it."""
        with self.db.read() as conn:
            rows = conn.execute(select(answers).where(answers.c.run_id == run_id)
                                .order_by(answers.c.id)).all()
        return [{"question_id": r.question_id, "variable": r.variable, "text": r.text,
                 "source": r.source, "outcome": r.outcome, "message": r.message,
                 "received_at": r.received_at} for r in rows]

    def report(self, run_id: str) -> RunReport:
        """The run's report, in the shape of ``errandbot run --json``, from what is stored."""
        record = self.get(run_id)
        with self.db.read() as conn:
            steps = conn.execute(select(run_steps).where(run_steps.c.run_id == record.run_id)
                                 .order_by(run_steps.c.idx)).all()
            question = self._question(conn, record.run_id)
        trace = [TraceEntry(s.skill, json.loads(s.args), s.status, json.loads(s.detail))
                 for s in steps if s.status in ("done", "failed", "skipped")]
        script = record.script
        report = RunReport(
            run_id=record.run_id, instruction=record.instruction, reused=record.reused,
            plan=list(script.get("plan", [])),
            script=[{"skill": c["skill"], "args": dict(c.get("args", {}))}
                    for c in script.get("calls", [])],
            options=RunReport.options_from(record.options), bindings=record.bindings, trace=trace,
            status=record.status, error=record.error, recall=record.recall,
            looks=record.looks,
            not_done=[{"text": str(n.get("text", "")), "reason": str(n.get("reason", ""))}
                      for n in script.get("not_done") or []],
        )
        report.question = question
        return report

    def placements(self, run_id: str) -> dict[str, dict[str, Any]]:
        """Where the person placed each chosen object of the run (variable -> frame, x, y, z,
        yaw and the item), the latest placement of each variable."""
        with self.db.read() as conn:
            rows = conn.execute(select(placements).where(placements.c.run_id == run_id)
                                .order_by(placements.c.id)).all()
        return {r.variable: {"frame": r.frame, "x": r.x, "y": r.y, "z": r.z, "yaw": r.yaw,
                             "item": r.item} for r in rows}

    def web_owner(self, run_id: str | None) -> str | None:
        """The name of the web server's person who owns the run ``run_id``, if any."""
        if run_id is None:
            return None
        with self.db.read() as conn:
            name = conn.execute(select(users.c.name).join(
                web_runs, web_runs.c.user_id == users.c.id)
                .where(web_runs.c.run_id == run_id)).scalar()
        return str(name) if name is not None else None

    def exists(self, run_id: str) -> bool:
        """Whether a run with exactly this id is stored."""
        with self.db.read() as conn:
            return conn.execute(select(runs.c.run_id).where(runs.c.run_id == run_id)).first() \
                is not None

    def statuses(self, run_ids: Iterable[str]) -> dict[str, RunState]:
        """Status, error and last change of each stored run among ``run_ids`` (those not
        stored are left out), read in batches."""
        ids = builtins.list(dict.fromkeys(run_ids))
        found: dict[str, RunState] = {}
        with self.db.read() as conn:
            for start in range(0, len(ids), _BATCH):
                rows = conn.execute(
                    select(runs.c.run_id, runs.c.status, runs.c.error, runs.c.updated_at)
                    .where(runs.c.run_id.in_(ids[start:start + _BATCH]))).all()
                for r in rows:
                    found[r.run_id] = RunState(RunStatus(r.status), r.error, float(r.updated_at))
        return found

    def ids_with_status(self, statuses: Iterable[str]) -> builtins.list[str]:
        """The ids of the runs whose status is one of ``statuses``."""
        with self.db.read() as conn:
            return builtins.list(conn.execute(
                select(runs.c.run_id).where(runs.c.status.in_(builtins.list(statuses))))
                .scalars())

    def place(self, run_id: str, question_id: str, variable: str, item: str, frame: str,
              x: float, y: float, z: float, yaw: float, user_id: int) -> float:
        """Store where the person placed the chosen ``item`` (metres and degrees in
        ``frame``); returns when."""
        now = self.clock()
        with self.db.write() as conn:
            conn.execute(insert(placements).values(
                run_id=run_id, question_id=question_id, variable=variable, item=item,
                frame=frame, x=x, y=y, z=z, yaw=yaw, user_id=user_id, placed_at=now))
            asked = conn.execute(select(questions.c.asked_at)
                                 .where(questions.c.id == question_id)).scalar()
            effort.add(conn, run_id, "place", "web", float(asked) if asked else now, now,
                       question_id, variable, item)
        return now

    def placement_log(self, run_id: str) -> builtins.list[dict[str, Any]]:
        """Every pose placed for the run, oldest first (``placements`` keeps the latest)."""
        with self.db.read() as conn:
            rows = conn.execute(select(placements).where(placements.c.run_id == run_id)
                                .order_by(placements.c.id)).all()
        return [{"variable": r.variable, "item": r.item, "frame": r.frame, "x": r.x, "y": r.y,
                 "z": r.z, "yaw": r.yaw, "placed_at": r.placed_at} for r in rows]

    def robot_log(self, run_id: str) -> builtins.list[dict[str, Any]]:
        """The actions the robot backend carried out, from its stored log (with their keys)."""
        state = self.get(run_id).robot_state or {}
        log: builtins.list[dict[str, Any]] = list(state.get("log", []))
        return log

    # ------------------------------------------------------------------ change

    def claim(self, run_id: str) -> RunRecord:
        """Take the run over for this process to resume it.

        A finished run is returned as it is; a run that a live process is running is refused.
        """
        with self.db.write() as conn:
            self._expire(conn)
            full = self._resolve(conn, run_id)
            row = conn.execute(select(runs).where(runs.c.run_id == full).with_for_update()).one()
            if row.status in FINISHED:
                return _record(row)
            if row.status == RunStatus.RUNNING and row.owner != owner_id() and _alive(row.owner):
                raise InputError(f"run {full} is being run by {row.owner}; "
                                 "cancel it or wait for it")
            conn.execute(update(runs).where(runs.c.run_id == full).values(
                status=RunStatus.RUNNING, owner=owner_id(), updated_at=self.clock(), error=None))
            row = conn.execute(select(runs).where(runs.c.run_id == full)).one()
        return _record(row)

    def set_task(self, run_id: str, task_id: int) -> None:
        """Record which stored task the run's script was saved as."""
        with self.db.write() as conn:
            conn.execute(update(runs).where(runs.c.run_id == run_id).values(task_id=task_id))

    def ask_approval(self, run_id: str, timeout: float,
                     error: str | None = None) -> dict[str, Any]:
        """Put (or keep) the plan-approval question of a run and make the run ``waiting``
        (with ``error``, what the person is told) in one transaction; returns the question."""
        record = self.get(run_id)
        with self.db.write() as conn:
            conn.execute(update(runs).where(runs.c.run_id == run_id).values(
                status=RunStatus.WAITING, error=error, owner=None, updated_at=self.clock()))
            row = self._put_approval(conn, run_id, record.script, timeout)
        return {**_question_dict(row), "answer": row.answer, "item": row.item}

    def _put_approval(self, conn: Connection, run_id: str, script: dict[str, Any],
                      timeout: float) -> Any:
        """The plan-approval question row of ``script``, inserted unless one is open."""
        options = plan_options(script)
        digest = options_hash(options)
        now = self.clock()
        row = conn.execute(select(questions).where(
            questions.c.run_id == run_id, questions.c.kind == "approve",
            questions.c.status.in_(("pending", "answered")),
            questions.c.options_hash == digest)).first()
        if row is None:
            qid = uuid.uuid4().hex[:12]
            conn.execute(insert(questions).values(
                id=qid, run_id=run_id, kind="approve", variable=None, step=None,
                prompt="Run this plan?", options=json.dumps(options), options_hash=digest,
                image=None, status="pending", asked_at=now, expires_at=now + timeout))
            row = conn.execute(select(questions).where(questions.c.id == qid)).one()
        return row

    def approval(self, run_id: str) -> str | None:
        """``approve`` or ``reject`` if the plan question of the run was answered, else None."""
        with self.db.read() as conn:
            return self.approval_in(conn, run_id)

    @staticmethod
    def approval_in(conn: Connection, run_id: str) -> str | None:
        """``approval`` inside the caller's transaction ``conn``."""
        item = conn.execute(select(questions.c.item).where(
            questions.c.run_id == run_id, questions.c.kind == "approve",
            questions.c.status == "answered").order_by(questions.c.asked_at.desc())
            .limit(1)).scalar()
        return str(item) if item else None

    def set_status(self, run_id: str, status: str, error: str | None = None) -> None:
        """Set the run's status (and error), releasing it when it stops running."""
        with self.db.write() as conn:
            values: dict[str, Any] = {"status": status, "error": error,
                                      "updated_at": self.clock()}
            if status != RunStatus.RUNNING:
                values["owner"] = None
            conn.execute(update(runs).where(runs.c.run_id == run_id).values(**values))

    def answer(self, run_id: str, variable: str | None, text: str,
               expected_hash: str | None = None, source: str = "cli",
               kind: str = "choose") -> AnswerResult:
        """Apply the person's answer to the run's question about ``variable`` (or its plan).

        Returns once the answer is committed. Raises ``AnswerRejected`` (no such question, no
        longer pending, options changed) or ``ChoiceError`` (not among the options); the answer
        is stored in the answers log either way.
        """
        now = self.clock()
        problem: InputError | ChoiceError | None = None
        result: AnswerResult | None = None
        with self.db.write() as conn:
            self._expire(conn)
            full = self._resolve(conn, run_id)
            run = conn.execute(select(runs).where(runs.c.run_id == full).with_for_update()).one()
            query = select(questions).where(questions.c.run_id == full,
                                            questions.c.kind == kind)
            if kind == "choose":
                query = query.where(questions.c.variable == variable)
            row = conn.execute(query.order_by(questions.c.asked_at.desc()).limit(1)
                               .with_for_update()).first()
            what = "the plan" if kind == "approve" else f"@{variable}@"
            if run.status in FINISHED and not (row is not None and row.status == "answered"):
                problem = AnswerRejected(f"run {full} is {run.status}; it takes no more answers")
            elif row is None:
                asked = self._pending_names(conn, full)
                problem = AnswerRejected(
                    f"run {full} has not asked about {what}"
                    + (f" (it is waiting for {asked})" if asked else ""))
            else:
                options = json.loads(row.options)
                listing = ", ".join(o["item"] for o in options)
                if expected_hash is not None and expected_hash != row.options_hash:
                    problem = AnswerRejected(
                        f"the options for {what} changed since they were shown (hash "
                        f"{expected_hash}, now {row.options_hash}); they are now: {listing}")
                elif row.status == "answered":
                    try:
                        offered = [Option.from_dict(o) for o in options]
                        same = _item_for(offered, text) == row.item
                    except ChoiceError:
                        same = False
                    if same:
                        result = AnswerResult("duplicate", row.id, variable, row.item,
                                              f"already answered {what} = {row.item}; "
                                              "applied once")
                    elif run.status in FINISHED:
                        problem = AnswerRejected(
                            f"run {full} is {run.status}; it takes no more answers")
                    else:
                        problem = AnswerRejected(
                            f"the question about {what} is no longer pending: it was answered "
                            f"{row.item!r}")
                elif row.status == "expired":
                    problem = AnswerRejected(
                        f"the question about {what} expired unanswered; "
                        f"errandbot runs resume {full} asks it again")
                elif row.status != "pending":
                    problem = AnswerRejected(
                        f"the question about {what} is no longer pending ({row.status})")
                else:
                    try:
                        chosen = _item_for([Option.from_dict(o) for o in options], text)
                    except ChoiceError as exc:
                        problem = exc
                    else:
                        conn.execute(update(questions).where(questions.c.id == row.id).values(
                            status="answered", answer=text, item=chosen, answered_at=now))
                        effort.add(conn, full, (chosen if chosen in (APPROVE, REJECT)
                                                else "approve") if kind == "approve"
                                   else effort.answer_kind(options, chosen),
                                   source, float(row.asked_at), now, row.id, variable, chosen)
                        result = AnswerResult("applied", row.id, variable, chosen,
                                              f"answer recorded: {what} = {chosen}")
            conn.execute(insert(answers).values(
                run_id=full, question_id=row.id if row is not None else None,
                variable=variable, text=text, source=source,
                outcome=result.outcome if result else "rejected",
                message=str(problem) if problem else (result.message if result else None),
                received_at=now))
        if problem is not None:
            raise problem
        assert result is not None
        return result

    @staticmethod
    def _pending_names(conn: Connection, run_id: str) -> str:
        rows = conn.execute(select(questions.c.kind, questions.c.variable).where(
            questions.c.run_id == run_id, questions.c.status == "pending")).all()
        return ", ".join("the plan" if k == "approve" else f"@{v}@" for k, v in rows)

    def cancel(self, run_id: str, source: str = "person") -> RunRecord:
        """Cancel the run: at once when nothing runs it (waiting, or its process is gone),
        else by a request that its process honours at the next safe point. The person's
        intervention is recorded unless the cancel only ends a plan they rejected."""
        now = self.clock()
        with self.db.write() as conn:
            full = self._resolve(conn, run_id)
            row = conn.execute(select(runs).where(runs.c.run_id == full).with_for_update()).one()
            if row.status in FINISHED:
                return _record(row)
            if not row.cancel_requested and self.approval_in(conn, full) != REJECT:
                effort.add(conn, full, "cancel", source, now, now)
            if row.status == RunStatus.RUNNING and _alive(row.owner):
                conn.execute(update(runs).where(runs.c.run_id == full)
                             .values(cancel_requested=True, updated_at=now))
            else:
                self._cancel_now(conn, full, row, now)
            row = conn.execute(select(runs).where(runs.c.run_id == full)).one()
        return _record(row)

    @staticmethod
    def _cancel_now(conn: Connection, run_id: str, row: Any, now: float) -> None:
        script = json.loads(row.script)
        done = {s.idx: s.status for s in conn.execute(
            select(run_steps.c.idx, run_steps.c.status).where(run_steps.c.run_id == run_id))}
        for idx, call in enumerate(script.get("calls", [])):
            if done.get(idx) in ("done", "failed", "skipped"):
                continue
            values = {"skill": call["skill"], "args": json.dumps(call.get("args", {})),
                      "status": "skipped", "detail": "{}", "finished_at": now}
            if idx in done:
                conn.execute(update(run_steps).where(run_steps.c.run_id == run_id,
                                                     run_steps.c.idx == idx).values(**values))
            else:
                conn.execute(insert(run_steps).values(run_id=run_id, idx=idx, started_at=now,
                                                      **values))
        conn.execute(update(questions).where(questions.c.run_id == run_id,
                                             questions.c.status.in_(("pending", "expired")))
                     .values(status="cancelled"))
        conn.execute(update(runs).where(runs.c.run_id == run_id).values(
            status=RunStatus.CANCELLED, cancel_requested=True, owner=None, updated_at=now,
            error="cancelled by request; the robot stopped at a safe point"))

    def journal(self, run_id: str) -> RunJournal:
        """The journal a ``Runner`` writes this run's progress to."""
        record = self.get(run_id)
        return RunJournal(self, record.run_id, record.answer_timeout)


class RunJournal:
    """Writes one run's progress to the database (the ``runtime.Journal`` of durable runs)."""

    def __init__(self, store: RunStore, run_id: str, timeout: float) -> None:
        self.store = store
        self.db = store.db
        self.run_id = run_id
        self.timeout = timeout

    def _touch(self, conn: Connection, **values: Any) -> None:
        conn.execute(update(runs).where(runs.c.run_id == self.run_id)
                     .values(updated_at=self.store.clock(), **values))

    def step_started(self, index: int, call: Call) -> None:
        """Record that step ``index`` starts (before the robot does anything for it)."""
        now = self.store.clock()
        with self.db.write() as conn:
            exists = conn.execute(select(run_steps.c.idx).where(
                run_steps.c.run_id == self.run_id, run_steps.c.idx == index)).first()
            values = {"skill": call.skill, "args": json.dumps(call.args), "status": "started",
                      "detail": "{}"}
            if exists:
                conn.execute(update(run_steps).where(run_steps.c.run_id == self.run_id,
                                                     run_steps.c.idx == index).values(**values))
            else:
                conn.execute(insert(run_steps).values(run_id=self.run_id, idx=index,
                                                      started_at=now, **values))
            self._touch(conn)

    def acted(self, index: int, robot_state: dict[str, Any] | None) -> None:
        """Store the robot's state (and action log) right after an action of step ``index``."""
        if robot_state is None:
            return
        with self.db.write() as conn:
            self._touch(conn, robot_state=json.dumps(robot_state))

    def looked(self, variable: str, report: RunReport,
               robot_state: dict[str, Any] | None) -> None:
        """Store the options read for ``variable`` with the robot state after looking."""
        values: dict[str, Any] = {"options": json.dumps(report.options_json()),
                                  "looks": json.dumps(report.looks)}
        if robot_state is not None:
            values["robot_state"] = json.dumps(robot_state)
        with self.db.write() as conn:
            self._touch(conn, **values)

    def stored_answer(self, question: Question, index: int) -> str | None:
        """Register the question (kept if it is already open with the same options) and, if
        it was answered, return the item the answer picked (matched when it was accepted)."""
        offered = [o.to_dict() for o in question.options]
        digest = options_hash(offered)
        now = self.store.clock()
        with self.db.write() as conn:
            rows = conn.execute(select(questions).where(
                questions.c.run_id == self.run_id, questions.c.kind == "choose",
                questions.c.variable == question.variable,
                questions.c.status.in_(("pending", "answered")))
                .order_by(questions.c.asked_at.desc())).all()
            for row in rows:
                if row.options_hash == digest:
                    return str(row.item) if row.status == "answered" else None
                conn.execute(update(questions).where(questions.c.id == row.id)
                             .values(status="superseded"))
            conn.execute(insert(questions).values(
                id=uuid.uuid4().hex[:12], run_id=self.run_id, kind="choose",
                variable=question.variable, step=index, prompt=question.prompt,
                options=json.dumps(offered), options_hash=digest, image=question.image_path,
                status="pending", asked_at=now, expires_at=now + self.timeout))
            self._touch(conn)
        return None

    def stored_approval(self, index: int, prompt: str) -> str | None:
        """Register the approval question of step ``index`` (a step a standing approval does
        not cover; ``errandbot runs approve`` answers it) and return its answer, if any."""
        options = [{"item": APPROVE, "price": None, "description": prompt},
                   {"item": REJECT, "price": None, "description": None}]
        digest = options_hash(options)
        now = self.store.clock()
        with self.db.write() as conn:
            row = conn.execute(select(questions).where(
                questions.c.run_id == self.run_id, questions.c.kind == "approve",
                questions.c.step == index, questions.c.options_hash == digest,
                questions.c.status.in_(("pending", "answered")))).first()
            if row is not None:
                return str(row.item) if row.status == "answered" else None
            conn.execute(insert(questions).values(
                id=uuid.uuid4().hex[:12], run_id=self.run_id, kind="approve", variable=None,
                step=index, prompt=prompt, options=json.dumps(options), options_hash=digest,
                image=None, status="pending", asked_at=now, expires_at=now + self.timeout))
            self._touch(conn)
        return None

    def approved(self, index: int, prompt: str, item: str, source: str) -> None:
        """Store the person's answer to the approval question of step ``index``."""
        now = self.store.clock()
        with self.db.write() as conn:
            row = conn.execute(select(questions).where(
                questions.c.run_id == self.run_id, questions.c.kind == "approve",
                questions.c.step == index, questions.c.status == "pending")
                .with_for_update()).first()
            if row is not None:
                conn.execute(update(questions).where(questions.c.id == row.id).values(
                    status="answered", answer=item, item=item, answered_at=now))
            effort.add(conn, self.run_id, item, source,
                       float(row.asked_at) if row is not None else now, now,
                       row.id if row is not None else None, None, item)
            conn.execute(insert(answers).values(
                run_id=self.run_id, question_id=row.id if row is not None else None,
                variable=None, text=item, source=source, outcome="applied",
                message=f"step {index + 1}: {item}", received_at=now))

    def answered(self, question: Question, text: str, item: str, source: str) -> None:
        """Store the answer given through the channel (``source``) before it is applied."""
        digest = options_hash([o.to_dict() for o in question.options])
        now = self.store.clock()
        with self.db.write() as conn:
            row = conn.execute(select(questions).where(
                questions.c.run_id == self.run_id, questions.c.kind == "choose",
                questions.c.variable == question.variable, questions.c.status == "pending",
                questions.c.options_hash == digest).with_for_update()).first()
            if row is not None:
                conn.execute(update(questions).where(questions.c.id == row.id).values(
                    status="answered", answer=text, item=item, answered_at=now))
            effort.add(conn, self.run_id,
                       effort.answer_kind([o.to_dict() for o in question.options], item),
                       source, float(row.asked_at) if row is not None else now, now,
                       row.id if row is not None else None, question.variable, item)
            conn.execute(insert(answers).values(
                run_id=self.run_id, question_id=row.id if row is not None else None,
                variable=question.variable, text=text, source=source, outcome="applied",
                message=f"@{question.variable}@ = {item}", received_at=now))

    def step_finished(self, index: int, entry: TraceEntry, report: RunReport) -> None:
        """Record how step ``index`` ended, with the bindings made so far."""
        now = self.store.clock()
        values = {"skill": entry.skill, "args": json.dumps(entry.args), "status": entry.status,
                  "detail": json.dumps(entry.detail, default=str), "finished_at": now}
        with self.db.write() as conn:
            result = conn.execute(update(run_steps).where(
                run_steps.c.run_id == self.run_id, run_steps.c.idx == index).values(**values))
            if result.rowcount == 0:
                conn.execute(insert(run_steps).values(run_id=self.run_id, idx=index,
                                                      started_at=now, **values))
            self._touch(conn, bindings=json.dumps(report.bindings))

    def ended(self, report: RunReport) -> None:
        """Record that the run stopped, and why."""
        with self.db.write() as conn:
            self._touch(conn, status=report.status, error=report.error, owner=None,
                        bindings=json.dumps(report.bindings),
                        options=json.dumps(report.options_json()), looks=json.dumps(report.looks))

    def cancel_requested(self) -> bool:
        """Whether ``errandbot runs cancel`` asked this run to stop."""
        with self.db.read() as conn:
            return bool(conn.execute(select(runs.c.cancel_requested)
                                     .where(runs.c.run_id == self.run_id)).scalar())
