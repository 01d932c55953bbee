"""ROS 1 imports and message classes: rospy and the message modules made importable with a
one-line error naming the Debian package, and ``errandbot_msgs/SkillAction``, the action type of
skills a lab has no type of its own for, generated at run time by ``genpy`` (so no catkin
workspace is needed and both sides agree on its md5 sum)."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import os
import sys
import threading
from collections.abc import Sequence
from types import ModuleType
from typing import Any

from errandbot.errors import RobotError

ROS_DIST_PACKAGES = "/usr/lib/python3/dist-packages"
"""Where Debian installs rospy and the message modules (pure Python, for Debian's python3.11)."""

SKILL_ACTION = "errandbot_msgs/SkillAction"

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
_generate_lock = threading.Lock()


# ---------------------------------------------------------------------------- ROS imports


class _Ros1First(importlib.abc.MetaPathFinder):
    """Finds ROS 1's message packages (``std_msgs``, ``sensor_msgs``, ...) in Debian's folder
    before the venv's, where ROS 2 wheels (scripts/ros2-deps.sh) install packages of the same
    names; every other module is left to the normal search (venv first)."""

    def find_spec(self, fullname: str, path: Sequence[str] | None,
                  target: ModuleType | None = None) -> importlib.machinery.ModuleSpec | None:
        """The spec of a top-level ROS 1 message package from Debian's folder, else None."""
        if path is not None or not fullname.endswith(("_msgs", "_srvs")):
            return None
        if not os.path.isdir(os.path.join(ROS_DIST_PACKAGES, fullname)):
            return None
        return importlib.machinery.PathFinder.find_spec(fullname, [ROS_DIST_PACKAGES])


def _prefer_ros1_messages() -> None:
    """Put ``_Ros1First`` first on ``sys.meta_path`` (once a process)."""
    if not any(isinstance(finder, _Ros1First) for finder in sys.meta_path):
        sys.meta_path.insert(0, _Ros1First())


def import_ros(*modules: str) -> None:
    """Make rospy and ``modules`` importable, or raise a one-line ``RobotError`` naming a package.

    Debian installs ROS 1 for its own python3.11; another interpreter of the same version (a
    pyenv venv) can use those pure-Python modules once their folder is on ``sys.path``, which
    is appended (last, so the venv's own packages win) only if ``import rospy`` fails. The
    message packages come from that folder even when a ROS 2 package of the same name is in
    the venv (``_Ros1First``): one process talks to one ROS.
    """
    if os.path.isdir(ROS_DIST_PACKAGES):
        _prefer_ros1_messages()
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
