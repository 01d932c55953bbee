"""The audit log (``errandbot.web.audit``) on a real SQLite database, and through a real
``errandbot serve``: answers racing, and a ``kill -9`` compared with the robot's stored log."""

from __future__ import annotations

import json
import signal
import threading
import time
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import select

from errandbot.store import Database
from errandbot.store.models import run_steps, runs
from errandbot.web.audit import AuditLog
from pg import BACKENDS, database_for
from web_harness import Server, running_server


def test_entries_per_person_and_run_newest_first(tmp_path: Path) -> None:
    log = AuditLog(Database(tmp_path / "a.sqlite3"))
    log.record("alice", "errand", "r1", instruction="Go to the Subway and buy @food@.")
    log.record("alice", "choose", "r1", outcome="applied", item="Egg", pose=None)
    log.record("bob", "errand", "r2", instruction="x")
    mine = log.entries(user="alice")
    assert [(e.action, e.outcome) for e in mine] == [("choose", "applied"), ("errand", "ok")]
    assert mine[0].detail == {"item": "Egg", "pose": None} and mine[0].at >= mine[1].at
    assert [e.user for e in log.entries(run_id="r2")] == ["bob"]
    assert len(log.entries(limit=1)) == 1


def test_unknown_actions_are_refused(tmp_path: Path) -> None:
    log = AuditLog(Database(tmp_path / "a.sqlite3"))
    with pytest.raises(ValueError, match="unknown audit action"):
        log.record("alice", "reboot")
    assert log.entries() == []


@pytest.mark.parametrize("backend", BACKENDS)
def test_robot_actions_are_audited_once_each_from_the_action_log(tmp_path: Path,
                                                                 backend: str) -> None:
    log = AuditLog(Database(database_for(backend, tmp_path)))
    calls = [{"skill": "go_to", "args": {}}, {"skill": "pick", "args": {}}]
    actions = [{"action": "navigate", "key": "r1:0", "ok": True, "attempt": 1, "args": {}},
               {"action": "open", "key": "r1-1-open", "ok": True, "attempt": 1, "args": {}},
               {"action": "capture", "key": None, "ok": True, "attempt": 1, "args": {}}]
    assert log.robot_actions("alice", "r1", actions[:1], calls) == 1
    assert log.robot_actions("alice", "r1", actions[:1], calls) == 0  # again: nothing new
    failed = {"action": "pick", "key": "r1:1", "ok": False, "attempt": 1, "args": {},
              "error": "dropped it"}
    assert log.robot_actions("alice", "r1", [*actions, failed], calls) == 3
    entries = list(reversed(log.entries(run_id="r1")))
    assert [(e.detail["n"], e.detail["command"], e.detail["skill"], e.outcome)
            for e in entries] == [(0, "navigate", "go_to", "done"), (1, "open", "pick", "done"),
                                  (2, "capture", None, "done"), (3, "pick", "pick", "failed")]
    assert entries[3].detail["error"] == "dropped it" and {e.user for e in entries} == {"alice"}


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_run_end_is_recorded_once(tmp_path: Path, backend: str) -> None:
    log = AuditLog(Database(database_for(backend, tmp_path)))
    assert log.record_once("alice", "run", "r1", outcome="succeeded") is True
    assert log.record_once("alice", "run", "r1", outcome="succeeded") is False
    assert log.record_once("alice", "run", "r2", outcome="succeeded") is True
    assert [e.run_id for e in log.entries(user="alice")] == ["r2", "r1"]


SUBWAY = "Go to the Subway and buy @food@."
FRIDGE = "Go to the fridge and give me @drink@."


def _waiting(kind: str) -> Any:
    return lambda v: v["status"] == "waiting" and (v.get("question") or {}).get("kind") == kind


def _start_approved(srv: Server, user: str, instruction: str) -> str:
    with srv.client(user) as c:
        run_id = str(c.post("/api/errands", json={"instruction": instruction}).json()["run_id"])
    view = srv.wait_for(user, run_id, _waiting("approve"))
    with srv.client(user) as c:
        r = c.post(f"/api/runs/{run_id}/answer",
                   json={"answer": "approve", "options_hash": view["question"]["options_hash"]})
        assert r.status_code == 200, r.text
    return run_id


def test_three_identical_answers_at_once_end_the_run_once_in_the_audit(tmp_path: Path) -> None:
    with running_server(tmp_path, users=("alice",)) as srv:
        run_id = _start_approved(srv, "alice", SUBWAY)
        question = srv.wait_for("alice", run_id, _waiting("choose"))["question"]
        body = {"variable": "food", "answer": "BLT", "options_hash": question["options_hash"]}
        outcomes: list[str] = []
        gate = threading.Barrier(3)

        def answer() -> None:
            with srv.client("alice") as c:
                gate.wait()
                outcomes.append(c.post(f"/api/runs/{run_id}/answer", json=body).json()["outcome"])

        threads = [threading.Thread(target=answer) for _ in range(3)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=60)
        assert sorted(outcomes) == ["applied", "duplicate", "duplicate"]
        srv.wait_for("alice", run_id, lambda v: v["status"] == "succeeded")
        time.sleep(1.5)  # the resumes the duplicates asked for have come and gone
        with srv.client("alice") as c:
            audit = c.get("/api/audit", params={"run_id": run_id}).json()
        assert [e["outcome"] for e in audit if e["action"] == "run"] == ["succeeded"]
        assert sorted(e["outcome"] for e in audit if e["action"] == "choose") == [
            "applied", "duplicate", "duplicate"]


def _robot_state(db: Database, run_id: str) -> tuple[dict[int, str], list[dict[str, Any]]]:
    with db.read() as conn:
        steps = dict(conn.execute(select(run_steps.c.idx, run_steps.c.status)
                                  .where(run_steps.c.run_id == run_id)).all())
        state = conn.execute(select(runs.c.robot_state).where(runs.c.run_id == run_id)).scalar()
    return steps, list(json.loads(state or "{}").get("log", []))


def _audited(db: Database, run_id: str) -> list[tuple[int, str, str | None]]:
    entries = [e for e in AuditLog(db).entries(run_id=run_id, limit=1000) if e.action == "robot"]
    return sorted((e.detail["n"], e.detail["command"], e.detail["key"]) for e in entries)


def test_a_kill_9_loses_no_robot_action_from_the_audit(tmp_path: Path) -> None:
    """kill -9 in the middle of the fridge errand's second step, after the robot went to the
    fridge: that navigation is in the audit already; started again, the run finishes, and the
    audit holds every action of the robot's stored log once, no more."""
    srv = Server(tmp_path, {"ERRANDBOT_SIM_STEP_DELAY": "1.0"}, users=("alice",))
    srv.start()
    db = Database(srv.db)
    try:
        run_id = _start_approved(srv, "alice", FRIDGE)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            steps, log = _robot_state(db, run_id)
            if steps.get(1) == "started" and [e["action"] for e in log] == ["navigate"]:
                break
            time.sleep(0.01)
        else:
            raise AssertionError("the run did not reach its second step")
        assert srv.proc is not None
        srv.proc.send_signal(signal.SIGKILL)
        srv.proc.wait(timeout=10)
        srv.proc = None
        steps, log = _robot_state(db, run_id)
        assert steps[1] == "started" and [e["action"] for e in log] == ["navigate"]
        assert _audited(db, run_id) == [(0, "navigate", f"{run_id}:0")]
        srv.start()
        view = srv.wait_for("alice", run_id, _waiting("choose"))
        with srv.client("alice") as c:
            c.post(f"/api/runs/{run_id}/answer",
                   json={"variable": "drink", "answer": "Georgia",
                         "options_hash": view["question"]["options_hash"]})
        srv.wait_for("alice", run_id, lambda v: v["status"] == "succeeded")
        _, log = _robot_state(db, run_id)
        assert [e["action"] for e in log] == ["navigate", "open", "capture", "pick", "navigate",
                                              "hand_over"]
        assert _audited(db, run_id) == [(n, e["action"], e["key"]) for n, e in enumerate(log)]
    finally:
        srv.stop()
        db.close()
