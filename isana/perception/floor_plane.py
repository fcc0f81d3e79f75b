"""The floor plane from the depth itself: camera height, tilt and roll per frame (issue 19).

A worn or hand-held camera is never exactly at the assumed height and tilt, and on real frames
a wrong tilt of a few degrees lifts the floor into an obstacle. So each frame's floor is found
in the optical frame before anything is levelled, with the given pose (``--tilt-down-deg``,
``--camera-height-m``, a bag's roll and pitch) only as a prior:

1. a coarse point grid (every 8th pixel) and each grid point's surface normal over a 16-pixel
   baseline; points whose normal lies within ``search_deg`` of the prior's up are horizontal;
2. the up is the dominant direction of those normals (an eigenvector, refined in shrinking
   cones); floors and table tops share it, walls are perpendicular to it;
3. a Hough-style vote of the horizontal points' distances below the camera along that up (2 cm
   bins): the floor is the **lowest** level that holds a fair share of them, not a table top;
4. least squares on the points of that level gives the plane; it is accepted when it covers an
   area (several 0.25 m cells, spread both ways) at a plausible height.

:class:`FloorTracker` keeps one estimate per depth stream: the previous plane's correction to
its prior carries over to the next frame's prior (temporal smoothing, a small blend while the
estimate is steady), and a frame without a visible floor keeps the last good plane and says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from isana.perception.deskew import camera_to_user_rotation, tilt_from_up_vector

__all__ = [
    "FloorPlane",
    "FloorTracker",
    "estimate_floor_plane",
]

_BIN_M = 0.02
_CELL_M = 0.25
_VOTE_DEG = 2.0  # bin width of the normal-direction vote
_WIDE_CELLS = 40  # a floor patch this many 0.25 m cells wide is weighed fully



@dataclass(frozen=True, slots=True)
class FloorPlane:
    """A floor ``up · p = -height_m`` in the camera's optical frame (``up`` unit, against gravity).

    ``seen``: estimated from this frame (False: the last good plane or the prior kept).
    ``n_points``: the grid points that support it; ``area_cells``: 0.25 m cells they cover.
    """

    up_x: float
    up_y: float
    up_z: float
    height_m: float
    seen: bool = False
    n_points: int = 0
    area_cells: int = 0

    @property
    def up(self) -> np.ndarray:
        """The unit up vector in the optical frame."""
        return np.array([self.up_x, self.up_y, self.up_z])

    @property
    def roll_pitch_rad(self) -> tuple[float, float]:
        """(roll, pitch) with the conventions of :mod:`isana.perception.deskew` (pitch > 0 = down)."""
        return tilt_from_up_vector(self.up)

    @classmethod
    def from_pose(cls, roll_rad: float, pitch_rad: float, height_m: float) -> FloorPlane:
        """The plane a camera at this roll, pitch and height would see (not seen)."""
        up = camera_to_user_rotation(roll_rad, pitch_rad).T @ np.array([0.0, 1.0, 0.0])
        return cls(float(up[0]), float(up[1]), float(up[2]), float(height_m))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` over the last axis (np.cross's axis handling costs more than the product here)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _grid_normals(points: np.ndarray, k: int = 2) -> np.ndarray:
    """Unit normals (facing the camera) of an (h, w, 3) point grid over a ±k baseline; NaN where unknown."""
    h, w, _ = points.shape
    normals = np.full_like(points, np.nan)
    if h <= 2 * k or w <= 2 * k:
        return normals
    right = points[k:-k, 2 * k:] - points[k:-k, :-2 * k]
    down = points[2 * k:, k:-k] - points[:-2 * k, k:-k]
    z = points[k:-k, k:-k, 2]
    ok = (z > 0) & (points[k:-k, 2 * k:, 2] > 0) & (points[k:-k, :-2 * k, 2] > 0)
    ok &= (points[2 * k:, k:-k, 2] > 0) & (points[:-2 * k, k:-k, 2] > 0)
    # No normal across a depth edge. On a plane the inverse depth is affine in the pixel, so the
    # centre's is the mean of its two neighbours' (however steeply a floor recedes); an edge
    # between them breaks that.
    with np.errstate(divide="ignore"):
        inv = np.where(points[..., 2] > 0, 1.0 / points[..., 2], 0.0)
    centre = inv[k:-k, k:-k]
    ok &= np.abs(inv[k:-k, 2 * k:] + inv[k:-k, :-2 * k] - 2 * centre) < 0.1 * centre
    ok &= np.abs(inv[2 * k:, k:-k] + inv[:-2 * k, k:-k] - 2 * centre) < 0.1 * centre
    n = _cross(right, down)
    norm = np.sqrt(np.einsum("ijk,ijk->ij", n, n))
    ok &= norm > 1e-12
    with np.errstate(invalid="ignore", divide="ignore"):
        n = n / norm[..., None]
    facing = np.einsum("ijk,ijk->ij", n, points[k:-k, k:-k])
    n = np.where((facing > 0)[..., None], -n, n)
    normals[k:-k, k:-k] = np.where(ok[..., None], n, np.nan)
    return normals


def _dominant_up(normals: np.ndarray, prior_up: np.ndarray, search_deg: float) -> np.ndarray | None:
    """The most common normal direction within ``search_deg`` of the prior (a 2° Hough vote).

    The mode, not the mean: normals straddling the foot of a wall lean toward the wall, and a
    mean over the cone would tilt the floor toward them; the floor's own normals agree to a
    degree or two. The peak is refined on the normals within 6° and then 3° of it.
    """
    near = normals[normals @ prior_up > math.cos(math.radians(search_deg))]
    if len(near) < 12:
        return None
    e1 = _cross(prior_up, np.array([0.0, 0.0, 1.0] if abs(prior_up[2]) < 0.9 else [1.0, 0.0, 0.0]))
    e1 /= np.linalg.norm(e1)
    e2 = _cross(prior_up, e1)
    reach = math.sin(math.radians(search_deg))
    bins = max(4, round(2 * math.degrees(reach) / _VOTE_DEG))
    width = 2 * reach / bins
    ia = np.clip(((near @ e1 + reach) / width).astype(np.int64), 0, bins - 1)
    ib = np.clip(((near @ e2 + reach) / width).astype(np.int64), 0, bins - 1)
    votes = np.bincount(ia * bins + ib, minlength=bins * bins).reshape(bins, bins).astype(np.float64)
    edges_a = edges_b = -reach + width * np.arange(bins + 1)
    smooth = votes.copy()  # a 3×3 box sum, so a peak split over two bins still wins
    smooth[1:] += votes[:-1]
    smooth[:-1] += votes[1:]
    both = smooth.copy()
    both[:, 1:] += smooth[:, :-1]
    both[:, :-1] += smooth[:, 1:]
    i, j = np.unravel_index(int(np.argmax(both)), both.shape)
    a = 0.5 * (edges_a[i] + edges_a[i + 1])
    b = 0.5 * (edges_b[j] + edges_b[j + 1])
    up = prior_up * math.sqrt(max(0.0, 1.0 - a * a - b * b)) + a * e1 + b * e2
    for limit in (6.0, 3.0):
        close = near[near @ up > math.cos(math.radians(limit))]
        if len(close) < 12:
            return None
        _, vectors = np.linalg.eigh(close.T @ close)
        up = vectors[:, -1] if vectors[:, -1] @ up > 0 else -vectors[:, -1]
    return up


def _lowest_level(depths_m: np.ndarray, min_share: float, min_points: int) -> float | None:
    """The largest well-filled distance below the camera (a 2 cm Hough vote): the floor."""
    if depths_m.size < min_points:
        return None
    lo = float(depths_m.min())
    counts = np.bincount(((depths_m - lo) / _BIN_M).astype(np.int64))
    smooth = np.convolve(counts, np.ones(3), mode="same")
    need = max(min_points, min_share * depths_m.size)
    for i in range(len(smooth) - 1, -1, -1):
        if smooth[i] >= need and smooth[i] == smooth[max(0, i - 2):i + 3].max():
            return lo + (i + 0.5) * _BIN_M
    return None


def _fit_plane(points: np.ndarray) -> tuple[np.ndarray, float]:
    """(unit normal, offset) of the least-squares plane ``n·p = offset`` through (n, 3) points."""
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    normal = vt[-1]
    return normal, float(normal @ centre)


def estimate_floor_plane(points: np.ndarray, prior: FloorPlane, *, search_deg: float = 45.0,
                         min_height_m: float = 0.15, max_height_m: float = 3.0,
                         min_cells: int = 4) -> FloorPlane | None:
    """The floor in an (h, w, 3) optical-frame point grid (metres, z = 0 where invalid), or None.

    ``prior`` sets the cone (``search_deg``) in which the floor's normal may lie. None when no
    level surface big enough (``min_cells`` 0.25 m cells, spread over 0.5 m both ways) lies
    between ``min_height_m`` and ``max_height_m`` below the camera.
    """
    normals = _grid_normals(points)
    flat_n = normals.reshape(-1, 3)
    flat_p = points.reshape(-1, 3)
    good = np.isfinite(flat_n[:, 0])
    prior_up = prior.up / np.linalg.norm(prior.up)
    horizontal = good & (flat_n @ prior_up > math.cos(math.radians(search_deg)))
    up = _dominant_up(flat_n[horizontal], prior_up, search_deg)
    if up is None:
        return None
    below = -(flat_p @ up)  # distance below the camera along up, per point
    valid = flat_p[:, 2] > 0
    # Walls and cabinet fronts (a known, steep normal) do not vote; level surfaces and points
    # whose normal is unknown (noisy or textured floor, the image border) do.
    voters = valid & (~good | (flat_n @ up > math.cos(math.radians(30.0))))
    cand = voters & (below > min_height_m) & (below < max_height_m)
    height = _lowest_level(below[cand], min_share=0.01, min_points=25)
    if height is None:
        return None
    for tol in (0.04, 0.02):
        dist = flat_p @ up + height  # signed height above the plane
        band = voters & (np.abs(dist) < tol + 0.005 * flat_p[:, 2])
        # Least squares on the points with a level normal when there are enough: points of
        # unknown normal include the feet of walls, which would tilt the plane.
        level = band & good & (flat_n @ up > math.cos(math.radians(10.0)))
        inliers = level if int(level.sum()) >= 30 else band
        if int(inliers.sum()) < 20:
            return None
        normal, offset = _fit_plane(flat_p[inliers])
        if normal @ up < 0:
            normal, offset = -normal, -offset
        if normal @ up < math.cos(math.radians(8.0)):
            return None
        up, height = normal, -offset
    if not (min_height_m < height < max_height_m):
        return None
    # Area: the inliers' footprint on the plane in 0.25 m cells, and its extent both ways.
    side = _cross(up, np.array([0.0, 0.0, 1.0]))
    if np.linalg.norm(side) < 1e-6:
        side = _cross(up, np.array([1.0, 0.0, 0.0]))
    side /= np.linalg.norm(side)
    ahead = _cross(side, up)
    pts = flat_p[inliers]
    u, w = pts @ side, pts @ ahead
    cell_u = np.floor(u / _CELL_M).astype(np.int64)
    cells = np.unique(cell_u * 100003 + np.floor(w / _CELL_M).astype(np.int64))
    if cells.size < min_cells or float(np.ptp(u)) < 0.5 or float(np.ptp(w)) < 0.5:
        return None
    return FloorPlane(float(up[0]), float(up[1]), float(up[2]), float(height), True,
                      int(inliers.sum()), int(cells.size))


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    cos = float(a @ b) / float(np.linalg.norm(a) * np.linalg.norm(b))
    return math.degrees(math.acos(max(-1.0, min(1.0, cos))))


class FloorTracker:
    """One floor estimate per depth stream, smoothed over time with the previous plane as prior.

    ``update(points, prior)``: ``prior`` is the frame's given pose (settings, flags or the
    source's roll and pitch). The previous frame's correction to its own prior is applied to
    this prior first, so a fixed mount converges and a moving pose keeps its learned offset.
    """

    def __init__(self, *, search_deg: float = 45.0, blend: float = 0.5, steady_deg: float = 6.0,
                 steady_m: float = 0.12) -> None:
        self._search_deg = search_deg
        self._blend = blend
        self._steady_deg = steady_deg
        self._steady_m = steady_m
        self._correction: tuple[float, float, float] | None = None  # (d roll, d pitch, d height)
        self.last: FloorPlane | None = None

    def reset(self) -> None:
        """Forget the learned plane (a new sequence)."""
        self._correction = None
        self.last = None

    def _centre(self, prior: FloorPlane) -> FloorPlane:
        if self._correction is None:
            return prior
        roll, pitch = prior.roll_pitch_rad
        dr, dp, dh = self._correction
        return FloorPlane.from_pose(roll + dr, pitch + dp, max(0.05, prior.height_m + dh))

    def update(self, points: np.ndarray, prior: FloorPlane) -> FloorPlane:
        """This frame's floor: estimated and smoothed, or the last good one (``seen`` False)."""
        centre = self._centre(prior)
        found = estimate_floor_plane(points, centre, search_deg=self._search_deg)
        if found is None:
            kept = FloorPlane(centre.up_x, centre.up_y, centre.up_z, centre.height_m, False)
            self.last = kept
            return kept
        if self._correction is not None and (_angle_deg(found.up, centre.up) < self._steady_deg
                                             and abs(found.height_m - centre.height_m) < self._steady_m):
            # A small floor patch moves the estimate less than a wide one.
            w = self._blend * min(1.0, found.area_cells / _WIDE_CELLS)
            up = w * found.up + (1 - w) * centre.up
            up /= np.linalg.norm(up)
            height = w * found.height_m + (1 - w) * centre.height_m
            found = FloorPlane(float(up[0]), float(up[1]), float(up[2]), float(height), True,
                               found.n_points, found.area_cells)
        roll, pitch = found.roll_pitch_rad
        prior_roll, prior_pitch = prior.roll_pitch_rad
        self._correction = (roll - prior_roll, pitch - prior_pitch, found.height_m - prior.height_m)
        self.last = found
        return found
