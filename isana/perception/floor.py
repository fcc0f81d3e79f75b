"""Floor refinement: correct small errors of camera height, pitch and roll from the floor itself.

After de-skewing with the pose's roll and pitch and the set camera height, floor points sit near
height 0. Walking changes the camera height by a few centimetres and a pose's tilt is off by a
degree or two, which at 5 m lifts the floor by 10 cm or more and would turn it into obstacles.
So the points near height 0 are fitted with a plane ``y = a·x + b·z + c`` (least squares, twice,
the second time on a narrower band) and, when the fit is well supported and small, subtracted.
Large corrections are refused: a big low table top must not become the floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "FloorFit",
    "fit_floor",
]


@dataclass(frozen=True, slots=True)
class FloorFit:
    """A floor plane ``height = slope_x·x + slope_z·z + offset_m`` in the de-skewed frame."""

    slope_x: float = 0.0
    slope_z: float = 0.0
    offset_m: float = 0.0
    n_points: int = 0
    applied: bool = False

    @property
    def tilt_error_deg(self) -> float:
        """How far (degrees) the fitted floor is from level."""
        return math.degrees(math.atan(math.hypot(self.slope_x, self.slope_z)))


NO_FLOOR = FloorFit()


def _plane(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> tuple[float, float, float] | None:
    design = np.column_stack([x, z, np.ones_like(x)])
    normal = design.T @ design
    if abs(np.linalg.det(normal)) < 1e-9 * max(1.0, float(np.trace(normal))) ** 3:
        return None
    a, b, c = np.linalg.solve(normal, design.T @ y)
    return float(a), float(b), float(c)


def fit_floor(x: np.ndarray, y: np.ndarray, z: np.ndarray, *, band_m: float, max_tilt_deg: float,
              max_offset_m: float, min_points: int = 150) -> FloorFit:
    """The floor plane among user-frame points (metres, 1-D arrays), or an unapplied fit.

    Points within ``band_m`` of height 0 are the candidates. The fit is applied only with at
    least ``min_points`` supporting points spread over 0.5 m forward and 0.3 m sideways, a tilt
    of at most ``max_tilt_deg`` and an offset of at most ``max_offset_m``.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    sel = np.abs(y) < band_m
    if int(sel.sum()) < min_points:
        return FloorFit(n_points=int(sel.sum()))
    plane = _plane(x[sel], y[sel], z[sel])
    for narrow in (0.5, 0.25):
        if plane is None:
            return FloorFit(n_points=int(sel.sum()))
        a, b, c = plane
        sel = np.abs(y - (a * x + b * z + c)) < band_m * narrow
        if int(sel.sum()) < min_points:
            return FloorFit(n_points=int(sel.sum()))
        plane = _plane(x[sel], y[sel], z[sel])
    if plane is None:
        return FloorFit(n_points=int(sel.sum()))
    a, b, c = plane
    n = int(sel.sum())
    xs, zs = x[sel], z[sel]
    spread_ok = float(np.ptp(zs)) >= 0.5 and float(np.ptp(xs)) >= 0.3
    small = (math.degrees(math.atan(math.hypot(a, b))) <= max_tilt_deg and abs(c) <= max_offset_m)
    return FloorFit(a, b, c, n, applied=spread_ok and small)
