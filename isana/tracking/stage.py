"""The tracking stage: obstacles in the map frame → tracks, plus remembered standing obstacles.

The paper puts detected obstacles into the global grid for path planning (section 5.3); without
memory a re-plan around one blocked corridor forgets the chair in the other and the route swings
back and forth. Only obstacles that a confirmed, standing track explains are remembered (a person
walking will be elsewhere); each is kept as the small discs that cover its footprint, so a thin
sign on a wall does not close the corridor beside it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from isana.geometry import user_to_map
from isana.types import Obstacle, Pose, Track

if TYPE_CHECKING:
    from isana.tracking.tracker import Tracker, TrackerSettings

__all__ = ["MATCH_M", "Disc", "MemorySettings", "TrackStage", "blocking_discs", "covering_discs"]

#: a track and an obstacle this close (metres, map frame) are the same thing
MATCH_M = 0.6
#: remembered discs are keyed on a grid of this size (metres): one disc per cell
MEMORY_CELL_M = 0.25
Disc = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class MemorySettings:
    """How long and how many standing obstacles are remembered."""

    #: standing obstacles stay in the navigation graph this long after they were last seen
    obstacle_memory_s: float = 60.0
    #: a track slower than this counts as standing (m/s)
    static_speed_mps: float = 0.3
    #: at most this many remembered discs (the oldest are forgotten first)
    obstacle_memory_cap: int = 200


class TrackStage:
    """The multi-obstacle tracker in the map frame and the memory of standing obstacles."""

    def __init__(self, settings: TrackerSettings | None = None,
                 memory: MemorySettings | None = None) -> None:
        self.settings = settings
        self.memory = memory or MemorySettings()
        self._tracker: Tracker | None = None
        #: (level, cell i, cell j) -> (x_m, y_m, radius_m, last seen stamp_ns)
        self._remembered: dict[tuple[int, int, int], tuple[float, float, float, int]] = {}

    @property
    def tracker(self) -> Tracker:
        """The TSM-KF tracker (created on the first depth frame)."""
        if self._tracker is None:
            from isana.tracking.tracker import Tracker, TrackerSettings

            self._tracker = Tracker(self.settings or TrackerSettings())
        return self._tracker

    def update(self, obstacles: Sequence[Obstacle], pose: Pose, stamp_ns: int) -> tuple[Track, ...]:
        """Track the obstacles that are placed on the map; remember the standing ones."""
        from isana.tracking.noise import measurement_sigmas_m

        placed = [o for o in obstacles if o.map_x_m is not None and o.map_y_m is not None]
        dets = [(o.map_x_m, o.map_y_m, o.width_m, o.length_m) for o in placed]
        # Noise per detection: depth noise at range; a box cut by the view moves no track.
        noise = measurement_sigmas_m(placed, self.tracker.settings.kalman)
        tracks = tuple(self.tracker.update(dets, stamp_ns, noise_m=noise))  # type: ignore[arg-type]
        self._remember(obstacles, tracks, pose, stamp_ns)
        return tracks

    def _remember(self, obstacles: Sequence[Obstacle], tracks: Sequence[Track], pose: Pose,
                  stamp_ns: int) -> None:
        mem = self.memory
        standing = [t for t in tracks
                    if t.confirmed and math.hypot(t.vx_mps, t.vy_mps) <= mem.static_speed_mps]
        for obs in obstacles:
            if obs.map_x_m is None or obs.map_y_m is None:
                continue
            if not any(math.hypot(t.x_m - obs.map_x_m, t.y_m - obs.map_y_m) <= MATCH_M for t in standing):
                continue
            for x, y, r in covering_discs(obs, pose):
                key = (pose.level, round(x / MEMORY_CELL_M), round(y / MEMORY_CELL_M))
                self._remembered[key] = (x, y, r, stamp_ns)
        horizon_ns = round(mem.obstacle_memory_s * 1e9)
        for key in [k for k, v in self._remembered.items() if stamp_ns - v[3] > horizon_ns]:
            del self._remembered[key]
        while len(self._remembered) > mem.obstacle_memory_cap:
            oldest = min(self._remembered, key=lambda k: self._remembered[k][3])
            del self._remembered[oldest]

    def remembered(self, level: int) -> list[Disc]:
        """Standing obstacles seen recently on ``level``, as (x, y, radius) discs."""
        return [(x, y, r) for (lvl, _i, _j), (x, y, r, _t) in sorted(self._remembered.items())
                if lvl == level]


def blocking_discs(obstacles: Sequence[Obstacle], pose: Pose | None,
                   blocking: Sequence[Disc]) -> list[Disc]:
    """What blocks, as discs for the planner: an obstacle in view by the discs covering its
    footprint (not one disc around its diagonal), anything else (a predicted position) as is."""
    out: list[Disc] = []
    for bx, by, br in blocking:
        seen = [o for o in obstacles if o.map_x_m is not None and o.map_y_m is not None
                and math.hypot(o.map_x_m - bx, o.map_y_m - by) <= br + MATCH_M]
        if seen and pose is not None:
            for obs in seen:
                out.extend(covering_discs(obs, pose))
        else:
            out.append((bx, by, br))
    return out


def covering_discs(obs: Obstacle, pose: Pose, min_radius_m: float = 0.15) -> list[Disc]:
    """Discs (map frame) along the long axis of an obstacle's user-frame footprint that cover it."""
    long_m, short_m = max(obs.width_m, obs.length_m), min(obs.width_m, obs.length_m)
    radius = max(min_radius_m, short_m / 2)
    n = max(1, math.ceil(long_m / (2 * radius)))
    along_x = obs.width_m >= obs.length_m
    discs = []
    for i in range(n):
        offset = -long_m / 2 + (i + 0.5) * long_m / n
        x_u, z_u = (obs.x_m + offset, obs.z_m) if along_x else (obs.x_m, obs.z_m + offset)
        mx, my = user_to_map(pose, x_u, z_u)
        # the disc must reach the corners of its slice of the box
        discs.append((mx, my, math.hypot(radius, long_m / (2 * n))))
    return discs
