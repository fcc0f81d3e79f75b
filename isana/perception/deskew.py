"""De-skew: the rotation from the camera optical frame to the gravity-aligned user frame.

Conventions (the simulator and every depth source must use the same ones):

* camera optical frame (ROS): x right, y down, z forward along the optical axis;
* user frame, 3-D: x right, y **up** (height above the floor), z forward; origin on the floor
  under the camera, so the camera sits at ``(0, camera_height_m, 0)``;
* ``pitch_rad`` > 0 = the camera is tilted **down** (pitched toward the floor): its optical axis
  points to ``(0, -sin p, cos p)`` in the user frame;
* ``roll_rad`` > 0 = the camera is turned **clockwise** about its optical axis as the wearer,
  standing behind it, sees it (its right side lower): with no pitch its x axis points to
  ``(cos r, -sin r, 0)``;
* the camera is pitched first and then rolled about its own (tilted) optical axis, i.e.
  ``user_from_camera = Rx(pitch) · Rz(-roll) · diag(1, -1, 1)``.

A point seen at optical-frame coordinates ``p`` is at ``user_from_camera @ p + (0, h, 0)``.
With height up, the user frame (x right, y up, z forward) is left-handed while the optical
frame is right-handed, so ``user_from_camera`` is orthogonal with determinant -1 (a rotation
followed by the flip of y); its inverse is still its transpose.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "camera_to_user_rotation",
    "tilt_from_up_vector",
]


def camera_to_user_rotation(roll_rad: float = 0.0, pitch_rad: float = 0.0) -> np.ndarray:
    """The 3×3 orthogonal matrix taking optical-frame vectors to the user frame (x right, y up, z forward).

    ``pitch_rad`` > 0 tilts the camera down; ``roll_rad`` > 0 turns it clockwise as the wearer
    sees it (right side lower). See the module docstring for the full convention.
    """
    cp, sp = math.cos(pitch_rad), math.sin(pitch_rad)
    cr, sr = math.cos(roll_rad), math.sin(roll_rad)
    rot_x = np.array([[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]])
    rot_z = np.array([[cr, sr, 0.0], [-sr, cr, 0.0], [0.0, 0.0, 1.0]])  # Rz(-roll)
    flip_y = np.diag([1.0, -1.0, 1.0])
    return rot_x @ rot_z @ flip_y


def tilt_from_up_vector(up_camera: np.ndarray | tuple[float, float, float]) -> tuple[float, float]:
    """(roll_rad, pitch_rad) of a camera that sees the world's up direction as ``up_camera``.

    ``up_camera`` is the unit "up" (against gravity) in the optical frame, e.g. from an IMU or
    from the rotation of a camera-to-world pose (``R_world_from_cam.T @ up_world``). It is the
    inverse of :func:`camera_to_user_rotation`: ``up_camera = R.T @ (0, 1, 0)``.
    """
    up = np.asarray(up_camera, dtype=float)
    norm = float(np.linalg.norm(up))
    if not math.isfinite(norm) or norm < 1e-9:
        raise ValueError(f"up vector {tuple(up)} has no direction")
    ux, uy, uz = up / norm
    pitch = math.asin(max(-1.0, min(1.0, -uz)))
    roll = math.atan2(-ux, -uy)
    return roll, pitch
