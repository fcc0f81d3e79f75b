"""Map editor: POIs and connectors, every edit validated."""

from __future__ import annotations

from pathlib import Path

import pytest

from isana.errors import MapError
from isana.io.mapfile import load_map
from isana.mapping.editor import add_connector, add_poi, remove_connector, remove_poi
from isana.mapping.model import SemanticMap


@pytest.fixture(scope="module")
def demo(repo_root: Path) -> SemanticMap:
    return load_map(repo_root / "maps" / "demo" / "building.json")


def test_add_poi_returns_a_new_map_with_the_point(demo: SemanticMap) -> None:
    new = add_poi(demo, "Vending machine", 20.0, 7.0, 6)
    assert new.pois[-1].name == "Vending machine"
    assert new.pois[-1].level == 6
    assert len(demo.pois) == len(new.pois) - 1  # the original is untouched


def test_a_poi_inside_a_wall_is_refused(demo: SemanticMap) -> None:
    with pytest.raises(MapError, match=r"inside a wall on level 6"):
        add_poi(demo, "Bad spot", 15.0, 6.0, 6)


def test_a_poi_on_furniture_or_off_the_map_or_outside_is_refused(demo: SemanticMap) -> None:
    desk = next(r for r in demo.level(6).rooms if r.label == "601")
    with pytest.raises(MapError, match="on furniture"):
        add_poi(demo, "Desk spot", desk.anchor[0], desk.anchor[1] - 1.2, 6)
    with pytest.raises(MapError, match="off the map"):
        add_poi(demo, "Far away", 500.0, 500.0, 6)
    with pytest.raises(MapError, match="outside every room"):
        add_poi(demo, "Car park", 35.6, 16.0, 6)


def test_poi_names_must_be_new_and_not_empty_and_levels_must_exist(demo: SemanticMap) -> None:
    with pytest.raises(MapError, match="already used by point of interest 'Water fountain'"):
        add_poi(demo, "water  FOUNTAIN", 20.0, 7.0, 6)
    with pytest.raises(MapError, match="already used by room '601'"):
        add_poi(demo, "601", 20.0, 7.0, 6)
    with pytest.raises(MapError, match="name is empty"):
        add_poi(demo, "  ", 20.0, 7.0, 6)
    with pytest.raises(MapError, match=r"level 3 is not in this map \(levels: 1, 6\)"):
        add_poi(demo, "Somewhere", 20.0, 7.0, 3)
    with pytest.raises(MapError, match="several levels"):
        add_poi(demo, "Somewhere", 20.0, 7.0)


def test_remove_poi_matches_without_case_and_names_the_choices_when_absent(demo: SemanticMap) -> None:
    new = remove_poi(demo, "water fountain")
    assert "Water fountain" not in [p.name for p in new.pois]
    with pytest.raises(MapError, match=r"no point of interest named 'Nope' \(points of interest: "):
        remove_poi(demo, "Nope")


def test_connectors_join_existing_levels_at_walkable_points(demo: SemanticMap) -> None:
    new = add_connector(demo, "elevator", "Freight elevator", 20.0, 7.0, [6, 1])
    c = new.connectors[-1]
    assert (c.kind, c.levels) == ("elevator", (1, 6))
    with pytest.raises(MapError, match="at least two different levels"):
        add_connector(demo, "stairs", "Fire stairs", 20.0, 7.0, [6, 6])
    with pytest.raises(MapError, match="kind 'escalator'"):
        add_connector(demo, "escalator", "E", 20.0, 7.0, [1, 6])
    with pytest.raises(MapError, match="inside a wall on level 1"):
        add_connector(demo, "stairs", "Fire stairs", 15.0, 6.0, [1, 6])
    with pytest.raises(MapError, match="already used by elevator 'Elevator'"):
        add_connector(demo, "elevator", "elevator", 20.0, 7.0, [1, 6])
    assert remove_connector(new, "Freight elevator").connectors == demo.connectors
    with pytest.raises(MapError, match="no connector named"):
        remove_connector(demo, "Escalator")
