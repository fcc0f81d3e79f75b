"""Floors of one building drawn in different coordinates, moved onto one frame.

Each floor's stairs and elevators (symbol clusters on stairs/elevator layers or blocks, and
labels naming them: "Stairs 2", "楼梯间", "Lift") are the fixed points of a building. For every
floor after the first, the translation that lays the most of its connector points onto the
first floor's (same kind, within CONNECTOR_MATCH_M) is chosen; a floor whose points already agree
stays where it is. With no connector points to go by, floors whose outlines have the same size
are laid outline on outline. What was done is kept per source (``offset_m``, ``aligned_by``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace

import numpy as np

from isana.mapping.classify import Classified
from isana.mapping.connectors import CONNECTOR_MATCH_M
from isana.mapping.plan import FloorPlan, PlanArc, PlanShape

__all__ = ["Alignment", "align_floors", "connector_points", "shift_plan"]

_STAIRS_RE = re.compile(r"stair|treppe|trappe|escal|楼梯", re.IGNORECASE)
_ELEVATOR_RE = re.compile(r"\blift|elevator|aufzug|ascens|elevador|电梯", re.IGNORECASE)
_CLUSTER_M = 0.8


@dataclass(frozen=True, slots=True)
class Alignment:
    """How one floor was moved: ``offset_m`` added to its drawing's coordinates, and why."""

    offset_m: tuple[float, float]
    aligned_by: str


def connector_points(cls: Classified) -> list[tuple[str, float, float]]:
    """(kind, x, y) of each stairs/elevator symbol cluster and of each label naming one."""
    out: list[tuple[str, float, float]] = []
    for kind, shapes in (("stairs", cls.stairs), ("elevator", cls.elevators)):
        boxes = [(s.points_m.min(axis=0), s.points_m.max(axis=0)) for s in shapes if len(s.points_m)]
        for lo, hi in _clusters(boxes):
            out.append((kind, float(lo[0] + hi[0]) / 2, float(lo[1] + hi[1]) / 2))
    for t in cls.labels:
        named = "stairs" if _STAIRS_RE.search(t.text) else "elevator" if _ELEVATOR_RE.search(t.text) else ""
        if named and not any(k == named and math.hypot(x - t.x_m, y - t.y_m) < 3.0 for k, x, y in out):
            out.append((named, t.x_m, t.y_m))
    return out


def _clusters(boxes: list[tuple[np.ndarray, np.ndarray]]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Boxes merged while they lie within _CLUSTER_M of each other."""
    merged: list[tuple[np.ndarray, np.ndarray]] = []
    for lo, hi in sorted(boxes, key=lambda b: (float(b[0][0]), float(b[0][1]))):
        for i, (mlo, mhi) in enumerate(merged):
            if np.all(lo <= mhi + _CLUSTER_M) and np.all(mlo <= hi + _CLUSTER_M):
                merged[i] = (np.minimum(lo, mlo), np.maximum(hi, mhi))
                break
        else:
            merged.append((lo.copy(), hi.copy()))
    return merged


def _matches(
    ref: list[tuple[str, float, float]], pts: list[tuple[str, float, float]], dx: float, dy: float
) -> int:
    n = 0
    for k, x, y in pts:
        if any(rk == k and math.hypot(x + dx - rx, y + dy - ry) <= CONNECTOR_MATCH_M for rk, rx, ry in ref):
            n += 1
    return n


def _outline(plan: FloorPlan) -> tuple[float, float, float, float] | None:
    pts = [s.points_m for s in plan.shapes if len(s.points_m)]
    if not pts:
        return None
    allp = np.concatenate(pts)
    lo = np.percentile(allp, 1, axis=0)
    hi = np.percentile(allp, 99, axis=0)
    return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


def align_floors(plans: list[FloorPlan], classified: list[Classified]) -> list[Alignment]:
    """One Alignment per plan (the first stays put)."""
    ref = connector_points(classified[0])
    ref_box = _outline(plans[0])
    out = [Alignment((0.0, 0.0), "the first floor: its own coordinates")]
    for plan, cls in zip(plans[1:], classified[1:], strict=True):
        pts = connector_points(cls)
        here = _matches(ref, pts, 0.0, 0.0)
        best = (here, 0.0, 0.0)
        for k, x, y in pts:
            for rk, rx, ry in ref:
                if rk == k:
                    dx, dy = rx - x, ry - y
                    n = _matches(ref, pts, dx, dy)
                    if n > best[0] or (n == best[0] and math.hypot(dx, dy) < math.hypot(best[1], best[2])):
                        best = (n, dx, dy)
        n, dx, dy = best
        if n >= min(2, len(pts), len(ref)) and n > here and n > 0:
            out.append(Alignment((round(dx, 3), round(dy, 3)), f"{n} stairs/elevator positions matched"))
            continue
        if here > 0:
            out.append(Alignment((0.0, 0.0), f"{here} stairs/elevator positions already agree"))
            continue
        out.append(_by_outline(ref_box, _outline(plan)))
    return out


def _by_outline(
    ref: tuple[float, float, float, float] | None, box: tuple[float, float, float, float] | None
) -> Alignment:
    """Outline on outline when two floors have the same size but lie apart; else unmoved."""
    if ref is None or box is None:
        return Alignment((0.0, 0.0), "no stairs or elevators to match: left in its own coordinates")
    rw, rh = ref[2] - ref[0], ref[3] - ref[1]
    w, h = box[2] - box[0], box[3] - box[1]
    same = abs(w - rw) <= 0.1 * max(rw, 1e-9) and abs(h - rh) <= 0.1 * max(rh, 1e-9)
    overlap_x = min(ref[2], box[2]) - max(ref[0], box[0])
    overlap_y = min(ref[3], box[3]) - max(ref[1], box[1])
    apart = overlap_x < 0.5 * rw or overlap_y < 0.5 * rh
    if same and apart:
        return Alignment(
            (round(ref[0] - box[0], 3), round(ref[1] - box[1], 3)),
            "outlines of the same size laid on each other",
        )
    return Alignment((0.0, 0.0), "no stairs or elevators to match: left in its own coordinates")


def _shift_arc(a: PlanArc | None, dx: float, dy: float) -> PlanArc | None:
    if a is None:
        return None
    return replace(
        a,
        centre_x_m=a.centre_x_m + dx,
        centre_y_m=a.centre_y_m + dy,
        start_x_m=a.start_x_m + dx,
        start_y_m=a.start_y_m + dy,
        end_x_m=a.end_x_m + dx,
        end_y_m=a.end_y_m + dy,
    )


def shift_plan(plan: FloorPlan, dx: float, dy: float) -> FloorPlan:
    """The plan moved by (dx, dy) metres, its ``offset_m`` recording the move."""
    if dx == 0.0 and dy == 0.0:
        return plan
    d = np.array([dx, dy])
    shapes = tuple(
        PlanShape(s.points_m + d, s.closed, s.layer, s.dxftype, s.handle, s.block, _shift_arc(s.arc, dx, dy))
        for s in plan.shapes
    )
    texts = tuple(replace(t, x_m=t.x_m + dx, y_m=t.y_m + dy) for t in plan.texts)
    ox, oy = plan.offset_m
    return replace(plan, shapes=shapes, texts=texts, offset_m=(ox + dx, oy + dy))
