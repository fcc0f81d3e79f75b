"""What a door looks like on a plan: swing arcs of door size, leaves hinged on them, lone leaves
at a wall's end and door blocks' outlines. The shape tests :mod:`isana.mapping.classify` uses to
decide that a shape is a door (or a door's symbol), kept apart from the layer and text rules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from isana.mapping.plan import PlanArc, PlanShape

__all__ = [
    "DOOR_RADIUS_GEOMETRY_M",
    "DOOR_RADIUS_LAYER_M",
    "DOOR_SWEEP_DEG",
    "DoorSwing",
    "door_from_outline",
    "door_points",
    "door_points_with_rule",
    "door_sized",
    "is_leaf",
    "leaf_door",
    "quarter_swing",
    "spans_a_gap",
    "swing_of",
    "wall_ends",
]

# Door sizes (metres): a leaf of 0.6-1.3 m is a door; layers that say "door" are trusted wider.
DOOR_RADIUS_GEOMETRY_M = (0.5, 1.4)
DOOR_RADIUS_LAYER_M = (0.35, 1.8)
DOOR_SWEEP_DEG = (8.0, 200.0)


@dataclass(frozen=True, slots=True)
class DoorSwing:
    """A recognised door: a swing arc (hinge = centre) or a marker shape (filled as the door)."""

    hinge_x_m: float
    hinge_y_m: float
    radius_m: float
    tips_m: tuple[tuple[float, float], ...]  # candidate closed-leaf tips (arc end points)
    rule: str
    marker: PlanShape | None = None  # circles / full ellipses on door layers (the paper's style)


def door_sized(arc: PlanArc, lo_hi: tuple[float, float]) -> bool:
    lo, hi = lo_hi
    if not (lo <= arc.radius_m <= hi):
        return False
    if arc.full:
        return False
    return DOOR_SWEEP_DEG[0] <= arc.sweep_deg <= DOOR_SWEEP_DEG[1]


def swing_of(shape: PlanShape, rule: str) -> DoorSwing:
    a = shape.arc
    assert a is not None
    return DoorSwing(
        a.centre_x_m, a.centre_y_m, a.radius_m, ((a.start_x_m, a.start_y_m), (a.end_x_m, a.end_y_m)), rule
    )


def quarter_swing(s: PlanShape) -> bool:
    """A door-wide arc swept about a right angle, not inside a block (a door swing's shape)."""
    a = s.arc
    return (
        a is not None
        and not a.full
        and not s.block
        and DOOR_RADIUS_GEOMETRY_M[0] <= a.radius_m <= DOOR_RADIUS_GEOMETRY_M[1]
        and 70.0 <= a.sweep_deg <= 110.0
    )


def spans_a_gap(a: PlanArc, ends: np.ndarray, tol_m: float = 0.3) -> bool:
    """The arc's centre at one wall end (the hinge jamb) and one of its end points at another
    (the far jamb, where the closed leaf reaches): a swing across a gap in a wall."""
    if not len(ends):
        return False
    d_hinge = np.hypot(ends[:, 0] - a.centre_x_m, ends[:, 1] - a.centre_y_m)
    if float(d_hinge.min()) > tol_m:
        return False
    for tx, ty in ((a.start_x_m, a.start_y_m), (a.end_x_m, a.end_y_m)):
        d_tip = np.hypot(ends[:, 0] - tx, ends[:, 1] - ty)
        if bool(np.any((d_tip <= tol_m) & (d_hinge > 0.5 * a.radius_m))):
            return True
    return False


def wall_ends(walls: list[PlanShape]) -> np.ndarray:
    """First and last points of every wall shape, and the corners of small closed wall pieces
    (a double-line wall's jambs): where door openings begin."""
    ends = [
        s.points_m if s.closed and len(s.points_m) <= 8 else s.points_m[[0, -1]]
        for s in walls
        if len(s.points_m) >= 2
    ]
    return np.concatenate(ends) if ends else np.zeros((0, 2))


def leaf_door(s: PlanShape, ends: np.ndarray, rule: str) -> DoorSwing | None:
    """A door drawn as its leaf only (a two-point line of door width): the hinge is the end at a
    wall's end; the closed leaf lies along the wall, either way round, or where it is drawn."""
    if len(s.points_m) != 2 or s.closed or not len(ends):
        return None
    a, b = s.points_m[0], s.points_m[1]
    length = float(math.hypot(*(b - a)))
    if not (DOOR_RADIUS_GEOMETRY_M[0] <= length <= DOOR_RADIUS_GEOMETRY_M[1]):
        return None
    da = float(np.hypot(*(ends - a).T).min())
    db = float(np.hypot(*(ends - b).T).min())
    if min(da, db) > 0.3:
        return None
    hinge, tip = (a, b) if da <= db else (b, a)
    vx, vy = tip - hinge
    tips = ((float(hinge[0] - vy), float(hinge[1] + vx)), (float(hinge[0] + vy), float(hinge[1] - vx)))
    return DoorSwing(float(hinge[0]), float(hinge[1]), length, (*tips, (float(tip[0]), float(tip[1]))), rule)


def door_from_outline(shapes: list[PlanShape], rule: str) -> DoorSwing | None:
    """A door across the long side of a door block's outline, when that side is door-sized."""
    import cv2

    pts = np.concatenate([s.points_m for s in shapes]).astype(np.float32)
    if len(pts) < 2:
        return None
    (cx, cy), (w, h), angle = cv2.minAreaRect(pts)
    length = max(w, h)
    if not (DOOR_RADIUS_LAYER_M[0] <= length <= DOOR_RADIUS_LAYER_M[1]):
        return None
    a = math.radians(angle if w >= h else angle + 90.0)
    ux, uy = math.cos(a) * length / 2, math.sin(a) * length / 2
    return DoorSwing(float(cx - ux), float(cy - uy), float(length), ((float(cx + ux), float(cy + uy)),), rule)


def door_points(doors: list[DoorSwing]) -> list[tuple[float, float, float, tuple[tuple[float, float], ...]]]:
    return [(d.hinge_x_m, d.hinge_y_m, d.radius_m, d.tips_m) for d in doors if d.marker is None]


def door_points_with_rule(
    doors: list[DoorSwing],
) -> list[tuple[float, float, float, tuple[tuple[float, float], ...], str]]:
    return [(d.hinge_x_m, d.hinge_y_m, d.radius_m, d.tips_m, d.rule) for d in doors if d.marker is None]


def is_leaf(s: PlanShape, doors: list[tuple[float, float, float, tuple[tuple[float, float], ...]]]) -> bool:
    """A door leaf: a line or thin outline from a swing's hinge to one of the swing's end points.

    Wall pieces that merely start at a hinge run away from the swing, so they never reach a tip.
    """
    if not doors or len(s.points_m) < 2:
        return False
    pts = s.points_m
    lo = pts.min(axis=0)
    hi = pts.max(axis=0)
    span = float(math.hypot(*(hi - lo)))
    for hx, hy, r, tips in doors:
        if span > 1.25 * r or span < 0.5 * r:
            continue
        tol = max(0.08, 0.1 * r)
        if np.hypot(pts[:, 0] - hx, pts[:, 1] - hy).min() > tol:
            continue
        if any(np.hypot(pts[:, 0] - tx, pts[:, 1] - ty).min() <= tol for tx, ty in tips) and (
            not s.closed or _thin(pts)
        ):
            return True
    return False


def _thin(pts: np.ndarray) -> bool:
    c = pts - pts.mean(axis=0)
    if len(c) < 3:
        return True
    sv = np.linalg.svd(c, compute_uv=False)
    return bool(sv[1] <= 0.2 * sv[0])
