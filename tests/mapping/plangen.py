# ruff: noqa: PLR0917 - drawing helpers take the drawing context positionally
"""Generate double-loaded-corridor floor plans as real DXF files (ezdxf), with the truth.

A corridor runs west to east between two rows of rooms; every room has one door onto the
corridor and a label; each row ends in a closet with neither door nor label. Variations: the
drawing unit, single or double wall lines, door style (arc + leaf, block, mirrored block, OCS
arc, ellipse, bulged polyline, spline), label entity (TEXT, MTEXT, ATTRIB), layer scheme
(AIA, plain English, German, everything on layer 0, unknown names), furniture.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import ezdxf
from ezdxf.enums import TextEntityAlignment
from ezdxf.math import OCS

UNIT_CODES = {
    "mm": (4, 1000.0),
    "cm": (5, 100.0),
    "m": (6, 1.0),
    "in": (1, 1 / 0.0254),
    "ft": (2, 1 / 0.3048),
}
SCHEMES = {
    "aia": {"wall": "A-WALL", "door": "A-DOOR", "label": "A-AREA-IDEN", "furn": "I-FURN"},
    "plain": {"wall": "Walls", "door": "Doors", "label": "Room names", "furn": "Furniture"},
    "german": {"wall": "Wände", "door": "Türen", "label": "Raumname", "furn": "Möbel"},
    "zero": {"wall": "0", "door": "0", "label": "0", "furn": "0"},
    "custom": {"wall": "LYR_17", "door": "LYR_22", "label": "LYR_30", "furn": "LYR_40"},
}
DOOR_STYLES = ("arc", "block", "mirrored", "ocs", "ellipse", "bulge", "spline")


@dataclass
class PlanSpec:
    """What to draw."""

    rooms_per_side: int = 6
    room_width_m: float = 4.0
    room_depth_m: float = 5.0
    corridor_width_m: float = 2.0
    closet_width_m: float = 1.5
    units: str = "m"
    double_walls: bool = False
    wall_thickness_m: float = 0.2
    door_style: str = "arc"
    label_entity: str = "TEXT"
    scheme: str = "aia"
    furniture: bool = True
    door_width_m: float = 0.9
    label_prefix: str = "R"


@dataclass
class PlanTruth:
    """What a correct map of the plan holds."""

    rooms: dict[str, float] = field(default_factory=dict)  # label -> floor area (m²)
    room_doors: dict[str, int] = field(default_factory=dict)
    hallway_doors: int = 0
    closets: int = 0
    corridor_area_m2: float = 0.0


def write_plan(spec: PlanSpec, path: Path) -> PlanTruth:
    """Draw the plan into ``path`` and return the truth."""
    code, f = UNIT_CODES[spec.units]
    lay = SCHEMES[spec.scheme]
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = code
    for name in set(lay.values()):
        if name != "0":
            doc.layers.add(name)
    msp = doc.modelspace()
    n, W, D, C, cw = (
        spec.rooms_per_side,
        spec.room_width_m,
        spec.room_depth_m,
        spec.corridor_width_m,
        spec.closet_width_m,
    )
    L = n * W + cw
    t = spec.wall_thickness_m if spec.double_walls else 0.0
    truth = PlanTruth()

    def P(x: float, y: float) -> tuple[float, float]:
        return (x * f, y * f)

    # wall centre lines: outline, the two corridor walls, partitions between rooms
    ys = (0.0, D, D + C, 2 * D + C)
    doors: list[tuple[float, float, int, int]] = []  # hinge x, wall y, swing dir (+1 north), along (+1 east)
    for side in (0, 1):
        for i in range(n):
            x0 = i * W
            label = f"{spec.label_prefix}{side + 1}{i + 1:02d}"
            inner_w = W - t
            inner_d = D - t
            truth.rooms[label] = inner_w * inner_d
            truth.room_doors[label] = 1
            along = 1 if i % 2 == 0 else -1
            hx = x0 + W / 2 - along * spec.door_width_m / 2
            wall_y = D if side == 0 else D + C
            swing = -1 if side == 0 else 1  # doors open into the room
            doors.append((hx, wall_y, swing, along))
    truth.hallway_doors = len(doors)
    truth.closets = 2
    truth.corridor_area_m2 = (L - t) * (C - t)

    segs: list[tuple[tuple[float, float], tuple[float, float]]] = []
    segs += [
        ((0, ys[0]), (L, ys[0])),
        ((0, ys[3]), (L, ys[3])),
        ((0, ys[0]), (0, ys[3])),
        ((L, ys[0]), (L, ys[3])),
    ]
    for wy in (D, D + C):
        cuts = sorted(
            (min(hx, hx + al * spec.door_width_m), max(hx, hx + al * spec.door_width_m))
            for hx, y, _, al in doors
            if y == wy
        )
        x = 0.0
        for a, b in cuts:
            segs.append(((x, wy), (a, wy)))
            x = b
        segs.append(((x, wy), (L, wy)))
    for side, (ya, yb) in enumerate(((0.0, D), (D + C, 2 * D + C))):
        del side
        for i in range(1, n + 1):
            segs.append(((i * W, ya), (i * W, yb)))
    _draw_walls(msp, segs, doors, spec, lay["wall"], P)

    # doors
    for k, (hx, wy, swing, along) in enumerate(doors):
        face = wy + swing * t / 2  # the swing sits on the room-side face of the wall
        _draw_door(doc, msp, spec, (hx, face), (along, 0), (0, swing), lay["door"], f, k)

    # labels and furniture
    for side in (0, 1):
        for i in range(n):
            x0 = i * W
            yc = D / 2 if side == 0 else D + C + D / 2
            label = f"{spec.label_prefix}{side + 1}{i + 1:02d}"
            _draw_label(doc, msp, spec, label, (x0 + W / 2, yc), lay["label"], f, i)
            if spec.furniture:
                _draw_furniture(doc, msp, spec, x0, yc, side, lay["furn"], P, f)
    msp.add_text("North", height=0.4 * f, dxfattribs={"layer": lay["label"]}).set_placement(
        P(L + 1, 2 * D + C + 1)
    )
    msp.add_text(f"{W * D:.0f} m2", height=0.2 * f, dxfattribs={"layer": lay["label"]}).set_placement(
        P(W / 2, D / 2 - 0.6), align=TextEntityAlignment.MIDDLE_CENTER
    )
    doc.saveas(path)
    return truth


def _draw_walls(msp, segs, doors, spec: PlanSpec, layer: str, P) -> None:  # type: ignore[no-untyped-def]
    if not spec.double_walls:
        for k, (a, b) in enumerate(segs):
            if math.dist(a, b) < 1e-9:
                continue
            if k % 2:
                msp.add_lwpolyline([P(*a), P(*b)], dxfattribs={"layer": layer})
            else:
                msp.add_line(P(*a), P(*b), dxfattribs={"layer": layer})
        return
    h = spec.wall_thickness_m / 2
    for a, b in segs:
        if math.dist(a, b) < 1e-9:
            continue
        (ax, ay), (bx, by) = a, b
        if ay == by:
            lo, hi = sorted((ax, bx))
            pts = [(lo, ay - h), (hi, ay - h), (hi, ay + h), (lo, ay + h)]  # open ends stay door-wide
        else:
            lo, hi = sorted((ay, by))
            pts = [(ax - h, lo - h), (ax + h, lo - h), (ax + h, hi + h), (ax - h, hi + h)]
        # a wall piece as a closed outline: faces and the jambs at its ends
        msp.add_lwpolyline([P(*p) for p in pts], close=True, dxfattribs={"layer": layer})


def _draw_door(doc, msp, spec: PlanSpec, hinge, along, swing, layer: str, f: float, k: int) -> None:  # type: ignore[no-untyped-def]
    w = spec.door_width_m
    hx, hy = hinge
    ux, uy = along
    nx, ny = swing
    ccw = ux * ny - uy * nx > 0
    a_u = math.degrees(math.atan2(uy, ux))
    a_n = math.degrees(math.atan2(ny, nx))
    start, end = (a_u, a_n) if ccw else (a_n, a_u)
    attrs = {"layer": layer}
    H = (hx * f, hy * f)
    leaf_end = ((hx + nx * w) * f, (hy + ny * w) * f)
    style = spec.door_style
    if style == "mixed":
        style = DOOR_STYLES[k % len(DOOR_STYLES)]
    if style == "arc":
        msp.add_arc(H, w * f, start, end, dxfattribs=attrs)
        msp.add_line(H, leaf_end, dxfattribs=attrs)
    elif style in ("block", "mirrored"):
        name = "DOOR90" if spec.scheme != "zero" else "B12"
        if name not in doc.blocks:
            blk = doc.blocks.new(name)
            blk.add_arc((0, 0), w * f, 0, 90)
            blk.add_line((0, 0), (0, w * f))
        if style == "block" or ccw:
            msp.add_blockref(name, H, dxfattribs={**attrs, "rotation": a_u, "yscale": 1 if ccw else -1})
        else:
            msp.add_blockref(name, H, dxfattribs={**attrs, "rotation": a_u + 180, "xscale": -1})
    elif style == "ocs":
        ocs = OCS((0, 0, -1))
        c = ocs.from_wcs((H[0], H[1], 0))
        msp.add_arc((c.x, c.y), w * f, 180 - end, 180 - start, dxfattribs={**attrs, "extrusion": (0, 0, -1)})
        msp.add_line(H, leaf_end, dxfattribs=attrs)
    elif style == "ellipse":
        msp.add_ellipse(
            H,
            major_axis=(w * f, 0, 0),
            ratio=1.0,
            start_param=math.radians(start),
            end_param=math.radians(end),
            dxfattribs=attrs,
        )
        msp.add_line(H, leaf_end, dxfattribs=attrs)
    elif style == "bulge":
        p0 = ((hx + ux * w) * f, (hy + uy * w) * f)
        # closed-leaf tip -> open-leaf tip as one 90° bulge, then the leaf back to the hinge
        bulge = math.tan(math.radians(90) / 4) * (1 if ccw else -1)
        msp.add_lwpolyline(
            [(p0[0], p0[1], bulge), (leaf_end[0], leaf_end[1], 0), (H[0], H[1], 0)],
            format="xyb",
            dxfattribs=attrs,
        )
    elif style == "spline":
        pts = []
        end = end if end > start else end + 360  # counter-clockwise from start to end
        for j in range(9):
            a = math.radians(start + (end - start) * j / 8)
            pts.append((H[0] + w * f * math.cos(a), H[1] + w * f * math.sin(a)))
        msp.add_spline(pts, dxfattribs=attrs)
        msp.add_line(H, leaf_end, dxfattribs=attrs)
    else:
        raise ValueError(style)


def _draw_label(doc, msp, spec: PlanSpec, text: str, at, layer: str, f: float, i: int) -> None:  # type: ignore[no-untyped-def]
    x, y = at
    h = 0.3 * f
    kind = spec.label_entity
    if kind == "mixed":
        kind = ("TEXT", "MTEXT", "ATTRIB")[i % 3]
    if kind == "TEXT":
        msp.add_text(text, height=h, dxfattribs={"layer": layer}).set_placement(
            (x * f, y * f), align=TextEntityAlignment.MIDDLE_CENTER
        )
    elif kind == "MTEXT":
        msp.add_mtext(
            f"\\A1;{{\\fArial|b1|i0;{text}}}",
            dxfattribs={"layer": layer, "char_height": h, "insert": (x * f, y * f), "attachment_point": 5},
        )
    elif kind == "ATTRIB":
        if "ROOMTAG" not in doc.blocks:
            blk = doc.blocks.new("ROOMTAG")
            blk.add_attdef("NUMBER", (0, 0), dxfattribs={"height": h})
        ref = msp.add_blockref("ROOMTAG", (x * f, y * f), dxfattribs={"layer": layer})
        ref.add_attrib(
            "NUMBER", text, (x * f, y * f), dxfattribs={"height": h, "layer": layer}
        ).set_placement((x * f, y * f), align=TextEntityAlignment.MIDDLE_CENTER)
    else:
        raise ValueError(kind)


def _draw_furniture(
    doc, msp, spec: PlanSpec, x0: float, yc: float, side: int, layer: str, P, f: float
) -> None:  # type: ignore[no-untyped-def]
    W = spec.room_width_m
    desk = [(x0 + 0.8, yc - 1.6), (x0 + 2.4, yc - 1.6), (x0 + 2.4, yc - 0.9), (x0 + 0.8, yc - 0.9)]
    # a cabinet standing against the outer wall (touching it), never in front of the door
    yw = 0.0 if side == 0 else 2 * spec.room_depth_m + spec.corridor_width_m
    t = spec.wall_thickness_m / 2 if spec.double_walls else 0.0
    yi = yw + t if side == 0 else yw - t
    cab = [
        (x0 + W - 1.6, yi),
        (x0 + W - 0.6, yi),
        (x0 + W - 0.6, yi + (0.5 if side == 0 else -0.5)),
        (x0 + W - 1.6, yi + (0.5 if side == 0 else -0.5)),
    ]
    if spec.scheme == "zero":  # on layer 0 furniture comes as blocks, as real drawings do
        name = "FURN-SET"
        if name not in doc.blocks:
            blk = doc.blocks.new(name)
            blk.add_lwpolyline([(0, 0), (1.6 * f, 0), (1.6 * f, 0.7 * f), (0, 0.7 * f)], close=True)
            blk.add_circle((0.8 * f, 1.1 * f), 0.25 * f)
            blk.add_text("Desk", height=0.15 * f).set_placement((0.8 * f, 0.35 * f))
        msp.add_blockref(name, P(*desk[0]))
        return
    msp.add_lwpolyline([P(*p) for p in desk], close=True, dxfattribs={"layer": layer})
    msp.add_circle(P(x0 + 1.6, yc - 0.5), 0.25 * f, dxfattribs={"layer": layer})
    msp.add_lwpolyline([P(*p) for p in cab], close=True, dxfattribs={"layer": layer})
