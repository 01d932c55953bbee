"""Every action of the person is recorded with its time, on SQLite and PostgreSQL: the plan
approved (up front or later with ``runs approve``), the choice made (at once or later with
``runs answer``), a rejection, a cancel; ``runs show --json`` lists them with a count. The
paper's errands run end to end on the real parts (parser, embedder, simulated robot, OCR);
scripted answers stand in only for the person."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest

from errandbot import errands
from errandbot.app import App
from errandbot.channels.base import Decision
from errandbot.channels.scripted import ScriptedChannel
from errandbot.cli import main
from errandbot.config import Config
from errandbot.errors import InputError
from errandbot.interventions import answer_kind, summary
from errandbot.runs import APPROVE, REJECT
from pg import BACKENDS, database_for

SUBWAY = "Go to the Subway and buy @food@."
FRIDGE = "Go to the fridge and give me @drink@."


@pytest.fixture(params=BACKENDS)
def app(request: pytest.FixtureRequest, tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch) -> Iterator[App]:
    monkeypatch.setenv("ERRANDBOT_DATA_DIR", str(tmp_path / "data"))
    made = App(Config(), db=database_for(request.param, tmp_path))
    yield made
    made.database.close()


def kinds(app: App, run_id: str) -> list[str]:
    return [one.kind for one in app.runs.interventions(run_id)]


def test_a_new_errand_answered_at_once_is_two_actions(app: App) -> None:
    report = errands.errand(app, SUBWAY, ScriptedChannel(choices={"food": "Chili Chicken"}),
                            None, {}, person="ken")
    assert report.status == "succeeded", report.error
    done = app.runs.interventions(report.run_id)
    assert [(d.kind, d.item) for d in done] == [("approve", None), ("choose", "Chili Chicken")]
    assert all(d.source == "up-front" for d in done)
    assert done[0].asked_at <= done[0].at <= done[1].asked_at <= done[1].at
    # the choice was waited for while the robot went to the Subway and read the menu
    assert done[1].waited > 0
    assert summary(done)["count"] == 2
    assert app.runs.get(report.run_id).person == "ken"


def test_answers_given_later_are_counted_once(app: App) -> None:
    report = errands.errand(app, FRIDGE, ScriptedChannel(approve=False), None, {})
    assert report.status == "waiting"
    assert kinds(app, report.run_id) == []  # asking is not the person's action
    app.runs.answer(report.run_id, None, APPROVE, None, kind="approve")
    app.runs.answer(report.run_id, None, APPROVE, None, kind="approve")  # a duplicate
    waiting = errands.resume(app, report.run_id, lambda c: ScriptedChannel(choices=c), None)
    assert waiting.status == "waiting" and waiting.question is not None
    app.runs.answer(report.run_id, "drink", "Georgia", None)
    done = errands.resume(app, report.run_id, lambda c: ScriptedChannel(choices=c), None)
    assert done.status == "succeeded", done.error
    assert kinds(app, report.run_id) == ["approve", "choose"]
    assert [d.source for d in app.runs.interventions(report.run_id)] == ["cli", "cli"]


def test_a_rejection_is_one_action_and_a_cancel_is_one(app: App) -> None:
    first = errands.errand(app, SUBWAY, ScriptedChannel(approve=False), None, {})
    app.runs.answer(first.run_id, None, REJECT, None, kind="approve")
    assert errands.resume(app, first.run_id, lambda c: ScriptedChannel(choices=c),
                          None).status == "cancelled"
    assert kinds(app, first.run_id) == ["reject"]  # the cancel that follows is not the person's

    second = errands.errand(app, SUBWAY, ScriptedChannel(approve=False), None, {})
    assert errands.cancel(app, second.run_id).status == "cancelled"
    errands.cancel(app, second.run_id)  # already cancelled: nothing more
    assert kinds(app, second.run_id) == ["cancel"]


def test_a_plan_rejected_at_once_stores_nothing(app: App) -> None:
    class Rejecting(ScriptedChannel):
        def confirm(self, *args: object, **kwargs: object) -> Decision:
            return Decision("reject")

    with pytest.raises(InputError, match="rejected"):
        errands.errand(app, SUBWAY, Rejecting(), None, {})
    assert app.runs.list() == []


def test_runs_show_json_lists_the_interventions(app: App, capsys: pytest.CaptureFixture[str]
                                                ) -> None:
    report = errands.errand(app, FRIDGE, ScriptedChannel(choices={"drink": "Georgia"}), None,
                            {})
    assert report.status == "succeeded", report.error
    assert main(["runs", "show", report.run_id, "--json", "--db", str(app.database.url)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["intervention_count"] == 2
    assert [i["kind"] for i in data["interventions"]] == ["approve", "choose"]
    assert data["interventions"][1]["item"].startswith("Georgia")
    assert data["effort"]["waiting_s"] == pytest.approx(
        sum(i["waited"] for i in data["interventions"]), abs=0.01)


def test_kinds_of_answers() -> None:
    controls = [{"item": "look again", "action": "look"}, {"item": "cancel", "action": "cancel"}]
    assert answer_kind(controls, "look again") == "look again"
    assert answer_kind(controls, "cancel") == "cancel"
    assert answer_kind(controls, "Georgia") == "type"
    assert answer_kind([{"item": "Georgia"}], "Georgia") == "choose"
