"""The simulated world as ROS nodes, served where a site's wiring says the robot's parts are.

``run_sim_ros`` wraps a ``SimRobot`` (the world's state and physics) in one ROS node that serves
the site file's endpoints: a ``move_base`` action server that drives the robot along a floor to
the spot at the goal's pose (feedback on the way, cancellable), the elevator procedure's call
service and ride action, action servers for open/close/pick/place/pass/buy/find and the camera's
look, a camera topic of rendered images (``sensor_msgs/Image``, and ``CompressedImage`` on the
matching ``.../compressed`` topic), the pose topic, and a speech subscriber. ``~state`` and
``~reset`` (``std_srvs/Trigger``) report what the servers received (goals with their poses and
ids, what was said, the world's log) and start the world afresh. Parameters ``~speed`` (m/s)
and ``~ride_seconds`` are read at every goal, so a test or a lab can slow the robot down live.

Design decision: the simulator reads the same site file as the backend and serves exactly what
it names, so trying a wiring in simulation checks the wiring itself. Rejected alternative: a
simulator with fixed names of its own, against which a wrong site file would only show up on
the real robot.

Physics kept honest: move_base refuses a goal on another floor (ride the elevator first), a
ride needs the elevator called at the robot's floor, a cancelled drive leaves the robot where
it started, and a camera frame is stamped before the state it shows is read, so a frame stamped
after an action always shows that action's outcome.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from errandbot.errors import ErrandError, RobotError
from errandbot.places import PlaceMap
from errandbot.robot.ros1 import (
    SKILL_ACTION,
    Endpoint,
    SiteConfig,
    import_ros,
    load_site,
    message_class,
    pil_to_compressed_msg,
    pil_to_image_msg,
    quaternion_to_yaw,
    site_for,
    yaw_to_quaternion,
)
from errandbot.robot.sim_handlers import GOAL_TOLERANCE_M, SimHandlers, goal_args

__all__ = ["SimWorldNode", "main", "run_sim_ros"]

READY = "errandbot sim-ros: ready"
"""The line printed on stdout once every server is up (tests and scripts wait for it)."""



class SimWorldNode(SimHandlers):
    """The ROS servers of the simulated world; ``start()`` needs an initialised rospy node."""

    def __init__(
        self,
        world: PlaceMap,
        site: SiteConfig,
        *,
        start: str | None = None,
        speed: float = 2.0,
        ride_seconds: float = 2.0,
        camera_rate: float = 2.0,
        compressed_format: str = "png",
    ) -> None:
        self.world = world
        self.site = site
        self.start_symbol = world.get(start or world.start).symbol
        self.speed = speed
        self.ride_seconds = ride_seconds
        self.camera_rate = camera_rate
        self.compressed_format = compressed_format
        self.lock = threading.RLock()
        self.sim = self._fresh_robot()
        self.goals: list[dict[str, Any]] = []
        self.said: list[str] = []
        self.active: dict[str, str] = {}
        self.view: str | None = None
        self.called: str | None = None
        self.frames = 0
        self._servers: list[Any] = []
        self._services: list[Any] = []
        self._camera_cache: dict[str, Any] = {}
        self._pose_pub: Any = None
        self._check_wiring()

    def _check_wiring(self) -> None:
        """Refuse, before serving anything, endpoints this simulator cannot play."""
        for ep in (*self.site.elevator, *self.site.skills.values(),
                   *([self.site.look] if self.site.look else [])):
            if ep.kind == "action" and ep.type != SKILL_ACTION:
                raise RobotError(f"sim-ros: cannot serve {ep.describe()} for {ep.label}; "
                                 f"the simulator serves {SKILL_ACTION} actions")
            if ep.kind == "service" and ep.type != "std_srvs/Trigger":
                raise RobotError(f"sim-ros: cannot serve {ep.describe()} for {ep.label}; "
                                 "the simulator serves std_srvs/Trigger services")
        for ep in self.site.elevator:
            if ep.step not in ("call", "ride"):
                raise RobotError(f"sim-ros: cannot play elevator step {ep.step!r} "
                                 "(it plays steps named call and ride)")

    # ------------------------------------------------------------------ serving

    def start(self) -> None:
        """Create every server, service, publisher and subscriber the site names."""
        import actionlib
        import rospy
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from move_base_msgs.msg import MoveBaseAction
        from sensor_msgs.msg import CompressedImage, Image
        from std_msgs.msg import String
        from std_srvs.srv import Trigger

        rospy.set_param("~speed", float(self.speed))
        rospy.set_param("~ride_seconds", float(self.ride_seconds))
        self._nav = actionlib.SimpleActionServer(
            self.site.navigation.name, MoveBaseAction,
            execute_cb=lambda goal: self._on_move(goal), auto_start=False)
        self._servers.append(self._nav)

        skill_action = message_class(SKILL_ACTION)
        handlers: list[tuple[Endpoint, Callable[[Any, str], tuple[bool, str, dict[str, Any]]]]]
        handlers = [(ep, self._skill_handler(name)) for name, ep in self.site.skills.items()]
        if self.site.look is not None:
            handlers.append((self.site.look, self._on_look))
        for ep in self.site.elevator:
            handlers.append((ep, self._on_call if ep.step == "call" else self._on_ride))
        for ep, handler in handlers:
            if ep.kind == "action":
                self._servers.append(self._skill_server(ep, handler, skill_action))
            else:
                self._services.append(rospy.Service(ep.name, Trigger,
                                                    self._trigger_handler(ep, handler)))
        self._services.append(rospy.Service("~state", Trigger, self._on_state))
        self._services.append(rospy.Service("~reset", Trigger, self._on_reset))
        self._pose_pub = rospy.Publisher(self.site.pose_topic or "~pose",
                                         PoseWithCovarianceStamped, queue_size=1, latch=True)
        raw_topic, compressed_topic = _camera_topics(self.site.camera_topic,
                                                     self.site.camera_type)
        self._raw_pub = rospy.Publisher(raw_topic, Image, queue_size=1)
        self._compressed_pub = rospy.Publisher(compressed_topic, CompressedImage, queue_size=1)
        if self.site.speech_topic:
            self._services.append(rospy.Subscriber(self.site.speech_topic, String, self._on_say))
        for server in self._servers:
            server.start()
        self._publish_pose()
        threading.Thread(target=self._camera_loop, name="sim-camera", daemon=True).start()

    def _skill_server(self, ep: Endpoint,
                      handler: Callable[[Any, str], tuple[bool, str, dict[str, Any]]],
                      action_cls: Any) -> Any:
        import actionlib

        result_cls = type(action_cls().action_result.result)
        holder: list[Any] = []

        def execute(goal: Any) -> None:
            server = holder[0]
            goal_id = server.current_goal.get_goal_id().id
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
            result = result_cls(success=ok, message=message,
                                detail_json=json.dumps(detail, ensure_ascii=False))
            with self.lock:
                self.active.pop(ep.name, None)
                record["status"] = "SUCCEEDED" if ok else "ABORTED"
            if ok:
                server.set_succeeded(result, "done")
            else:
                server.set_aborted(result, message)

        server = actionlib.SimpleActionServer(ep.name, action_cls, execute_cb=execute,
                                              auto_start=False)
        holder.append(server)
        return server

    def _trigger_handler(self, ep: Endpoint,
                         handler: Callable[[Any, str], tuple[bool, str, dict[str, Any]]]
                         ) -> Callable[[Any], Any]:
        from std_srvs.srv import TriggerResponse

        def serve(request: Any) -> Any:
            record = {"server": ep.name, "goal_id": None, "skill": ep.step or ep.label,
                      "service": True}
            with self.lock:
                self.goals.append(record)
            ok, message, _ = handler(None, "")
            record["status"] = "SUCCEEDED" if ok else "ABORTED"
            return TriggerResponse(success=ok, message=message)

        return serve

    # ------------------------------------------------------------------ navigation

    def _on_move(self, goal: Any) -> None:
        import rospy
        from move_base_msgs.msg import MoveBaseFeedback

        server = self._nav
        goal_id = server.current_goal.get_goal_id().id
        pose = goal.target_pose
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

        def finish(status: str, text: str) -> None:
            with self.lock:
                self.active.pop(self.site.navigation.name, None)
                record["status"] = status
            if status == "SUCCEEDED":
                server.set_succeeded(None, text)
            elif status == "PREEMPTED":
                server.set_preempted(None, text)
            else:
                server.set_aborted(None, text)

        target = self._spot_at(pose.header.frame_id, p.x, p.y)
        record["spot"] = target.symbol if target else None
        if target is None:
            finish("ABORTED", f"no known spot within {GOAL_TOLERANCE_M} m of "
                   f"({p.x:.2f}, {p.y:.2f}) in frame {pose.header.frame_id!r}")
            return
        if target.floor != here.floor:
            finish("ABORTED", f"the goal is on {target.floor} but the robot is on {here.floor}: "
                   "ride the elevator first")
            return
        speed = float(rospy.get_param("~speed", self.speed))
        distance = math.hypot(target.x - here.x, target.y - here.y)
        duration = distance / speed if speed > 0 else 0.0
        began = time.monotonic()
        feedback = MoveBaseFeedback()
        feedback.base_position.header.frame_id = self.site.frame_of(here)
        while True:
            if server.is_preempt_requested() or rospy.is_shutdown():
                finish("PREEMPTED", f"cancelled on the way to {target.symbol}; the robot "
                       f"stopped near {here.symbol}")
                return
            share = 1.0 if duration <= 0 else min(1.0, (time.monotonic() - began) / duration)
            x = here.x + (target.x - here.x) * share
            y = here.y + (target.y - here.y) * share
            feedback.base_position.header.stamp = rospy.Time.now()
            feedback.base_position.pose.position.x = x
            feedback.base_position.pose.position.y = y
            _, _, qz, qw = yaw_to_quaternion(target.yaw if share >= 1.0 else here.yaw)
            feedback.base_position.pose.orientation.z = qz
            feedback.base_position.pose.orientation.w = qw
            server.publish_feedback(feedback)
            if share >= 1.0:
                break
            time.sleep(min(0.1, max(0.0, duration * (1.0 - share))))
        with self.lock:
            result = self.sim.navigate(target.symbol, key=goal_id)
            self.view = None
            self.called = None
        self._publish_pose()
        if result.ok:
            finish("SUCCEEDED", f"arrived at {target.symbol}")
        else:
            finish("ABORTED", result.error or "navigation failed")

    def _param(self, name: str, default: float) -> float:
        """The node's private parameter ``~name``, read at every goal (``rosparam set``)."""
        import rospy

        return float(rospy.get_param(f"~{name}", default))

    def _publish_pose(self) -> None:
        import rospy
        from geometry_msgs.msg import PoseWithCovarianceStamped

        with self.lock:
            here = self.world.get(self.sim.location())
        msg = PoseWithCovarianceStamped()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.site.frame_of(here)
        msg.pose.pose.position.x, msg.pose.pose.position.y = here.x, here.y
        _, _, qz, qw = yaw_to_quaternion(here.yaw)
        msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = qz, qw
        if self._pose_pub is not None:
            self._pose_pub.publish(msg)

    # ------------------------------------------------------------------ elevator, look, skills

    def _on_say(self, msg: Any) -> None:
        with self.lock:
            self.said.append(msg.data)
            self.sim.say(msg.data)

    # ------------------------------------------------------------------ camera

    def _camera_loop(self) -> None:
        import rospy

        period = 1.0 / self.camera_rate if self.camera_rate > 0 else 0.5
        while not rospy.is_shutdown():
            began = time.monotonic()
            try:
                self._publish_frame()
            except Exception as exc:  # noqa: BLE001 - keep the camera running, say why once
                rospy.logerr_throttle(10, f"sim camera: {exc}")
            time.sleep(max(0.0, period - (time.monotonic() - began)))

    def _publish_frame(self) -> None:
        import rospy

        want_raw = self._raw_pub.get_num_connections() > 0
        want_compressed = self._compressed_pub.get_num_connections() > 0
        if not (want_raw or want_compressed):
            return
        stamp = rospy.Time.now()
        with self.lock:
            here = self.sim.location()
            containers = self.sim.state()["containers"]
            signature = json.dumps([here, containers.get(here), self.view], sort_keys=True)
            if self._camera_cache.get("signature") != signature:
                image = self.sim.capture(self.view)
                self._camera_cache = {"signature": signature, "image": image}
        cache = self._camera_cache
        frame_id = f"{self.site.frame_of(self.world.get(here))}/camera"
        if want_raw:
            if "raw" not in cache:
                cache["raw"] = pil_to_image_msg(cache["image"], frame_id)
            cache["raw"].header.stamp = stamp
            self._raw_pub.publish(cache["raw"])
        if want_compressed:
            if "compressed" not in cache:
                cache["compressed"] = pil_to_compressed_msg(cache["image"],
                                                            self.compressed_format, frame_id)
            cache["compressed"].header.stamp = stamp
            self._compressed_pub.publish(cache["compressed"])
        self.frames += 1

    # ------------------------------------------------------------------ inspection

    def _on_state(self, request: Any) -> Any:
        from std_srvs.srv import TriggerResponse

        return TriggerResponse(success=True, message=json.dumps(self.state(), ensure_ascii=False))

    def _on_reset(self, request: Any) -> Any:
        from std_srvs.srv import TriggerResponse

        with self.lock:
            if self.active:
                return TriggerResponse(success=False, message=f"goals are running: "
                                       f"{', '.join(self.active.values())}")
            self.sim = self._fresh_robot()
            self.goals.clear()
            self.said.clear()
            self.view = None
            self.called = None
            self._camera_cache = {}
        self._publish_pose()
        return TriggerResponse(success=True, message=f"reset at {self.start_symbol}")


def _camera_topics(topic: str, type_name: str) -> tuple[str, str]:
    """(raw topic, compressed topic) by image_transport's naming, from the site's camera."""
    if type_name.endswith("CompressedImage"):
        raw = topic[: -len("/compressed")] if topic.endswith("/compressed") else f"{topic}/raw"
        return raw, topic
    return topic, f"{topic}/compressed"


def run_sim_ros(
    world: PlaceMap,
    site: str | Path | SiteConfig | None = None,
    *,
    start: str | None = None,
    speed: float = 2.0,
    ride_seconds: float = 2.0,
    camera_rate: float = 2.0,
    node_name: str = "errandbot_sim",
    argv: Sequence[str] | None = None,
    ready: Callable[[SimWorldNode], None] | None = None,
) -> int:
    """Serve ``world`` over ROS as ``site`` wires it until the node is shut down (Ctrl-C).

    The master is the one ``ROS_MASTER_URI`` names; ``argv`` may carry ROS remappings.
    """
    config = load_site(site if site is not None else site_for(world))
    node = SimWorldNode(world, config, start=start, speed=speed, ride_seconds=ride_seconds,
                        camera_rate=camera_rate)
    import_ros("move_base_msgs.msg", "sensor_msgs.msg", "std_srvs.srv")
    import rosgraph
    import rospy

    from errandbot.robot.ros1.backend import _check_master

    _check_master(rosgraph.get_master_uri())
    rospy.init_node(node_name, argv=list(argv) if argv is not None else None,
                    disable_signals=False)
    node.start()
    if ready is not None:
        ready(node)
    rospy.spin()
    return 0


def main(argv: list[str] | None = None) -> int:
    """``errandbot sim-ros`` / ``python -m errandbot.robot.sim_ros``: serve the simulated world."""
    raw = list(sys.argv[1:] if argv is None else argv)
    ours = [a for a in raw if ":=" not in a]
    parser = argparse.ArgumentParser(prog="errandbot sim-ros",
                                     description="Run the simulated world as ROS nodes.")
    parser.add_argument("--world", default="eng2", help="packaged world name or YAML path")
    parser.add_argument("--site", default=None,
                        help="ROS wiring: packaged name or YAML path (default ros_<world>)")
    parser.add_argument("--start", default=None, help="symbol where the robot starts")
    parser.add_argument("--speed", type=float, default=2.0,
                        help="driving speed in m/s (0: arrive at once)")
    parser.add_argument("--ride-seconds", type=float, default=2.0,
                        help="how long an elevator ride takes")
    parser.add_argument("--camera-rate", type=float, default=2.0, help="camera frames per second")
    parser.add_argument("--name", default="errandbot_sim", help="the node's name")
    args = parser.parse_args(ours)
    try:
        world = PlaceMap.named(args.world)
        site = args.site or site_for(world)

        def announce(node: SimWorldNode) -> None:
            print(f"{READY} (world {world.name}, site {node.site.source}, "
                  f"move_base {node.site.navigation.name})", flush=True)

        return run_sim_ros(world, site, start=args.start, speed=args.speed,
                           ride_seconds=args.ride_seconds, camera_rate=args.camera_rate,
                           node_name=args.name, argv=["errandbot_sim", *[a for a in raw
                                                                          if ":=" in a]],
                           ready=announce)
    except ErrandError as exc:
        print(f"errandbot sim-ros: {exc}", file=sys.stderr)
        return exc.exit_code


if __name__ == "__main__":
    sys.exit(main())
