"""Walls drawn where real plans put them: partitions on the door layer, double lines on a layer
with no telling name, column casings on the door layer, and an outline open beside a wall end.

Each rule is one the roomsize office plan needed (its partitions on "A-325G - Internal Doors",
"Layer 1" double lines, octagonal column casings hinged between wall ends), drawn here small.
"""

from __future__ import annotations

import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest

from isana.io.floorplan import read_floorplan
from isana.mapping import outline
from isana.mapping.build import build_semantic_map
from isana.mapping.model import SemanticMap


def _plan(tmp_path: Path, middle: str, angle_deg: float = 0.0) -> Path:
    """Two 5 m × 6 m rooms side by side; the wall between them drawn as ``middle`` says."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    t = math.radians(angle_deg)

    def p(x: float, y: float) -> tuple[float, float]:
        return (x * math.cos(t) - y * math.sin(t), x * math.sin(t) + y * math.cos(t))

    w = {"layer": "A-WALL"}
    msp.add_lwpolyline([p(0, 0), p(10, 0), p(10, 6), p(0, 6)], close=True, dxfattribs=w)
    door = {"layer": "A-DOOR"}
    if middle == "door layer":  # one line with a door gap, both on the door layer
        msp.add_line(p(5, 0), p(5, 2.5), dxfattribs=door)
        msp.add_line(p(5, 3.4), p(5, 6), dxfattribs=door)
    elif middle == "double lines":  # a 0.1 m partition on a layer named "Layer 1"
        for x in (4.95, 5.05):
            msp.add_line(p(x, 0), p(x, 2.5), dxfattribs={"layer": "Layer 1"})
            msp.add_line(p(x, 3.4), p(x, 6), dxfattribs={"layer": "Layer 1"})
    elif middle == "single line":  # a counter's edge on "Layer 1": no wall
        msp.add_line(p(5, 0), p(5, 2.5), dxfattribs={"layer": "Layer 1"})
        msp.add_line(p(5, 3.4), p(5, 6), dxfattribs={"layer": "Layer 1"})
    c = p(5, 2.5)
    msp.add_arc(c, 0.9, 90 + angle_deg, 180 + angle_deg, dxfattribs=door)
    msp.add_line(c, p(4.1, 2.5), dxfattribs=door)
    for text, x in (("101", 2.5), ("102", 7.5)):
        msp.add_text(text, height=0.3, dxfattribs={"layer": "A-AREA-IDEN"}).set_placement(
            p(x, 3), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER
        )
    path = tmp_path / f"{middle.replace(' ', '_')}.dxf"
    doc.saveas(path)
    return path


def _build(p: Path) -> SemanticMap:
    return build_semantic_map([read_floorplan(p)])


def _codes(smap: SemanticMap) -> list[str]:
    return [i.code for i in smap.issues]


@pytest.mark.parametrize("middle", ["door layer", "double lines"])
def test_a_partition_drawn_on_the_door_layer_or_as_double_lines_bounds_the_rooms(
    tmp_path: Path, middle: str
) -> None:
    smap = _build(_plan(tmp_path, middle))
    lvl = smap.levels[0]
    assert [(r.label, len(r.door_ids)) for r in lvl.rooms] == [("101", 1), ("102", 1)]
    assert [r.area_m2 for r in lvl.rooms] == [pytest.approx(30.0, rel=0.05)] * 2
    assert "two_labels" not in _codes(smap) and "split_region" not in _codes(smap)
    rules = smap.meta["sources"][0]["rules"]["wall"]  # type: ignore[index]
    assert any("longer than any door leaf" in r or "double wall line" in r for r in rules)


def test_a_single_line_on_an_unrecognised_layer_is_no_wall(tmp_path: Path) -> None:
    """The line is no wall, so the two labels share one space: it is split between them by
    walking distance (reported), not along the line as if it were a wall."""
    smap = _build(_plan(tmp_path, "single line"))
    assert "two_labels" not in _codes(smap)
    issue = next(i for i in smap.issues if i.code == "split_region")
    assert "half-way" in issue.message
    rules = smap.meta["sources"][0]["rules"]["wall"]  # type: ignore[index]
    assert not any("Layer 1" in r for r in rules)


def test_a_column_casing_on_the_door_layer_is_no_door(tmp_path: Path) -> None:
    """A 0.6 m square casing (four lines on the door layer) where the outer wall stops."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    w = {"layer": "A-WALL"}
    msp.add_lwpolyline([(2.8, 0), (0, 0), (0, 4), (6, 4), (6, 0), (3.4, 0)], dxfattribs=w)
    square = [(2.8, -0.3), (3.4, -0.3), (3.4, 0.3), (2.8, 0.3)]
    for a, b in zip(square, square[1:] + square[:1], strict=True):
        msp.add_line(a, b, dxfattribs={"layer": "A-DOOR"})
    msp.add_text("101", height=0.3, dxfattribs={"layer": "A-AREA-IDEN"}).set_placement((3, 2))
    p = tmp_path / "column.dxf"
    doc.saveas(p)
    smap = _build(p)
    assert smap.levels[0].doors == ()
    assert [r.label for r in smap.levels[0].rooms] == ["101"]


def _gap_plan(tmp_path: Path, angle_deg: float) -> Path:
    """One 6 m × 4 m room, its outer wall open for 1.2 m (a window never drawn), turned."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    t = math.radians(angle_deg)
    rot = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    pts = np.array([(2.4, 0), (0, 0), (0, 4), (6, 4), (6, 0), (3.6, 0)]) @ rot.T
    msp.add_lwpolyline([tuple(q) for q in pts], dxfattribs={"layer": "A-WALL"})
    c = np.array([3.0, 2.0]) @ rot.T
    msp.add_text("101", height=0.3, dxfattribs={"layer": "A-AREA-IDEN"}).set_placement(tuple(c))
    p = tmp_path / f"gap_{angle_deg:g}.dxf"
    doc.saveas(p)
    return p


@pytest.mark.parametrize("angle", [0.0, 17.0, 33.0, 60.0])
def test_an_open_outer_wall_is_sealed_up_to_its_wall_ends_at_any_angle(tmp_path: Path, angle: float) -> None:
    smap = _build(_gap_plan(tmp_path, angle))
    assert "label_outside" not in _codes(smap)
    (room,) = smap.levels[0].rooms
    assert room.label == "101" and room.area_m2 == pytest.approx(24.0, rel=0.06)


def test_the_seal_reaches_the_wall_ends(tmp_path: Path) -> None:
    """No free cell is left between the seal and a wall end (4-connected leak)."""
    from isana.mapping.build import grid_frame_for
    from isana.mapping.classify import classify_plan
    from isana.mapping.level import _wall_grid
    from isana.mapping.regions import label_regions

    plan = read_floorplan(_gap_plan(tmp_path, 17.0))
    cls = classify_plan(plan)
    frame = grid_frame_for([plan], 0.1, [cls])
    walls = _wall_grid(cls, frame)
    seal, issues = outline.seal_outline(walls, walls, frame, 1)
    assert [i.code for i in issues] == ["open_outline"]
    comps, _ = label_regions(~(walls | seal))
    r, c = frame.cell_of(plan.texts[0].x_m, plan.texts[0].y_m)
    border = set(np.unique(np.concatenate([comps[0], comps[-1], comps[:, 0], comps[:, -1]])).tolist())
    assert comps[r, c] not in border


def test_a_plan_without_door_symbols_gets_its_doorways_from_the_gaps(tmp_path: Path) -> None:
    """Two rooms above a corridor, double walls 0.2 m thick, each room's doorway a bare 0.9 m gap
    (capped wall ends), and a 1.2 m gap in the outer wall (a window never drawn): the two
    doorways are doors, the window is not."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    w = {"layer": "A-WALL"}
    # the outer wall's two faces, open at x 3-4.2 on the north side (the window)
    msp.add_lwpolyline([(3, 7), (0, 7), (0, 0), (12, 0), (12, 7), (4.2, 7)], dxfattribs=w)
    msp.add_lwpolyline(
        [(3, 7.2), (-0.2, 7.2), (-0.2, -0.2), (12.2, -0.2), (12.2, 7.2), (4.2, 7.2)], dxfattribs=w
    )
    msp.add_line((3, 7), (3, 7.2), dxfattribs=w)
    msp.add_line((4.2, 7), (4.2, 7.2), dxfattribs=w)
    for y in (2.0, 2.2):  # the corridor wall, open at x 2-2.9 and 8-8.9
        for x0, x1 in ((0, 2), (2.9, 8), (8.9, 12)):
            msp.add_line((x0, y), (x1, y), dxfattribs=w)
    for x in (2, 2.9, 8, 8.9):  # the jambs' caps
        msp.add_line((x, 2.0), (x, 2.2), dxfattribs=w)
    msp.add_line((6, 2.2), (6, 7), dxfattribs=w)  # between the rooms
    for text, x in (("101", 3.0), ("102", 9.0)):
        msp.add_text(text, height=0.3, dxfattribs={"layer": "A-AREA-IDEN"}).set_placement((x, 4.5))
    p = tmp_path / "gaps.dxf"
    doc.saveas(p)
    smap = _build(p)
    lvl = smap.levels[0]
    assert [(r.label, len(r.door_ids)) for r in lvl.rooms] == [("101", 1), ("102", 1)]
    assert sorted(d.x_m for d in lvl.doors) == [pytest.approx(2.45, abs=0.15), pytest.approx(8.45, abs=0.15)]
    assert all(d.width_m == pytest.approx(0.9, abs=0.1) for d in lvl.doors)
    assert "no_doors" not in _codes(smap)


def _gap_rule_plan(tmp_path: Path, name: str, draw, south: float = 0.0) -> SemanticMap:  # type: ignore[no-untyped-def]
    """No door symbol anywhere (so doorways come from wall gaps): a 12 m corridor (y ``south``-2)
    whose north wall is drawn by ``draw(msp)``, and room 101 (x 0-6) north of it with a bare
    0.9 m doorway (x 2-2.9) in that wall's west half, room 102 (x 6-12) east of it."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    w = {"layer": "A-WALL"}
    msp.add_lwpolyline([(0, 2), (0, south), (12, south), (12, 2)], dxfattribs=w)
    msp.add_lwpolyline([(0, 2.2), (0, 6), (12, 6), (12, 2.2)], dxfattribs=w)
    msp.add_line((6, 2.2), (6, 6), dxfattribs=w)
    for y in (2.0, 2.2):  # room 101's doorway, capped jambs
        msp.add_line((0, y), (2, y), dxfattribs=w)
        msp.add_line((2.9, y), (6, y), dxfattribs=w)
    msp.add_line((2, 2), (2, 2.2), dxfattribs=w)
    msp.add_line((2.9, 2), (2.9, 2.2), dxfattribs=w)
    draw(msp, w)
    for text, x in (("101", 3.0), ("102", 9.0)):
        msp.add_text(text, height=0.3, dxfattribs={"layer": "A-AREA-IDEN"}).set_placement((x, 4.5))
    p = tmp_path / f"{name}.dxf"
    doc.saveas(p)
    return _build(p)


def test_a_wall_drawn_whole_in_pieces_has_no_doorway(tmp_path: Path) -> None:
    """Room 102's wall drawn whole, its two faces in pieces broken at different places (at a
    mullion tick and further on): the pieces' ends face each other on the diagonal, 1.2 m apart,
    but each line runs on from its end, so no doorway."""

    def whole(msp, w) -> None:  # type: ignore[no-untyped-def]
        msp.add_line((6, 2.0), (8, 2.0), dxfattribs=w)
        msp.add_line((8, 2.0), (12, 2.0), dxfattribs=w)
        msp.add_line((6, 2.2), (9.2, 2.2), dxfattribs=w)
        msp.add_line((9.2, 2.2), (12, 2.2), dxfattribs=w)
        msp.add_line((8, 2.0), (8, 2.2), dxfattribs=w)  # the tick

    lvl = _gap_rule_plan(tmp_path, "whole", whole).levels[0]
    assert [d.x_m for d in lvl.doors] == [pytest.approx(2.45, abs=0.15)]
    assert [(r.label, len(r.door_ids)) for r in lvl.rooms] == [("101", 1), ("102", 0)]


def test_partitions_meeting_a_corridor_across_it_are_no_doorway(tmp_path: Path) -> None:
    """A partition north of the corridor and one south of it both end on the corridor's walls
    (T-junctions), facing each other 1.7 m apart across it: no doorway across the corridor."""

    def whole(msp, w) -> None:  # type: ignore[no-untyped-def]
        for y in (2.0, 2.2):
            msp.add_line((6, y), (12, y), dxfattribs=w)
        msp.add_line((9, 0.3), (9, -3), dxfattribs=w)  # a partition south of the corridor ...
        msp.add_lwpolyline([(6, 0.3), (6, -3), (12, -3), (12, 0.3)], dxfattribs=w)

    def across(msp, w) -> None:  # type: ignore[no-untyped-def]
        whole(msp, w)
        msp.add_line((9, 2.0), (9, 2.2), dxfattribs=w)  # ... and one north of it, through the wall
        msp.add_line((9, 2.2), (9, 6), dxfattribs=w)

    lvl = _gap_rule_plan(tmp_path, "across", across, south=0.3).levels[0]
    assert not [d for d in lvl.doors if abs(d.x_m - 9) < 0.3]
    assert [d.x_m for d in lvl.doors] == [pytest.approx(2.45, abs=0.15)]


def test_a_double_door_opening_drawn_a_little_over_1_8_m_is_a_doorway(tmp_path: Path) -> None:
    """Room 102's doorway drawn 1805 mm wide (a double door; CAD sizes are rarely exact)."""

    def double(msp, w) -> None:  # type: ignore[no-untyped-def]
        for y in (2.0, 2.2):
            msp.add_line((6, y), (8, y), dxfattribs=w)
            msp.add_line((9.805, y), (12, y), dxfattribs=w)
        msp.add_line((8, 2.0), (8, 2.2), dxfattribs=w)
        msp.add_line((9.805, 2.0), (9.805, 2.2), dxfattribs=w)

    lvl = _gap_rule_plan(tmp_path, "double", double).levels[0]
    assert sorted(round(d.width_m, 2) for d in lvl.doors) == [0.9, pytest.approx(1.8, abs=0.03)]
    assert [(r.label, len(r.door_ids)) for r in lvl.rooms] == [("101", 1), ("102", 1)]
