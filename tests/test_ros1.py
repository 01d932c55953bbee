"""The ROS 1 backend over a real ROS master, against the simulated world served as ROS nodes.

A real ``rosmaster`` runs on a free port and ``python -m errandbot.robot.sim_ros`` serves the
eng2 world; both paper errands run through the real runtime, real OCR and ``Ros1Robot``.
Without a ROS install these tests skip, except under ``CI=true``, where they fail
(``scripts/ros-deps.sh`` installs what they need).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from components import require
from errandbot.channels.scripted import ScriptedChannel
from errandbot.compiler import Compiler
from errandbot.errors import InputError, RobotError
from errandbot.places import PlaceMap
from errandbot.robot.ros1 import (
    Ros1Robot,
    image_msg_to_pil,
    import_ros,
    load_site,
    pil_to_compressed_msg,
    pil_to_image_msg,
    quaternion_to_yaw,
    read_site_data,
    yaw_to_quaternion,
)
from errandbot.robot.sim_ros import READY, SimWorldNode
from errandbot.runtime import Runner, RunReport
from errandbot.script import TaskScript
from errandbot.skills import SkillLibrary

BASE = "/eng2/7f/room73B2-base"
FRIDGE = "/eng2/7f/room73B2-fridge-front"
SUBWAY = "/eng2/2f/subway-front"
DESK = "/eng2/7f/room73B2-desk-front"
SIM = "/errandbot_sim"
MENU = {"Chili Chicken": "¥580", "Chicken Teriyaki": "¥620", "Roast Beef": "¥690"}
pytestmark = pytest.mark.filterwarnings("ignore:notifyAll:DeprecationWarning")

COFFEES = ["Georgia Emerald Mountain Blend", "Wonda Wonderful Coffee Morning Shot", "Boss Coffee"]


def _ros_missing() -> str | None:
    if shutil.which("rosmaster") is None:
        return "rosmaster is not installed (run scripts/ros-deps.sh)"
    try:
        import_ros("move_base_msgs.msg", "sensor_msgs.msg", "std_srvs.srv")
    except RobotError as exc:
        return str(exc)
    return None


def _need_ros() -> None:
    require("ros", _ros_missing())


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _stop(proc: subprocess.Popen[Any]) -> None:
    """End a process we started: SIGTERM (rospy shuts down cleanly on it), then kill."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=5)


# ---------------------------------------------------------------------------- fixtures


@contextlib.contextmanager
def _rosmaster(home: Path) -> Iterator[str]:
    """A real ``rosmaster`` on a free loopback port, stopped afterwards; yields its URI."""
    port = _free_port()
    with open(home / "master.log", "w") as log:
        proc = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], stdout=log,
                                stderr=subprocess.STDOUT,
                                env={**os.environ, "ROS_HOME": str(home),
                                     "ROS_LOG_DIR": str(home / "log")})
        try:
            deadline = time.monotonic() + 15
            while True:
                try:
                    socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
                    break
                except OSError:
                    if proc.poll() is not None or time.monotonic() > deadline:
                        pytest.fail(f"rosmaster did not start: {(home / 'master.log').read_text()}")
                    time.sleep(0.05)
            yield f"http://127.0.0.1:{port}/"
        finally:
            _stop(proc)


@pytest.fixture(scope="module")
def master(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    _need_ros()
    home = tmp_path_factory.mktemp("ros")
    with pytest.MonkeyPatch.context() as mp, _rosmaster(home) as uri:
        mp.setenv("ROS_MASTER_URI", uri)
        mp.setenv("ROS_HOME", str(home))
        mp.setenv("ROS_LOG_DIR", str(home / "log"))
        mp.setenv("ROS_IP", "127.0.0.1")
        mp.delenv("ROS_HOSTNAME", raising=False)
        try:
            yield uri
        finally:
            try:
                import rospy

                if rospy.core.is_initialized():
                    rospy.signal_shutdown("errandbot ROS tests are done")
            except ImportError:
                pass


@pytest.fixture(scope="module")
def sim(master: str, tmp_path_factory: pytest.TempPathFactory) -> Iterator[subprocess.Popen[str]]:
    cmd = [sys.executable, "-m", "errandbot.robot.sim_ros", "--world", "eng2", "--speed", "300",
           "--ride-seconds", "0.05", "--camera-rate", "5"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ))
    lines: list[str] = []
    ready = threading.Event()

    def read() -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            lines.append(line)
            if line.startswith(READY):
                ready.set()

    threading.Thread(target=read, daemon=True).start()
    try:
        if not ready.wait(30):
            pytest.fail("sim-ros did not get ready:\n" + "".join(lines[-20:]))
        yield proc
    finally:
        _stop(proc)


@pytest.fixture(scope="module")
def world() -> PlaceMap:
    return PlaceMap.default()


@pytest.fixture(scope="module")
def vision() -> Any:
    from errandbot.vision.reader import ReaderVision

    reader = ReaderVision()
    reader.start()
    return reader


def _sim_call(name: str) -> str:
    import rospy
    from std_srvs.srv import Trigger

    rospy.wait_for_service(f"{SIM}/{name}", timeout=5)
    response = rospy.ServiceProxy(f"{SIM}/{name}", Trigger)()
    assert response.success, response.message
    return str(response.message)


def sim_state() -> dict[str, Any]:
    """What the simulator's servers received, from its ``~state`` service."""
    return dict(json.loads(_sim_call("state")))


def _connect(world: PlaceMap, site: Any = None, **kwargs: Any) -> Ros1Robot:
    robot = Ros1Robot(world, site, **kwargs)
    robot.connect()
    return robot


@pytest.fixture
def robot(sim: subprocess.Popen[str], world: PlaceMap) -> Iterator[Ros1Robot]:
    """A fresh world (the simulator reset) and a robot connected to it."""
    _sim_call("reset")
    bot = _connect(world)
    yield bot
    bot.disconnect()


def _site(**changes: Any) -> dict[str, Any]:
    """The packaged wiring with ``changes`` merged into its sections."""
    data = read_site_data()
    for section, value in changes.items():
        if isinstance(value, dict) and isinstance(data.get(section), dict):
            data[section] = {**data[section], **value}
        else:
            data[section] = value
    return data


def _run(robot: Ros1Robot, vision: Any, world: PlaceMap, instruction: str, steps: list[str],
         choices: dict[str, str]) -> RunReport:
    skills = SkillLibrary.builtin()
    calls = Compiler(skills, world).compile_all(steps)
    script = TaskScript(instruction=instruction, plan=steps, calls=calls)
    runner = Runner(robot, vision, skills, world, ScriptedChannel(choices=choices))
    return runner.run(script)


def _pose(world: PlaceMap, symbol: str) -> tuple[str, float, float, float]:
    place = world.get(symbol)
    return (place.frame, place.x, place.y, place.yaw)


def _nav_goals(state: dict[str, Any]) -> list[dict[str, Any]]:
    return [g for g in state["goals"] if g["server"] == "/move_base"]


# ---------------------------------------------------------------------------- the errands


def test_subway_errand_over_ros(robot: Ros1Robot, vision: Any, world: PlaceMap) -> None:
    assert robot.location() == BASE and robot.location_source == "pose on /amcl_pose"
    report = _run(robot, vision, world, "Go to the Subway and buy @food@.",
                  ["Go to the Subway", "Buy @food@"], {"food": "Chili Chicken"})
    assert report.status == "succeeded", report.error
    offered = {o["item"]: o["price"] for o in report.options_json()["food"]}
    for dish, price in MENU.items():
        assert offered.get(dish) == price
    assert report.bindings == {"food": "Chili Chicken"}

    state = sim_state()
    goals = _nav_goals(state)
    sent = [(g["frame"], g["x"], g["y"], g["yaw"]) for g in goals]
    assert sent == [_pose(world, "/eng2/7f/elevator-outside"), _pose(world, SUBWAY)]
    for goal in goals:
        qx, qy, qz, qw = goal["quaternion"]
        assert math.isclose(qx * qx + qy * qy + qz * qz + qw * qw, 1.0)
        assert goal["status"] == "SUCCEEDED"
    assert [g["goal_id"] for g in goals] == [f"{report.run_id}:0/0", f"{report.run_id}:0/2"]
    ride = next(g for g in state["goals"] if g["server"] == "/errandbot/elevator/ride")
    assert (ride["target"], ride["place"]) == ("2F", "/eng2/7f/elevator-outside")
    look = next(g for g in state["goals"] if g["server"] == "/errandbot/look")
    assert (look["target"], look["place"]) == ("menu", SUBWAY)
    buy = next(g for g in state["goals"] if g["server"] == "/errandbot/buy")
    assert (buy["target"], buy["goal_id"]) == ("Chili Chicken", f"{report.run_id}:1")
    assert state["location"] == SUBWAY and state["holding"]["item"] == "Chili Chicken"
    assert "Could I have Chili Chicken, please?" in state["said"]

    capture = next(e for e in robot.log if e["action"] == "capture")
    assert capture["detail"]["topic"] == "/head_camera/rgb/image_raw"
    assert capture["detail"]["size"] == [1280, 960]
    assert report.trace[0].detail["floors"] == ["7F", "2F"]


def test_fridge_errand_with_compressed_images(sim: subprocess.Popen[str], vision: Any,
                                              world: PlaceMap) -> None:
    _sim_call("reset")
    site = _site(camera={"topic": "/head_camera/rgb/image_raw/compressed",
                         "type": "sensor_msgs/CompressedImage"})
    robot = _connect(world, site)
    try:
        report = _run(robot, vision, world, "Go to the fridge and give me @drink@.",
                      ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"],
                      {"drink": "Georgia"})
    finally:
        robot.disconnect()
    assert report.status == "succeeded", report.error
    offered = [o["item"] for o in report.options_json()["drink"]]
    for coffee in COFFEES:
        assert coffee in offered
    assert report.bindings["drink"] == "Georgia Emerald Mountain Blend"
    state = sim_state()
    sent = [(g["frame"], g["x"], g["y"], g["yaw"]) for g in _nav_goals(state)]
    assert sent == [_pose(world, FRIDGE), _pose(world, DESK)]
    by_server = {g["server"]: g for g in state["goals"]}
    assert by_server["/errandbot/open"]["place"] == FRIDGE
    assert by_server["/errandbot/pick"]["target"] == "Georgia Emerald Mountain Blend"
    assert by_server["/errandbot/pass"]["place"] == DESK
    assert state["holding"] is None and state["location"] == DESK
    capture = next(e for e in robot.log if e["action"] == "capture")
    assert capture["detail"]["type"] == "sensor_msgs/CompressedImage"


# ---------------------------------------------------------------------------- keys, cancel


def test_a_finished_key_is_not_sent_again(robot: Ros1Robot, world: PlaceMap) -> None:
    first = robot.navigate(FRIDGE, key="run7:0")
    assert first.ok, first.error
    sent = len(sim_state()["goals"])
    again = robot.navigate(FRIDGE, key="run7:0")
    assert again.ok and again.detail["replayed"] is True
    resumed = Ros1Robot.from_state(world, robot.state())
    resumed.connect()
    try:
        assert resumed.location() == FRIDGE
        replay = resumed.navigate(FRIDGE, key="run7:0")
        assert replay.ok and replay.detail["replayed"] is True
        opened = resumed.open(key="run7:1")
        assert opened.ok and opened.detail["goal_id"] == "run7:1"
    finally:
        resumed.disconnect()
    goals = sim_state()["goals"]
    assert len(goals) == sent + 1 and goals[-1]["server"] == "/errandbot/open"


def _status_of(server: str, timeout: float = 3.0) -> list[int]:
    """The goal statuses in the next status message of ``server``'s action."""
    import rospy
    from actionlib_msgs.msg import GoalStatusArray

    msg = rospy.wait_for_message(f"{server}/status", GoalStatusArray, timeout=timeout)
    return [s.status for s in msg.status_list]


def test_cancel_during_navigation_leaves_no_active_goal(robot: Ros1Robot) -> None:
    import rospy
    from actionlib_msgs.msg import GoalStatus

    moving = threading.Event()
    robot.on_progress = lambda event: moving.set() if event.get("action") == "navigate" else None
    rospy.set_param(f"{SIM}/speed", 1.0)
    outcome: list[Any] = []
    try:
        worker = threading.Thread(target=lambda: outcome.append(robot.navigate(FRIDGE, key="c:0")))
        worker.start()
        assert moving.wait(5), "no navigation feedback arrived"
        assert robot.active_goals() == ["c:0/0"]
        assert sim_state()["active"] == {"/move_base": "c:0/0"}
        assert robot.cancel() == 1
        worker.join(10)
    finally:
        rospy.set_param(f"{SIM}/speed", 300.0)
    result = outcome[0]
    assert not result.ok and "cancelled" in result.error
    assert result.detail["goals"][0]["status"] == "PREEMPTED"
    assert robot.active_goals() == []
    state = sim_state()
    assert state["active"] == {} and state["location"] == BASE and robot.location() == BASE
    busy = {GoalStatus.PENDING, GoalStatus.ACTIVE, GoalStatus.PREEMPTING, GoalStatus.RECALLING}
    statuses = _status_of("/move_base")
    assert GoalStatus.PREEMPTED in statuses and not busy & set(statuses)
    retry = robot.navigate(FRIDGE, key="c:0")
    assert retry.ok and retry.detail["goals"][0]["goal_id"] == "c:0#2/0"


def test_a_timeout_fails_the_step_with_the_goal_status(sim: subprocess.Popen[str],
                                                       world: PlaceMap) -> None:
    import rospy

    _sim_call("reset")
    robot = _connect(world, _site(navigation={"timeout": 1.0}))
    rospy.set_param(f"{SIM}/speed", 1.0)
    try:
        result = robot.navigate(FRIDGE, key="t:0")
    finally:
        rospy.set_param(f"{SIM}/speed", 300.0)
        robot.disconnect()
    assert not result.ok
    assert result.error == ("navigate: action /move_base (move_base_msgs/MoveBaseAction) gave no "
                            "result within 1 s (goal status ACTIVE); the goal was cancelled")
    deadline = time.monotonic() + 3
    while sim_state()["active"] and time.monotonic() < deadline:
        time.sleep(0.05)
    assert sim_state()["active"] == {}


def test_a_missing_action_server_fails_the_step(sim: subprocess.Popen[str], vision: Any,
                                               world: PlaceMap) -> None:
    _sim_call("reset")
    site = _site(skills={"pick": {"action": "/errandbot/no_such_pick", "server_timeout": 1}})
    robot = _connect(world, site)
    try:
        report = _run(robot, vision, world, "Fetch a coffee",
                      ["Go to the fridge", "Open the fridge", "Pick Boss Coffee"], {})
    finally:
        robot.disconnect()
    assert report.status == "failed"
    assert [t.status for t in report.trace] == ["done", "done", "failed"]
    assert report.error == ("step 3 (pick) failed: pick: no action server /errandbot/no_such_pick "
                            "(errandbot_msgs/SkillAction) within 1 s; is its node running?")
    assert "\n" not in report.error


def test_no_master_is_one_line(tmp_path: Path) -> None:
    _need_ros()
    code = ("from errandbot.places import PlaceMap\nfrom errandbot.robot.ros1 import Ros1Robot\n"
            "Ros1Robot(PlaceMap.default()).connect()\n")
    uri = f"http://127.0.0.1:{_free_port()}/"
    env = {**os.environ, "ROS_MASTER_URI": uri, "ROS_HOME": str(tmp_path)}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=60)
    assert proc.returncode != 0
    last = proc.stderr.strip().splitlines()[-1]
    assert last == (f"errandbot.errors.RobotError: ros1: no ROS master at {uri}; start one "
                    "(roscore) or set ROS_MASTER_URI")


def test_say_without_a_listener_fails(sim: subprocess.Popen[str], world: PlaceMap) -> None:
    _sim_call("reset")
    robot = _connect(world, _site(server_timeout=0.3, speech={"topic": "/nobody/listens"}))
    try:
        result = robot.say("hello", key="s:0")
    finally:
        robot.disconnect()
    assert not result.ok
    assert result.error == ("say: nobody listens on /nobody/listens (std_msgs/String) within "
                            "0.3 s; is the speech node running?")


# ---------------------------------------------------------------------------- no master needed


def test_yaw_degrees_to_quaternion_and_back() -> None:
    for yaw in (0.0, 90.0, -90.0, 180.0, 37.5, -135.0):
        q = yaw_to_quaternion(yaw)
        assert math.isclose(sum(c * c for c in q), 1.0)
        assert math.isclose(quaternion_to_yaw(*q), yaw, abs_tol=1e-9)
    assert yaw_to_quaternion(90.0) == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))


def test_image_messages_become_rgb_images() -> None:
    _need_ros()
    from PIL import Image
    from sensor_msgs.msg import Image as ImageMsg

    picture = Image.new("RGB", (3, 2), (10, 20, 30))
    picture.putpixel((2, 1), (200, 100, 50))
    assert image_msg_to_pil(pil_to_image_msg(picture)).tobytes() == picture.tobytes()
    assert image_msg_to_pil(pil_to_compressed_msg(picture)).tobytes() == picture.tobytes()
    bgr = ImageMsg(width=3, height=2, encoding="bgr8", step=12)
    rows = [bytes(c for px in range(3) for c in reversed(picture.getpixel((px, y)))) + b"\0" * 3
            for y in range(2)]
    bgr.data = b"".join(rows)
    assert image_msg_to_pil(bgr).tobytes() == picture.tobytes()


def test_goal_templates_fill_nested_typed_fields() -> None:
    _need_ros()
    from move_base_msgs.msg import MoveBaseGoal

    from errandbot.robot.ros1 import fill_message

    goal = MoveBaseGoal()
    context = {"frame": "/eng2/2f", "x": 8.7, "y": -4.2, "floor": "2F"}
    fill_message(goal, {"target_pose.header.frame_id": "{frame}",
                        "target_pose.pose.position.x": "{x}",
                        "target_pose.pose.position.y": "{y}",
                        "target_pose.pose.orientation.w": 1,
                        "target_pose.header.seq": "7"}, context, "navigate")
    pose = goal.target_pose
    assert (pose.header.frame_id, pose.pose.position.x, pose.pose.position.y) == (
        "/eng2/2f", 8.7, -4.2)
    assert pose.pose.orientation.w == 1.0 and pose.header.seq == 7
    with pytest.raises(RobotError, match="navigate: goal field target_pose.colour: no field"):
        fill_message(goal, {"target_pose.colour": "red"}, context, "navigate")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"skills": {"fly": {"action": "/fly"}}}, "skills: unknown skill 'fly'"),
        ({"skills": {"pick": {"action": "/p", "service": "/p"}}},
         "pick: give exactly one of 'action' or 'service'"),
        ({"skills": {"pick": {"action": "/p", "goal": {"target": "{colour}"}}}},
         "pick: goal field target: unknown placeholder {colour}"),
        ({"camera": {"topic": "/c", "type": "sensor_msgs/PointCloud2"}},
         "camera: type must be sensor_msgs/Image or sensor_msgs/CompressedImage"),
        ({"navigation": {"timeout": 0}}, "navigation: 'timeout' must be a positive number"),
    ],
)
def test_bad_site_wiring_is_one_line(change: dict[str, Any], message: str) -> None:
    with pytest.raises(InputError) as info:
        load_site(_site(**change))
    assert message in str(info.value) and "\n" not in str(info.value)


def test_site_file_must_match_the_world(world: PlaceMap) -> None:
    other = _site(world="another")
    with pytest.raises(InputError, match="wiring for world 'another', not 'eng2'"):
        Ros1Robot(world, other)


def test_sim_refuses_wiring_it_cannot_play(world: PlaceMap) -> None:
    site = load_site(_site(skills={"pick": {"action": "/p", "type": "my_msgs/GraspAction"}}))
    with pytest.raises(RobotError, match="cannot serve action /p"):
        SimWorldNode(world, site)


def test_nothing_is_opened_before_connect(world: PlaceMap) -> None:
    robot = Ros1Robot(world)
    result = robot.pick("Boss Coffee", key="n:0")
    assert not result.ok and result.error == "pick: robot not connected (call connect())"
    with pytest.raises(RobotError, match="not connected"):
        robot.capture("menu")


# ---------------------------------------------------------------------------- GPSR skills, CLI


def test_gpsr_skills_go_to_their_action_servers(robot: Ros1Robot, world: PlaceMap) -> None:
    greet = robot.greet("Inoue", key="g:0")
    assert greet.ok, greet.error
    guide = robot.guide("Inoue", FRIDGE, key="g:1")
    assert guide.ok, guide.error
    assert robot.location() == FRIDGE and robot.location_source == "guide"
    counted = robot.count("drinks", key="g:2")
    assert counted.ok, counted.error
    by_server = {g["server"]: g for g in sim_state()["goals"]}
    assert by_server["/errandbot/greet"]["target"] == "Inoue"
    sent = by_server["/errandbot/guide"]
    assert (sent["target"], sent["goal_id"]) == ("Inoue", "g:1")
    assert sent["args"] == {"person": "Inoue", "place": FRIDGE}
    assert sim_state()["location"] == FRIDGE


def _cli(args: list[str], env: dict[str, str], timeout: float = 240) -> Any:
    return subprocess.run([sys.executable, "-m", "errandbot", *args], capture_output=True,
                          text=True, env=env, timeout=timeout)


@contextlib.contextmanager
def _sim_ros_cli(env: dict[str, str]) -> Iterator[None]:
    """``errandbot sim-ros`` (the CLI entry) serving a fresh eng2 world until the block ends."""
    sim = subprocess.Popen([sys.executable, "-m", "errandbot", "sim-ros", "--speed", "300",
                            "--ride-seconds", "0.05"], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, env=env)
    try:
        assert sim.stdout is not None
        first = sim.stdout.readline()
        assert first.startswith(READY), first
        yield
    finally:
        _stop(sim)


def test_cli_runs_the_paper_errands_with_robot_ros1(tmp_path: Path) -> None:
    """``errandbot run --robot ros1`` runs the Subway errand, and ``robot = "ros1"`` in the
    configuration the fridge errand, each in a fresh simulated world served over a master of
    the test's own (the module's simulator stays out of it)."""
    _need_ros()
    with _rosmaster(tmp_path) as uri:
        env = {**os.environ, "ERRANDBOT_DATA_DIR": str(tmp_path / "data"), "ROS_MASTER_URI": uri,
               "ROS_HOME": str(tmp_path), "ROS_LOG_DIR": str(tmp_path / "log")}
        env.pop("ERRANDBOT_ROBOT", None)
        db = str(tmp_path / "runs.sqlite3")
        with _sim_ros_cli(env):
            sub = _cli(["run", "--robot", "ros1", "--db", db, "--yes", "--json", "--choose",
                        "food=Chili Chicken", "Go to the Subway and buy @food@."], env)
        assert sub.returncode == 0, sub.stderr
        report = json.loads(sub.stdout)
        assert report["status"] == "succeeded", report
        assert report["bindings"] == {"food": "Chili Chicken"}
        assert report["trace"][0]["detail"]["floors"] == ["7F", "2F"]
        config = tmp_path / "errandbot.toml"
        config.write_text('robot = "ros1"\n')
        with _sim_ros_cli(env):
            fridge = _cli(["--config", str(config), "run", "--db", db, "--yes", "--json",
                           "--choose", "drink=Georgia", "Go to the fridge and give me @drink@."],
                          env)
        assert fridge.returncode == 0, fridge.stderr
        run = json.loads(fridge.stdout)
        assert run["status"] == "succeeded", run
        goals = [g["server"] for t in run["trace"] for g in t["detail"].get("goals", [])]
        assert goals == ["/move_base", "/move_base"]
        shown = _cli(["runs", "show", run["run_id"], "--db", db, "--json"], env)
        log = json.loads(shown.stdout)["robot_log"]
        moves = [e["action"] for e in log if e["action"] in {"navigate", "pick", "hand_over"}]
        assert moves == ["navigate", "pick", "navigate", "hand_over"], log
        assert all(e["key"].startswith(run["run_id"]) for e in log if e.get("key")), log
