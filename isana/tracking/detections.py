"""Obstacles seen in the user frame as detections in the map frame, the tracker's fixed world frame.

An obstacle's footprint is a box ``width_m`` along the user's right axis and ``length_m`` along
forward. Tracking needs a frame that does not turn with the user, so the centre goes through the
pose (:func:`isana.geometry.user_to_map`) and the box becomes its axis-aligned extent in the map:
``width_m`` along map x, ``length_m`` along map y.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING

from isana.geometry import user_to_map
from isana.types import Obstacle, Pose, Track

if TYPE_CHECKING:
    from isana.tracking.tracker import Tracker

__all__ = ["detection_in_map", "detections_in_map", "update_tracks"]


def detection_in_map(obstacle: Obstacle, pose: Pose) -> tuple[float, float, float, float]:
    """``(x_m, y_m, width_m, length_m)`` of one user-frame obstacle in the map frame."""
    x_m, y_m = user_to_map(pose, obstacle.x_m, obstacle.z_m)
    c, s = abs(math.cos(pose.yaw_rad)), abs(math.sin(pose.yaw_rad))
    # right axis is (sin yaw, -cos yaw), forward is (cos yaw, sin yaw)
    extent_x = obstacle.width_m * s + obstacle.length_m * c
    extent_y = obstacle.width_m * c + obstacle.length_m * s
    return (x_m, y_m, extent_x, extent_y)


def detections_in_map(
    obstacles: Iterable[Obstacle], pose: Pose
) -> tuple[tuple[float, float, float, float], ...]:
    """Every obstacle of a frame as a map-frame detection, in order."""
    return tuple(detection_in_map(ob, pose) for ob in obstacles)


def update_tracks(
    tracker: Tracker, obstacles: Iterable[Obstacle], pose: Pose, stamp_ns: int
) -> tuple[Track, ...]:
    """The pipeline's tracking step: user-frame obstacles + pose → map-frame tracks at ``stamp_ns``.

    Each detection's noise follows its range and whether the view cut it
    (:func:`isana.tracking.noise.measurement_sigma_m`).
    """
    from isana.tracking.noise import measurement_sigmas_m

    obstacles = tuple(obstacles)
    return tracker.update(detections_in_map(obstacles, pose), stamp_ns,
                          noise_m=measurement_sigmas_m(obstacles, tracker.settings.kalman))
