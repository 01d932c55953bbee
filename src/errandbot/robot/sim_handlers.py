"""What the ROS 1 and ROS 2 simulators do with a request, apart from the client library that
brought it: pick the spot at a goal's pose, call and ride the elevator, look, run a skill on the
``SimRobot``, and report the state (``SimHandlers``, a mixin both ``SimWorldNode`` and
``SimWorld2`` inherit).

Design decision: the handlers work on plain values and return ``(ok, text, detail)``, so each
simulator keeps only the servers of its own library (actionlib callbacks, rclpy goal handles)
and calls these. Rejected alternative: one simulator class for both ROS generations, whose
server APIs differ in every method that matters.
"""

from __future__ import annotations

import json
import math
import threading
import time
from collections.abc import Callable
from typing import Any

from errandbot.errors import InputError
from errandbot.places import Place, PlaceMap, Pose
from errandbot.robot.base import ACTIONS
from errandbot.robot.roswire.site import SKILLS, SiteConfig
from errandbot.robot.sim import SimRobot

GOAL_TOLERANCE_M = 0.25
"""How far a navigation goal may be from a spot and still mean it."""

Handler = Callable[[Any, str], tuple[bool, str, dict[str, Any]]]
"""A request handler: ``(goal, goal_id) -> (ok, text, detail)``."""


def goal_args(goal: Any) -> dict[str, Any]:
    """The call's arguments from a Skill goal's ``args_json`` (empty when absent or invalid)."""
    try:
        data = json.loads(goal.args_json) if goal.args_json else {}
    except json.JSONDecodeError:
        return {}
    return data if isinstance(data, dict) else {}


class SimHandlers:
    """The simulated world's handlers over a ``SimRobot``; a simulator supplies ``_param`` (a
    live parameter of its node) and ``_publish_pose``, and the attributes below."""

    world: PlaceMap
    site: SiteConfig
    sim: SimRobot
    lock: threading.RLock
    start_symbol: str
    ride_seconds: float
    called: str | None
    view: str | None
    goals: list[dict[str, Any]]
    said: list[str]
    active: dict[str, Any]
    frames: int

    def _param(self, name: str, default: float) -> float:
        """The node's live parameter ``name`` (``default`` when unset)."""
        raise NotImplementedError

    def _publish_pose(self) -> None:
        """Publish where the robot is now on the site's pose topic."""
        raise NotImplementedError

    def _fresh_robot(self) -> SimRobot:
        robot = SimRobot(self.world, start=self.start_symbol)
        robot.connect()
        return robot

    def _spot_at(self, frame: str, x: float, y: float) -> Place | None:
        spots = [p for p in self.world.places()
                 if p.kind == "spot" and self.site.frame_of(p) == frame]
        if not spots:
            return None
        nearest = min(spots, key=lambda p: math.hypot(p.x - x, p.y - y))
        return nearest if math.hypot(nearest.x - x, nearest.y - y) <= GOAL_TOLERANCE_M else None

    def _on_call(self, goal: Any, goal_id: str) -> tuple[bool, str, dict[str, Any]]:
        with self.lock:
            here = self.world.get(self.sim.location())
            for elevator in self.world.elevators:
                if elevator.stops.get(here.floor) == here.symbol:
                    self.called = here.floor
                    return True, f"{elevator.name} is here at {here.floor}", {
                        "elevator": elevator.name, "floor": here.floor}
        return False, f"no elevator stops at {here.symbol}", {}

    def _on_ride(self, goal: Any, goal_id: str) -> tuple[bool, str, dict[str, Any]]:
        to_floor = goal.target
        with self.lock:
            here = self.world.get(self.sim.location())
            if self.called != here.floor:
                return False, f"the elevator was not called at {here.floor} (call it first)", {}
            stops = next((e.stops for e in self.world.elevators
                          if e.stops.get(here.floor) == here.symbol and to_floor in e.stops), None)
        if stops is None:
            return False, f"no elevator from {here.symbol} to {to_floor!r}", {}
        time.sleep(max(0.0, self._param("ride_seconds", self.ride_seconds)))
        with self.lock:
            result = self.sim.navigate(stops[to_floor], key=goal_id)
            self.called = None
            self.view = None
        self._publish_pose()
        if not result.ok:
            return False, result.error or "the ride failed", {}
        return True, f"rode from {here.floor} to {to_floor}", {
            "from": here.symbol, "to": stops[to_floor]}

    def _on_look(self, goal: Any, goal_id: str) -> tuple[bool, str, dict[str, Any]]:
        with self.lock:
            self.view = goal.target or None
            here = self.sim.location()
        return True, f"looking at {self.view or 'what is ahead'}", {"view": self.view, "at": here}

    def _skill_handler(self, skill: str) -> Handler:
        method, params = SKILLS[skill]

        def handle(goal: Any, goal_id: str) -> tuple[bool, str, dict[str, Any]]:
            args = goal_args(goal) if goal is not None else {}
            values = [args.get(p) for p in params]
            if params[0] not in args and goal is not None:
                values[0] = goal.target or None
            extra: dict[str, Any] = {}
            if method == "hand_over" and args.get("placement") is not None:
                try:
                    extra["pose"] = Pose.from_dict(args["placement"])
                except InputError as exc:
                    return False, str(exc), {}
            with self.lock:
                result = ACTIONS[method](self.sim)(*values, key=goal_id or None, **extra)
            return result.ok, result.error or "", result.detail

        return handle

    def state(self) -> dict[str, Any]:
        """What the servers received and the world's state, as JSON-ready data."""
        with self.lock:
            sim = self.sim.state()
            return {"world": self.world.name, "location": sim["location"],
                    "holding": sim["holding"], "goals": json.loads(json.dumps(self.goals)),
                    "said": list(self.said), "active": dict(self.active), "view": self.view,
                    "frames": self.frames, "log": sim["log"]}
