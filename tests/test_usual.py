"""The usual, on SQLite and PostgreSQL: after a person chose the same drink three times for the
fridge errand it is offered first and marked, "the usual" answers for it, and with skip-choice
on the robot chooses it unasked and says so, but never when it is not among the verified
options. The real parts throughout (parser, embedder, simulated robot, OCR); scripted answers
stand in only for the person."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest

from errandbot import errands
from errandbot.app import App
from errandbot.channels.scripted import ScriptedChannel
from errandbot.cli import main
from errandbot.compiler import Compiler
from errandbot.config import Config
from errandbot.places import PlaceMap
from errandbot.robot.sim import SimRobot
from errandbot.runtime import Runner, Usual
from errandbot.script import TaskScript
from errandbot.skills import SkillLibrary
from errandbot.usual import USUAL_AFTER, Usuals
from errandbot.vision.reader import ReaderVision
from pg import BACKENDS, database_for

FRIDGE = "Go to the fridge and give me @drink@."


@pytest.fixture(params=BACKENDS)
def app(request: pytest.FixtureRequest, tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch) -> Iterator[App]:
    monkeypatch.setenv("ERRANDBOT_DATA_DIR", str(tmp_path / "data"))
    made = App(Config(), db=database_for(request.param, tmp_path))
    yield made
    made.database.close()


def fridge(app: App, person: str, channel: ScriptedChannel) -> str:
    report = errands.errand(app, FRIDGE, channel, None, {}, person=person)
    assert report.status in ("succeeded", "waiting"), report.error
    return report.run_id


def test_the_usual_is_offered_first_then_chosen_unasked(app: App) -> None:
    for _ in range(USUAL_AFTER):
        fridge(app, "ken", ScriptedChannel(choices={"drink": "Georgia"}))
    task_id = app.library.list()[0].id
    assert task_id is not None
    [usual] = Usuals(app.database).list("ken")
    assert usual.item.startswith("Georgia") and usual.times == USUAL_AFTER
    assert Usuals(app.database).list("ann") == []  # the usual is the person's own

    asked = ScriptedChannel(choices={"drink": "the usual"})
    run_id = fridge(app, "ken", asked)
    first = asked.asked[-1].options[0]
    assert first.item == usual.item and first.usual
    assert not any(o.usual for o in asked.asked[-1].options[1:])
    assert app.runs.get(run_id).bindings["drink"] == usual.item
    assert app.runs.questions(run_id)[-1]["options"][0]["usual"] is True

    Usuals(app.database).set_skip("ken", task_id, True)
    errands.approve_task(app, "ken", task_id)
    silent = ScriptedChannel(approve=False)  # any question would leave the run waiting
    run_id = fridge(app, "ken", silent)
    record = app.runs.get(run_id)
    assert record.status == "succeeded", record.error
    assert record.bindings["drink"] == usual.item
    assert silent.asked == [] and app.runs.interventions(run_id) == []
    said = [e for e in app.runs.robot_log(run_id) if e.get("action") == "say"]
    assert any(f"I chose {usual.item}" in json.dumps(e, ensure_ascii=False) for e in said)

    # another person with no usual is asked as always
    other = fridge(app, "ann", ScriptedChannel())
    assert app.runs.get(other).status == "waiting"


def test_a_usual_that_is_not_among_the_verified_options_is_not_chosen(tmp_path: Path) -> None:
    world, skills = PlaceMap.named("eng2"), SkillLibrary.builtin()
    plan = ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]
    script = TaskScript(FRIDGE, plan, Compiler(skills, world).compile_all(plan))
    vision = ReaderVision()
    vision.start()
    robot = SimRobot(world)
    robot.connect()
    channel = ScriptedChannel()  # no answers: asking leaves the run waiting
    runner = Runner(robot, vision, skills, world, channel, images_dir=tmp_path,
                    usual={"drink": Usual("Dr Pepper", skip=True)})
    report = runner.run(script)
    assert report.status == "waiting" and "drink" not in report.bindings
    offered = channel.asked[-1].options
    assert offered and not any(o.usual for o in offered)
    assert "Dr Pepper" not in {o.item for o in offered}

    # the same skip setting with a usual on the menu chooses it, and the robot says so
    georgia = next(o.item for o in offered if o.item.startswith("Georgia"))
    robot = SimRobot(world)
    robot.connect()
    runner = Runner(robot, vision, skills, world, ScriptedChannel(), images_dir=tmp_path,
                    usual={"drink": Usual(georgia, skip=True)})
    done = runner.run(script)
    assert done.status == "succeeded" and done.bindings["drink"] == georgia


def test_the_command_line_lists_and_sets_skip(app: App,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    for _ in range(USUAL_AFTER):
        fridge(app, "ken", ScriptedChannel(choices={"drink": "Georgia"}))
    task_id = app.library.list()[0].id
    db = ["--db", str(app.database.url), "--person", "ken"]
    assert main(["usual", "skip", str(task_id), *db]) == 0
    capsys.readouterr()
    assert main(["usual", "list", "--json", *db]) == 0
    [row] = json.loads(capsys.readouterr().out)
    assert row["skip"] is True and row["times"] == USUAL_AFTER
    assert main(["usual", "skip", "nope", *db]) == 2
    assert main(["usual", "ask", "999", *db]) == 2


def test_choices_the_assistant_made_are_not_the_usual(app: App) -> None:
    from errandbot.mcp_server import Errands
    from errandbot.runs import APPROVE

    assistant = Errands(app, "ken")
    for _ in range(USUAL_AFTER):
        run = assistant.send(FRIDGE)
        assert run["question"]["kind"] == "approve", run
        app.runs.answer(run["run_id"], None, APPROVE, None, kind="approve")  # the person
        asked = assistant.get(run["run_id"])
        assert asked["question"]["kind"] == "choose", asked
        done = assistant.answer(run["run_id"], "Georgia")
        assert done["status"] == "succeeded", done
        assert [i.source for i in app.runs.interventions(run["run_id"])
                if i.kind == "choose"] == ["mcp"]
    assert Usuals(app.database).list("ken") == []  # three of the assistant's, none the person's
    for _ in range(USUAL_AFTER):
        fridge(app, "ken", ScriptedChannel(choices={"drink": "Georgia"}))
    [usual] = Usuals(app.database).list("ken")
    assert usual.item.startswith("Georgia") and usual.times == USUAL_AFTER
