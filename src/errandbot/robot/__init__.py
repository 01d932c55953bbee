"""Robot backends: what the robot can do and see (simulated world by default)."""

from errandbot.robot.base import ActionResult, Robot

__all__ = ["ActionResult", "Robot"]
