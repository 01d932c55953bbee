"""Crash tests: ``kill -9`` the ``errandbot run`` process at step boundaries and in the middle of
steps of both demo errands, then ``errandbot runs resume``: the run finishes, every robot action
happened exactly once in the robot's stored log, the options are those of an uninterrupted run,
no answer is lost, and the database is intact. On SQLite and on PostgreSQL.

The library is seeded with the two errands' compiled scripts (the deterministic compiler, no
model), so every ``errandbot run`` recalls its script and no process loads the planner; the
kill points are found by polling the database for what the run has recorded, while
``ERRANDBOT_SIM_STEP_DELAY`` makes each robot action last long enough to land inside it.
Also here: the command-line side of durable runs (``runs list|show|answer|approve|resume|
cancel``), and the plan-approval path (the plan waits for ``runs approve``).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import select, text

from errandbot.compiler import Compiler
from errandbot.embed import Embedder
from errandbot.library import StoredTask, TaskLibrary
from errandbot.places import PlaceMap
from errandbot.runs import REJECT, RunStore
from errandbot.script import TaskScript
from errandbot.skills import SkillLibrary
from errandbot.store import Database
from errandbot.store.models import answers, run_steps, runs
from pg import BACKENDS, database_for

DELAY = "0.3"


@dataclass(frozen=True)
class Errand:
    instruction: str
    plan: list[str]
    choose: str
    binding: str
    actions: list[str]
    """The keyed robot actions, in order, each of which must be in the log exactly once."""


SUBWAY = Errand("Go to the Subway and buy @food@.", ["Go to the Subway", "Buy @food@"],
                "food=Chili Chicken", "Chili Chicken", ["navigate", "buy"])
FRIDGE = Errand("Go to the fridge and give me @drink@.",
                ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"],
                "drink=Georgia", "Georgia Emerald Mountain Blend",
                ["navigate", "open", "pick", "navigate", "hand_over"])


@dataclass
class Site:
    """One database (seeded with both errands) and the data directory the commands use."""

    db: str
    data: Path
    database: Database

    def cli(self, *args: str, delay: str = "0", timeout: float = 300,
            check: int | None = None) -> subprocess.CompletedProcess[str]:
        proc = subprocess.run([sys.executable, "-m", "errandbot.cli", *args, "--db", self.db],
                              capture_output=True, text=True, env=self.env(delay),
                              timeout=timeout, stdin=subprocess.DEVNULL)
        if check is not None:
            assert proc.returncode == check, proc.stdout[-2000:] + proc.stderr[-2000:]
        return proc

    def env(self, delay: str) -> dict[str, str]:
        return {**os.environ, "ERRANDBOT_DATA_DIR": str(self.data),
                "ERRANDBOT_SIM_STEP_DELAY": delay}

    def start(self, *args: str, delay: str = DELAY) -> subprocess.Popen[str]:
        return subprocess.Popen([sys.executable, "-m", "errandbot.cli", *args, "--db", self.db],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env=self.env(delay), stdin=subprocess.DEVNULL)

    def newest_run(self, since: float) -> str | None:
        with self.database.read() as conn:
            row = conn.execute(select(runs.c.run_id).where(runs.c.created_at >= since)
                               .order_by(runs.c.created_at.desc()).limit(1)).first()
        return str(row[0]) if row else None

    def snapshot(self, run_id: str) -> dict[str, Any]:
        with self.database.read() as conn:
            steps = dict(conn.execute(select(run_steps.c.idx, run_steps.c.status)
                                      .where(run_steps.c.run_id == run_id)).all())
            row = conn.execute(select(runs.c.status, runs.c.options, runs.c.robot_state)
                               .where(runs.c.run_id == run_id)).one()
        log = json.loads(row.robot_state or "{}").get("log", [])
        return {"steps": steps, "status": row.status, "looked": row.options != "{}",
                "keys": [e["key"] for e in log if e["key"]]}

    def show(self, run_id: str, cli: bool = False) -> dict[str, Any]:
        """What ``errandbot runs show ID --json`` prints (read in process unless ``cli``)."""
        if cli:
            out: dict[str, Any] = json.loads(self.cli("runs", "show", run_id, "--json",
                                                      check=0).stdout)
            return out
        store = RunStore(self.database)
        data = store.report(run_id).to_dict()
        data["robot_log"] = store.robot_log(run_id)
        data["answers"] = store.answers(run_id)
        return data

    def integrity(self) -> str:
        if self.database.dialect == "sqlite":
            return self.database.integrity_check()
        with self.database.write() as conn:
            conn.execute(text("CREATE EXTENSION IF NOT EXISTS amcheck"))
            indexes = conn.execute(text(
                "SELECT c.oid FROM pg_index i JOIN pg_class c ON c.oid = i.indexrelid "
                "JOIN pg_namespace n ON n.oid = c.relnamespace WHERE n.nspname = 'public'"
            )).scalars().all()
            for oid in indexes:
                conn.execute(text("SELECT bt_index_check(CAST(:oid AS regclass), true)"),
                             {"oid": oid})
        return "ok"


def seed(db: str) -> None:
    """Store both errands' compiled scripts as approved tasks (what a first run would store)."""
    skills, world = SkillLibrary.builtin(), PlaceMap.named("eng2")
    compiler = Compiler(skills, world)
    with TaskLibrary(db, Embedder()) as library:
        for errand in (SUBWAY, FRIDGE):
            script = TaskScript(errand.instruction, errand.plan, compiler.compile_all(errand.plan))
            library.save(StoredTask(errand.instruction, script.variables, errand.plan,
                                    script.to_dict()))


@pytest.fixture(scope="module", params=BACKENDS)
def site(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
         ) -> Iterator[Site]:
    data = tmp_path_factory.mktemp(f"crash-{request.param}")
    db = database_for(request.param, data)
    seed(db)
    database = Database(db)
    database.open()
    yield Site(db, data, database)
    database.close()


@pytest.fixture(scope="module")
def reference(site: Site) -> dict[str, dict[str, Any]]:
    """An uninterrupted run of each errand (recalled, not planned)."""
    out = {}
    for errand in (SUBWAY, FRIDGE):
        proc = site.cli("run", errand.instruction, "--yes", "--choose", errand.choose, "--json",
                        check=0)
        report = json.loads(proc.stdout)
        assert report["reused"] is True and report["status"] == "succeeded"
        out[errand.instruction] = report
    return out


Condition = Callable[[dict[str, Any]], bool]


def started(k: int) -> Condition:
    return lambda s: s["steps"].get(k) == "started"


def finished(k: int) -> Condition:
    return lambda s: s["steps"].get(k) == "done"


def looked(s: dict[str, Any]) -> bool:
    return bool(s["looked"])


SUBWAY_POINTS: list[tuple[str, Condition]] = [
    ("step 1 running (navigating)", started(0)),
    ("after step 1", finished(0)),
    ("step 2 running (looking at the menu)", started(1)),
    ("step 2 running (options read, buying)", looked),
    ("after step 2", finished(1)),
]
FRIDGE_POINTS: list[tuple[str, Condition]] = [
    ("step 1 running (navigating)", started(0)),
    ("after step 1", finished(0)),
    ("step 2 running (opening the fridge, looking)", started(1)),
    ("step 2 running (options read, picking)", looked),
    ("after step 2", finished(1)),
    ("step 3 running (navigating to the desk)", started(2)),
    ("after step 3", finished(2)),
    ("step 4 running (handing over)", started(3)),
    ("after step 4", finished(3)),
]


def kill_when(site: Site, proc: subprocess.Popen[str], since: float, when: Condition,
              run_id: str | None = None, limit: float = 120) -> tuple[str, dict[str, Any]]:
    """Poll the database until ``when`` holds for the run, then SIGKILL the process."""
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        run_id = run_id or site.newest_run(since)
        if run_id is not None:
            snap = site.snapshot(run_id)
            if when(snap):
                proc.send_signal(signal.SIGKILL)
                proc.wait(timeout=30)
                return run_id, site.snapshot(run_id)
        if proc.poll() is not None:
            raise AssertionError(f"the run ended before the kill point: {proc.stderr.read()}")
        time.sleep(0.005)
    proc.kill()
    raise AssertionError("kill point not reached in time")


def check_finished(site: Site, run_id: str, errand: Errand, reference: dict[str, Any],
                   cli: bool = False) -> None:
    """The resumed run's report, robot log, answers and database after a crash."""
    shown = site.show(run_id, cli=cli)
    assert shown["status"] == "succeeded", shown["error"]
    assert [t["status"] for t in shown["trace"]] == ["done"] * len(errand.plan)
    var = errand.choose.split("=", 1)[0]
    assert shown["bindings"][var] == errand.binding
    assert shown["options"] == reference["options"]
    log = shown["robot_log"]
    keyed = [e for e in log if e["key"] is not None]
    assert [e["action"] for e in keyed] == errand.actions, log
    keys = [e["key"] for e in keyed]
    assert len(keys) == len(set(keys)) and all(k.startswith(run_id) for k in keys)
    assert [e["action"] for e in log].count("capture") == 1
    applied = [a for a in shown["answers"] if a["outcome"] == "applied"]
    assert [(a["variable"], a["text"]) for a in applied] == [tuple(errand.choose.split("=", 1))]
    assert site.integrity() == "ok"


@pytest.mark.parametrize("errand", [SUBWAY, FRIDGE], ids=["subway", "fridge"])
def test_kill_at_every_step_and_resume(site: Site, reference: dict[str, dict[str, Any]],
                                       errand: Errand) -> None:
    points = SUBWAY_POINTS if errand is SUBWAY else FRIDGE_POINTS
    reached = []
    for name, when in points:
        since = time.time() - 0.01
        proc = site.start("run", errand.instruction, "--yes", "--choose", errand.choose,
                          "--json")
        run_id, snap = kill_when(site, proc, since, when)
        reached.append((name, snap["steps"], snap["keys"]))
        resumed = site.cli("runs", "resume", run_id, "--json", check=0)
        assert json.loads(resumed.stdout)["status"] == "succeeded"
        check_finished(site, run_id, errand, reference[errand.instruction])
    again = site.cli("runs", "resume", run_id, "--json", check=0)
    assert json.loads(again.stdout)["trace"] == json.loads(resumed.stdout)["trace"]
    check_finished(site, run_id, errand, reference[errand.instruction], cli=True)
    for name, steps, keys in reached:
        print(f"{site.database.dialect} {errand.plan[0]!r}: killed at {name}: steps {steps}, "
              f"robot keys {len(keys)}")


def test_an_answer_given_later_survives_a_crash_of_the_resume(
        site: Site, reference: dict[str, dict[str, Any]]) -> None:
    proc = site.cli("run", FRIDGE.instruction, "--yes", "--json", check=4)
    waiting = json.loads(proc.stdout)
    run_id = waiting["run_id"]
    assert waiting["status"] == "waiting" and waiting["question"]["variable"] == "drink"
    digest = waiting["question"]["options_hash"]
    site.cli("runs", "answer", run_id, "drink=Georgia", "--options-hash", digest, check=0)
    since = time.time()
    resume = site.start("runs", "resume", run_id, "--json")
    kill_when(site, resume, since, started(2), run_id=run_id)
    site.cli("runs", "resume", run_id, "--json", check=0)
    check_finished(site, run_id, FRIDGE, reference[FRIDGE.instruction])
    listed = json.loads(site.cli("runs", "list", "--json", check=0).stdout)
    assert {"run_id": run_id, "status": "succeeded"}.items() <= next(
        r for r in listed if r["run_id"] == run_id).items()


def test_cancel_a_running_errand(site: Site) -> None:
    since = time.time()
    proc = site.start("run", FRIDGE.instruction, "--yes", "--choose", FRIDGE.choose, "--json",
                      delay="1.5")
    deadline = time.monotonic() + 120
    run_id = None
    while time.monotonic() < deadline:
        run_id = site.newest_run(since)
        if run_id and site.snapshot(run_id)["steps"].get(0) == "started":
            break
        time.sleep(0.01)
    assert run_id is not None
    cancel = site.cli("runs", "cancel", run_id, "--wait", "60", check=0)
    out, err = proc.communicate(timeout=120)
    assert f"run {run_id} cancelled" in cancel.stdout
    report = json.loads(out)
    assert proc.returncode == 1 and report["status"] == "cancelled"
    assert [t["status"] for t in report["trace"]] == ["done", "skipped", "skipped", "skipped"]
    shown = site.show(run_id, cli=True)
    assert shown["status"] == "cancelled"
    actions = [e["action"] for e in shown["robot_log"]]
    assert actions[0] == "navigate" and not {"pick", "navigate", "hand_over"} & set(actions[1:])
    again = site.cli("runs", "resume", run_id, "--json", check=1)
    assert json.loads(again.stdout)["status"] == "cancelled"


def test_runs_commands_refuse_bad_input(site: Site) -> None:
    proc = site.cli("runs", "show", "nope", check=2)
    assert "no run with id 'nope'" in proc.stderr
    site.cli("runs", "answer", check=2)
    proc = site.cli("run", SUBWAY.instruction, "--yes", "--json", check=4)
    run_id = json.loads(proc.stdout)["run_id"]
    assert "expected VAR=TEXT" in site.cli("runs", "answer", run_id, "food", check=2).stderr
    assert "not among the options" in site.cli("runs", "answer", run_id, "food=Pizza",
                                               check=3).stderr
    assert "has not asked about @drink@" in site.cli("runs", "answer", run_id, "drink=x",
                                                     check=2).stderr
    with site.database.read() as conn:
        logged = conn.execute(select(answers.c.outcome).where(answers.c.run_id == run_id)
                              ).scalars().all()
    assert logged == ["rejected", "rejected"]
    site.cli("runs", "cancel", run_id, check=0)


def test_plan_approval_answer_and_resume(tmp_path: Path) -> None:
    site = Site(str(tmp_path / "db.sqlite3"), tmp_path, Database(tmp_path / "db.sqlite3"))
    proc = site.cli("run", FRIDGE.instruction, "--json", check=4)
    report = json.loads(proc.stdout)
    run_id = report["run_id"]
    assert report["status"] == "waiting" and report["question"]["kind"] == "approve"
    assert site.cli("runs", "resume", run_id, "--json", check=4).stdout
    assert "answer recorded" in site.cli("runs", "approve", run_id, check=0).stdout
    waiting = json.loads(site.cli("runs", "resume", run_id, "--json", check=4).stdout)
    assert waiting["question"]["variable"] == "drink"
    site.cli("runs", "answer", run_id, "drink=Boss", check=0)
    done = json.loads(site.cli("runs", "resume", run_id, "--json", check=0).stdout)
    assert done["status"] == "succeeded" and done["bindings"]["drink"] == "Boss Coffee"
    tasks = json.loads(site.cli("library", "list", "--json", check=0).stdout)
    assert [t["instruction"] for t in tasks] == [FRIDGE.instruction]
    site.database.close()


def test_a_rejected_plan_ends_the_run_cancelled_on_resume(tmp_path: Path) -> None:
    """A rejection stored for a waiting approval (as the web page sends it) ends the run as
    cancelled when it is resumed, without the robot moving."""
    site = Site(str(tmp_path / "db.sqlite3"), tmp_path, Database(tmp_path / "db.sqlite3"))
    report = json.loads(site.cli("run", FRIDGE.instruction, "--json", check=4).stdout)
    run_id = report["run_id"]
    store = RunStore(site.database)
    store.answer(run_id, None, REJECT, kind="approve", source="web")
    ended = json.loads(site.cli("runs", "resume", run_id, "--json", check=1).stdout)
    assert ended["status"] == "cancelled", ended
    shown = json.loads(site.cli("runs", "show", run_id, "--json", check=0).stdout)
    assert shown["robot_log"] == []
    site.database.close()
