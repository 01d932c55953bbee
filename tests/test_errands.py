"""The errand flow in one process, as every front end calls it: plan, wait for approval, store,
run on the simulated robot, save the task, recall it for the same errand in other words, and
cancel. Real parts throughout (the parser plans, the real embedder recalls, SQLite stores);
scripted answers stand in only for the person."""

from __future__ import annotations

from pathlib import Path

import pytest

from errandbot import errands
from errandbot.app import App
from errandbot.channels.scripted import ScriptedChannel
from errandbot.config import Config
from errandbot.errors import InputError, PlanError
from errandbot.runs import APPROVE, RunRecord
from errandbot.runtime import RunReport, TraceEntry

ERRAND = "Go to the Subway."


@pytest.fixture
def app(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> App:
    monkeypatch.setenv("ERRANDBOT_DATA_DIR", str(tmp_path / "data"))
    return App(Config(), db=str(tmp_path / "errandbot.sqlite3"))


def test_a_plan_waits_for_approval_then_runs_and_is_saved(app: App) -> None:
    report = errands.errand(app, ERRAND, ScriptedChannel(approve=False), None, {})
    assert report.status == "waiting"
    assert report.question is not None and report.question["kind"] == "approve"
    assert app.runs.get(report.run_id).status == "waiting"
    assert app.library.list() == []  # nothing is saved before the run got anywhere

    app.runs.answer(report.run_id, None, APPROVE, None, kind="approve")
    done = errands.resume(app, report.run_id, lambda choices: ScriptedChannel(choices=choices),
                          None)
    assert done.status == "succeeded", done.error
    assert [t.skill for t in done.trace] == ["go_to"]
    record = app.runs.get(report.run_id)
    assert record.status == "succeeded" and record.task_id is not None
    assert [t.instruction for t in app.library.list()] == [ERRAND]

    again = errands.errand(app, "Please go to the Subway", ScriptedChannel(), None, {})
    assert again.reused and again.status == "succeeded"
    assert again.recall is not None and again.recall["task_id"] == record.task_id
    assert len(app.library.list()) == 1  # a recalled task is not saved twice


def test_a_waiting_run_is_cancelled_at_once(app: App) -> None:
    report = errands.errand(app, ERRAND, ScriptedChannel(approve=False), None, {})
    record = errands.cancel(app, report.run_id)
    assert record.status == "cancelled"
    assert app.library.list() == []


def test_bad_input_and_partial_plans_change_nothing(app: App) -> None:
    with pytest.raises(InputError, match="empty instruction"):
        errands.errand(app, "  ", ScriptedChannel(), None, {})
    with pytest.raises(InputError):
        errands.errand(app, "Go to the Subway and buy @food.", ScriptedChannel(), None, {})
    with pytest.raises(PlanError, match="--allow-partial"):
        errands.errand(app, "Go to the Subway and then wash it", ScriptedChannel(), None, {},
                       approve=True)
    assert app.runs.list() == []


def _record(reused: bool = False, task_id: int | None = None) -> RunRecord:
    return RunRecord(run_id="r", instruction=ERRAND, status="running", script={},
                     world="eng2", reused=reused, task_id=task_id)


def _report(status: str, steps: int) -> RunReport:
    trace = [TraceEntry(skill="go_to", args={}, status="done") for _ in range(steps)]
    return RunReport(run_id="r", instruction=ERRAND, reused=False, plan=[], script=[],
                     trace=trace, status=status)


def test_when_a_task_is_saved() -> None:
    assert errands.should_save_task(_record(), _report("succeeded", 1))
    assert errands.should_save_task(_record(), _report("waiting", 0))
    assert errands.should_save_task(_record(), _report("failed", 1))
    assert not errands.should_save_task(_record(), _report("failed", 0))
    assert not errands.should_save_task(_record(reused=True), _report("succeeded", 1))
    assert not errands.should_save_task(_record(task_id=3), _report("succeeded", 1))
