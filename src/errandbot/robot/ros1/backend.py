"""``Ros1Robot``: the ``Robot`` protocol over a ROS master: ``move_base`` goals per walking leg,
the site's elevator procedure per floor change, the camera topic, speech, and an action or
service per skill, each goal under the runtime's idempotency key, all logged in the shared
``ActionLog``."""

from __future__ import annotations

import copy
import math
import os
import socket
import threading
import time
import weakref
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any
from urllib.parse import urlparse

from PIL import Image

from errandbot.errors import InputError, RobotError
from errandbot.places import Leg, Place, PlaceMap, Pose
from errandbot.robot.base import ActionResult
from errandbot.robot.common import ActionLog, route_floors
from errandbot.robot.ros1.messages import import_ros, message_class
from errandbot.robot.roswire.calls import Outcome, SiteSkills, call_context, read_result
from errandbot.robot.roswire.convert import (
    _status_name,
    image_msg_to_pil,
    msg_to_dict,
)
from errandbot.robot.roswire.goals import _set_pose, fill_message
from errandbot.robot.roswire.site import (
    Endpoint,
    SiteConfig,
    load_site,
    site_for,
)

if TYPE_CHECKING:
    from errandbot.robot.base import Robot

_node_master: list[str] = []

# ---------------------------------------------------------------------------- the backend


class Ros1Robot(SiteSkills):
    """A ``Robot`` that drives a ROS 1 robot: move_base, a camera topic, actions for the skills.

    ``site`` is the wiring (a packaged name, a YAML path or a mapping; default: the one that
    ships for the world, ``ros_eng2`` for eng2);
    ``start`` is where the robot is when no pose arrives on the site's pose topic;
    ``on_progress`` receives navigation and skill feedback as dicts. The master is the one
    ``ROS_MASTER_URI`` names. Nothing is imported or opened before ``connect()``.
    """

    def __init__(
        self,
        world: PlaceMap,
        site: str | Path | Mapping[str, Any] | SiteConfig | None = None,
        *,
        start: str | None = None,
        on_progress: Callable[[dict[str, Any]], None] | None = None,
    ) -> None:
        self.world = world
        self.site = load_site(site if site is not None else site_for(world))
        if self.site.world is not None and self.site.world != world.name:
            raise InputError(f"{self.site.source}: wiring for world {self.site.world!r}, "
                             f"not {world.name!r}")
        self._start = world.get(start or world.start).symbol
        self._location = self._start
        self.on_progress = on_progress
        self.log = ActionLog()
        self.connected = False
        self.location_source = "start"
        self._lock = threading.Lock()
        self._active: dict[str, Any] = {}
        self._cancelled = False
        self._cancelled_ids: set[str] = set()
        self._counter = 0
        self._clients: dict[str, Any] = {}
        self._frame: tuple[Any, float] | None = None
        self._frame_cond = threading.Condition()
        self._pose_msg: Any = None
        self._pose_event = threading.Event()
        self._subscribers: list[Any] = []
        self._speech: Any = None

    # ------------------------------------------------------------------ connection

    def connect(self) -> None:
        """Check the master, start this process's ROS node and open every topic and client.

        Action servers are not waited for here: a missing one fails the step that needs it.
        """
        if self.connected:
            return
        modules = ["move_base_msgs.msg", "sensor_msgs.msg"]
        if self.site.speech_topic:
            modules.append("std_msgs.msg")
        import_ros(*modules)
        import rosgraph
        import rospy

        uri = rosgraph.get_master_uri()
        _check_master(uri)
        if rospy.core.is_initialized():
            if rospy.is_shutdown():
                raise RobotError("ros1: this process's ROS node was shut down; start a new process")
            if _node_master and _node_master[0].rstrip("/") != uri.rstrip("/"):
                raise RobotError(f"ros1: this process's ROS node is registered with "
                                 f"{_node_master[0]}, not {uri}; use one master per process")
        else:
            rospy.init_node(self.site.node, anonymous=True, argv=[], disable_signals=True)
            _node_master[:] = [uri]
        self._open()
        self.connected = True
        if self.site.pose_topic and self._pose_event.wait(self.site.pose_timeout):
            self._locate_from_pose()

    def _open(self) -> None:
        import actionlib
        import rospy

        endpoints = [self.site.navigation, *self.site.elevator, *self.site.skills.values()]
        if self.site.look is not None:
            endpoints.append(self.site.look)
        if self.site.speech is not None:
            endpoints.append(self.site.speech)
        for ep in endpoints:
            if ep.kind == "action" and ep.name not in self._clients:
                self._clients[ep.name] = actionlib.ActionClient(ep.name, message_class(ep.type))
            elif ep.kind == "service":
                message_class(ep.type, "srv")
        image_cls = message_class(self.site.camera_type)
        self._subscribers.append(rospy.Subscriber(
            self.site.camera_topic, image_cls, self._on_frame, queue_size=1, buff_size=2**26,
            tcp_nodelay=True))
        if self.site.pose_topic:
            from geometry_msgs.msg import PoseWithCovarianceStamped

            self._subscribers.append(rospy.Subscriber(
                self.site.pose_topic, PoseWithCovarianceStamped, self._on_pose, queue_size=1))
        if self.site.speech_topic:
            from std_msgs.msg import String

            self._speech = rospy.Publisher(self.site.speech_topic, String, queue_size=10)

    def disconnect(self) -> None:
        """Cancel what is running and drop this robot's topics and clients (the node stays)."""
        self.cancel()
        for sub in self._subscribers:
            sub.unregister()
        self._subscribers.clear()
        if self._speech is not None:
            self._speech.unregister()
            self._speech = None
        for client in self._clients.values():
            client.stop()
        self._clients.clear()
        self.connected = False

    def _on_frame(self, msg: Any) -> None:
        with self._frame_cond:
            self._frame = (msg, time.monotonic())
            self._frame_cond.notify_all()

    def _on_pose(self, msg: Any) -> None:
        self._pose_msg = msg
        self._pose_event.set()

    def _locate_from_pose(self) -> None:
        """Set the location to the spot nearest the latest pose, on the floor of its frame."""
        msg = self._pose_msg
        frame = msg.header.frame_id
        x, y = msg.pose.pose.position.x, msg.pose.pose.position.y
        spots = [p for p in self.world.places()
                 if p.kind == "spot" and self.site.frame_of(p) == frame]
        if spots:
            nearest = min(spots, key=lambda p: math.hypot(p.x - x, p.y - y))
            self._location = nearest.symbol
            self.location_source = f"pose on {self.site.pose_topic}"

    # ------------------------------------------------------------------ state

    def location(self) -> str:
        """The map symbol where the robot is (from the pose topic at connect, then navigation)."""
        return self._location

    def state(self) -> dict[str, Any]:
        """What a resumed run needs: the location and the action log (JSON-ready)."""
        return copy.deepcopy({"backend": "ros1", "world": self.world.name,
                              "location": self._location, "log": self.log})

    @classmethod
    def from_state(cls, world: PlaceMap, state: dict[str, Any],
                   site: str | Path | Mapping[str, Any] | SiteConfig | None = None,
                   on_progress: Callable[[dict[str, Any]], None] | None = None) -> Ros1Robot:
        """A robot that remembers the saved log (``state()``); call ``connect()`` before acting."""
        if state.get("backend") != "ros1" or state.get("world") != world.name:
            raise InputError(f"saved robot state is not a ros1 state for world {world.name!r}")
        robot = cls(world, site, start=state.get("location"), on_progress=on_progress)
        robot.log = ActionLog(state.get("log", []))
        return robot

    def active_goals(self) -> list[str]:
        """Ids of the goals this robot has sent and not seen finish."""
        with self._lock:
            return list(self._active)

    def cancel(self) -> int:
        """Cancel every goal in flight (the step then fails as cancelled); returns how many."""
        with self._lock:
            self._cancelled = True
            self._cancelled_ids.update(self._active)
            handles = list(self._active.values())
        for handle in handles:
            handle.cancel()
        return len(handles)

    # ------------------------------------------------------------------ machinery

    def _act(self, action: str, args: dict[str, Any], key: str | None,
             body: Callable[[str], ActionResult]) -> ActionResult:
        """Run one action once: replay a finished key, else send it under a goal id and log it."""
        if not self.connected:
            return ActionResult(False, error=f"{action}: robot not connected (call connect())")
        replayed = self.log.replay(action, key)
        if replayed is not None:
            return replayed
        attempts = self.log.failed_tries(key)
        self._counter += 1
        if key is None:
            import rospy

            goal_id = f"{rospy.get_name()}/{action}-{self._counter}-{time.time():.3f}"
        else:
            goal_id = key if attempts == 0 else f"{key}#{attempts + 1}"
        at = self._location
        with self._lock:
            self._cancelled = False
        result = body(goal_id)
        self.log.record(action, args, key, at, result, goal_id=goal_id)
        return result

    def _context(self, args: Mapping[str, Any], key: str | None, goal_id: str,
                 place: Place | None = None) -> dict[str, Any]:
        return call_context(self.site, place or self.world.get(self._location), args, key,
                            goal_id)

    def _progress(self, event: dict[str, Any]) -> None:
        if self.on_progress is not None:
            try:
                self.on_progress(event)
            except Exception:  # noqa: BLE001 - a display callback must not stop the robot
                pass

    def _send_goal(self, ep: Endpoint, goal: Any, goal_id: str,
                   on_feedback: Callable[[Any], None] | None = None) -> Outcome:
        """Send ``goal`` under ``goal_id`` and wait for the end, the timeout or a cancel."""
        import rospy
        from actionlib.action_client import ClientGoalHandle, CommState, CommStateMachine
        from actionlib_msgs.msg import GoalID
        from std_msgs.msg import Header

        client = self._clients[ep.name]
        what = f"{ep.label}: {ep.describe()}"
        wait = ep.server_timeout or self.site.server_timeout
        if not client.wait_for_server(rospy.Duration.from_sec(wait)):
            return Outcome(False, "NO_SERVER", f"{ep.label}: no action server {ep.name} "
                            f"({ep.type}) within {wait:g} s; is its node running?")
        done = threading.Event()
        feedback = [0]

        def on_transition(handle: Any) -> None:
            if handle.get_comm_state() == CommState.DONE:
                done.set()

        def on_fb(handle: Any, msg: Any) -> None:
            feedback[0] += 1
            if on_feedback is not None:
                on_feedback(msg)

        # actionlib's send_goal makes its own goal id; this is its GoalManager.init_goal with
        # the idempotency key as the id, so the server (and its log) sees the runtime's key.
        manager = client.manager
        now = rospy.get_rostime()
        action_goal = manager.ActionGoal(header=Header(stamp=now),
                                         goal_id=GoalID(id=goal_id, stamp=now), goal=goal)
        csm = CommStateMachine(action_goal, on_transition, on_fb, manager.send_goal_fn,
                               manager.cancel_fn)
        with manager.list_mutex:
            manager.statuses.append(weakref.ref(csm))
        handle = ClientGoalHandle(csm)
        with self._lock:
            cancelled = self._cancelled
            self._active[goal_id] = handle
        try:
            manager.send_goal_fn(action_goal)
            if cancelled:
                with self._lock:
                    self._cancelled_ids.add(goal_id)
                handle.cancel()
            finished = done.wait(ep.timeout)
            if not finished:
                status = _status_name(handle.get_goal_status())
                handle.cancel()
                done.wait(min(2.0, ep.timeout))
                return Outcome(False, status, f"{what} gave no result within {ep.timeout:g} s "
                                f"(goal status {status}); the goal was cancelled",
                                {"goal_id": goal_id, "feedback": feedback[0]})
        finally:
            with self._lock:
                self._active.pop(goal_id, None)
        status = _status_name(handle.get_goal_status())
        text = handle.get_goal_status_text() or ""
        detail: dict[str, Any] = {"goal_id": goal_id, "server": ep.name, "status": status,
                                  "feedback": feedback[0]}
        result = handle.get_result()
        ok, error, extra = read_result(ep, result)
        detail.update(extra)
        if status in ("PREEMPTED", "RECALLED") and goal_id in self._cancelled_ids:
            return Outcome(False, status, f"{ep.label}: cancelled ({ep.name} goal {status})",
                            detail)
        if status != "SUCCEEDED" or not ok:
            reason = error or text or "no reason given"
            return Outcome(False, status, f"{ep.label}: {ep.name} {status.lower()}: {reason}",
                            detail)
        return Outcome(True, status, None, detail)

    def _call_service(self, ep: Endpoint, context: Mapping[str, Any]) -> Outcome:
        """Call a service with its request filled from the template; time out like a goal."""
        import rospy

        wait = ep.server_timeout or self.site.server_timeout
        try:
            rospy.wait_for_service(ep.name, timeout=wait)
        except rospy.ROSException:
            return Outcome(False, "NO_SERVER", f"{ep.label}: no service {ep.name} ({ep.type}) "
                            f"within {wait:g} s; is its node running?")
        service = message_class(ep.type, "srv")
        request = service._request_class()
        fill_message(request, ep.goal, context, ep.label)
        box: dict[str, Any] = {}

        def call() -> None:
            try:
                box["response"] = rospy.ServiceProxy(ep.name, service)(request)
            except (rospy.ServiceException, rospy.ROSException, OSError) as exc:
                box["error"] = str(exc).splitlines()[0] if str(exc) else type(exc).__name__

        worker = threading.Thread(target=call, daemon=True)
        worker.start()
        worker.join(ep.timeout)
        if worker.is_alive():
            return Outcome(False, "TIMEOUT", f"{ep.label}: service {ep.name} gave no answer "
                            f"within {ep.timeout:g} s")
        if "error" in box:
            return Outcome(False, "FAILED", f"{ep.label}: service {ep.name} failed: "
                            f"{box['error']}")
        ok, error, extra = read_result(ep, box["response"])
        detail = {"service": ep.name, **extra}
        if not ok:
            return Outcome(False, "FAILED", f"{ep.label}: {ep.name}: {error or 'refused'}",
                            detail)
        return Outcome(True, "SUCCEEDED", None, detail)

    def _run(self, ep: Endpoint, context: Mapping[str, Any], goal_id: str) -> Outcome:
        """Run one configured endpoint (action goal or service call) with ``context``."""
        try:
            if ep.kind == "service":
                return self._call_service(ep, context)
            goal = type(message_class(ep.type)().action_goal.goal)()
            if hasattr(goal, "pose") and hasattr(goal.pose, "pose"):
                goal.pose.pose.orientation.w = 1.0
            fill_message(goal, ep.goal, context, ep.label)

            def feedback(msg: Any) -> None:
                self._progress({"action": ep.label, "goal_id": goal_id,
                                "feedback": msg_to_dict(msg)})

            return self._send_goal(ep, goal, goal_id, feedback)
        except (ValueError, TypeError) as exc:
            return Outcome(False, "BAD_GOAL", f"{ep.label}: cannot fill the goal ({exc})")
        except RobotError as exc:
            return Outcome(False, "BAD_GOAL", str(exc))

    # ------------------------------------------------------------------ navigation

    def navigate(self, symbol: str, key: str | None = None) -> ActionResult:
        """Go to ``symbol``: a move_base goal per walk, the elevator procedure per floor change."""

        def body(goal_id: str) -> ActionResult:
            try:
                target = self.world.get(symbol)
                legs = self.world.route(self._location, target.symbol)
            except InputError as exc:
                return ActionResult(False, error=str(exc))
            start = self._location
            start_floor = self.world.get(start).floor
            detail: dict[str, Any] = {"from": start, "to": target.symbol,
                                      "route": [leg.to_dict() for leg in legs],
                                      "floors": [start_floor], "goals": []}
            for index, leg in enumerate(legs):
                with self._lock:
                    cancelled = self._cancelled
                if cancelled:
                    detail["reached"] = self._location
                    return ActionResult(False, detail, error="navigate: cancelled")
                leg_id = f"{goal_id}/{index}"
                if leg.kind == "walk":
                    outcome = self._drive(self.world.get(leg.end), leg_id)
                else:
                    outcome = self._ride(leg, leg_id, key)
                detail["goals"].append({"leg": index, "kind": leg.kind, **outcome.detail,
                                        "status": outcome.status})
                if not outcome.ok:
                    detail["reached"] = self._location
                    return ActionResult(False, detail, error=outcome.error)
                self._location = leg.end
                detail["floors"] = route_floors(start_floor, legs[:index + 1])
            return ActionResult(True, detail)

        return self._act("navigate", {"symbol": symbol}, key, body)

    def _drive(self, place: Place, goal_id: str) -> Outcome:
        """One move_base goal to ``place``'s pose in its floor's frame."""
        import rospy
        from move_base_msgs.msg import MoveBaseGoal

        ep = self.site.navigation
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = self.site.frame_of(place)
        goal.target_pose.header.stamp = rospy.Time.now()
        _set_pose(goal.target_pose, Pose(goal.target_pose.header.frame_id, place.x, place.y,
                                          0.0, place.yaw))

        def feedback(msg: Any) -> None:
            p = msg.base_position.pose.position
            self._progress({"action": "navigate", "goal_id": goal_id, "to": place.symbol,
                            "frame": msg.base_position.header.frame_id, "x": p.x, "y": p.y,
                            "remaining_m": round(math.hypot(place.x - p.x, place.y - p.y), 3)})

        outcome = self._send_goal(ep, goal, goal_id, feedback)
        outcome.detail.update({"to": place.symbol, "frame": goal.target_pose.header.frame_id,
                               "x": place.x, "y": place.y, "yaw": place.yaw})
        return outcome

    def _ride(self, leg: Leg, goal_id: str, key: str | None) -> Outcome:
        """The site's elevator procedure for one floor change, step by step."""
        if not self.site.elevator:
            return Outcome(False, "NOT_WIRED", f"navigate: the route rides the elevator from "
                            f"{leg.floor} to {leg.to_floor}, but {self.site.source} wires no "
                            "elevator procedure")
        board = self.world.get(leg.start)
        args = {"from_floor": leg.floor, "to_floor": leg.to_floor, "start": leg.start,
                "end": leg.end}
        steps = []
        for index, ep in enumerate(self.site.elevator):
            step_id = f"{goal_id}/{ep.step or index}"
            context = self._context(args, key, step_id, board)
            outcome = self._run(ep, context, step_id)
            steps.append({"step": ep.step, "status": outcome.status, **outcome.detail})
            if not outcome.ok:
                return Outcome(False, outcome.status, f"navigate: elevator from {leg.floor} to "
                                f"{leg.to_floor}: {outcome.error}", {"steps": steps})
        return Outcome(True, "SUCCEEDED", None, {"steps": steps})

    # ------------------------------------------------------------------ camera, speech

    def capture(self, view: str | None = None) -> Image.Image:
        """The first camera image stamped after this call (after pointing at ``view``, if wired)."""
        if not self.connected:
            raise RobotError("capture: robot not connected (call connect())")
        import rospy

        if self.site.look is not None:
            self._counter += 1
            look_id = f"{rospy.get_name()}/look-{self._counter}-{time.time():.3f}"
            outcome = self._run(self.site.look, self._context({"view": view}, None, look_id),
                                look_id)
            if not outcome.ok:
                raise RobotError(f"capture: {outcome.error}")
        since = rospy.Time.now()
        since_wall = time.monotonic()
        deadline = since_wall + self.site.camera_timeout

        def fresh() -> bool:
            if self._frame is None:
                return False
            msg, received = self._frame
            stamp = msg.header.stamp
            if stamp.secs == 0 and stamp.nsecs == 0:
                return received >= since_wall
            return bool(stamp >= since)

        with self._frame_cond:
            while not fresh():
                left = deadline - time.monotonic()
                if left <= 0:
                    raise RobotError(
                        f"capture: no new image on {self.site.camera_topic} "
                        f"({self.site.camera_type}) within {self.site.camera_timeout:g} s; "
                        "is the camera running?"
                    )
                self._frame_cond.wait(left)
            assert self._frame is not None
            msg = self._frame[0]
        image = image_msg_to_pil(msg)
        self.log.record("capture", {"view": view}, None, self._location, ActionResult(True, {
            "topic": self.site.camera_topic, "type": self.site.camera_type,
            "stamp": msg.header.stamp.to_sec(), "size": list(image.size)}))
        return image

    def _publish_speech(self, text: str) -> Outcome:
        from std_msgs.msg import String

        if self._speech is None:
            return Outcome(False, "NOT_WIRED", f"say: {self.site.source} wires no speech topic")
        deadline = time.monotonic() + self.site.server_timeout
        while self._speech.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        listeners = self._speech.get_num_connections()
        if listeners == 0:
            return Outcome(False, "NO_SERVER", f"say: nobody listens on "
                            f"{self.site.speech_topic} (std_msgs/String) within "
                            f"{self.site.server_timeout:g} s; is the speech node running?")
        self._speech.publish(String(data=text))
        return Outcome(True, "SUCCEEDED", None, {"topic": self.site.speech_topic,
                                                  "listeners": listeners})



def _check_master(uri: str) -> None:
    """A one-line ``RobotError`` unless a ROS master answers at ``uri``."""
    import rosgraph

    hint = "" if os.environ.get("ROS_MASTER_URI") else " (ROS_MASTER_URI is unset)"
    parsed = urlparse(uri)
    try:
        with socket.create_connection((parsed.hostname or "localhost", parsed.port or 11311),
                                      timeout=2.0):
            pass
        online = rosgraph.Master("/errandbot_check", master_uri=uri).is_online()
    except OSError:
        online = False
    if not online:
        raise RobotError(f"ros1: no ROS master at {uri}{hint}; start one (roscore) or set "
                         "ROS_MASTER_URI")


if TYPE_CHECKING:

    def _satisfies_protocol(robot: Ros1Robot) -> Robot:
        """Lets mypy check that ``Ros1Robot`` implements the ``Robot`` protocol."""
        return robot
