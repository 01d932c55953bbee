"""The web server's errands: who owns which run, and the durable path every answer takes.

An errand posted over HTTP gets its run id at once, is recorded as the person's (``web_runs``),
and is planned and run in a worker thread through the same ``errand()`` the command line uses,
with a ``WebChannel``: the plan and every choice make the run wait in the database. An answer is
stored with ``RunStore.answer`` (checked against the pending question and its options hash,
committed, duplicates applied once, stale ones refused) and only then acknowledged; the run is
resumed with ``resume()`` in a worker. At most one worker runs a given run at a time: an answer
that arrives while its run is still being worked on is resumed right after that work ends.

The service gets its parts through ``Wiring``: the ``App`` that ``errandbot.app`` builds, and
through it the errand flow of ``errandbot.errands``; it reads and changes runs only through
``RunStore``, and keeps in ``web_runs`` only what is the web's own (whose run it is, errands still
being planned, corrections). Design decision: a bounded thread pool, because the runtime, the
robot backends and the models are synchronous code. Rejected alternative: one process per run,
which would load the models once per run on a 2-core machine.

Planning is fair and bounded: a person has at most one errand being recalled or planned at a
time, the rest wait in their own queue, so one person's errands never queue ahead of another's
on the planner; a plan gets ``plan_budget`` seconds on the planner's thread, then it is given up
(``web.workers``) and the errand refused in one line; a cancel stops an errand in its queue or
in the middle of its planning. Stopping (SIGTERM) takes no new work, gives running steps
``grace`` seconds to reach their next step (where they stop, durable, to resume at the next
start), and leaves the errands still queued for planning in ``web_runs``, planned at the next
start.
"""

from __future__ import annotations

import logging
import math
import os
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sqlalchemy import insert, select, update

from errandbot import errands
from errandbot.app import App
from errandbot.channels.base import Channel
from errandbot.errors import ChoiceError, ErrandError, InputError, PlanError
from errandbot.places import PlaceMap, Pose
from errandbot.runs import REJECT, AnswerRejected, RunStore
from errandbot.runtime import RunReport
from errandbot.skills import SkillLibrary
from errandbot.status import ACTIVE, FINISHED, WAITING, RunStatus
from errandbot.store import Database, owner_id
from errandbot.store.models import web_runs
from errandbot.template import (
    MAX_INSTRUCTION,
    USER,
    checked_instruction,
    is_variable,
    var_name,
)
from errandbot.web.audit import AuditLog
from errandbot.web.auth import User
from errandbot.web.channel import ServerStopping, Turns, WebChannel
from errandbot.web.events import EventHub
from errandbot.web.workers import abandon_when

log = logging.getLogger("errandbot.web")


POSE_Z_TOLERANCE = 0.05
"""How far (metres) a pose's z may be from the surface height."""

Correction = tuple[str, list[str]]
"""A correction of a plan: the person's words and the steps they corrected."""


@dataclass
class Wiring:
    """What the web server needs from the rest of errandbot: the ``App`` (built in
    ``errandbot.cli`` by ``errandbot.app``), whose errands it starts and resumes through
    ``errandbot.errands``, where ``@user@`` is, and where the runs' images are kept."""

    app: App
    user_place: str
    images_dir: Path

    @property
    def runs(self) -> RunStore:
        """The durable runs."""
        return self.app.runs

    @property
    def database(self) -> Database:
        """The database of runs, users and the audit log."""
        return self.app.database

    @property
    def world(self) -> PlaceMap:
        """The world model."""
        return self.app.world

    @property
    def skills(self) -> SkillLibrary:
        """The skill library."""
        return self.app.skills

    def start(self, run_id: str, instruction: str, channel: Channel,
              correction: Correction | None) -> RunReport:
        """Recall or plan the errand, store it as ``run_id`` and run it; a recalled script that
        buys or hands over waits for this person's approval."""
        return errands.errand(self.app, instruction, channel, None, {}, run_id=run_id,
                              confirm_recalled=True, correction=correction)

    def resume(self, run_id: str, channel: Channel) -> RunReport:
        """Go on with a stored run."""
        return errands.resume(self.app, run_id, lambda _choices: channel, None)


class NotFound(InputError):
    """No such run of this person (another person's run is not found either)."""


class Conflict(InputError):
    """The request does not fit the run's state now (no such question pending, options changed)."""


class Unprocessable(InputError):
    """The request is well-formed but cannot be applied (not among the options, a bad pose)."""


class Unavailable(ErrandError):
    """The server is stopping and takes no new errand."""


class PlanTimeout(PlanError):
    """Planning took longer than the errand's budget (``serve.plan_budget``)."""


class PlanCancelled(ErrandError):
    """The person cancelled the errand while it was queued or being planned."""


PLAN_BUDGET_S = 60.0
"""Seconds a plan may take on the planner's thread (``serve.plan_budget``)."""

GRACE_S = 10.0
"""Seconds a stopping server gives running steps (``serve.grace``)."""


WEB = "web"
"""The source of what the person does on the page; ``mcp`` is their assistant's."""


def _via(source: str) -> dict[str, Any]:
    """The audit detail naming a source other than the page (none for the page)."""
    return {} if source == WEB else {"source": source}


def _canceller(source: str) -> str:
    """Who an intervention says cancelled: the person on the page, else ``source``."""
    return "person" if source == WEB else source


def _printable(text: str, what: str, empty: str) -> str:
    """``text`` stripped; ``InputError`` (``empty`` if there is none) unless it is printable
    text of at most ``MAX_INSTRUCTION`` characters."""
    text = text.strip()
    if not text:
        raise InputError(empty)
    if len(text) > MAX_INSTRUCTION or not text.isprintable():
        raise InputError(f"the {what} must be printable text of at most "
                         f"{MAX_INSTRUCTION} characters")
    return text


@dataclass
class WebRun:
    """An errand posted over HTTP: whose it is (``web_runs``) and whether its run is stored."""

    run_id: str
    instruction: str
    status: str
    error: str | None
    created_at: float
    corrects: str | None
    correction: str | None
    stored: bool


class RunService:
    """Starts, answers, corrects, cancels and shows the runs of the web server's people."""

    def __init__(self, wiring: Wiring, audit: AuditLog, hub: EventHub,
                 workers: int = 16, turns: Turns | None = None,
                 plan_budget: float = PLAN_BUDGET_S) -> None:
        """Use ``wiring``; log to ``audit``; publish on ``hub``; run work on ``workers`` threads,
        of which those holding one of ``turns`` do background work (see ``web.channel``); a
        plan may take ``plan_budget`` seconds."""
        self.wiring = wiring
        self.plan_budget = plan_budget
        self.runs = wiring.runs
        self.db: Database = wiring.database
        self.audit = audit
        self.hub = hub
        self._slots = threading.BoundedSemaphore(workers)
        self.turns = turns or Turns()
        self._threads: set[threading.Thread] = set()
        self._lock = threading.Lock()
        self._active: dict[str, bool] = {}
        self._cancel_planning: set[str] = set()
        self._queued: dict[int, deque[tuple[str, Callable[[], RunReport]]]] = {}
        self.stopping = False
        self._stop_by: float | None = None

    def begin_stop(self, grace: float = GRACE_S) -> None:
        """Take no new work from now on: new errands are refused, running jobs stop at their
        next step, planning is given up (the errands stay queued in ``web_runs``); the jobs
        get ``grace`` seconds from now (the first call counts)."""
        if self._stop_by is None:
            self._stop_by = time.monotonic() + grace
        self.stopping = True

    def stop(self, grace: float = GRACE_S) -> int:
        """``begin_stop``, then wait until its grace is over at most for the jobs in progress
        to stop; how many are still working (left as they are: durable, resumed at the next
        start)."""
        self.begin_stop(grace)
        assert self._stop_by is not None
        deadline = self._stop_by
        while True:
            with self._lock:
                threads = [t for t in self._threads if t.is_alive()]
            left = deadline - time.monotonic()
            if not threads or left <= 0:
                return len(threads)
            threads[0].join(timeout=min(left, 0.2))

    # ------------------------------------------------------------------ ownership

    def _owned(self, user: User, run_id: str) -> WebRun:
        """The web's record of ``run_id`` if ``user`` owns it, with whether the run is in the
        run store yet; ``NotFound`` otherwise."""
        with self.db.read() as conn:
            row = conn.execute(select(web_runs).where(web_runs.c.run_id == run_id,
                                                      web_runs.c.user_id == user.id)).first()
        if row is None:
            raise NotFound(f"no run {run_id!r} of yours")
        return WebRun(run_id=row.run_id, instruction=row.instruction, status=row.status,
                      error=row.error, created_at=row.created_at, corrects=row.corrects,
                      correction=row.correction, stored=self.runs.exists(run_id))

    def _set_web_status(self, run_id: str, status: str, error: str | None = None) -> None:
        with self.db.write() as conn:
            conn.execute(update(web_runs).where(web_runs.c.run_id == run_id)
                         .values(status=status, error=error))

    # ------------------------------------------------------------------ errands

    def start(self, user: User, instruction: str, correction: Correction | None = None,
              corrects: str | None = None, source: str = WEB) -> dict[str, Any]:
        """Record a new errand of ``user`` and start planning it in a worker (after the person's
        errands sent before it); returns at once. ``source``: ``web``, or ``mcp`` for the
        person's assistant (audited as such)."""
        instruction = checked_instruction(instruction)
        if self.stopping:
            raise Unavailable("the server is stopping; send the errand again once it is back")
        run_id = os.urandom(6).hex()
        now = time.time()
        with self.db.write() as conn:
            conn.execute(insert(web_runs).values(
                run_id=run_id, user_id=user.id, instruction=instruction, status=RunStatus.PLANNING,
                error=None, corrects=corrects, correction=correction[0] if correction else None,
                created_at=now))
            self.audit.add(conn, user.name, "errand", run_id, instruction=instruction,
                           corrects=corrects, correction=correction[0] if correction else None,
                           **_via(source))

        self._queue_start(user, run_id, self._start_job(user, run_id, instruction, correction))
        return {"run_id": run_id, "status": RunStatus.PLANNING, "instruction": instruction,
                "corrects": corrects}

    def _start_job(self, user: User, run_id: str, instruction: str,
                   correction: Correction | None) -> Callable[[], RunReport]:
        """The job that recalls or plans ``run_id`` (given up when cancelled, over budget or
        the server stops) and runs it; the person's next errand starts when its run does."""
        planning = [True]

        def check(started: float | None) -> None:
            if not planning[0]:
                return
            if self.stopping:
                raise ServerStopping("the server is stopping")
            if run_id in self._cancel_planning:
                raise PlanCancelled("cancelled while it was being planned")
            if started is not None and time.monotonic() - started > self.plan_budget:
                raise PlanTimeout(f"planning took longer than {self.plan_budget:g} s "
                                  "(serve.plan_budget); the errand was not planned")

        def planned() -> None:
            if planning[0]:
                planning[0] = False
                self._next_start(user)

        def job() -> RunReport:
            try:
                # Recalling or planning is not what someone's answer waits for: background work.
                self.turns.take()
                check(None)
                channel = self._channel(user, run_id, on_first_event=planned)
                channel.lowered = True
                with abandon_when(check):
                    return self.wiring.start(run_id, instruction, channel, correction)
            finally:
                planned()

        return job

    def _queue_start(self, user: User, run_id: str, job: Callable[[], RunReport]) -> None:
        """Start ``job`` now if ``user`` has no errand being planned, else after theirs."""
        with self._lock:
            waiting = self._queued.get(user.id)
            if waiting is not None:
                waiting.append((run_id, job))
                return
            self._queued[user.id] = deque()
        self._kick(user, run_id, job)

    def _next_start(self, user: User) -> None:
        """``user``'s errand being planned got its plan (or gave up): start their next one."""
        with self._lock:
            waiting = self._queued.get(user.id)
            if not waiting or self.stopping:
                self._queued.pop(user.id, None)
                return
            run_id, job = waiting.popleft()
        self._kick(user, run_id, job)

    def _unqueue(self, user: User, run_id: str) -> bool:
        """Take ``run_id`` out of ``user``'s queue of errands waiting to be planned."""
        with self._lock:
            waiting = self._queued.get(user.id)
            for entry in list(waiting or ()):
                if entry[0] == run_id:
                    assert waiting is not None
                    waiting.remove(entry)
                    return True
        return False

    def _channel(self, user: User, run_id: str,
                 on_first_event: Callable[[], None] | None = None) -> WebChannel:
        """The channel of one job; its robot actions are audited as each step ends; it stops
        the job at its next step once the server is stopping."""
        def publish(message: dict[str, Any]) -> None:
            self.hub.publish(user.id, self.public(run_id, message))

        def on_action(_: dict[str, Any]) -> None:
            self.audit_robot(user.name, run_id)

        return WebChannel(run_id, publish, on_action, background=self.turns.take,
                          stopping=lambda: self.stopping, on_first_event=on_first_event)

    def _kick(self, user: User, run_id: str, job: Callable[[], RunReport] | None = None) -> None:
        """Run ``job`` (default: resume) for ``run_id`` in a worker, one worker per run."""
        with self._lock:
            if self.stopping:
                return  # what it would do is durable: the next start does it
            if run_id in self._active:
                self._active[run_id] = True
                return
            self._active[run_id] = False
        self._spawn(user, run_id, job or self._resume_job(user, run_id))

    def _spawn(self, user: User, run_id: str, job: Callable[[], RunReport]) -> None:
        """A fresh thread for one job (its CPU priority starts high; see ``WebChannel``)."""
        thread = threading.Thread(target=self._work, args=(user, run_id, job),
                                  name=f"run-{run_id}", daemon=True)
        with self._lock:
            self._threads.add(thread)
        thread.start()

    def _resume_job(self, user: User, run_id: str) -> Callable[[], RunReport]:
        def job() -> RunReport:
            return self.wiring.resume(run_id, self._channel(user, run_id))
        return job

    def _work(self, user: User, run_id: str, job: Callable[[], RunReport]) -> None:
        try:
            with self._slots:
                if not self.stopping:
                    self._run_job(user, run_id, job)
            with self._lock:
                again = self._active.get(run_id, False) and not self.stopping
                if not again:
                    self._active.pop(run_id, None)
                else:
                    self._active[run_id] = False
            if again:
                self._spawn(user, run_id, self._resume_job(user, run_id))
        finally:
            with self._lock:
                self._threads.discard(threading.current_thread())

    def _run_job(self, user: User, run_id: str, job: Callable[[], RunReport]) -> None:
        try:
            self._job(user, run_id, job)
        finally:
            self.turns.give_back()
            self.audit_robot(user.name, run_id)  # what a step that failed midway did, too

    def audit_robot(self, user: str, run_id: str) -> None:
        """Audit the robot actions in the run's stored action log that are not audited yet
        (each once, however often this is called, after whatever crash)."""
        try:
            record = self.runs.get(run_id)
        except InputError:
            return  # not stored yet: the robot has done nothing for it
        log = list((record.robot_state or {}).get("log", []))
        if log:
            self.audit.robot_actions(user, run_id, log, record.script.get("calls", []))

    def _job(self, user: User, run_id: str, job: Callable[[], RunReport]) -> None:
        try:
            report = job()
        except ServerStopping:
            log.info("run %s stopped for the server to stop; it goes on at the next start",
                     run_id)
            return
        except PlanCancelled:
            self._cancel_planning.discard(run_id)
            self._set_web_status(run_id, RunStatus.CANCELLED, "cancelled while being planned")
            self.audit.record(user.name, "run", run_id, outcome=RunStatus.CANCELLED)
            self.hub.publish(user.id, {"type": "run", "run_id": run_id,
                                       "status": RunStatus.CANCELLED})
            return
        except ErrandError as exc:
            message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            if self.runs.exists(run_id):
                record = self.runs.get(run_id)
                if record.status == RunStatus.RUNNING and record.owner == owner_id():
                    self.runs.set_status(run_id, RunStatus.FAILED, message)
            else:
                self._set_web_status(run_id, RunStatus.REFUSED, message)
            self.audit.record(user.name, "run", run_id, outcome="refused", error=message)
            self.hub.publish(user.id, {"type": "run", "run_id": run_id, "status": RunStatus.REFUSED,
                                       "error": message})
            return
        except Exception as exc:  # a bug: keep serving, record what happened
            log.exception("run %s failed inside the server", run_id)
            message = f"internal error: {type(exc).__name__}"
            if self.runs.exists(run_id):
                if self.runs.get(run_id).owner in (owner_id(), None):
                    self.runs.set_status(run_id, RunStatus.FAILED, message)
            else:
                self._set_web_status(run_id, RunStatus.REFUSED, message)
            self.hub.publish(user.id, {"type": "run", "run_id": run_id, "status": RunStatus.FAILED,
                                       "error": message})
            return
        if run_id in self._cancel_planning:
            self._cancel_planning.discard(run_id)
            record = self.runs.cancel(run_id)
            self.audit.record(user.name, "cancel", run_id, outcome=record.status)
            report = self.runs.report(run_id)
        if report.status in FINISHED:  # once, however many jobs saw it finished
            self.audit.record_once(user.name, "run", run_id, outcome=report.status)
        self.hub.publish(user.id, {"type": "run", "run_id": run_id, "status": report.status,
                                   "error": report.error})

    # ------------------------------------------------------------------ answers

    def answer(self, user: User, run_id: str, variable: str | None, text: str,
               options_hash: str | None, pose: Pose | None = None,
               source: str = WEB) -> dict[str, Any]:
        """Store the person's answer (``source`` ``mcp``: their assistant's) through the durable
        runtime, then resume the run."""
        if not self._owned(user, run_id).stored:
            raise Conflict(f"run {run_id} is still being planned; it has asked nothing yet")
        text = _printable(text, "answer", "empty answer")
        kind = "approve" if variable is None else "choose"
        variable = variable.strip().strip("@") if variable is not None else None
        checked: Pose | None = None
        if pose is not None:
            if kind != "choose":
                raise Unprocessable("a pose answers a placement question only, not the plan")
            question = self.runs.question(run_id)
            if question is not None and question.get("kind") == "choose" \
                    and question.get("variable") == variable:
                checked = self.check_pose(run_id, question, pose)
        try:
            result = self.runs.answer(run_id, variable, text, options_hash, source=source,
                                      kind=kind)
        except AnswerRejected as exc:
            self.audit.record(user.name, self._action(kind, text), run_id, outcome="stale",
                              variable=variable, answer=text, error=str(exc), **_via(source))
            raise Conflict(str(exc)) from exc
        except ChoiceError as exc:
            self.audit.record(user.name, self._action(kind, text), run_id, outcome="refused",
                              variable=variable, answer=text, error=str(exc), **_via(source))
            raise Unprocessable(str(exc)) from exc
        placed = None
        if checked is not None and result.outcome == "applied":
            placed = self._store_pose(user, run_id, result.question_id, variable or "",
                                      result.item, checked)
        audited = AuditLog.entry(user.name, self._action(kind, result.item), run_id,
                                 outcome=result.outcome, variable=variable, item=result.item,
                                 question_id=result.question_id, pose=placed, **_via(source))
        # The run goes on first; the notice and the audit entry follow (both after the commit).
        if kind == "approve" and result.item == REJECT:
            # A rejected plan ends the run here (resume() would claim it first, and a claimed
            # run's cancel waits for a runner that is not running).
            record = self.runs.get(run_id)
            if record.status in WAITING:
                record = self.runs.cancel(run_id, source=_canceller(source))
                self.hub.publish(user.id, {"type": "run", "run_id": run_id,
                                           "status": record.status})
        elif result.outcome == "applied" or self.runs.get(run_id).status in WAITING:
            self._kick(user, run_id)
        self.hub.publish(user.id, {"type": "answer", "run_id": run_id,
                                   "outcome": result.outcome, "variable": variable,
                                   "item": result.item})
        self.audit.record_many([audited])
        return {"outcome": result.outcome, "question_id": result.question_id,
                "variable": variable, "item": result.item, "message": result.message,
                "pose": placed}

    @staticmethod
    def _action(kind: str, item: str) -> str:
        if kind == "approve":
            return "reject" if item == REJECT else "approve"
        return "choose"

    def _store_pose(self, user: User, run_id: str, question_id: str, variable: str, item: str,
                    pose: Pose) -> dict[str, Any]:
        assert pose.z is not None  # check_pose snaps z to the surface
        self.runs.place(run_id, question_id, variable, item, pose.frame, pose.x, pose.y, pose.z,
                        pose.yaw, user.id)
        return {"variable": variable, "item": item, "frame": pose.frame, "x": pose.x,
                "y": pose.y, "z": pose.z, "yaw": pose.yaw}

    def check_pose(self, run_id: str, question: dict[str, Any], pose: Pose) -> Pose:
        """The pose if it lies on the destination's surface (z snapped to it), else an error."""
        view = self.presentation(run_id, question)
        dest = view.get("destination")
        if view.get("present") != "placement" or dest is None:
            raise Unprocessable(f"@{question.get('variable')}@ is not placed in a spatial view")
        if pose.frame != dest["symbol"]:
            raise Unprocessable(f"the pose is in {pose.frame!r}; place the object on "
                                f"{dest['name']} ({dest['symbol']})")
        values = [pose.x, pose.y, pose.yaw] + ([pose.z] if pose.z is not None else [])
        if not all(math.isfinite(v) for v in values):
            raise Unprocessable("the pose has a number that is not finite")
        surface = dest["surface"]
        half_w, half_d = surface["width"] / 2, surface["depth"] / 2
        if not self.wiring.world.get(dest["symbol"]).on_surface(pose.x, pose.y):
            raise Unprocessable(
                f"the pose ({pose.x:.2f}, {pose.y:.2f}) m is off {dest['name']}, which is "
                f"{surface['width']} x {surface['depth']} m (x within ±{half_w:g}, "
                f"y within ±{half_d:g})")
        height = float(surface["height"])
        if pose.z is not None and abs(pose.z - height) > POSE_Z_TOLERANCE:
            raise Unprocessable(f"the pose's z {pose.z:.2f} m is not on the surface "
                                f"({height:g} m high)")
        yaw = (pose.yaw + 180.0) % 360.0 - 180.0
        return Pose(pose.frame, round(pose.x, 4), round(pose.y, 4), height, round(yaw, 2))

    def correct(self, user: User, run_id: str, text: str,
                options_hash: str | None) -> dict[str, Any]:
        """Reject the plan waiting for approval and plan the errand again with the correction."""
        row = self._owned(user, run_id)
        text = _printable(text, "correction", "empty correction: say what to change")
        question = self.runs.question(run_id) if row.stored else None
        if question is None or question.get("kind") != "approve":
            raise Conflict(f"run {run_id} has no plan waiting for approval to correct")
        previous = list(self.runs.get(run_id).script.get("plan", []))
        try:
            self.runs.answer(run_id, None, REJECT, options_hash, source="web", kind="approve")
        except AnswerRejected as exc:
            raise Conflict(str(exc)) from exc
        self.runs.cancel(run_id)
        self.audit.record(user.name, "correct", run_id, correction=text, previous=previous)
        started = self.start(user, row.instruction, correction=(text, previous), corrects=run_id)
        self.hub.publish(user.id, {"type": "run", "run_id": run_id, "status": RunStatus.CANCELLED,
                                   "corrected_by": started["run_id"]})
        return started

    def cancel(self, user: User, run_id: str, source: str = WEB) -> dict[str, Any]:
        """Cancel the run: at once if it waits (for the person, or for its turn to be planned),
        within a moment if it is being planned, at its next safe point if it is running
        (``source`` ``mcp``: asked by the person's assistant, audited as such)."""
        row = self._owned(user, run_id)
        if not row.stored and row.status != RunStatus.PLANNING:
            return {"run_id": run_id, "status": row.status,
                    "message": f"had already ended: {row.status}"}
        if not row.stored and self._unqueue(user, run_id):
            self._set_web_status(run_id, RunStatus.CANCELLED, "cancelled before it was planned")
            self.audit.record(user.name, "cancel", run_id, outcome=RunStatus.CANCELLED,
                              **_via(source))
            self.hub.publish(user.id, {"type": "run", "run_id": run_id,
                                       "status": RunStatus.CANCELLED})
            return {"run_id": run_id, "status": RunStatus.CANCELLED, "message": "cancelled"}
        if not row.stored:
            self._cancel_planning.add(run_id)
            self.audit.record(user.name, "cancel", run_id, outcome="requested", **_via(source))
            return {"run_id": run_id, "status": RunStatus.PLANNING,
                    "message": "cancel requested; planning stops within a moment"}
        record = self.runs.cancel(run_id, source=_canceller(source))
        self.audit.record(user.name, "cancel", run_id, outcome=record.status, **_via(source))
        self.hub.publish(user.id, {"type": "run", "run_id": run_id, "status": record.status})
        message = ("cancelled" if record.status == RunStatus.CANCELLED else
                   f"had already ended: {record.status}" if record.status in FINISHED else
                   "cancel requested; the robot stops at its next safe point")
        return {"run_id": run_id, "status": record.status, "message": message}

    # ------------------------------------------------------------------ views

    def runs_of(self, user: User, limit: int = 50) -> list[dict[str, Any]]:
        """The person's runs, newest first, with their status."""
        self.runs.expire_due()
        query = (select(web_runs).where(web_runs.c.user_id == user.id)
                 .order_by(web_runs.c.created_at.desc()).limit(limit))
        with self.db.read() as conn:
            rows = conn.execute(query).all()
        stored = self.runs.statuses(r.run_id for r in rows)
        corrected = {r.corrects: r.run_id for r in rows if r.corrects}
        out = []
        for r in rows:
            state = stored.get(r.run_id)
            out.append({"run_id": r.run_id, "instruction": r.instruction,
                        "status": RunStatus.CORRECTED if r.run_id in corrected
                        else state.status if state else r.status,
                        "error": (state.error if state else None) or r.error,
                        "created_at": r.created_at,
                        "updated_at": (state.updated_at if state else None) or r.created_at,
                        "corrects": r.corrects, "corrected_by": corrected.get(r.run_id)})
        return out

    def view(self, user: User, run_id: str) -> dict[str, Any]:
        """The run's report (the shape of ``errandbot run --json``) with what the page shows."""
        row = self._owned(user, run_id)
        base = {"run_id": run_id, "instruction": row.instruction, "created_at": row.created_at,
                "corrects": row.corrects, "correction": row.correction}
        with self.db.read() as conn:
            later = conn.execute(select(web_runs.c.run_id).where(
                web_runs.c.corrects == run_id)).scalar()
        base["corrected_by"] = later
        if not row.stored:
            return {**base, "status": row.status, "error": row.error, "plan": [],
                    "script": [], "trace": [], "options": {}, "bindings": {}, "looks": []}
        report = self.runs.report(run_id)
        data = {**report.to_dict(), **base}
        record = self.runs.get(run_id)
        if report.question is not None:
            data["question"] = {**report.question,
                                **self.presentation(run_id, report.question, record.options)}
        data["placements"] = self.placements(run_id)
        data["where"] = self._where(record.robot_state)
        data["steps"] = self._steps(report)
        data["updated_at"] = record.updated_at
        return self.public(run_id, data)

    def public(self, run_id: str, data: Any) -> Any:
        """``data`` as the page may see it: every camera image named by its URL
        (``image_url``), never by its path on this server."""
        roots = tuple({str(self.wiring.images_dir), str(self.wiring.images_dir.resolve())})

        def url(path: str | None) -> str | None:
            if not path:
                return None
            return f"/api/runs/{run_id}/image/{Path(path).stem.rsplit('-', 1)[-1]}"

        def walk(obj: Any) -> Any:
            if isinstance(obj, dict):
                out: dict[str, Any] = {}
                for key, value in obj.items():
                    if key == "image" and (value is None or isinstance(value, str)):
                        out.setdefault("image_url", url(value))
                    else:
                        out[key] = walk(value)
                return out
            if isinstance(obj, list):
                return [walk(item) for item in obj]
            if isinstance(obj, str) and obj.startswith(roots):
                return url(obj)
            return obj

        return walk(data)

    def placements(self, run_id: str) -> list[dict[str, Any]]:
        """The poses placed for the run, oldest first."""
        return self.runs.placement_log(run_id)

    def _where(self, state: dict[str, Any] | None) -> dict[str, Any] | None:
        symbol = (state or {}).get("location")
        if not symbol:
            return None
        return self.place_info(str(symbol))

    def place_info(self, symbol: str) -> dict[str, Any] | None:
        """Name, floor and surface of the place ``symbol`` (None if the world has no such place)."""
        try:
            place = self.wiring.world.get(symbol)
        except InputError:
            return None
        return {"symbol": place.symbol, "name": place.name, "floor": place.floor,
                "surface": dict(place.surface) if place.surface else None}

    @staticmethod
    def _steps(report: RunReport) -> list[dict[str, Any]]:
        """One entry per plan step: its call and how far it got."""
        out = []
        for index, call in enumerate(report.script):
            entry = report.trace[index] if index < len(report.trace) else None
            status = entry.status if entry is not None else (
                "current" if index == len(report.trace) and report.status in
                (RunStatus.RUNNING, RunStatus.WAITING, RunStatus.WAITING_EXPIRED) else "pending")
            out.append({"index": index,
                        "text": report.plan[index] if index < len(report.plan) else "",
                        "skill": call["skill"],
                        "args": entry.args if entry is not None else call["args"],
                        "status": status,
                        "detail": entry.detail if entry is not None else {}})
        return out

    def presentation(self, run_id: str, question: dict[str, Any],
                     offered: dict[str, list[dict[str, Any]]] | None = None) -> dict[str, Any]:
        """How the page shows ``question``: buttons or placement, with what it needs for that."""
        if question.get("kind") == "approve":
            # What the plan leaves undone is part of what the person approves.
            script = self.runs.get(run_id).script
            return {"present": "plan", "not_done": [
                {"text": str(n.get("text", "")), "reason": str(n.get("reason", ""))}
                for n in script.get("not_done") or []]}
        variable = str(question.get("variable"))
        record = self.runs.get(run_id)
        calls = record.script.get("calls", [])
        step = question.get("step")
        present = "buttons"
        if isinstance(step, int) and 0 <= step < len(calls):
            call = calls[step]
            skill = self.wiring.skills.get(call["skill"])
            for param in skill.params:
                value = call.get("args", {}).get(param.name)
                if value and is_variable(value) and var_name(value) == variable \
                        and param.expand is not None:
                    present = param.expand.present
        out: dict[str, Any] = {"present": present, "image_url":
                               f"/api/runs/{run_id}/image/{variable}"
                               if question.get("image") else None}
        options = (offered if offered is not None else record.options).get(variable)
        if options is not None:
            out["offered"] = options
        if present == "placement":
            dest = self._destination(record.script, record.bindings,
                                     step if isinstance(step, int) else -1)
            if dest is None or not dest.get("surface"):
                out["present"] = "buttons"
                out["placement_unavailable"] = (
                    "the destination has no known surface; choose with the buttons")
            else:
                out["destination"] = dest
        return out

    def _destination(self, script: dict[str, Any], bindings: dict[str, str],
                     step: int) -> dict[str, Any] | None:
        """Where the object chosen at ``step`` goes: the next place the script moves to."""
        calls = script.get("calls", [])
        for call in calls[step + 1:]:
            skill = self.wiring.skills.get(call["skill"])
            for param in skill.params:
                if param.kind != "place":
                    continue
                value = call.get("args", {}).get(param.name)
                if not value:
                    continue
                if is_variable(value):
                    name = var_name(value)
                    value = bindings.get(name) or (self.wiring.user_place if name == USER
                                                   else None)
                    if value is None:
                        return None
                return self.place_info(value)
        return None

    def image_path(self, user: User, run_id: str, variable: str) -> Path:
        """The camera image the run took for ``variable`` (only under the images folder)."""
        if not self._owned(user, run_id).stored:
            raise NotFound(f"run {run_id} has no image yet")
        record = self.runs.get(run_id)
        look = next((lk for lk in reversed(record.looks) if lk.get("variable") == variable),
                    None)
        if look is None or not look.get("image"):
            raise NotFound(f"run {run_id} took no image for @{variable}@")
        path = Path(str(look["image"])).resolve()
        root = self.wiring.images_dir.resolve()
        if root not in path.parents or not path.is_file():
            raise NotFound(f"the image for @{variable}@ is not available")
        return path

    # ------------------------------------------------------------------ restart

    def recover(self) -> int:
        """After a restart: plan again the errands a stop left unplanned (in the order they
        came), resume the runs a crash or a stop left running."""
        active = self.runs.ids_with_status(ACTIVE)
        with self.db.read() as conn:
            rows = conn.execute(select(web_runs).where(
                (web_runs.c.status == RunStatus.PLANNING) | web_runs.c.run_id.in_(active))
                .order_by(web_runs.c.created_at)).all()
        stored = self.runs.statuses(r.run_id for r in rows)
        resumed = 0
        for row in rows:
            state = stored.get(row.run_id)
            user = User(id=row.user_id, name=self._user_name(row.user_id), created_at=0.0)
            if state is None:
                if row.status == RunStatus.PLANNING:
                    self._replan(user, row)
                continue
            if state.status not in ACTIVE:
                continue
            self.audit_robot(user.name, row.run_id)  # what it did before the crash
            if state.status == RunStatus.WAITING and self.runs.question(row.run_id) is not None:
                continue
            self._kick(user, row.run_id)
            resumed += 1
        return resumed

    def _replan(self, user: User, row: Any) -> None:
        """Queue again for planning an errand that a stop left unplanned."""
        correction: Correction | None = None
        if row.correction and row.corrects and self.runs.exists(row.corrects):
            previous = list(self.runs.get(row.corrects).script.get("plan", []))
            correction = (str(row.correction), previous)
        self._queue_start(user, row.run_id,
                          self._start_job(user, row.run_id, row.instruction, correction))

    def _user_name(self, user_id: int) -> str:
        from errandbot.web.auth import UserStore

        found = UserStore(self.db).get(user_id)
        return found.name if found is not None else f"user-{user_id}"
