"""Durable runs in one process, on SQLite and PostgreSQL, with the real simulated robot and the
real OCR reader: steps and robot state recorded as the run goes, questions with their options'
hash, answers checked and logged, resume after a stop, replay of an action done before a crash,
expiry, cancel. Scripted answers stand in only for the person.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import update

from errandbot.channels.base import Event
from errandbot.channels.scripted import ScriptedChannel
from errandbot.compiler import Compiler
from errandbot.errors import ChoiceError, InputError
from errandbot.places import PlaceMap
from errandbot.robot.sim import SimRobot
from errandbot.runs import AnswerRejected, RunRecord, RunStore, options_hash
from errandbot.runtime import Runner, RunReport
from errandbot.script import TaskScript
from errandbot.skills import SkillLibrary
from errandbot.status import ACTIVE, RunStatus
from errandbot.store import HEAD, Database
from errandbot.store.models import run_steps, runs
from errandbot.vision.reader import ReaderVision
from pg import BACKENDS, database_for

SUBWAY = {"instruction": "Go to the Subway and buy @food@.",
          "plan": ["Go to the Subway", "Buy @food@"]}
FRIDGE = {"instruction": "Go to the fridge and give me @drink@.",
          "plan": ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]}


@pytest.fixture(scope="module")
def world() -> PlaceMap:
    return PlaceMap.named("eng2")


@pytest.fixture(scope="module")
def skills() -> SkillLibrary:
    return SkillLibrary.builtin()


@pytest.fixture(scope="module")
def vision() -> ReaderVision:
    reader = ReaderVision()
    reader.start()
    return reader


@pytest.fixture(params=BACKENDS)
def store(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[RunStore]:
    db = Database(database_for(request.param, tmp_path))
    db.open()
    yield RunStore(db)
    db.close()


class Harness:
    """Starts and resumes runs of one script the way the command line does."""

    def __init__(self, store: RunStore, world: PlaceMap, skills: SkillLibrary,
                 vision: ReaderVision, data: dict[str, Any], tmp: Path) -> None:
        self.store, self.world, self.skills, self.vision = store, world, skills, vision
        calls = Compiler(skills, world).compile_all(data["plan"])
        self.script = TaskScript(data["instruction"], data["plan"], calls)
        self.tmp = tmp

    def start(self, choices: dict[str, str], timeout: float = 3600.0) -> RunRecord:
        robot = SimRobot(self.world)
        record = RunRecord(run_id=os.urandom(6).hex(), instruction=self.script.instruction,
                           status="running", script=self.script.to_dict(),
                           world=self.world.name, choices=choices, approve=True,
                           robot_state=robot.state(), answer_timeout=timeout)
        return self.store.create(record)

    def go(self, run_id: str, channel: ScriptedChannel | None = None) -> RunReport:
        record = self.store.claim(run_id)
        report = self.store.report(run_id)
        robot = SimRobot.from_state(self.world, record.robot_state or {})
        robot.connect()
        runner = Runner(robot, self.vision, self.skills, self.world,
                        channel or ScriptedChannel(choices=record.choices),
                        images_dir=self.tmp / "images", journal=self.store.journal(run_id))
        return runner.run(self.script, report, dict(record.bindings))


def keyed(log: list[dict[str, Any]]) -> list[str]:
    return [e["key"] for e in log if e["key"] is not None]


def test_migrations_head_matches_the_scripts() -> None:
    from alembic.script import ScriptDirectory

    import errandbot.store

    scripts = ScriptDirectory(str(Path(errandbot.store.__file__).parent / "migrations"))
    assert scripts.get_current_head() == HEAD


def test_sqlite_is_durable_and_locks_for_writes(tmp_path: Path) -> None:
    db = Database(tmp_path / "x.sqlite3")
    with db.read() as conn:
        assert conn.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
        assert conn.exec_driver_sql("PRAGMA synchronous").scalar() == 2
        assert conn.exec_driver_sql("PRAGMA busy_timeout").scalar() == 30000
    other = Database(tmp_path / "x.sqlite3", busy_timeout=0.2)
    with db.write() as conn:
        conn.execute(update(runs).values(status="x"))
        with pytest.raises(Exception, match="locked"), other.write() as conn2:
            conn2.exec_driver_sql("SELECT 1")
    assert db.integrity_check() == "ok"
    db.close()
    other.close()


def test_a_run_records_every_step_and_the_robot_log(store: RunStore, world: PlaceMap,
                                                    skills: SkillLibrary, vision: ReaderVision,
                                                    tmp_path: Path) -> None:
    h = Harness(store, world, skills, vision, SUBWAY, tmp_path)
    record = h.start({"food": "Chili Chicken"})
    report = h.go(record.run_id)
    assert report.status == "succeeded" and report.bindings == {"food": "Chili Chicken"}
    stored = store.report(record.run_id)
    assert stored.to_dict() == report.to_dict()
    log = store.robot_log(record.run_id)
    assert keyed(log) == [f"{record.run_id}:0", f"{record.run_id}:1"]
    assert [e["action"] for e in log] == ["navigate", "capture", "buy"]
    [question] = store.questions(record.run_id)
    assert question["status"] == "answered" and question["item"] == "Chili Chicken"
    assert question["options_hash"] == options_hash(report.options_json()["food"])
    [answer] = store.answers(record.run_id)
    assert answer["source"] == "up-front" and answer["outcome"] == "applied"
    assert store.get(record.run_id).owner is None


def test_answer_later_then_resume(store: RunStore, world: PlaceMap, skills: SkillLibrary,
                                  vision: ReaderVision, tmp_path: Path) -> None:
    h = Harness(store, world, skills, vision, SUBWAY, tmp_path)
    run_id = h.start({}).run_id
    report = h.go(run_id)
    assert report.status == "waiting"
    question = store.question(run_id)
    assert question is not None and question["variable"] == "food"
    with pytest.raises(AnswerRejected, match="has not asked about @drink@"):
        store.answer(run_id, "drink", "Georgia")
    with pytest.raises(AnswerRejected, match="options for @food@ changed"):
        store.answer(run_id, "food", "Egg", expected_hash="0000000000000000")
    with pytest.raises(ChoiceError, match="not among the options"):
        store.answer(run_id, "food", "Pizza")
    first = store.answer(run_id, "food", "egg", expected_hash=question["options_hash"])
    assert first.outcome == "applied" and first.item == "Egg"
    again = store.answer(run_id, "food", "Egg")
    assert again.outcome == "duplicate"
    with pytest.raises(AnswerRejected, match="no longer pending"):
        store.answer(run_id, "food", "BLT")
    outcomes = [a["outcome"] for a in store.answers(run_id)]
    assert outcomes == ["rejected", "rejected", "rejected", "applied", "duplicate", "rejected"]
    looks_before = store.get(run_id).looks
    done = h.go(run_id)
    assert done.status == "succeeded" and done.bindings == {"food": "Egg"}
    log = store.robot_log(run_id)
    assert keyed(log) == [f"{run_id}:0", f"{run_id}:1"]
    assert [e["action"] for e in log].count("capture") == 1
    assert store.get(run_id).looks == looks_before
    # a retried request that arrives after the run ended is still the same answer, applied once
    assert store.answer(run_id, "food", "Egg").outcome == "duplicate"
    with pytest.raises(AnswerRejected, match="succeeded"):
        store.answer(run_id, "food", "BLT")


def test_an_action_done_before_a_crash_is_replayed(store: RunStore, world: PlaceMap,
                                                   skills: SkillLibrary, vision: ReaderVision,
                                                   tmp_path: Path) -> None:
    h = Harness(store, world, skills, vision, FRIDGE, tmp_path)
    run_id = h.start({"drink": "Georgia"}).run_id
    assert h.go(run_id).status == "succeeded"
    with store.db.write() as conn:
        conn.execute(update(run_steps).where(run_steps.c.run_id == run_id, run_steps.c.idx >= 1)
                     .values(status="started"))
        conn.execute(update(runs).where(runs.c.run_id == run_id)
                     .values(status="running", owner=f"{os.uname().nodename}:999999999"))
    report = h.go(run_id)
    assert report.status == "succeeded"
    assert [t.detail.get("replayed") for t in report.trace] == [None, True, True, True]
    log = store.robot_log(run_id)
    assert keyed(log) == [f"{run_id}:0", f"{run_id}-1-open", f"{run_id}:1", f"{run_id}:2",
                          f"{run_id}:3"]
    actions = [e["action"] for e in log]
    assert actions.count("pick") == 1 and actions.count("hand_over") == 1
    assert len(keyed(log)) == len(set(keyed(log)))
    robot = SimRobot.from_state(world, store.get(run_id).robot_state or {})
    assert "Georgia Emerald Mountain Blend" not in robot.container_items(
        "/eng2/7f/room73B2-fridge-front")
    assert robot.holding is None


def test_a_question_expires_and_is_asked_again(store: RunStore, world: PlaceMap,
                                               skills: SkillLibrary, vision: ReaderVision,
                                               tmp_path: Path) -> None:
    now = [time.time()]
    store.clock = lambda: now[0]  # the store's clock, moved on by hand: no sleeping
    h = Harness(store, world, skills, vision, SUBWAY, tmp_path)
    run_id = h.start({}, timeout=0.3).run_id
    assert h.go(run_id).status == "waiting"
    first = store.question(run_id)
    assert first is not None
    assert store.get(run_id).status == "waiting"
    now[0] += 0.5
    record = store.get(run_id)
    assert record.status == "waiting-expired"
    assert [r.status for r in store.list() if r.run_id == run_id] == ["waiting-expired"]
    with pytest.raises(AnswerRejected, match="expired"):
        store.answer(run_id, "food", "Egg")
    assert h.go(run_id).status == "waiting"
    second = store.question(run_id)
    assert second is not None and second["id"] != first["id"]
    assert second["options_hash"] == first["options_hash"]
    store.answer(run_id, "food", "BLT")
    done = h.go(run_id)
    assert done.status == "succeeded" and done.bindings == {"food": "BLT"}


def test_cancel_a_waiting_run(store: RunStore, world: PlaceMap, skills: SkillLibrary,
                              vision: ReaderVision, tmp_path: Path) -> None:
    h = Harness(store, world, skills, vision, SUBWAY, tmp_path)
    run_id = h.start({}).run_id
    h.go(run_id)
    record = store.cancel(run_id)
    assert record.status == "cancelled"
    report = store.report(run_id)
    assert [t.status for t in report.trace] == ["done", "skipped"]
    assert report.question is None
    with pytest.raises(AnswerRejected, match="cancelled"):
        store.answer(run_id, "food", "Egg")
    assert store.claim(run_id).status == "cancelled"


def test_cancel_while_running_stops_at_the_next_step(store: RunStore, world: PlaceMap,
                                                     skills: SkillLibrary, vision: ReaderVision,
                                                     tmp_path: Path) -> None:
    h = Harness(store, world, skills, vision, FRIDGE, tmp_path)
    run_id = h.start({"drink": "Boss"}).run_id

    def person(event: Event) -> None:
        if event.kind == "action" and event.data["skill"] == "pick":
            assert store.cancel(run_id).status == "running"

    report = h.go(run_id, ScriptedChannel(choices={"drink": "Boss"}, on_event=person))
    assert report.status == "cancelled"
    assert [t.status for t in report.trace] == ["done", "done", "skipped", "skipped"]
    assert store.get(run_id).status == "cancelled"
    assert [e["action"] for e in store.robot_log(run_id)][-1] == "pick"


def test_a_run_owned_by_a_live_process_is_not_taken_over(store: RunStore, world: PlaceMap,
                                                         skills: SkillLibrary,
                                                         vision: ReaderVision,
                                                         tmp_path: Path) -> None:
    h = Harness(store, world, skills, vision, SUBWAY, tmp_path)
    run_id = h.start({}).run_id
    with store.db.write() as conn:
        conn.execute(update(runs).where(runs.c.run_id == run_id)
                     .values(owner=f"{os.uname().nodename}:{os.getppid()}"))
    with pytest.raises(InputError, match="being run by"):
        store.claim(run_id)
    assert store.cancel(run_id).cancel_requested is True
    with pytest.raises(InputError, match="no run with id"):
        store.get("nonexistent")
    assert store.get(run_id[:6]).run_id == run_id


def test_plan_approval_question(store: RunStore, world: PlaceMap, skills: SkillLibrary,
                                vision: ReaderVision, tmp_path: Path) -> None:
    h = Harness(store, world, skills, vision, SUBWAY, tmp_path)
    record = h.start({})
    store.set_status(record.run_id, "waiting", "needs approval")
    question = store.ask_approval(record.run_id, 3600)
    assert question["kind"] == "approve" and [o["item"] for o in question["options"]] == [
        "approve", "reject"]
    assert json.loads(question["options"][0]["description"])["plan"] == SUBWAY["plan"]
    assert store.ask_approval(record.run_id, 3600)["id"] == question["id"]
    assert store.approval(record.run_id) is None
    store.answer(record.run_id, None, "approve", kind="approve")
    assert store.approval(record.run_id) == "approve"
    assert store.answer(record.run_id, None, "approve", kind="approve").outcome == "duplicate"


@pytest.mark.parametrize(("x", "outcome"), [(0.25, "done"), (3.0, "failed")])
def test_a_placed_pose_goes_to_the_hand_over_checked_again(
        world: PlaceMap, skills: SkillLibrary, vision: ReaderVision, tmp_path: Path,
        x: float, outcome: str) -> None:
    """The pose the person placed the drink at (the web's spatial view) is given to the pass
    step at the desk; one off the desk's surface is refused before the robot moves."""
    desk = "/eng2/7f/room73B2-desk-front"
    calls = Compiler(skills, world).compile_all(FRIDGE["plan"])
    script = TaskScript(FRIDGE["instruction"], FRIDGE["plan"], calls)
    robot = SimRobot(world)
    robot.connect()
    item = "Georgia Emerald Mountain Blend"
    pose = {"frame": desk, "x": x, "y": -0.1, "z": 0.72, "yaw": 30.0, "item": item}
    runner = Runner(robot, vision, skills, world, ScriptedChannel(choices={"drink": "Georgia"}),
                    images_dir=tmp_path / "images", placements={"drink": pose})
    report = runner.run(script)
    assert report.bindings["drink"] == item
    last = report.trace[-1]
    assert last.skill == "pass" and last.status == outcome
    if outcome == "done":
        assert last.detail["pose"] == {k: pose[k] for k in ("frame", "x", "y", "z", "yaw")}
        assert robot.state()["placed"][desk][0]["item"] == item
    else:
        assert "refused placement" in str(last.detail.get("error"))
        assert robot.holding == item and robot.log[-1]["action"] != "hand_over"


def test_what_the_web_reads_through_the_store(store: RunStore, world: PlaceMap,
                                              skills: SkillLibrary, vision: ReaderVision,
                                              tmp_path: Path) -> None:
    """The web server asks the store, never the runs table: which runs exist, their statuses in
    one read, the active ones, and the poses placed for a run."""
    h = Harness(store, world, skills, vision, SUBWAY, tmp_path)
    running = h.start({}).run_id
    waiting = h.start({}).run_id
    store.set_status(waiting, "waiting")
    assert store.exists(running) and not store.exists(running[:4]) and not store.exists("nope")
    found = store.statuses([running, waiting, "nope", running])
    assert set(found) == {running, waiting}
    assert found[running].status == RunStatus.RUNNING and found[waiting].status == "waiting"
    assert set(store.ids_with_status(ACTIVE)) == {running, waiting}
    assert store.ids_with_status([RunStatus.SUCCEEDED]) == []
    desk = "/eng2/7f/room73B2-desk-front"
    store.place(waiting, "q1", "drink", "Boss Coffee", desk, 0.25, -0.1, 0.72, 30.0, user_id=1)
    store.place(waiting, "q2", "drink", "Pocari Sweat", desk, 0.1, 0.0, 0.72, 0.0, user_id=1)
    log = store.placement_log(waiting)
    assert [(p["item"], p["x"]) for p in log] == [("Boss Coffee", 0.25), ("Pocari Sweat", 0.1)]
    assert store.placements(waiting)["drink"]["item"] == "Pocari Sweat"  # the latest one
    assert store.placement_log(running) == []


def test_a_named_thing_in_a_closed_fridge_is_reached_by_opening_it(
        world: PlaceMap, skills: SkillLibrary) -> None:
    """A plan for a named drink has no open step (a look for ``@drink@`` opens the fridge
    itself): the runtime opens the container before the find, once for the visit, and the
    robot picks from it; the open is in the step's detail."""
    plan = ["Go to the fridge", "Find the Boss Coffee", "Pick the Boss Coffee", "Go to the @user@",
            "Pass"]
    script = TaskScript("Bring me a Boss Coffee from the fridge", plan,
                        Compiler(skills, world).compile_all(plan))
    robot = SimRobot(world)
    robot.connect()
    report = Runner(robot, ReaderVision(), skills, world, ScriptedChannel()).run(script)
    assert report.status == RunStatus.SUCCEEDED, report.error
    assert [e["action"] for e in robot.log].count("open") == 1
    assert report.trace[1].detail["opened"]["container"] == "fridge"
    assert "opened" not in report.trace[2].detail
