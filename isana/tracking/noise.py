"""The TSM-KF's measurement noise per detection: depth noise at range, and boxes cut by the view.

Two things make a detected footprint centre uncertain, and neither is a constant:

* depth noise grows with the square of the range for structured-light and active-stereo
  cameras (Kinect v1: σ_z ≈ 1.2 mm + 1.9 mm·(z − 0.4 m)², Nguyen, Izadi & Lovell 2012; the
  RealSense D4xx RMS error follows z² likewise), on top of the detector's own error on a box
  (``KalmanSettings.position_m``, which also covers the voxel size);
* a box cut by the edge of the view (``Obstacle.truncated``) has no known centre at all: its
  visible part slides along the object as the camera turns. Its noise is infinite, which the
  tracker reads as "seen here, keep the track alive, but learn no position or motion from it".
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from isana.tracking.kalman import KalmanSettings
from isana.types import Obstacle

__all__ = ["depth_sigma_m", "measurement_sigma_m", "measurement_sigmas_m"]


def depth_sigma_m(range_m: float) -> float:
    """Axial depth noise (one σ, metres) of a Kinect-class depth camera at ``range_m``."""
    z = max(float(range_m), 0.4)
    return 0.0012 + 0.0019 * (z - 0.4) ** 2


def measurement_sigma_m(obstacle: Obstacle, settings: KalmanSettings | None = None) -> float:
    """One σ (metres) of an obstacle's footprint centre and size: infinite when it is truncated."""
    if obstacle.truncated:
        return math.inf
    base = (settings or KalmanSettings()).position_m
    return math.hypot(base, depth_sigma_m(obstacle.range_m))


def measurement_sigmas_m(obstacles: Iterable[Obstacle],
                         settings: KalmanSettings | None = None) -> list[float]:
    """:func:`measurement_sigma_m` of every obstacle, in order (``Tracker.update(noise_m=...)``)."""
    return [measurement_sigma_m(o, settings) for o in obstacles]
