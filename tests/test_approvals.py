"""Standing approvals on SQLite and PostgreSQL: a person approves a stored task once; a recalled
errand within it runs with no plan question; a price read above its ceiling, another person, a
revoked approval or a script beyond its skills and places asks as before; every use is in the
audit. The paper's errands run on the real parts; scripted answers stand in for the person."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from sqlalchemy import select

from errandbot import errands
from errandbot.app import App
from errandbot.approvals import Approvals, price_value
from errandbot.channels.base import Decision
from errandbot.channels.scripted import ScriptedChannel
from errandbot.cli import main
from errandbot.config import Config
from errandbot.runs import APPROVE
from errandbot.store.models import audit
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


def first_run(app: App, instruction: str, choices: dict[str, str]) -> int:
    report = errands.errand(app, instruction, ScriptedChannel(choices=choices), None, {},
                            person="ken")
    assert report.status == "succeeded", report.error
    task_id = app.runs.get(report.run_id).task_id
    assert task_id is not None
    return task_id


def kinds(app: App, run_id: str) -> list[str]:
    return [one.kind for one in app.runs.interventions(run_id)]


def audited(app: App, run_id: str) -> list[str]:
    with app.database.read() as conn:
        return [r.outcome for r in conn.execute(select(audit).where(audit.c.run_id == run_id)
                                                .order_by(audit.c.id)).all()]


def test_within_the_approval_no_plan_question(app: App) -> None:
    task_id = first_run(app, SUBWAY, {"food": "Chili Chicken"})
    approval = errands.approve_task(app, "ken", task_id, max_price=800)
    assert approval.skills == ("go_to", "buy") and approval.places == ("/eng2/2f/subway-front",)
    # approve=False: a plan question would leave the run waiting
    report = errands.errand(app, SUBWAY, ScriptedChannel(approve=False,
                                                         choices={"food": "Chili Chicken"}),
                            None, {}, person="ken", confirm_recalled=True)
    assert report.status == "succeeded", report.error
    assert report.reused and report.recall is not None
    assert report.recall["standing_approval"] == approval.id
    assert kinds(app, report.run_id) == ["choose"]
    assert audited(app, report.run_id) == ["used", "within"]


def test_a_price_above_the_limit_asks_at_the_step(app: App) -> None:
    task_id = first_run(app, SUBWAY, {"food": "Chili Chicken"})  # ¥580
    errands.approve_task(app, "ken", task_id, max_price=500)
    report = errands.errand(app, SUBWAY, ScriptedChannel(approve=False,
                                                         choices={"food": "Chili Chicken"}),
                            None, {}, person="ken")
    assert report.status == "waiting", report.error
    assert report.question is not None and report.question["kind"] == "approve"
    assert "above the standing approval's limit of 500" in report.question["prompt"]
    trace = app.runs.report(report.run_id).trace
    assert [t.skill for t in trace] == ["go_to"]  # nothing bought
    app.runs.answer(report.run_id, None, APPROVE, None, kind="approve")
    done = errands.resume(app, report.run_id, lambda c: ScriptedChannel(approve=False,
                                                                         choices=c), None)
    assert done.status == "succeeded", done.error
    assert done.bindings["food"] == "Chili Chicken"
    assert kinds(app, report.run_id) == ["choose", "approve"]
    assert "asked" in audited(app, report.run_id)


def test_a_rejected_step_cancels_before_buying(app: App) -> None:
    task_id = first_run(app, SUBWAY, {"food": "Chili Chicken"})
    errands.approve_task(app, "ken", task_id, max_price=500)

    class Refusing(ScriptedChannel):
        def confirm(self, *args: object, **kwargs: object) -> Decision:
            return Decision("reject")

    report = errands.errand(app, SUBWAY, Refusing(choices={"food": "Chili Chicken"}), None, {},
                            person="ken")
    assert report.status == "cancelled"
    assert [t.status for t in report.trace] == ["done", "skipped"]
    assert kinds(app, report.run_id) == ["choose", "reject"]


def test_others_and_revoked_approvals_ask_as_before(app: App) -> None:
    task_id = first_run(app, FRIDGE, {"drink": "Georgia"})
    approval = errands.approve_task(app, "ken", task_id)
    other = errands.errand(app, FRIDGE, ScriptedChannel(approve=False), None, {}, person="ann")
    assert other.status == "waiting" and other.question is not None
    assert other.question["kind"] == "approve"
    Approvals(app.database).revoke(approval.id)
    again = errands.errand(app, FRIDGE, ScriptedChannel(approve=False), None, {}, person="ken")
    assert again.status == "waiting" and again.question is not None
    assert again.question["kind"] == "approve"


def test_another_place_or_skill_is_not_covered(app: App) -> None:
    task_id = first_run(app, SUBWAY, {"food": "Chili Chicken"})
    approval = errands.approve_task(app, "ken", task_id)
    store = Approvals(app.database)
    assert store.covering("ken", task_id, ["go_to", "buy"], ["/eng2/2f/subway-front"])
    assert not store.covering("ken", task_id, ["go_to", "buy"], ["/eng2/1f/familymart"])
    assert not store.covering("ken", task_id, ["go_to", "buy", "pass"],
                              ["/eng2/2f/subway-front"])
    assert not store.covering("ann", task_id, ["go_to"], [])
    assert approval.covers(["go_to"], [])


def test_the_command_line_adds_lists_and_revokes(app: App,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    task_id = first_run(app, SUBWAY, {"food": "Chili Chicken"})
    db = ["--db", str(app.database.url), "--person", "ken"]
    assert main(["approvals", "add", str(task_id), "--max-price", "800", "--json", *db]) == 0
    added = json.loads(capsys.readouterr().out)[0]
    assert added["max_price"] == 800 and added["task_id"] == task_id
    assert main(["approvals", "list", "--json", *db]) == 0
    assert [a["id"] for a in json.loads(capsys.readouterr().out)] == [added["id"]]
    assert main(["approvals", "revoke", str(added["id"]), *db]) == 0
    capsys.readouterr()
    assert main(["approvals", "list", "--json", *db]) == 0
    assert json.loads(capsys.readouterr().out) == []
    assert main(["approvals", "add", "x", *db]) == 2
    assert main(["approvals", "add", str(task_id), "--max-price", "-5", *db]) == 2
    assert main(["approvals", "add", "999", *db]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and "no task with id 999" in err[-1]
    assert Approvals(app.database).list("ken") == []


def test_prices_as_read() -> None:
    assert price_value("¥580") == 580
    assert price_value("$4.50") == 4.5
    assert price_value("¥1,200") == 1200
    assert price_value(None) is None and price_value("free") is None


def test_a_hand_over_after_a_purchase_within_the_limit_is_not_asked(app: App) -> None:
    errand = "Buy @sandwich@ at the Subway and bring it to me."
    task_id = first_run(app, errand, {"sandwich": "Egg"})
    errands.approve_task(app, "ken", task_id, max_price=500)  # Egg is ¥450
    report = errands.errand(app, errand, ScriptedChannel(approve=False,
                                                         choices={"sandwich": "Egg"}),
                            None, {}, person="ken")
    assert report.status == "succeeded", report.error
    assert [t.skill for t in report.trace][-1] == "pass"
    assert kinds(app, report.run_id) == ["choose"]
    assert audited(app, report.run_id) == ["used", "within", "within"]


def test_the_web_page_lists_and_revokes_and_a_web_errand_uses_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from web_harness import Server

    server = Server(tmp_path)
    app = App(Config(), db=str(server.db))
    monkeypatch.setenv("ERRANDBOT_DATA_DIR", server.env["ERRANDBOT_DATA_DIR"])
    task_id = first_run(app, FRIDGE, {"drink": "Georgia"})
    approval = errands.approve_task(app, "alice", task_id)
    app.database.close()
    server.start()
    try:
        with server.client("alice") as alice, server.client("bob") as bob:
            [listed] = alice.get("/api/approvals").json()
            assert listed["id"] == approval.id and listed["instruction"] == FRIDGE
            assert bob.get("/api/approvals").json() == []
            started = alice.post("/api/errands", json={"instruction": FRIDGE}).json()
            view = server.wait_for("alice", started["run_id"],
                                   lambda v: v.get("question") is not None)
            assert view["question"]["kind"] == "choose"  # no plan question on the page
            others = bob.post(f"/api/approvals/{approval.id}/revoke")
            missing = bob.post("/api/approvals/999/revoke")
            assert others.status_code == missing.status_code == 404
            assert others.json()["detail"] == f"no standing approval {approval.id} of bob"
            assert missing.json()["detail"] == "no standing approval 999 of bob"
            assert alice.post(f"/api/approvals/{approval.id}/revoke").status_code == 200
            assert alice.get("/api/approvals").json() == []
            again = alice.post("/api/errands", json={"instruction": FRIDGE}).json()
            view = server.wait_for("alice", again["run_id"],
                                   lambda v: v.get("question") is not None)
            assert view["question"]["kind"] == "approve"  # revoked: asked as before
    finally:
        server.stop()


def test_forget_revokes_so_a_task_given_the_same_id_is_not_covered(app: App) -> None:
    from errandbot.usual import Usuals

    task_id = first_run(app, "Buy @sandwich@ at the Subway and bring it to me.",
                        {"sandwich": "Egg"})
    approval = errands.approve_task(app, "ken", task_id)
    Usuals(app.database).set_skip("ken", task_id, True)
    app.library.forget(task_id)
    assert Approvals(app.database).active(approval.id) is None
    assert Usuals(app.database).skip("ken", task_id) is False
    with app.database.read() as conn:
        outcomes = [r.outcome for r in conn.execute(select(audit).where(
            audit.c.action == "approve")).all()]
    assert outcomes == ["standing", "revoked"]
    errand = "Buy @sandwich@ at the Subway and bring it to Inoue."
    report = errands.errand(app, errand, ScriptedChannel(choices={"sandwich": "Egg"}), None,
                            {}, person="ken")
    assert report.status == "succeeded", report.error
    new_id = app.runs.get(report.run_id).task_id
    assert new_id is not None  # the same id on SQLite, which reuses the newest one's
    assert Approvals(app.database).covering("ken", new_id, ["go_to", "buy", "pass"],
                                            ["/eng2/2f/subway-front"]) is None
    assert Usuals(app.database).list("ken") == []  # the forgotten task's choice is not the usual
    again = errands.errand(app, errand, ScriptedChannel(approve=False,
                                                        choices={"sandwich": "Egg"}),
                           None, {}, person="ken")
    assert again.status == "waiting" and again.question is not None
    assert again.question["kind"] == "approve"  # asked, not run under the old approval


def test_an_approval_covers_only_the_script_it_was_given_for(app: App) -> None:
    from errandbot.store.models import tasks

    mine = first_run(app, "Buy @sandwich@ at the Subway and bring it to me.",
                     {"sandwich": "Egg"})
    approval = errands.approve_task(app, "ken", mine)
    store = Approvals(app.database)
    skills, places = list(approval.skills), list(approval.places)
    assert store.covering("ken", mine, skills, places) == approval
    report = errands.errand(app, "Buy @sandwich@ at the Subway and bring it to Inoue.",
                            ScriptedChannel(choices={"sandwich": "Egg"}), None, {},
                            person="ken")
    inoue = app.runs.get(report.run_id).task_id
    assert inoue is not None and inoue != mine
    with app.database.write() as conn:  # the id now names the task that hands to Inoue
        script = conn.execute(select(tasks.c.script).where(tasks.c.id == inoue)).scalar_one()
        conn.execute(tasks.update().where(tasks.c.id == mine).values(script=script))
    assert store.covering("ken", mine, skills, places) is None
    assert store.active(approval.id) is not None  # still in force, for that script only


def test_a_fixed_item_bought_under_a_ceiling_asks_as_no_price_was_read(app: App) -> None:
    errand = "Go to the Subway and buy an Egg sandwich."
    task_id = first_run(app, errand, {})
    script = app.library.get(task_id).script
    assert [c["args"].get("item") for c in script["calls"] if c["skill"] == "buy"] != [None]
    errands.approve_task(app, "ken", task_id, max_price=800)
    report = errands.errand(app, errand, ScriptedChannel(approve=False), None, {},
                            person="ken")
    assert report.status == "waiting", report.error
    assert report.question is not None and report.question["kind"] == "approve"
    assert "no price was read, and the standing approval is up to 800" in \
        report.question["prompt"]
    assert [t.skill for t in app.runs.report(report.run_id).trace] == ["go_to"]  # not bought
    assert audited(app, report.run_id) == ["used", "asked"]
    errands.approve_task(app, "ann", task_id)  # no ceiling: nothing to check the price against
    free = errands.errand(app, errand, ScriptedChannel(approve=False), None, {}, person="ann")
    assert free.status == "succeeded", free.error
