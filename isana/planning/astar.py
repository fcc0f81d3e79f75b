"""Exact 8-connected grid search: A* with octile costs and no corner cutting.

Moves go to the 8 neighbours; a straight move costs 1, a diagonal one √2, and a diagonal move
is allowed only when both cells it passes between are free (no corner cutting), as in the
MovingAI benchmarks (Sturtevant 2012). The kernels are compiled with numba when it is
installed and run as plain Python otherwise (same code, about a hundred times slower); they live
in :mod:`isana.planning._kernels` (``_search`` and ``_jps`` are importable from here too).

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
from isana.planning._kernels import _field_from, _jps, _search, _store_landmark, _trace, _trace_jumps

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
