"""Two places in one region with no narrowing between them: cut along the mouth between wall ends.

The plans are drawn small for each rule: toilet stalls whose open fronts are as wide as the
stalls (the Escaldes school's floors 1 and 2), and an elevator hall open onto a corridor by more
than a double door (daoshi floor 3). A door marker elsewhere tells the builder the plan draws its
doors, so the openings are no doorway gaps.
"""

from __future__ import annotations

from pathlib import Path

import ezdxf
import pytest

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from isana.mapping.model import SemanticMap

W = {"layer": "A-WALL"}


def _text(msp, text: str, x: float, y: float) -> None:  # type: ignore[no-untyped-def]
    msp.add_text(text, height=0.2, dxfattribs={"layer": "A-AREA-IDEN"}).set_placement(
        (x, y), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER
    )


def _save(doc, tmp_path: Path, name: str) -> SemanticMap:  # type: ignore[no-untyped-def]
    p = tmp_path / name
    doc.saveas(p)
    return build_semantic_map([read_floorplan(p)])


def _new():  # type: ignore[no-untyped-def]
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    msp.add_circle((19, 3), 0.45, dxfattribs={"layer": "A-DOOR"})
    return doc, msp


def _splits(smap: SemanticMap) -> list[str]:
    return [i.message for i in smap.issues if i.code == "split_region"]


def test_open_fronted_stalls_are_cut_along_their_mouths(tmp_path: Path) -> None:
    """A 20 m × 4 m corridor; three 1.5 m × 1.5 m stalls along its south wall, each front a
    0.25 m return off its left partition: mouths 1.25 m, as wide as the stalls (no narrowing)."""
    doc, msp = _new()
    msp.add_lwpolyline([(0, 0), (20, 0), (20, 4), (0, 4)], close=True, dxfattribs=W)
    for x in (6.0, 7.5, 9.0, 10.5):
        msp.add_line((x, 0), (x, 1.5), dxfattribs=W)
        if x < 10.5:
            msp.add_line((x, 1.5), (x + 0.25, 1.5), dxfattribs=W)
    for x in (6.75, 8.25, 9.75):
        _text(msp, "W.C", x, 0.75)
    _text(msp, "Corridor", 3.0, 2.5)
    smap = _save(doc, tmp_path, "stalls.dxf")
    lvl = smap.levels[0]
    assert "two_labels" not in [i.code for i in smap.issues]
    stalls = [r for r in lvl.regions if r.label == "W.C"]
    assert len(stalls) == 3
    assert all(r.area_m2 == pytest.approx(2.25, rel=0.15) for r in stalls)
    for x in (6.75, 8.25, 9.75):
        region = lvl.region_at(x, 0.75)
        assert region is not None and region.label == "W.C"
    corridor = lvl.region_at(3.0, 2.5)
    assert corridor is not None and corridor.label == "Corridor"
    assert corridor.area_m2 == pytest.approx(80 - 3 * 2.25, rel=0.05)
    mouths = [m for m in _splits(smap) if "opening between the ends of two walls" in m]
    assert len(mouths) + sum("narrows" in m for m in _splits(smap)) == 3 and mouths


def test_a_hall_open_onto_a_corridor_is_cut_along_its_opening(tmp_path: Path) -> None:
    """A 3 m × 4 m hall open onto a 2 m corridor by 2.4 m (wider than a double door): the corridor
    wall's two ends are the cut."""
    doc, msp = _new()
    msp.add_lwpolyline([(8.3, 2), (0, 2), (0, 0), (20, 0), (20, 2), (10.7, 2)], dxfattribs=W)
    msp.add_lwpolyline([(8, 2), (8, 6), (11, 6), (11, 2)], dxfattribs=W)
    _text(msp, "Lift hall", 9.5, 4.5)
    _text(msp, "Corridor", 4.0, 1.0)
    smap = _save(doc, tmp_path, "hall.dxf")
    lvl = smap.levels[0]
    (msg,) = _splits(smap)
    assert "'Lift hall'" in msg and "'Corridor'" in msg and "2.4 m opening between the ends" in msg
    hall = lvl.region_at(9.5, 4.5)
    corridor = lvl.region_at(9.5, 1.0)
    assert hall is not None and hall.label == "Lift hall" and hall.area_m2 == pytest.approx(12.0, rel=0.08)
    assert corridor is not None and corridor.label == "Corridor"
    assert corridor.area_m2 == pytest.approx(40.0, rel=0.05)


def test_a_corridor_is_never_cut_across_between_door_jambs(tmp_path: Path) -> None:
    """Two labels along one corridor with doors off it: no wall end runs across the corridor, so
    the cut is the nearest-label one, reported as such, not a chord between two jambs."""
    doc, msp = _new()
    msp.add_lwpolyline([(0, 0), (20, 0), (20, 2), (0, 2)], close=True, dxfattribs=W)
    for x0 in (3.0, 9.0, 15.0):  # rooms above, each with a door swing in its wall
        msp.add_lwpolyline([(x0 + 0.9, 2), (x0 + 3, 2), (x0 + 3, 5), (x0, 5), (x0, 2)], dxfattribs=W)
        msp.add_arc((x0, 2), 0.9, 0, 90, dxfattribs={"layer": "A-DOOR"})
        msp.add_line((x0, 2), (x0, 2.9), dxfattribs={"layer": "A-DOOR"})
    _text(msp, "North hall", 2.0, 1.0)
    _text(msp, "South hall", 18.0, 1.0)
    smap = _save(doc, tmp_path, "corridor.dxf")
    msgs = _splits(smap)
    assert msgs and all("half-way" in m for m in msgs)


@pytest.mark.parametrize(("duct_w", "narrow"), [(0.4, True), (1.2, False)])
def test_a_label_on_a_duct_names_no_room(tmp_path: Path, duct_w: float, narrow: bool) -> None:
    """A "Riser" drawn as a walled box in a room's corner, 1.5 m long: 0.4 m wide it is a duct
    (a note, not a second name of the room around it); 1.2 m wide it is a walk-in store."""
    doc, msp = _new()
    msp.add_lwpolyline([(0, 0), (6, 0), (6, 4), (0, 4)], close=True, dxfattribs=W)
    msp.add_lwpolyline([(6, 2.5), (6 - duct_w, 2.5), (6 - duct_w, 4)], dxfattribs=W)
    _text(msp, "Riser", 6 - duct_w / 2, 3.25)
    _text(msp, "101", 2.5, 2.0)
    smap = _save(doc, tmp_path, f"duct_{duct_w:g}.dxf")
    codes = [i.code for i in smap.issues]
    labels = sorted(r.label for r in smap.levels[0].rooms)  # type: ignore[type-var]
    assert "two_labels" not in codes and "split_region" not in codes
    if narrow:
        assert labels == ["101"]
        msg = next(i.message for i in smap.issues if i.code == "narrow_space_label")
        assert "'Riser'" in msg and "too narrow to walk in" in msg
    else:
        assert labels == ["101", "Riser"] and "narrow_space_label" not in codes


def _corridor_with_rooms(msp, length: float = 20.0) -> None:  # type: ignore[no-untyped-def]
    """A ``length`` × 3 m corridor with two rooms above it, each with a door swing onto it."""
    msp.add_lwpolyline([(0, 0), (length, 0), (length, 3), (0, 3)], close=True, dxfattribs=W)
    for x0 in (2.0, length - 6):
        msp.add_lwpolyline([(x0 + 0.9, 3), (x0 + 4, 3), (x0 + 4, 6), (x0, 6), (x0, 3)], dxfattribs=W)
        msp.add_arc((x0, 3), 0.9, 0, 90, dxfattribs={"layer": "A-DOOR"})
        msp.add_line((x0, 3), (x0, 3.9), dxfattribs={"layer": "A-DOOR"})
        _text(msp, f"R{x0:g}", x0 + 2, 4.5)


def test_a_stalls_label_in_a_corridor_names_the_stall_not_the_corridor(tmp_path: Path) -> None:
    """One open-fronted stall off a corridor that has no label of its own: the stall's label
    must not name the corridor; the stall is cut off along its mouth."""
    doc, msp = _new()
    _corridor_with_rooms(msp)
    for x in (9.0, 10.5):  # the stall's partitions, each with a 0.25 m return at its front
        msp.add_line((x, 0), (x, 1.5), dxfattribs=W)
    msp.add_line((9.0, 1.5), (9.25, 1.5), dxfattribs=W)
    msp.add_line((10.5, 1.5), (10.25, 1.5), dxfattribs=W)
    _text(msp, "W.C", 9.75, 0.75)
    smap = _save(doc, tmp_path, "stall.dxf")
    lvl = smap.levels[0]
    stall = lvl.region_at(9.75, 0.75)
    corridor = lvl.region_at(5.0, 1.5)
    assert stall is not None and stall.label == "W.C" and stall.area_m2 == pytest.approx(2.25, rel=0.15)
    assert corridor is not None and corridor.label is None
    (msg,) = _splits(smap)
    assert "'W.C' lay in a corridor" in msg and "1.0 m opening between two wall ends" in msg


def test_a_corridors_own_label_between_two_columns_stays_the_corridors(tmp_path: Path) -> None:
    """Two 0.4 m piers face each other across a 40 m corridor (their faces are wall ends running
    at each other, 2.2 m apart); the 22 m² stretch holding the corridor's label, though under a
    fifth of the corridor, is larger than any bay: no cut."""
    doc, msp = _new()
    _corridor_with_rooms(msp, 40.0)
    for y0 in (0.0, 2.6):
        msp.add_lwpolyline([(7.5, y0), (7.9, y0), (7.9, y0 + 0.4), (7.5, y0 + 0.4)], close=True, dxfattribs=W)
    _text(msp, "Corridor", 4.0, 1.5)
    smap = _save(doc, tmp_path, "piers.dxf")
    corridor = smap.levels[0].region_at(30.0, 1.5)
    assert corridor is not None and corridor.label == "Corridor"
    assert _splits(smap) == []
