"""Recoverable problems become map issues (audit entries), never exceptions."""

from __future__ import annotations

from pathlib import Path

import ezdxf
import pytest

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from isana.mapping.model import SemanticMap


def _room_plan(tmp_path: Path, *, gap_m: float = 0.0, slip_m: float = 0.0, extra=None) -> Path:  # type: ignore[no-untyped-def]
    """Two 5 m × 4 m rooms side by side with a door between them (metres, AIA layers); the middle
    wall's top ``gap_m`` left open, or its upper part drawn as two pieces ``slip_m`` apart."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    w = {"layer": "A-WALL"}
    msp.add_lwpolyline([(0, 0), (10, 0), (10, 4), (0, 4)], close=True, dxfattribs=w)
    msp.add_line((5, 0), (5, 1.5), dxfattribs=w)
    if slip_m > 0:  # two pieces in line, a drawing slip between them
        msp.add_line((5, 2.4), (5, 3.0), dxfattribs=w)
        msp.add_line((5, 3.0 + slip_m), (5, 4), dxfattribs=w)
    else:
        msp.add_line((5, 2.4), (5, 4 - gap_m), dxfattribs=w)  # an open wall when gap_m > 0
    msp.add_arc((5, 1.5), 0.9, 90, 180, dxfattribs={"layer": "A-DOOR"})
    msp.add_line((5, 1.5), (4.1, 1.5), dxfattribs={"layer": "A-DOOR"})
    for text, x in (("101", 2.5), ("102", 7.5)):
        msp.add_text(text, height=0.3, dxfattribs={"layer": "A-AREA-IDEN"}).set_placement(
            (x, 2), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER
        )
    if extra:
        extra(msp)
    p = tmp_path / "rooms.dxf"
    doc.saveas(p)
    return p


def _build(p: Path) -> SemanticMap:
    return build_semantic_map([read_floorplan(p)])


def codes(smap: SemanticMap) -> list[str]:
    return [i.code for i in smap.issues]


def test_a_clean_plan_has_no_issues(tmp_path: Path) -> None:
    smap = _build(_room_plan(tmp_path))
    assert codes(smap) == []
    lvl = smap.levels[0]
    assert [(r.label, len(r.door_ids)) for r in lvl.rooms] == [("101", 1), ("102", 1)]
    assert lvl.doors[0].width_m == pytest.approx(0.9)
    assert lvl.rooms[0].area_m2 == pytest.approx(20.0, rel=0.03)


def test_a_small_gap_in_a_wall_is_closed_and_reported(tmp_path: Path) -> None:
    smap = _build(_room_plan(tmp_path, gap_m=0.3))
    assert "open_wall" in codes(smap)
    issue = next(i for i in smap.issues if i.code == "open_wall")
    assert issue.x_m == pytest.approx(5.0, abs=0.3) and issue.y_m == pytest.approx(3.85, abs=0.3)
    assert [r.label for r in smap.levels[0].rooms] == ["101", "102"]


@pytest.mark.parametrize("gap_m", [0.3, 0.45])
def test_a_slip_between_two_wall_ends_in_line_is_closed(tmp_path: Path, gap_m: float) -> None:
    """The middle wall drawn as two pieces in line, 0.3 or 0.45 m apart (a closing never joins those)."""
    smap = _build(_room_plan(tmp_path, slip_m=gap_m))
    assert "open_wall" in codes(smap) and "split_region" not in codes(smap)
    issue = next(i for i in smap.issues if i.code == "open_wall")
    assert issue.x_m == pytest.approx(5.0, abs=0.2) and issue.y_m == pytest.approx(3.0 + gap_m / 2, abs=0.2)
    assert [(r.label, len(r.door_ids)) for r in smap.levels[0].rooms] == [("101", 1), ("102", 1)]


def test_an_undrawn_opening_narrower_than_a_double_door_splits_the_two_rooms(tmp_path: Path) -> None:
    smap = _build(_room_plan(tmp_path, gap_m=1.2))
    assert "two_labels" not in codes(smap)
    issue = next(i for i in smap.issues if i.code == "split_region")
    assert "'101'" in issue.message and "'102'" in issue.message and "1.2 m" in issue.message
    assert issue.x_m == pytest.approx(5.0, abs=0.3) and issue.y_m == pytest.approx(3.4, abs=0.3)
    rooms = smap.levels[0].rooms
    assert [r.label for r in rooms] == ["101", "102"]
    assert [r.area_m2 for r in rooms] == [pytest.approx(20.0, rel=0.05)] * 2


def _open_space(tmp_path: Path, labels: tuple[tuple[str, float, float], ...]) -> Path:
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (10, 0), (10, 4), (0, 4)], close=True, dxfattribs={"layer": "A-WALL"})
    for text, x, y in labels:
        msp.add_text(text, height=0.3, dxfattribs={"layer": "A-AREA-IDEN"}).set_placement((x, y))
    p = tmp_path / "open.dxf"
    doc.saveas(p)
    return p


def test_two_labels_in_one_open_space_are_split_half_way_and_reported(tmp_path: Path) -> None:
    """Nothing drawn between two names in one 10 m × 4 m space: each gets the floor nearest its
    label on foot (the line falls half-way between them), and the issue says so."""
    smap = _build(_open_space(tmp_path, (("101", 2.5, 2.0), ("102", 7.5, 2.0))))
    assert "two_labels" not in codes(smap)
    issue = next(i for i in smap.issues if i.code == "split_region")
    assert "'101'" in issue.message and "'102'" in issue.message and "half-way" in issue.message
    rooms = smap.levels[0].rooms
    assert [r.label for r in rooms] == ["101", "102"]
    half_way = (rooms[0].label_x_m + rooms[1].label_x_m) / 2  # type: ignore[operator]
    assert issue.x_m == pytest.approx(half_way, abs=0.2)
    assert [r.area_m2 for r in rooms] == [
        pytest.approx(4 * half_way, rel=0.05),
        pytest.approx(4 * (10 - half_way), rel=0.05),
    ]
    assert lvl_region_x(smap, half_way - 0.3) == "101" and lvl_region_x(smap, half_way + 0.3) == "102"


def lvl_region_x(smap: SemanticMap, x: float) -> str | None:
    region = smap.levels[0].region_at(x, 2.0)
    return None if region is None else region.label


def test_a_number_beside_a_name_is_never_split_off(tmp_path: Path) -> None:
    smap = _build(_open_space(tmp_path, (("101", 0.5, 3.2), ("Office", 0.5, 2.6))))
    assert "split_region" not in codes(smap)
    assert len(smap.levels[0].rooms) == 1


def test_a_niche_off_a_corridor_is_its_own_room(tmp_path: Path) -> None:
    """A kitchen niche (2.5 m × 2 m) open onto a corridor by 1.4 m, nothing drawn across it."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    w = {"layer": "A-WALL"}
    corridor = [(5, 2), (0, 2), (0, 0), (12, 0), (12, 2), (7.5, 2)]
    msp.add_lwpolyline(corridor, dxfattribs=w)  # open where the niche is
    msp.add_lwpolyline([(5, 2), (5, 4), (7.5, 4), (7.5, 2)], dxfattribs=w)  # the niche above it
    msp.add_line((5, 2), (5.5, 2), dxfattribs=w)
    msp.add_line((6.9, 2), (7.5, 2), dxfattribs=w)
    # a door marker elsewhere: the plan draws doors, so the niche's mouth is no doorway gap
    msp.add_circle((11, 1), 0.45, dxfattribs={"layer": "A-DOOR"})
    for text, x, y in (("Corridor", 1.0, 1.0), ("Kitchen", 6.0, 3.2)):
        msp.add_text(text, height=0.3, dxfattribs={"layer": "A-AREA-IDEN"}).set_placement((x, y))
    p = tmp_path / "niche.dxf"
    doc.saveas(p)
    smap = _build(p)
    assert "split_region" in codes(smap) and "two_labels" not in codes(smap)
    areas = {r.label: r.area_m2 for r in smap.levels[0].rooms}
    assert areas["Kitchen"] == pytest.approx(5.0, rel=0.1)
    assert areas["Corridor"] == pytest.approx(24.0, rel=0.05)


def test_a_door_standing_in_open_floor_is_reported(tmp_path: Path) -> None:
    def lonely_door(msp) -> None:  # type: ignore[no-untyped-def]
        msp.add_arc((1.5, 1.0), 0.8, 0, 90, dxfattribs={"layer": "A-DOOR"})

    smap = _build(_room_plan(tmp_path, extra=lonely_door))
    assert codes(smap) == ["door_without_wall"]
    assert len(smap.levels[0].doors) == 1  # only the real door between the rooms


def test_a_label_outside_the_building_is_reported(tmp_path: Path) -> None:
    def stray(msp) -> None:  # type: ignore[no-untyped-def]
        msp.add_text("Parking", height=0.3, dxfattribs={"layer": "A-AREA-IDEN"}).set_placement((12, 6))

    smap = _build(_room_plan(tmp_path, extra=stray))
    issue = next(i for i in smap.issues if i.code == "label_outside")
    assert "'Parking'" in issue.message and issue.level == 1


def test_a_damaged_file_is_read_in_recover_mode_and_says_so(tmp_path: Path) -> None:
    p = _room_plan(tmp_path)
    p.write_text(p.read_text().replace("\n  0\nEOF\n", "\n"))
    smap = _build(p)
    assert codes(smap)[0] == "recovered"
    assert [r.label for r in smap.levels[0].rooms] == ["101", "102"]


def test_the_map_records_which_rule_classified_what(tmp_path: Path) -> None:
    smap = _build(_room_plan(tmp_path))
    (source,) = smap.meta["sources"]  # type: ignore[misc]
    assert source["layers"]["A-WALL"] == "wall"
    assert any("A-WALL" in rule for rule in source["rules"]["wall"])
    assert source["units"] == "m"


def test_a_door_block_without_a_swing_still_opens_its_wall(tmp_path: Path) -> None:
    p = _room_plan(tmp_path)
    doc = ezdxf.readfile(p)
    msp = doc.modelspace()
    for e in list(msp.query("*[layer=='A-DOOR']")):
        msp.delete_entity(e)
    blk = doc.blocks.new("SLIDING DOOR 900")
    blk.add_lwpolyline([(0, -0.03), (0.9, -0.03), (0.9, 0.03), (0, 0.03)], close=True)
    msp.add_blockref("SLIDING DOOR 900", (5, 1.5), dxfattribs={"layer": "A-DOOR", "rotation": 90})
    doc.saveas(p)
    smap = _build(p)
    lvl = smap.levels[0]
    assert codes(smap) == []
    assert [len(r.door_ids) for r in lvl.rooms] == [1, 1]
    assert lvl.doors[0].width_m == pytest.approx(0.9, abs=0.02)


def test_a_door_drawn_as_a_full_ellipse_marker_joins_its_rooms(tmp_path: Path) -> None:
    p = _room_plan(tmp_path)
    doc = ezdxf.readfile(p)
    msp = doc.modelspace()
    for e in list(msp.query("*[layer=='A-DOOR']")):
        msp.delete_entity(e)
    msp.add_ellipse((5, 1.95), major_axis=(0, 0.45, 0), ratio=0.3, dxfattribs={"layer": "A-DOOR"})
    doc.saveas(p)
    lvl = _build(p).levels[0]
    assert [len(r.door_ids) for r in lvl.rooms] == [1, 1]
    assert len(lvl.doors) == 1


def test_a_stray_entity_far_away_does_not_blow_up_the_grid(tmp_path: Path) -> None:
    def stray(msp) -> None:  # type: ignore[no-untyped-def]
        for k in range(30):  # furniture so the drawing has enough shapes to tell bulk from outliers
            msp.add_circle((1 + 0.25 * k, 1), 0.1, dxfattribs={"layer": "I-FURN"})
        msp.add_line((1e7, 1e7), (1e7 + 1, 1e7), dxfattribs={"layer": "A-WALL"})

    smap = _build(_room_plan(tmp_path, extra=stray))
    assert "outlying_geometry" in codes(smap)
    lvl = smap.levels[0]
    assert lvl.shape[0] * lvl.shape[1] < 1_000_000
    assert [r.label for r in lvl.rooms] == ["101", "102"]
