"""Floor refinement: correct small errors of camera height, pitch and roll from the floor itself.

After de-skewing with the pose's roll and pitch and the set camera height, floor points sit near
height 0. Walking changes the camera height by a few centimetres and a pose's tilt is off by a
degree or two, which at 5 m lifts the floor by 10 cm or more and would turn it into obstacles.
So the points near height 0 are fitted with a plane ``y = a·x + b·z + c`` (RANSAC among nearly
level planes, then least squares on its inliers) and, when the fit is well supported and small,
subtracted.
Large corrections are refused: a big low table top must not become the floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from isana.types import Intrinsics

__all__ = [
    "FloorFit",
    "LevelledPose",
    "estimate_world_up",
    "fit_floor",
    "floor_level_m",
    "level_sequence",
    "surface_normals",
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
_COLUMN_M = 0.2  # floor cells with something standing in them are not used for the fit


def _plane(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> tuple[float, float, float] | None:
    design = np.column_stack([x, z, np.ones_like(x)])
    normal = design.T @ design
    (p, q, r), (_, t, u), (_, _, w) = normal.tolist()  # symmetric 3×3
    det = p * (t * w - u * u) - q * (q * w - u * r) + r * (q * u - t * r)
    if abs(det) < 1e-9 * max(1.0, p + t + w) ** 3:
        return None
    a, b, c = np.linalg.solve(normal, design.T @ y)
    return float(a), float(b), float(c)


def _dense_cells(x: np.ndarray, z: np.ndarray, cell_m: float) -> np.ndarray:
    """Dense cell numbers (0..n-1 over the points' bounding box) of (x, z) points in square cells.

    Same grouping as hashing the cell coordinates through ``np.unique``, without its sort.
    """
    ix = np.floor(x / cell_m).astype(np.int64)
    iz = np.floor(z / cell_m).astype(np.int64)
    ix -= ix.min()
    iz -= iz.min()
    return ix * (int(iz.max()) + 1) + iz


def fit_floor(x: np.ndarray, y: np.ndarray, z: np.ndarray, *, band_m: float, max_tilt_deg: float,
              max_offset_m: float, min_points: int = 150, inlier_m: float = 0.03,
              trials: int = 64) -> FloorFit:
    """The floor plane among user-frame points (metres, 1-D arrays), or an unapplied fit.

    Points within ``band_m`` of height 0 are the candidates, except in 0.2 m cells where
    something stands (points just above the band: the feet of walls, cabinets, chair legs);
    the plane is found by RANSAC (``trials`` planes through three
    candidates, tilted at most ``max_tilt_deg``; the one whose points within ``inlier_m`` cover
    the most floor area)
    and then fitted by least squares to its inliers. The random draws use a fixed seed: the
    same points give the same floor. The fit is applied only with at least ``min_points``
    inliers spread over an area (0.5 m forward, 0.3 m sideways and 0.1 m standard deviation
    across their main direction, which the foot of a wall seen alone never has) and an offset
    of at most ``max_offset_m``.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    sel = np.abs(y) < band_m
    # The foot of a wall, a cabinet or a chair leg lies in the band too; its (x, z) cell also
    # holds points just above the band. Keep only cells with nothing standing in them.
    if sel.any():
        cell = _dense_cells(x, z, _COLUMN_M)
        standing = (y >= band_m) & (y < band_m + 0.5)
        tall = np.bincount(cell[standing], minlength=int(cell.max()) + 1) > 0
        sel &= ~tall[cell]
    n_band = int(sel.sum())
    if n_band < min_points:
        return FloorFit(n_points=n_band)
    pts = np.column_stack([x[sel], y[sel], z[sel]])
    rng = np.random.default_rng(0)
    tri = pts[rng.integers(0, len(pts), size=(trials, 3))]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    ny = normal[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        a = -normal[:, 0] / ny
        b = -normal[:, 2] / ny
        c = np.einsum("ij,ij->i", normal, tri[:, 0]) / ny
    max_slope = math.tan(math.radians(max_tilt_deg))
    ok = np.isfinite(a) & np.isfinite(b) & (np.hypot(a, b) <= max_slope)
    if not ok.any():
        return FloorFit(n_points=n_band)
    a, b, c = a[ok], b[ok], c[ok]
    residual = np.abs(pts[:, 1][None, :] - (a[:, None] * pts[:, 0] + b[:, None] * pts[:, 2] + c[:, None]))
    # Score a plane by the floor area its inliers cover (0.25 m cells), not by their number: the
    # foot of a wall packs many points into a line of cells, a floor spreads them out.
    cell = _dense_cells(pts[:, 0], pts[:, 2], 0.25)
    n_cells = int(cell.max()) + 1
    trial, point = np.nonzero(residual < inlier_m)
    hit = np.zeros((len(a), n_cells), dtype=bool)  # (plane, cell) covered by an inlier
    hit[trial, cell[point]] = True
    area = hit.sum(axis=1)
    count = (residual < inlier_m).sum(axis=1)
    best = int(np.lexsort((count, area))[-1])  # most cells, then most points
    plane: tuple[float, float, float] | None = (float(a[best]), float(b[best]), float(c[best]))
    inliers = residual[best] < inlier_m
    for _ in range(2):
        if plane is None or int(inliers.sum()) < min_points:
            return FloorFit(n_points=int(inliers.sum()))
        plane = _plane(pts[inliers, 0], pts[inliers, 1], pts[inliers, 2])
        if plane is None:
            return FloorFit(n_points=int(inliers.sum()))
        pa, pb, pc = plane
        inliers = np.abs(pts[:, 1] - (pa * pts[:, 0] + pb * pts[:, 2] + pc)) < inlier_m
    pa, pb, pc = plane  # type: ignore[misc]
    n = int(inliers.sum())
    if n < min_points:
        return FloorFit(n_points=n)
    xs, zs = pts[inliers, 0], pts[inliers, 2]
    # A floor covers an area; the feet of a wall, seen alone, only a line (its (x, z) spread is
    # thin across its length): a plane through them is not the floor.
    spread = np.linalg.eigvalsh(np.cov(np.vstack([xs, zs])))
    spread_ok = (float(np.ptp(zs)) >= 0.5 and float(np.ptp(xs)) >= 0.3
                 and math.sqrt(max(float(spread[0]), 0.0)) >= 0.1)
    small = math.hypot(pa, pb) <= max_slope and abs(pc) <= max_offset_m
    return FloorFit(pa, pb, pc, n, applied=spread_ok and small)


# Levelling a posed sequence whose world frame is not gravity aligned (7-Scenes, KinectFusion and
# most SLAM maps start from the first camera's axes). Floors and table tops share one normal,
# the world's up; walls and cabinet fronts are perpendicular to it. Given a rough prior (within
# 45°, e.g. the first camera's "image up"), the up cluster of surface normals is unambiguous.


def surface_normals(depth_m: np.ndarray, intrinsics: Intrinsics,
                    stride: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """(points, unit normals), both (n, 3) in the optical frame, from a float depth image in
    metres sampled every ``stride`` pixels; normals face the camera, depth edges are skipped."""
    h, w = depth_m.shape
    fx, fy, cx, cy = intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy
    v, u = np.mgrid[0:h:stride, 0:w:stride]
    z = depth_m[::stride, ::stride].astype(np.float64)
    pts = np.stack([(u - cx) / fx * z, (v - cy) / fy * z, z], axis=-1)
    right = pts[:-1, 1:] - pts[:-1, :-1]
    down = pts[1:, :-1] - pts[:-1, :-1]
    normal = np.cross(right, down)
    base = pts[:-1, :-1]
    zz = z[:-1, :-1]
    ok = (zz > 0) & (z[:-1, 1:] > 0) & (z[1:, :-1] > 0)
    ok &= (np.abs(right[..., 2]) < 0.05 * zz) & (np.abs(down[..., 2]) < 0.05 * zz)
    norm = np.linalg.norm(normal, axis=-1)
    ok &= norm > 1e-12
    n = normal[ok] / norm[ok][:, None]
    p = base[ok]
    flip = np.einsum("ij,ij->i", n, p) > 0
    n[flip] *= -1
    return p, n


def estimate_world_up(normals_world: np.ndarray, prior_up: np.ndarray | tuple[float, float, float], *,
                      max_prior_angle_deg: float = 45.0, tolerance_deg: float = 10.0) -> np.ndarray:
    """The world's up (unit vector) as the dominant surface normal within ``max_prior_angle_deg``
    of ``prior_up``, refined on the normals within ``tolerance_deg`` of it.

    Raises ValueError when no normal is near the prior.
    """
    n = np.asarray(normals_world, dtype=np.float64)
    prior = np.asarray(prior_up, dtype=np.float64)
    prior = prior / np.linalg.norm(prior)
    up = prior
    for limit in (max_prior_angle_deg, 2 * tolerance_deg, tolerance_deg):
        near = n[n @ up > math.cos(math.radians(limit))]
        if len(near) < 10:
            raise ValueError(f"no surface faces within {limit:g}° of the prior up {tuple(prior.round(3))}")
        scatter = near.T @ near
        _, vectors = np.linalg.eigh(scatter)
        up = vectors[:, -1] if vectors[:, -1] @ prior > 0 else -vectors[:, -1]
    return up


def floor_level_m(points_world: np.ndarray, normals_world: np.ndarray, up: np.ndarray, *,
                  tolerance_deg: float = 10.0, bin_m: float = 0.02, min_share: float = 0.05) -> float:
    """Height (along ``up``) of the lowest horizontal surface holding at least ``min_share`` of
    the horizontal points: the floor, not a table top."""
    up = np.asarray(up, dtype=np.float64)
    flat = np.asarray(normals_world) @ up > math.cos(math.radians(tolerance_deg))
    heights = np.asarray(points_world)[flat] @ up
    if heights.size == 0:
        raise ValueError("no horizontal surface seen")
    lo = float(heights.min())
    counts = np.bincount(((heights - lo) / bin_m).astype(int))
    smooth = np.convolve(counts, np.ones(3), mode="same")
    need = min_share * heights.size
    for i in range(len(smooth)):
        if smooth[i] >= need and smooth[i] == smooth[max(0, i - 2):i + 3].max():
            sel = np.abs(heights - (lo + (i + 0.5) * bin_m)) < 1.5 * bin_m
            return float(np.median(heights[sel]))
    return float(lo + (int(np.argmax(smooth)) + 0.5) * bin_m)


@dataclass(frozen=True, slots=True)
class LevelledPose:
    """Roll, pitch (down > 0) and camera height of one posed frame, once levelled."""

    roll_rad: float
    pitch_rad: float
    camera_height_m: float


def level_sequence(depths_m: list[np.ndarray], world_from_camera: list[np.ndarray], intrinsics: Intrinsics,
                   prior_up_world: np.ndarray | None = None) -> tuple[np.ndarray, list[LevelledPose]]:
    """The world's up and each frame's roll, pitch and height for a posed depth sequence.

    ``world_from_camera`` are 4×4 camera-to-world poses (optical frame) whose world need not
    be gravity aligned; ``prior_up_world`` defaults to the first camera's image up (-y),
    which is right to within 45° for a hand-held or worn camera. Floor and table normals
    give the up; the lowest well-filled horizontal level gives the floor.
    """
    from isana.perception.deskew import tilt_from_up_vector

    if not depths_m or len(depths_m) != len(world_from_camera):
        raise ValueError("level_sequence needs as many poses as depth frames, at least one")
    points, normals = [], []
    for depth, pose in zip(depths_m, world_from_camera):
        p, n = surface_normals(depth, intrinsics)
        rot, t = np.asarray(pose)[:3, :3], np.asarray(pose)[:3, 3]
        points.append(p @ rot.T + t)
        normals.append(n @ rot.T)
    all_points, all_normals = np.concatenate(points), np.concatenate(normals)
    prior = (np.asarray(world_from_camera[0])[:3, :3] @ np.array([0.0, -1.0, 0.0])
             if prior_up_world is None else np.asarray(prior_up_world, dtype=float))
    up = estimate_world_up(all_normals, prior)
    floor = floor_level_m(all_points, all_normals, up)
    levelled = []
    for pose in world_from_camera:
        rot, t = np.asarray(pose)[:3, :3], np.asarray(pose)[:3, 3]
        roll, pitch = tilt_from_up_vector(rot.T @ up)
        levelled.append(LevelledPose(roll, pitch, float(up @ t - floor)))
    return up, levelled
