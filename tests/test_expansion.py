"""On-site expansion in the runtime: the look is the pipeline the perceive benchmark measures, the
image the backend read is kept with the run, and a look that finds nothing usable makes the robot
say so and ask: look again, type a value, or cancel; durably, through the run store.

Real OCR on the simulated robot's rendered camera; scripted answers stand in for the person.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from PIL import Image

from errandbot.channels.scripted import ScriptedChannel
from errandbot.compiler import Compiler
from errandbot.errors import ChoiceError
from errandbot.options import (
    CANCEL,
    LOOK_AGAIN,
    NO_PRICE_REASON,
    TYPED_REASON,
    TYPED_SEEN_REASON,
    perceive,
)
from errandbot.places import PlaceMap
from errandbot.robot.sim import SimRobot
from errandbot.runs import RunRecord, RunStore
from errandbot.runtime import MAX_LOOKS, Runner, RunReport
from errandbot.script import TaskScript
from errandbot.skills import SkillLibrary
from errandbot.store import Database
from errandbot.vision.reader import ReaderVision

WORLD = """
name: expansion
start: /e/1f/base
user_place: /e/1f/desk
places:
  - {{symbol: /e/1f/base, name: the base, floor: 1F, x: 0, y: 0}}
  - {{symbol: /e/1f/desk, name: my desk, floor: 1F, x: 1, y: 0, people: true}}
  - symbol: /e/1f/shop
    name: the shop
    floor: 1F
    x: 5
    y: 0
    aliases: [shop]
{menu}"""
PRICED = """    menu:
      title: DELI
      items:
        - {item: Chili Chicken, price: "¥580"}
        - {item: Roast Beef, price: "¥690"}
"""
UNPRICED = """    menu:
      title: DELI
      items:
        - {item: Chili Chicken}
        - {item: Roast Beef}
"""
STEPS = ["Go to the shop.", "Buy @food@."]
KEYS = ("item", "price", "description")
SKILLS = SkillLibrary.builtin()


def _world(tmp: Path, menu: str, name: str) -> PlaceMap:
    path = tmp / f"{name}.yaml"
    path.write_text(WORLD.format(menu=menu), encoding="utf-8")
    return PlaceMap.load(path)


@pytest.fixture(scope="module")
def reader() -> ReaderVision:
    vision = ReaderVision()
    vision.start()
    return vision


def _script(world: PlaceMap) -> TaskScript:
    return TaskScript("Go to the shop and buy @food@.", STEPS,
                      Compiler(SKILLS, world).compile_all(STEPS))


def _report(script: TaskScript, run_id: str = "exp") -> RunReport:
    return RunReport(run_id=run_id, instruction=script.instruction, reused=False,
                     plan=list(script.plan), script=[c.to_dict() for c in script.calls])


def _robot(world: PlaceMap, state: dict[str, Any] | None = None) -> SimRobot:
    robot = SimRobot.from_state(world, state) if state else SimRobot(world)
    robot.connect()
    return robot


def _actions(robot: SimRobot) -> list[str]:
    return [entry["action"] for entry in robot.log]


def test_a_look_is_the_benchmarked_pipeline_and_keeps_the_image_read(
    reader: ReaderVision, tmp_path: Path
) -> None:
    world = _world(tmp_path, PRICED, "priced")
    script = _script(world)
    runner = Runner(_robot(world), reader, SKILLS, world,
                    ScriptedChannel(choices={"food": "Roast Beef"}), images_dir=tmp_path / "img")
    report = runner.run(script, _report(script))
    assert report.status == "succeeded", report.error
    assert report.bindings["food"] == "Roast Beef"
    [look] = report.looks
    frame = Image.open(look["image"])
    frame.load()
    same = perceive(reader, frame, look["prompt"], KEYS)
    assert [o.to_dict() for o in same.options] == report.options_json()["food"]
    assert [o["item"] for o in report.options_json()["food"] if o["verified"]] == [
        "Chili Chicken", "Roast Beef"]
    sent = look["image_sent"]
    data = Path(look["image"]).read_bytes()
    assert sent["path"] == look["image"] and sent["type"] == "image/png"
    assert sent["sha256"] == hashlib.sha256(data).hexdigest() and sent["bytes"] == len(data)
    assert sent["size"] == list(frame.size)
    assert look["backend"] == "reader" and look["seconds"] > 0
    outlined = Image.open(look["image_outlined"])
    assert outlined.size == frame.size and outlined.tobytes() != frame.convert("RGB").tobytes()


def test_nothing_usable_asks_and_a_typed_value_binds_without_a_price(
    reader: ReaderVision, tmp_path: Path
) -> None:
    """A menu whose dishes carry no price offers nothing (a name without a price is not an
    item for sale); the up-front choice does not answer the question that follows, so the run
    waits; the person then types a dish, price and all: it binds the name only, unverified."""
    world = _world(tmp_path, UNPRICED, "unpriced")
    script = _script(world)
    robot = _robot(world)
    waiting = Runner(robot, reader, SKILLS, world,
                     ScriptedChannel(choices={"food": "Roast Beef"}), images_dir=tmp_path)
    report = waiting.run(script, _report(script))
    assert report.status == "waiting"
    assert "nothing usable was found for @food@" in str(report.error)
    question = report.question
    assert question is not None and question["typed"]
    assert [o["item"] for o in question["options"]] == [LOOK_AGAIN, CANCEL]
    assert all(not o["verified"] and o["reason"] == NO_PRICE_REASON
               for o in report.options_json()["food"])
    assert _actions(robot) == ["navigate", "capture", "say"]

    person = ScriptedChannel(nothing_found={"food": "Roast Beef - ¥700"})
    report = Runner(robot, reader, SKILLS, world, person, images_dir=tmp_path).run(script, report)
    assert report.status == "succeeded", report.error
    assert report.bindings["food"] == "Roast Beef"
    assert robot.log[-1]["action"] == "buy" and robot.log[-1]["args"] == {"item": "Roast Beef"}
    typed = [o for o in report.options_json()["food"] if o.get("typed")]
    assert typed == [{"item": "Roast Beef", "price": None, "description": None,
                      "verified": False, "reason": TYPED_SEEN_REASON, "box": typed[0]["box"],
                      "typed": True}]
    assert typed[0]["box"] is not None


@pytest.mark.parametrize("text", ["@roof@", "", "  ¥580 ", "x" * 81, "look again"])
def test_a_bad_typed_value_is_refused_and_the_robot_does_not_act(
    reader: ReaderVision, tmp_path: Path, text: str
) -> None:
    world = _world(tmp_path, "", "blank")
    script = _script(world)
    robot = _robot(world)
    report = _report(script)
    report.looks = [{"variable": "food", "image": None}] * MAX_LOOKS  # no looks left to take
    report.options["food"] = []
    channel = ScriptedChannel(nothing_found={"food": text})
    with pytest.raises(ChoiceError):
        Runner(robot, reader, SKILLS, world, channel).run(script, report)
    assert _actions(robot) == ["navigate", "say"]
    assert report.status == "failed" and "food" not in report.bindings


def test_looks_again_at_most_three_times_then_offers_only_cancel(
    reader: ReaderVision, tmp_path: Path
) -> None:
    world = _world(tmp_path, "", "blank")
    script = _script(world)
    robot = _robot(world)
    channel = ScriptedChannel(nothing_found={"food": LOOK_AGAIN})
    with pytest.raises(ChoiceError, match="not offered now"):
        Runner(robot, reader, SKILLS, world, channel, images_dir=tmp_path).run(
            script, _report(script))
    assert _actions(robot) == ["navigate"] + ["capture", "say"] * MAX_LOOKS
    offered = [[o.item for o in q.options] for q in channel.asked]
    assert offered == [[LOOK_AGAIN, CANCEL]] * (MAX_LOOKS - 1) + [[CANCEL]]
    assert len({tuple(o.description for o in q.options) for q in channel.asked}) == MAX_LOOKS
    images = sorted(p.name for p in tmp_path.glob("exp-1*-food.png"))
    assert images == ["exp-1-2-food.png", "exp-1-3-food.png", "exp-1-food.png"]


def test_cancel_after_nothing_found_stops_the_errand(reader: ReaderVision, tmp_path: Path) -> None:
    world = _world(tmp_path, "", "blank")
    script = _script(world)
    robot = _robot(world)
    channel = ScriptedChannel(nothing_found={"food": "Cancel"})
    report = Runner(robot, reader, SKILLS, world, channel).run(script, _report(script))
    assert report.status == "cancelled"
    assert [t.status for t in report.trace] == ["done", "skipped"]
    assert _actions(robot) == ["navigate", "capture", "say"]


@pytest.fixture
def store(tmp_path: Path) -> Iterator[RunStore]:
    db = Database(tmp_path / "runs.sqlite3")
    db.open()
    yield RunStore(db)
    db.close()


def test_look_again_is_stored_and_a_resumed_run_looks_again(
    reader: ReaderVision, store: RunStore, tmp_path: Path
) -> None:
    """The board is not up when the robot first looks; the person's "look again" goes through
    the run store (a bad typed value is refused there and logged); by the time the run
    resumes the board is up, and the second look offers its dishes."""
    blank = _world(tmp_path, "", "blank")
    script = _script(blank)
    robot = _robot(blank)
    record = store.create(RunRecord(
        run_id=os.urandom(6).hex(), instruction=script.instruction, status="running",
        script=script.to_dict(), world=blank.name, choices={"food": "Roast Beef"},
        approve=True, robot_state=robot.state()))
    run_id = record.run_id

    def go(world: PlaceMap) -> RunReport:
        claimed = store.claim(run_id)
        runner = Runner(_robot(world, claimed.robot_state), reader, SKILLS, world,
                        ScriptedChannel(choices=claimed.choices), images_dir=tmp_path / "img",
                        journal=store.journal(run_id))
        return runner.run(script, store.report(run_id), dict(claimed.bindings))

    assert go(blank).status == "waiting"
    question = store.question(run_id)
    assert question is not None and question["typed"]
    assert [o["item"] for o in question["options"]] == [LOOK_AGAIN, CANCEL]
    with pytest.raises(ChoiceError):
        store.answer(run_id, "food", "go to @roof@")
    assert store.answer(run_id, "food", "look again").outcome == "applied"
    assert store.answer(run_id, "food", "LOOK AGAIN").outcome == "duplicate"

    report = go(_world(tmp_path, PRICED, "priced"))
    assert report.status == "succeeded", report.error
    assert report.bindings["food"] == "Roast Beef"
    assert [Path(lk["image"]).name for lk in report.looks] == [
        f"{run_id}-1-food.png", f"{run_id}-1-2-food.png"]
    assert [e["action"] for e in store.robot_log(run_id)] == [
        "navigate", "capture", "say", "capture", "buy"]
    answers = [(a["text"], a["outcome"]) for a in store.answers(run_id)]
    assert answers == [("go to @roof@", "rejected"), ("look again", "applied"),
                       ("LOOK AGAIN", "duplicate"), ("Roast Beef", "applied")]
    assert store.report(run_id).to_dict() == report.to_dict()


def test_a_typed_value_answered_through_the_store_binds_on_resume(
    reader: ReaderVision, store: RunStore, tmp_path: Path
) -> None:
    world = _world(tmp_path, UNPRICED, "unpriced")
    script = _script(world)
    record = store.create(RunRecord(
        run_id=os.urandom(6).hex(), instruction=script.instruction, status="running",
        script=script.to_dict(), world=world.name, approve=True,
        robot_state=_robot(world).state()))

    def go() -> RunReport:
        claimed = store.claim(record.run_id)
        runner = Runner(_robot(world, claimed.robot_state), reader, SKILLS, world,
                        ScriptedChannel(), journal=store.journal(record.run_id))
        return runner.run(script, store.report(record.run_id), dict(claimed.bindings))

    assert go().status == "waiting"
    result = store.answer(record.run_id, "food", "  Chili   Chicken ")
    assert result.outcome == "applied" and result.item == "Chili Chicken"
    report = go()
    assert report.status == "succeeded", report.error
    assert report.bindings["food"] == "Chili Chicken"
    [typed] = [o for o in report.options_json()["food"] if o.get("typed")]
    assert typed["reason"] == TYPED_SEEN_REASON and typed["price"] is None


def test_a_value_typed_for_nothing_read_has_no_price_and_says_so(
    reader: ReaderVision, tmp_path: Path
) -> None:
    world = _world(tmp_path, "", "blank")
    script = _script(world)
    robot = _robot(world)
    channel = ScriptedChannel(nothing_found={"food": "Chili Chicken ¥580"})
    report = Runner(robot, reader, SKILLS, world, channel).run(script, _report(script))
    assert report.bindings["food"] == "Chili Chicken"
    assert report.status == "failed" and "no shop" in str(report.error)
    [typed] = report.options_json()["food"]
    assert typed["price"] is None and typed["reason"] == TYPED_REASON and typed["box"] is None


def test_a_variable_in_words_to_say_is_said_as_what_was_chosen(
    reader: ReaderVision, tmp_path: Path
) -> None:
    """ "Say I bought @food@ for you" says the dish the person chose, never "@food@"; the
    compiler keeps the words whole and the runtime fills them in from the purchase before."""
    world = _world(tmp_path, PRICED, "said")
    steps = [*STEPS, "Go to my desk.", "Say I bought @food@ for you."]
    calls = Compiler(SKILLS, world).compile_all(steps)
    assert calls[-1].args["text"] == "I bought @food@ for you"
    script = TaskScript("Buy @food@ at the shop and tell me.", steps, calls)
    robot = _robot(world)
    runner = Runner(robot, reader, SKILLS, world, ScriptedChannel(choices={"food": "Roast Beef"}))
    report = runner.run(script, _report(script))
    assert report.status == "succeeded", report.error
    said = [entry for entry in robot.log if entry["action"] == "say"]
    assert said and said[-1]["args"]["text"] == "I bought Roast Beef for you", said
