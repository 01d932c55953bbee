"""The site wiring of a ROS robot: which action servers, services and topics do what, read from
a site YAML file (``data/ros_eng2.yaml`` for ROS 1, ``data/ros2_eng2.yaml`` for ROS 2, documented
in ``docs/ros.md``) and checked field by field, so that a lab wires its own stack without code
and a mistake is one line naming it.

Design decision: one schema for both ROS generations, with a ``Dialect`` holding what differs
(how types are written, the navigation action, errandbot's skill action type, the camera
types), so a lab moving from ROS 1 to ROS 2 changes names and types, not the file's shape.
Rejected alternative: a site parser per backend, which would drift as the action log had.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from errandbot.errors import InputError
from errandbot.places import Place, PlaceMap
from errandbot.robot.roswire.goals import _PLACEHOLDER


@dataclass(frozen=True)
class Dialect:
    """What a site file of one ROS generation writes differently: types, defaults, checks."""

    name: str
    prefix: str
    navigation_action: str
    navigation_type: str
    skill_action: str
    camera_types: tuple[str, str]

    def type_error(self, kind: str, type_name: str) -> str | None:
        """Why ``type_name`` is no type of an ``action`` or ``service`` here (None if it is)."""
        if self.name == "ros1":
            if "/" not in type_name:
                return f"type {type_name!r} must be written as package/Name"
            if kind == "action" and not type_name.endswith("Action"):
                return f"action type {type_name!r} must end in 'Action'"
            return None
        middle = "action" if kind == "action" else "srv"
        if not re.fullmatch(rf"\w+/{middle}/\w+", type_name):
            return f"{kind} type {type_name!r} must be written as package/{middle}/Name"
        return None


ROS1 = Dialect("ros1", "ros_", "/move_base", "move_base_msgs/MoveBaseAction",
               "errandbot_msgs/SkillAction", ("sensor_msgs/Image", "sensor_msgs/CompressedImage"))
"""ROS 1: ``pkg/NameAction`` actions, ``pkg/Name`` services, move_base."""

ROS2 = Dialect("ros2", "ros2_", "/navigate_to_pose", "nav2_msgs/action/NavigateToPose",
               "errandbot_msgs/action/Skill",
               ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage"))
"""ROS 2: ``pkg/action/Name`` actions, ``pkg/srv/Name`` services, Nav2's NavigateToPose."""

DEFAULT_SITE = "ros_eng2"
"""The packaged ROS 1 site wiring of the default world (``data/ros_eng2.yaml``)."""

SKILLS: dict[str, tuple[str, tuple[str, ...]]] = {
    "open": ("open", ("target",)),
    "close": ("close", ("target",)),
    "pick": ("pick", ("item",)),
    "place": ("place", ("target", "item")),
    "pass": ("hand_over", ("person",)),
    "buy": ("buy", ("item",)),
    "find": ("find", ("thing",)),
    "find_person": ("find_person", ("person",)),
    "greet": ("greet", ("person",)),
    "answer": ("answer", ("question",)),
    "observe": ("observe", ("thing",)),
    "count": ("count", ("thing",)),
    "follow": ("follow", ("person", "place")),
    "guide": ("guide", ("person", "place")),
    "bring": ("bring", ("thing", "place")),
}
"""Skill name in the site YAML -> (robot method, its arguments' names in the method's order)."""

_MOVING_SKILLS = frozenset({"follow", "guide", "bring"})
"""Skills whose ``place`` argument is where the robot is when they succeed."""

# ---------------------------------------------------------------------------- site wiring


@dataclass(frozen=True)
class Endpoint:
    """One action server or service of the site: what to send and how to read the answer."""

    label: str
    kind: str
    name: str
    type: str
    goal: dict[str, Any] = field(default_factory=dict)
    result: dict[str, str] = field(default_factory=dict)
    timeout: float = 60.0
    step: str = ""
    server_timeout: float | None = None

    def describe(self) -> str:
        """``action /move_base (move_base_msgs/MoveBaseAction)``, for messages."""
        return f"{self.kind} {self.name} ({self.type})"


@dataclass(frozen=True)
class SiteConfig:
    """How one site's robot is wired: topics, action names and the elevator procedure."""

    source: str
    world: str | None
    node: str
    server_timeout: float
    navigation: Endpoint
    frames: dict[str, str]
    pose_topic: str | None
    pose_timeout: float
    elevator: tuple[Endpoint, ...]
    camera_topic: str
    camera_type: str
    camera_timeout: float
    look: Endpoint | None
    speech_topic: str | None
    buy_line: str | None
    skills: dict[str, Endpoint]
    speech: Endpoint | None = None
    """Speech through an action or service (a TTS server) instead of ``speech_topic``."""

    def frame_of(self, place: Place) -> str:
        """The frame id goals for ``place`` use: the site's frame for its floor, else its own."""
        return self.frames.get(place.floor, place.frame)


_COMMON_KEYS = {"here", "floor", "frame", "x", "y", "z", "yaw", "qx", "qy", "qz", "qw", "pose",
                "key", "goal_id", "args_json", "arg"}
_ELEVATOR_KEYS = {"from_floor", "to_floor", "start", "end"}
_TOP_KEYS = {"version", "world", "node", "server_timeout", "navigation", "pose", "elevator",
             "camera", "speech", "skills"}
_STEP_KEYS = {"name", "action", "service", "type", "goal", "result", "timeout", "server_timeout"}


class _SiteParser:
    """Checks a site mapping field by field; every problem is one ``InputError`` line."""

    def __init__(self, source: str, dialect: Dialect = ROS1) -> None:
        self.source = source
        self.dialect = dialect

    def fail(self, reason: str) -> InputError:
        return InputError(f"{self.source}: {reason}")

    def mapping(self, data: Any, what: str, keys: set[str]) -> dict[str, Any]:
        if not isinstance(data, dict):
            raise self.fail(f"{what} must be a mapping")
        unknown = sorted(set(map(str, data)) - keys)
        if unknown:
            raise self.fail(f"unknown key {unknown[0]!r} in {what} "
                            f"(allowed: {', '.join(sorted(keys))})")
        return data

    def text(self, data: dict[str, Any], key: str, what: str, default: str | None = None) -> str:
        value = data.get(key, default)
        if not isinstance(value, str) or not value.strip():
            raise self.fail(f"{what}: {key!r} must be a non-empty string")
        return value.strip()

    def seconds(self, data: dict[str, Any], key: str, what: str, default: float) -> float:
        value = data.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int | float) or value <= 0:
            raise self.fail(f"{what}: {key!r} must be a positive number of seconds")
        return float(value)

    def endpoint(self, data: Any, label: str, allowed: set[str], timeout: float,
                 step: str = "") -> Endpoint:
        data = self.mapping(data, label, _STEP_KEYS)
        kinds = [k for k in ("action", "service") if k in data]
        if len(kinds) != 1:
            raise self.fail(f"{label}: give exactly one of 'action' or 'service'")
        kind = kinds[0]
        name = self.text(data, kind, label)
        type_name = self.text(data, "type", label,
                              self.dialect.skill_action if kind == "action" else None)
        wrong = self.dialect.type_error(kind, type_name)
        if wrong:
            raise self.fail(f"{label}: {wrong}")
        goal = data.get("goal", {})
        if not isinstance(goal, dict):
            raise self.fail(f"{label}: 'goal' must map field names to values")
        for path, value in goal.items():
            if not isinstance(path, str) or not re.fullmatch(r"\w+(\.\w+)*", path):
                raise self.fail(f"{label}: goal field {path!r} is not a field path like a.b.c")
            if isinstance(value, str):
                for used in _PLACEHOLDER.findall(value):
                    if used not in allowed:
                        raise self.fail(
                            f"{label}: goal field {path}: unknown placeholder {{{used}}} "
                            f"(known: {', '.join(sorted(allowed))})"
                        )
            elif not isinstance(value, int | float | bool):
                raise self.fail(f"{label}: goal field {path} must be a string, number or bool")
        result = data.get("result", {})
        if not isinstance(result, dict) or not set(result) <= {"ok", "error", "detail"} or not all(
            isinstance(v, str) for v in result.values()
        ):
            raise self.fail(f"{label}: 'result' maps ok/error/detail to field names")
        server_timeout = None
        if "server_timeout" in data:
            server_timeout = self.seconds(data, "server_timeout", label, 5.0)
        return Endpoint(label=label, kind=kind, name=name, type=type_name, goal=dict(goal),
                        result=dict(result), timeout=self.seconds(data, "timeout", label, timeout),
                        step=step, server_timeout=server_timeout)

    def site(self, data: Any) -> SiteConfig:
        top = self.mapping(data, "the site file", _TOP_KEYS)
        version = top.get("version", 1)
        if version != 1:
            raise self.fail(f"version {version!r} is not supported (1)")
        world = top.get("world")
        if world is not None and not isinstance(world, str):
            raise self.fail("'world' must be a world name")
        server_timeout = self.seconds(top, "server_timeout", "the site file", 5.0)

        nav = self.mapping(top.get("navigation", {}), "navigation",
                           {"action", "type", "timeout", "frames", "server_timeout"})
        frames = nav.get("frames", {}) or {}
        if not isinstance(frames, dict) or not all(
            isinstance(k, str) and isinstance(v, str) and v for k, v in frames.items()
        ):
            raise self.fail("navigation: 'frames' maps floor names to frame ids")
        navigation = Endpoint(
            label="navigate", kind="action",
            name=self.text(nav, "action", "navigation", self.dialect.navigation_action),
            type=self.text(nav, "type", "navigation", self.dialect.navigation_type),
            timeout=self.seconds(nav, "timeout", "navigation", 300.0),
            server_timeout=(self.seconds(nav, "server_timeout", "navigation", 5.0)
                            if "server_timeout" in nav else None),
        )
        if navigation.type != self.dialect.navigation_type:
            raise self.fail(f"navigation: type must be {self.dialect.navigation_type}")

        pose_topic: str | None = None
        pose_timeout = 2.0
        if top.get("pose") is not None:
            pose = self.mapping(top["pose"], "pose", {"topic", "timeout"})
            pose_topic = self.text(pose, "topic", "pose")
            pose_timeout = self.seconds(pose, "timeout", "pose", 2.0)

        steps = top.get("elevator", []) or []
        if not isinstance(steps, list):
            raise self.fail("'elevator' must be a list of steps (actions or services)")
        elevator = []
        for index, raw in enumerate(steps):
            name = raw.get("name", f"step {index + 1}") if isinstance(raw, dict) else ""
            elevator.append(self.endpoint(raw, f"elevator step {name!r}",
                                          _COMMON_KEYS | _ELEVATOR_KEYS, 120.0, str(name)))

        cam = self.mapping(top.get("camera"), "camera", {"topic", "type", "timeout", "look"})
        raw_type, compressed_type = self.dialect.camera_types
        camera_type = self.text(cam, "type", "camera", raw_type)
        if camera_type not in self.dialect.camera_types:
            raise self.fail(f"camera: type must be {raw_type} or {compressed_type}")
        look = None
        if cam.get("look") is not None:
            look = self.endpoint(cam["look"], "camera look", _COMMON_KEYS | {"view"}, 10.0)

        speech_topic: str | None = None
        speech_endpoint: Endpoint | None = None
        buy_line: str | None = None
        if top.get("speech") is not None:
            speech = self.mapping(top["speech"], "speech", {"topic", "buy"} | _STEP_KEYS)
            speech = {k: v for k, v in speech.items() if v is not None}
            wired = [k for k in ("topic", "action", "service") if k in speech]
            if len(wired) != 1:
                raise self.fail("speech: give exactly one of 'topic', 'action' or 'service'")
            if "topic" in speech:
                if set(speech) - {"topic", "buy"}:
                    raise self.fail("speech: a topic takes no type, goal or result (a String)")
                speech_topic = self.text(speech, "topic", "speech")
            else:
                step = {k: v for k, v in speech.items() if k != "buy"}
                speech_endpoint = self.endpoint(step, "say", _COMMON_KEYS | {"text", "person"},
                                                30.0)
            if speech.get("buy") is not None:
                buy_line = self.text(speech, "buy", "speech")
                for used in _PLACEHOLDER.findall(buy_line):
                    if used != "item":
                        raise self.fail(f"speech: buy: unknown placeholder {{{used}}} (item)")

        raw_skills = top.get("skills", {}) or {}
        if not isinstance(raw_skills, dict):
            raise self.fail("'skills' must map skill names to actions or services")
        skills = {}
        for skill, raw in raw_skills.items():
            if skill not in SKILLS:
                raise self.fail(f"skills: unknown skill {skill!r} (known: {', '.join(SKILLS)})")
            skills[skill] = self.endpoint(raw, skill, _COMMON_KEYS | set(SKILLS[skill][1]), 60.0)

        return SiteConfig(
            source=self.source, world=world,
            node=self.text(top, "node", "the site file", "errandbot"),
            server_timeout=server_timeout, navigation=navigation, frames=dict(frames),
            pose_topic=pose_topic, pose_timeout=pose_timeout, elevator=tuple(elevator),
            camera_topic=self.text(cam, "topic", "camera"), camera_type=camera_type,
            camera_timeout=self.seconds(cam, "timeout", "camera", 10.0), look=look,
            speech_topic=speech_topic, buy_line=buy_line, skills=skills,
            speech=speech_endpoint,
        )


def load_site(site: str | Path | Mapping[str, Any] | SiteConfig | None = None,
              dialect: Dialect = ROS1) -> SiteConfig:
    """The site wiring: a packaged name ("ros_eng2"), a YAML file path, or a mapping."""
    if isinstance(site, SiteConfig):
        return site
    if site is None:
        site = f"{dialect.prefix}eng2"
    if isinstance(site, Mapping):
        return _SiteParser("<site>", dialect).site(copy.deepcopy(dict(site)))
    name = str(site)
    resource = resources.files("errandbot").joinpath("data", f"{name}.yaml")
    if "/" not in name and not name.endswith((".yaml", ".yml")) and resource.is_file():
        source, text = f"{name}.yaml", resource.read_text(encoding="utf-8")
    else:
        path = Path(name)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise InputError(f"{name}: cannot read the ROS site file ({exc.strerror}); "
                             f"give a path or a packaged name like {dialect.prefix + 'eng2'!r}"
                             ) from None
        source = str(path)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InputError(f"{source}: invalid YAML: {exc}") from None
    return _SiteParser(source, dialect).site(data)


def site_for(world: PlaceMap, dialect: Dialect = ROS1) -> str:
    """The packaged wiring for ``world`` (``ros_<world>``, ``ros2_<world>``); ``InputError`` if
    none ships."""
    name = f"{dialect.prefix}{world.name}"
    if resources.files("errandbot").joinpath("data", f"{name}.yaml").is_file():
        return name
    raise InputError(f"no {dialect.name} wiring ships for world {world.name!r}; write one "
                     "(see docs/ros.md) and give its path")


def read_site_data(site: str | Path | None = None, dialect: Dialect = ROS1) -> dict[str, Any]:
    """The raw mapping of a site file (to derive a variant in code, e.g. in a test)."""
    name = str(site or f"{dialect.prefix}eng2")
    resource = resources.files("errandbot").joinpath("data", f"{name}.yaml")
    if "/" not in name and resource.is_file():
        data = yaml.safe_load(resource.read_text(encoding="utf-8"))
    else:
        data = yaml.safe_load(Path(name).read_text(encoding="utf-8"))
    if not isinstance(data, dict):
        raise InputError(f"{name}: the site file must be a mapping")
    return data
