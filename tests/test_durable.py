"""The guarantees the runs take from DBOS Transact, checked with real processes on SQLite and
PostgreSQL: a workflow killed with ``kill -9`` while it waits for the person's answer is
recovered by a new process of the same executor, or taken over by another executor, and its
finished robot actions are not done again; an answer sent while no process runs it is kept; a
second answer to the same question is dropped; a process that only answers runs nothing.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from errandbot.durable import Client, executor_id, system_database_url
from errandbot.errors import InputError
from errandbot.store import Database
from pg import BACKENDS, database_for

CHILD = str(Path(__file__).with_name("durable_child.py"))


class Site:
    """A database, an action log and the child processes of one test."""

    def __init__(self, db: str, tmp_path: Path) -> None:
        self.db = db
        self.log = tmp_path / "actions.log"
        self.run_id = uuid.uuid4().hex[:12]
        self.procs: list[subprocess.Popen[str]] = []

    def start(self, mode: str, executor: str, *extra: str,
              **env: str) -> subprocess.Popen[str]:
        proc = subprocess.Popen([sys.executable, CHILD, mode, self.db, executor, str(self.log),
                                 self.run_id, *extra], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL,
                                env={**os.environ, **env})
        self.procs.append(proc)
        return proc

    def started_and_killed(self, executor: str, until: str | None = None, **env: str) -> None:
        """Start the workflow as ``executor``, and kill -9 its process while it waits (or,
        after an answer, once ``until`` is in the action log)."""
        proc = self.start("run", executor, **env)
        assert proc.stdout is not None
        for line in proc.stdout:
            if line.strip() == "asked":
                break
        else:
            pytest.fail(f"the workflow never asked: {proc.stderr.read() if proc.stderr else ''}")
        waiting_since(self)
        if until is not None:
            answer(self, "tuna")
            deadline = time.monotonic() + 30
            while until not in self.log.read_text(encoding="utf-8"):
                assert time.monotonic() < deadline, f"{until!r} never came"
                time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)

    def actions(self) -> list[str]:
        return self.log.read_text(encoding="utf-8").splitlines()

    def stop(self) -> None:
        for proc in self.procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait(timeout=30)


def waiting_since(site: Site) -> None:
    """Wait until the workflow has stored its wait's deadline (recv records it as a durable
    sleep): killed before that, a recovered run would wait afresh."""
    client = Client(site.db).start()
    try:
        deadline = time.monotonic() + 30
        while "DBOS.sleep" not in client.steps(site.run_id):
            assert time.monotonic() < deadline, "the workflow never started waiting"
            time.sleep(0.02)
    finally:
        client.stop()


def answer(site: Site, item: str) -> None:
    """Send ``item`` as the answer to the workflow's question, from a process that runs none."""
    client = Client(site.db).start()
    try:
        client.answer(site.run_id, "q1", item)
    finally:
        client.stop()


def lines(proc: subprocess.Popen[str], timeout: float = 90) -> list[dict[str, Any]]:
    out, err = proc.communicate(timeout=timeout)
    assert proc.returncode == 0, err[-2000:]
    return [json.loads(line) for line in out.splitlines() if line.startswith("{")]


@pytest.fixture(params=BACKENDS)
def site(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Site]:
    target = database_for(request.param, tmp_path)
    db = Database(target)  # errandbot's own tables first, as in every errandbot process
    db.open()
    db.close()
    found = Site(target, tmp_path)
    yield found
    found.stop()


@pytest.mark.slow
def test_killed_while_waiting_is_recovered_by_its_executor(site: Site) -> None:
    site.started_and_killed("exec-a")
    client = Client(site.db).start()
    try:
        assert client.status(site.run_id) == "PENDING"
        assert client.question(site.run_id)["options"] == ["tuna", "egg"]
        client.answer(site.run_id, "q1", "tuna")  # nobody runs it now: the message is kept
        client.answer(site.run_id, "q1", "tuna")  # the same answer again: dropped
        result = lines(site.start("serve", "exec-a"))[-1]["result"]
        assert result == {"item": "tuna", "again": None}
        assert client.status(site.run_id) == "SUCCESS"
    finally:
        client.stop()
    key = site.run_id
    assert site.actions() == [f"{key}:0 go subway", f"{key}:1 look menu", f"{key}:2 buy tuna"]


@pytest.mark.slow
def test_another_executor_takes_over_once(site: Site) -> None:
    site.started_and_killed("exec-a")
    first = site.start("recover", "exec-b", "exec-a")
    assert first.stdout is not None
    seen = [json.loads(first.stdout.readline()) for _ in range(2)]
    assert seen[1] == {"before": "PENDING"}  # launching took nothing of exec-a's
    second = site.start("recover", "exec-c", "exec-a")  # a second survivor asks as well
    time.sleep(1.0)
    answer(site, "egg")
    outputs = [seen + lines(first), lines(second)]
    assert sorted(len(out[-2]["recovered"]) for out in outputs) == [0, 1]
    assert all(out[-1]["result"] == {"item": "egg", "again": None} for out in outputs)
    assert [line.split(" ", 1)[1] for line in site.actions()] == ["go subway", "look menu",
                                                                  "buy egg"]


@pytest.mark.slow
def test_killed_in_an_action_it_is_issued_again_with_its_key(site: Site) -> None:
    site.started_and_killed("exec-a", until=":2 begin", DURABLE_SLOW="2")
    assert lines(site.start("serve", "exec-a"))[-1]["result"]["item"] == "tuna"
    key = site.run_id
    assert site.actions() == [f"{key}:0 go subway", f"{key}:1 look menu", f"{key}:2 begin",
                              f"{key}:2 buy tuna"]  # at least once: the robot sees the key


@pytest.mark.slow
def test_the_wait_expires_across_a_restart(site: Site) -> None:
    site.started_and_killed("exec-a", DURABLE_WAIT="8")
    time.sleep(8.5)  # the question's time runs out while no process runs the workflow
    began = time.monotonic()
    assert lines(site.start("serve", "exec-a"))[-1]["result"] == {"item": None, "again": None}
    # a fresh wait would take the whole 8 s after the launch; what is left is starting a
    # process and recovering (seen up to 5.6 s on 2 cores at load 7)
    assert time.monotonic() - began < 8.0
    assert [line.split(" ", 1)[1] for line in site.actions()] == ["go subway", "look menu"]


def test_where_dbos_keeps_its_state(tmp_path: Path) -> None:
    db = tmp_path / "errandbot.sqlite3"
    assert system_database_url(db) == f"sqlite:///{tmp_path / 'errandbot.dbos.sqlite3'}"
    url = "postgresql://errandbot@db.lab/errandbot"
    assert system_database_url(url) == "postgresql+psycopg://errandbot@db.lab/errandbot"
    with pytest.raises(InputError, match="in-memory"):
        system_database_url(":memory:")
    assert executor_id(8000).endswith(":8000")
    assert executor_id() != executor_id(8000)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="DBOS Transact keeps no executor liveness (no heartbeat "
                   "or lease; DBOS Conductor, a hosted service, does that): recover_workflows "
                   "takes a live executor's runs as readily as a dead one's")
def test_a_live_executors_runs_are_not_taken(site: Site) -> None:
    live = site.start("run", "exec-a")
    assert live.stdout is not None
    for line in live.stdout:
        if line.strip() == "asked":
            break
    waiting_since(site)
    survivor = site.start("recover", "exec-b", "exec-a")
    assert survivor.stdout is not None
    seen = [json.loads(survivor.stdout.readline()) for _ in range(3)]
    survivor.kill()
    assert seen[2] == {"recovered": []}, "exec-a is alive and waiting, yet its run was taken"
