"""DXF entities as primitives in their own coordinates (drawing units, 3-D) before scaling.

Curves are flattened to a sagitta tolerance in drawing units; arc-like curves (ARC, CIRCLE,
ELLIPSE, polyline bulges, SPLINEs that are circular) also keep centre/start/end/mid rows so the
classifier can recognise door swings. Object coordinate systems are resolved through ezdxf's OCS.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "Local",
    "LocalText",
    "apply_matrix",
    "arc_like",
    "arc_point_count",
    "bulged",
    "hatch",
    "insert_matrix",
    "is_grid",
    "mtext_entity",
    "spline",
    "sweep_deg",
    "text_entity",
    "via_path",
]


@dataclass(slots=True)
class Local:
    """A primitive in some block's coordinates (3-D, drawing units) before the final scale."""

    pts: np.ndarray  # (N, 3)
    closed: bool
    layer: str  # "0" means: inherit the reference's layer
    dxftype: str
    arc: np.ndarray | None = None  # rows: centre, start, end, mid (3-D), for arc-like curves
    arc_full: bool = False
    ratio: float = 1.0
    block: str = ""


@dataclass(slots=True)
class LocalText:
    text: str
    pos: np.ndarray  # (3,)
    height_vec: np.ndarray  # (3,) a vector of text height length, to scale with transforms
    layer: str
    dxftype: str
    block: str = ""


def bulged(e: Any, pts: np.ndarray, closed: bool, layer: str, tol: float) -> list[Local]:
    """Straight runs as polylines and every bulged segment as an arc (door swings drawn so)."""
    from ezdxf.math import Vec2, bulge_to_arc

    ocs = e.ocs()
    elev = float(e.dxf.get("elevation", 0.0) or 0.0)

    def wcs(x: float, y: float) -> list[float]:
        v = ocs.to_wcs((x, y, elev))
        return [v.x, v.y, v.z]

    out: list[Local] = []
    run: list[list[float]] = []
    n = len(pts)
    last = n if closed else n - 1
    for i in range(last):
        x0, y0, b = pts[i]
        x1, y1, _ = pts[(i + 1) % n]
        if not run:
            run.append(wcs(x0, y0))
        if abs(b) < 1e-12:
            run.append(wcs(x1, y1))
            continue
        if len(run) >= 2:
            out.append(Local(np.array(run), False, layer, "LWPOLYLINE"))
        run = []
        centre, a0, a1, r = bulge_to_arc(Vec2(x0, y0), Vec2(x1, y1), b)
        span = (a1 - a0) % (2 * math.pi)
        steps = max(
            2, math.ceil(span / (2 * math.acos(max(-1.0, min(1.0, 1 - tol / max(r, 1e-12)))) + 1e-12))
        )
        steps = min(steps, 256)
        angles = [a0 + span * k / steps for k in range(steps + 1)]
        arc_pts = [wcs(centre.x + r * math.cos(a), centre.y + r * math.sin(a)) for a in angles]
        if b < 0:  # drawn clockwise: keep the drawing's direction
            arc_pts.reverse()
        am = a0 + span / 2
        arc = np.array(
            [
                wcs(centre.x, centre.y),
                arc_pts[0],
                arc_pts[-1],
                wcs(centre.x + r * math.cos(am), centre.y + r * math.sin(am)),
            ]
        )
        out.append(Local(np.array(arc_pts), False, layer, "LWPOLYLINE", arc=arc))
    if len(run) >= 2:
        out.append(Local(np.array(run), closed and not out, layer, "LWPOLYLINE"))
    return out


def via_path(e: Any, layer: str, tol: float, closed: bool, t: str) -> list[Local]:
    from ezdxf import path as dxf_path

    p = dxf_path.make_path(e)
    out: list[Local] = []
    for sub in p.sub_paths() if p.has_sub_paths else [p]:
        verts = list(sub.flattening(tol))
        if len(verts) >= 1:
            out.append(Local(np.array([[v.x, v.y, v.z] for v in verts]), closed, layer, t))
    return out


def arc_like(e: Any, layer: str, tol: float) -> Local:
    from ezdxf.math import Vec3

    t = e.dxftype()
    if t == "ELLIPSE":
        ce = e.construction_tool()
        verts = list(e.flattening(tol))
        centre = ce.center
        full = abs(abs(ce.end_param - ce.start_param) - 2 * math.pi) < 1e-6 or math.isclose(
            ce.start_param % (2 * math.pi), ce.end_param % (2 * math.pi), abs_tol=1e-9
        )
        span = (ce.end_param - ce.start_param) % (2 * math.pi) or 2 * math.pi
        mid_param = ce.start_param + span / 2
        mid = next(iter(ce.vertices([mid_param])))
        start, end = ce.start_point, ce.end_point
        ratio = float(ce.ratio)
    elif tuple(e.dxf.get("extrusion", (0.0, 0.0, 1.0))) == (0.0, 0.0, 1.0):
        return _plain_arc(e, layer, t, tol)  # the common case, without ezdxf's per-vertex objects
    else:
        ocs = e.ocs()
        centre = ocs.to_wcs(e.dxf.center)
        r = float(e.dxf.radius)
        if t == "CIRCLE":
            verts = list(e.flattening(max(tol, r * 1e-3)))
            start = end = ocs.to_wcs(Vec3(e.dxf.center) + Vec3(r, 0, 0))
            mid = ocs.to_wcs(Vec3(e.dxf.center) - Vec3(r, 0, 0))
            full = True
        else:
            verts = list(e.flattening(max(tol, r * 1e-4) if r > 0 else tol))
            a0 = math.radians(e.dxf.start_angle)
            a1 = math.radians(e.dxf.end_angle)
            span = (a1 - a0) % (2 * math.pi)
            am = a0 + span / 2
            c = e.dxf.center
            start = ocs.to_wcs((c.x + r * math.cos(a0), c.y + r * math.sin(a0), c.z))
            end = ocs.to_wcs((c.x + r * math.cos(a1), c.y + r * math.sin(a1), c.z))
            mid = ocs.to_wcs((c.x + r * math.cos(am), c.y + r * math.sin(am), c.z))
            full = False
        ratio = 1.0
    pts = np.array([[v.x, v.y, v.z] for v in verts]) if verts else np.array([[centre.x, centre.y, centre.z]])
    arc = np.array([[p[0], p[1], p[2]] for p in (centre, start, end, mid)], dtype=np.float64)
    return Local(pts, full, layer, t, arc=arc, arc_full=full, ratio=ratio)


def spline(e: Any, layer: str, tol: float) -> Local:
    verts = list(e.flattening(tol))
    pts = np.array([[v.x, v.y, v.z] for v in verts], dtype=np.float64)
    closed = bool(e.closed) or (len(pts) > 2 and np.allclose(pts[0], pts[-1]))
    arc = _fit_arc(pts) if len(pts) >= 3 and not closed else None
    return Local(pts, closed, layer, "SPLINE", arc=arc)


def hatch(e: Any, layer: str, tol: float) -> list[Local]:
    from ezdxf import path as dxf_path

    out = []
    for p in dxf_path.from_hatch(e):
        verts = list(p.flattening(tol))
        if len(verts) >= 2:
            out.append(Local(np.array([[v.x, v.y, v.z] for v in verts]), True, layer, "HATCH"))
    return out


def text_entity(e: Any, layer: str) -> LocalText:
    ocs = e.ocs()
    halign = int(e.dxf.get("halign", 0) or 0)
    valign = int(e.dxf.get("valign", 0) or 0)
    height = float(e.dxf.get("height", 1.0) or 1.0)
    rot = math.radians(float(e.dxf.get("rotation", 0.0) or 0.0))
    text = e.plain_text()
    width = 0.6 * height * max(len(text), 1) * float(e.dxf.get("width", 1.0) or 1.0)
    if (halign or valign) and e.dxf.hasattr("align_point"):
        base = e.dxf.align_point
    else:
        base = e.dxf.insert
    # offset from the anchor to the visual centre, in the text's own direction
    dx = {0: 0.5, 1: 0.0, 2: -0.5, 3: 0.0, 4: 0.0, 5: 0.0}.get(halign, 0.0) * width
    dy = {0: 0.5, 1: 0.5, 2: 0.0, 3: -0.5}.get(valign, 0.5) * height
    if halign == 4:  # middle: centre in both directions
        dy = 0.0
    cx = base[0] + dx * math.cos(rot) - dy * math.sin(rot)
    cy = base[1] + dx * math.sin(rot) + dy * math.cos(rot)
    pos = ocs.to_wcs((cx, cy, base[2] if len(base) > 2 else 0.0))
    hv = ocs.to_wcs((0.0, height, 0.0)) if ocs.uz != (0, 0, 1) else (0.0, height, 0.0)
    return LocalText(
        text, np.array([pos[0], pos[1], pos[2]]), np.array([hv[0], hv[1], hv[2]]), layer, e.dxftype()
    )


def mtext_entity(e: Any, layer: str) -> LocalText:
    text = e.plain_text(split=False)
    height = float(e.dxf.get("char_height", 1.0) or 1.0)
    lines = [ln for ln in text.splitlines() if ln.strip()] or [""]
    # the text's own width: the reference column (``width``) is only where it wraps, often far wider
    drawn = 0.6 * height * max(len(ln) for ln in lines)
    column = float(e.dxf.get("width", 0.0) or 0.0)
    width = min(column, drawn) if column > 0 else drawn
    tot_h = height * 1.6 * len(lines)
    att = int(e.dxf.get("attachment_point", 1) or 1)
    col = (att - 1) % 3  # 0 left, 1 centre, 2 right
    row = (att - 1) // 3  # 0 top, 1 middle, 2 bottom
    dx = (0.5 - 0.5 * col) * width
    dy = (-0.5 + 0.5 * row) * tot_h
    ins = e.dxf.insert
    direction = e.dxf.get("text_direction", None)
    extrusion = tuple(e.dxf.get("extrusion", (0.0, 0.0, 1.0)))
    if extrusion != (0.0, 0.0, 1.0):
        cx, cy = _mtext_centre_in_ocs(e, ins, dx, dy, extrusion)
        return LocalText(
            " ".join(text.split()), np.array([cx, cy, ins[2]]), np.array([0.0, height, 0.0]), layer, "MTEXT"
        )
    if direction is not None and (direction[0] or direction[1]):
        rot = math.atan2(direction[1], direction[0])
    else:
        rot = math.radians(float(e.dxf.get("rotation", 0.0) or 0.0))
    cx = ins[0] + dx * math.cos(rot) - dy * math.sin(rot)
    cy = ins[1] + dx * math.sin(rot) + dy * math.cos(rot)
    return LocalText(
        " ".join(text.split()), np.array([cx, cy, ins[2]]), np.array([0.0, height, 0.0]), layer, "MTEXT"
    )


def _mtext_centre_in_ocs(
    e: Any, ins: Any, dx: float, dy: float, extrusion: tuple[float, ...]
) -> tuple[float, float]:
    """An MTEXT's visual centre when its extrusion is not (0, 0, 1) (a mirrored text): the
    text runs along its direction (WCS, or its rotation in the OCS) and its lines go down
    along extrusion × direction, so a mirrored text's lines still go down the page."""
    ez = np.asarray(extrusion, dtype=np.float64)
    ez = ez / (np.linalg.norm(ez) or 1.0)
    direction = e.dxf.get("text_direction", None)
    if direction is not None and (direction[0] or direction[1] or direction[2]):
        u = np.asarray(tuple(direction), dtype=np.float64)
    else:
        rot = math.radians(float(e.dxf.get("rotation", 0.0) or 0.0))
        u = np.asarray(tuple(e.ocs().to_wcs((math.cos(rot), math.sin(rot), 0.0))), dtype=np.float64)
    u = u / (np.linalg.norm(u) or 1.0)
    v = np.cross(ez, u)
    return float(ins[0] + dx * u[0] + dy * v[0]), float(ins[1] + dx * u[1] + dy * v[1])


def insert_matrix(ins: Any, base: tuple[float, float, float]) -> np.ndarray:
    """The 4 × 4 row-vector matrix of a block reference (as ezdxf's ``Insert.matrix44()``).

    Computed directly for the usual extrusion (0, 0, 1); any other extrusion goes through ezdxf.
    """
    dxf = ins.dxf
    if tuple(dxf.get("extrusion", (0.0, 0.0, 1.0))) != (0.0, 0.0, 1.0):
        mat = ins.matrix44()
        return np.array([list(mat.get_row(i)) for i in range(4)], dtype=np.float64)
    sx = float(dxf.get("xscale", 1.0))
    sy = float(dxf.get("yscale", 1.0))
    sz = float(dxf.get("zscale", 1.0))
    a = math.radians(float(dxf.get("rotation", 0.0)))
    c, s = math.cos(a), math.sin(a)
    m = np.zeros((4, 4))
    m[0, :3] = (sx * c, sx * s, 0.0)
    m[1, :3] = (-sy * s, sy * c, 0.0)
    m[2, :3] = (0.0, 0.0, sz)
    ip = dxf.get("insert", (0.0, 0.0, 0.0))
    m[3, :3] = np.array([ip[0], ip[1], ip[2]], dtype=np.float64) - np.array(base) @ m[:3, :3]
    m[3, 3] = 1.0
    return m


def arc_point_count(r: float, span: float, tol: float, full: bool) -> int:
    """Segments for an arc of radius ``r`` sweeping ``span`` rad so no chord strays over ``tol``."""
    if r > tol > 0:
        step = 2 * math.acos(1 - tol / r)
        n = max(2, min(512, math.ceil(span / step)))
    else:
        n = 8
    return max(n, 8 if full else 2)


def _plain_arc(e: Any, layer: str, t: str, tol: float) -> Local:
    """ARC or CIRCLE in the WCS plane: points from numpy, end points exact."""
    c = e.dxf.center
    cx, cy, cz = float(c[0]), float(c[1]), float(c[2])
    r = float(e.dxf.radius)
    full = t == "CIRCLE"
    if full:
        a0, span = 0.0, 2 * math.pi
    else:
        a0 = math.radians(float(e.dxf.start_angle))
        span = (math.radians(float(e.dxf.end_angle)) - a0) % (2 * math.pi) or 2 * math.pi
    n = arc_point_count(r, span, tol, full)
    k = np.arange(n) if full else np.arange(n + 1)
    ang = a0 + span * k / n
    pts = np.column_stack([cx + r * np.cos(ang), cy + r * np.sin(ang), np.full(len(ang), cz)])
    a1 = a0 + span
    am = a0 + span / 2
    arc = np.array(
        [
            [cx, cy, cz],
            [cx + r * math.cos(a0), cy + r * math.sin(a0), cz],
            [cx + r * math.cos(a1), cy + r * math.sin(a1), cz],
            [cx + r * math.cos(am), cy + r * math.sin(am), cz],
        ]
    )
    if full:
        arc[3] = (cx - r, cy, cz)
    return Local(pts, full, layer, t, arc=arc, arc_full=full)


def is_grid(e: Any) -> bool:
    return int(e.dxf.get("row_count", 1) or 1) > 1 or int(e.dxf.get("column_count", 1) or 1) > 1


def apply_matrix(m: np.ndarray, pts: np.ndarray, translate: bool = True) -> np.ndarray:
    """Row vectors times an ezdxf Matrix44 (row-major, translation in the last row)."""
    out = pts @ m[:3, :3]
    if translate:
        out = out + m[3, :3]
    return out


def sweep_deg(c: Sequence[float], s: Sequence[float], m: Sequence[float], e: Sequence[float]) -> float:
    """Unsigned angle from start through mid to end around the centre."""
    a_s = math.atan2(s[1] - c[1], s[0] - c[0])
    a_m = math.atan2(m[1] - c[1], m[0] - c[0])
    a_e = math.atan2(e[1] - c[1], e[0] - c[0])
    ccw_total = (a_e - a_s) % (2 * math.pi)
    ccw_mid = (a_m - a_s) % (2 * math.pi)
    total = ccw_total if ccw_mid <= ccw_total else 2 * math.pi - ccw_total
    return math.degrees(total)


def _fit_arc(pts: np.ndarray) -> np.ndarray | None:
    """Centre/start/end/mid rows when a flattened curve is a circular arc (door swings as SPLINE)."""
    s, e = pts[0], pts[-1]
    m = pts[len(pts) // 2]
    ax, ay = s[0], s[1]
    bx, by = m[0], m[1]
    cx, cy = e[0], e[1]
    d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    if abs(d) < 1e-12:
        return None
    ux = (
        (ax * ax + ay * ay) * (by - cy) + (bx * bx + by * by) * (cy - ay) + (cx * cx + cy * cy) * (ay - by)
    ) / d
    uy = (
        (ax * ax + ay * ay) * (cx - bx) + (bx * bx + by * by) * (ax - cx) + (cx * cx + cy * cy) * (bx - ax)
    ) / d
    r = math.hypot(ax - ux, ay - uy)
    if r <= 0:
        return None
    dev = np.abs(np.hypot(pts[:, 0] - ux, pts[:, 1] - uy) - r)
    if float(dev.max()) > 0.03 * r:
        return None
    return np.array([[ux, uy, s[2]], s, e, m], dtype=np.float64)
