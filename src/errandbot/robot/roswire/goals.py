"""Goal filling: a goal or request message's fields set from the site's template
(``{"target_pose": "{pose}", "goal.item": "{item}"}``) over the call's context, each value
coerced to the field's ROS type, a ``{pose}`` written as a position and a quaternion. It reads
a message's fields the ROS 1 way (``__slots__`` and ``_slot_types``) or the ROS 2 way
(``get_fields_and_field_types()``), so both backends fill goals from one template language."""

from __future__ import annotations

import json
import re
import string
from collections.abc import Mapping
from typing import Any

from errandbot.errors import RobotError
from errandbot.places import Pose
from errandbot.robot.roswire.convert import yaw_to_quaternion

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


def message_fields(msg: Any) -> dict[str, str]:
    """A message's field names and their ROS types, in order (ROS 1 or ROS 2 message)."""
    if hasattr(msg, "get_fields_and_field_types"):
        return dict(msg.get_fields_and_field_types())
    slots = list(getattr(msg, "__slots__", ()))
    return dict(zip(slots, getattr(msg, "_slot_types", ()), strict=False))


def _coerce(value: Any, slot_type: str, path: str) -> Any:
    if slot_type in ("float32", "float64", "float", "double"):
        return float(value)
    if slot_type.startswith(("int", "uint")) or slot_type in ("byte", "char", "octet"):
        return int(float(value))
    if slot_type in ("bool", "boolean"):
        if isinstance(value, str):
            return value.strip().lower() in ("1", "true", "yes", "on")
        return bool(value)
    if slot_type == "string" or slot_type.startswith("string<"):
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
            if part not in message_fields(parent):
                raise RobotError(f"{label}: goal field {path}: no field {part!r}")
            parent = getattr(parent, part)
        leaf = parts[-1]
        fields = message_fields(parent)
        if leaf not in fields:
            raise RobotError(f"{label}: goal field {path}: no field {leaf!r} "
                             f"(there are: {', '.join(fields)})")
        slot_type = fields[leaf]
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
