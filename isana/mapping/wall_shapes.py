"""Walls told by their shape on layers whose names say nothing.

A plan that names its wall layers may still draw some partitions on a layer with no telling name
("Layer 1", a colour-numbered default). A wall drawn in plan is two long parallel lines its
thickness apart; furniture outlines, counters and annotation rarely are. So on an unrecognised
layer, straight lines of at least DOUBLE_LINE_MIN_M that run parallel (within 3°) to another such
line DOUBLE_LINE_GAP_M apart, overlapping it for at least half the shorter one, are walls.
"""

from __future__ import annotations

import itertools

import numpy as np

from isana.mapping.plan import PlanShape

__all__ = ["DOUBLE_LINE_GAP_M", "DOUBLE_LINE_MIN_M", "double_line_walls"]

DOUBLE_LINE_MIN_M = 1.0  # shorter lines are details (jambs, fixtures)
DOUBLE_LINE_GAP_M = (0.05, 0.45)  # a partition's to an exterior wall's thickness
_MAX_SEGMENTS = 4000  # more candidate lines than this: too many to pair (a hatch, a pattern)


def double_line_walls(shapes: list[PlanShape]) -> list[bool]:
    """Per shape, whether one of its straight segments is half of a double wall line."""
    segs: list[tuple[int, np.ndarray, np.ndarray]] = []
    for i, s in enumerate(shapes):
        if s.arc is not None or s.block or len(s.points_m) < 2 or s.dxftype == "HATCH":
            continue
        pts = np.vstack([s.points_m, s.points_m[:1]]) if s.closed else s.points_m
        for a, b in itertools.pairwise(pts):
            if float(np.hypot(*(b - a))) >= DOUBLE_LINE_MIN_M:
                segs.append((i, a, b))
    out = [False] * len(shapes)
    if len(segs) < 2 or len(segs) > _MAX_SEGMENTS:
        return out
    a = np.array([s[1] for s in segs])
    b = np.array([s[2] for s in segs])
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    u = d / length[:, None]
    mid = (a + b) / 2
    paired = np.zeros(len(segs), dtype=bool)
    for r0 in range(0, len(segs), 256):  # rows in blocks: memory 256 × n
        rows = slice(r0, min(r0 + 256, len(segs)))
        pair = _pairs(a[rows], u[rows], length[rows], (a, b, u, mid, length))
        pair[np.arange(pair.shape[0]), np.arange(rows.start, rows.stop)] = False
        paired[rows] |= pair.any(axis=1)
        paired |= pair.any(axis=0)
    for k in np.flatnonzero(paired):
        out[segs[k][0]] = True
    return out


def _pairs(
    a_i: np.ndarray,
    u_i: np.ndarray,
    len_i: np.ndarray,
    every: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
) -> np.ndarray:
    """[i, j]: segment j runs parallel to i, a wall's thickness from it, overlapping it."""
    a, b, u, mid, length = every
    cos = np.abs(u_i @ u.T)
    rel = mid[None, :, :] - a_i[:, None, :]
    across = np.abs(rel[:, :, 0] * u_i[:, None, 1] - rel[:, :, 1] * u_i[:, None, 0])
    along_a = ((a[None, :, :] - a_i[:, None, :]) * u_i[:, None, :]).sum(axis=2)
    along_b = ((b[None, :, :] - a_i[:, None, :]) * u_i[:, None, :]).sum(axis=2)
    lo = np.maximum(np.minimum(along_a, along_b), 0.0)
    hi = np.minimum(np.maximum(along_a, along_b), len_i[:, None])
    shorter = np.minimum(len_i[:, None], length[None, :])
    return (
        (cos >= np.cos(np.radians(3.0)))
        & (across >= DOUBLE_LINE_GAP_M[0])
        & (across <= DOUBLE_LINE_GAP_M[1])
        & (hi - lo >= 0.5 * shorter)
    )
