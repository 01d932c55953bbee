"""``Ros2Robot``: the ``Robot`` protocol over a ROS 2 graph: a Nav2 ``NavigateToPose`` goal per
walking leg, the site's elevator procedure per floor change, the camera topic, speech, and an
action or service per skill, each goal's UUID derived from the runtime's idempotency key, all
logged in the shared ``ActionLog``.

Decision: every skill is an action or service the site file names, filled from the same goal
templates as the ROS 1 backend (``robot.roswire``), and a goal's UUID is the idempotency key's
UUID5, so a resumed run re-sends a goal under the id it had and a server can refuse a repeat.
Rejected alternative: a fixed set of message types per skill, which every robot other than the
simulated one would have to wrap in adapter nodes before errandbot could drive it."""

from __future__ import annotations

import copy
import math
import os
import threading
import time
import uuid
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from PIL import Image

from errandbot.errors import InputError, RobotError
from errandbot.places import Leg, Place, PlaceMap, Pose
from errandbot.robot.base import ActionResult
from errandbot.robot.common import ActionLog, route_floors
from errandbot.robot.ros2.graph import (
    GraphNode,
    goal_uuid,
    import_ros2,
    message_class,
    shared_node,
    status_name,
    uuid_msg,
    wait_future,
)
from errandbot.robot.roswire.calls import (
    Outcome,
    SiteSkills,
    call_context,
    read_result,
)
from errandbot.robot.roswire.convert import image_msg_to_pil, msg_to_dict
from errandbot.robot.roswire.goals import _set_pose, fill_message
from errandbot.robot.roswire.site import (
    ROS2,
    Endpoint,
    SiteConfig,
    load_site,
    site_for,
)

if TYPE_CHECKING:
    from errandbot.robot.base import Robot

SiteArg = str | Path | Mapping[str, Any] | SiteConfig | None


def _action_client(node: Any, cls: Any, name: str, group: Any) -> Any:
    """An rclpy ``ActionClient`` whose requests (goal, cancel, result) are registered before the
    executor may answer them. rclpy stores a request's future, then attaches its callbacks and
    hands it to the executor: an answer taken on the executor's thread in between completes the
    future early, and rclpy's own clean-up then raises in the sending thread, the goal's future
    lost (seen under load). Each request is sent under a lock that the answer's handling waits
    on. (Alternative rejected: sending from the executor's thread, a round trip per goal.)"""
    from rclpy.action import ActionClient

    class Client(ActionClient):
        def __init__(self) -> None:
            super().__init__(node, cls, name, callback_group=group)
            self._sending = threading.Lock()

        def send_goal_async(self, *args: Any, **kwargs: Any) -> Any:
            with self._sending:
                return super().send_goal_async(*args, **kwargs)

        def _cancel_goal_async(self, goal_handle: Any) -> Any:
            with self._sending:
                return super()._cancel_goal_async(goal_handle)

        def _get_result_async(self, goal_handle: Any) -> Any:
            with self._sending:
                return super()._get_result_async(goal_handle)

        async def execute(self, taken_data: Any) -> Any:
            if any(key in taken_data for key in ("goal", "cancel", "result")):
                with self._sending:  # a request still being registered: after it
                    pass
            return await super().execute(taken_data)

    return Client()


class Ros2Robot(SiteSkills):
    """A ``Robot`` that drives a ROS 2 robot: Nav2, a camera topic, actions for the skills.

    ``site`` is the wiring (a packaged name, a YAML path or a mapping; default: the one that
    ships for the world, ``ros2_eng2`` for eng2); ``start`` is where the robot is when no pose
    arrives on the site's pose topic; ``on_progress`` receives navigation and skill feedback as
    dicts. Nothing is imported or opened before ``connect()``.
    """

    def __init__(self, world: PlaceMap, site: SiteArg = None, *, start: str | None = None,
                 on_progress: Callable[[dict[str, Any]], None] | None = None) -> None:
        self.world = world
        self.site = load_site(site if site is not None else site_for(world, ROS2), ROS2)
        if self.site.world is not None and self.site.world != world.name:
            raise InputError(f"{self.site.source}: wiring for world {self.site.world!r}, "
                             f"not {world.name!r}")
        self._location = world.get(start or world.start).symbol
        self.on_progress = on_progress
        self.log = ActionLog()
        self.connected = False
        self.location_source = "start"
        self._graph: GraphNode | None = None
        self._lock = threading.Lock()
        self._active: dict[str, Any] = {}
        self._sending: set[str] = set()  # goals sent whose acceptance has not come back yet
        self._cancelled = False
        self._cancelled_ids: set[str] = set()
        self._unanswered: dict[str, threading.Event] = {}  # given up on; set once dealt with
        self._clients: dict[str, Any] = {}
        self._services: dict[str, Any] = {}
        self._frame: tuple[Any, float] | None = None
        self._frame_cond = threading.Condition()
        self._pose_msg: Any = None
        self._pose_event = threading.Event()
        self._speech: Any = None
        self._entities: list[Any] = []

    # ------------------------------------------------------------------ connection

    def connect(self) -> None:
        """Join this process's ROS 2 node (started on first use), open this robot's topics and
        clients on it, and wait for the navigation server (``RobotError`` naming it if it is
        not there: every errand drives).

        The other servers are not waited for here: a missing one fails the step that needs it.
        """
        if self.connected:
            return
        import_ros2("sensor_msgs.msg", "nav2_msgs.action", "unique_identifier_msgs.msg")
        for ep in self._endpoints():
            message_class(ep.type)
        graph = shared_node(f"{self.site.node}_{uuid.uuid4().hex[:8]}")
        self._graph = graph
        self._open(graph.node)
        nav = self.site.navigation
        wait = nav.server_timeout or self.site.server_timeout
        if not self._clients[nav.name].wait_for_server(timeout_sec=wait):
            self.disconnect()
            domain = os.environ.get("ROS_DOMAIN_ID", "0")
            raise RobotError(f"ros2: no action server {nav.name} ({nav.type}) within {wait:g} s "
                             f"on ROS_DOMAIN_ID {domain}; is Nav2 (or errandbot sim-ros2) "
                             "running?")
        self._handshake(nav, wait)
        self.connected = True
        if self.site.pose_topic and self._pose_event.wait(self.site.pose_timeout):
            self._locate_from_pose()

    def _handshake(self, ep: Endpoint, wait: float) -> bool:
        """Wait until ``ep``'s server answers this client: a cancel of a goal id nobody sent
        (harmless: it cancels nothing). ``wait_for_server`` says only that this client has
        seen the server; a server that has not yet seen this client drops its answers, and a
        goal sent at once then goes unanswered (seen on a loaded machine for a client opened
        seconds before). A server that does not answer in ``wait`` seconds is left to fail the
        first goal with its own reason. (Alternative rejected: resending an unanswered goal,
        which a server that did receive it may run twice.)"""
        from rclpy.action.client import ClientGoalHandle

        client = self._clients[ep.name]
        nobody = message_class(ep.type).Impl.SendGoalService.Response(accepted=False)
        deadline = time.monotonic() + wait
        while True:
            probe = ClientGoalHandle(client, uuid_msg(uuid.uuid4()), nobody)
            left = deadline - time.monotonic()
            if wait_future(probe.cancel_goal_async(), max(0.1, min(1.0, left))):
                return True
            if time.monotonic() >= deadline:
                return False

    def _endpoints(self) -> list[Endpoint]:
        endpoints = [self.site.navigation, *self.site.elevator, *self.site.skills.values()]
        if self.site.look is not None:
            endpoints.append(self.site.look)
        if self.site.speech is not None:
            endpoints.append(self.site.speech)
        return endpoints

    def _open(self, node: Any) -> None:
        from rclpy.callback_groups import ReentrantCallbackGroup
        from rclpy.qos import (
            DurabilityPolicy,
            QoSProfile,
            ReliabilityPolicy,
            qos_profile_sensor_data,
        )

        group = ReentrantCallbackGroup()
        for ep in self._endpoints():
            cls = message_class(ep.type)
            if ep.kind == "action" and ep.name not in self._clients:
                self._clients[ep.name] = _action_client(node, cls, ep.name, group)
            elif ep.kind == "service" and ep.name not in self._services:
                self._services[ep.name] = node.create_client(cls, ep.name, callback_group=group)
        self._entities.append(node.create_subscription(
            message_class(self.site.camera_type), self.site.camera_topic, self._on_frame,
            qos_profile_sensor_data, callback_group=group))
        if self.site.pose_topic:
            from geometry_msgs.msg import PoseWithCovarianceStamped

            latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                                 reliability=ReliabilityPolicy.RELIABLE)
            self._entities.append(node.create_subscription(
                PoseWithCovarianceStamped, self.site.pose_topic, self._on_pose, latched,
                callback_group=group))
        if self.site.speech_topic:
            from std_msgs.msg import String

            self._speech = node.create_publisher(String, self.site.speech_topic, 10)
            self._entities.append(self._speech)

    def disconnect(self) -> None:
        """Cancel what is running and close this robot's topics and clients (the process's
        node stays, for the next robot).

        Goals given up on unanswered get up to the site's ``server_timeout`` to be answered
        first, so that one accepted late is still cancelled by this robot's client.
        """
        self.cancel()
        self._await_unanswered(self.site.server_timeout)
        node = self._graph.node if self._graph is not None else None
        if node is not None:
            for client in self._clients.values():
                client.destroy()
            for service in self._services.values():
                node.destroy_client(service)
            for entity in self._entities:
                if hasattr(entity, "publish"):
                    node.destroy_publisher(entity)
                else:
                    node.destroy_subscription(entity)
        self._graph = None
        self._entities.clear()
        self._clients.clear()
        self._services.clear()
        self._speech = None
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
        return copy.deepcopy({"backend": "ros2", "world": self.world.name,
                              "location": self._location, "log": self.log})

    @classmethod
    def from_state(cls, world: PlaceMap, state: dict[str, Any], site: SiteArg = None,
                   on_progress: Callable[[dict[str, Any]], None] | None = None) -> Ros2Robot:
        """A robot that remembers the saved log (``state()``); call ``connect()`` before acting."""
        if state.get("backend") != "ros2" or state.get("world") != world.name:
            raise InputError(f"saved robot state is not a ros2 state for world {world.name!r}")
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
            in_flight = set(self._active) | self._sending  # (one still being accepted is
            self._cancelled_ids.update(in_flight)          # cancelled as soon as it is)
            handles = list(self._active.values())
        for handle in handles:
            handle.cancel_goal_async()
        return len(in_flight)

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
        if key is None:
            goal_id = f"{action}-{uuid.uuid4().hex}"
        else:
            goal_id = key if attempts == 0 else f"{key}#{attempts + 1}"
        at = self._location
        with self._lock:
            self._cancelled = False
        result = body(goal_id)
        self.log.record(action, args, key, at, result, goal_id=goal_id,
                        goal_uuid=str(goal_uuid(goal_id)))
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
        """Send ``goal`` under the UUID of ``goal_id``; wait for the end, a timeout or a cancel."""
        client = self._clients[ep.name]
        what = f"{ep.label}: {ep.describe()}"
        wait = ep.server_timeout or self.site.server_timeout
        if not client.wait_for_server(timeout_sec=wait):
            return Outcome(False, "NO_SERVER", f"{ep.label}: no action server {ep.name} "
                           f"({ep.type}) within {wait:g} s; is its node running?")
        feedback = [0]

        def on_fb(msg: Any) -> None:
            feedback[0] += 1
            if on_feedback is not None:
                on_feedback(msg.feedback)

        uid = goal_uuid(goal_id)
        detail: dict[str, Any] = {"goal_id": goal_id, "goal_uuid": str(uid), "server": ep.name}
        with self._lock:
            self._sending.add(goal_id)  # feedback may come before this thread sees the handle
        try:
            sent = client.send_goal_async(goal, feedback_callback=on_fb,
                                          goal_uuid=uuid_msg(uid))
            if not wait_future(sent, wait) or sent.result() is None:
                self._abandon(client, ep, sent, goal_id, uid)
                return Outcome(False, "NO_ANSWER", f"{what} did not answer the goal within "
                               f"{wait:g} s (it is cancelled if accepted late)", detail)
            handle = sent.result()
            if not handle.accepted:
                return Outcome(False, "REJECTED", f"{ep.label}: {ep.name} rejected the goal",
                               detail)
            with self._lock:
                cancelled = self._cancelled
                self._active[goal_id] = handle
        finally:
            with self._lock:
                self._sending.discard(goal_id)
        try:
            if cancelled:
                with self._lock:
                    self._cancelled_ids.add(goal_id)
                handle.cancel_goal_async()
            done = handle.get_result_async()
            if not wait_future(done, ep.timeout):
                handle.cancel_goal_async()
                wait_future(done, min(2.0, ep.timeout))
                status = status_name(getattr(done.result(), "status", handle.status))
                return Outcome(False, status, f"{what} gave no result within {ep.timeout:g} s "
                               f"(goal status {status}); the goal was cancelled",
                               {**detail, "feedback": feedback[0]})
        finally:
            with self._lock:
                self._active.pop(goal_id, None)
        answer = done.result()
        status = status_name(answer.status)
        detail.update({"status": status, "feedback": feedback[0]})
        ok, error, extra = read_result(ep, answer.result)
        detail.update(extra)
        if status == "CANCELED" and goal_id in self._cancelled_ids:
            return Outcome(False, status, f"{ep.label}: cancelled ({ep.name} goal {status})",
                           detail)
        if status != "SUCCEEDED" or not ok:
            reason = error or getattr(answer.result, "error_msg", "") or "no reason given"
            code = getattr(answer.result, "error_code", 0)
            if code:
                detail["error_code"] = int(code)
            return Outcome(False, status, f"{ep.label}: {ep.name} {status.lower()}: {reason}",
                           detail)
        return Outcome(True, status, None, detail)

    def _abandon(self, client: Any, ep: Endpoint, sent: Any, goal_id: str,
                 uid: uuid.UUID) -> None:
        """Make sure a goal given up on unanswered never runs: cancel its UUID now and cancel it
        again when a late acceptance arrives, since the server may still accept it after the
        step has been reported failed, and the robot would move for a failed run.

        The cancel sent now stops the goal on a server that handles requests in order (and
        outlives this process); one that answers the cancel before accepting the goal knows no
        such goal yet, and the cancel on acceptance stops it.
        """
        from rclpy.action.client import ClientGoalHandle

        assert self._graph is not None
        logger = self._graph.node.get_logger()
        with self._lock:
            self._unanswered[goal_id] = threading.Event()
        unanswered = message_class(ep.type).Impl.SendGoalService.Response(accepted=False)
        ClientGoalHandle(client, uuid_msg(uid), unanswered).cancel_goal_async()

        def on_answer(future: Any) -> None:
            handle = future.result()
            if handle is None or not handle.accepted:
                self._settle(goal_id)
                return
            logger.warning(f"{ep.label}: {ep.name} accepted goal {goal_id} after it was given "
                           "up on; cancelling it")
            self._progress({"action": ep.label, "goal_id": goal_id,
                            "late_acceptance": "cancelled"})
            handle.cancel_goal_async().add_done_callback(lambda _f: self._settle(goal_id))

        # rclpy runs a callback added to a future already done at once (or on its executor),
        # so an answer that came in after the timeout check is dealt with too.
        sent.add_done_callback(on_answer)

    def _settle(self, goal_id: str) -> None:
        """Mark a goal given up on as dealt with: rejected, or accepted late and cancelled."""
        with self._lock:
            event = self._unanswered.pop(goal_id, None)
        if event is not None:
            event.set()

    def _await_unanswered(self, timeout: float) -> None:
        """Wait up to ``timeout`` seconds in all for the goals given up on to be dealt with."""
        deadline = time.monotonic() + timeout
        with self._lock:
            events = list(self._unanswered.values())
        for event in events:
            event.wait(max(0.0, deadline - time.monotonic()))

    def _call_service(self, ep: Endpoint, context: Mapping[str, Any]) -> Outcome:
        """Call a service with its request filled from the template; time out like a goal."""
        client = self._services[ep.name]
        wait = ep.server_timeout or self.site.server_timeout
        if not client.wait_for_service(timeout_sec=wait):
            return Outcome(False, "NO_SERVER", f"{ep.label}: no service {ep.name} ({ep.type}) "
                           f"within {wait:g} s; is its node running?")
        request = message_class(ep.type).Request()
        fill_message(request, ep.goal, context, ep.label)
        future = client.call_async(request)
        if not wait_future(future, ep.timeout):
            client.remove_pending_request(future)
            return Outcome(False, "TIMEOUT", f"{ep.label}: service {ep.name} gave no answer "
                           f"within {ep.timeout:g} s")
        if future.exception() is not None:
            return Outcome(False, "FAILED", f"{ep.label}: service {ep.name} failed: "
                           f"{future.exception()}")
        ok, error, extra = read_result(ep, future.result())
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
            goal = message_class(ep.type).Goal()
            if hasattr(goal, "pose") and hasattr(goal.pose, "pose"):
                goal.pose.pose.orientation.w = 1.0
            fill_message(goal, ep.goal, context, ep.label)

            def feedback(msg: Any) -> None:
                self._progress({"action": ep.label, "goal_id": goal_id,
                                "feedback": msg_to_dict(msg)})

            return self._send_goal(ep, goal, goal_id, feedback)
        except (ValueError, TypeError, AssertionError) as exc:
            return Outcome(False, "BAD_GOAL", f"{ep.label}: cannot fill the goal ({exc})")
        except RobotError as exc:
            return Outcome(False, "BAD_GOAL", str(exc))

    # ------------------------------------------------------------------ navigation

    def navigate(self, symbol: str, key: str | None = None) -> ActionResult:
        """Go to ``symbol``: a NavigateToPose goal per walk, the elevator procedure per floor
        change."""

        def body(goal_id: str) -> ActionResult:
            try:
                target = self.world.get(symbol)
                legs = self.world.route(self._location, target.symbol)
            except InputError as exc:
                return ActionResult(False, error=str(exc))
            start_floor = self.world.get(self._location).floor
            detail: dict[str, Any] = {"from": self._location, "to": target.symbol,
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
        """One NavigateToPose goal to ``place``'s pose in its floor's frame."""
        from nav2_msgs.action import NavigateToPose

        assert self._graph is not None
        goal = NavigateToPose.Goal()
        frame = self.site.frame_of(place)
        goal.pose.header.frame_id = frame
        goal.pose.header.stamp = self._graph.node.get_clock().now().to_msg()
        _set_pose(goal.pose, Pose(frame, place.x, place.y, 0.0, place.yaw))

        def feedback(msg: Any) -> None:
            p = msg.current_pose.pose.position
            eta = msg.estimated_time_remaining
            self._progress({"action": "navigate", "goal_id": goal_id, "to": place.symbol,
                            "frame": msg.current_pose.header.frame_id, "x": p.x, "y": p.y,
                            "remaining_m": round(float(msg.distance_remaining), 3),
                            "recoveries": int(msg.number_of_recoveries),
                            "eta_s": round(eta.sec + eta.nanosec / 1e9, 1)})

        outcome = self._send_goal(self.site.navigation, goal, goal_id, feedback)
        outcome.detail.update({"to": place.symbol, "frame": frame, "x": place.x, "y": place.y,
                               "yaw": place.yaw})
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
            outcome = self._run(ep, self._context(args, key, step_id, board), step_id)
            steps.append({"step": ep.step, "status": outcome.status, **outcome.detail})
            if not outcome.ok:
                return Outcome(False, outcome.status, f"navigate: elevator from {leg.floor} to "
                               f"{leg.to_floor}: {outcome.error}", {"steps": steps})
        return Outcome(True, "SUCCEEDED", None, {"steps": steps})

    # ------------------------------------------------------------------ camera, speech

    def capture(self, view: str | None = None) -> Image.Image:
        """The first camera image stamped after this call (after pointing at ``view``, if wired)."""
        if not self.connected or self._graph is None:
            raise RobotError("capture: robot not connected (call connect())")
        from rclpy.time import Time

        if self.site.look is not None:
            look_id = f"look-{uuid.uuid4().hex}"
            outcome = self._run(self.site.look, self._context({"view": view}, None, look_id),
                                look_id)
            if not outcome.ok:
                raise RobotError(f"capture: {outcome.error}")
        since = self._graph.node.get_clock().now().nanoseconds
        since_wall = time.monotonic()
        deadline = since_wall + self.site.camera_timeout

        def fresh() -> bool:
            if self._frame is None:
                return False
            msg, received = self._frame
            stamp = Time.from_msg(msg.header.stamp).nanoseconds
            return received >= since_wall if stamp == 0 else stamp >= since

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
        stamp = msg.header.stamp
        self.log.record("capture", {"view": view}, None, self._location, ActionResult(True, {
            "topic": self.site.camera_topic, "type": self.site.camera_type,
            "stamp": stamp.sec + stamp.nanosec / 1e9, "size": list(image.size)}))
        return image

    def _publish_speech(self, text: str) -> Outcome:
        from std_msgs.msg import String

        if self._speech is None:
            return Outcome(False, "NOT_WIRED", f"say: {self.site.source} wires no speech topic")
        deadline = time.monotonic() + self.site.server_timeout
        while self._speech.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        listeners = self._speech.get_subscription_count()
        if listeners == 0:
            return Outcome(False, "NO_SERVER", f"say: nobody listens on "
                           f"{self.site.speech_topic} (std_msgs/msg/String) within "
                           f"{self.site.server_timeout:g} s; is the speech node running?")
        self._speech.publish(String(data=text))
        return Outcome(True, "SUCCEEDED", None, {"topic": self.site.speech_topic,
                                                 "listeners": listeners})



if TYPE_CHECKING:

    def _satisfies_protocol(robot: Ros2Robot) -> Robot:
        """Lets mypy check that ``Ros2Robot`` implements the ``Robot`` protocol."""
        return robot
