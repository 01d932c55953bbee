"""Conversions between ROS messages and errandbot's data: yaw and quaternions, camera images
(raw and compressed) and PIL images, any message as plain data, ROS 1 goal status names. The
image and message functions work on ROS 1 and ROS 2 messages alike (the fields are the same;
``sensor_msgs`` is whichever the calling backend imported)."""

from __future__ import annotations

import math
from io import BytesIO
from typing import Any

from PIL import Image

from errandbot.errors import RobotError

_STATUS = ("PENDING", "ACTIVE", "PREEMPTED", "SUCCEEDED", "ABORTED", "REJECTED", "PREEMPTING",
           "RECALLING", "RECALLED", "LOST")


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
    if hasattr(msg, "get_fields_and_field_types"):
        fields = msg.get_fields_and_field_types()
        if set(fields) == {"sec", "nanosec"}:
            return msg.sec + msg.nanosec / 1e9
        return {name: msg_to_dict(getattr(msg, name)) for name in fields}
    if type(msg).__name__ == "array":
        return {"bytes": len(msg)} if getattr(msg, "typecode", "") == "B" else list(msg)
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
