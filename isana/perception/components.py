"""Connected components of the horizontal TSM → obstacle boxes (the paper's Algorithm 2).

OpenCV labels the occupied cells of the top view (8-connected). Each component's voxels give
its height span; a component whose voxels leave a vertical gap of ``split_gap_layers`` empty
layers or more (a sign hanging above a table) becomes one obstacle per stack, so a head-level
obstacle is not hidden by what stands under it; a gap that something nearer in the same
columns may occlude does not split. Components with too few points or voxels are
noise and are dropped (small-blob removal).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from isana.perception.occupancy import VoxelGrid
from isana.types import Obstacle

__all__ = [
    "BoxRules",
    "OccupiedVoxels",
    "label_obstacles",
]


@dataclass(frozen=True, slots=True, eq=False)
class OccupiedVoxels:
    """The occupied voxels of a frame as parallel arrays (layer, row, column, points).

    A frame occupies a few thousand of the grid's ~10⁵ voxels; working on the list keeps the
    cost of everything after the counting independent of the grid size.
    """

    iy: np.ndarray
    iz: np.ndarray
    ix: np.ndarray
    points: np.ndarray

    @classmethod
    def from_dense(cls, occupied: np.ndarray, counts: np.ndarray) -> OccupiedVoxels:
        """From a boolean ``[iy, iz, ix]`` grid and its point counts."""
        iy, iz, ix = np.nonzero(occupied)
        return cls(iy, iz, ix, counts[iy, iz, ix])

    def subset(self, mask: np.ndarray) -> OccupiedVoxels:
        """The voxels where ``mask`` is true."""
        return OccupiedVoxels(self.iy[mask], self.iz[mask], self.ix[mask], self.points[mask])


@dataclass(frozen=True, slots=True)
class BoxRules:
    """What makes a blob an obstacle and when it is head level."""

    min_points: int
    min_voxels: int
    split_gap_layers: int
    head_low_m: float
    head_high_m: float


def _layer_runs(profile: np.ndarray, min_gap: int, hidden: np.ndarray) -> list[tuple[int, int]]:
    """Runs (first, last) of occupied layers, merging runs separated by fewer than ``min_gap``
    empty layers or by a gap that ``hidden`` (per layer) says something nearer may occlude."""
    layers = np.flatnonzero(profile)
    if layers.size == 0:
        return []
    runs: list[tuple[int, int]] = []
    start = prev = int(layers[0])
    for layer in layers[1:].tolist():
        gap = layer - prev - 1
        if gap >= min_gap and not hidden[prev + 1:layer].any():
            runs.append((start, prev))
            start = layer
        prev = layer
    runs.append((start, prev))
    return runs


_NOTHING_HIDDEN = np.zeros(1024, dtype=bool)


def _box(grid: VoxelGrid, rules: BoxRules, stamp_ns: int, *, layers: tuple[int, int],
         cols: tuple[int, int], rows: tuple[int, int]) -> tuple[float, Obstacle]:
    """(range, obstacle) spanning the given first..last layers, columns and rows."""
    cell = grid.cell_m
    first, last = layers
    cmin, cmax = cols
    rmin, rmax = rows
    bottom = 0.0 if first == 0 else grid.y0_m + first * cell
    top = grid.y0_m + (grid.ny * cell if last == grid.ny - 1 else (last + 0.5) * cell)
    obstacle = Obstacle(  # rounded to the micrometre: cell arithmetic leaves 0.15000000000000036
        x_m=round(grid.x0_m + (cmin + cmax + 1) * 0.5 * cell, 6),
        z_m=round(grid.z0_m + (rmin + rmax + 1) * 0.5 * cell, 6),
        width_m=round((cmax - cmin + 1) * cell, 6),
        length_m=round((rmax - rmin + 1) * cell, 6),
        bottom_m=round(bottom, 6),
        top_m=round(top, 6),
        head_level=rules.head_low_m - 1e-9 <= bottom < rules.head_high_m,
        stamp_ns=stamp_ns,
    )
    return obstacle.range_m, obstacle


def label_obstacles(voxels: OccupiedVoxels, grid: VoxelGrid, rules: BoxRules,
                    stamp_ns: int = 0) -> tuple[list[Obstacle], np.ndarray]:
    """Obstacles (nearest first) and which of the occupied voxels belong to one (a mask).

    The top view (cells with any occupied voxel) is labelled by OpenCV; the kept voxels are
    the denoised grid the maps are drawn from.
    """
    kept = np.zeros(voxels.iy.size, dtype=bool)
    if voxels.iy.size == 0:
        return [], kept
    nz, nx, ny = grid.nz, grid.nx, grid.ny
    column = voxels.iz * nx + voxels.ix
    column_voxels = np.bincount(column, minlength=nz * nx)
    top_view = (column_voxels > 0).astype(np.uint8).reshape(nz, nx)
    n_labels, labels, stats, _ = cv2.connectedComponentsWithStats(top_view, connectivity=8)
    voxel_label = labels.ravel()[column]
    # Whole components too small to hold an obstacle are dropped before any per-component work.
    label_voxels = np.bincount(voxel_label, minlength=n_labels)
    label_points = np.bincount(voxel_label, weights=voxels.points, minlength=n_labels)
    candidates = np.flatnonzero((label_voxels >= rules.min_voxels) & (label_points >= rules.min_points))
    found: list[tuple[float, Obstacle]] = []
    for label in candidates[candidates > 0].tolist():
        c0, r0, w, h = (int(v) for v in stats[label, :4])
        mine = np.flatnonzero(voxel_label == label)
        layers = voxels.iy[mine]
        profile = np.bincount(layers, minlength=ny) > 0
        runs = _layer_runs(profile, rules.split_gap_layers, _NOTHING_HIDDEN)
        if len(runs) > 1:
            # Layers that something nearer, in the same columns, may hide: a gap there is not
            # seen to be empty (a sign in front of a person must not cut the person in two).
            nearer = (voxels.iz < r0) & (voxels.ix >= c0) & (voxels.ix < c0 + w)
            hidden = np.bincount(voxels.iy[nearer], minlength=ny) > 0
            runs = _layer_runs(profile, rules.split_gap_layers, hidden)
        if len(runs) == 1:  # the usual case: the whole component is one obstacle
            kept[mine] = True
            found.append(_box(grid, rules, stamp_ns, layers=runs[0], cols=(c0, c0 + w - 1),
                              rows=(r0, r0 + h - 1)))
            continue
        for first, last in runs:
            run = mine[(layers >= first) & (layers <= last)]
            if int(voxels.points[run].sum()) < rules.min_points or run.size < rules.min_voxels:
                continue
            kept[run] = True
            rr, cc = voxels.iz[run], voxels.ix[run]
            found.append(_box(grid, rules, stamp_ns, layers=(first, last),
                              cols=(int(cc.min()), int(cc.max())), rows=(int(rr.min()), int(rr.max()))))
    found.sort(key=lambda item: (item[0], item[1].x_m))
    return [obstacle for _, obstacle in found], kept
