"""Control-point alignment: the odometry / area-description frame onto the semantic map.

The paper (section 4.3, equations (1)–(6)) fits ``map = R · src + t`` to control points collected
by a sighted helper who stands at known map positions while the device reports its own pose.
:func:`align_points` solves that least-squares problem exactly (rigid, or similarity with
``allow_scale=True``), reports per-point residuals, the RMS and suspected outliers, and warns when
the points span too little of the floor for the rotation to be trusted.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from isana.errors import AlignmentError
from isana.types import Pose

__all__ = [
    "MERGE_TOL_M",
    "MIN_FLOOR_FRACTION",
    "MIN_SPREAD_M",
    "Alignment",
    "ControlPoint",
    "align_control_points",
    "align_points",
    "count_distinct_points",
]

#: points closer than this (metres) count as one point when checking that the set is usable
MERGE_TOL_M = 1e-3
#: below this RMS distance from the centroid (metres) the rotation is poorly determined: warn
MIN_SPREAD_M = 2.0
#: warn when the points' extent is below this share of the floor's larger side
MIN_FLOOR_FRACTION = 0.25
#: smallest residual (metres) ever flagged as an outlier by the robust rule
MIN_OUTLIER_M = 0.05
#: the robust rule flags residuals above this many noise sigmas (from the median residual)
OUTLIER_SIGMAS = 3.5
#: median of a Rayleigh distribution with sigma 1 (2-D Gaussian noise): sqrt(2 ln 2)
_RAYLEIGH_MEDIAN = math.sqrt(2.0 * math.log(2.0))


@dataclass(frozen=True, slots=True)
class ControlPoint:
    """One pair: where the device said it was (source frame) and where it really was (map)."""

    x_src: float
    y_src: float
    x_map: float
    y_map: float
    label: str = ""
    level: int | None = None


@dataclass(frozen=True, slots=True)
class Alignment:
    """``map = scale · R(theta) · src + t``, with the fit's quality.

    ``residuals_m`` are per point, in input order; ``outliers`` holds the indices of points whose
    residual is suspiciously large; ``spread_m`` is the RMS distance of the map points from their
    centroid (what the rotation's accuracy depends on); ``warnings`` are sentences for the user.
    """

    theta_rad: float
    tx_m: float
    ty_m: float
    scale: float = 1.0
    rms_m: float = 0.0
    n: int = 0
    residuals_m: tuple[float, ...] = ()
    outliers: tuple[int, ...] = ()
    spread_m: float = 0.0
    warnings: tuple[str, ...] = field(default=(), compare=False)

    @classmethod
    def identity(cls) -> Alignment:
        """The transform that leaves every point where it is."""
        return cls(0.0, 0.0, 0.0)

    @property
    def matrix(self) -> np.ndarray:
        """The 3×3 homogeneous matrix ``A`` of the paper's equation (3) (times ``scale``)."""
        c, s = math.cos(self.theta_rad) * self.scale, math.sin(self.theta_rad) * self.scale
        return np.array([[c, -s, self.tx_m], [s, c, self.ty_m], [0.0, 0.0, 1.0]])

    def apply(self, x: float, y: float) -> tuple[float, float]:
        """A source-frame point in the map frame."""
        c, s = math.cos(self.theta_rad) * self.scale, math.sin(self.theta_rad) * self.scale
        return (c * x - s * y + self.tx_m, s * x + c * y + self.ty_m)

    def apply_array(self, xy: np.ndarray) -> np.ndarray:
        """Source-frame points (N×2) in the map frame."""
        pts = np.asarray(xy, dtype=float)
        a = self.matrix
        out: np.ndarray = pts @ a[:2, :2].T + a[:2, 2]
        return out

    def apply_pose(self, pose: Pose) -> Pose:
        """A source-frame pose in the map frame: position transformed, yaw turned by theta."""
        x, y = self.apply(pose.x_m, pose.y_m)
        yaw = (pose.yaw_rad + self.theta_rad + math.pi) % (2.0 * math.pi) - math.pi
        return replace(pose, x_m=x, y_m=y, yaw_rad=yaw)

    def inverse(self) -> Alignment:
        """The transform from the map frame back to the source frame."""
        inv_scale = 1.0 / self.scale
        c, s = math.cos(-self.theta_rad) * inv_scale, math.sin(-self.theta_rad) * inv_scale
        tx = -(c * self.tx_m - s * self.ty_m)
        ty = -(s * self.tx_m + c * self.ty_m)
        return Alignment(-self.theta_rad, tx, ty, inv_scale)

    def as_dict(self) -> dict[str, Any]:
        """The JSON of ``isana align --json`` (CONTRACT.md keys first, then the extras)."""
        return {
            "theta_rad": self.theta_rad,
            "tx_m": self.tx_m,
            "ty_m": self.ty_m,
            "rms_m": self.rms_m,
            "n": self.n,
            "residuals_m": list(self.residuals_m),
            "scale": self.scale,
            "theta_deg": math.degrees(self.theta_rad),
            "outliers": list(self.outliers),
            "spread_m": self.spread_m,
            "warnings": list(self.warnings),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Alignment:
        """An alignment saved by :meth:`as_dict` (e.g. under a map file's ``"alignment"`` key)."""
        try:
            theta = float(data["theta_rad"])
            tx, ty = float(data["tx_m"]), float(data["ty_m"])
            scale = float(data.get("scale", 1.0))
        except (KeyError, TypeError, ValueError) as err:
            raise AlignmentError(f"alignment record {data!r}: expected numbers theta_rad, tx_m, ty_m "
                                 f"(and optionally scale); {err}") from None
        if not all(math.isfinite(v) for v in (theta, tx, ty, scale)) or scale <= 0:
            raise AlignmentError(f"alignment record {data!r}: values must be finite and scale > 0")
        residuals = tuple(float(r) for r in data.get("residuals_m", ()))
        return cls(theta, tx, ty, scale, float(data.get("rms_m", 0.0)), int(data.get("n", len(residuals))),
                   residuals, tuple(int(i) for i in data.get("outliers", ())),
                   float(data.get("spread_m", 0.0)), tuple(str(w) for w in data.get("warnings", ())))


def count_distinct_points(points: np.ndarray, tol_m: float = MERGE_TOL_M, limit: int | None = None) -> int:
    """How many points remain after merging points closer than ``tol_m`` (greedy, in order).

    Stops counting at ``limit`` (the check only needs to know whether there are two).
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    kept: list[np.ndarray] = []
    remaining = pts
    while len(remaining):
        first = remaining[0]
        kept.append(first)
        if limit is not None and len(kept) >= limit:
            break
        far = np.hypot(remaining[:, 0] - first[0], remaining[:, 1] - first[1]) >= tol_m
        remaining = remaining[far]
    return len(kept)


def _as_points(value: Sequence[Sequence[float]] | np.ndarray, what: str) -> np.ndarray:
    try:
        pts = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise AlignmentError(f"{what} points: expected numbers (N×2), found {type(value).__name__}") \
            from None
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise AlignmentError(f"{what} points: expected an N×2 array of (x, y), found shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(pts), axis=1))[0])
        raise AlignmentError(f"{what} point {bad}: coordinates must be finite numbers, "
                             f"found {pts[bad].tolist()}")
    return pts


def align_points(
    src: Sequence[Sequence[float]] | np.ndarray,
    dst: Sequence[Sequence[float]] | np.ndarray,
    *,
    allow_scale: bool = False,
    outlier_m: float | None = None,
    min_spread_m: float = MIN_SPREAD_M,
    floor_span_m: float | None = None,
) -> Alignment:
    """The least-squares transform ``dst ≈ scale · R(theta) · src + t`` (paper eq. (1)).

    Solved as the optimal rotation by SVD of the 2×2 cross-covariance of the centred point sets
    (Kabsch / Umeyama) with a reflection guard: ``R = V · diag(1, det(V Uᵀ)) · Uᵀ`` so that
    det R = +1 even for mirrored input, where a plain SVD would return a reflection.

    Why not the paper's linear form (eqs. (3)–(6))? It solves ``M x = b`` for four *independent*
    unknowns ``[cos θ, sin θ, tx, ty]``; nothing makes cos² + sin² = 1, so with noisy points it
    returns a similarity (a scaled rotation, scale √(a² + b²) ≠ 1), and re-normalising afterwards
    is no longer the minimiser of eq. (1) over rotations. The SVD form gives the exact constrained
    optimum in closed form, and the same decomposition yields the optimal scale when a source
    drifts in scale (``allow_scale=True``, Umeyama 1991).

    Any two distinct points fix a 2-D rotation, so collinear sets are valid. Raises
    :class:`AlignmentError` for mismatched or non-finite input and for fewer than two distinct
    points (after merging points closer than 1 mm) in either frame.

    ``outlier_m`` flags residuals above that many metres; by default a robust rule flags residuals
    above ``max(5 cm, 3.5 σ)`` with σ estimated from the median residual (only with 4+ points).
    ``floor_span_m`` (the floor's larger side) adds a warning when the map points cover less
    than a quarter of it: the rotation error grows with the distance from the points.
    """
    P, L = _checked_pairs(src, dst)
    R, scale, t = _fit_transform(P, L, allow_scale)
    theta = math.atan2(R[1, 0], R[0, 0])
    pred = scale * (P @ R.T) + t
    residuals = np.hypot(pred[:, 0] - L[:, 0], pred[:, 1] - L[:, 1])
    rms = float(math.sqrt(float(np.mean(residuals * residuals))))
    Lc = L - L.mean(axis=0)
    spread = float(math.sqrt(float(np.mean(np.sum(Lc * Lc, axis=1)))))
    outliers = _find_outliers(residuals, outlier_m)
    warnings = _fit_warnings(L, residuals, outliers, spread=spread, min_spread_m=min_spread_m,
                             floor_span_m=floor_span_m)
    return Alignment(
        theta_rad=theta,
        tx_m=float(t[0]),
        ty_m=float(t[1]),
        scale=scale,
        rms_m=rms,
        n=len(P),
        residuals_m=tuple(float(r) for r in residuals),
        outliers=outliers,
        spread_m=spread,
        warnings=tuple(warnings),
    )


def _checked_pairs(src: Sequence[Sequence[float]] | np.ndarray,
                   dst: Sequence[Sequence[float]] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Source and map points as N×2 arrays, one map point per source point, two distinct in each."""
    P = _as_points(src, "source")
    L = _as_points(dst, "map")
    if len(P) != len(L):
        raise AlignmentError(f"control points: {len(P)} source points but {len(L)} map points; "
                             "give one map point for each source point")
    for pts, frame in ((P, "source"), (L, "map")):
        distinct = count_distinct_points(pts, limit=2)
        if distinct < 2:
            raise AlignmentError(
                f"control points: {len(pts)} given but fewer than 2 distinct {frame} points "
                f"(points closer than {MERGE_TOL_M * 1000:g} mm are merged); record at least two "
                "points a few metres apart")
    return P, L


def _fit_transform(P: np.ndarray, L: np.ndarray, allow_scale: bool) -> tuple[np.ndarray, float, np.ndarray]:
    """Rotation matrix, scale and translation of the least-squares fit (Kabsch / Umeyama)."""
    p_bar = P.mean(axis=0)
    l_bar = L.mean(axis=0)
    Pc = P - p_bar
    Lc = L - l_bar
    H = Pc.T @ Lc  # 2×2 cross-covariance, sum of p̂ l̂ᵀ
    U, S, Vt = np.linalg.svd(H)
    d = 1.0 if np.linalg.det(Vt.T @ U.T) >= 0.0 else -1.0
    D = np.diag([1.0, d])
    R = Vt.T @ D @ U.T
    scale = 1.0
    if allow_scale:
        var_p = float(np.sum(Pc * Pc))
        scale = float(np.sum(S * np.diag(D)) / var_p)
        if not scale > 0.0:
            raise AlignmentError("control points: the best similarity has no positive scale; "
                                 "check that source and map points correspond")
    t = l_bar - scale * (R @ p_bar)
    return R, scale, t


def _fit_warnings(L: np.ndarray, residuals: np.ndarray, outliers: tuple[int, ...], *, spread: float,
                  min_spread_m: float, floor_span_m: float | None) -> list[str]:
    """Sentences for the user: points bunched together, covering little of the floor, or fitting badly."""
    warnings: list[str] = []
    if spread < min_spread_m:
        warnings.append(
            f"control points span only {spread:.2f} m around their centre (less than "
            f"{min_spread_m:g} m): the rotation may be poor far from them; add points across the floor")
    if floor_span_m is not None and floor_span_m > 0:
        span = float(np.max(np.ptp(L, axis=0)))
        if span < MIN_FLOOR_FRACTION * floor_span_m:
            warnings.append(
                f"control points cover {span:.1f} m of a {floor_span_m:.1f} m floor: positions far "
                "from them will be less accurate; add points at the far ends of the floor")
    if outliers:
        shown = ", ".join(f"{i + 1} ({residuals[i]:.2f} m)" for i in outliers[:5])
        warnings.append(f"control point(s) {shown} fit badly: check or re-record them")
    return warnings


def _find_outliers(residuals: np.ndarray, outlier_m: float | None) -> tuple[int, ...]:
    """Indices of residuals above the threshold (fixed, or robust from the median)."""
    if outlier_m is not None:
        return tuple(int(i) for i in np.flatnonzero(residuals > outlier_m))
    if len(residuals) < 4:
        return ()  # three points leave no redundancy to judge a point by the others
    sigma = float(np.median(residuals)) / _RAYLEIGH_MEDIAN
    threshold = max(MIN_OUTLIER_M, OUTLIER_SIGMAS * sigma)
    return tuple(int(i) for i in np.flatnonzero(residuals > threshold))


def align_control_points(points: Sequence[ControlPoint], *, allow_scale: bool = False,
                         outlier_m: float | None = None, floor_span_m: float | None = None) -> Alignment:
    """:func:`align_points` over :class:`ControlPoint` records."""
    if not points:
        raise AlignmentError("no control points; record at least two points a few metres apart")
    src = np.array([[p.x_src, p.y_src] for p in points], dtype=float)
    dst = np.array([[p.x_map, p.y_map] for p in points], dtype=float)
    return align_points(src, dst, allow_scale=allow_scale, outlier_m=outlier_m, floor_span_m=floor_span_m)
