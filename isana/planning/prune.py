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
    """String pulling over ``pts`` (n, 2): from each kept point, the farthest point in sight.

    Marks kept indices in ``keep``; returns their count.
    """
    n = pts.shape[0]
    keep[0] = True
    count = 1
    i = 0
    while i < n - 1:
        best = i + 1
        j = n - 1
        while j > i + 1:
            if _sight(free, pts[i, 0], pts[i, 1], pts[j, 0], pts[j, 1]):
                best = j
                break
            j -= 1
        keep[best] = True
        count += 1
        i = best
    return count


@jit
def _smooth(free, pts, keep, min_leg2, cos_straight):  # pragma: no cover - compiled
    """Drop kept points that make a short leg or hardly turn, when their neighbours see each other.

    ``min_leg2``: squared shortest leg (cells²); ``cos_straight``: cosine of the largest
    heading change still counted as straight on. Returns the number of points dropped.
    """
    n = pts.shape[0]
    dropped = 0
    changed = True
    while changed:
        changed = False
        prev = -1
        cur = -1
        for k in range(n):
            if not keep[k]:
                continue
            if prev >= 0 and cur >= 0:
                ax = pts[cur, 1] - pts[prev, 1]
                ay = pts[cur, 0] - pts[prev, 0]
                bx = pts[k, 1] - pts[cur, 1]
                by = pts[k, 0] - pts[cur, 0]
                la = ax * ax + ay * ay
                lb = bx * bx + by * by
                cosang = (ax * bx + ay * by) / np.sqrt(max(la * lb, 1e-12))
                if (la < min_leg2 or lb < min_leg2 or cosang > cos_straight) and _sight(
                        free, pts[prev, 0], pts[prev, 1], pts[k, 0], pts[k, 1]):
                    keep[cur] = False
                    dropped += 1
                    changed = True
                    cur = k
                    continue
            prev = cur
            cur = k
    return dropped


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


def prune_path(free: np.ndarray, path: np.ndarray, *, relaxed: np.ndarray | None = None,
               min_leg_cells: float = 0.0, straight_rad: float = 0.0,
               bare: np.ndarray | None = None, tiny_leg_cells: float = 0.0) -> np.ndarray:
    """Waypoint cells of a cell path: start, goal and few line-of-sight corners between.

    Then, when ``relaxed`` (a grid with less clearance, e.g. half the safety radius) is given,
    a waypoint that makes a leg shorter than ``min_leg_cells`` or turns less than
    ``straight_rad`` is dropped if its neighbours see each other on ``relaxed``. Last, with
    ``bare`` (walls and obstacles only), a waypoint making a leg shorter than
    ``tiny_leg_cells`` (a step or so: no instruction worth saying) goes if its neighbours see
    each other there.
    """
    pts = corner_cells(path)
    if len(pts) <= 2:
        return pts
    keep = np.zeros(len(pts), dtype=bool)
    _pull(np.ascontiguousarray(free, dtype=bool), pts, keep)
    if relaxed is not None and (min_leg_cells > 0 or straight_rad > 0):
        _smooth(np.ascontiguousarray(relaxed, dtype=bool), pts, keep, float(min_leg_cells) ** 2,
                float(math.cos(straight_rad)))
    if bare is not None and tiny_leg_cells > 0:
        _smooth(np.ascontiguousarray(bare, dtype=bool), pts, keep, float(tiny_leg_cells) ** 2, 2.0)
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


def count_turns(points: Sequence[tuple[float, float]] | np.ndarray, min_turn_rad: float,
                merge_leg: float = 0.0) -> int:
    """How many times the walking direction changes by at least ``min_turn_rad``.

    Heading changes the same way at points joined by a leg shorter than ``merge_leg`` add up
    to one turn (a corner cut in two 45° chamfers is one right-angle turn for the walker).
    """
    arr = np.asarray(points, dtype=float)
    angles = turn_angles_rad(arr)
    if not angles:
        return 0
    legs = np.hypot(*np.diff(arr, axis=0).T) if len(arr) > 1 else np.zeros(0)
    turns = 0
    acc = angles[0]
    for k in range(1, len(angles)):
        # leg k joins interior points k-1 and k; a short one between turns the same way merges them
        if legs[k] < merge_leg and (angles[k] >= 0) == (acc >= 0):
            acc += angles[k]
            continue
        turns += abs(acc) >= min_turn_rad
        acc = angles[k]
    turns += abs(acc) >= min_turn_rad
    return int(turns)
