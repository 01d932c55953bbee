"""The robot seam: every method a skill names is declared on ``Robot`` and callable through
``ACTIONS``; the action log every backend keeps replays a finished key, counts failed tries the
same way for every backend, and has one entry shape; the floors of a route are computed once."""

from __future__ import annotations

import inspect

import pytest

from errandbot.errors import InputError
from errandbot.places import PlaceMap, Pose
from errandbot.robot.base import ACTIONS, ActionResult, Robot
from errandbot.robot.common import ActionLog, route_floors
from errandbot.robot.ros1 import Ros1Robot
from errandbot.robot.sim import SimRobot
from errandbot.skills import SkillLibrary

FRIDGE = "/eng2/7f/room73B2-fridge-front"
ENTRY = ["action", "args", "key", "ok", "at", "attempt", "detail", "error"]


@pytest.fixture(scope="module")
def world() -> PlaceMap:
    return PlaceMap.named("eng2")


def _methods(cls: type) -> set[str]:
    return {n for n, _ in inspect.getmembers(cls) if not n.startswith("_")}


def test_every_skill_names_a_declared_robot_method() -> None:
    named = {skill.robot for skill in SkillLibrary.builtin()}
    assert named == set(ACTIONS)
    declared = _methods(Robot)
    assert set(ACTIONS) <= declared
    assert {"connect", "location", "capture", "state", "from_state", "cancel"} <= declared


@pytest.mark.parametrize("backend", [SimRobot, Ros1Robot])
def test_every_backend_has_every_declared_method(backend: type) -> None:
    missing = _methods(Robot) - _methods(backend)
    assert not missing, f"{backend.__name__} lacks {sorted(missing)}"


def test_actions_call_the_method_a_skill_names(world: PlaceMap) -> None:
    robot = SimRobot(world)
    robot.connect()
    result = ACTIONS["navigate"](robot)(FRIDGE, key="r:0")
    assert result.ok and robot.location() == FRIDGE
    assert robot.cancel() == 0  # nothing of a simulated action is ever left running


def test_the_log_replays_a_finished_key_and_counts_failed_tries() -> None:
    log = ActionLog()
    assert log.replay("pick", "k") is None
    log.record("pick", {"item": "tea"}, "k", "/here", ActionResult(False, error="closed"))
    assert log.failed_tries("k") == 1 and log.replay("pick", "k") is None
    log.record("pick", {"item": "tea"}, "k", "/here", ActionResult(True, {"item": "tea"}))
    assert [e["attempt"] for e in log] == [1, 2]
    again = log.replay("pick", "k")
    assert again is not None and again.ok and again.detail == {"item": "tea", "replayed": True}
    other = log.replay("say", "k")
    assert other is not None and not other.ok and "'pick'" in str(other.error)
    assert log.replay("pick", None) is None and log.failed_tries(None) == 0
    assert ActionLog(log) == log and ActionLog(log) is not log


def test_the_simulated_robot_keeps_the_shared_log(world: PlaceMap) -> None:
    robot = SimRobot(world, step_delay=0)
    robot.connect()
    robot.navigate(FRIDGE)
    assert not robot.pick("Boss Coffee", key="k").ok  # the fridge is closed
    robot.open()
    assert robot.pick("Boss Coffee", key="k").ok
    tries = [e for e in robot.log if e["key"] == "k"]
    assert [(e["ok"], e["attempt"]) for e in tries] == [(False, 1), (True, 2)]
    robot.capture()
    assert all(list(e) == ENTRY for e in robot.log)
    resumed = SimRobot.from_state(world, robot.state())
    assert isinstance(resumed.log, ActionLog) and resumed.log == robot.log


def test_route_floors_lists_each_floor_once_in_order(world: PlaceMap) -> None:
    start = world.get(world.start)
    legs = world.route(start.symbol, "/eng2/2f/subway-front")
    floors = route_floors(start.floor, legs)
    assert floors[0] == start.floor and floors[-1] == world.get("/eng2/2f/subway-front").floor
    assert len(floors) == len(set(floors))
    assert route_floors(start.floor, []) == [start.floor]


def test_one_pose_type_to_and_from_its_json() -> None:
    pose = Pose("/eng2/7f/room73B2-desk-front", 0.25, -0.1, 0.72, 30.0)
    data = pose.to_dict()
    assert data == {"frame": pose.frame, "x": 0.25, "y": -0.1, "z": 0.72, "yaw": 30.0}
    assert Pose.from_dict({**data, "item": "Boss Coffee"}) == pose  # a stored placement
    unsaid = Pose.from_dict({"frame": pose.frame, "x": "0.5", "y": 0})
    assert unsaid == Pose(pose.frame, 0.5, 0.0, None, 0.0) and "z" not in unsaid.to_dict()
    for bad in [{"x": 0, "y": 0}, {"frame": "f", "x": "left", "y": 0}, None, "pose"]:
        with pytest.raises(InputError, match="not a pose"):
            Pose.from_dict(bad)

