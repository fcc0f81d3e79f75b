"""Which way to walk when the straight line to the next waypoint is blocked (a wall, a door
jamb): the farthest point of the planner's grid path that the user reaches by walking *the
words* — the clock hour and the whole steps that will be said — clear of walls by the planner's
safety radius (wider than the trainer's body)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from isana.errors import IsanaError

__all__ = ["body_clear", "clear_line", "open_step", "way_point"]

#: no point farther than this is given (a few steps, then the next words)
_MAX_AHEAD_M = 4.0
#: blocked cells allowed at the start of a line (a user pressed against a wall)
_START_SLACK_M = 0.4
#: the user's step (the words count whole steps)
_STEP_M = 0.7


def clear_line(free: np.ndarray, level: Any, a: tuple[float, float], b: tuple[float, float],
               body_free: np.ndarray | None = None) -> bool:
    """Whether the segment from ``a`` to ``b`` is free (every half cell). Near its start cells
    closer to a wall than ``free`` allows pass (the user stands there, against a wall) as long as
    the body fits (``body_free``); never after a free one."""
    (x0, y0), (x1, y1) = a, b
    n = max(1, math.ceil(math.hypot(x1 - x0, y1 - y0) / (level.resolution_m * 0.5)))
    rows, cols = free.shape
    left_start = False
    for k in range(n + 1):
        r, c = level.cell_of(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n)
        inside = 0 <= r < rows and 0 <= c < cols
        if inside and bool(free[r, c]):
            left_start = True
        elif left_start or k * level.resolution_m * 0.5 > _START_SLACK_M or not inside \
                or body_free is None or not bool(body_free[r, c]):
            return False
    return True


def body_clear(level: Any, a: tuple[float, float], b: tuple[float, float], radius_m: float) -> bool:
    """Whether a body of ``radius_m`` walks from ``a`` to ``b`` without touching a wall or
    furniture cell (sampled every 5 cm at its centre and eight points of its rim)."""
    blocked = np.asarray(level.blocked, dtype=bool)
    rows, cols = blocked.shape
    rim = [(0.0, 0.0)] + [(radius_m * math.cos(k * math.pi / 4), radius_m * math.sin(k * math.pi / 4))
                          for k in range(8)]
    n = max(1, math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / 0.05))
    for k in range(1, n + 1):
        x, y = a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n
        for dx, dy in rim:
            r, c = level.cell_of(x + dx, y + dy)
            if not (0 <= r < rows and 0 <= c < cols) or blocked[r, c]:
                return False
    return True


def _as_said(here: tuple[float, float], yaw_rad: float, p: tuple[float, float]) -> tuple[float, float]:
    """Where walking "turn to H o'clock, then N steps" toward ``p`` really ends."""
    dx, dy = p[0] - here[0], p[1] - here[1]
    turn = math.remainder(math.atan2(dy, dx) - yaw_rad, 2 * math.pi)
    walk_yaw = yaw_rad + math.radians(30.0) * round(math.degrees(turn) / 30.0)
    dist = _STEP_M * max(1, round(math.hypot(dx, dy) / _STEP_M))
    return here[0] + dist * math.cos(walk_yaw), here[1] + dist * math.sin(walk_yaw)


def way_point(planner: Any, level: int, here: tuple[float, float],
              goal: tuple[float, float], yaw_rad: float = 0.0) -> tuple[float, float] | None:
    """The point to walk to next on the way to the goal, or ``None`` when the planner finds no
    way. Its clock hour and step count from ``here`` facing ``yaw_rad`` lead clear of walls."""
    (x_m, y_m), (goal_x_m, goal_y_m) = here, goal
    try:
        grids = planner.grids(level)
        free = planner.traversable(level)
        s = planner.settings
        body_free = planner.clearance_grid(level, min(1.0, s.body_radius_m / s.safety_radius_m))
        body_m = s.body_radius_m + 0.05  # a little wider than the body: the words are rounded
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
        said = _as_said(here, yaw_rad, (px, py))
        if clear_line(free, lvl, here, (px, py), body_free) and body_clear(lvl, here, said, body_m):
            best = (px, py)
    if best is None:  # pressed against a wall: the first path point whose words the body can walk
        near = [lvl.centre_of(int(r), int(c)) for r, c in cells[1:]]
        near = [p for p in near if 0.5 * _STEP_M <= math.hypot(p[0] - x_m, p[1] - y_m) <= 2 * _STEP_M]
        walkable = [p for p in near if body_clear(lvl, here, _as_said(here, yaw_rad, p), body_m)]
        best = (walkable or near or [None])[0]
    return best


def open_step(level: Any, here: tuple[float, float], yaw_rad: float, toward: tuple[float, float],
              body_m: float = 0.25) -> tuple[float, float] | None:
    """One step the body can take (a clock hour other than straight ahead), the one that ends
    nearest ``toward``: the way off a wall when the words led into it twice at one spot."""
    best: tuple[float, tuple[float, float]] | None = None
    for hour in range(1, 12):
        yaw = yaw_rad - math.radians(30.0 * hour)
        end = (here[0] + _STEP_M * math.cos(yaw), here[1] + _STEP_M * math.sin(yaw))
        if not body_clear(level, here, end, body_m):
            continue
        d = math.hypot(toward[0] - end[0], toward[1] - end[1])
        if best is None or d < best[0]:
            best = (d, end)
    return None if best is None else best[1]
