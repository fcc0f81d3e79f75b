"""Cognitive waypoints: an A* cell path pruned by line of sight into few straight legs.

The path is first cut to the cells where its direction changes, then, from each kept point,
the farthest following point still in line of sight on the traversable grid becomes the next
waypoint (string pulling). Every leg is then a straight walk through free cells. Turns are the
waypoints where the walking direction changes by at least a threshold angle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from isana.planning._jit import jit

__all__ = [
    "corner_cells",
    "count_turns",
    "line_of_sight",
    "polyline_length",
    "prune_path",
    "turn_angles_rad",
]


@jit
def _sight(free, r0, c0, r1, c1):  # pragma: no cover - compiled
    """Whether the segment between two cell centres crosses free cells only.

    Walks every cell the segment passes through (a supercover line); where it passes exactly
    through a cell corner, both side cells must be free too (no corner cutting).
    """
    rows, cols = free.shape
    dc = c1 - c0
    dr = r1 - r0
    nc = abs(dc)
    nr = abs(dr)
    sc = 1 if dc > 0 else -1
    sr = 1 if dr > 0 else -1
    r = r0
    c = c0
    if not free[r, c]:
        return False
    ic = 0
    ir = 0
    while ic < nc or ir < nr:
        d = (1 + 2 * ic) * nr - (1 + 2 * ir) * nc
        if d == 0:
            if not free[r, c + sc] or not free[r + sr, c]:
                return False
            c += sc
            r += sr
            ic += 1
            ir += 1
        elif d < 0:
            c += sc
            ic += 1
        else:
            r += sr
            ir += 1
        if r < 0 or r >= rows or c < 0 or c >= cols or not free[r, c]:
            return False
    return True


@jit
def _pull(free, pts, keep):  # pragma: no cover - compiled
    """Greedy string pulling over ``pts`` (n, 2); marks kept indices in ``keep``; returns count."""
    n = pts.shape[0]
    keep[0] = True
    count = 1
    i = 0
    while i < n - 1:
        j = i + 1
        best = j
        while j < n:
            if _sight(free, pts[i, 0], pts[i, 1], pts[j, 0], pts[j, 1]):
                best = j
                j += 1
            else:
                break
        keep[best] = True
        count += 1
        i = best
    return count


def line_of_sight(free: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """Whether the straight segment between the centres of cells ``a`` and ``b`` stays on free cells."""
    return bool(_sight(np.ascontiguousarray(free, dtype=bool), int(a[0]), int(a[1]), int(b[0]), int(b[1])))


def corner_cells(path: np.ndarray) -> np.ndarray:
    """The path's end cells and every cell where its step direction changes."""
    path = np.asarray(path, dtype=np.int64)
    if len(path) <= 2:
        return path.copy()
    steps = np.diff(path, axis=0)
    change = np.any(steps[1:] != steps[:-1], axis=1)
    keep = np.concatenate([[True], change, [True]])
    return path[keep]


def prune_path(free: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Waypoint cells of a cell path: start, goal and the fewest line-of-sight corners between."""
    pts = corner_cells(path)
    if len(pts) <= 2:
        return pts
    keep = np.zeros(len(pts), dtype=bool)
    _pull(np.ascontiguousarray(free, dtype=bool), pts, keep)
    return pts[keep]


def polyline_length(points: Sequence[tuple[float, float]] | np.ndarray) -> float:
    """Total length of a polyline (same units as the points)."""
    arr = np.asarray(points, dtype=float)
    if len(arr) < 2:
        return 0.0
    return float(np.hypot(*np.diff(arr, axis=0).T).sum())


def turn_angles_rad(points: Sequence[tuple[float, float]] | np.ndarray) -> list[float]:
    """Signed heading change at each interior point (positive = left, counter-clockwise)."""
    arr = np.asarray(points, dtype=float)
    out: list[float] = []
    for k in range(1, len(arr) - 1):
        a = math.atan2(arr[k, 1] - arr[k - 1, 1], arr[k, 0] - arr[k - 1, 0])
        b = math.atan2(arr[k + 1, 1] - arr[k, 1], arr[k + 1, 0] - arr[k, 0])
        out.append((b - a + math.pi) % (2 * math.pi) - math.pi)
    return out


def count_turns(points: Sequence[tuple[float, float]] | np.ndarray, min_turn_rad: float) -> int:
    """How many interior points change the walking direction by at least ``min_turn_rad``."""
    return sum(1 for a in turn_angles_rad(points) if abs(a) >= min_turn_rad)
