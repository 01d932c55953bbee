"""The simulated robot in the eng2 world: moving, the fridge, the shop, handing over, resuming."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest
from PIL import Image, ImageChops

from errandbot.errors import InputError, RobotError
from errandbot.places import PlaceMap, Pose
from errandbot.robot.sim import STEP_DELAY_ENV, SimRobot, match_items

FRIDGE = "/eng2/7f/room73B2-fridge-front"
SUBWAY = "/eng2/2f/subway-front"
DESK = "/eng2/7f/room73B2-desk-front"
TV = "/eng2/7f/room73B2-tv-front"


@pytest.fixture(scope="module")
def world() -> PlaceMap:
    return PlaceMap.default()


@pytest.fixture
def robot(world: PlaceMap, monkeypatch: pytest.MonkeyPatch) -> SimRobot:
    monkeypatch.delenv(STEP_DELAY_ENV, raising=False)
    bot = SimRobot(world)
    bot.connect()
    return bot


def at_open_fridge(robot: SimRobot) -> SimRobot:
    assert robot.navigate(FRIDGE).ok
    assert robot.open().ok
    return robot


# ------------------------------------------------------------------ moving


def test_navigate_on_one_floor(robot: SimRobot, world: PlaceMap) -> None:
    assert robot.location() == world.start
    result = robot.navigate(FRIDGE)
    assert result.ok and robot.location() == FRIDGE
    assert result.detail["from"] == world.start and result.detail["to"] == FRIDGE
    assert result.detail["route"] == [
        {"kind": "walk", "start": world.start, "end": FRIDGE, "floor": "7F", "to_floor": None}
    ]
    assert result.detail["floors"] == ["7F"]


def test_navigate_to_another_floor_rides_the_elevator(robot: SimRobot) -> None:
    result = robot.navigate(SUBWAY)
    assert result.ok and robot.location() == SUBWAY
    kinds = [leg["kind"] for leg in result.detail["route"]]
    assert kinds == ["walk", "elevator", "walk"]
    ride = result.detail["route"][1]
    assert (ride["floor"], ride["to_floor"]) == ("7F", "2F")
    assert result.detail["floors"] == ["7F", "2F"]
    json.dumps(result.detail)


def test_navigate_to_an_unknown_symbol_fails_and_stays(robot: SimRobot, world: PlaceMap) -> None:
    result = robot.navigate("/eng2/9f/roof")
    assert not result.ok
    assert result.error and "unknown place '/eng2/9f/roof'" in result.error
    assert robot.location() == world.start


def test_actions_need_connect(world: PlaceMap) -> None:
    bot = SimRobot(world)
    result = bot.navigate(FRIDGE)
    assert not result.ok and result.error and "connect" in result.error
    assert bot.location() == world.start and bot.log == []
    with pytest.raises(RobotError, match="connect"):
        bot.capture()


def test_start_and_step_delay(world: PlaceMap, monkeypatch: pytest.MonkeyPatch) -> None:
    assert SimRobot(world, start=SUBWAY).location() == SUBWAY
    monkeypatch.setenv(STEP_DELAY_ENV, "0.05")
    slept: list[float] = []
    bot = SimRobot(world, sleep=slept.append)
    assert bot.step_delay == 0.05
    bot.connect()
    bot.say("hello")
    bot.navigate(FRIDGE)
    assert slept == [0.05, 0.05]  # each action lasts the step delay
    bot.say("hello", key="k")
    bot.say("hello", key="k")  # a replayed action is not acted, so it does not last
    assert slept == [0.05, 0.05, 0.05]
    assert SimRobot(world, step_delay=0).step_delay == 0
    monkeypatch.setenv(STEP_DELAY_ENV, "slow")
    with pytest.raises(InputError, match=STEP_DELAY_ENV):
        SimRobot(world)


# ------------------------------------------------------------------ the fridge


def test_pick_from_the_closed_fridge_fails(robot: SimRobot) -> None:
    robot.navigate(FRIDGE)
    result = robot.pick("Boss Coffee")
    assert not result.ok and result.error and "closed" in result.error
    assert robot.holding is None
    assert "Boss Coffee" in robot.container_items()


def test_open_pick_and_the_drink_leaves_the_fridge(robot: SimRobot) -> None:
    robot.navigate(FRIDGE)
    closed = robot.capture()
    assert robot.last_view["kind"] == "fridge" and robot.last_view["items"] == []
    at_open_fridge(robot)
    before = robot.capture()
    assert isinstance(before, Image.Image) and before.size[0] >= 320 and before.size[1] >= 240
    shown = [i["item"] for i in robot.last_view["items"]]
    assert "Boss Coffee" in shown and len(shown) == 5
    assert ImageChops.difference(closed.convert("RGB"), before.convert("RGB")).getbbox()

    result = robot.pick("boss coffee")
    assert result.ok, result.error
    assert result.detail["item"] == "Boss Coffee" and result.detail["description"]
    assert robot.holding == "Boss Coffee"

    after = robot.capture()
    now = [i["item"] for i in robot.last_view["items"]]
    assert "Boss Coffee" not in now and len(now) == 4
    assert ImageChops.difference(before.convert("RGB"), after.convert("RGB")).getbbox()


def test_pick_missing_or_vague_item_fails_with_a_reason(robot: SimRobot) -> None:
    at_open_fridge(robot)
    missing = robot.pick("Coca-Cola")
    assert not missing.ok and missing.error
    assert "'Coca-Cola'" in missing.error and "Pocari Sweat" in missing.error
    vague = robot.pick("coffee")
    assert not vague.ok and vague.error and "several" in vague.error
    assert robot.holding is None
    assert robot.pick("green tea").detail["item"] == "Oi Ocha Green Tea"
    full = robot.pick("Pocari Sweat")
    assert not full.ok and full.error and "hands full" in full.error
    assert "Pocari Sweat" in robot.container_items()


def test_open_and_close_need_a_container(robot: SimRobot) -> None:
    robot.navigate(TV)
    result = robot.open()
    assert not result.ok and result.error and "nothing" in result.error
    robot.navigate(FRIDGE)
    assert not robot.open("the microwave").ok
    assert robot.open("the refrigerator").ok
    assert robot.open().detail["already"] is True
    assert robot.close("fridge").ok
    assert not robot.pick("Pocari Sweat").ok


def test_place_back_into_the_fridge_and_on_a_surface(robot: SimRobot) -> None:
    at_open_fridge(robot)
    robot.pick("Pocari Sweat")
    assert robot.place("the fridge").ok
    assert robot.holding is None and robot.container_items()[-1] == "Pocari Sweat"
    robot.pick("Pocari Sweat")
    robot.navigate(TV)
    put = robot.place()
    assert put.ok and put.detail["at"] == TV
    assert not robot.place().ok  # nothing held now
    again = robot.pick("Pocari")
    assert again.ok and robot.holding == "Pocari Sweat"


def test_find_objects_and_people(robot: SimRobot) -> None:
    robot.navigate(FRIDGE)
    hidden = robot.find("Boss Coffee")
    assert hidden.ok and hidden.detail["found"] is False and hidden.detail["closed"] == "fridge"
    robot.open()
    seen = robot.find("Boss Coffee")
    assert seen.detail["found"] is True and seen.detail["matches"] == ["Boss Coffee"]
    assert robot.find("the fridge").detail["kind"] == "place"
    assert robot.find("a person").detail["found"] is False
    robot.navigate(DESK)
    person = robot.find("the user")
    assert person.detail["found"] is True and person.detail["kind"] == "person"
    robot.navigate("/eng2/7f/room73B1-nakanishi")
    assert robot.find("Nakanishi").detail["person"] == "Nakanishi"
    robot.navigate(SUBWAY)
    dish = robot.find("teriyaki")
    assert dish.detail["matches"] == ["Chicken Teriyaki"] and dish.detail["prices"] == ["¥620"]


# ------------------------------------------------------------------ shop and hand-over


def test_buy_on_and_off_the_menu(robot: SimRobot) -> None:
    assert not robot.buy("Chili Chicken").ok  # no shop at the start place
    robot.navigate(SUBWAY)
    image = robot.capture()
    assert robot.last_view["kind"] == "menu" and robot.last_view["title"] == "SUBWAY"
    assert len(robot.last_view["items"]) >= 6 and image.size[0] >= 320
    off = robot.buy("Margherita Pizza")
    assert not off.ok and off.error and "not on the SUBWAY menu" in off.error
    assert robot.holding is None
    bought = robot.buy("Chili Chicken")
    assert bought.ok and bought.detail["price"] == "¥580" and robot.holding == "Chili Chicken"
    assert robot.buy("BLT").ok and robot.holding == "Chili Chicken and BLT"  # one shop's bag
    robot.navigate(DESK)
    robot.navigate(SUBWAY)
    assert robot.buy("BLT").ok  # the same shop, still the bag it gave
    assert robot.holding == "Chili Chicken and BLT and BLT"


def test_a_bag_from_one_shop_is_one_thing(robot: SimRobot) -> None:
    """Things bought at one shop go in its bag and are handed over as one; a thing picked up
    elsewhere does not go in the bag, nor does the bag take a purchase at another shop."""
    robot.navigate(SUBWAY)
    assert robot.buy("Chili Chicken").ok and robot.buy("BLT").ok
    assert robot.holding == "Chili Chicken and BLT"
    robot.navigate(DESK)
    assert robot.place().ok and robot.holding is None
    assert robot.pick("Chili Chicken and BLT").ok
    robot.navigate(SUBWAY)
    off = robot.buy("Egg")
    assert not off.ok and "hands full" in str(off.error)  # no longer in the shop's bag


def test_hand_over(robot: SimRobot) -> None:
    robot.navigate(DESK)
    empty = robot.hand_over()
    assert not empty.ok and empty.error and "holds nothing" in empty.error
    robot.navigate(SUBWAY)
    robot.buy("BLT")
    nobody = robot.hand_over()
    assert not nobody.ok and "nobody" in str(nobody.error)
    robot.navigate(DESK)
    given = robot.hand_over()
    assert given.ok and given.detail == {"item": "BLT", "to": "the user", "at": DESK}
    assert robot.holding is None
    robot.navigate(SUBWAY)
    robot.buy("Egg")
    assert robot.hand_over("the cashier").detail["to"] == "the cashier"


def test_a_hand_over_with_a_pose_sets_the_item_down_there(robot: SimRobot) -> None:
    pose = Pose(DESK, 0.25, -0.1, 0.72, 30.0)
    robot.navigate(SUBWAY)
    robot.buy("BLT")
    robot.navigate(FRIDGE)
    wrong_place = robot.hand_over(pose=pose, key="r:1")
    assert not wrong_place.ok and "placed on /eng2/7f/room73B2-desk-front" in str(
        wrong_place.error)
    robot.navigate(DESK)
    off = robot.hand_over(pose=replace(pose, x=5.0))
    assert not off.ok and "is off" in str(off.error) and robot.holding == "BLT"
    done = robot.hand_over(pose=pose, key="r:2")
    placed = {"frame": DESK, "x": 0.25, "y": -0.1, "z": 0.72, "yaw": 30.0}
    assert done.ok and done.detail["pose"] == placed and done.detail["item"] == "BLT"
    assert robot.holding is None
    assert robot.state()["placed"][DESK] == [{**robot.state()["placed"][DESK][0],
                                               "pose": placed}]
    assert robot.log[-1]["args"]["pose"] == placed and robot.log[-1]["key"] == "r:2"
    again = robot.hand_over(pose=pose, key="r:2")   # the same step after a crash: done once
    assert again.ok and again.detail["replayed"] is True
    assert robot.pick("BLT").ok and "pose" not in robot.state()["holding"]


def test_plain_scene_elsewhere(robot: SimRobot) -> None:
    robot.navigate(TV)
    image = robot.capture()
    assert robot.last_view == {"place": TV, "kind": "blank", "items": [], "open": True}
    assert image.size[0] >= 320


# ------------------------------------------------------------------ log, replay, state


def test_idempotent_replay_by_key(robot: SimRobot) -> None:
    robot.navigate(FRIDGE, key="run1:0")
    robot.open(key="run1:1")
    first = robot.pick("Boss Coffee", key="run1:2")
    assert first.ok and "replayed" not in first.detail
    robot.place("fridge")  # put it back: a real repeat would succeed again
    again = robot.pick("Boss Coffee", key="run1:2")
    assert again.ok and again.detail["replayed"] is True
    assert again.detail["item"] == "Boss Coffee"
    assert robot.holding is None and "Boss Coffee" in robot.container_items()
    picks = [e for e in robot.log if e["action"] == "pick"]
    assert len(picks) == 1 and picks[0]["key"] == "run1:2" and picks[0]["ok"]
    assert picks[0]["at"] == FRIDGE and picks[0]["args"] == {"item": "Boss Coffee"}
    wrong = robot.say("hi", key="run1:2")
    assert not wrong.ok and "pick" in str(wrong.error)


def test_a_failed_keyed_action_runs_again(robot: SimRobot) -> None:
    robot.navigate(FRIDGE)
    assert not robot.pick("Boss Coffee", key="k").ok  # fridge closed
    robot.open()
    assert robot.pick("Boss Coffee", key="k").ok
    assert [e["ok"] for e in robot.log if e["key"] == "k"] == [False, True]


def test_state_round_trip(robot: SimRobot, world: PlaceMap) -> None:
    at_open_fridge(robot)
    robot.pick("Georgia", key="r:2")
    robot.say("Here you are")
    saved = json.loads(json.dumps(robot.state()))
    assert saved["location"] == FRIDGE
    assert saved["holding"]["item"] == "Georgia Emerald Mountain Blend"
    assert saved["containers"][FRIDGE]["closed"] is False

    resumed = SimRobot.from_state(world, saved)
    resumed.connect()
    assert resumed.state() == robot.state()
    assert resumed.location() == FRIDGE
    assert resumed.holding == "Georgia Emerald Mountain Blend"
    assert "Georgia Emerald Mountain Blend" not in resumed.container_items()
    assert resumed.pick("Georgia", key="r:2").detail["replayed"] is True
    assert SimRobot(world).container_items(FRIDGE)[0] == "Georgia Emerald Mountain Blend"

    with pytest.raises(InputError, match="world"):
        SimRobot.from_state(world, {**saved, "world": "other"})
    with pytest.raises(InputError, match="unknown place"):
        SimRobot.from_state(world, {**saved, "location": "/eng2/9f/roof"})


def test_match_items() -> None:
    names = ["Chili Chicken", "Chicken Teriyaki", "Egg", "Avocado Veggie"]
    assert match_items("chili chicken", names) == ["Chili Chicken"]
    assert match_items("the Chili Chicken sandwich", names) == ["Chili Chicken"]
    assert match_items("chicken", names) == ["Chili Chicken", "Chicken Teriyaki"]
    assert match_items("veggie", names) == ["Avocado Veggie"]
    assert match_items("teri", names) == ["Chicken Teriyaki"]
    assert match_items("", names) == []
    assert match_items("pizza", names) == []


def test_two_things_bought_at_one_shop_are_planned_run_and_handed_over() -> None:
    """"buy bread and eggs at the corner shop" was refused (one thing at a time): planned by the
    parser and run on the simulated robot, both are bought, in one bag, and handed over."""
    from errandbot.channels.scripted import ScriptedChannel
    from errandbot.planner.checker import Planner
    from errandbot.planner.parse import RulesFirst
    from errandbot.runtime import Runner
    from errandbot.script import TaskScript
    from errandbot.skills import SkillLibrary
    from errandbot.vision.scripted import ScriptedVision
    from test_reading import NoModel

    home = PlaceMap.load(Path(__file__).parents[1] / "benchmarks" / "data" / "home.yaml")
    skills = SkillLibrary.builtin()
    text = "Buy a loaf of bread and some eggs at the corner shop and bring them to me"
    plan = Planner(RulesFirst(NoModel()), skills, home, max_retries=0).plan(text)
    assert [c.skill for c in plan.calls] == ["go_to", "buy", "buy", "go_to", "pass"]
    robot = SimRobot(home)
    robot.connect()
    report = Runner(robot, ScriptedVision(["nothing"]), skills, home, ScriptedChannel()).run(
        TaskScript(text, plan.steps, plan.calls))
    assert report.status == "succeeded", report.error
    handed = [e for e in robot.log if e["action"] == "hand_over"]
    assert robot.holding is None and handed and "Bread and Eggs" in json.dumps(handed)
