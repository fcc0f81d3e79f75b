"""Every real RGB-D frame in ../shared/data/depth, with no pose hints: the floor is found from the
depth, is never an obstacle, and what is ahead matches the colour image (issue 19).

Expectations were written from looking at each frame's colour image:
- Open3D living room (synthetic render, 5 frames): a low camera (about knee height, level) on a
  wooden floor; a chrome chair ahead, a wall about 2 m behind it, a window on the left: nothing
  free within 3 m. Floor: the bottom band of the image.
- Open3D's TUM frame: an office desk across the whole view about 1.5 m ahead, two chairs in
  front, seen from standing height looking down: no free direction ahead. Floor: the grey band
  at the bottom centre between the chairs.
- slambook2's TUM desk pair: a desk seen from above, filling the view; floor at the bottom
  centre under its front edge and beyond it. No free direction.
- 7-Scenes kitchen: red counter ahead and on the left, chairs and a table near the camera,
  a striped rug on the floor; standing height, looking down steeply. No free direction. (Its
  depth and colour are not registered: the floor block is the part of the rug left of the
  chair that both images show.)
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from isana.io.depth_png import read_depth_image
from isana.perception.deskew import camera_to_user_rotation
from isana.perception.detector import Detection, ObstacleDetector
from isana.types import Intrinsics

O3D = Intrinsics(640, 480, 525.0, 525.0, 319.5, 239.5)
SLAMBOOK = Intrinsics(640, 480, 520.9, 521.0, 325.1, 249.7)
SEVEN = Intrinsics(640, 480, 585.0, 585.0, 320.0, 240.0)

# (file, intrinsics, metres per unit, camera height range, tilt-down range (deg),
#  floor pixels (rows, cols) chosen on the colour image, obstacle expected ahead (x, z) or None)
FRAMES = [
    *[(f"open3d_rgbd/depth_{i:05d}.png", O3D, 0.001, (0.3, 0.8), (-5.0, 12.0),
       ((440, 480), (100, 600)), (0.3, 1.8)) for i in range(5)],
    ("open3d_rgbd/TUM_depth.png", O3D, 0.0002, (1.3, 2.1), (20.0, 40.0),
     ((445, 480), (250, 370)), (0.0, 2.0)),
    ("slambook2_tum_desk/1_depth.png", SLAMBOOK, 0.0002, (1.2, 1.9), (20.0, 40.0),
     ((450, 480), (180, 460)), (0.0, 1.6)),
    ("slambook2_tum_desk/2_depth.png", SLAMBOOK, 0.0002, (1.2, 1.9), (20.0, 40.0),
     ((450, 480), (180, 460)), (0.0, 1.6)),
    *[(f"7scenes_tsdf_fusion_50frames/frame-{i:06d}.depth.png", SEVEN, 0.001, (1.35, 1.85), (18.0, 35.0),
       ((400, 470), (330, 410)) if i == 150 else None, (0.0, 2.0)) for i in range(150, 200, 7)],
]


def floor_pixel_heights(depth: np.ndarray, k: Intrinsics, scale: float, result: Detection, *,
                        rows: tuple[int, int], cols: tuple[int, int]) -> np.ndarray:
    """Heights above the detected floor of the given image block's pixels (valid ones)."""
    v, u = np.mgrid[rows[0]:rows[1], cols[0]:cols[1]]
    z = depth[rows[0]:rows[1], cols[0]:cols[1]].astype(np.float64) * scale
    ok = z > 0
    pts = np.stack([(u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z], axis=-1)[ok]
    user = pts @ camera_to_user_rotation(result.roll_rad, result.pitch_rad).T
    height = user[:, 1] + result.camera_height_m
    f = result.floor
    if f.applied:
        height -= f.slope_x * user[:, 0] + f.slope_z * user[:, 2] + f.offset_m
    return np.asarray(height)


@pytest.mark.parametrize(("name", "k", "scale", "heights", "tilts", "floor_px", "ahead"), FRAMES,
                         ids=[f[0].split("/")[-1] for f in FRAMES])
def test_a_real_frame_without_pose_hints(shared_data: Path,  # noqa: PLR0917
                                         name: str, k: Intrinsics, scale: float,
                                         heights: tuple[float, float], tilts: tuple[float, float],
                                         floor_px: tuple[tuple[int, int], tuple[int, int]] | None,
                                         ahead: tuple[float, float]) -> None:
    depth = read_depth_image(shared_data / "depth" / name)
    result = ObstacleDetector().detect(depth, k, depth_scale_m=scale)  # the default prior: 1.2 m, level
    assert result.floor_seen
    assert heights[0] <= result.camera_height_m <= heights[1]
    assert tilts[0] <= math.degrees(result.pitch_rad) <= tilts[1]
    assert abs(math.degrees(result.roll_rad)) < 10
    # The floor is never an obstacle: no low slab, and the floor pixels lie in the floor layer.
    # (The slambook desk's feet show below its top as a low box about 1.7 × 0.5 m: real.)
    for o in result.obstacles:
        assert not (o.top_m <= 0.25 and o.width_m * o.length_m > 1.5), o
    if floor_px is not None:
        h = floor_pixel_heights(depth, k, scale, result, rows=floor_px[0], cols=floor_px[1])
        assert h.size > 500
        assert float(np.percentile(np.abs(h), 95)) < 0.1
    # What the image shows ahead: something within 3 m straight ahead, so no free direction there.
    x, z = ahead
    assert any(abs(o.x_m - x) < 0.6 + o.width_m / 2 and abs(o.z_m - z) < 0.8 + o.length_m / 2
               for o in result.obstacles), result.obstacles
    assert not any(abs(d) <= 10 for d in result.free_directions_deg)
