"""ISO 13567 layer names (agent, element, presentation, status fields) are parsed and classified."""

from __future__ import annotations

from pathlib import Path

import pytest

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from isana.mapping.layers import Iso13567, classify_layer, iso13567_fields
from tests.mapping import plangen
from tests.mapping.plangen import PlanSpec, write_plan


@pytest.mark.parametrize(
    ("name", "fields"),
    [
        ("A-21----E-", Iso13567("A", "21", "E", "")),
        ("A-G251--E-N", Iso13567("A", "G251", "E", "N")),
        ("A--G251--E", Iso13567("A", "G251", "E", "")),
        ("S-28----E-E", Iso13567("S", "28", "E", "E")),
        ("A-32____T_", Iso13567("A", "32", "T", "")),
    ],
)
def test_the_fields_of_an_iso_13567_name(name: str, fields: Iso13567) -> None:
    assert iso13567_fields(name) == fields


@pytest.mark.parametrize(
    "name",
    ["A-WALL-FULL", "A-DOOR", "A-210 G - Existing Structure", "Walls", "E1-RI-3F$0$A-WALL", "a-21----e-"],
)
def test_names_of_other_schemes_are_not_read_as_iso_13567(name: str) -> None:
    assert iso13567_fields(name) is None


@pytest.mark.parametrize(
    ("name", "category"),
    [
        ("A-21----E-", "wall"),  # CI/SfB (21) external walls
        ("A-22----E-N", "wall"),  # (22) internal walls, new
        ("A-G251--E-", "wall"),  # Uniclass G25 walls
        ("S-28----E-", "wall"),  # (28) frame, columns
        ("A-24----E-", "stairs"),
        ("A-31----E-", "doorwindow"),  # openings in external walls: windows, doors
        ("A-32----E-", "doorwindow"),  # openings in internal walls
        ("A-66----E-", "elevator"),  # transport: lifts
        ("A-82----E-", "furniture"),  # loose furniture
        ("A-74----E-", "furniture"),  # sanitary fittings
        ("A-21----D-", "ignore"),  # the walls' dimensions
        ("A-22----H-", "ignore"),  # the walls' hatching
        ("E-63----E-", "ignore"),  # electrical power
        ("A-35----E-", "ignore"),  # suspended ceilings
    ],
)
def test_iso_13567_element_and_presentation_decide_the_category(name: str, category: str) -> None:
    cat, rule = classify_layer(name)
    assert cat == category, rule
    assert "ISO 13567" in rule


def test_an_unknown_element_code_falls_back_to_the_words() -> None:
    assert classify_layer("A-----W----") == (None, "unrecognised layer")


def test_a_plan_on_iso_13567_layers_builds_its_rooms_and_doors(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setitem(
        plangen.SCHEMES,
        "iso",
        {"wall": "A-22----E-", "door": "A-32----E-", "label": "A-22----T-", "furn": "A-82----E-"},
    )
    p = tmp_path / "iso.dxf"
    truth = write_plan(PlanSpec(rooms_per_side=4, scheme="iso", door_style="arc"), p)
    smap = build_semantic_map([read_floorplan(p)])
    lvl = smap.levels[0]
    assert sorted(r.label for r in lvl.rooms) == sorted(truth.rooms)
    assert all(len(r.door_ids) == truth.room_doors[r.label] for r in lvl.rooms if r.label)
    layers = smap.meta["sources"][0]["layers"]  # type: ignore[index]
    assert layers["A-22----E-"] == "wall" and layers["A-32----E-"] == "doorwindow"
