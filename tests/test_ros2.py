"""The ROS 2 backend over a real ROS 2 graph: ``errandbot sim-ros2`` serves the simulated world
as rclpy nodes (Nav2's NavigateToPose, the camera topic, the skill servers) and ``errandbot run
--robot ros2`` drives it, in processes of their own on loopback only
(``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, a domain id of the module's own).

Every ROS 2 client runs in a subprocess: this pytest process may hold ROS 1's message modules
(tests/test_ros1.py), and one process talks to one ROS. What the simulator's servers received
comes from its ``~/state`` service, read by a small rclpy client process.
"""

from __future__ import annotations

import collections
import contextlib
import json
import os
import random
import signal
import socket
import sqlite3
import struct
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from components import require
from errandbot.errors import InputError
from errandbot.places import PlaceMap
from errandbot.robot.ros2.graph import goal_uuid
from errandbot.robot.roswire.site import ROS1, ROS2, load_site, read_site_data
from errandbot.robot.sim_ros2 import READY

GRAPH = pytest.mark.ros2
"""Tests over a ROS 2 graph; those that also read a camera image with OCR carry ``ocr``."""

SUBWAY = "/eng2/2f/subway-front"
FRIDGE = "/eng2/7f/room73B2-fridge-front"
DESK = "/eng2/7f/room73B2-desk-front"
NAV = "/navigate_to_pose"


def _ros2_missing() -> str | None:
    probe = subprocess.run([sys.executable, "-c", "import rclpy, nav2_msgs.action, "
                            "errandbot_msgs.action"], capture_output=True, text=True, timeout=60)
    if probe.returncode != 0:
        last = (probe.stderr.strip().splitlines() or ["?"])[-1]
        return f"rclpy or the built interfaces do not import ({last}); run scripts/ros2-deps.sh"
    return None


@pytest.fixture(scope="module")
def env(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """The environment of every process here: loopback discovery, a domain of this module's."""
    require("ros2", _ros2_missing())
    home = tmp_path_factory.mktemp("ros2")
    out = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "ROS_DOMAIN_ID": str(random.randint(120, 200)), "ROS_HOME": str(home),
           "ROS_LOG_DIR": str(home / "log"), "ERRANDBOT_DATA_DIR": str(home / "data")}
    for name in ("ROS_STATIC_PEERS", "ERRANDBOT_ROBOT", "FASTRTPS_DEFAULT_PROFILES_FILE"):
        out.pop(name, None)
    return out


def _stop(proc: subprocess.Popen[Any]) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=5)


SIM_LOG: collections.deque[str] = collections.deque(maxlen=200)
"""The last lines the simulator of the running test logged, for the messages of failures."""


@contextlib.contextmanager
def _sim(env: dict[str, str], *extra: str) -> Iterator[subprocess.Popen[str]]:
    """``errandbot sim-ros2`` (the CLI entry) serving a fresh eng2 world until the block ends.

    What it logs is read all along: a full pipe would block the executor thread that logs, and
    with it every server of the simulator."""
    proc = subprocess.Popen([sys.executable, "-m", "errandbot", "sim-ros2", "--speed", "300",
                             "--ride-seconds", "0.05", "--camera-rate", "5", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    SIM_LOG.clear()
    try:
        assert proc.stdout is not None
        first = proc.stdout.readline()
        assert first.startswith(READY), first + proc.stdout.read()
        threading.Thread(target=SIM_LOG.extend, args=(proc.stdout,), daemon=True).start()
        yield proc
    finally:
        _stop(proc)


def _py(code: str, env: dict[str, str], timeout: float = 120) -> Any:
    """Run ``code`` in a fresh interpreter (a ROS 2 process of its own); its last stdout line
    is JSON. A failure's message ends with what the running simulator logged."""
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, env=env, timeout=timeout)
    logged = "".join(list(SIM_LOG)[-40:])
    assert proc.returncode == 0, (proc.stdout[-2000:] + proc.stderr[-3000:]
                                  + (f"\nthe simulator logged:\n{logged}" if logged else ""))
    return json.loads(proc.stdout.strip().splitlines()[-1])


def sim_state(env: dict[str, str]) -> dict[str, Any]:
    """What the simulator's servers received, from its ``~/state`` service."""
    return dict(_py("""
        import json, rclpy
        from std_srvs.srv import Trigger
        rclpy.init()
        node = rclpy.create_node("state_probe")
        client = node.create_client(Trigger, "/errandbot_sim/state")
        assert client.wait_for_service(timeout_sec=20), "no /errandbot_sim/state"
        for _ in range(3):  # a request sent as discovery completes may go unanswered
            future = client.call_async(Trigger.Request())
            rclpy.spin_until_future_complete(node, future, timeout_sec=20)
            if future.result() is not None:
                break
        assert future.result() is not None, "/errandbot_sim/state did not answer"
        print(future.result().message)
    """, env))


def _cli(args: list[str], env: dict[str, str], timeout: float = 240) -> Any:
    return subprocess.run([sys.executable, "-m", "errandbot", *args], capture_output=True,
                          text=True, env=env, timeout=timeout, stdin=subprocess.DEVNULL)


def _uuids(run_id: str, *keys: str) -> list[str]:
    return [str(goal_uuid(f"{run_id}:{k}")) for k in keys]


# ---------------------------------------------------------------------------- the errands


@GRAPH
@pytest.mark.ocr
def test_cli_runs_the_paper_errands_with_robot_ros2(env: dict[str, str], tmp_path: Path) -> None:
    """``errandbot run --robot ros2`` runs the Subway errand and ``robot = "ros2"`` in the
    configuration the fridge errand, each in a fresh world served by ``errandbot sim-ros2``;
    every goal's UUID is the one of the runtime's key."""
    db = str(tmp_path / "runs.sqlite3")
    with _sim(env):
        sub = _cli(["run", "--robot", "ros2", "--db", db, "--yes", "--json", "--choose",
                    "food=Chili Chicken", "Go to the Subway and buy @food@."], env)
        assert sub.returncode == 0, sub.stderr
        report = json.loads(sub.stdout)
        state = sim_state(env)
    assert report["status"] == "succeeded", report
    assert report["bindings"] == {"food": "Chili Chicken"}
    assert report["trace"][0]["detail"]["floors"] == ["7F", "2F"]
    run = report["run_id"]
    nav = [g for g in state["goals"] if g["server"] == NAV]
    assert [g["spot"] for g in nav] == ["/eng2/7f/elevator-outside", SUBWAY]
    assert [g["goal_id"] for g in nav] == _uuids(run, "0/0", "0/2")
    assert all(g["status"] == "SUCCEEDED" for g in nav)
    buy = next(g for g in state["goals"] if g["server"] == "/errandbot/buy")
    assert (buy["target"], buy["goal_id"]) == ("Chili Chicken", _uuids(run, "1")[0])
    assert "Could I have Chili Chicken, please?" in state["said"]
    assert state["location"] == SUBWAY and state["holding"]["item"] == "Chili Chicken"

    config = tmp_path / "errandbot.toml"
    config.write_text('robot = "ros2"\n')
    with _sim(env):
        fridge = _cli(["--config", str(config), "run", "--db", db, "--yes", "--json",
                       "--choose", "drink=Georgia", "Go to the fridge and give me @drink@."], env)
        assert fridge.returncode == 0, fridge.stderr
        state = sim_state(env)
    done = json.loads(fridge.stdout)
    assert done["status"] == "succeeded", done
    assert done["bindings"]["drink"] == "Georgia Emerald Mountain Blend"
    goals = [g["server"] for t in done["trace"] for g in t["detail"].get("goals", [])]
    assert goals == [NAV, NAV]
    assert [g["spot"] for g in state["goals"] if g["server"] == NAV] == [FRIDGE, DESK]
    pick = next(g for g in state["goals"] if g["server"] == "/errandbot/pick")
    assert pick["target"] == "Georgia Emerald Mountain Blend"
    assert state["holding"] is None and state["location"] == DESK
    shown = json.loads(_cli(["runs", "show", done["run_id"], "--db", db, "--json"], env).stdout)
    log = shown["robot_log"]
    moves = [e["action"] for e in log if e["action"] in {"navigate", "pick", "hand_over"}]
    assert moves == ["navigate", "pick", "navigate", "hand_over"], log
    for entry in log:
        if entry.get("key"):
            assert entry["goal_uuid"] == str(goal_uuid(entry["goal_id"]))


@GRAPH
@pytest.mark.ocr
def test_the_fridge_errand_with_compressed_images(env: dict[str, str], tmp_path: Path) -> None:
    """The camera wired as ``sensor_msgs/msg/CompressedImage`` (the simulator's PNG twin of
    its image topic): the fridge errand reads the drinks from it and succeeds."""
    data = read_site_data(None, ROS2)
    data["camera"] = {**data["camera"], "topic": "/head_camera/rgb/image_raw/compressed",
                      "type": "sensor_msgs/msg/CompressedImage"}
    site = tmp_path / "compressed.yaml"
    site.write_text(yaml.safe_dump(data))
    config = tmp_path / "errandbot.toml"
    config.write_text(f'robot = "ros2"\nros2_site = "{site}"\n')
    db = str(tmp_path / "runs.sqlite3")
    with _sim(env):
        run = _cli(["--config", str(config), "run", "--db", db, "--yes", "--json", "--choose",
                    "drink=Georgia", "Go to the fridge and give me @drink@."], env)
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    assert report["status"] == "succeeded", report
    assert report["bindings"]["drink"] == "Georgia Emerald Mountain Blend"
    shown = json.loads(_cli(["runs", "show", report["run_id"], "--db", db, "--json"], env).stdout)
    capture = next(e for e in shown["robot_log"] if e["action"] == "capture")
    assert capture["detail"]["type"] == "sensor_msgs/msg/CompressedImage"
    assert capture["detail"]["topic"] == "/head_camera/rgb/image_raw/compressed"


# ---------------------------------------------------------------------------- failures

_DRIVER = """
    import json, threading, time
    from errandbot.places import PlaceMap
    from errandbot.robot.roswire.site import ROS2, read_site_data
    from errandbot.robot.ros2 import Ros2Robot

    world = PlaceMap.default()
    out = {}
"""


@GRAPH
def test_failed_and_cancelled_navigation(env: dict[str, str]) -> None:
    """A goal Nav2 aborts fails the step with Nav2's reason; a cancel during a drive cancels
    the goal on the server (CANCELED) and the robot stays where it was."""
    with _sim(env, "--speed", "0.5"):
        out = _py(_DRIVER + """
    site = read_site_data(None, ROS2)
    site["navigation"]["frames"] = {"7F": "/nowhere"}
    lost = Ros2Robot(world, site)
    lost.connect()
    result = lost.navigate("/eng2/7f/room73B2-fridge-front", key="f:0")
    out["failed"] = [result.ok, result.error, result.detail["goals"][0]["status"],
                     result.detail["goals"][0].get("error_code")]
    lost.disconnect()

    events = []
    robot = Ros2Robot(world, on_progress=events.append)
    robot.connect()
    out["located"] = [robot.location(), robot.location_source]
    box = {}
    worker = threading.Thread(target=lambda: box.update(r=robot.navigate(
        "/eng2/7f/room73B2-desk-front", key="c:0")))
    worker.start()
    deadline = time.monotonic() + 20
    while not events and time.monotonic() < deadline:
        time.sleep(0.02)
    out["feedback"] = events[0] if events else None
    out["stopped"] = robot.cancel()
    worker.join(30)
    result = box["r"]
    out["cancelled"] = [result.ok, result.error, result.detail["goals"][0]["status"],
                        robot.location(), robot.active_goals()]
    out["goal"] = result.detail["goals"][0]
    robot.disconnect()
    print(json.dumps(out))
""", env)
        state = sim_state(env)
    ok, error, status, code = out["failed"]
    assert not ok and status == "ABORTED" and code == 9000
    fridge = PlaceMap.default().get(FRIDGE)
    assert error == ("navigate: /navigate_to_pose aborted: no known spot within 0.25 m of "
                     f"({fridge.x:.2f}, {fridge.y:.2f}) in frame '/nowhere'")
    feedback = out["feedback"]
    assert feedback is not None, json.dumps(out)
    assert feedback["action"] == "navigate" and feedback["remaining_m"] > 0
    assert feedback["goal_id"] == "c:0/0" and feedback["recoveries"] == 0
    assert out["located"] == ["/eng2/7f/room73B2-base", "pose on /amcl_pose"]
    assert out["stopped"] == 1
    ok, error, status, where, active = out["cancelled"]
    assert (ok, status, active) == (False, "CANCELED", [])
    assert error == "navigate: cancelled (/navigate_to_pose goal CANCELED)"
    assert where == "/eng2/7f/room73B2-base"
    cancelled = [g for g in state["goals"] if g["goal_id"] == str(goal_uuid("c:0/0"))]
    assert [g["status"] for g in cancelled] == ["CANCELED"]
    assert state["location"] == "/eng2/7f/room73B2-base" and state["active"] == {}


@GRAPH
def test_a_goal_accepted_after_its_answer_timed_out_is_cancelled(env: dict[str, str]) -> None:
    """Pick servers that take 1.5 s to accept a goal, against a ``server_timeout`` of 0.5 s:
    the step fails unanswered, and the goal the server then accepts is cancelled on it (ends
    CANCELED, never runs to the end) whether the robot stays connected, disconnects at once,
    or its process ends at once (a server that handles one request at a time)."""
    out = _py(_DRIVER + """
    import subprocess, sys
    from errandbot_msgs.action import Skill
    from nav2_msgs.action import NavigateToPose
    from rclpy.action import ActionServer, CancelResponse, GoalResponse
    from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
    from errandbot.robot.ros2.graph import GraphNode, goal_uuid, uuid_of

    lock = threading.Lock()
    seen = {}

    def note(handle, what):
        with lock:
            seen.setdefault(uuid_of(handle.goal_id), []).append([what, time.monotonic()])

    def slow_accept(_goal):
        time.sleep(1.5)
        return GoalResponse.ACCEPT

    def cancel_requested(handle):
        note(handle, "cancel requested")
        return CancelResponse.ACCEPT

    def run_until_cancelled(handle):
        note(handle, "executing")
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and not handle.is_cancel_requested:
            time.sleep(0.02)
        if handle.is_cancel_requested:
            handle.canceled()
            note(handle, "CANCELED")
        else:
            handle.succeed()
            note(handle, "SUCCEEDED")
        return Skill.Result()

    def serve(node):
        keep.append(ActionServer(node, NavigateToPose, "/late/navigate_to_pose",
                                 lambda handle: NavigateToPose.Result(),
                                 callback_group=ReentrantCallbackGroup()))
        for name, group in (("/late/pick", ReentrantCallbackGroup()),
                            ("/late/pick_in_order", MutuallyExclusiveCallbackGroup())):
            keep.append(ActionServer(node, Skill, name, run_until_cancelled,
                                     goal_callback=slow_accept, cancel_callback=cancel_requested,
                                     callback_group=group))

    keep = []
    server = GraphNode("late_server")
    server.start(serve)

    def ended(goal_id):
        deadline = time.monotonic() + 20
        uid = str(goal_uuid(goal_id))
        while time.monotonic() < deadline:
            with lock:
                steps = [what for what, _ in seen.get(uid, [])]
            if "CANCELED" in steps or "SUCCEEDED" in steps:
                break
            time.sleep(0.05)
        with lock:
            return seen.get(uid, [])

    def late_site(pick):
        site = read_site_data(None, ROS2)
        site["pose"] = None
        site["navigation"] = {**site["navigation"], "action": "/late/navigate_to_pose"}
        site["skills"]["pick"] = {**site["skills"]["pick"], "action": pick,
                                  "server_timeout": 0.5}
        return site

    events = []
    robot = Ros2Robot(world, late_site("/late/pick"), on_progress=events.append)
    robot.connect()
    result = robot.pick("Boss Coffee", key="late:0")
    out["kept"] = [result.ok, result.error, ended("late:0"), robot.active_goals()]
    out["events"] = [e for e in events if "late_acceptance" in e]
    result = robot.pick("Boss Coffee", key="gone:0")
    robot.disconnect()
    out["gone"] = [result.ok, ended("gone:0")]
    crash = subprocess.run([sys.executable, "-c", "\\n".join([
        "import json, os, sys",
        "from errandbot.places import PlaceMap",
        "from errandbot.robot.ros2 import Ros2Robot",
        "robot = Ros2Robot(PlaceMap.default(), json.loads(sys.argv[1]))",
        "robot.connect()",
        "print(robot.pick('Boss Coffee', key='crash:0').ok, flush=True)",
        "os._exit(0)"]), json.dumps(late_site("/late/pick_in_order"))],
        capture_output=True, text=True, timeout=60)
    out["crash"] = [crash.stdout.strip(), ended("crash:0")]
    server.stop()
    print(json.dumps(out))
""", env)
    for steps in (out["kept"][2], out["gone"][1], out["crash"][1]):
        names = [what for what, _ in steps]
        assert "cancel requested" in names and names[-1] == "CANCELED", steps
        assert "SUCCEEDED" not in names
        assert steps[-1][1] - steps[0][1] < 5.0, steps
    ok, error, _, active = out["kept"]
    assert (ok, active, out["gone"][0], out["crash"][0]) == (False, [], False, "False")
    assert error == ("pick: action /late/pick (errandbot_msgs/action/Skill) did not answer the "
                     "goal within 0.5 s (it is cancelled if accepted late)")
    assert out["events"] == [{"action": "pick", "goal_id": "late:0",
                              "late_acceptance": "cancelled"}]


@GRAPH
def test_a_missing_server_is_one_line_naming_it(env: dict[str, str], tmp_path: Path) -> None:
    """A skill whose action server is not there fails its step with one line naming it;
    ``errandbot run`` against a site whose navigation server is not there exits 6 with one
    line naming it (the robot's connect finds it missing)."""
    with _sim(env):
        out = _py(_DRIVER + """
    site = read_site_data(None, ROS2)
    site["skills"]["pick"] = {"action": "/errandbot/no_such_pick", "server_timeout": 1}
    robot = Ros2Robot(world, site)
    robot.connect()
    result = robot.pick("Boss Coffee", key="m:0")
    out["pick"] = [result.ok, result.error]
    robot.disconnect()
    print(json.dumps(out))
""", env)
    assert out["pick"] == [False, "pick: no action server /errandbot/no_such_pick "
                           "(errandbot_msgs/action/Skill) within 1 s; is its node running?"]
    site = tmp_path / "site.yaml"
    site.write_text("version: 1\nworld: eng2\nserver_timeout: 1\n"
                    "navigation: {action: /nobody/navigate_to_pose}\n"
                    "camera: {topic: /nobody/image}\n")
    config = tmp_path / "errandbot.toml"
    config.write_text(f'robot = "ros2"\nros2_site = "{site}"\n')
    run = _cli(["--config", str(config), "run", "--db", str(tmp_path / "r.sqlite3"), "--yes",
                "--choose", "drink=Georgia", "Go to the fridge and give me @drink@."], env)
    assert run.returncode == 6, run.stdout + run.stderr
    assert run.stderr.strip().splitlines()[-1] == (
        f"errandbot: ros2: no action server /nobody/navigate_to_pose "
        f"(nav2_msgs/action/NavigateToPose) within 1 s on ROS_DOMAIN_ID {env['ROS_DOMAIN_ID']}; "
        "is Nav2 (or errandbot sim-ros2) running?")


@GRAPH
def test_speech_through_an_action(env: dict[str, str], tmp_path: Path) -> None:
    """Speech wired as an action (a TTS server) instead of a topic: ``say`` sends the text as
    a goal under the key's UUID, and the buy line goes the same way."""
    data = read_site_data(None, ROS2)
    data["speech"] = {"action": "/errandbot/tts", "type": "errandbot_msgs/action/Skill",
                      "goal": {"skill": "say", "target": "{text}", "place": "{here}"},
                      "buy": "Could I have {item}, please?"}
    site = tmp_path / "tts.yaml"
    site.write_text(yaml.safe_dump(data))
    with _sim(env, "--site", str(site)):
        out = _py(_DRIVER + f"""
    robot = Ros2Robot(world, {str(site)!r})
    robot.connect()
    said = robot.say("Hello, Ken", person="Ken", key="sp:0")
    out["say"] = [said.ok, said.error, said.detail.get("goal_id"), said.detail.get("to")]
    robot.disconnect()
    print(json.dumps(out))
""", env)
        state = sim_state(env)
    assert out["say"] == [True, None, "sp:0", "Ken"]
    tts = [g for g in state["goals"] if g["server"] == "/errandbot/tts"]
    assert [(g["target"], g["goal_id"], g["status"]) for g in tts] == [
        ("Hello, Ken", str(goal_uuid("sp:0")), "SUCCEEDED")]
    assert state["said"] == ["Hello, Ken"]


# ---------------------------------------------------------------------------- kill -9


def _snapshot(db: str) -> tuple[str | None, dict[int, str], bool]:
    """The newest run's id, its steps' statuses and whether its options were read."""
    try:
        with contextlib.closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True,
                                                timeout=1)) as conn:
            row = conn.execute("SELECT run_id, options FROM runs ORDER BY created_at DESC "
                               "LIMIT 1").fetchone()
            if row is None:
                return None, {}, False
            steps = dict(conn.execute("SELECT idx, status FROM run_steps WHERE run_id = ?",
                                      (row[0],)).fetchall())
    except sqlite3.Error:
        return None, {}, False
    return str(row[0]), steps, row[1] not in (None, "{}")


@GRAPH
@pytest.mark.ocr
def test_kill_9_and_resume_sends_each_goal_once(env: dict[str, str], tmp_path: Path) -> None:
    """``kill -9`` of ``errandbot run --robot ros2`` after the first step, while it looks at
    the fridge, then ``errandbot runs resume``: the run succeeds and the simulator received
    every keyed goal once (by its UUID), the finished drive not again."""
    db = str(tmp_path / "runs.sqlite3")
    renv = {**env, "ERRANDBOT_ROBOT": "ros2"}
    with _sim(env):
        proc = subprocess.Popen([sys.executable, "-m", "errandbot", "run", "--db", db, "--yes",
                                 "--json", "--choose", "drink=Georgia",
                                 "Go to the fridge and give me @drink@."],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env=renv, stdin=subprocess.DEVNULL)
        deadline = time.monotonic() + 180
        run_id = None
        while time.monotonic() < deadline:
            run_id, steps, looked = _snapshot(db)
            if steps.get(0) == "done" and not looked:
                proc.send_signal(signal.SIGKILL)
                break
            assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
            time.sleep(0.005)
        proc.wait(timeout=30)
        assert proc.returncode == -signal.SIGKILL and run_id is not None
        resumed = _cli(["runs", "resume", run_id, "--db", db, "--json"], renv)
        assert resumed.returncode == 0, resumed.stderr
        state = sim_state(env)
    report = json.loads(resumed.stdout)
    assert report["status"] == "succeeded", report
    keyed = [g["goal_id"] for g in state["goals"] if g.get("goal_id")
             and g["server"] != "/errandbot/look"]
    assert len(keyed) == len(set(keyed)), state["goals"]
    nav = [g for g in state["goals"] if g["server"] == NAV]
    assert [g["spot"] for g in nav] == [FRIDGE, DESK]
    assert nav[0]["goal_id"] == _uuids(run_id, "0/0")[0]
    assert state["holding"] is None and state["location"] == DESK


# ---------------------------------------------------------------------------- loopback only


class _Sniffer:
    """Counts the UDP packets of one DDS domain (its port range, and the discovery multicast
    group) on every network interface, loopback apart from the rest (a raw packet socket)."""

    def __init__(self, domain: int) -> None:
        self.ports = range(7400 + 250 * domain, 7400 + 250 * (domain + 1))
        self.loopback = 0
        self.outside: dict[tuple[str, str, int], int] = {}
        self._stop = threading.Event()
        self._sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(0x0003))
        self._sock.settimeout(0.1)
        self._thread = threading.Thread(target=self._read, daemon=True)

    def __enter__(self) -> _Sniffer:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self._sock.close()

    def _read(self) -> None:
        while not self._stop.is_set():
            try:
                frame, address = self._sock.recvfrom(65535)
            except TimeoutError:
                continue
            if len(frame) < 34 or struct.unpack("!H", frame[12:14])[0] != 0x0800:
                continue
            ip = frame[14:]
            if ip[9] != 17:
                continue
            head = (ip[0] & 15) * 4
            sport, dport = struct.unpack("!HH", ip[head:head + 4])
            dst = socket.inet_ntoa(ip[16:20])
            if sport in self.ports or dport in self.ports or dst.startswith("239.255."):
                if address[0] == "lo":
                    self.loopback += 1
                else:
                    where = (address[0], dst, dport)
                    self.outside[where] = self.outside.get(where, 0) + 1


@GRAPH
def test_a_callback_that_raises_does_not_stop_the_node(env: dict[str, str]) -> None:
    """A service callback that raises (as a reply to a killed client does) is logged, and the
    node's executor goes on serving: the next request is answered."""
    out = _py("""
        import json, rclpy
        from std_srvs.srv import Trigger
        from errandbot.robot.ros2.graph import GraphNode
        calls = []
        def serve(request, response):
            calls.append(1)
            if len(calls) == 1:
                raise RuntimeError("the first request fails")
            response.success, response.message = True, "answered"
            return response
        keep = []
        graph = GraphNode("raising_server")
        graph.start(lambda node: keep.append(node.create_service(Trigger, "~/ask", serve)))
        rclpy.init()
        node = rclpy.create_node("asker")
        client = node.create_client(Trigger, "/raising_server/ask")
        assert client.wait_for_service(timeout_sec=20)
        answers = []
        for _ in range(2):
            future = client.call_async(Trigger.Request())
            rclpy.spin_until_future_complete(node, future, timeout_sec=8)
            answers.append(future.result().message if future.result() else None)
        graph.stop()
        print(json.dumps({"answers": answers, "calls": len(calls)}))
    """, env)
    assert out == {"answers": [None, "answered"], "calls": 2}, out


@GRAPH
def test_no_dds_traffic_leaves_loopback(env: dict[str, str]) -> None:
    """While the simulator and a robot discover each other and drive, every packet of their
    DDS domain is on loopback (a raw socket watches every interface; the loopback count shows
    it sees the domain's traffic at all)."""
    require("ros2", None if os.geteuid() == 0 else "watching the interfaces needs root")
    with _Sniffer(int(env["ROS_DOMAIN_ID"])) as sniffer:
        with _sim(env):
            out = _py(_DRIVER + """
    robot = Ros2Robot(world)
    robot.connect()
    out["drive"] = robot.navigate("/eng2/7f/room73B2-fridge-front", key="l:0").ok
    out["image"] = list(robot.capture().size)
    robot.disconnect()
    print(json.dumps(out))
""", env)
    assert out == {"drive": True, "image": [1280, 960]}
    assert sniffer.loopback > 0
    assert sniffer.outside == {}


# ---------------------------------------------------------------------------- no ROS needed


def test_goal_uuids_are_the_keys() -> None:
    """A goal id always gives the same UUID, and different ids different ones."""
    assert goal_uuid("run1:0/0") == goal_uuid("run1:0/0")
    assert len({goal_uuid(k) for k in ("run1:0", "run1:0#2", "run1:0/0", "run2:0")}) == 4
    assert goal_uuid("run1:0").version == 5


def test_the_ros2_site_file_reads_in_the_ros2_dialect() -> None:
    site = load_site(None, ROS2)
    assert site.source == "ros2_eng2.yaml"
    assert (site.navigation.name, site.navigation.type) == ("/navigate_to_pose",
                                                            "nav2_msgs/action/NavigateToPose")
    assert site.camera_type == "sensor_msgs/msg/Image"
    assert {ep.type for ep in site.skills.values()} == {"errandbot_msgs/action/Skill"}
    assert [(ep.step, ep.type) for ep in site.elevator] == [
        ("call", "std_srvs/srv/Trigger"), ("ride", "errandbot_msgs/action/Skill")]
    ros1 = read_site_data(None, ROS1)
    assert read_site_data(None, ROS2)["skills"].keys() == ros1["skills"].keys()


@pytest.mark.parametrize(("change", "message"), [
    ({"navigation": {"type": "move_base_msgs/MoveBaseAction"}},
     "navigation: type must be nav2_msgs/action/NavigateToPose"),
    ({"skills": {"pick": {"action": "/p", "type": "my_msgs/PickAction"}}},
     "pick: action type 'my_msgs/PickAction' must be written as package/action/Name"),
    ({"skills": {"pick": {"service": "/p", "type": "std_srvs/Trigger"}}},
     "pick: service type 'std_srvs/Trigger' must be written as package/srv/Name"),
    ({"camera": {"topic": "/c", "type": "sensor_msgs/Image"}},
     "camera: type must be sensor_msgs/msg/Image or sensor_msgs/msg/CompressedImage"),
    ({"speech": {"action": "/tts", "type": "tts_msgs/action/Say"}},
     "speech: give exactly one of 'topic', 'action' or 'service'"),
    ({"speech": {"topic": None, "action": "/tts", "goal": {"text": "{words}"}}},
     "say: goal field text: unknown placeholder {words} (known: arg, args_json, floor, frame, "
     "goal_id, here, key, person, pose, qw, qx, qy, qz, text, x, y, yaw, z)"),
])
def test_bad_ros2_wiring_is_one_line(change: dict[str, Any], message: str) -> None:
    data = read_site_data(None, ROS2)
    for section, value in change.items():
        data[section] = {**data[section], **value}
    with pytest.raises(InputError) as err:
        load_site(data, ROS2)
    assert str(err.value) == f"<site>: {message}"


def test_nothing_is_opened_before_connect() -> None:
    """Constructing a ROS 2 robot imports no rclpy and opens nothing; every skill method of
    the protocol is there."""
    code = ("import sys\nfrom errandbot.places import PlaceMap\n"
            "from errandbot.robot.base import ACTIONS\n"
            "from errandbot.robot.ros2 import Ros2Robot\n"
            "robot = Ros2Robot(PlaceMap.default())\n"
            "missing = [n for n in ACTIONS if not callable(getattr(robot, n, None))]\n"
            "print(robot.connected, 'rclpy' in sys.modules, missing)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["False", "False", "[]"]
