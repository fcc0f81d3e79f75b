"""Which way to walk when the straight line to the next waypoint is blocked (a wall, a door
jamb): the farthest point of the planner's grid path that the user can walk to in a straight
line, clear of walls by the planner's safety radius (which is wider than the trainer's body)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from isana.errors import IsanaError

__all__ = ["clear_line", "way_point"]

#: no point farther than this is given (a few steps, then the next words)
_MAX_AHEAD_M = 4.0


def clear_line(free: np.ndarray, level: Any, a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Whether every cell along the segment from ``a`` to ``b`` is free (every half cell)."""
    (x0, y0), (x1, y1) = a, b
    n = max(1, math.ceil(math.hypot(x1 - x0, y1 - y0) / (level.resolution_m * 0.5)))
    rows, cols = free.shape
    for k in range(n + 1):
        r, c = level.cell_of(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n)
        if not (0 <= r < rows and 0 <= c < cols) or not free[r, c]:
            return False
    return True


def way_point(planner: Any, level: int, here: tuple[float, float],
              goal: tuple[float, float]) -> tuple[float, float] | None:
    """The point to walk to next on the way to the goal (the goal itself when it is in clear
    sight), or ``None`` when the planner finds no way."""
    (x_m, y_m), (goal_x_m, goal_y_m) = here, goal
    try:
        grids = planner.grids(level)
        free = planner.traversable(level)
        start = planner.snap(level, x_m, y_m)
        cells, _cost = grids.search.path(start, planner.snap(level, goal_x_m, goal_y_m))
    except IsanaError:
        return None
    lvl = grids.level
    if len(cells) == 0:
        return None
    best: tuple[float, float] | None = None
    for row, col in cells[1:]:
        px, py = lvl.centre_of(int(row), int(col))
        if math.hypot(px - x_m, py - y_m) > _MAX_AHEAD_M:
            break
        if clear_line(free, lvl, (x_m, y_m), (px, py)):
            best = (px, py)
    if best is None:  # pressed against a wall: the first path cell is the way off it
        best = lvl.centre_of(int(cells[min(3, len(cells) - 1)][0]), int(cells[min(3, len(cells) - 1)][1]))
    return best
