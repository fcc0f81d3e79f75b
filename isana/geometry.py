"""Frame conversions shared by every stage (pure functions, plain floats).

The user frame is gravity aligned with its origin on the floor under the camera: ``x_m`` to the
user's right, ``z_m`` forward. The user faces ``pose.yaw_rad`` in the map frame (counter-clockwise
from +x = east), so forward is ``(cos yaw, sin yaw)`` and right is ``(sin yaw, -cos yaw)``.
"""

from __future__ import annotations

import math

from isana.types import Pose

__all__ = [
    "bearing_to_clock",
    "heading_error_rad",
    "map_to_user",
    "user_to_map",
    "wrap_angle_rad",
]


def wrap_angle_rad(angle_rad: float) -> float:
    """The angle folded into [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def user_to_map(pose: Pose, x_m: float, z_m: float) -> tuple[float, float]:
    """A user-frame floor point (right ``x_m``, forward ``z_m``) in the map frame."""
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    return (pose.x_m + z_m * c + x_m * s, pose.y_m + z_m * s - x_m * c)


def map_to_user(pose: Pose, x_m: float, y_m: float) -> tuple[float, float]:
    """A map point as (right ``x_m``, forward ``z_m``) in the user frame."""
    dx, dy = x_m - pose.x_m, y_m - pose.y_m
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    return (dx * s - dy * c, dx * c + dy * s)


def heading_error_rad(pose: Pose, x_m: float, y_m: float) -> float:
    """Signed turn from the user's heading to face a map point; positive = turn left (CCW)."""
    target = math.atan2(y_m - pose.y_m, x_m - pose.x_m)
    return wrap_angle_rad(target - pose.yaw_rad)


def bearing_to_clock(bearing_rad: float) -> int:
    """A bearing (positive = to the right of straight ahead) as a clock hour 1..12 (12 = ahead)."""
    hour = round(math.degrees(bearing_rad) / 30.0) % 12
    return 12 if hour == 0 else hour
