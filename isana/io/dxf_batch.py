"""The reader's hot paths in batches: shapes scaled and checked in one numpy pass, plain arcs
and circles from cached templates, block matrices from plain floats.

Each gives the same numbers as the per-entity code in :mod:`isana.io.dxf_shapes` (the same
floating-point operations on the same values); only the number of numpy calls per entity drops.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np

from isana.io.dxf_shapes import Local, arc_point_count, sweep_deg
from isana.mapping.plan import PlanArc, PlanShape

__all__ = ["ArcTemplates", "ShapeBatch", "StackedBlock", "plain_insert_matrix"]

_PLAIN = (0.0, 0.0, 1.0)
_MAX_TEMPLATES = 4096


class ShapeBatch:
    """Primitives kept in drawing order, turned into PlanShapes in metres all at once."""

    def __init__(self) -> None:
        self._locals: list[Local] = []
        self._handles: list[str] = []

    def add(self, loc: Local, handle: str) -> None:
        self._locals.append(loc)
        self._handles.append(handle)

    def finish(
        self,
        scale: float,
        hidden: set[str],
        fix: Callable[[str], str],
        skipped: Counter[str],
        layers_used: set[str],
    ) -> list[PlanShape]:
        """The shapes in order: hidden layers and empty or non-finite geometry left out (counted)."""
        kept: list[Local] = []
        handles: list[str] = []
        n_hidden = n_bad = 0
        for loc, handle in zip(self._locals, self._handles, strict=True):
            if loc.layer in hidden:
                n_hidden += 1
            elif loc.pts.ndim != 2 or len(loc.pts) == 0:
                n_bad += 1
            else:
                kept.append(loc)
                handles.append(handle)
        self._locals, self._handles = [], []
        if n_hidden:
            skipped["on hidden layers"] += n_hidden
        if kept:
            shapes, n_nonfinite = self._shapes(kept, handles, scale, fix, layers_used)
            n_bad += n_nonfinite
        else:
            shapes = []
        if n_bad:
            skipped["non-finite geometry"] += n_bad
        return shapes

    def _shapes(
        self,
        kept: list[Local],
        handles: list[str],
        scale: float,
        fix: Callable[[str], str],
        layers_used: set[str],
    ) -> tuple[list[PlanShape], int]:
        lens = np.fromiter((len(loc.pts) for loc in kept), dtype=np.int64, count=len(kept))
        ends = np.cumsum(lens)
        starts = ends - lens
        xy = np.concatenate([loc.pts for loc in kept])[:, :2] * scale
        with np.errstate(invalid="ignore", over="ignore"):
            finite = np.isfinite(np.add.reduceat(xy[:, 0] + xy[:, 1], starts)).tolist()
        arcs = self._arcs(kept, scale)
        layers = {name: fix(name) for name in {loc.layer for loc in kept}}
        blocks = {name: fix(name) for name in {loc.block for loc in kept}}
        out: list[PlanShape] = []
        bad = 0
        for loc, handle, ok, s, e, arc in zip(
            kept, handles, finite, starts.tolist(), ends.tolist(), arcs, strict=True
        ):
            if not ok:
                bad += 1
                continue
            layer = layers[loc.layer]
            out.append(PlanShape(xy[s:e], loc.closed, layer, loc.dxftype, handle, blocks[loc.block], arc))
        layers_used.update(layers[loc.layer] for loc, ok in zip(kept, finite, strict=True) if ok)
        return out, bad

    @staticmethod
    def _arcs(locs: list[Local], scale: float) -> list[PlanArc | None]:
        out: list[PlanArc | None] = [None] * len(locs)
        idx = [i for i, loc in enumerate(locs) if loc.arc is not None]
        if not idx:
            return out
        rows = (np.stack([locs[i].arc for i in idx])[:, :, :2] * scale).tolist()  # type: ignore[misc]
        for i, ((cx, cy), (sx, sy), (ex, ey), (mx, my)) in zip(idx, rows, strict=True):
            loc = locs[i]
            out[i] = PlanArc(
                centre_x_m=cx,
                centre_y_m=cy,
                radius_m=math.hypot(sx - cx, sy - cy),
                start_x_m=sx,
                start_y_m=sy,
                end_x_m=ex,
                end_y_m=ey,
                sweep_deg=360.0 if loc.arc_full else sweep_deg((cx, cy), (sx, sy), (mx, my), (ex, ey)),
                full=loc.arc_full,
                ratio=loc.ratio,
            )
        return out


class StackedBlock:
    """A block's primitives stacked into one array, so that each reference transforms them with
    one matrix product (row by row the same numbers as one product per primitive)."""

    def __init__(self, name: str, prims: list[Local]) -> None:
        self.prims = prims
        self.rows: list[tuple[int, int, int, int, Local, str]] = []
        self.stackable = all(loc.pts.ndim == 2 and loc.pts.shape[1] == 3 for loc in prims) and all(
            loc.arc is None or (loc.arc.ndim == 2 and loc.arc.shape[1] == 3) for loc in prims
        )
        start, arc_at = 0, 0
        for loc in prims:
            end = start + (len(loc.pts) if self.stackable else 0)
            slot, arc_end = -1, -1
            if loc.arc is not None:
                slot, arc_end = arc_at, arc_at + len(loc.arc)
                arc_at = arc_end
            chain = name if not loc.block else f"{name}/{loc.block}"
            self.rows.append((start, end, slot, arc_end, loc, chain))
            start = end
        arcs = [loc.arc for loc in prims if loc.arc is not None]
        self.pts = np.concatenate([loc.pts for loc in prims]) if self.stackable else None
        self.arcs = np.concatenate(arcs) if arcs and self.stackable else None

    def place(self, m: np.ndarray, layer: str) -> list[Local]:
        """The primitives under the reference matrix ``m`` (layer "0" takes the reference's)."""
        rot, shift = m[:3, :3], m[3, :3]
        pts = None if self.pts is None else self.pts @ rot + shift
        arcs = None if self.arcs is None else self.arcs @ rot + shift
        out = []
        for start, end, slot, arc_end, loc, chain in self.rows:
            if pts is None:  # an odd primitive: each on its own
                p = loc.pts @ rot + shift if loc.pts.ndim == 2 and len(loc.pts) else loc.pts
                arc = None if loc.arc is None else loc.arc @ rot + shift
            else:
                p = pts[start:end]
                arc = None if slot < 0 or arcs is None else arcs[slot:arc_end]
            out.append(
                Local(
                    p,
                    loc.closed,
                    layer if loc.layer == "0" else loc.layer,
                    loc.dxftype,
                    arc,
                    loc.arc_full,
                    loc.ratio,
                    chain,
                )
            )
        return out


class ArcTemplates:
    """ARC and CIRCLE in the WCS plane as a cached template around the origin plus the centre
    (furniture repeats the same circle thousands of times)."""

    def __init__(self, tol: float) -> None:
        self.tol = tol
        self._cache: dict[tuple[float, float, float, bool], tuple[np.ndarray, np.ndarray]] = {}

    @staticmethod
    def plain(e: Any) -> bool:
        """Whether the entity lies in the WCS plane (extrusion (0, 0, 1))."""
        return tuple(vars(e.dxf).get("extrusion", _PLAIN)) == _PLAIN

    def local(self, e: Any, layer: str, t: str) -> Local:
        dxf = e.dxf
        c = dxf.center
        cx, cy, cz = float(c[0]), float(c[1]), float(c[2])
        r = float(dxf.radius)
        full = t == "CIRCLE"
        if full:
            a0, span = 0.0, 2 * math.pi
        else:
            a0 = math.radians(float(dxf.start_angle))
            span = (math.radians(float(dxf.end_angle)) - a0) % (2 * math.pi) or 2 * math.pi
        key = (r, a0, span, full)
        tpl = self._cache.get(key)
        if tpl is None:
            tpl = self._template(r, a0, span, full)
            if len(self._cache) < _MAX_TEMPLATES:
                self._cache[key] = tpl
        centre = np.array((cx, cy, cz))
        pts_t, arc_t = tpl
        return Local(pts_t + centre, full, layer, t, arc=arc_t + centre, arc_full=full)

    def _template(self, r: float, a0: float, span: float, full: bool) -> tuple[np.ndarray, np.ndarray]:
        n = arc_point_count(r, span, self.tol, full)
        k = np.arange(n) if full else np.arange(n + 1)
        ang = a0 + span * k / n
        pts = np.column_stack([r * np.cos(ang), r * np.sin(ang), np.zeros(len(ang))])
        a1 = a0 + span
        am = a0 + span / 2
        arc = np.array(
            [
                [0.0, 0.0, 0.0],
                [r * math.cos(a0), r * math.sin(a0), 0.0],
                [r * math.cos(a1), r * math.sin(a1), 0.0],
                [r * math.cos(am), r * math.sin(am), 0.0],
            ]
        )
        if full:
            arc[3] = (-r, 0.0, 0.0)
        return pts, arc


def plain_insert_matrix(dxf: dict[str, Any], base: tuple[float, float, float]) -> np.ndarray | None:
    """A block reference's 4 × 4 row-vector matrix for extrusion (0, 0, 1), as
    :func:`isana.io.dxf_shapes.insert_matrix` computes it; None for any other extrusion."""
    if tuple(dxf.get("extrusion", _PLAIN)) != _PLAIN:
        return None
    sx = float(dxf.get("xscale", 1.0))
    sy = float(dxf.get("yscale", 1.0))
    sz = float(dxf.get("zscale", 1.0))
    a = math.radians(float(dxf.get("rotation", 0.0)))
    c, s = math.cos(a), math.sin(a)
    m = np.array(
        [[sx * c, sx * s, 0.0, 0.0], [-sy * s, sy * c, 0.0, 0.0], [0.0, 0.0, sz, 0.0], [0.0, 0.0, 0.0, 1.0]]
    )
    ip = dxf.get("insert", (0.0, 0.0, 0.0))
    m[3, :3] = np.array([ip[0], ip[1], ip[2]], dtype=np.float64) - np.array(base) @ m[:3, :3]
    return m
