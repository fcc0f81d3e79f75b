"""Exact 8-connected grid search: A* with octile costs and no corner cutting.

Moves go to the 8 neighbours; a straight move costs 1, a diagonal one √2, and a diagonal move
is allowed only when both cells it passes between are free (no corner cutting), as in the
MovingAI benchmarks (Sturtevant 2012). The kernels are compiled with numba when it is
installed and run as plain Python otherwise (same code, about a hundred times slower).

Single queries use jump point search (Harabor and Grastien 2011) in its variant without
corner cutting: exact, and several times faster than plain A* on building grids because it
expands only jump points. Three heuristics share the A* kernel:

* ``octile``: the octile distance, consistent, for single queries;
* ``field``: a cost-to-go field of the same goal on a grid with *fewer* blocked cells (the
  static map). It is the exact distance when nothing new blocks the way and stays admissible
  and consistent when obstacles are added, so a re-plan around a new obstacle expands little
  more than the detour;
* ``none``: Dijkstra, used to build such a field.

Every search is exact: the returned length equals the optimum (up to float rounding).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from isana.planning._jit import HAVE_NUMBA
from isana.planning._jit import jit as _jit

__all__ = [
    "HAVE_NUMBA",
    "GridSearch",
    "octile_distance",
]

SQRT2 = math.sqrt(2.0)
_EPS = 1e-9
_H_OCTILE = 0
_H_FIELD = 1
_H_NONE = 2
_H_LANDMARKS = 3

def octile_distance(dr: float, dc: float) -> float:
    """The octile distance of a (row, col) offset in cells: the obstacle-free optimum."""
    a, b = abs(dr), abs(dc)
    return max(a, b) + (SQRT2 - 1.0) * min(a, b)


@_jit
def _less(heap_f, heap_g, i, j):  # pragma: no cover - compiled
    fi = heap_f[i]
    fj = heap_f[j]
    if fi < fj - 1e-9:
        return True
    if fi > fj + 1e-9:
        return False
    return heap_g[i] > heap_g[j]  # equal f: prefer the deeper node (fewer re-expansions of ties)


@_jit
def _swap(heap_n, heap_f, heap_g, pos, i, j):  # noqa: PLR0917  # pragma: no cover - compiled
    ni = heap_n[i]
    nj = heap_n[j]
    heap_n[i] = nj
    heap_n[j] = ni
    t = heap_f[i]
    heap_f[i] = heap_f[j]
    heap_f[j] = t
    t = heap_g[i]
    heap_g[i] = heap_g[j]
    heap_g[j] = t
    pos[nj] = i
    pos[ni] = j


@_jit
def _sift_up(heap_n, heap_f, heap_g, pos, i):  # pragma: no cover - compiled
    while i > 0:
        p = (i - 1) >> 1
        if _less(heap_f, heap_g, i, p):
            _swap(heap_n, heap_f, heap_g, pos, i, p)
            i = p
        else:
            break


@_jit
def _sift_down(heap_n, heap_f, heap_g, pos, size, i):  # noqa: PLR0917  # pragma: no cover - compiled
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        best = left
        right = left + 1
        if right < size and _less(heap_f, heap_g, right, left):
            best = right
        if _less(heap_f, heap_g, best, i):
            _swap(heap_n, heap_f, heap_g, pos, i, best)
            i = best
        else:
            break


@_jit
def _search(free, width, start, goal, mode, field, n_lm, g, parent, seen, pos, stamp,  # noqa: PLR0917
            heap_n, heap_f, heap_g):  # pragma: no cover - compiled
    """Search the padded flat grid ``free`` from ``start``; returns (cost to goal, expansions).

    ``goal`` < 0 (with mode none) searches the whole component (a cost-to-go field in ``g``).
    Mode 3 reads ``field`` as ``n_lm`` landmark distances per cell (ALT heuristic).
    ``seen[u] == stamp`` marks ``g``, ``parent`` and ``pos`` of ``u`` as valid for this search;
    ``pos[u] == -2`` marks ``u`` closed.
    """
    sqrt2 = 1.4142135623730951
    gr = 0
    gc = 0
    if goal >= 0:
        gr = goal // width
        gc = goal - gr * width
    size = 0
    seen[start] = stamp
    g[start] = 0.0
    parent[start] = -1
    h0 = 0.0
    lm_goal = goal * n_lm
    if mode == 1:
        h0 = field[start]
    elif mode == 3:
        h0 = _alt(field, n_lm, start * n_lm, lm_goal)
    elif mode == 0:
        sr = start // width
        a = abs(sr - gr)
        b = abs(start - sr * width - gc)
        h0 = (a + b) + (sqrt2 - 2.0) * min(a, b)
    heap_n[0] = start
    heap_f[0] = h0
    heap_g[0] = 0.0
    pos[start] = 0
    size = 1
    expanded = 0
    while size > 0:
        u = heap_n[0]
        gu = heap_g[0]
        size -= 1
        if size > 0:
            heap_n[0] = heap_n[size]
            heap_f[0] = heap_f[size]
            heap_g[0] = heap_g[size]
            pos[heap_n[0]] = 0
            _sift_down(heap_n, heap_f, heap_g, pos, size, 0)
        pos[u] = -2
        expanded += 1
        if u == goal:
            return gu, expanded
        n_ = u - width
        s_ = u + width
        free_n = free[n_] != 0
        free_s = free[s_] != 0
        free_w = free[u - 1] != 0
        free_e = free[u + 1] != 0
        for k in range(8):
            if k == 0:
                if not free_n:
                    continue
                v = n_
                cost = 1.0
            elif k == 1:
                if not free_s:
                    continue
                v = s_
                cost = 1.0
            elif k == 2:
                if not free_w:
                    continue
                v = u - 1
                cost = 1.0
            elif k == 3:
                if not free_e:
                    continue
                v = u + 1
                cost = 1.0
            elif k == 4:
                if not (free_n and free_w):
                    continue
                v = n_ - 1
                cost = sqrt2
            elif k == 5:
                if not (free_n and free_e):
                    continue
                v = n_ + 1
                cost = sqrt2
            elif k == 6:
                if not (free_s and free_w):
                    continue
                v = s_ - 1
                cost = sqrt2
            else:
                if not (free_s and free_e):
                    continue
                v = s_ + 1
                cost = sqrt2
            if free[v] == 0:
                continue
            gv = gu + cost
            known = seen[v] == stamp
            if known and (pos[v] == -2 or gv >= g[v] - 1e-12):
                continue
            if mode == 1:
                hv = field[v]
                if hv == np.inf:
                    continue
            elif mode == 3:
                hv = _alt(field, n_lm, v * n_lm, lm_goal)
                if hv == np.inf:
                    continue
                vr = v // width
                a = abs(vr - gr)
                b = abs(v - vr * width - gc)
                hv = max(hv, (a + b) + (sqrt2 - 2.0) * min(a, b))
            elif mode == 0:
                vr = v // width
                a = abs(vr - gr)
                b = abs(v - vr * width - gc)
                hv = (a + b) + (sqrt2 - 2.0) * min(a, b)
            else:
                hv = 0.0
            if not known:
                seen[v] = stamp
                pos[v] = -1
            g[v] = gv
            parent[v] = u
            i = pos[v]
            if i < 0:
                i = size
                size += 1
                heap_n[i] = v
                pos[v] = i
            heap_f[i] = gv + hv
            heap_g[i] = gv
            _sift_up(heap_n, heap_f, heap_g, pos, i)
    return np.inf, expanded


@_jit
def _alt(lm, n_lm, base_v, base_goal):  # pragma: no cover - compiled
    """The landmark (ALT) lower bound max_L |d(L, goal) - d(L, v)|; inf when provably cut off."""
    best = 0.0
    for k in range(n_lm):
        dv = lm[base_v + k]
        dg = lm[base_goal + k]
        if np.inf in (dv, dg):
            if dv != dg:
                return np.inf  # one is in the landmark's component and the other is not
            continue
        d = dv - dg if dv > dg else dg - dv
        best = max(best, d)
    return best


@_jit
def _jump_straight(free, width, u, dx, dy, goal):  # noqa: PLR0917  # pragma: no cover - compiled
    """Jump from ``u`` along a straight direction: the first jump point (forced neighbour or
    goal), or -1 at a blocked cell."""
    step = dy * width + dx
    v = u
    while True:
        v += step
        if free[v] == 0:
            return -1
        if v == goal:
            return v
        if dx != 0:
            if (free[v - width] != 0 and free[v - dx - width] == 0) or (
                    free[v + width] != 0 and free[v - dx + width] == 0):
                return v
        else:
            back = dy * width
            if (free[v - 1] != 0 and free[v - 1 - back] == 0) or (
                    free[v + 1] != 0 and free[v + 1 - back] == 0):
                return v


@_jit
def _jump_diag(free, width, u, dx, dy, goal):  # noqa: PLR0917  # pragma: no cover - compiled
    """Jump diagonally from ``u`` (never between two blocked corners): the first cell from which a
    straight jump finds a jump point, the goal, or -1."""
    v = u
    while True:
        if free[v + dx] == 0 or free[v + dy * width] == 0:
            return -1
        v += dy * width + dx
        if free[v] == 0:
            return -1
        if v == goal:
            return v
        if _jump_straight(free, width, v, dx, 0, goal) >= 0 or \
                _jump_straight(free, width, v, 0, dy, goal) >= 0:
            return v


@_jit
def _jps(free, width, start, goal, g, parent, seen, pos, stamp,  # noqa: PLR0917
         heap_n, heap_f, heap_g):  # pragma: no cover - compiled
    """Jump point search (Harabor and Grastien 2011), the variant without corner cutting.

    Same arrays and result as :func:`_search` with the octile heuristic
    ``parent`` links
    jump points, joined by straight or diagonal runs.
    """
    sqrt2 = 1.4142135623730951
    gr = goal // width
    gc = goal - gr * width
    seen[start] = stamp
    g[start] = 0.0
    parent[start] = -1
    sr = start // width
    a = abs(sr - gr)
    b = abs(start - sr * width - gc)
    heap_n[0] = start
    heap_f[0] = (a + b) + (sqrt2 - 2.0) * min(a, b)
    heap_g[0] = 0.0
    pos[start] = 0
    size = 1
    expanded = 0
    dirs_x = np.empty(8, np.int64)
    dirs_y = np.empty(8, np.int64)
    while size > 0:
        u = heap_n[0]
        gu = heap_g[0]
        size -= 1
        if size > 0:
            heap_n[0] = heap_n[size]
            heap_f[0] = heap_f[size]
            heap_g[0] = heap_g[size]
            pos[heap_n[0]] = 0
            _sift_down(heap_n, heap_f, heap_g, pos, size, 0)
        pos[u] = -2
        expanded += 1
        if u == goal:
            return gu, expanded
        ur = u // width
        uc = u - ur * width
        nd = 0
        p = parent[u]
        if p < 0:
            for ddy in range(-1, 2):
                for ddx in range(-1, 2):
                    if ddx == 0 and ddy == 0:
                        continue
                    dirs_x[nd] = ddx
                    dirs_y[nd] = ddy
                    nd += 1
        else:
            pr = p // width
            pc = p - pr * width
            dx = 0 if uc == pc else (1 if uc > pc else -1)
            dy = 0 if ur == pr else (1 if ur > pr else -1)
            if dx != 0 and dy != 0:
                fx = free[u + dx] != 0
                fy = free[u + dy * width] != 0
                if fy:
                    dirs_x[nd] = 0
                    dirs_y[nd] = dy
                    nd += 1
                if fx:
                    dirs_x[nd] = dx
                    dirs_y[nd] = 0
                    nd += 1
                if fx and fy:
                    dirs_x[nd] = dx
                    dirs_y[nd] = dy
                    nd += 1
            elif dx != 0:
                nxt = free[u + dx] != 0
                top = free[u - width] != 0
                bot = free[u + width] != 0
                if nxt:
                    dirs_x[nd] = dx
                    dirs_y[nd] = 0
                    nd += 1
                    if top:
                        dirs_x[nd] = dx
                        dirs_y[nd] = -1
                        nd += 1
                    if bot:
                        dirs_x[nd] = dx
                        dirs_y[nd] = 1
                        nd += 1
                if top:
                    dirs_x[nd] = 0
                    dirs_y[nd] = -1
                    nd += 1
                if bot:
                    dirs_x[nd] = 0
                    dirs_y[nd] = 1
                    nd += 1
            else:
                nxt = free[u + dy * width] != 0
                lft = free[u - 1] != 0
                rgt = free[u + 1] != 0
                if nxt:
                    dirs_x[nd] = 0
                    dirs_y[nd] = dy
                    nd += 1
                    if lft:
                        dirs_x[nd] = -1
                        dirs_y[nd] = dy
                        nd += 1
                    if rgt:
                        dirs_x[nd] = 1
                        dirs_y[nd] = dy
                        nd += 1
                if lft:
                    dirs_x[nd] = -1
                    dirs_y[nd] = 0
                    nd += 1
                if rgt:
                    dirs_x[nd] = 1
                    dirs_y[nd] = 0
                    nd += 1
        for k in range(nd):
            ddx = dirs_x[k]
            ddy = dirs_y[k]
            if ddx != 0 and ddy != 0:
                v = _jump_diag(free, width, u, ddx, ddy, goal)
            else:
                v = _jump_straight(free, width, u, ddx, ddy, goal)
            if v < 0:
                continue
            vr = v // width
            vc = v - vr * width
            a = abs(vr - ur)
            b = abs(vc - uc)
            gv = gu + (a + b) + (sqrt2 - 2.0) * min(a, b)
            known = seen[v] == stamp
            if known and (pos[v] == -2 or gv >= g[v] - 1e-12):
                continue
            a = abs(vr - gr)
            b = abs(vc - gc)
            hv = (a + b) + (sqrt2 - 2.0) * min(a, b)
            if not known:
                seen[v] = stamp
                pos[v] = -1
            g[v] = gv
            parent[v] = u
            i = pos[v]
            if i < 0:
                i = size
                size += 1
                heap_n[i] = v
                pos[v] = i
            heap_f[i] = gv + hv
            heap_g[i] = gv
            _sift_up(heap_n, heap_f, heap_g, pos, i)
    return np.inf, expanded


@_jit
def _trace(parent, goal, out):  # pragma: no cover - compiled
    """Write the path ending at ``goal`` into ``out`` backwards; returns its first index."""
    i = out.shape[0]
    u = goal
    while u >= 0:
        i -= 1
        out[i] = u
        u = parent[u]
    return i


@_jit
def _trace_jumps(parent, goal, width, out):  # pragma: no cover - compiled
    """Like :func:`_trace`, filling the straight or diagonal runs between jump points."""
    i = out.shape[0]
    u = goal
    i -= 1
    out[i] = u
    while parent[u] >= 0:
        p = parent[u]
        ur = u // width
        pr = p // width
        dr = 0 if ur == pr else (1 if pr > ur else -1)
        dc = 0 if u - ur * width == p - pr * width else (1 if p - pr * width > u - ur * width else -1)
        step = dr * width + dc
        v = u
        while v != p:
            v += step
            i -= 1
            out[i] = v
        u = p
    return i


@_jit
def _field_from(g, seen, stamp, out):  # pragma: no cover - compiled
    for u in range(g.shape[0]):
        out[u] = g[u] if seen[u] == stamp else np.inf


@_jit
def _store_landmark(g, seen, stamp, lm, n_lm, k, nearest):  # noqa: PLR0917  # pragma: no cover
    """Copy a Dijkstra result into landmark column ``k``; keep ``nearest`` = min over landmarks."""
    for u in range(g.shape[0]):
        d = g[u] if seen[u] == stamp else np.inf
        lm[u * n_lm + k] = d
        nearest[u] = min(nearest[u], d)


class GridSearch:
    """Exact searches on one traversable grid (``True`` = free), reusing its work arrays.

    Cells are ``(row, col)`` of the unpadded grid. Not thread-safe: one instance per thread.
    """

    def __init__(self, free: np.ndarray) -> None:
        free = np.asarray(free, dtype=bool)
        if free.ndim != 2:
            raise ValueError(f"expected a 2-D grid, got shape {free.shape}")
        self.rows, self.cols = int(free.shape[0]), int(free.shape[1])
        self._width = self.cols + 2
        padded = np.zeros((self.rows + 2, self._width), dtype=np.uint8)
        padded[1:-1, 1:-1] = free
        self._free = padded.ravel()
        n = self._free.shape[0]
        self._g = np.empty(n, dtype=np.float64)
        self._parent = np.empty(n, dtype=np.int32)
        self._seen = np.zeros(n, dtype=np.int32)
        self._pos = np.empty(n, dtype=np.int32)
        self._heap_n = np.empty(n, dtype=np.int32)
        self._heap_f = np.empty(n, dtype=np.float64)
        self._heap_g = np.empty(n, dtype=np.float64)
        self._stamp = 0
        self._lm: np.ndarray | None = None
        self._n_lm = 0
        self.expanded = 0
        """Nodes expanded by the last search (for benchmarks and tests)."""

    @property
    def free(self) -> np.ndarray:
        """The traversable grid (a read-only view, unpadded)."""
        view = self._free.reshape(self.rows + 2, self._width)[1:-1, 1:-1].view(bool)
        view.flags.writeable = False
        return view

    def is_free(self, row: int, col: int) -> bool:
        """Whether a cell lies inside the grid and is free."""
        if not (0 <= row < self.rows and 0 <= col < self.cols):
            return False
        return bool(self._free[(row + 1) * self._width + col + 1])

    def _index(self, cell: tuple[int, int]) -> int:
        row, col = int(cell[0]), int(cell[1])
        if not (0 <= row < self.rows and 0 <= col < self.cols):
            raise ValueError(f"cell {(row, col)} lies outside the {self.rows}×{self.cols} grid")
        return (row + 1) * self._width + col + 1

    def _cell(self, index: int) -> tuple[int, int]:
        r, c = divmod(int(index), self._width)
        return (r - 1, c - 1)

    def _next_stamp(self) -> int:
        self._stamp += 1
        if self._stamp >= 2**31 - 1:
            self._seen[:] = 0
            self._stamp = 1
        return self._stamp

    def _run(self, start: int, goal: int, mode: int, field: np.ndarray | None, *,
             kernel: Callable[..., Any] | None = None, n_lm: int = 0) -> float:
        stamp = self._next_stamp()
        field_arr = field if field is not None else self._g[:1]
        fn = kernel or _search
        cost, expanded = fn(self._free, self._width, start, goal, mode, field_arr, n_lm, self._g,
                            self._parent, self._seen, self._pos, stamp, self._heap_n, self._heap_f,
                            self._heap_g)
        self.expanded = int(expanded)
        return float(cost)

    def length(self, start: tuple[int, int], goal: tuple[int, int]) -> float:
        """The optimal path length in cells (``inf`` when unreachable or an end is blocked)."""
        s, t = self._index(start), self._index(goal)
        if not (self._free[s] and self._free[t]):
            return math.inf
        if self._lm is not None:
            return self._run(s, t, _H_LANDMARKS, self._lm, n_lm=self._n_lm)
        return self._run_jps(s, t)

    def _run_jps(self, start: int, goal: int, kernel: Callable[..., Any] | None = None) -> float:
        stamp = self._next_stamp()
        fn = kernel or _jps
        cost, expanded = fn(self._free, self._width, start, goal, self._g, self._parent, self._seen,
                            self._pos, stamp, self._heap_n, self._heap_f, self._heap_g)
        self.expanded = int(expanded)
        return float(cost)

    def add_landmarks(self, count: int = 8) -> None:
        """Precompute ALT landmark distances so that many queries on this grid run faster.

        Landmarks are chosen farthest-first in the component of the first free cell (Goldberg
        and Harrelson 2005); each costs one Dijkstra over the grid. The bound
        ``max |d(L, goal) - d(L, v)|`` (with the octile distance) is consistent, so searches stay
        exact. Worth it from a few dozen long queries on a large grid.
        """
        n = self._free.shape[0]
        flat_free = np.flatnonzero(self._free)
        if count <= 0 or flat_free.size == 0:
            self._lm, self._n_lm = None, 0
            return
        lm = np.empty(n * count, dtype=np.float64)
        nearest = np.full(n, np.inf)
        self._run(int(flat_free[0]), -1, _H_NONE, None)
        probe = np.empty(n, dtype=np.float64)
        _field_from(self._g, self._seen, self._stamp, probe)
        finite = np.isfinite(probe)
        current = int(np.argmax(np.where(finite, probe, -1.0)))
        for k in range(count):
            self._run(current, -1, _H_NONE, None)
            _store_landmark(self._g, self._seen, self._stamp, lm, count, k, nearest)
            current = int(np.argmax(np.where(finite, nearest, -1.0)))
        self._lm, self._n_lm = lm, count

    def path(self, start: tuple[int, int], goal: tuple[int, int], *,
             field: np.ndarray | None = None,
             extra_blocked: np.ndarray | None = None) -> tuple[np.ndarray, float]:
        """An optimal path as an (n, 2) int array of (row, col), start first, and its length.

        ``field`` is a cost-to-go field of ``goal`` (from :meth:`cost_to_go` on this grid, or
        :meth:`padded_field` of it) used as the heuristic. ``extra_blocked`` holds flat indices
        (``row * cols + col``) of cells blocked for this search only (new obstacles). Returns an
        empty array and ``inf`` when there is no path.
        """
        s, t = self._index(start), self._index(goal)
        padded_extra = None
        if extra_blocked is not None and len(extra_blocked):
            rr, cc = np.divmod(np.asarray(extra_blocked, dtype=np.int64), self.cols)
            padded_extra = (rr + 1) * self._width + cc + 1
            padded_extra = padded_extra[self._free[padded_extra] != 0]
            self._free[padded_extra] = 0
        try:
            if not (self._free[s] and self._free[t]):
                return np.empty((0, 2), dtype=np.int64), math.inf
            jumps = False
            if field is not None:
                cost = self._run(s, t, _H_FIELD, self._padded_field(field))
            elif self._lm is not None:
                cost = self._run(s, t, _H_LANDMARKS, self._lm, n_lm=self._n_lm)
            else:
                cost = self._run_jps(s, t)
                jumps = True
        finally:
            if padded_extra is not None:
                self._free[padded_extra] = 1
        if not math.isfinite(cost):
            return np.empty((0, 2), dtype=np.int64), math.inf
        return self._trace_cells(t, jumps=jumps), cost

    def cost_to_go(self, goal: tuple[int, int]) -> np.ndarray:
        """The exact distance (cells) from every cell to ``goal``: (rows, cols) float, inf if cut off."""
        t = self._index(goal)
        if not self._free[t]:
            return np.full((self.rows, self.cols), np.inf)
        self._run(t, -1, _H_NONE, None)
        out = np.empty(self._free.shape[0], dtype=np.float64)
        _field_from(self._g, self._seen, self._stamp, out)
        return out.reshape(self.rows + 2, self._width)[1:-1, 1:-1].copy()

    def _padded_field(self, field: np.ndarray) -> np.ndarray:
        if field.shape == (self.rows, self.cols):
            padded = np.full((self.rows + 2, self._width), np.inf)
            padded[1:-1, 1:-1] = field
            return padded.ravel()
        if field.shape == self._free.shape:
            return field
        raise ValueError(f"field of shape {field.shape} does not fit the {self.rows}×{self.cols} grid")

    def padded_field(self, field: np.ndarray) -> np.ndarray:
        """A field in the padded flat layout, to pass to :meth:`path` repeatedly without copying."""
        return self._padded_field(field)

    def _trace_cells(self, goal: int, *, jumps: bool = False) -> np.ndarray:
        if jumps:  # runs between jump points can be long: size the buffer for any path
            buf = np.empty(self._free.shape[0], dtype=np.int64)
            first = _trace_jumps(self._parent, goal, self._width, buf)
        else:  # every cell of an A* path was expanded
            buf = np.empty(self._free.shape[0] if self.expanded > 4096 else 8192, dtype=np.int64)
            first = _trace(self._parent, goal, buf)
        flat = buf[first:]
        rows, cols = np.divmod(flat, self._width)
        return np.stack([rows - 1, cols - 1], axis=1)
