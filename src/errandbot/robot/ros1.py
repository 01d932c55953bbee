"""The ROS 1 robot backend: the same errand drives a real robot through ``move_base`` and actions.

``Ros1Robot`` implements the ``Robot`` protocol over a ROS master. Navigation sends one
``move_base_msgs/MoveBaseAction`` goal per walking leg of the route, in the floor's map frame with
the place's pose (yaw degrees -> quaternion), and runs the site's elevator procedure (a list of
actions and services) for each floor change. The camera is the latest ``sensor_msgs/Image`` or
``CompressedImage`` stamped after the request; speech is a ``std_msgs/String`` topic; every other
skill (pick, place, pass, open, close, buy, find) maps, in the site YAML (``data/ros_eng2.yaml``,
documented in ``docs/ros.md``), to an action server or a service whose goal fields are filled
from the call's arguments, so a lab wires its own manipulation stack without code.

Design decision: skills without a lab-specific type use one action type of our own,
``errandbot_msgs/SkillAction`` (goal: skill, target, place, pose, args_json; result: success,
message, detail_json), whose Python classes are generated at run time by ``genpy`` from the
definition below, on both sides, so no catkin workspace is needed and both sides agree on the
md5 sum. Being an actionlib action, each call gets a goal id (the runtime's idempotency key),
a status, cancellation and a check that the server is there. Rejected alternatives: JSON on
``std_msgs/String`` topics, which have no goal ids, no status, no cancel and cannot tell a
missing server from a slow one; and reusing an unrelated packaged action type (say
``tf2_msgs/LookupTransformAction``) for its string fields, which would mislead anyone reading
the wiring. Any other type a lab has (``pkg/NameAction``, ``pkg/Name`` services) is imported by
name.

The backend keeps its own action log with the simulator's semantics: an action called again
with a key already logged as done is not sent again; the logged result comes back with
``replayed: True``. ROS is imported only inside ``connect()`` (Debian's pure-Python modules are
appended to ``sys.path`` if the interpreter cannot see them), and every connection is opened
there too.
"""

from __future__ import annotations

import copy
import importlib
import json
import math
import os
import re
import socket
import string
import sys
import threading
import time
import weakref
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from io import BytesIO
from pathlib import Path
from typing import TYPE_CHECKING, Any
from urllib.parse import urlparse

import yaml
from PIL import Image

from errandbot.errors import InputError, RobotError
from errandbot.places import Leg, Place, PlaceMap, UnknownPlaceError
from errandbot.robot.base import ActionResult
from errandbot.robot.common import ActionLog, route_floors

if TYPE_CHECKING:
    from errandbot.robot.base import Robot

__all__ = [
    "DEFAULT_SITE",
    "ROS_DIST_PACKAGES",
    "SKILLS",
    "Endpoint",
    "Ros1Robot",
    "SiteConfig",
    "image_msg_to_pil",
    "import_ros",
    "fill_message",
    "load_site",
    "message_class",
    "msg_to_dict",
    "pil_to_compressed_msg",
    "pil_to_image_msg",
    "quaternion_to_yaw",
    "read_site_data",
    "site_for",
    "skill_action_classes",
    "yaw_to_quaternion",
]

ROS_DIST_PACKAGES = "/usr/lib/python3/dist-packages"
"""Where Debian installs rospy and the message modules (pure Python, for Debian's python3.11)."""

DEFAULT_SITE = "ros_eng2"
"""The packaged site wiring of the default world (``data/ros_eng2.yaml``)."""

SKILL_ACTION = "errandbot_msgs/SkillAction"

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

_DEBIAN_PACKAGES = {
    "rospy": "python3-rospy",
    "rosgraph": "python3-rosgraph",
    "actionlib": "python3-actionlib",
    "actionlib_msgs": "python3-actionlib-msgs",
    "genpy": "python3-genpy",
    "genmsg": "python3-genmsg",
    "move_base_msgs": "python3-move-base-msgs",
    "geometry_msgs": "python3-geometry-msgs",
    "sensor_msgs": "python3-sensor-msgs",
    "std_msgs": "python3-std-msgs",
    "std_srvs": "python3-std-srvs",
}

_BASE_MODULES = ("rospy", "rosgraph", "actionlib", "actionlib_msgs.msg", "std_msgs.msg",
                 "geometry_msgs.msg")

# errandbot_msgs/Skill.action, expanded the way genaction expands an .action file.
_SKILL_GOAL = """\
# One skill call of errandbot (errandbot_msgs/SkillGoal)
string skill
string target
string place
geometry_msgs/PoseStamped pose
string args_json
"""
_SKILL_RESULT = """\
bool success
string message
string detail_json
"""
_SKILL_FEEDBACK = """\
string state
"""
_SKILL_MESSAGES = {
    "errandbot_msgs/SkillAction": "SkillActionGoal action_goal\nSkillActionResult action_result\n"
    "SkillActionFeedback action_feedback\n",
    "errandbot_msgs/SkillActionGoal": "Header header\nactionlib_msgs/GoalID goal_id\n"
    "SkillGoal goal\n",
    "errandbot_msgs/SkillActionResult": "Header header\nactionlib_msgs/GoalStatus status\n"
    "SkillResult result\n",
    "errandbot_msgs/SkillActionFeedback": "Header header\nactionlib_msgs/GoalStatus status\n"
    "SkillFeedback feedback\n",
    "errandbot_msgs/SkillGoal": _SKILL_GOAL,
    "errandbot_msgs/SkillResult": _SKILL_RESULT,
    "errandbot_msgs/SkillFeedback": _SKILL_FEEDBACK,
}
_SEPARATOR = "\n" + "=" * 80 + "\n"
_generated: dict[str, Any] = {}
_node_master: list[str] = []
_generate_lock = threading.Lock()

_STATUS = ("PENDING", "ACTIVE", "PREEMPTED", "SUCCEEDED", "ABORTED", "REJECTED", "PREEMPTING",
           "RECALLING", "RECALLED", "LOST")
_PLACEHOLDER = re.compile(r"\{(\w+)\}")


# ---------------------------------------------------------------------------- ROS imports


def import_ros(*modules: str) -> None:
    """Make rospy and ``modules`` importable, or raise a one-line ``RobotError`` naming a package.

    Debian installs ROS 1 for its own python3.11; another interpreter of the same version (a
    pyenv venv) can use those pure-Python modules once their folder is on ``sys.path``, which
    is appended (last, so the venv's own packages win) only if ``import rospy`` fails.
    """
    try:
        importlib.import_module("rospy")
    except ImportError:
        if ROS_DIST_PACKAGES not in sys.path and os.path.isdir(ROS_DIST_PACKAGES):
            sys.path.append(ROS_DIST_PACKAGES)
    for name in (*_BASE_MODULES, *modules):
        try:
            importlib.import_module(name)
        except ImportError as exc:
            top = name.split(".")[0]
            if top in _DEBIAN_PACKAGES:
                hint = (f"install {_DEBIAN_PACKAGES[top]} (scripts/ros-deps.sh installs every "
                        "ROS 1 package errandbot needs)")
            else:
                hint = f"is the workspace that builds {top} sourced (devel/setup.bash)?"
            raise RobotError(f"ros1: cannot import {name} ({exc}); {hint}") from None


def _sections(full_text: str, type_name: str) -> dict[str, str]:
    """A genpy ``_full_text`` split into {type: definition}."""
    parts = full_text.split(_SEPARATOR)
    found = {type_name: parts[0]}
    for part in parts[1:]:
        head, _, body = part.partition("\n")
        found[head[len("MSG: "):].strip()] = body
    return found


def skill_action_classes() -> dict[str, Any]:
    """The generated ``errandbot_msgs/Skill*`` classes by type name (generated once a process).

    Call ``import_ros()`` first. ``genpy.dynamic`` writes the generated module to a temporary
    folder that it removes at exit.
    """
    with _generate_lock:
        if _generated:
            return _generated
        import genpy.dynamic
        from actionlib_msgs.msg import GoalStatus
        from geometry_msgs.msg import PoseStamped

        texts = dict(_SKILL_MESSAGES)
        for cls in (PoseStamped, GoalStatus):
            for type_name, text in _sections(cls._full_text, cls._type).items():
                texts.setdefault(type_name, text)
        core = SKILL_ACTION
        cat = texts[core] + "".join(
            f"{_SEPARATOR}MSG: {name}\n{text}" for name, text in texts.items() if name != core
        )
        _generated.update(genpy.dynamic.generate_dynamic(core, cat))
        return _generated


def message_class(type_name: str, kind: str = "msg") -> Any:
    """The Python class of a ROS type by name: ``pkg/Name`` from ``pkg.msg`` or ``pkg.srv``.

    ``errandbot_msgs/Skill*`` types are generated at run time; anything else must be installed.
    """
    if "/" not in type_name:
        raise RobotError(f"ros1: type {type_name!r} must be written as package/Name")
    package, name = type_name.split("/", 1)
    if package == "errandbot_msgs" and kind == "msg":
        classes = skill_action_classes()
        if type_name in classes:
            return classes[type_name]
        raise RobotError(f"ros1: errandbot_msgs has no {name} (it has SkillAction)")
    import_ros(f"{package}.{kind}")
    module = importlib.import_module(f"{package}.{kind}")
    cls = getattr(module, name, None)
    if cls is None:
        raise RobotError(f"ros1: {package}.{kind} has no type {name!r}")
    return cls


# ---------------------------------------------------------------------------- conversions


def yaw_to_quaternion(yaw_degrees: float) -> tuple[float, float, float, float]:
    """The quaternion (x, y, z, w) of a rotation by ``yaw_degrees`` about the z axis."""
    half = math.radians(yaw_degrees) / 2.0
    return (0.0, 0.0, math.sin(half), math.cos(half))


def quaternion_to_yaw(x: float, y: float, z: float, w: float) -> float:
    """The yaw in degrees (-180, 180] of a quaternion (its rotation about the z axis)."""
    yaw = math.degrees(math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
    return 180.0 if yaw <= -180.0 else yaw


def image_msg_to_pil(msg: Any) -> Image.Image:
    """A PIL RGB image from a ``sensor_msgs/Image`` (rgb8, bgr8, rgba8, bgra8, mono8) or
    ``sensor_msgs/CompressedImage`` (any format Pillow reads)."""
    if hasattr(msg, "format"):
        try:
            with Image.open(BytesIO(bytes(msg.data))) as decoded:
                return decoded.convert("RGB")
        except OSError as exc:
            raise RobotError(f"capture: cannot decode {msg.format!r} image ({exc})") from None
    encoding = str(msg.encoding).lower()
    channels = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4, "mono8": 1, "8uc1": 1,
                "8uc3": 3}.get(encoding)
    if channels is None:
        raise RobotError(f"capture: image encoding {msg.encoding!r} is not supported "
                         "(rgb8, bgr8, rgba8, bgra8, mono8)")
    width, height, step = int(msg.width), int(msg.height), int(msg.step)
    data = bytes(msg.data)
    row = width * channels
    if step < row or len(data) < step * height:
        raise RobotError(f"capture: image is {len(data)} bytes, too short for "
                         f"{width}x{height} {encoding}")
    if step != row:
        data = b"".join(data[r * step : r * step + row] for r in range(height))
    mode = {1: "L", 3: "RGB", 4: "RGBA"}[channels]
    image = Image.frombytes(mode, (width, height), data[: row * height])
    if encoding.startswith("bgr"):
        bands = image.split()
        image = Image.merge(mode, (bands[2], bands[1], bands[0], *bands[3:]))
    return image.convert("RGB")


def pil_to_image_msg(img: Image.Image, frame_id: str = "camera") -> Any:
    """A ``sensor_msgs/Image`` (rgb8) of ``img``; its stamp is left for the publisher to set."""
    from sensor_msgs.msg import Image as ImageMsg

    rgb = img.convert("RGB")
    msg = ImageMsg()
    msg.header.frame_id = frame_id
    msg.width, msg.height = rgb.size
    msg.encoding = "rgb8"
    msg.is_bigendian = 0
    msg.step = 3 * rgb.size[0]
    msg.data = rgb.tobytes()
    return msg


def pil_to_compressed_msg(img: Image.Image, fmt: str = "png", frame_id: str = "camera") -> Any:
    """A ``sensor_msgs/CompressedImage`` of ``img`` in ``fmt`` (png or jpeg)."""
    from sensor_msgs.msg import CompressedImage

    buffer = BytesIO()
    img.convert("RGB").save(buffer, "JPEG" if fmt == "jpeg" else "PNG")
    msg = CompressedImage()
    msg.header.frame_id = frame_id
    msg.format = fmt
    msg.data = buffer.getvalue()
    return msg


def msg_to_dict(msg: Any) -> Any:
    """A ROS message as JSON-ready data (times as seconds, byte arrays as their length)."""
    if hasattr(msg, "__slots__") and hasattr(msg, "_slot_types"):
        return {name: msg_to_dict(getattr(msg, name)) for name in msg.__slots__}
    if hasattr(msg, "secs") and hasattr(msg, "nsecs") and hasattr(msg, "to_sec"):
        return float(msg.to_sec())
    if isinstance(msg, bytes | bytearray):
        return {"bytes": len(msg)}
    if isinstance(msg, list | tuple):
        return [msg_to_dict(m) for m in msg]
    return msg


def _status_name(status: int | None) -> str:
    if status is None or not 0 <= status < len(_STATUS):
        return "UNKNOWN"
    return _STATUS[status]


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

    def __init__(self, source: str) -> None:
        self.source = source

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
        type_name = self.text(data, "type", label, SKILL_ACTION if kind == "action" else None)
        if "/" not in type_name:
            raise self.fail(f"{label}: type {type_name!r} must be written as package/Name")
        if kind == "action" and not type_name.endswith("Action"):
            raise self.fail(f"{label}: action type {type_name!r} must end in 'Action'")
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
            name=self.text(nav, "action", "navigation", "/move_base"),
            type=self.text(nav, "type", "navigation", "move_base_msgs/MoveBaseAction"),
            timeout=self.seconds(nav, "timeout", "navigation", 300.0),
            server_timeout=(self.seconds(nav, "server_timeout", "navigation", 5.0)
                            if "server_timeout" in nav else None),
        )
        if navigation.type != "move_base_msgs/MoveBaseAction":
            raise self.fail("navigation: type must be move_base_msgs/MoveBaseAction")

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
        camera_type = self.text(cam, "type", "camera", "sensor_msgs/Image")
        if camera_type not in ("sensor_msgs/Image", "sensor_msgs/CompressedImage"):
            raise self.fail("camera: type must be sensor_msgs/Image or sensor_msgs/CompressedImage")
        look = None
        if cam.get("look") is not None:
            look = self.endpoint(cam["look"], "camera look", _COMMON_KEYS | {"view"}, 10.0)

        speech_topic: str | None = None
        buy_line: str | None = None
        if top.get("speech") is not None:
            speech = self.mapping(top["speech"], "speech", {"topic", "buy"})
            speech_topic = self.text(speech, "topic", "speech")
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
        )


def load_site(site: str | Path | Mapping[str, Any] | SiteConfig | None = None) -> SiteConfig:
    """The site wiring: a packaged name ("ros_eng2"), a YAML file path, or a mapping."""
    if isinstance(site, SiteConfig):
        return site
    if site is None:
        site = DEFAULT_SITE
    if isinstance(site, Mapping):
        return _SiteParser("<site>").site(copy.deepcopy(dict(site)))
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
                             f"give a path or a packaged name like {DEFAULT_SITE!r}") from None
        source = str(path)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InputError(f"{source}: invalid YAML: {exc}") from None
    return _SiteParser(source).site(data)


def site_for(world: PlaceMap) -> str:
    """The packaged wiring for ``world`` (``ros_<world name>``); ``InputError`` if none ships."""
    name = f"ros_{world.name}"
    if resources.files("errandbot").joinpath("data", f"{name}.yaml").is_file():
        return name
    raise InputError(f"no ROS wiring ships for world {world.name!r}; write one (see docs/ros.md) "
                     "and give its path")


def read_site_data(site: str | Path | None = None) -> dict[str, Any]:
    """The raw mapping of a site file (to derive a variant in code, e.g. in a test)."""
    name = str(site or DEFAULT_SITE)
    resource = resources.files("errandbot").joinpath("data", f"{name}.yaml")
    if "/" not in name and resource.is_file():
        data = yaml.safe_load(resource.read_text(encoding="utf-8"))
    else:
        data = yaml.safe_load(Path(name).read_text(encoding="utf-8"))
    if not isinstance(data, dict):
        raise InputError(f"{name}: the site file must be a mapping")
    return data


# ---------------------------------------------------------------------------- goal filling


@dataclass(frozen=True)
class _Pose:
    """A pose to put into a ``PoseStamped`` or ``Pose`` field (``{pose}`` in a goal)."""

    frame: str
    x: float
    y: float
    z: float
    yaw: float


def _set_pose(target: Any, pose: _Pose) -> None:
    if hasattr(target, "header") and hasattr(target, "pose"):
        target.header.frame_id = pose.frame
        target = target.pose
    if not (hasattr(target, "position") and hasattr(target, "orientation")):
        raise RobotError("a {pose} goes into a geometry_msgs/Pose or PoseStamped field")
    target.position.x, target.position.y, target.position.z = pose.x, pose.y, pose.z
    qx, qy, qz, qw = yaw_to_quaternion(pose.yaw)
    o = target.orientation
    o.x, o.y, o.z, o.w = qx, qy, qz, qw


class _Blank(dict[str, Any]):
    """Format context in which None reads as the empty string."""

    def __getitem__(self, key: str) -> Any:
        value = super().__getitem__(key)
        return "" if value is None else value


def _coerce(value: Any, slot_type: str, path: str) -> Any:
    if slot_type in ("float32", "float64"):
        return float(value)
    if slot_type.startswith(("int", "uint")) or slot_type in ("byte", "char"):
        return int(float(value))
    if slot_type == "bool":
        if isinstance(value, str):
            return value.strip().lower() in ("1", "true", "yes", "on")
        return bool(value)
    if slot_type == "string":
        if isinstance(value, dict | list):
            return json.dumps(value, ensure_ascii=False)
        return "" if value is None else str(value)
    raise RobotError(f"goal field {path}: cannot set a {slot_type} from {value!r}")


def fill_message(msg: Any, template: Mapping[str, Any], context: Mapping[str, Any],
                 label: str) -> None:
    """Set ``msg``'s fields from a goal template: ``{"a.b": "{x}", ...}`` over ``context``."""
    blank = _Blank(context)
    for path, raw in template.items():
        parts = path.split(".")
        parent = msg
        for part in parts[:-1]:
            if part not in getattr(parent, "__slots__", ()):
                raise RobotError(f"{label}: goal field {path}: no field {part!r}")
            parent = getattr(parent, part)
        leaf = parts[-1]
        slots = list(getattr(parent, "__slots__", ()))
        if leaf not in slots:
            raise RobotError(f"{label}: goal field {path}: no field {leaf!r} "
                             f"(there are: {', '.join(slots)})")
        slot_type = parent._slot_types[slots.index(leaf)]
        if isinstance(raw, str):
            whole = _PLACEHOLDER.fullmatch(raw)
            value = context.get(whole.group(1)) if whole else string.Formatter().vformat(
                raw, (), blank)
        else:
            value = raw
        if isinstance(value, _Pose):
            _set_pose(getattr(parent, leaf), value)
            continue
        setattr(parent, leaf, _coerce(value, slot_type, path))


# ---------------------------------------------------------------------------- the backend


@dataclass
class _Outcome:
    """How one goal or service call ended."""

    ok: bool
    status: str
    error: str | None = None
    detail: dict[str, Any] = field(default_factory=dict)


class Ros1Robot:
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
        here = place or self.world.get(self._location)
        frame = self.site.frame_of(here)
        z = float(here.surface["height"]) if here.surface else 0.0
        qx, qy, qz, qw = yaw_to_quaternion(here.yaw)
        first = next(iter(args.values()), None) if args else None
        return {
            "here": here.symbol, "floor": here.floor, "frame": frame, "x": here.x, "y": here.y,
            "z": z, "yaw": here.yaw, "qx": qx, "qy": qy, "qz": qz, "qw": qw,
            "pose": _Pose(frame, here.x, here.y, z, here.yaw), "key": key or "",
            "goal_id": goal_id, "args_json": json.dumps(dict(args), ensure_ascii=False),
            "arg": first, **args,
        }

    def _progress(self, event: dict[str, Any]) -> None:
        if self.on_progress is not None:
            try:
                self.on_progress(event)
            except Exception:  # noqa: BLE001 - a display callback must not stop the robot
                pass

    def _send_goal(self, ep: Endpoint, goal: Any, goal_id: str,
                   on_feedback: Callable[[Any], None] | None = None) -> _Outcome:
        """Send ``goal`` under ``goal_id`` and wait for the end, the timeout or a cancel."""
        import rospy
        from actionlib.action_client import ClientGoalHandle, CommState, CommStateMachine
        from actionlib_msgs.msg import GoalID
        from std_msgs.msg import Header

        client = self._clients[ep.name]
        what = f"{ep.label}: {ep.describe()}"
        wait = ep.server_timeout or self.site.server_timeout
        if not client.wait_for_server(rospy.Duration.from_sec(wait)):
            return _Outcome(False, "NO_SERVER", f"{ep.label}: no action server {ep.name} "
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
                return _Outcome(False, status, f"{what} gave no result within {ep.timeout:g} s "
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
        ok, error, extra = _read_result(ep, result)
        detail.update(extra)
        if status in ("PREEMPTED", "RECALLED") and goal_id in self._cancelled_ids:
            return _Outcome(False, status, f"{ep.label}: cancelled ({ep.name} goal {status})",
                            detail)
        if status != "SUCCEEDED" or not ok:
            reason = error or text or "no reason given"
            return _Outcome(False, status, f"{ep.label}: {ep.name} {status.lower()}: {reason}",
                            detail)
        return _Outcome(True, status, None, detail)

    def _call_service(self, ep: Endpoint, context: Mapping[str, Any]) -> _Outcome:
        """Call a service with its request filled from the template; time out like a goal."""
        import rospy

        wait = ep.server_timeout or self.site.server_timeout
        try:
            rospy.wait_for_service(ep.name, timeout=wait)
        except rospy.ROSException:
            return _Outcome(False, "NO_SERVER", f"{ep.label}: no service {ep.name} ({ep.type}) "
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
            return _Outcome(False, "TIMEOUT", f"{ep.label}: service {ep.name} gave no answer "
                            f"within {ep.timeout:g} s")
        if "error" in box:
            return _Outcome(False, "FAILED", f"{ep.label}: service {ep.name} failed: "
                            f"{box['error']}")
        ok, error, extra = _read_result(ep, box["response"])
        detail = {"service": ep.name, **extra}
        if not ok:
            return _Outcome(False, "FAILED", f"{ep.label}: {ep.name}: {error or 'refused'}",
                            detail)
        return _Outcome(True, "SUCCEEDED", None, detail)

    def _run(self, ep: Endpoint, context: Mapping[str, Any], goal_id: str) -> _Outcome:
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
            return _Outcome(False, "BAD_GOAL", f"{ep.label}: cannot fill the goal ({exc})")
        except RobotError as exc:
            return _Outcome(False, "BAD_GOAL", str(exc))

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

    def _drive(self, place: Place, goal_id: str) -> _Outcome:
        """One move_base goal to ``place``'s pose in its floor's frame."""
        import rospy
        from move_base_msgs.msg import MoveBaseGoal

        ep = self.site.navigation
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = self.site.frame_of(place)
        goal.target_pose.header.stamp = rospy.Time.now()
        _set_pose(goal.target_pose, _Pose(goal.target_pose.header.frame_id, place.x, place.y,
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

    def _ride(self, leg: Leg, goal_id: str, key: str | None) -> _Outcome:
        """The site's elevator procedure for one floor change, step by step."""
        if not self.site.elevator:
            return _Outcome(False, "NOT_WIRED", f"navigate: the route rides the elevator from "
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
                return _Outcome(False, outcome.status, f"navigate: elevator from {leg.floor} to "
                                f"{leg.to_floor}: {outcome.error}", {"steps": steps})
        return _Outcome(True, "SUCCEEDED", None, {"steps": steps})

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

    def _speak(self, text: str) -> _Outcome:
        from std_msgs.msg import String

        if self._speech is None:
            return _Outcome(False, "NOT_WIRED", f"say: {self.site.source} wires no speech topic")
        deadline = time.monotonic() + self.site.server_timeout
        while self._speech.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        listeners = self._speech.get_num_connections()
        if listeners == 0:
            return _Outcome(False, "NO_SERVER", f"say: nobody listens on "
                            f"{self.site.speech_topic} (std_msgs/String) within "
                            f"{self.site.server_timeout:g} s; is the speech node running?")
        self._speech.publish(String(data=text))
        return _Outcome(True, "SUCCEEDED", None, {"topic": self.site.speech_topic,
                                                  "listeners": listeners})

    def say(self, text: str, person: str | None = None, key: str | None = None) -> ActionResult:
        """Say ``text`` (to ``person`` if given): publish it on the site's speech topic."""

        def body(goal_id: str) -> ActionResult:
            outcome = self._speak(text)
            if not outcome.ok:
                return ActionResult(False, outcome.detail, error=outcome.error)
            detail: dict[str, Any] = {"text": text, **outcome.detail}
            if person:
                detail["to"] = person
            return ActionResult(True, detail)

        return self._act("say", {"text": text, "person": person}, key, body)

    # ------------------------------------------------------------------ skills

    def _skill(self, skill: str, key: str | None, *values: str | None,
               placement: dict[str, Any] | None = None) -> ActionResult:
        method, names = SKILLS[skill]
        args: dict[str, Any] = dict(zip(names, values, strict=False))
        if placement is not None:
            args["placement"] = dict(placement)
        value = values[0] if values else None

        def body(goal_id: str) -> ActionResult:
            ep = self.site.skills.get(skill)
            if ep is None:
                return ActionResult(False, error=f"{skill}: {self.site.source} wires no action "
                                    f"or service for {skill!r}")
            extra: dict[str, Any] = {}
            if skill == "buy" and self.site.buy_line and self._speech is not None:
                line = string.Formatter().vformat(self.site.buy_line, (), _Blank(item=value))
                told = self._speak(line)
                extra = {"told_staff": line, "heard": told.ok}
            outcome = self._run(ep, self._context(args, key, goal_id), goal_id)
            detail = {**outcome.detail, **extra}
            if not outcome.ok:
                return ActionResult(False, detail, error=outcome.error)
            end = args.get("place") if skill in _MOVING_SKILLS else None
            if end:
                try:
                    self._location = self.world.get(end).symbol
                    self.location_source = skill
                except UnknownPlaceError:
                    pass
            return ActionResult(True, detail)

        return self._act(method, args, key, body)

    def open(self, target: str | None = None, key: str | None = None) -> ActionResult:
        """Open a container or door here through the site's ``open`` action."""
        return self._skill("open", key, target)

    def close(self, target: str | None = None, key: str | None = None) -> ActionResult:
        """Close a container or door here through the site's ``close`` action."""
        return self._skill("close", key, target)

    def pick(self, item: str, key: str | None = None) -> ActionResult:
        """Pick ``item`` here through the site's ``pick`` action."""
        return self._skill("pick", key, item)

    def place(self, target: str | None = None, item: str | None = None,
              key: str | None = None) -> ActionResult:
        """Put what is held down here (on ``target``) through the site's ``place`` action."""
        return self._skill("place", key, target, item)

    def hand_over(self, person: str | None = None, key: str | None = None,
                  pose: dict[str, Any] | None = None) -> ActionResult:
        """Hand what is held over through the site's ``pass`` action; a pose the person placed
        it at goes with the goal as ``placement`` in ``{args_json}``."""
        return self._skill("pass", key, person, placement=pose)

    def buy(self, item: str, key: str | None = None) -> ActionResult:
        """Tell the staff (speech topic) and buy ``item`` through the site's ``buy`` action."""
        return self._skill("buy", key, item)

    def find(self, thing: str, key: str | None = None) -> ActionResult:
        """Look for ``thing`` here through the site's ``find`` action (``detail["found"]``)."""
        return self._skill("find", key, thing)

    def find_person(self, person: str, key: str | None = None) -> ActionResult:
        """Look for ``person`` here through the site's ``find_person`` action."""
        return self._skill("find_person", key, person)

    def greet(self, person: str | None = None, key: str | None = None) -> ActionResult:
        """Greet ``person`` through the site's ``greet`` action."""
        return self._skill("greet", key, person)

    def answer(self, question: str | None = None, key: str | None = None) -> ActionResult:
        """Answer a question through the site's ``answer`` action."""
        return self._skill("answer", key, question)

    def observe(self, thing: str, key: str | None = None) -> ActionResult:
        """Describe ``thing`` here through the site's ``observe`` action."""
        return self._skill("observe", key, thing)

    def count(self, thing: str, key: str | None = None) -> ActionResult:
        """Count ``thing`` here through the site's ``count`` action."""
        return self._skill("count", key, thing)

    def follow(self, person: str | None = None, place: str | None = None,
               key: str | None = None) -> ActionResult:
        """Follow ``person`` (to ``place``) through the site's ``follow`` action."""
        return self._skill("follow", key, person, place)

    def guide(self, person: str | None, place: str, key: str | None = None) -> ActionResult:
        """Guide ``person`` to ``place`` through the site's ``guide`` action."""
        return self._skill("guide", key, person, place)

    def bring(self, thing: str, place: str | None = None, key: str | None = None) -> ActionResult:
        """Bring ``thing`` (from ``place``) through the site's ``bring`` action."""
        return self._skill("bring", key, thing, place)


def _read_result(ep: Endpoint, result: Any) -> tuple[bool, str | None, dict[str, Any]]:
    """(ok, error, detail) from a result or response by the endpoint's field names.

    Without a mapping, a ``success`` bool, a ``message`` string and a ``detail_json`` string
    are used when the message has them (std_srvs/Trigger and SkillResult do).
    """
    if result is None:
        return True, None, {}
    slots = set(getattr(result, "__slots__", ()))
    ok_field = ep.result.get("ok") or ("success" if "success" in slots else None)
    error_field = ep.result.get("error") or ("message" if "message" in slots else None)
    detail_field = ep.result.get("detail") or ("detail_json" if "detail_json" in slots else None)
    for name in (ok_field, error_field, detail_field):
        if name is not None and name not in slots:
            return False, f"the result has no field {name!r}", {}
    ok = bool(getattr(result, ok_field)) if ok_field else True
    error = str(getattr(result, error_field)) if error_field else None
    detail: dict[str, Any] = {}
    if detail_field:
        raw = getattr(result, detail_field)
        try:
            parsed = json.loads(raw) if raw else {}
        except json.JSONDecodeError:
            parsed = {"detail": raw}
        detail = parsed if isinstance(parsed, dict) else {"detail": parsed}
    elif slots - {ok_field, error_field}:
        detail = {"result": msg_to_dict(result)}
    if ok and error_field and error:
        detail.setdefault("message", error)
    return ok, (error or None) if not ok else None, detail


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
