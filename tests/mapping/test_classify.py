"""Layer names, block names, geometry and text content decide what a shape or text is."""

from __future__ import annotations

import numpy as np
import pytest

from isana.mapping.classify import classify_layer, classify_plan, is_label_text
from isana.mapping.plan import FloorPlan, PlanArc, PlanShape, PlanText


@pytest.mark.parametrize(
    ("layer", "category"),
    [
        ("A-WALL", "wall"),
        ("A-WALL-FULL", "wall"),
        ("Walls", "wall"),
        ("Wände", "wall"),
        ("A—墙体", "wall"),
        ("A-210 G - Existing Structure 4", "wall"),
        ("A-320G - Permanent Solid Partitions 12", "wall"),
        ("A-DOOR", "door"),
        ("Doors", "door"),
        ("A-325G - Internal Doors 6", "door"),
        ("Türen", "door"),
        ("A—门窗", "doorwindow"),
        ("A-GLAZ", "wall"),
        ("Crystal", "wall"),
        ("A-AREA-IDEN", "label"),
        ("Room names", "label"),
        ("I-FURN", "furniture"),
        ("Furniture 3", "furniture"),
        ("Möbel", "furniture"),
        ("A-FLOR-STRS", "stairs"),
        ("Stairs", "stairs"),
        ("A-FLOR-EVTR", "elevator"),
        ("Elevators_Primary", "elevator"),
        ("A-ANNO-DIMS", "ignore"),
        ("Flooring", "ignore"),
        ("A-FLOR-PATT", "ignore"),
        ("Projection", "ignore"),
        ("I-321G - Virtual Partition 18", "ignore"),
        ("areas", "boundary"),
        ("0", None),
        ("Layer 1 11", None),
    ],
)
def test_layer_names_map_to_categories(layer: str, category: str | None) -> None:
    assert classify_layer(layer)[0] == category


def test_layer_overrides_win_over_the_built_in_rules() -> None:
    cat, rule = classify_layer("A-WALL", (("ignore", "a-wall*"),))
    assert cat == "ignore"
    assert "--layers" in rule


@pytest.mark.parametrize("text", ["601", "Lobby", "Fællesrum", "E-lab", "Room 12B", "WC", "Køkken"])
def test_room_names_are_labels(text: str) -> None:
    assert is_label_text(text)[0]


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("60 m2", "area"),
        ("4.5 m2", "area"),
        ("120 sq ft", "area"),
        ("North", "note"),
        ("UP", "note"),
        ("3.50", "dimension"),
        ("LEVEL 6", "title"),
        ("ELECT. KEEPOUT", "note"),
        ("", "empty"),
    ],
)
def test_notes_areas_and_dimensions_are_not_room_names(text: str, why: str) -> None:
    ok, reason = is_label_text(text)
    assert not ok
    assert why in reason


def _line(a, b, layer="0", block=""):  # type: ignore[no-untyped-def]
    return PlanShape(np.array([a, b], dtype=float), False, layer, "LINE", block=block)


def _swing(centre, r, a0, a1, layer="0"):  # type: ignore[no-untyped-def]
    import math

    pts = np.array(
        [
            (centre[0] + r * math.cos(math.radians(a)), centre[1] + r * math.sin(math.radians(a)))
            for a in np.linspace(a0, a1, 10)
        ]
    )
    arc = PlanArc(centre[0], centre[1], r, *pts[0], *pts[-1], sweep_deg=a1 - a0)
    return PlanShape(pts, False, layer, "ARC", arc=arc)


def test_on_layer_zero_door_arcs_leaves_and_walls_are_told_apart_by_geometry() -> None:
    shapes = (
        _line((0, 0), (5, 0)),
        _swing((5, 0), 0.9, 0, 90),
        _line((5, 0), (5, 0.9)),  # the leaf
        _swing((2, 2), 3.0, 0, 90),  # a curved wall, too big for a door
        _line((0, 0), (1, 1), block="DESK"),
    )
    plan = FloorPlan("x.dxf", shapes, (PlanText("101", 1, 1, 0.3, "0", "TEXT"),))
    c = classify_plan(plan)
    assert len(c.doors) == 1
    assert c.doors[0].radius_m == pytest.approx(0.9)
    assert [s.dxftype for s in c.walls] == ["LINE", "ARC"]
    assert len(c.furniture) == 1
    assert [t.text for t in c.labels] == ["101"]
    assert "geometry" in next(iter(c.rules["door"]))


def test_named_wall_layers_switch_geometry_off_for_unknown_layers() -> None:
    shapes = (_line((0, 0), (5, 0), "A-WALL"), _line((0, 1), (5, 1), "misc"))
    c = classify_plan(FloorPlan("x.dxf", shapes, ()))
    assert len(c.walls) == 1
    assert len(c.ignored) == 1


def test_label_layers_given_with_layers_are_the_only_source_of_room_names() -> None:
    texts = (PlanText("101", 1, 1, 0.3, "ROOMNO", "TEXT"), PlanText("Desk", 2, 2, 0.3, "NOTES", "TEXT"))
    plan = FloorPlan("x.dxf", (_line((0, 0), (5, 0), "A-WALL"),), texts, layer_rules=(("label", "ROOMNO"),))
    c = classify_plan(plan)
    assert [t.text for t in c.labels] == ["101"]
    assert c.rejected_texts[0][1] == "not on a --layers label layer"
