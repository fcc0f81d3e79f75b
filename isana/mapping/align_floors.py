"""Floors of one building drawn in different coordinates, moved onto one frame.

Each floor's stairs and elevators (symbol clusters on stairs/elevator layers or blocks, and
labels naming them: "Stairs 2", "楼梯间", "Lift") are the fixed points of a building. For every
floor after the first, the rigid transform (a turn about the drawing's origin, then a shift;
a reflection only when it lays more points than any turn) that lays the most of its connector
points onto the first floor's (same kind, within CONNECTOR_MATCH_M) is chosen
(:mod:`isana.mapping.floor_match`); when two transforms lay as many, the one whose walls lie
on the first floor's walls wins. A floor whose points already agree stays where it is. With no
connector points to go by, floors whose outlines have the same size are laid outline on
outline (turned a quarter if that is what makes the sizes agree, walls deciding which way).
What was done is kept per source (``offset_m``, ``rotation_deg``, ``mirrored``, ``aligned_by``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace

import numpy as np

from isana.mapping.classify import Classified
from isana.mapping.connectors import CONNECTOR_MATCH_M
from isana.mapping.floor_match import Hypothesis, Rigid, best_transforms, wall_overlap, wall_samples
from isana.mapping.plan import FloorPlan, PlanArc, PlanShape

__all__ = ["Alignment", "align_floors", "connector_points", "move_plan", "shift_plan"]

_STAIRS_RE = re.compile(r"stair|treppe|trappe|escal|楼梯", re.IGNORECASE)
_ELEVATOR_RE = re.compile(r"\blift|elevator|aufzug|ascens|elevador|电梯", re.IGNORECASE)
_CLUSTER_M = 0.8
#: a floor turned to lay its outline on the first floor's must put this share of its walls on them
_MIN_OUTLINE_OVERLAP = 0.5


@dataclass(frozen=True, slots=True)
class Alignment:
    """How one floor was moved, and why: its drawing's coordinates (metres) turned by
    ``rotation_deg`` counter-clockwise about the drawing's origin (after negating y when
    ``mirrored``), then ``offset_m`` added: ``map = R · drawing + offset``."""

    offset_m: tuple[float, float]
    aligned_by: str
    rotation_deg: float = 0.0
    mirrored: bool = False

    @property
    def rigid(self) -> Rigid:
        return Rigid(self.rotation_deg, self.offset_m[0], self.offset_m[1], self.mirrored)

    @property
    def moves(self) -> bool:
        """Whether the floor is moved at all."""
        return not self.rigid.is_identity

    def source_fields(self) -> dict[str, object]:
        """What a map's source entry records of the move."""
        out: dict[str, object] = {"offset_m": list(self.offset_m), "aligned_by": self.aligned_by}
        if self.rotation_deg or self.mirrored:
            out["rotation_deg"] = self.rotation_deg
        if self.mirrored:
            out["mirrored"] = True
        return out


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
    ref_walls = _walls(classified[0])
    out = [Alignment((0.0, 0.0), "the first floor: its own coordinates")]
    for plan, cls in zip(plans[1:], classified[1:], strict=True):
        pts = connector_points(cls)
        here = _matches(ref, pts, 0.0, 0.0)
        hyps = best_transforms(ref, pts)
        best = _pick(hyps, ref_walls, cls) if hyps else None
        if best is not None and best.matches >= min(2, len(pts), len(ref)) and best.matches > here:
            out.append(_alignment(best.rigid, f"{best.matches} stairs/elevator positions matched"))
            continue
        if here > 0:
            out.append(Alignment((0.0, 0.0), f"{here} stairs/elevator positions already agree"))
            continue
        out.append(_by_outline(ref_box, _outline(plan), ref_walls, cls))
    return out


def _walls(cls: Classified) -> np.ndarray:
    return wall_samples([s.points_m for s in cls.walls if len(s.points_m)])


def _pick(hyps: list[Hypothesis], ref_walls: np.ndarray, cls: Classified) -> Hypothesis:
    """The best hypothesis; among those laying as many points (within a metre of fit), the one
    whose walls lie most on the first floor's."""
    top = [h for h in hyps if h.matches == hyps[0].matches and h.rms_m <= hyps[0].rms_m + 1.0]
    if len(top) == 1:
        return top[0]
    walls = _walls(cls)
    scores = [wall_overlap(ref_walls, walls, h.rigid) for h in top]
    best = max(scores)
    return next(h for h, sc in zip(top, scores, strict=True) if sc >= best - 0.02)


def _alignment(r: Rigid, why: str) -> Alignment:
    turn = r.theta_deg % 360.0
    r = Rigid(turn - 360.0 if turn > 180.0 else turn, r.tx, r.ty, r.mirrored)  # in (-180, 180]
    if r.turns:
        mirror = "mirrored (y negated) and " if r.mirrored else ""
        t = r.theta_deg
        way = "" if abs(t) in (0.0, 180.0) else " counter-clockwise" if t > 0 else " clockwise"
        why += f"; {mirror}turned {abs(t):g}°{way} about the drawing's origin first"
    return Alignment((round(r.tx, 3), round(r.ty, 3)), why, r.theta_deg, r.mirrored)


def _by_outline(
    ref: tuple[float, float, float, float] | None,
    box: tuple[float, float, float, float] | None,
    ref_walls: np.ndarray,
    cls: Classified,
) -> Alignment:
    """Outline on outline when two floors have the same size (as drawn, or turned a quarter)
    but lie apart; the turn whose walls lie most on the first floor's; else unmoved."""
    unmoved = Alignment((0.0, 0.0), "no stairs or elevators to match: left in its own coordinates")
    if ref is None or box is None:
        return unmoved
    rw, rh = ref[2] - ref[0], ref[3] - ref[1]
    w, h = box[2] - box[0], box[3] - box[1]

    def same(a: float, b: float) -> bool:
        return abs(a - b) <= 0.1 * max(b, 1e-9)

    overlap_x = min(ref[2], box[2]) - max(ref[0], box[0])
    overlap_y = min(ref[3], box[3]) - max(ref[1], box[1])
    apart = overlap_x < 0.5 * rw or overlap_y < 0.5 * rh
    turns = [0.0, 180.0] if same(w, rw) and same(h, rh) else []
    turns += [90.0, 270.0] if same(h, rw) and same(w, rh) else []
    if not turns or (turns == [0.0, 180.0] and not apart):
        return unmoved
    candidates = []
    for t in turns:
        corners = Rigid(t).apply(np.array([[box[0], box[1]], [box[2], box[3]]]))
        lo = corners.min(axis=0)
        candidates.append(Rigid(t, round(ref[0] - float(lo[0]), 3), round(ref[1] - float(lo[1]), 3)))
    walls = _walls(cls)
    scores = [wall_overlap(ref_walls, walls, r) for r in candidates] if len(candidates) > 1 else [1.0]
    i = max(range(len(candidates)), key=lambda k: (scores[k], -k))
    best = candidates[i]
    if best.theta_deg != 0.0 and scores[i] < _MIN_OUTLINE_OVERLAP:  # a turn needs its walls to agree
        if turns[0] != 0.0:
            return unmoved
        best = candidates[0]
    if best.theta_deg != 0.0 or apart:
        return _alignment(best, "outlines of the same size laid on each other")
    return unmoved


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


def _move_arc(a: PlanArc | None, r: Rigid) -> PlanArc | None:
    if a is None:
        return None
    cx, cy = r.apply_xy(a.centre_x_m, a.centre_y_m)
    sx, sy = r.apply_xy(a.start_x_m, a.start_y_m)
    ex, ey = r.apply_xy(a.end_x_m, a.end_y_m)
    return replace(a, centre_x_m=cx, centre_y_m=cy, start_x_m=sx, start_y_m=sy, end_x_m=ex, end_y_m=ey)


def move_plan(plan: FloorPlan, al: Alignment) -> FloorPlan:
    """The plan moved as ``al`` says (a shift alone is :func:`shift_plan`, exactly as before);
    ``offset_m`` records the shift that follows the turn."""
    r = al.rigid
    if not r.turns:
        return shift_plan(plan, *al.offset_m)
    shapes = tuple(
        PlanShape(r.apply(s.points_m), s.closed, s.layer, s.dxftype, s.handle, s.block, _move_arc(s.arc, r))
        if len(s.points_m)
        else s
        for s in plan.shapes
    )
    texts = []
    for t in plan.texts:
        x, y = r.apply_xy(t.x_m, t.y_m)
        texts.append(replace(t, x_m=x, y_m=y))
    return replace(plan, shapes=shapes, texts=tuple(texts), offset_m=al.offset_m)
