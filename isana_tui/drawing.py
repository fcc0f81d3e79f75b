"""A text drawing of one floor for sighted instructors (never the only place a fact appears)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from isana.geometry import user_to_map
from isana.mapping.model import LevelMap
from isana.types import Obstacle, Pose, Route

__all__ = ["draw_level"]

_ARROWS = ">^<v"


def draw_level(level: LevelMap, *, pose: Pose | None = None, route: Route | None = None,
               obstacles: Sequence[Obstacle] = (), width: int = 78) -> list[str]:
    """The level as text rows (north up): ``#`` wall, ``+`` door, ``@``/arrow you, ``*`` route."""
    rows, cols = level.shape
    scale = max(1, math.ceil(cols / max(10, width)))
    # terminal cells are about twice as tall as wide: take twice the rows per text row
    out_rows, out_cols = math.ceil(rows / (2 * scale)), math.ceil(cols / scale)
    canvas = np.full((out_rows, out_cols), " ", dtype="<U1")

    def to_cell(x_m: float, y_m: float) -> tuple[int, int] | None:
        r, c = level.cell_of(x_m, y_m)
        if not level.in_grid(r, c):
            return None
        return (out_rows - 1 - r // (2 * scale), c // scale)

    pad_r = out_rows * 2 * scale - rows
    pad_c = out_cols * scale - cols
    for grid, mark in ((level.furniture, "="), (level.walls, "#"), (level.doors_mask, "+")):
        g = np.pad(np.asarray(grid, dtype=bool), ((0, pad_r), (0, pad_c)))
        blocks = np.asarray(g.reshape(out_rows, 2 * scale, out_cols, scale).any(axis=(1, 3)))
        canvas[blocks[::-1]] = mark
    if route is not None:
        pts = [w for w in route.waypoints if w.level == level.level]
        for a, b in itertools.pairwise(pts):
            n = max(2, int(math.hypot(b.x_m - a.x_m, b.y_m - a.y_m) / level.resolution_m))
            for i in range(n + 1):
                cell = to_cell(a.x_m + (b.x_m - a.x_m) * i / n, a.y_m + (b.y_m - a.y_m) * i / n)
                if cell is not None and canvas[cell] == " ":
                    canvas[cell] = "*"
    if pose is not None:
        for obs in obstacles:
            if obs.map_x_m is not None and obs.map_y_m is not None:
                cell = to_cell(obs.map_x_m, obs.map_y_m)
            else:
                cell = to_cell(*user_to_map(pose, obs.x_m, obs.z_m))
            if cell is not None:
                canvas[cell] = "o"
        if pose.level == level.level:
            cell = to_cell(pose.x_m, pose.y_m)
            if cell is not None:
                canvas[cell] = _ARROWS[round(pose.yaw_rad / (math.pi / 2)) % 4]
    return ["".join(row).rstrip() for row in canvas]
