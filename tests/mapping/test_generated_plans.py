"""Generated double-loaded-corridor plans: every room found once, areas, doors, the corridor, closets."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from tests.mapping.plangen import DOOR_STYLES, UNIT_CODES, PlanSpec, PlanTruth, write_plan

CUSTOM_RULES = "wall=LYR_17,door=LYR_22,label=LYR_30,furniture=LYR_40"


def check_plan(spec: PlanSpec, path: Path) -> None:
    truth: PlanTruth = write_plan(spec, path)
    plan = read_floorplan(path, layers=CUSTOM_RULES if spec.scheme == "custom" else None)
    lvl = build_semantic_map([plan]).levels[0]
    found = [r.label for r in lvl.rooms]
    assert sorted(found) == sorted(truth.rooms), "every labelled room is found exactly once"
    for room in lvl.rooms:
        expected = truth.rooms[room.label]
        assert abs(room.area_m2 - expected) <= 0.10 * expected, (room.label, room.area_m2, expected)
        assert len(room.door_ids) == truth.room_doors[room.label], room.label
    assert len(lvl.hallways) == 1
    hallway = lvl.hallways[0]
    assert len(hallway.door_ids) == truth.hallway_doors
    assert len(lvl.doors) == truth.hallway_doors
    assert abs(hallway.area_m2 - truth.corridor_area_m2) <= 0.10 * truth.corridor_area_m2
    assert len(lvl.unknown_areas) == truth.closets


@pytest.mark.parametrize(
    "spec",
    [
        PlanSpec(),
        PlanSpec(units="mm", door_style="block", label_entity="MTEXT"),
        PlanSpec(units="cm", door_style="mirrored", double_walls=True, label_entity="ATTRIB", scheme="plain"),
        PlanSpec(units="in", door_style="ocs", scheme="german"),
        PlanSpec(units="ft", door_style="ellipse", scheme="zero", label_entity="mixed"),
        PlanSpec(door_style="bulge", scheme="zero", double_walls=True),
        PlanSpec(door_style="spline", units="mm"),
        PlanSpec(door_style="mixed", label_entity="mixed", scheme="custom"),
        PlanSpec(rooms_per_side=8, room_width_m=3.0, room_depth_m=4.0, door_style="mixed", furniture=False),
    ],
    ids=lambda s: (
        f"{s.units}-{s.door_style}-{s.label_entity}-{s.scheme}-{'double' if s.double_walls else 'single'}"
    ),
)
def test_generated_corridor_plan_gives_rooms_doors_one_hallway_and_closets(
    spec: PlanSpec, tmp_path: Path
) -> None:
    check_plan(spec, tmp_path / "plan.dxf")


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    rooms=st.integers(5, 9),
    width=st.floats(3.0, 6.0),
    depth=st.floats(3.5, 7.0),
    corridor=st.floats(1.6, 3.0),
    units=st.sampled_from(sorted(UNIT_CODES)),
    door=st.sampled_from([*DOOR_STYLES, "mixed"]),
    label=st.sampled_from(["TEXT", "MTEXT", "ATTRIB", "mixed"]),
    scheme=st.sampled_from(["aia", "plain", "german", "zero", "custom"]),
    double=st.booleans(),
    furniture=st.booleans(),
)
# issue 16: 5 rooms a side, a 1.625 m corridor between double-line walls, in cm: the door
# recesses (the opening through the wall's thickness) were counted as corridor floor, 13 % off
@example(
    rooms=5,
    width=3.0,
    depth=3.5,
    corridor=1.625,
    units="cm",
    door="arc",
    label="TEXT",
    scheme="aia",
    double=True,
    furniture=False,
)
@example(
    rooms=5,
    width=3.0,
    depth=5.0,
    corridor=1.65,
    units="ft",
    door="block",
    label="MTEXT",
    scheme="zero",
    double=True,
    furniture=True,
)
def test_any_generated_corridor_plan_is_mapped_correctly(  # noqa: PLR0917 - hypothesis arguments
    tmp_path: Path,
    rooms: int,
    width: float,
    depth: float,
    corridor: float,
    units: str,
    door: str,
    label: str,
    scheme: str,
    double: bool,
    furniture: bool,
) -> None:
    spec = PlanSpec(
        rooms_per_side=rooms,
        room_width_m=round(width, 2),
        room_depth_m=round(depth, 2),
        corridor_width_m=round(corridor, 2),
        units=units,
        door_style=door,
        label_entity=label,
        scheme=scheme,
        double_walls=double,
        furniture=furniture,
    )
    check_plan(spec, tmp_path / "plan.dxf")


def test_furniture_blocks_walking_but_never_splits_a_room(tmp_path: Path) -> None:
    truth = write_plan(PlanSpec(furniture=True), tmp_path / "plan.dxf")
    lvl = build_semantic_map([read_floorplan(tmp_path / "plan.dxf")]).levels[0]
    assert lvl.furniture.any()
    room = next(r for r in lvl.rooms if r.label == "R101")
    assert room.area_m2 == pytest.approx(truth.rooms["R101"], rel=0.05)
    # the desk's cells belong to the room (it is floor) but cannot be walked on
    r, c = lvl.cell_of(1.6, 2.5 - 1.25)
    assert lvl.furniture[r, c]
    assert lvl.region_ids[r, c] == room.region_id
    assert lvl.blocked[r, c]


def test_door_min_decides_what_is_a_hallway(tmp_path: Path) -> None:
    write_plan(PlanSpec(rooms_per_side=5), tmp_path / "plan.dxf")
    plan = read_floorplan(tmp_path / "plan.dxf")
    assert len(build_semantic_map([plan], door_min=10).levels[0].hallways) == 1
    lvl = build_semantic_map([plan], door_min=11).levels[0]
    assert lvl.hallways == ()
    assert len(lvl.unknown_areas) == 3  # the unlabelled corridor and the two closets
