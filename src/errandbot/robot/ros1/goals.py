"""Goal filling: a goal or request message's fields set from the site's template
(``{"target_pose": "{pose}", "goal.item": "{item}"}``) over the call's context, each value
coerced to the field's ROS type, a ``{pose}`` written as a position and a quaternion."""

from __future__ import annotations

import json
import re
import string
from collections.abc import Mapping
from typing import Any

from errandbot.errors import RobotError
from errandbot.places import Pose
from errandbot.robot.ros1.convert import yaw_to_quaternion

_PLACEHOLDER = re.compile(r"\{(\w+)\}")


def _set_pose(target: Any, pose: Pose) -> None:
    """Write ``pose`` into a ``PoseStamped`` or ``Pose`` field (``{pose}`` in a goal); a pose
    with no ``z`` is at height 0."""
    if hasattr(target, "header") and hasattr(target, "pose"):
        target.header.frame_id = pose.frame
        target = target.pose
    if not (hasattr(target, "position") and hasattr(target, "orientation")):
        raise RobotError("a {pose} goes into a geometry_msgs/Pose or PoseStamped field")
    target.position.x, target.position.y = pose.x, pose.y
    target.position.z = pose.z if pose.z is not None else 0.0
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
        if isinstance(value, Pose):
            _set_pose(getattr(parent, leaf), value)
            continue
        setattr(parent, leaf, _coerce(value, slot_type, path))
