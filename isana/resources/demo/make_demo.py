"""Draw the demo building as two DXF floors and build its semantic map.

    python maps/demo/make_demo.py            # writes level1.dxf, level6.dxf, building.json, building.png

The building is modelled on the ISANA paper's test floor (CCNY Steinman Hall, 6th floor,
about 35 m × 32 m): a hallway loop around a core, rooms 601… on level 6 and 101… plus a
Lobby on level 1, stairs and an elevator at the same place on both floors. It is drawn the
way real CAD drawings are: walls as LINE and LWPOLYLINE on A-WALL, doors as swing arcs with
leaves or as (partly mirrored) blocks on A-DOOR, one swing in an OCS with extrusion (0, 0, -1),
room numbers as TEXT or formatted MTEXT on A-AREA-IDEN, area notes beside them, furniture on
I-FURN (some as blocks), stair treads on A-FLOR-STRS and the elevator car on A-FLOR-EVTR.
Level 6 is drawn in millimetres, level 1 in metres.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import ezdxf
from ezdxf.math import OCS

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
DOOR_W = 0.9  # metres

# The elevator car and the stair centre (map frame, metres): the connectors' positions.
ELEVATOR_XY = (12.75, 9.55)
STAIRS_XY = (9.75, 12.0)


@dataclass(frozen=True)
class DoorSpec:
    """A door: hinge point, unit vector along the wall to the far jamb, unit vector it swings to."""

    hinge: tuple[float, float]
    along: tuple[float, float]
    swing: tuple[float, float]
    width: float = DOOR_W


def _rooms(level: int) -> list[tuple[str, tuple[float, float], tuple[float, float, float, float]]]:
    """(label, label point, (x0, y0, x1, y1)) of every labelled room of a level."""
    p = "6" if level == 6 else "1"

    def n(i: int) -> str:
        return f"{p}{i:02d}"

    rooms: list[tuple[str, tuple[float, float, float, float]]] = []
    if level == 6:
        south = [(0, 9), (9, 15), (15, 21), (21, 26), (26, 35)]
        rooms += [(n(i + 1), (a, 0, b, 6)) for i, (a, b) in enumerate(south)]
        k = 6
    else:
        rooms += [(n(1), (0, 0, 9, 6)), ("Lobby", (9, 0, 26, 6)), (n(2), (26, 0, 35, 6))]
        k = 3
    for a, b in [(6, 12), (12, 19), (19, 26)]:
        rooms.append((n(k), (29, a, 35, b)))
        k += 1
    for a, b in [(26, 35), (20, 26), (14, 20), (9, 14), (0, 9)]:
        rooms.append((n(k), (a, 26, b, 32)))
        k += 1
    for a, b in [(19, 26), (12, 19), (6, 12)]:
        rooms.append((n(k), (0, a, 6, b)))
        k += 1
    for a, b in [(8, 14), (14, 21), (21, 27)]:
        rooms.append((n(k), (a, 16, b, 24)))
        k += 1
    rooms.append((n(k), (20, 8, 27, 16)))
    rooms.append(("Restroom", (14, 8, 20, 16)))
    rooms.append(("Stair 1", (8, 8, 11.5, 16)))
    rooms.append(("Elevator 1", (11.5, 8, 14, 11)))
    out = []
    for label, (x0, y0, x1, y1) in rooms:
        pt = ((x0 + x1) / 2, (y0 + y1) / 2)
        if label == "Stair 1":
            pt = (9.75, 9.0)
        out.append((label, pt, (x0, y0, x1, y1)))
    return out


def _walls(level: int) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Wall centre lines (before door openings are cut)."""
    w: list[tuple[tuple[float, float], tuple[float, float]]] = [
        ((0, 6), (35, 6)),
        ((0, 26), (35, 26)),
        ((8, 8), (27, 8)),
        ((8, 24), (27, 24)),
        ((6, 6), (6, 26)),
        ((29, 6), (29, 26)),
        ((8, 8), (8, 24)),
        ((27, 8), (27, 24)),
        ((8, 16), (27, 16)),
        ((14, 16), (14, 24)),
        ((21, 16), (21, 24)),
        ((11.5, 8), (11.5, 16)),
        ((14, 8), (14, 16)),
        ((11.5, 11), (14, 11)),
        ((20, 8), (20, 16)),
    ]
    south = [9, 15, 21, 26] if level == 6 else [9, 26]
    w += [((x, 0), (x, 6)) for x in south]
    w += [((x, 26), (x, 32)) for x in (9, 14, 20, 26)]
    w += [((0, y), (6, y)) for y in (12, 19)]
    w += [((29, y), (35, y)) for y in (12, 19)]
    return w


def _doors(level: int) -> list[DoorSpec]:
    d: list[DoorSpec] = []
    # rooms on the outer bands open inward (away from the corridor)
    south_x = [7.0, 11.5, 17.5, 23.0, 27.2] if level == 6 else [7.0, 12.0, 21.0, 27.2]
    for i, x in enumerate(south_x):
        flip = i % 2
        d.append(DoorSpec((x + DOOR_W * flip, 6), (1 - 2 * flip, 0), (0, -1)))
    for i, y in enumerate([9.0, 15.0, 22.0]):
        flip = i % 2
        d.append(DoorSpec((29, y + DOOR_W * flip), (0, 1 - 2 * flip), (1, 0)))
    for i, x in enumerate([27.2, 22.5, 16.5, 11.0, 7.0]):
        flip = i % 2
        d.append(DoorSpec((x + DOOR_W * flip, 26), (1 - 2 * flip, 0), (0, 1)))
    for i, y in enumerate([22.0, 15.0, 9.0]):
        flip = i % 2
        d.append(DoorSpec((6, y + DOOR_W * flip), (0, 1 - 2 * flip), (-1, 0)))
    for i, x in enumerate([10.5, 17.0, 23.5]):
        flip = i % 2
        d.append(DoorSpec((x + DOOR_W * flip, 24), (1 - 2 * flip, 0), (0, -1)))
    for i, x in enumerate([9.0, 12.3, 16.5, 23.0]):
        flip = i % 2
        d.append(DoorSpec((x + DOOR_W * flip, 8), (1 - 2 * flip, 0), (0, 1)))
    if level == 6:
        d.append(DoorSpec((15, 2.0), (0, 1), (-1, 0)))  # 602 <-> 603 connecting door
    else:
        # the lobby's entrance: a double door in the exterior wall, opening outward
        d.append(DoorSpec((16.6, 0), (1, 0), (0, -1)))
        d.append(DoorSpec((18.4, 0), (-1, 0), (0, -1)))
    return d


def _cut(walls, doors):  # type: ignore[no-untyped-def]
    """Split wall lines where doors sit, leaving the door openings free."""
    out = []
    for (ax, ay), (bx, by) in walls:
        pieces = [((ax, ay), (bx, by))]
        for dr in doors:
            hx, hy = dr.hinge
            tx, ty = hx + dr.along[0] * dr.width, hy + dr.along[1] * dr.width
            new = []
            for (px, py), (qx, qy) in pieces:
                if py == qy == hy == ty and min(px, qx) <= min(hx, tx) and max(hx, tx) <= max(px, qx):
                    lo, hi = sorted((hx, tx))
                    a, b = sorted((px, qx))
                    new += [((a, py), (lo, py)), ((hi, py), (b, py))]
                elif px == qx == hx == tx and min(py, qy) <= min(hy, ty) and max(hy, ty) <= max(py, qy):
                    lo, hi = sorted((hy, ty))
                    a, b = sorted((py, qy))
                    new += [((px, a), (px, lo)), ((px, hi), (px, b))]
                else:
                    new.append(((px, py), (qx, qy)))
            pieces = [p for p in new if math.dist(*p) > 1e-9]
        out += pieces
    return out


Scale = Callable[[tuple[float, float]], tuple[float, float]]


def draw_level(level: int, path: Path) -> None:
    """Write one floor's DXF."""
    scale = 1000.0 if level == 6 else 1.0  # level 6 in millimetres, level 1 in metres
    doc = ezdxf.new("R2010", setup=True)
    doc.header["$INSUNITS"] = 4 if level == 6 else 6
    for name, color in (
        ("A-WALL", 7),
        ("A-DOOR", 3),
        ("A-AREA-IDEN", 2),
        ("I-FURN", 8),
        ("A-FLOR-STRS", 5),
        ("A-FLOR-EVTR", 6),
        ("A-ANNO-NOTE", 1),
    ):
        doc.layers.add(name, color=color)
    msp = doc.modelspace()

    def s(p: tuple[float, float]) -> tuple[float, float]:
        return (p[0] * scale, p[1] * scale)

    doors = _doors(level)
    _draw_walls(msp, level, doors, s)
    # a door block: hinge at the origin, closed leaf along +x, swinging to +y (entities on layer 0)
    blk = doc.blocks.new("DOOR-SWING-0900")
    r = DOOR_W * scale
    blk.add_arc((0, 0), r, 0, 90)
    blk.add_line((0, 0), (0, r))
    for k, dr in enumerate(doors):
        _draw_door(msp, dr, k, scale)
    _draw_furniture(doc, msp, level, s, scale)
    _draw_labels(msp, level, s, scale)
    _draw_stairs_and_elevator(msp, level, s, scale)
    _save_fixed(doc, path)


def _draw_walls(msp: Any, level: int, doors: Any, s: Scale) -> None:
    """The exterior wall (one LWPOLYLINE, open at the lobby entrance on level 1) and the
    interior walls cut at the doors, as a mix of LWPOLYLINEs and LINEs."""
    if level == 6:
        msp.add_lwpolyline(
            [s(p) for p in [(0, 0), (35, 0), (35, 32), (0, 32)]], close=True, dxfattribs={"layer": "A-WALL"}
        )
    else:
        msp.add_lwpolyline(
            [s(p) for p in [(16.6, 0), (0, 0), (0, 32), (35, 32), (35, 0), (18.4, 0)]],
            dxfattribs={"layer": "A-WALL"},
        )
    pieces = _cut(_walls(level), doors)
    for i, (a, b) in enumerate(pieces):
        if i % 3 == 0:
            msp.add_lwpolyline([s(a), s(b)], dxfattribs={"layer": "A-WALL"})
        else:
            msp.add_line(s(a), s(b), dxfattribs={"layer": "A-WALL"})


def _draw_furniture(doc: Any, msp: Any, level: int, s: Scale, scale: float) -> None:
    """A desk block and loose tables and chairs, stall partitions, bookcases against walls."""
    desk = doc.blocks.new("DESK-1600")
    desk.add_lwpolyline([(0, 0), (1.6 * scale, 0), (1.6 * scale, 0.8 * scale), (0, 0.8 * scale)], close=True)
    desk.add_circle((0.8 * scale, 1.2 * scale), 0.25 * scale)
    for k, (label, (lx, ly), (x0, y0, _x1, y1)) in enumerate(_rooms(level)):
        if label.startswith(("Stair", "Elevator")):
            continue
        if label == "Restroom":
            for i in range(3):  # stall partitions are fixtures: obstacles, not walls
                xs = 15.0 + 1.5 * i
                msp.add_line(s((xs, 14.5)), s((xs, 16.0)), dxfattribs={"layer": "I-FURN"})
            continue
        if k % 2 == 0:
            msp.add_blockref("DESK-1600", s((lx - 0.8, ly - 1.6)), dxfattribs={"layer": "I-FURN"})
        else:
            msp.add_lwpolyline(
                [s(p) for p in [(lx - 1, ly - 2), (lx + 1, ly - 2), (lx + 1, ly - 1.2), (lx - 1, ly - 1.2)]],
                close=True,
                dxfattribs={"layer": "I-FURN"},
            )
            msp.add_circle(s((lx, ly - 0.8)), 0.25 * scale, dxfattribs={"layer": "I-FURN"})
        # a bookcase standing against the room's wall farthest from the corridor
        if y0 == 0:
            msp.add_lwpolyline(
                [s(p) for p in [(x0 + 0.5, 0), (x0 + 2.5, 0), (x0 + 2.5, 0.4), (x0 + 0.5, 0.4)]],
                close=True,
                dxfattribs={"layer": "I-FURN"},
            )
        elif y1 == 32:
            msp.add_lwpolyline(
                [s(p) for p in [(x0 + 0.5, 31.6), (x0 + 2.5, 31.6), (x0 + 2.5, 32), (x0 + 0.5, 32)]],
                close=True,
                dxfattribs={"layer": "I-FURN"},
            )


def _draw_labels(msp: Any, level: int, s: Scale, scale: float) -> None:
    """Room labels: TEXT (centred on an align point) or formatted MTEXT, plus area notes."""
    h = 0.35 * scale
    for k, (label, (lx, ly), (x0, y0, x1, y1)) in enumerate(_rooms(level)):
        if k % 3 == 0:
            msp.add_mtext(
                f"{{\\fArial|b1;{label}}}",
                dxfattribs={
                    "layer": "A-AREA-IDEN",
                    "char_height": h,
                    "insert": s((lx, ly)),
                    "attachment_point": 5,
                },
            )
        else:
            t = msp.add_text(label, height=h, dxfattribs={"layer": "A-AREA-IDEN"})
            t.set_placement(s((lx, ly)), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER)
        if k % 4 == 1:
            area = (x1 - x0) * (y1 - y0)
            msp.add_text(
                f"{area:.0f} m2", height=0.2 * scale, dxfattribs={"layer": "A-AREA-IDEN"}
            ).set_placement(s((lx, ly - 0.5)), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER)
    t = msp.add_text("Corridor", height=h, dxfattribs={"layer": "A-AREA-IDEN"})
    t.set_placement(s((17.5, 25.0)), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER)
    msp.add_text("North", height=0.5 * scale, dxfattribs={"layer": "A-ANNO-NOTE"}).set_placement(s((36, 33)))
    msp.add_text(f"LEVEL {level}", height=0.5 * scale, dxfattribs={"layer": "A-ANNO-NOTE"}).set_placement(
        s((0, 33))
    )


def _draw_stairs_and_elevator(msp: Any, level: int, s: Scale, scale: float) -> None:
    """Stair treads wall to wall (they must not split the stair room), an arrow, the elevator car."""
    for i in range(17):
        y = 10.0 + 0.3 * i
        msp.add_line(s((8, y)), s((11.5, y)), dxfattribs={"layer": "A-FLOR-STRS"})
    msp.add_lwpolyline(
        [s(p) for p in [(9.75, 10.2), (9.75, 14.8), (9.45, 14.4), (9.75, 14.8), (10.05, 14.4)]],
        dxfattribs={"layer": "A-FLOR-STRS"},
    )
    msp.add_text(
        "UP" if level == 1 else "DN", height=0.25 * scale, dxfattribs={"layer": "A-FLOR-STRS"}
    ).set_placement(s((10.2, 10.3)))
    ex0, ey0, ex1, ey1 = 11.8, 8.4, 13.7, 10.7
    msp.add_lwpolyline(
        [s(p) for p in [(ex0, ey0), (ex1, ey0), (ex1, ey1), (ex0, ey1)]],
        close=True,
        dxfattribs={"layer": "A-FLOR-EVTR"},
    )
    msp.add_line(s((ex0, ey0)), s((ex1, ey1)), dxfattribs={"layer": "A-FLOR-EVTR"})
    msp.add_line(s((ex0, ey1)), s((ex1, ey0)), dxfattribs={"layer": "A-FLOR-EVTR"})


def _save_fixed(doc: Any, path: Path) -> None:
    """Save with the same bytes on every run (no dates, GUIDs)."""
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        doc.saveas(path)
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = False
    text = path.read_text(encoding="utf-8")
    path.write_text(
        re.sub(r"(\d+\.\d+\.\d+ @ )\d{4}-\d\d-\d\dT[0-9:.+]+", r"\g<1>2000-01-01T00:00:00+00:00", text),
        encoding="utf-8",
    )



def _draw_door(msp, dr: DoorSpec, k: int, scale: float) -> None:  # type: ignore[no-untyped-def]
    """Draw one door in one of four CAD styles (arc + leaf, block, mirrored block, OCS arc)."""
    hx, hy = dr.hinge
    ux, uy = dr.along
    nx, ny = dr.swing
    w = dr.width
    ccw = ux * ny - uy * nx > 0
    a_u = math.degrees(math.atan2(uy, ux))
    a_n = math.degrees(math.atan2(ny, nx))
    layer = {"layer": "A-DOOR"}
    style = k % 4
    H = (hx * scale, hy * scale)
    if style == 0:  # plain arc and leaf line in modelspace
        start, end = (a_u, a_n) if ccw else (a_n, a_u)
        msp.add_arc(H, w * scale, start, end, dxfattribs=layer)
        msp.add_line(H, ((hx + nx * w) * scale, (hy + ny * w) * scale), dxfattribs=layer)
    elif style == 1:  # block, mirrored by a negative y scale when it swings clockwise
        msp.add_blockref(
            "DOOR-SWING-0900", H, dxfattribs={**layer, "rotation": a_u, "yscale": 1 if ccw else -1}
        )
    elif style == 2:  # block, mirrored by a negative x scale (and turned half round)
        if ccw:
            msp.add_blockref("DOOR-SWING-0900", H, dxfattribs={**layer, "rotation": a_u})
        else:
            msp.add_blockref("DOOR-SWING-0900", H, dxfattribs={**layer, "rotation": a_u + 180, "xscale": -1})
    else:  # an arc in an object coordinate system with extrusion (0, 0, -1): mirrored raw values
        ocs = OCS((0, 0, -1))
        centre = ocs.from_wcs((H[0], H[1], 0))
        start, end = (a_u, a_n) if ccw else (a_n, a_u)
        o_start, o_end = 180 - end, 180 - start  # mirroring x reverses the angles
        msp.add_arc(
            (centre.x, centre.y), w * scale, o_start, o_end, dxfattribs={**layer, "extrusion": (0, 0, -1)}
        )
        msp.add_line(H, ((hx + nx * w) * scale, (hy + ny * w) * scale), dxfattribs=layer)


def main() -> int:
    """Draw both floors, build the map, join the floors, add POIs and render it."""
    if os.environ.get("PYTHONHASHSEED") != "0":  # ezdxf orders some DXF objects by hash: pin it
        env = {**os.environ, "PYTHONHASHSEED": "0"}
        return subprocess.run([sys.executable, __file__, *sys.argv[1:]], env=env, check=False).returncode
    sys.path.insert(0, str(REPO))
    from isana.cli import main as isana

    l1, l6 = HERE / "level1.dxf", HERE / "level6.dxf"
    out = HERE / "building.json"
    draw_level(1, l1)
    draw_level(6, l6)
    steps = [
        [
            "map",
            "build",
            str(l1),
            str(l6),
            "--levels",
            "1,6",
            "--no-auto-connect",
            "--no-cache",
            "--name",
            "Demo building",
            "-o",
            str(out),
        ],
        [
            "map",
            "connect",
            str(out),
            "--kind",
            "elevator",
            "--name",
            "Elevator",
            "--at",
            f"{ELEVATOR_XY[0]},{ELEVATOR_XY[1]}",
            "--levels",
            "1,6",
        ],
        [
            "map",
            "connect",
            str(out),
            "--kind",
            "stairs",
            "--name",
            "Stairs",
            "--at",
            f"{STAIRS_XY[0]},{STAIRS_XY[1]}",
            "--levels",
            "1,6",
        ],
        ["map", "poi", "add", str(out), "--name", "Water fountain", "--at", "18,7", "--level", "6"],
        ["map", "poi", "add", str(out), "--name", "Information desk", "--at", "17.5,3.5", "--level", "1"],
        ["map", "render", str(out), "-o", str(HERE / "building.png")],
    ]
    for argv in steps:
        status = isana(argv)
        if status != 0:
            print(f"make_demo: 'isana {' '.join(argv)}' failed with status {status}", file=sys.stderr)
            return status
    print(f"wrote {l1.name}, {l6.name}, {out.name} and building.png in {HERE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
