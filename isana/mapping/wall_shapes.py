"""Walls told by their shape on layers whose names say nothing.

A plan that names its wall layers may still draw some partitions on a layer with no telling name
("Layer 1", a colour-numbered default). A wall drawn in plan is two long parallel lines its
thickness apart; furniture outlines, counters and annotation rarely are. So on an unrecognised
layer, straight lines of at least DOUBLE_LINE_MIN_M that run parallel (within 3°) to another such
line DOUBLE_LINE_GAP_M apart, overlapping it for at least half the shorter one, are walls.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from isana.mapping.door_shapes import DoorSwing
from isana.mapping.plan import PlanShape

__all__ = [
    "DOUBLE_LINE_GAP_M",
    "DOUBLE_LINE_MIN_M",
    "GAP_RULE",
    "OPENING_WIDTH_M",
    "double_line_walls",
    "wall_openings",
    "wall_segment_ends",
]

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


OPENING_WIDTH_M = (0.6, 1.8)  # a doorway's clear width between its jambs, up to a double door
GAP_RULE = "doorway gap between wall ends"
_OPENING_ALIGN_COS = float(np.cos(np.radians(10.0)))
_DRAWING_TOL_M = 0.02  # a 1.8 m opening drawn 1.81 m apart is still a double door
_RUN_ON_M = 0.05  # a wall drawn within half this of the point this far beyond a line's end runs on


def wall_openings(walls: list[PlanShape], rule: str) -> list[DoorSwing]:
    """Doorways drawn as bare gaps: two wall lines running at each other, ending a door's width
    apart, with nothing drawn between them. One doorway per gap (the two lines of a double wall
    give two gaps side by side: the wider-apart pair is kept once)."""
    from scipy.spatial import cKDTree

    e, h, sa, sb = wall_segment_ends(walls)
    if len(e) < 2 or len(e) > 200_000:
        return []
    lo, hi = OPENING_WIDTH_M[0], OPENING_WIDTH_M[1] + _DRAWING_TOL_M
    pairs = cKDTree(e).query_pairs(math.hypot(hi, DOUBLE_LINE_GAP_M[1]), output_type="ndarray")
    if not len(pairs):
        return []
    i, j = pairs[:, 0], pairs[:, 1]
    gap = e[j] - e[i]
    width = np.hypot(gap[:, 0], gap[:, 1])
    # the clear width is measured along the wall (a pair across a double wall's two faces is a
    # wall's thickness longer on the diagonal)
    along = np.abs((gap * h[i]).sum(axis=1))
    ok = (along >= lo) & (along <= hi)
    u = gap / np.maximum(width, 1e-9)[:, None]
    ok &= ((h[i] * u).sum(axis=1) >= _OPENING_ALIGN_COS) & ((h[j] * -u).sum(axis=1) >= _OPENING_ALIGN_COS)
    i, j = i[ok], j[ok]
    # each line must really stop: no wall runs on from its end (a face drawn in pieces, a
    # junction with a mullion or a cross wall is no jamb: pairs across a double wall's two faces
    # there were false doorways in a wall drawn whole), and it must not butt into a wall running
    # across its end (two partitions meeting a corridor's walls face each other across it)
    ends = np.unique(np.concatenate([i, j]))
    runs_on = np.zeros(len(e), dtype=bool)
    runs_on[ends] = _crossed(e[ends] + _RUN_ON_M * h[ends], sa, sb, tol=_RUN_ON_M / 2)
    runs_on[ends] |= _butts(ends, e, h, (sa, sb))
    keep = ~(runs_on[i] | runs_on[j])
    i, j = i[keep], j[keep]
    mids = (e[i] + e[j]) / 2
    clear = ~_crossed(mids, sa, sb)
    found = [(e[a], e[b]) for a, b in zip(i[clear], j[clear], strict=True)]
    return [
        DoorSwing(float(p[0]), float(p[1]), float(np.hypot(*(q - p))), ((float(q[0]), float(q[1])),), rule)
        for p, q in _one_per_doorway(found)
    ]


def wall_segment_ends(walls: list[PlanShape]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every straight wall segment's two end points, each with the unit vector along the segment
    towards that end (``heads``), and the segments themselves: (ends, heads, seg_a, seg_b)."""
    ends: list[np.ndarray] = []
    heads: list[np.ndarray] = []
    seg_a: list[np.ndarray] = []
    seg_b: list[np.ndarray] = []
    for s in walls:
        if s.arc is not None or len(s.points_m) < 2 or s.dxftype == "HATCH":
            continue
        pts = np.vstack([s.points_m, s.points_m[:1]]) if s.closed else s.points_m
        for a, b in itertools.pairwise(pts):
            d = b - a
            n = float(np.hypot(*d))
            if n < 0.05:
                continue
            seg_a.append(a)
            seg_b.append(b)
            ends += [a, b]
            heads += [-d / n, d / n]
    if not ends:
        empty = np.zeros((0, 2))
        return empty, empty, empty, empty
    return np.array(ends), np.array(heads), np.array(seg_a), np.array(seg_b)


def _butts(ends: np.ndarray, e: np.ndarray, h: np.ndarray, segs: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Per end (indices into ``e``), whether another wall passes through it, reaching at least
    _RUN_ON_M to both sides of the line (a T-junction). A jamb's cap, or a corner, reaches one
    side only."""
    from scipy.spatial import cKDTree

    sa, sb = segs
    out = np.zeros(len(ends), dtype=bool)
    if not len(ends):
        return out
    d = sb - sa
    length = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)
    mids = (sa + sb) / 2
    tree = cKDTree(mids)
    for k, idx in enumerate(ends):
        p, head = e[idx], h[idx]
        near = np.asarray(tree.query_ball_point(p, float(length.max()) / 2 + _RUN_ON_M), dtype=int)
        near = near[near != idx // 2]  # not the line's own segment
        if not len(near):
            continue
        rel = p - sa[near]
        t = np.clip((rel * d[near]).sum(axis=1) / length[near] ** 2, 0.0, 1.0)
        off = rel - t[:, None] * d[near]
        touching = near[np.hypot(off[:, 0], off[:, 1]) < _RUN_ON_M / 2]
        if not len(touching):
            continue
        normal = np.array([-head[1], head[0]])
        reach = np.concatenate([(sa[touching] - p) @ normal, (sb[touching] - p) @ normal])
        out[k] = bool(reach.min() < -_RUN_ON_M and reach.max() > _RUN_ON_M)
    return out


def _crossed(mids: np.ndarray, sa: np.ndarray, sb: np.ndarray, tol: float = 0.05) -> np.ndarray:
    """Per point, whether any wall segment passes within ``tol`` of it (a window, a sill across a
    gap's middle)."""
    from scipy.spatial import cKDTree

    if not len(mids):
        return np.zeros(0, dtype=bool)
    d = sb - sa
    length = np.hypot(d[:, 0], d[:, 1])
    pieces = np.maximum(np.ceil(length / 0.5), 1).astype(int)  # index points at most 0.5 m apart
    owner = np.repeat(np.arange(len(sa)), pieces + 1)
    frac = np.concatenate([np.linspace(0.0, 1.0, n + 1) for n in pieces])
    pts = sa[owner] + frac[:, None] * d[owner]
    near = cKDTree(pts).query_ball_point(mids, 0.3)
    out = np.zeros(len(mids), dtype=bool)
    for k, hits in enumerate(near):
        if not hits:
            continue
        segs = np.unique(owner[hits])
        rel = mids[k] - sa[segs]
        t = np.clip((rel * d[segs]).sum(axis=1) / np.maximum(length[segs] ** 2, 1e-12), 0.0, 1.0)
        off = rel - t[:, None] * d[segs]
        out[k] = bool((np.hypot(off[:, 0], off[:, 1]) < tol).any())
    return out


def _one_per_doorway(gaps: list[tuple[np.ndarray, np.ndarray]]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Gaps whose middles lie within a wall's thickness of each other are one doorway (the widest)."""
    from scipy.spatial import cKDTree

    if not gaps:
        return []
    gaps = sorted(gaps, key=lambda g: -float(np.hypot(*(g[1] - g[0]))))
    mids = np.array([(p + q) / 2 for p, q in gaps])
    tree = cKDTree(mids)
    gone = np.zeros(len(gaps), dtype=bool)
    kept = []
    for k, g in enumerate(gaps):
        if gone[k]:
            continue
        kept.append(g)
        gone[tree.query_ball_point(mids[k], DOUBLE_LINE_GAP_M[1])] = True
    return kept
