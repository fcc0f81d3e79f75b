"""Door openings on the map grid: where each door's closed leaf lies, and which regions it joins.

A swing (arc, leaf, block or marker) gives a hinge and candidate tips; the tip in line with the
wall wins. The closed door fills the opening through the wall's whole thickness (the *pocket*
between the two jambs), so the recess of a door in a thick or double-line wall belongs to
neither room: it is door, as the contract's "floor inside the walls" asks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from isana.mapping.classify import DoorSwing
from isana.mapping.plan import PlanShape
from isana.mapping.raster import GridFrame, draw_segments, fill_polygons

__all__ = ["Opening", "door_openings", "door_sides", "draw_door_cells", "measure_pockets"]

MAX_POCKET_M = 0.6  # walls thicker than this are rare; a door is not searched deeper
JAMB_REACH_CELLS = 2  # how far beyond the hinge and the tip a jamb may stand
# from one cell inside the opening (a jamb drawn on a cell boundary rasterises to either side)
# half-cell steps, so a point on a cell boundary cannot skip a cell
_JAMB_STEPS = tuple(0.5 * i for i in range(-2, 2 * JAMB_REACH_CELLS + 1))


@dataclass(slots=True)
class Opening:
    """One door opening: hinge to tip is the closed leaf; ``pocket_*_m`` how far the wall's
    thickness reaches on either side of that line (left of hinge→tip is positive)."""

    hinge: tuple[float, float]
    tip: tuple[float, float]
    rule: str
    marker: PlanShape | None = None
    has_wall: bool = True
    pocket_pos_m: float = 0.0
    pocket_neg_m: float = 0.0

    @property
    def mid(self) -> tuple[float, float]:
        return ((self.hinge[0] + self.tip[0]) / 2, (self.hinge[1] + self.tip[1]) / 2)

    @property
    def width_m(self) -> float:
        return math.hypot(self.tip[0] - self.hinge[0], self.tip[1] - self.hinge[1])


def door_sides(op: Opening, comps: np.ndarray, frame: GridFrame, bad: np.ndarray) -> tuple[int, ...]:
    """Components on either side of a door opening (sampled just off the door line)."""
    res = frame.resolution_m
    rows, cols = comps.shape
    found: dict[int, int] = {}
    if op.marker is not None:
        pts = op.marker.points_m
        cx, cy = pts.mean(axis=0)
        rad = float(np.hypot(pts[:, 0] - cx, pts[:, 1] - cy).max()) + 2 * res
        samples = [
            (cx + rad * math.cos(a), cy + rad * math.sin(a))
            for a in np.linspace(0, 2 * math.pi, 24, endpoint=False)
        ]
    else:
        hx, hy = op.hinge
        tx, ty = op.tip
        w = op.width_m or 1e-9
        nx, ny = -(ty - hy) / w, (tx - hx) / w
        samples = []
        for f in (0.3, 0.5, 0.7):
            px, py = hx + (tx - hx) * f, hy + (ty - hy) * f
            for side, pocket in ((1, op.pocket_pos_m), (-1, op.pocket_neg_m)):
                for off in (1.6, 2.6):
                    d = pocket + off * res  # just beyond the wall's thickness
                    samples.append((px + side * nx * d, py + side * ny * d))
    for x, y in samples:
        r, c = frame.cell_of(x, y)
        if 0 <= r < rows and 0 <= c < cols:
            cid = int(comps[r, c])
            if cid > 0 and not bad[cid]:
                found[cid] = found.get(cid, 0) + 1
    best = sorted(found.items(), key=lambda kv: -kv[1])[:2]
    return tuple(sorted(cid for cid, _ in best))


def door_openings(swings: list[DoorSwing], near_wall: np.ndarray, frame: GridFrame) -> list[Opening]:
    """Pick, for each swing, the end point where the closed leaf would lie (in line with the wall)."""
    res = frame.resolution_m
    rows, cols = near_wall.shape

    def wall_at(x: float, y: float) -> bool:
        r, c = frame.cell_of(x, y)
        return 0 <= r < rows and 0 <= c < cols and bool(near_wall[r, c])

    out: list[Opening] = []
    for sw in swings:
        if sw.marker is not None:
            out.append(
                Opening((sw.hinge_x_m, sw.hinge_y_m), (sw.hinge_x_m, sw.hinge_y_m), sw.rule, sw.marker)
            )
            continue
        best: tuple[float, tuple[float, float]] | None = None
        for tip in sw.tips_m:
            h = (sw.hinge_x_m, sw.hinge_y_m)
            w = math.hypot(tip[0] - h[0], tip[1] - h[1])
            if w <= 1e-9:
                continue
            ux, uy = (tip[0] - h[0]) / w, (tip[1] - h[1]) / w
            score = 0.0
            for k in (1.0, 2.0, 3.0):  # beyond the tip (the far jamb) and behind the hinge (the wall)
                d = k * res
                score += wall_at(tip[0] + ux * d, tip[1] + uy * d)
                score += wall_at(h[0] - ux * d, h[1] - uy * d)
            inner = sum(wall_at(h[0] + ux * w * f, h[1] + uy * w * f) for f in (0.3, 0.5, 0.7))
            score -= 0.7 * inner
            if best is None or score > best[0]:
                best = (score, tip)
        if best is None:
            continue
        out.append(Opening((sw.hinge_x_m, sw.hinge_y_m), best[1], sw.rule, None, has_wall=best[0] > 0))
    return _merge_openings(out)


def _merge_openings(ops: list[Opening]) -> list[Opening]:
    """Drop duplicate swings drawn twice at the same door and join double doors into one opening."""
    kept: list[Opening] = []
    for op in ops:
        dup = False
        for i, k in enumerate(kept):
            if op.marker is not None or k.marker is not None:
                if math.dist(op.mid, k.mid) < 0.2:
                    dup = True
                    break
                continue
            if math.dist(op.mid, k.mid) < 0.25 and abs(op.width_m - k.width_m) < 0.25:
                dup = True
                break
            # double door: the two leaves meet tip to tip along one line
            if math.dist(op.tip, k.tip) < 0.15 and _parallel(op, k):
                kept[i] = Opening(
                    k.hinge, op.hinge, k.rule + " (double door)", None, k.has_wall or op.has_wall
                )
                dup = True
                break
        if not dup:
            kept.append(op)
    return kept


def _parallel(a: Opening, b: Opening) -> bool:
    ax, ay = a.tip[0] - a.hinge[0], a.tip[1] - a.hinge[1]
    bx, by = b.tip[0] - b.hinge[0], b.tip[1] - b.hinge[1]
    na, nb = math.hypot(ax, ay), math.hypot(bx, by)
    if na == 0 or nb == 0:
        return False
    return abs(ax * by - ay * bx) / (na * nb) < 0.2 and (ax * bx + ay * by) < 0


def measure_pockets(ops: list[Opening], walls: np.ndarray, frame: GridFrame) -> list[Opening]:
    """Each opening with the depth of wall on either side of its leaf line.

    Stepping one cell at a time away from the leaf line, the opening goes on through the wall
    while a wall stands within reach beyond both the hinge and the tip (the two jambs); the
    first step where either jamb is missing is open floor.
    """
    res = frame.resolution_m
    rows, cols = walls.shape
    step = res / 2  # half cells: a face on a cell boundary still counts
    steps = max(1, round(MAX_POCKET_M / step))

    def wall_at(x: float, y: float) -> bool:
        r, c = frame.cell_of(x, y)
        return 0 <= r < rows and 0 <= c < cols and bool(walls[r, c])

    out: list[Opening] = []
    for op in ops:
        w = op.width_m
        if op.marker is not None or w <= 1e-9:
            out.append(op)
            continue
        (hx, hy), (tx, ty) = op.hinge, op.tip
        ux, uy = (tx - hx) / w, (ty - hy) / w
        depth = []
        for side in (1, -1):
            k = 0
            while k < steps:
                d = (k + 1) * step * side
                ox, oy = -uy * d, ux * d
                jamb_h = any(wall_at(hx + ox - ux * j * res, hy + oy - uy * j * res) for j in _JAMB_STEPS)
                jamb_t = any(wall_at(tx + ox + ux * j * res, ty + oy + uy * j * res) for j in _JAMB_STEPS)
                if not (jamb_h and jamb_t):
                    break
                k += 1
            # less than a cell is the leaf line's own cell: no pocket
            depth.append(k * step if k * step >= res - 1e-9 else 0.0)
        out.append(
            Opening(
                op.hinge, op.tip, op.rule, None, op.has_wall, pocket_pos_m=depth[0], pocket_neg_m=depth[1]
            )
        )
    return out


def draw_door_cells(img: np.ndarray, frame: GridFrame, ops: list[Opening]) -> None:
    """Mark each closed door in ``img``: its leaf line (a little past both jambs) and its pocket."""
    ext = 1.2 * frame.resolution_m
    segs = []
    quads = []
    for op in ops:
        if op.marker is not None:
            fill_polygons(img, frame, [op.marker.points_m])
            continue
        (hx, hy), (tx, ty) = op.hinge, op.tip
        w = op.width_m or 1e-9
        ux, uy = (tx - hx) / w, (ty - hy) / w
        a = (hx - ux * ext, hy - uy * ext)
        b = (tx + ux * ext, ty + uy * ext)
        segs.append((a, b))
        if op.pocket_pos_m > 0 or op.pocket_neg_m > 0:
            nx, ny = -uy, ux
            p, q = op.pocket_pos_m, -op.pocket_neg_m
            quads.append(
                np.array(
                    [
                        (hx + nx * p, hy + ny * p),
                        (tx + nx * p, ty + ny * p),
                        (tx + nx * q, ty + ny * q),
                        (hx + nx * q, hy + ny * q),
                    ]
                )
            )
    draw_segments(img, frame, segs)
    if quads:
        fill_polygons(img, frame, quads)
