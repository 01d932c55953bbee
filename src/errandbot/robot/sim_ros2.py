"""The simulated world as a ROS 2 node, serving what a ROS 2 site file says the robot has.

``run_sim_ros2`` wraps a ``SimRobot`` (the world's state and physics) in one rclpy node that
serves the site's endpoints: a Nav2-shaped ``NavigateToPose`` action server that drives the
robot along a floor to the spot at the goal's pose (feedback with the distance remaining and
the time left, cancellable, ABORTED with Nav2's error fields when it cannot), the elevator
procedure's call service and ride action, ``errandbot_msgs/action/Skill`` servers for the skills
and the camera's look, the camera topic (``sensor_msgs/msg/Image``, and ``CompressedImage`` on
``.../compressed``), the pose topic (transient local, as AMCL's) and a speech subscriber (or
a speech action, when the site wires speech as one).
``~/state`` and ``~/reset`` (``std_srvs/srv/Trigger``) report what the servers received (goals
with their poses and UUIDs, what was said, the world's log) and start the world afresh.
Parameters ``speed`` (m/s) and ``ride_seconds`` are read at every goal, so a test or a lab can
slow the robot down live (``ros2 param set``).

Design decision: like ``sim-ros`` for ROS 1, the simulator reads the same site file as the
backend and serves exactly what it names, so trying a wiring in simulation checks the wiring.
Rejected alternative: sharing one simulator class across ROS 1 and ROS 2, whose server APIs
(actionlib callbacks, rclpy goal handles) differ in every method that matters; the world's
physics they share is ``SimRobot``, and what a request does there is ``sim_handlers``.
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from errandbot.errors import ErrandError, RobotError
from errandbot.places import PlaceMap
from errandbot.robot.ros2.graph import GraphNode, import_ros2, message_class, uuid_of
from errandbot.robot.roswire.convert import (
    pil_to_compressed_msg,
    pil_to_image_msg,
    quaternion_to_yaw,
    yaw_to_quaternion,
)
from errandbot.robot.roswire.site import ROS2, Endpoint, SiteConfig, load_site, site_for
from errandbot.robot.sim_handlers import GOAL_TOLERANCE_M, Handler, SimHandlers, goal_args

__all__ = ["READY", "SimWorld2", "main", "run_sim_ros2"]

READY = "errandbot sim-ros2: ready"
"""The line printed on stdout once every server is up (tests and scripts wait for it)."""

_TRIGGER = "std_srvs/srv/Trigger"


class SimWorld2(SimHandlers):
    """The ROS 2 servers of the simulated world; ``start(node)`` creates them on a node."""

    def __init__(self, world: PlaceMap, site: SiteConfig, *, start: str | None = None,
                 speed: float = 2.0, ride_seconds: float = 2.0,
                 camera_rate: float = 2.0) -> None:
        self.world = world
        self.site = site
        self.start_symbol = world.get(start or world.start).symbol
        self.speed = speed
        self.ride_seconds = ride_seconds
        self.camera_rate = camera_rate
        self.lock = threading.RLock()
        self.sim = self._fresh_robot()
        self.goals: list[dict[str, Any]] = []
        self.said: list[str] = []
        self.active: dict[str, str] = {}
        self.view: str | None = None
        self.called: str | None = None
        self.frames = 0
        self.node: Any = None
        self._keep: list[Any] = []
        self._camera_cache: dict[str, Any] = {}
        self._stop = threading.Event()
        self._check_wiring()

    def _check_wiring(self) -> None:
        """Refuse, before serving anything, endpoints this simulator cannot play."""
        for ep in (*self.site.elevator, *self.site.skills.values(),
                   *([self.site.look] if self.site.look else []),
                   *([self.site.speech] if self.site.speech else [])):
            if ep.kind == "action" and ep.type != ROS2.skill_action:
                raise RobotError(f"sim-ros2: cannot serve {ep.describe()} for {ep.label}; "
                                 f"the simulator serves {ROS2.skill_action} actions")
            if ep.kind == "service" and ep.type != _TRIGGER:
                raise RobotError(f"sim-ros2: cannot serve {ep.describe()} for {ep.label}; "
                                 f"the simulator serves {_TRIGGER} services")
        for ep in self.site.elevator:
            if ep.step not in ("call", "ride"):
                raise RobotError(f"sim-ros2: cannot play elevator step {ep.step!r} "
                                 "(it plays steps named call and ride)")

    # ------------------------------------------------------------------ serving

    def start(self, node: Any) -> None:
        """Create every server, service, publisher and subscriber the site names on ``node``."""
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from nav2_msgs.action import NavigateToPose
        from rclpy.action import ActionServer, CancelResponse
        from rclpy.callback_groups import ReentrantCallbackGroup
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import CompressedImage, Image
        from std_msgs.msg import String
        from std_srvs.srv import Trigger

        self.node = node
        group = ReentrantCallbackGroup()
        node.declare_parameter("speed", float(self.speed))
        node.declare_parameter("ride_seconds", float(self.ride_seconds))

        def accept_cancel(_handle: Any) -> Any:
            return CancelResponse.ACCEPT

        self._keep.append(ActionServer(node, NavigateToPose, self.site.navigation.name,
                                       self._on_move, cancel_callback=accept_cancel,
                                       callback_group=group))
        skill = message_class(ROS2.skill_action)
        handlers: list[tuple[Endpoint, Handler]] = [
            (ep, self._skill_handler(name)) for name, ep in self.site.skills.items()]
        if self.site.look is not None:
            handlers.append((self.site.look, self._on_look))
        if self.site.speech is not None:
            handlers.append((self.site.speech, self._on_say_goal))
        for ep in self.site.elevator:
            handlers.append((ep, self._on_call if ep.step == "call" else self._on_ride))
        for ep, handler in handlers:
            if ep.kind == "action":
                self._keep.append(ActionServer(node, skill, ep.name,
                                               self._skill_execute(ep, handler, skill),
                                               cancel_callback=accept_cancel,
                                               callback_group=group))
            else:
                self._keep.append(node.create_service(Trigger, ep.name,
                                                      self._trigger_handler(ep, handler),
                                                      callback_group=group))
        self._keep.append(node.create_service(Trigger, "~/state", self._on_state,
                                              callback_group=group))
        self._keep.append(node.create_service(Trigger, "~/reset", self._on_reset,
                                              callback_group=group))
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                             reliability=ReliabilityPolicy.RELIABLE)
        self._pose_pub = node.create_publisher(PoseWithCovarianceStamped,
                                               self.site.pose_topic or "~/pose", latched)
        topic = self.site.camera_topic
        if self.site.camera_type.endswith("CompressedImage"):
            raw = topic[: -len("/compressed")] if topic.endswith("/compressed") else f"{topic}/raw"
            compressed = topic
        else:
            raw, compressed = topic, f"{topic}/compressed"
        self._raw_pub = node.create_publisher(Image, raw, 1)
        self._compressed_pub = node.create_publisher(CompressedImage, compressed, 1)
        if self.site.speech_topic:
            self._keep.append(node.create_subscription(String, self.site.speech_topic,
                                                       self._on_say, 10, callback_group=group))
        self._publish_pose()
        threading.Thread(target=self._camera_loop, name="sim2-camera", daemon=True).start()

    def stop(self) -> None:
        """Stop the camera loop (the node is closed by whoever started it)."""
        self._stop.set()

    def _param(self, name: str, default: float) -> float:
        try:
            return float(self.node.get_parameter(name).value)
        except Exception:  # noqa: BLE001 - an unset or odd parameter falls back
            return default

    def _skill_execute(self, ep: Endpoint, handler: Handler, action: Any) -> Callable[[Any], Any]:
        def execute(handle: Any) -> Any:
            goal = handle.request
            goal_id = uuid_of(handle.goal_id)
            record = {"server": ep.name, "goal_id": goal_id, "skill": goal.skill,
                      "target": goal.target, "place": goal.place, "args": goal_args(goal),
                      "frame": goal.pose.header.frame_id, "x": goal.pose.pose.position.x,
                      "y": goal.pose.pose.position.y}
            with self.lock:
                self.goals.append(record)
                self.active[ep.name] = goal_id
            try:
                ok, message, detail = handler(goal, goal_id)
            except Exception as exc:  # noqa: BLE001 - report, never kill the server thread
                ok, message, detail = False, f"simulator error: {exc}", {}
            with self.lock:
                self.active.pop(ep.name, None)
                record["status"] = "SUCCEEDED" if ok else "ABORTED"
            if ok:
                handle.succeed()
            else:
                handle.abort()
            return action.Result(success=ok, message=message,
                                 detail_json=json.dumps(detail, ensure_ascii=False))

        return execute

    def _trigger_handler(self, ep: Endpoint, handler: Handler) -> Callable[[Any, Any], Any]:
        def serve(request: Any, response: Any) -> Any:
            record = {"server": ep.name, "goal_id": None, "skill": ep.step or ep.label,
                      "service": True}
            with self.lock:
                self.goals.append(record)
            ok, message, _ = handler(None, "")
            record["status"] = "SUCCEEDED" if ok else "ABORTED"
            response.success, response.message = ok, message
            return response

        return serve

    # ------------------------------------------------------------------ navigation

    def _on_move(self, handle: Any) -> Any:
        from nav2_msgs.action import NavigateToPose

        goal_id = uuid_of(handle.goal_id)
        pose = handle.request.pose
        p, o = pose.pose.position, pose.pose.orientation
        record: dict[str, Any] = {
            "server": self.site.navigation.name, "goal_id": goal_id,
            "frame": pose.header.frame_id, "x": p.x, "y": p.y,
            "yaw": round(quaternion_to_yaw(o.x, o.y, o.z, o.w), 6),
            "quaternion": [o.x, o.y, o.z, o.w],
        }
        with self.lock:
            self.goals.append(record)
            self.active[self.site.navigation.name] = goal_id
            here = self.world.get(self.sim.location())

        def finish(status: str, text: str, code: int = 0) -> Any:
            with self.lock:
                self.active.pop(self.site.navigation.name, None)
                record["status"] = status
            if status == "SUCCEEDED":
                handle.succeed()
            elif status == "CANCELED":
                handle.canceled()
            else:
                handle.abort()
            return NavigateToPose.Result(error_code=code, error_msg=text)

        target = self._spot_at(pose.header.frame_id, p.x, p.y)
        record["spot"] = target.symbol if target else None
        if target is None:
            return finish("ABORTED", f"no known spot within {GOAL_TOLERANCE_M} m of "
                          f"({p.x:.2f}, {p.y:.2f}) in frame {pose.header.frame_id!r}",
                          NavigateToPose.Result.UNKNOWN)
        if target.floor != here.floor:
            return finish("ABORTED", f"the goal is on {target.floor} but the robot is on "
                          f"{here.floor}: ride the elevator first", NavigateToPose.Result.TF_ERROR)
        speed = self._param("speed", self.speed)
        distance = math.hypot(target.x - here.x, target.y - here.y)
        duration = distance / speed if speed > 0 else 0.0
        began = time.monotonic()
        feedback = NavigateToPose.Feedback()
        feedback.current_pose.header.frame_id = self.site.frame_of(here)
        while True:
            if handle.is_cancel_requested:
                return finish("CANCELED", f"cancelled on the way to {target.symbol}; the robot "
                              f"stopped near {here.symbol}")
            elapsed = time.monotonic() - began
            share = 1.0 if duration <= 0 else min(1.0, elapsed / duration)
            feedback.current_pose.header.stamp = self.node.get_clock().now().to_msg()
            feedback.current_pose.pose.position.x = here.x + (target.x - here.x) * share
            feedback.current_pose.pose.position.y = here.y + (target.y - here.y) * share
            _, _, qz, qw = yaw_to_quaternion(target.yaw if share >= 1.0 else here.yaw)
            feedback.current_pose.pose.orientation.z = qz
            feedback.current_pose.pose.orientation.w = qw
            feedback.distance_remaining = float(distance * (1.0 - share))
            left = max(0.0, duration - elapsed)
            feedback.estimated_time_remaining.sec = int(left)
            feedback.estimated_time_remaining.nanosec = int((left % 1.0) * 1e9)
            feedback.navigation_time.sec = int(elapsed)
            feedback.navigation_time.nanosec = int((elapsed % 1.0) * 1e9)
            handle.publish_feedback(feedback)
            if share >= 1.0:
                break
            time.sleep(min(0.1, max(0.0, duration * (1.0 - share))))
        with self.lock:
            result = self.sim.navigate(target.symbol, key=goal_id)
            self.view = None
            self.called = None
        self._publish_pose()
        if result.ok:
            return finish("SUCCEEDED", "")
        return finish("ABORTED", result.error or "navigation failed", NavigateToPose.Result.UNKNOWN)

    def _publish_pose(self) -> None:
        from geometry_msgs.msg import PoseWithCovarianceStamped

        with self.lock:
            here = self.world.get(self.sim.location())
        msg = PoseWithCovarianceStamped()
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.header.frame_id = self.site.frame_of(here)
        msg.pose.pose.position.x, msg.pose.pose.position.y = here.x, here.y
        _, _, qz, qw = yaw_to_quaternion(here.yaw)
        msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = qz, qw
        self._pose_pub.publish(msg)

    # ------------------------------------------------------------------ elevator, look, skills

    def _on_say(self, msg: Any) -> None:
        with self.lock:
            self.said.append(msg.data)
            self.sim.say(msg.data)

    def _on_say_goal(self, goal: Any, goal_id: str) -> tuple[bool, str, dict[str, Any]]:
        """Speech wired as an action: the goal's ``target`` is the text."""
        text = goal.target if goal is not None else ""
        with self.lock:
            self.said.append(text)
            result = self.sim.say(text)
        return result.ok, result.error or "", {"said": text}

    # ------------------------------------------------------------------ camera

    def _camera_loop(self) -> None:
        period = 1.0 / self.camera_rate if self.camera_rate > 0 else 0.5
        while not self._stop.is_set():
            began = time.monotonic()
            try:
                self._publish_frame()
            except Exception as exc:  # noqa: BLE001 - keep the camera running, say why
                self.node.get_logger().error(f"sim camera: {exc}", throttle_duration_sec=10.0)
            self._stop.wait(max(0.0, period - (time.monotonic() - began)))

    def _publish_frame(self) -> None:
        want_raw = self._raw_pub.get_subscription_count() > 0
        want_compressed = self._compressed_pub.get_subscription_count() > 0
        if not (want_raw or want_compressed):
            return
        stamp = self.node.get_clock().now().to_msg()
        with self.lock:
            here = self.sim.location()
            containers = self.sim.state()["containers"]
            signature = json.dumps([here, containers.get(here), self.view], sort_keys=True)
            if self._camera_cache.get("signature") != signature:
                self._camera_cache = {"signature": signature,
                                      "image": self.sim.capture(self.view)}
        cache = self._camera_cache
        frame_id = f"{self.site.frame_of(self.world.get(here))}/camera"
        if want_raw:
            if "raw" not in cache:
                cache["raw"] = pil_to_image_msg(cache["image"], frame_id)
            cache["raw"].header.stamp = stamp
            self._raw_pub.publish(cache["raw"])
        if want_compressed:
            if "compressed" not in cache:
                cache["compressed"] = pil_to_compressed_msg(cache["image"], "png", frame_id)
            cache["compressed"].header.stamp = stamp
            self._compressed_pub.publish(cache["compressed"])
        self.frames += 1

    # ------------------------------------------------------------------ inspection

    def _on_state(self, request: Any, response: Any) -> Any:
        response.success = True
        response.message = json.dumps(self.state(), ensure_ascii=False)
        return response

    def _on_reset(self, request: Any, response: Any) -> Any:
        with self.lock:
            if self.active:
                response.success = False
                response.message = f"goals are running: {', '.join(self.active.values())}"
                return response
            self.sim = self._fresh_robot()
            self.goals.clear()
            self.said.clear()
            self.view = None
            self.called = None
            self._camera_cache = {}
        self._publish_pose()
        response.success, response.message = True, f"reset at {self.start_symbol}"
        return response


def run_sim_ros2(world: PlaceMap, site: str | Path | SiteConfig | None = None, *,
                 start: str | None = None, speed: float = 2.0, ride_seconds: float = 2.0,
                 camera_rate: float = 2.0, node_name: str = "errandbot_sim",
                 ready: Callable[[SimWorld2], None] | None = None) -> int:
    """Serve ``world`` over ROS 2 as ``site`` wires it until SIGINT or SIGTERM."""
    config = load_site(site if site is not None else site_for(world, ROS2), ROS2)
    sim = SimWorld2(world, config, start=start, speed=speed, ride_seconds=ride_seconds,
                    camera_rate=camera_rate)
    import_ros2("sensor_msgs.msg", "nav2_msgs.action", "std_srvs.srv", "errandbot_msgs.action")
    graph = GraphNode(node_name)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    graph.start(sim.start)
    try:
        if ready is not None:
            ready(sim)
        stop.wait()
    finally:
        sim.stop()
        graph.stop()
    return 0


def main(argv: list[str] | None = None) -> int:
    """``errandbot sim-ros2`` / ``python -m errandbot.robot.sim_ros2``: serve the world."""
    parser = argparse.ArgumentParser(prog="errandbot sim-ros2",
                                     description="Run the simulated world as ROS 2 nodes.")
    parser.add_argument("--world", default="eng2", help="packaged world name or YAML path")
    parser.add_argument("--site", default=None,
                        help="ROS 2 wiring: packaged name or YAML path (default ros2_<world>)")
    parser.add_argument("--start", default=None, help="symbol where the robot starts")
    parser.add_argument("--speed", type=float, default=2.0,
                        help="driving speed in m/s (0: arrive at once)")
    parser.add_argument("--ride-seconds", type=float, default=2.0,
                        help="how long an elevator ride takes")
    parser.add_argument("--camera-rate", type=float, default=2.0, help="camera frames per second")
    parser.add_argument("--name", default="errandbot_sim", help="the node's name")
    args = parser.parse_args(argv)
    try:
        world = PlaceMap.named(args.world)

        def announce(sim: SimWorld2) -> None:
            print(f"{READY} (world {world.name}, site {sim.site.source}, "
                  f"NavigateToPose {sim.site.navigation.name})", flush=True)

        return run_sim_ros2(world, args.site or site_for(world, ROS2), start=args.start,
                            speed=args.speed, ride_seconds=args.ride_seconds,
                            camera_rate=args.camera_rate, node_name=args.name, ready=announce)
    except ErrandError as exc:
        print(f"errandbot sim-ros2: {exc}", file=sys.stderr)
        return exc.exit_code


if __name__ == "__main__":
    sys.exit(main())
