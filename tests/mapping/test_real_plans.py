"""Real DXF plans of real buildings (../shared/data/dxf): every one builds; named rooms come out."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from isana.mapping.model import SemanticMap

PLANS = [
    "barcelona_pavilion_plan.dxf",
    "fortcollins_creatorhub_floorplan.dxf",
    "hal9k_hackerspace_aarhus_floorplan.dxf",
    "mit_medialab_E15_floor3_ML_3.dxf",
    "roomsize_office_ground_floor_lhs.dxf",
    "shanghaitech_SIST_F3_filtered.dxf",
]
_built: dict[str, SemanticMap] = {}


def build(shared_data: Path, name: str) -> SemanticMap:
    if name not in _built:
        _built[name] = build_semantic_map([read_floorplan(shared_data / "dxf" / name)])
    return _built[name]


@pytest.mark.parametrize("name", PLANS)
def test_every_real_plan_builds_a_usable_map(shared_data: Path, name: str) -> None:
    smap = build(shared_data, name)
    (lvl,) = smap.levels
    assert lvl.walls.any()
    assert len(lvl.regions) >= 1
    assert all(r.area_m2 >= 0.5 or r.kind == "room" for r in lvl.regions)


def _own_rooms(smap: SemanticMap) -> Counter[str]:
    """Labels that are rooms of their own (no second label merged into their region)."""
    merged = {i.message.split("'")[1] for i in smap.issues if i.code == "two_labels"}
    return Counter(r.label for r in smap.levels[0].rooms if r.label not in merged)


def test_fort_collins_named_rooms_are_their_own_regions(shared_data: Path) -> None:
    rooms = _own_rooms(build(shared_data, "fortcollins_creatorhub_floorplan.dxf"))
    for name in (
        "Wood Shop",
        "Metal Shop",
        "Sewing",
        "Crafting Room",
        "Electronics",
        "Laser Area",
        "3D Printers",
    ):
        assert rooms[name] == 1, name
    assert rooms["Classroom"] == 2


def test_hal9k_named_rooms_are_their_own_regions(shared_data: Path) -> None:
    smap = build(shared_data, "hal9k_hackerspace_aarhus_floorplan.dxf")
    rooms = _own_rooms(smap)
    for name in ("Fællesrum", "Lager", "E-lab", "Værksted", "Serverrum", "Kemilab", "Metalværksted"):
        assert rooms[name] == 1, name
    assert rooms["WC"] == 2
    labels = [
        t
        for t in (
            "Fællesrum",
            "WC",
            "Lager",
            "E-lab",
            "Værksted",
            "Serverrum",
            "Gang",
            "Kemilab",
            "Køkken",
            "Limbo",
            "Metalværksted",
        )
    ]
    found = sum(1 for t in labels if rooms[t])
    assert found >= 0.75 * len(labels)
    # the area notes ("60 m2" ...) are never room names
    assert not any("m2" in (r.label or "") for r in smap.levels[0].regions)


def test_mit_rooms_drawn_on_layers_named_for_their_numbers_become_labelled_rooms(shared_data: Path) -> None:
    smap = build(shared_data, "mit_medialab_E15_floor3_ML_3.dxf")
    rooms = _own_rooms(smap)
    numbered = [name for name in rooms if name.startswith(("E14-", "E15-"))]
    assert len(numbered) >= 40
    assert rooms["E15-368"] == 1


def test_the_area_outlines_of_a_plan_bound_its_rooms_without_blocking_walking(shared_data: Path) -> None:
    from scipy import ndimage

    lvl = build(shared_data, "fortcollins_creatorhub_floorplan.dxf").levels[0]
    laser = next(r for r in lvl.rooms if r.label == "Laser Area")
    metal = next(r for r in lvl.rooms if r.label == "Metal Shop")
    assert laser.region_id != metal.region_id and laser.door_ids == () and metal.door_ids == ()
    walkable, _ = ndimage.label(~lvl.blocked, structure=np.ones((3, 3), dtype=bool))
    # only an area outline lies between them: one can walk from one to the other
    assert walkable[lvl.cell_of(*laser.anchor)] == walkable[lvl.cell_of(*metal.anchor)] != 0
