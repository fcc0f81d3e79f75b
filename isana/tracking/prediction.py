"""Where a tracked obstacle will be at a horizon, with its 2-D position uncertainty.

The planner asks "will this person cross my route in the next 3 s?": a
:class:`PredictedTrack` carries the predicted centre, velocity and the 2×2 position covariance,
and answers with a covariance ellipse (:meth:`PredictedTrack.ellipse`), a Mahalanobis distance
(:meth:`PredictedTrack.mahalanobis_m`), a point-in-ellipse test (:meth:`PredictedTrack.contains`)
or a route test (:meth:`PredictedTrack.intersects_polyline`);
:meth:`isana.tracking.tracker.Tracker.tracks_crossing` runs the route test over a horizon.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

__all__ = ["CovarianceEllipse", "PredictedTrack", "chi2_2dof_quantile", "ellipse_from_covariance"]


def chi2_2dof_quantile(confidence: float) -> float:
    """The χ² quantile with 2 degrees of freedom: ``-2 ln(1 - confidence)`` (exact for 2 dof)."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence {confidence!r}: must be strictly between 0 and 1")
    return -2.0 * math.log1p(-confidence)


@dataclass(frozen=True, slots=True)
class CovarianceEllipse:
    """An ellipse around a predicted centre: semi-axes in metres, major axis angle from +x (CCW)."""

    semi_major_m: float
    semi_minor_m: float
    angle_rad: float
    confidence: float


def ellipse_from_covariance(
    var_x_m2: float, cov_xy_m2: float, var_y_m2: float, confidence: float = 0.95
) -> CovarianceEllipse:
    """The ``confidence`` ellipse of a 2-D Gaussian with the given covariance (closed-form eigen)."""
    k2 = chi2_2dof_quantile(confidence)
    half_trace = 0.5 * (var_x_m2 + var_y_m2)
    root = math.hypot(0.5 * (var_x_m2 - var_y_m2), cov_xy_m2)
    major = max(half_trace + root, 0.0)
    minor = max(half_trace - root, 0.0)
    angle = 0.5 * math.atan2(2.0 * cov_xy_m2, var_x_m2 - var_y_m2)
    return CovarianceEllipse(math.sqrt(k2 * major), math.sqrt(k2 * minor), angle, confidence)


@dataclass(frozen=True, slots=True)
class PredictedTrack:
    """A track propagated ``horizon_s`` past its last update (constant velocity, growing covariance)."""

    track_id: int
    confirmed: bool
    horizon_s: float
    x_m: float
    y_m: float
    vx_mps: float
    vy_mps: float
    width_m: float
    length_m: float
    var_x_m2: float
    cov_xy_m2: float
    var_y_m2: float
    stamp_ns: int = 0

    def ellipse(self, confidence: float = 0.95) -> CovarianceEllipse:
        """The position covariance ellipse holding the obstacle's centre with ``confidence``."""
        return ellipse_from_covariance(self.var_x_m2, self.cov_xy_m2, self.var_y_m2, confidence)

    def mahalanobis_m(self, x_m: float, y_m: float) -> float:
        """Distance of a point from the predicted centre in standard deviations (Mahalanobis)."""
        dx, dy = x_m - self.x_m, y_m - self.y_m
        det = self.var_x_m2 * self.var_y_m2 - self.cov_xy_m2 * self.cov_xy_m2
        if det <= 0.0:
            return 0.0 if dx == 0.0 and dy == 0.0 else math.inf
        d2 = (self.var_y_m2 * dx * dx - 2.0 * self.cov_xy_m2 * dx * dy + self.var_x_m2 * dy * dy) / det
        return math.sqrt(max(d2, 0.0))

    def contains(self, x_m: float, y_m: float, confidence: float = 0.95, margin_m: float = 0.0) -> bool:
        """Whether a point lies in the ``confidence`` ellipse grown by ``margin_m`` (e.g. a body radius)."""
        ell = self.ellipse(confidence)
        dx, dy = x_m - self.x_m, y_m - self.y_m
        c, s = math.cos(ell.angle_rad), math.sin(ell.angle_rad)
        u, v = dx * c + dy * s, -dx * s + dy * c
        a, b = ell.semi_major_m + margin_m, ell.semi_minor_m + margin_m
        if a <= 0.0 or b <= 0.0:
            return u == 0.0 and v == 0.0
        return (u / a) ** 2 + (v / b) ** 2 <= 1.0

    def intersects_polyline(
        self, points_xy: Sequence[tuple[float, float]], confidence: float = 0.95, margin_m: float = 0.0
    ) -> bool:
        """Whether a route (map points in order) passes through the ellipse grown by ``margin_m``.

        The ellipse is mapped onto the unit circle (rotate, then scale by the grown semi-axes), which
        keeps segments straight; the route touches it when a segment comes within 1 of the origin.
        """
        if not points_xy:
            return False
        ell = self.ellipse(confidence)
        a, b = ell.semi_major_m + margin_m, ell.semi_minor_m + margin_m
        c, s = math.cos(ell.angle_rad), math.sin(ell.angle_rad)
        if a <= 0.0 or b <= 0.0:  # a point: does the route pass through the centre itself?
            a = b = 1e-9
        unit = []
        for x_m, y_m in points_xy:
            dx, dy = x_m - self.x_m, y_m - self.y_m
            unit.append(((dx * c + dy * s) / a, (-dx * s + dy * c) / b))
        if len(unit) == 1:
            u, v = unit[0]
            return u * u + v * v <= 1.0
        for (px, py), (qx, qy) in pairwise(unit):
            dx, dy = qx - px, qy - py
            length2 = dx * dx + dy * dy
            t = 0.0 if length2 == 0.0 else min(1.0, max(0.0, -(px * dx + py * dy) / length2))
            cx, cy = px + t * dx, py + t * dy
            if cx * cx + cy * cy <= 1.0:
                return True
        return False
