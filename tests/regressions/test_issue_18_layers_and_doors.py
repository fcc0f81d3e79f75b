"""Issue 18: layers classified by whole words in many standards and languages (never by
substrings), and doors found when drawn as leaf lines only or as other curve types."""

from __future__ import annotations

from pathlib import Path

import ezdxf
import pytest

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from isana.mapping.layers import classify_layer
from tests.mapping.plangen import PlanSpec, write_plan


@pytest.mark.parametrize(
    ("name", "category"),
    [
        ("A-WALL", "wall"),
        ("A-WALL-FULL", "wall"),
        ("A-DOOR", "door"),
        ("A-GLAZ", "wall"),
        ("A-FLOR-STRS", "stairs"),
        ("A-FLOR-EVTR", "elevator"),
        ("A-AREA-IDEN", "label"),
        ("I-FURN", "furniture"),
        ("A-325G - Internal Doors 6", "door"),  # Uniclass / BS 1192 descriptions
        ("A-320G - Permanent Solid Partitions 12", "wall"),
        ("I-321G - Virtual Partition 18", "ignore"),
        ("E1-RI-3F$0$A-WALL", "wall"),
        ("Walls", "wall"),
        ("Room names", "label"),
        ("Wände", "wall"),
        ("Innenwände", "wall"),
        ("Türen", "door"),
        ("Außentüren", "door"),
        ("Treppen", "stairs"),
        ("Porte", "door"),  # French / Italian
        ("Muri", "wall"),
        ("Finestre", "wall"),
        ("Scala", "stairs"),
        ("Døre", "door"),  # Danish
        ("Vægge", "wall"),
        ("墙体", "wall"),  # Chinese
        ("门窗", "doorwindow"),
        ("楼梯", "stairs"),
        ("电梯", "elevator"),
        ("标注", "ignore"),
        ("Doors and windows", "doorwindow"),
    ],
)
def test_layer_names_by_whole_words(name: str, category: str) -> None:
    assert classify_layer(name)[0] == category


@pytest.mark.parametrize(
    ("name", "not_category"),
    [
        ("Outdoor lighting", "door"),
        ("Doorman office", "door"),
        ("Backdoor-notes", "door"),
        ("Room - Kitchen", "furniture"),
        ("Wallpaper samples", "wall"),
        ("部门", "door"),  # 门 inside "department"
    ],
)
def test_a_word_inside_another_word_does_not_decide(name: str, not_category: str) -> None:
    assert classify_layer(name)[0] != not_category


def _misleading_plan(tmp_path: Path) -> Path:
    """The AIA plan plus layers whose names contain door/furniture words inside other words."""
    p = tmp_path / "misleading.dxf"
    write_plan(PlanSpec(rooms_per_side=4, furniture=False), p)
    doc = ezdxf.readfile(p)
    msp = doc.modelspace()
    for name in ("Outdoor lighting", "Room - Kitchen"):
        doc.layers.add(name)
    # a light fitting's swing-like arc and lines inside room R101 on "Outdoor lighting"
    msp.add_arc((1.0, 1.0), 0.8, 0, 90, dxfattribs={"layer": "Outdoor lighting"})
    msp.add_line((1.0, 1.0), (1.8, 1.0), dxfattribs={"layer": "Outdoor lighting"})
    # R102's outline on a layer named after the room
    msp.add_lwpolyline(
        [(4.1, 0.1), (7.9, 0.1), (7.9, 4.9), (4.1, 4.9)], close=True, dxfattribs={"layer": "Room - Kitchen"}
    )
    doc.saveas(p)
    return p


def test_misleading_layer_names_neither_add_doors_nor_block_a_room(tmp_path: Path) -> None:
    lvl = build_semantic_map([read_floorplan(_misleading_plan(tmp_path))]).levels[0]
    assert len(lvl.doors) == 8  # the eight room doors, not the light fitting
    r102 = next(r for r in lvl.rooms if r.label == "R102")
    assert 17 < r102.area_m2 < 21
    row, col = lvl.cell_of(6.0, 2.5)
    assert not lvl.blocked[row, col]  # the room's outline is not furniture


def _leaf_only_plan(tmp_path: Path) -> Path:
    """Doors drawn as their open leaf only: every swing arc removed."""
    p = tmp_path / "leaves.dxf"
    write_plan(PlanSpec(rooms_per_side=4, door_style="arc", furniture=False), p)
    doc = ezdxf.readfile(p)
    msp = doc.modelspace()
    for arc in list(msp.query("ARC")):
        msp.delete_entity(arc)
    doc.saveas(p)
    return p


def test_doors_drawn_as_leaf_lines_only_are_found(tmp_path: Path) -> None:
    lvl = build_semantic_map([read_floorplan(_leaf_only_plan(tmp_path))]).levels[0]
    assert len(lvl.doors) == 8
    assert len(lvl.rooms) == 8 and all(len(r.door_ids) == 1 for r in lvl.rooms)
    assert len(lvl.hallways) == 0 or all(len(h.door_ids) >= 8 for h in lvl.hallways)


@pytest.mark.parametrize("style", ["ellipse", "bulge", "spline", "ocs", "mirrored"])
def test_doors_as_other_curve_types_are_found(tmp_path: Path, style: str) -> None:
    p = tmp_path / f"{style}.dxf"
    write_plan(PlanSpec(rooms_per_side=4, door_style=style, furniture=False), p)
    lvl = build_semantic_map([read_floorplan(p)]).levels[0]
    assert len(lvl.doors) == 8
    assert sorted(len(r.door_ids) for r in lvl.rooms) == [1] * 8


def test_door_swings_drawn_on_the_wall_layer_are_doors(tmp_path: Path) -> None:
    """Swings and leaves on "A-WALL" (an unexpected layer): the swing hinged at a wall's end is a door."""
    p = tmp_path / "swings_on_walls.dxf"
    write_plan(PlanSpec(rooms_per_side=4, door_style="arc", furniture=False), p)
    doc = ezdxf.readfile(p)
    for e in doc.modelspace():
        if e.dxf.layer == "A-DOOR":
            e.dxf.layer = "A-WALL"
    doc.saveas(p)
    lvl = build_semantic_map([read_floorplan(p)]).levels[0]
    assert len(lvl.doors) == 8
    assert sorted(len(r.door_ids) for r in lvl.rooms) == [1] * 8
    r101 = next(r for r in lvl.rooms if r.label == "R101")
    assert 17 < r101.area_m2 < 21  # the leaf line did not become a wall splitting the room
