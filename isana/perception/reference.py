"""The plain numpy detector: float64 points, ``np.add.at`` voxel counts. Slow and obvious.

It computes the same voxel counts as :class:`~isana.perception.detector.ObstacleDetector`
the textbook way (a float64 point cloud, a rotation matrix product, boolean masks and an
unbuffered ``np.add.at``) and shares everything after the voxel grid. It exists as the
baseline the benchmark runs side by side and as the oracle the tests compare against.
"""

from __future__ import annotations

import numpy as np

from isana.perception.deskew import camera_to_user_rotation
from isana.perception.detector import DetectionSettings, ObstacleDetector, check_depth_array
from isana.perception.floor import NO_FLOOR, FloorFit, fit_floor
from isana.types import Intrinsics

__all__ = [
    "ReferenceDetector",
]


class ReferenceDetector(ObstacleDetector):
    """An :class:`ObstacleDetector` whose voxel counting is plain float64 numpy."""

    def __init__(self, settings: DetectionSettings | None = None) -> None:
        super().__init__(settings)

    def count_voxels(self, depth: np.ndarray, intrinsics: Intrinsics, *, depth_scale_m: float,
                     roll_rad: float = 0.0, pitch_rad: float = 0.0,
                     camera_height_m: float | None = None) -> tuple[np.ndarray, FloorFit, float]:
        """Same contract as the fast version, computed point by point."""
        check_depth_array(depth, intrinsics)
        s = self.settings
        g = self.grid
        height_m = s.camera_height_m if camera_height_m is None else float(camera_height_m)
        stride = s.pixel_stride
        img = depth[::stride, ::stride]
        if img.dtype.kind == "f":
            z = np.nan_to_num(img.astype(np.float64), nan=0.0, posinf=0.0, neginf=0.0)
            z = np.clip(z, 0.0, 1.0e4)
        else:
            z = img.astype(np.float64) * depth_scale_m
        v, u = np.mgrid[0:intrinsics.height_px:stride, 0:intrinsics.width_px:stride]
        valid = z > 0
        points = np.stack([(u - intrinsics.cx) / intrinsics.fx * z,
                           (v - intrinsics.cy) / intrinsics.fy * z, z], axis=-1)[valid]
        rot = camera_to_user_rotation(roll_rad, pitch_rad)
        user = points @ rot.T
        user[:, 1] += height_m
        floor = NO_FLOOR
        if s.refine_floor and len(user):  # on the same every-8th-pixel sample as the fast path
            sample = np.zeros(z.shape, dtype=bool)
            sample[::8, ::8] = True
            sample = sample[valid] & (points[:, 2] <= s.max_range_m * 1.5) & (user[:, 2] <= s.max_range_m)
            floor = fit_floor(user[sample, 0], user[sample, 1], user[sample, 2], band_m=s.floor_band_m,
                              max_tilt_deg=s.max_floor_tilt_deg, max_offset_m=s.max_floor_offset_m,
                              min_points=max(30, 150 // (stride ** 2)))
            if floor.applied:
                user[:, 1] -= floor.slope_x * user[:, 0] + floor.slope_z * user[:, 2] + floor.offset_m
        # Cell index + 1, with 0 and n + 1 the padding for everything outside the grid.
        ix = np.clip(np.floor((user[:, 0] - g.x0_m) / g.cell_m) + 1, 0, g.nx + 1).astype(np.int64)
        iz = np.clip(np.floor((user[:, 2] - g.z0_m) / g.cell_m) + 1, 0, g.nz + 1).astype(np.int64)
        iy = np.clip(np.floor((user[:, 1] - g.y0_m) / g.cell_m) + 1, 0, g.ny + 1).astype(np.int64)
        counts = np.zeros((g.ny + 2, g.nz + 2, g.nx + 2), np.int64)
        np.add.at(counts, (iy, iz, ix), 1)
        return counts, floor, float(valid.mean()) if valid.size else 0.0
