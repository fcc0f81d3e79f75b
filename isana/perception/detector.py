"""Depth image → obstacles: the paper's section 5.1 in one pass over the pixels.

Per frame: back-project every pixel with the intrinsics, de-skew by roll and pitch into the
gravity-aligned user frame (x right, height up, z forward, origin on the floor under the
camera), refine the floor plane, count points per voxel, keep voxels with enough points,
project them onto the horizontal (top) and vertical (front) time-stamped maps, label the
top view's connected components into obstacle boxes and build the VFH of free directions.

Speed: the pixels are never turned into a point list. Each pixel's voxel index is computed
with a handful of whole-image float32 operations (the rotation is folded into two per-image
ray tables, the depth scale and voxel size into the coefficients), and one ``bincount``
makes the voxel grid; everything after that costs what the grid costs, not the point count.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import cv2
import numpy as np

from isana.errors import DepthError, UsageError
from isana.geometry import user_to_map
from isana.perception.components import BoxRules, OccupiedVoxels, label_obstacles
from isana.perception.deskew import camera_to_user_rotation
from isana.perception.floor import NO_FLOOR, FloorFit, fit_floor
from isana.perception.floor_plane import FloorPlane, FloorTracker
from isana.perception.occupancy import OccupancyMap, VoxelGrid
from isana.perception.rays import FLOOR_STRIDE as _FLOOR_STRIDE
from isana.perception.rays import Rays as _Rays
from isana.perception.rays import rays_for as _rays_for
from isana.perception.truncation import mark_truncated
from isana.perception.vfh import PolarHistogram, VfhModel
from isana.types import Intrinsics, Obstacle, Pose

__all__ = [
    "Detection",
    "DetectionSettings",
    "ObstacleDetector",
    "obstacles_in_map_frame",
]

_MAX_FLAT_BINS = 1 << 24  # voxel indices are exact in float32 below this


@dataclass(frozen=True, slots=True)
class DetectionSettings:
    """How depth becomes obstacles. Distances in metres, angles in degrees.

    Geometry:
        camera_height_m: height of the camera's optical centre above the floor.
        max_range_m: obstacles farther than this (planar distance) are ignored.
        min_range_m: points closer than this ahead of the camera (the wearer's own body,
            the cane) are ignored; must be above 0 (invalid pixels map to 0).
        max_height_m: points higher than this are overhead (ceilings, door lintels), not
            obstacles; a reported ``top_m`` never exceeds it.
        floor_clearance_m: points lower than this are floor; it is also the lowest
            obstacle height seen (a box resting on the floor reports ``bottom_m`` 0).
    Grid and denoise:
        voxel_m: edge of the cubic voxels and of the map cells. The paper: the cost is set
            by this granularity, not by the number of points. Layers start at the floor
            clearance, so pick sizes that put a layer boundary at ``head_low_m`` (0.05 or
            0.1 m with the default 0.1 m clearance); 0.2 m cells blur heights by 0.2 m.
        min_points_per_voxel: a voxel with fewer points is noise.
        min_obstacle_points, min_obstacle_voxels: a blob with fewer points or voxels is
            dropped (small-blob removal).
        split_gap_m: a vertical gap at least this tall splits one footprint into two
            obstacles (a sign hanging above a table).
        pixel_stride: use every n-th pixel in each direction (1 = all).
    Floor:
        estimate_floor: find each frame's floor plane in the depth (camera height, pitch and
            roll; see ``perception.floor_plane``), the given pose being only its prior.
        floor_search_deg: how far (degrees) the floor's normal may lie from the prior's up.
        refine_floor: fit the floor near height 0 and subtract it (see ``perception.floor``).
        floor_band_m, max_floor_tilt_deg, max_floor_offset_m: which points may be floor,
            and the largest correction accepted.
    Head level (a long cane misses it):
        head_low_m, head_high_m: nothing below ``head_low_m`` and something below
            ``head_high_m``.
    VFH:
        vfh_sector_deg: sector width (must divide 90).
        vfh_range_m: obstacles within this planar distance weigh on the histogram.
        user_radius_m: half the walker's width; obstacles are widened by it.
        vfh_threshold: a seen sector with at most this cost is free (0 = nothing within
            ``vfh_range_m`` comes within ``user_radius_m`` of that direction).
    """

    camera_height_m: float = 1.2
    max_range_m: float = 5.0
    min_range_m: float = 0.2
    max_height_m: float = 2.0
    floor_clearance_m: float = 0.1
    voxel_m: float = 0.1
    min_points_per_voxel: int = 4
    min_obstacle_points: int = 40
    min_obstacle_voxels: int = 2
    split_gap_m: float = 0.3
    pixel_stride: int = 1
    estimate_floor: bool = True
    floor_search_deg: float = 45.0
    refine_floor: bool = True
    floor_band_m: float = 0.15
    max_floor_tilt_deg: float = 4.0
    max_floor_offset_m: float = 0.25
    head_low_m: float = 1.0
    head_high_m: float = 2.0
    vfh_sector_deg: float = 5.0
    vfh_range_m: float = 3.0
    user_radius_m: float = 0.3
    vfh_threshold: float = 0.0

    def __post_init__(self) -> None:
        positive = ("camera_height_m", "max_range_m", "min_range_m", "voxel_m", "max_height_m", "vfh_range_m",
                    "vfh_sector_deg", "floor_band_m")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise UsageError(f"detection setting {name}={value!r}: must be a positive number")
        if not (math.isfinite(self.floor_search_deg) and 0 < self.floor_search_deg < 80):
            raise UsageError(f"detection setting floor_search_deg={self.floor_search_deg!r}: "
                             "must lie between 0 and 80 degrees")
        for name in ("floor_clearance_m", "split_gap_m", "user_radius_m",
                     "vfh_threshold", "max_floor_tilt_deg", "max_floor_offset_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise UsageError(f"detection setting {name}={value!r}: must be a number >= 0")
        if self.min_range_m >= self.max_range_m:
            raise UsageError(f"detection settings: min_range_m {self.min_range_m} must be below "
                             f"max_range_m {self.max_range_m}")
        if self.floor_clearance_m >= self.max_height_m:
            raise UsageError(f"detection settings: floor_clearance_m {self.floor_clearance_m} must be "
                             f"below max_height_m {self.max_height_m}")
        for name in ("min_points_per_voxel", "min_obstacle_points", "min_obstacle_voxels", "pixel_stride"):
            if int(getattr(self, name)) < 1:
                raise UsageError(f"detection setting {name}={getattr(self, name)!r}: must be at least 1")
        if abs(90.0 / self.vfh_sector_deg - round(90.0 / self.vfh_sector_deg)) > 1e-6:
            raise UsageError(f"detection setting vfh_sector_deg={self.vfh_sector_deg}: must divide 90")
        grid = self.grid
        if (grid.nz + 2) * (grid.nx + 2) * (grid.ny + 2) >= _MAX_FLAT_BINS:
            raise UsageError(f"detection settings: voxel_m={self.voxel_m} makes a grid of "
                             f"{grid.nz}×{grid.nx}×{grid.ny} voxels; use a coarser voxel or a shorter range")

    @property
    def grid(self) -> VoxelGrid:
        """The voxel grid these settings describe."""
        return VoxelGrid.covering(self.voxel_m, self.max_range_m, self.min_range_m,
                                  self.floor_clearance_m, self.max_height_m)


@dataclass(frozen=True, slots=True, eq=False)
class Detection:
    """What one depth frame shows: obstacles, free directions and the two TSMs.

    ``obstacles`` are nearest first, in the user frame. ``free_directions_deg`` are the
    centres of the free VFH sectors, left to right (positive = right of straight ahead).
    ``horizontal``/``vertical`` are the time-stamped top and front views: ``counts`` are the
    points per cell above the floor clearance before denoising, ``occupied`` the cells of the
    reported obstacles. ``valid_fraction`` is the share of pixels that held a depth at all;
    a frame with none is ``blank`` (nothing seen, so nothing free either).
    """

    stamp_ns: int
    obstacles: tuple[Obstacle, ...]
    free_directions_deg: tuple[float, ...]
    histogram: PolarHistogram
    horizontal: OccupancyMap
    vertical: OccupancyMap
    floor: FloorFit = NO_FLOOR
    valid_fraction: float = 0.0
    camera_height_m: float = 0.0
    roll_rad: float = 0.0
    pitch_rad: float = 0.0
    floor_plane: FloorPlane | None = None

    @property
    def floor_seen(self) -> bool:
        """True when this frame's own floor set the height and tilt (not a kept plane or the prior)."""
        return self.floor_plane is not None and self.floor_plane.seen

    @property
    def blank(self) -> bool:
        """True when no pixel held a usable depth."""
        return self.valid_fraction <= 0.0

    def as_json(self, frame: str | None = None) -> dict[str, Any]:
        """The ``isana detect`` record (CONTRACT.md) for this detection."""
        record: dict[str, Any] = {} if frame is None else {"frame": frame}
        record["obstacles"] = [
            {"x_m": o.x_m, "z_m": o.z_m, "width_m": o.width_m, "length_m": o.length_m,
             "bottom_m": o.bottom_m, "top_m": o.top_m, "head_level": o.head_level}
            for o in self.obstacles
        ]
        record["free_directions_deg"] = list(self.free_directions_deg)
        record["camera_height_m"] = round(self.camera_height_m, 3)
        record["tilt_down_deg"] = round(math.degrees(self.pitch_rad), 2)
        record["roll_deg"] = round(math.degrees(self.roll_rad), 2)
        record["floor_seen"] = self.floor_seen
        return record


def check_depth_array(depth: np.ndarray, intrinsics: Intrinsics, source: str = "depth image") -> None:
    """DepthError unless ``depth`` is a 2-D integer or float image of the intrinsics' size."""
    if not isinstance(depth, np.ndarray):
        raise DepthError(f"{source}: expected a numpy array, found {type(depth).__name__}")
    if depth.ndim != 2:
        shape = "×".join(str(s) for s in depth.shape)
        raise DepthError(f"{source}: expected a single-channel depth image, found an array of shape "
                         f"{shape}; pass one depth channel (16-bit millimetres or 32-bit float metres)")
    if depth.dtype.kind not in "uif" or depth.dtype == np.bool_:
        raise DepthError(f"{source}: depth of type {depth.dtype} is not a number image")
    height, width = depth.shape
    if (width, height) != (intrinsics.width_px, intrinsics.height_px):
        raise DepthError(f"{source}: image is {width}×{height} but the intrinsics are for "
                         f"{intrinsics.width_px}×{intrinsics.height_px}; use the camera's own intrinsics")


class ObstacleDetector:
    """Turns depth frames into :class:`Detection` values; keep one per depth stream.

    It caches ray tables and work buffers per image size, so it is cheap to call per frame
    but not safe to share between threads.
    """

    def __init__(self, settings: DetectionSettings | None = None) -> None:
        self._settings = settings or DetectionSettings()
        s = self._settings
        self._grid = s.grid
        g = self._grid
        self._rules = BoxRules(
            min_points=int(s.min_obstacle_points),
            min_voxels=int(s.min_obstacle_voxels),
            split_gap_layers=max(1, math.ceil(s.split_gap_m / s.voxel_m - 1e-9)),
            head_low_m=s.head_low_m,
            head_high_m=s.head_high_m,
        )
        xx, zz = np.meshgrid(g.x_centres_m(), g.z_centres_m())
        self._in_range = (np.hypot(xx, zz) <= s.max_range_m)[None, :, :]
        self._in_range_flat = self._in_range.ravel()
        self._vfh = VfhModel(cell_m=g.cell_m, x0_m=g.x0_m, z0_m=g.z0_m, nx=g.nx, nz=g.nz,
                             sector_deg=s.vfh_sector_deg, range_m=min(s.vfh_range_m, s.max_range_m),
                             radius_m=s.user_radius_m, threshold=s.vfh_threshold)
        half = round(90.0 / s.vfh_sector_deg)
        sector = np.floor(np.degrees(np.arctan2(xx, zz)) / s.vfh_sector_deg + 0.5).astype(int) + half
        self._cell_sector = np.where(self._in_range[0], sector, 2 * half + 1).ravel()
        self._n_sectors = 2 * half + 1
        self._rays: dict[tuple[Any, ...], _Rays] = {}
        self._floor = FloorTracker(search_deg=s.floor_search_deg)
        self._floor_camera: Intrinsics | None = None

    @property
    def settings(self) -> DetectionSettings:
        """The settings this detector was built with."""
        return self._settings

    @property
    def grid(self) -> VoxelGrid:
        """The voxel grid in use."""
        return self._grid

    def _rays_for(self, intrinsics: Intrinsics) -> _Rays:
        key = (intrinsics, self._settings.pixel_stride)
        rays = self._rays.get(key)
        if rays is None:
            if len(self._rays) > 8:
                self._rays.clear()
            rays = self._rays[key] = _rays_for(intrinsics, self._settings.pixel_stride)
        return rays

    def count_voxels(self, depth: np.ndarray, intrinsics: Intrinsics, *, depth_scale_m: float,
                     roll_rad: float = 0.0, pitch_rad: float = 0.0,
                     camera_height_m: float | None = None) -> tuple[np.ndarray, FloorFit, float]:
        """Points per cell, the floor fit and the valid-pixel share of one frame.

        The counts are ``[iy, iz, ix]`` with one padding cell on every side: padding rows and
        columns 0 and -1 along z and x hold points outside the grid, layer 0 the floor (below
        the clearance) and layer -1 what is overhead. The inner block is the voxel grid.
        """
        s = self._settings
        check_depth_array(depth, intrinsics)
        if not (math.isfinite(depth_scale_m) and depth_scale_m > 0):
            raise DepthError(f"depth scale {depth_scale_m!r} must be a positive number of metres per unit")
        for name, angle in (("roll_rad", roll_rad), ("pitch_rad", pitch_rad)):
            if not math.isfinite(angle):
                raise DepthError(f"camera {name} {angle!r} is not a finite angle")
        height_m = s.camera_height_m if camera_height_m is None else float(camera_height_m)
        if not (math.isfinite(height_m) and height_m > 0):
            raise DepthError(f"camera height {height_m!r} m must be a positive number")
        rays = self._rays_for(intrinsics)
        stride = s.pixel_stride
        img = depth[::stride, ::stride] if stride > 1 else depth
        d32, tmp, acc = rays.work
        if img.dtype.kind == "f":
            np.copyto(d32, img, casting="unsafe")
            np.nan_to_num(d32, copy=False, nan=0.0, posinf=0.0, neginf=0.0)
            np.clip(d32, 0.0, 1.0e4, out=d32)
            scale = 1.0
        else:
            np.copyto(d32, img, casting="unsafe")
            scale = float(depth_scale_m)
        rot = camera_to_user_rotation(roll_rad, pitch_rad)
        floor = NO_FLOOR
        if s.refine_floor:
            floor = self._fit_floor(d32, rays, rot, scale, height_m)
            if floor.applied:
                rot = rot.copy()
                rot[1] = rot[1] - floor.slope_x * rot[0] - floor.slope_z * rot[2]
                height_m -= floor.offset_m
        g = self._grid
        k = scale / g.cell_m
        # (row of the rotation, offset so that cell i of the grid is index i+1, cells, stride)
        sz, sy = g.nx + 2, (g.nz + 2) * (g.nx + 2)
        axes = ((1, (height_m - g.y0_m) / g.cell_m + 1.0, g.ny, sy),
                (2, -g.z0_m / g.cell_m + 1.0, g.nz, sz),
                (0, -g.x0_m / g.cell_m + 1.0, g.nx, 1))
        key = (*rot.ravel().tolist(), k)
        if key != rays.coeff_key:
            if not rays.coeffs:
                rays.coeffs = [np.empty_like(d32) for _ in range(3)]
            for (row, _, _, _), coeff in zip(axes, rays.coeffs):
                cv2.addWeighted(rays.a, rot[row, 0] * k, rays.b, rot[row, 1] * k, rot[row, 2] * k, dst=coeff)
            rays.coeff_key = key
        for i, ((_, offset, n, step), coeff) in enumerate(zip(axes, rays.coeffs)):
            cv2.multiply(d32, coeff, dst=tmp)
            np.add(tmp, offset, out=tmp)
            cv2.threshold(tmp, 1.0, 0.0, cv2.THRESH_TOZERO, dst=tmp)  # below the grid: padding 0
            cv2.threshold(tmp, n + 1.0, 0.0, cv2.THRESH_TRUNC, dst=tmp)  # above: padding n+1
            np.floor(tmp, out=tmp)
            if i == 0:
                np.multiply(tmp, float(step), out=acc)
            else:
                cv2.scaleAdd(tmp, float(step), acc, dst=acc)
        flat = acc.astype(np.intp).ravel()
        n_bins = (g.ny + 2) * (g.nz + 2) * (g.nx + 2)
        counts = np.bincount(flat, minlength=n_bins).reshape(g.ny + 2, g.nz + 2, g.nx + 2)
        # A zero (invalid) pixel maps to x = z = 0, height = the camera's: a padding bin before
        # min_range_m that no real point reaches. Its count is the number of invalid pixels.
        zero_bin = [min(max(int(np.floor(np.float32(offset))), 0), n + 1) for _, offset, n, _ in axes]
        zero_bin[1] = 0
        n_invalid = int(counts[tuple(zero_bin)])
        counts[tuple(zero_bin)] = 0
        n_valid = d32.size - n_invalid
        return counts, floor, n_valid / d32.size

    def _occupied_voxels(self, padded: np.ndarray) -> OccupiedVoxels:
        """The voxels with enough points inside the grid and the range, as a list."""
        g = self._grid
        flat = np.flatnonzero(padded.ravel() >= self._settings.min_points_per_voxel)
        iy, rest = np.divmod(flat, (g.nz + 2) * (g.nx + 2))
        iz, ix = np.divmod(rest, g.nx + 2)
        inside = (iy >= 1) & (iy <= g.ny) & (iz >= 1) & (iz <= g.nz) & (ix >= 1) & (ix <= g.nx)
        iy, iz, ix, flat = iy[inside] - 1, iz[inside] - 1, ix[inside] - 1, flat[inside]
        in_range = self._in_range_flat[iz * g.nx + ix]
        return OccupiedVoxels(iy[in_range], iz[in_range], ix[in_range], padded.ravel()[flat[in_range]])

    def _fit_floor(self, d32: np.ndarray, rays: _Rays, rot: np.ndarray, scale: float,
                   height_m: float) -> FloorFit:
        s = self._settings
        sub = d32[::_FLOOR_STRIDE, ::_FLOOR_STRIDE].astype(np.float64) * scale
        ok = (sub > 0) & (sub <= s.max_range_m * 1.5)
        dm, a, b = sub[ok], rays.floor_a[ok], rays.floor_b[ok]
        x = dm * (rot[0, 0] * a + rot[0, 1] * b + rot[0, 2])
        y = dm * (rot[1, 0] * a + rot[1, 1] * b + rot[1, 2]) + height_m
        z = dm * (rot[2, 0] * a + rot[2, 1] * b + rot[2, 2])
        near = z <= s.max_range_m
        return fit_floor(x[near], y[near], z[near], band_m=s.floor_band_m,
                         max_tilt_deg=s.max_floor_tilt_deg, max_offset_m=s.max_floor_offset_m,
                         min_points=max(30, 150 // (s.pixel_stride ** 2)))

    def reset_floor(self) -> None:
        """Forget the floor learned so far (the next frame is of another scene or camera)."""
        self._floor.reset()

    def estimate_floor(self, depth: np.ndarray, intrinsics: Intrinsics, *, depth_scale_m: float,
                       roll_rad: float, pitch_rad: float, camera_height_m: float) -> FloorPlane:
        """This frame's floor plane (``perception.floor_plane``), the given pose as its prior."""
        prior = FloorPlane.from_pose(roll_rad, pitch_rad, camera_height_m)
        if intrinsics != self._floor_camera:  # another camera: what was learned does not carry over
            self._floor.reset()
            self._floor_camera = intrinsics
        rays = self._rays_for(intrinsics)
        stride = self._settings.pixel_stride * _FLOOR_STRIDE
        sub = np.asarray(depth[::stride, ::stride], dtype=np.float64)
        if depth.dtype.kind == "f":
            sub = np.nan_to_num(sub, nan=0.0, posinf=0.0, neginf=0.0)
        else:
            sub = sub * depth_scale_m
        sub[(sub < 0) | (sub > 1.5 * self._settings.max_range_m)] = 0.0
        points = np.stack([rays.floor_a * sub, rays.floor_b * sub, sub], axis=-1)
        return self._floor.update(points, prior)

    def _checked_floor(self, depth: np.ndarray, intrinsics: Intrinsics, *, depth_scale_m: float,
                       roll_rad: float, pitch_rad: float, camera_height_m: float | None) -> FloorPlane:
        """:meth:`estimate_floor` for :meth:`detect`, once the image and the pose prior are checked."""
        check_depth_array(depth, intrinsics)
        height = self._settings.camera_height_m if camera_height_m is None else float(camera_height_m)
        if not (math.isfinite(depth_scale_m) and depth_scale_m > 0):
            raise DepthError(f"depth scale {depth_scale_m!r} must be a positive number of metres per unit")
        if not (math.isfinite(roll_rad) and math.isfinite(pitch_rad) and math.isfinite(height)
                and height > 0):
            raise DepthError(f"camera pose prior (roll {roll_rad!r}, pitch {pitch_rad!r} rad, "
                             f"height {height!r} m) must be finite, the height positive")
        return self.estimate_floor(depth, intrinsics, depth_scale_m=depth_scale_m, roll_rad=roll_rad,
                                   pitch_rad=pitch_rad, camera_height_m=height)

    def _seen_histogram(self, horizontal: OccupancyMap, walls: np.ndarray | None, per_column: np.ndarray,
                        fov: tuple[float, float]) -> PolarHistogram:
        """The VFH of the top view (known walls closing directions too), free only where seen."""
        g = self._grid
        seen_cells = per_column[1:-1, 1:-1].ravel() > 0
        seen = np.bincount(self._cell_sector[seen_cells], minlength=self._n_sectors + 1)[:self._n_sectors] > 0
        vfh_map = horizontal
        if walls is not None:
            vfh_map = replace(horizontal, occupied=horizontal.occupied | walls.reshape(g.nz, g.nx))
        histogram = self._vfh.histogram(vfh_map, fov)
        return replace(histogram, seen=histogram.seen & seen, free=histogram.free & seen)

    def detect(self, depth: np.ndarray, intrinsics: Intrinsics, *, depth_scale_m: float,
               roll_rad: float = 0.0, pitch_rad: float = 0.0, stamp_ns: int = 0,
               camera_height_m: float | None = None,
               known_top: np.ndarray | None = None) -> Detection:
        """Obstacles, free directions and TSMs of one depth image.

        ``depth``: 2-D, ``intrinsics.height_px × width_px``; unsigned integers times
        ``depth_scale_m`` (16UC1 millimetres: 0.001) or floats in metres (32FC1; the scale is
        then ignored). Zero, NaN, inf and anything beyond the range are ignored.
        ``pitch_rad`` > 0 = camera tilted **down** toward the floor; ``roll_rad`` > 0 = camera
        turned clockwise about its optical axis as the wearer sees it (right side lower); see
        :mod:`isana.perception.deskew`. ``camera_height_m`` overrides the setting for this frame.
        ``known_top``: optional bool (nz, nx) mask on the top-view grid (``self.grid``) of cells
        already known to be static structure (the map's walls and furniture seen from the
        pose); their voxels are not reported as obstacles (they still count for the VFH).
        Raises :class:`~isana.errors.DepthError` for an unusable image.
        """
        s = self._settings
        g = self._grid
        plane = None
        if s.estimate_floor:
            plane = self._checked_floor(depth, intrinsics, depth_scale_m=depth_scale_m, roll_rad=roll_rad,
                                        pitch_rad=pitch_rad, camera_height_m=camera_height_m)
            roll_rad, pitch_rad = plane.roll_pitch_rad
            camera_height_m = plane.height_m
        padded, floor, valid_fraction = self.count_voxels(
            depth, intrinsics, depth_scale_m=depth_scale_m, roll_rad=roll_rad, pitch_rad=pitch_rad,
            camera_height_m=camera_height_m)
        voxels = self._occupied_voxels(padded)
        walls = None
        if known_top is not None:  # known structure: not an obstacle, but it still closes directions
            known = np.asarray(known_top, dtype=bool).ravel()[voxels.iz * g.nx + voxels.ix]
            walls = np.bincount(voxels.iz[known] * g.nx + voxels.ix[known], minlength=g.nz * g.nx) > 0
            voxels = voxels.subset(~known)
        obstacles, kept = label_obstacles(voxels, g, self._rules, stamp_ns)
        # Raw maps: every point above the floor clearance, by column (top) and by layer (front).
        per_column = padded.sum(axis=0)  # (nz + 2, nx + 2), floor and overhead layers included
        top_counts = (per_column - padded[0] - padded[-1])[1:-1, 1:-1]
        front_counts = (padded.sum(axis=1) - padded[:, 0, :] - padded[:, -1, :])[1:-1, 1:-1]
        top_kept = np.bincount(voxels.iz[kept] * g.nx + voxels.ix[kept], minlength=g.nz * g.nx)
        front_kept = np.bincount(voxels.iy[kept] * g.nx + voxels.ix[kept], minlength=g.ny * g.nx)
        horizontal = OccupancyMap(stamp_ns, "horizontal", top_counts, top_kept.reshape(g.nz, g.nx) > 0,
                                  g.cell_m, g.x0_m, g.z0_m)
        vertical = OccupancyMap(stamp_ns, "vertical", front_counts, front_kept.reshape(g.ny, g.nx) > 0,
                                g.cell_m, g.x0_m, g.y0_m)
        rays = self._rays_for(intrinsics)
        rot = camera_to_user_rotation(roll_rad, pitch_rad)
        ray_x = rot[0, 0] * rays.border_a + rot[0, 1] * rays.border_b + rot[0, 2]
        ray_z = rot[2, 0] * rays.border_a + rot[2, 1] * rays.border_b + rot[2, 2]
        fov = self._vfh.field_of_view_deg(ray_x, ray_z)
        height_m = s.camera_height_m if camera_height_m is None else float(camera_height_m)
        ray_y = rot[1, 0] * rays.border_a + rot[1, 1] * rays.border_b + rot[1, 2]
        obstacles = mark_truncated(obstacles, fov, (ray_x, ray_y, ray_z), height_m=height_m,
                                   sector_deg=s.vfh_sector_deg, cell_m=s.voxel_m)
        histogram = self._seen_histogram(horizontal, walls, per_column, fov)
        return Detection(
            stamp_ns=stamp_ns,
            obstacles=tuple(obstacles),
            free_directions_deg=histogram.free_directions_deg,
            histogram=histogram,
            horizontal=horizontal,
            vertical=vertical,
            floor=floor,
            valid_fraction=valid_fraction,
            camera_height_m=height_m,
            roll_rad=roll_rad,
            pitch_rad=pitch_rad,
            floor_plane=plane,
        )


def obstacles_in_map_frame(obstacles: tuple[Obstacle, ...] | list[Obstacle],
                           pose: Pose) -> tuple[Obstacle, ...]:
    """The obstacles with ``map_x_m``/``map_y_m`` filled from the user's pose (footprint centres)."""
    placed = []
    for obstacle in obstacles:
        map_x, map_y = user_to_map(pose, obstacle.x_m, obstacle.z_m)
        placed.append(replace(obstacle, map_x_m=map_x, map_y_m=map_y))
    return tuple(placed)
