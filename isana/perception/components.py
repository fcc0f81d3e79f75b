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
    "label_obstacles",
]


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


def label_obstacles(occupied: np.ndarray, counts: np.ndarray, grid: VoxelGrid, rules: BoxRules,
                    stamp_ns: int = 0) -> tuple[list[Obstacle], np.ndarray]:
    """Obstacles (nearest first) and the voxels kept for them, from occupied voxels ``[iy, iz, ix]``.

    ``counts`` holds the points per voxel (same shape). The returned mask marks the voxels
    that belong to a reported obstacle: the denoised grid the maps are drawn from.
    """
    column_voxels = occupied.sum(axis=0, dtype=np.int32)
    top_view = (column_voxels > 0).view(np.uint8)
    kept = np.zeros(occupied.shape, dtype=bool)
    if not top_view.any():
        return [], kept
    n_labels, labels, stats, _ = cv2.connectedComponentsWithStats(top_view, connectivity=8)
    # Whole components too small to hold an obstacle are dropped before any per-component work.
    column_points = np.where(occupied, counts, 0).sum(axis=0)
    flat_labels = labels.ravel()
    label_voxels = np.bincount(flat_labels, weights=column_voxels.ravel(), minlength=n_labels)
    label_points = np.bincount(flat_labels, weights=column_points.ravel(), minlength=n_labels)
    candidates = np.flatnonzero((label_voxels >= rules.min_voxels) & (label_points >= rules.min_points))
    found: list[tuple[float, Obstacle]] = []
    for label in candidates[candidates > 0].tolist():
        c0, r0, w, h = (int(v) for v in stats[label, :4])
        block = labels[r0:r0 + h, c0:c0 + w] == label
        vox = occupied[:, r0:r0 + h, c0:c0 + w][:, block]  # (ny, cells)
        profile = vox.any(axis=1)
        runs = _layer_runs(profile, rules.split_gap_layers, _NOTHING_HIDDEN)
        if len(runs) > 1:
            # Layers that something nearer, in the same columns, may hide: a gap there is not
            # seen to be empty (a sign in front of a person must not cut the person in two).
            hidden = occupied[:, :r0, c0:c0 + w].any(axis=(1, 2))
            runs = _layer_runs(profile, rules.split_gap_layers, hidden)
        if len(runs) == 1:  # the usual case: the whole component is one obstacle
            first, last = runs[0]
            kept_block = kept[:, r0:r0 + h, c0:c0 + w]
            kept_block[:, block] = vox
            found.append(_box(grid, rules, stamp_ns, layers=(first, last), cols=(c0, c0 + w - 1),
                              rows=(r0, r0 + h - 1)))
            continue
        rows, cols = np.nonzero(block)
        pts = counts[:, r0:r0 + h, c0:c0 + w][:, block]
        for first, last in runs:
            run_vox = vox[first:last + 1]
            in_run = run_vox.any(axis=0)
            n_points = int(pts[first:last + 1][run_vox].sum())
            if n_points < rules.min_points or int(run_vox.sum()) < rules.min_voxels:
                continue
            rr, cc = rows[in_run], cols[in_run]
            kept[first:last + 1, r0 + rr, c0 + cc] = run_vox[:, in_run]
            found.append(_box(grid, rules, stamp_ns, layers=(first, last),
                              cols=(c0 + int(cc.min()), c0 + int(cc.max())),
                              rows=(r0 + int(rr.min()), r0 + int(rr.max()))))
    found.sort(key=lambda item: (item[0], item[1].x_m))
    return [obstacle for _, obstacle in found], kept
