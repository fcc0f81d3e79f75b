"""The perception stage: a depth frame and the pose → the obstacles the map does not hold.

Walls and furniture are already in the map (the planner knows them, and announcing them as
obstacles would be noise), so the detector is told which of its top-view cells fall on the
map's structure, grown by a margin (the known-structure mask). What remains is converted to
the map frame for tracking and re-planning. The detector and the per-level masks are the
stage's own memory, created on first use (the detector pulls in OpenCV).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from isana.types import DepthFrame, Obstacle, Pose

if TYPE_CHECKING:
    import numpy as np

    from isana.mapping.model import LevelMap, SemanticMap
    from isana.perception.detector import DetectionSettings, ObstacleDetector

__all__ = ["Perceiver", "Perception", "dilated_blocked"]


@dataclass(frozen=True, slots=True)
class Perception:
    """What one depth frame showed: obstacles (user frame, with map points) and free headings."""

    obstacles: tuple[Obstacle, ...]
    free_directions_deg: tuple[float, ...]


class Perceiver:
    """Obstacle detection with the map's known structure masked out; one per depth stream."""

    def __init__(self, smap: SemanticMap | None, settings: DetectionSettings | None = None, *,
                 static_margin_m: float = 0.3) -> None:
        self.smap = smap
        self.settings = settings
        self.static_margin_m = static_margin_m
        self._detector: ObstacleDetector | None = None
        self._static_masks: dict[int, np.ndarray] = {}
        self._grid_centres: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def detector(self) -> ObstacleDetector:
        """The obstacle detector (created on the first depth frame)."""
        if self._detector is None:
            from isana.perception.detector import DetectionSettings, ObstacleDetector

            self._detector = ObstacleDetector(self.settings or DetectionSettings())
        return self._detector

    def replace_map(self, smap: SemanticMap) -> None:
        """Use an edited map: the known-structure masks are rebuilt on the next frame."""
        self.smap = smap
        self._static_masks.clear()

    def perceive(self, depth: DepthFrame, pose: Pose, stamp_ns: int) -> Perception:
        """Detect obstacles in ``depth`` seen from ``pose`` and place them on the map."""
        from isana.perception.detector import obstacles_in_map_frame

        detection = self.detector.detect(
            depth.depth, depth.intrinsics, depth_scale_m=depth.depth_scale_m,
            roll_rad=pose.roll_rad, pitch_rad=pose.pitch_rad, stamp_ns=stamp_ns,
            known_top=self.known_structure(pose))
        return Perception(obstacles_in_map_frame(detection.obstacles, pose),
                          tuple(float(d) for d in detection.free_directions_deg))

    def known_structure(self, pose: Pose) -> np.ndarray | None:
        """The detector's top-view cells that fall on the map's walls or furniture (or outside
        the level); None without a map or off its levels."""
        if self.smap is None or pose.level not in self.smap.level_numbers:
            return None
        import numpy as np

        lvl = self.smap.level(pose.level)
        static = self._static_masks.get(pose.level)
        if static is None:
            static = dilated_blocked(lvl, self.static_margin_m)
            self._static_masks[pose.level] = static
        if self._grid_centres is None:
            grid = self.detector.grid
            xs_, zs_ = np.meshgrid(grid.x_centres_m(), grid.z_centres_m())
            self._grid_centres = (xs_, zs_)
        xs, zs = self._grid_centres
        c, s_ = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        mx = pose.x_m + zs * c + xs * s_
        my = pose.y_m + zs * s_ - xs * c
        cols = np.floor((mx - lvl.origin_x_m) / lvl.resolution_m).astype(np.int64)
        rows = np.floor((my - lvl.origin_y_m) / lvl.resolution_m).astype(np.int64)
        n_rows, n_cols = static.shape
        inside = (rows >= 0) & (rows < n_rows) & (cols >= 0) & (cols < n_cols)
        known = np.ones(xs.shape, dtype=bool)
        known[inside] = static[rows[inside], cols[inside]]
        return known


def dilated_blocked(level: LevelMap, margin_m: float) -> Any:
    """The level's walls and furniture grown by ``margin_m`` (bool grid)."""
    import cv2
    import numpy as np

    radius = max(0, math.ceil(margin_m / level.resolution_m))
    blocked = np.asarray(level.blocked, dtype=np.uint8)
    if radius == 0:
        return blocked.astype(bool)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    return cv2.dilate(blocked, kernel).astype(bool)
