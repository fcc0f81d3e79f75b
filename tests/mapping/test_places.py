"""Resolving place names against a small hand-built map."""

from __future__ import annotations

import numpy as np
import pytest

from isana.errors import PlanningError
from isana.mapping.model import Connector, LevelMap, Poi, Region, SemanticMap
from isana.mapping.places import destinations, normalize_place_name, resolve_place


def tiny_map() -> SemanticMap:
    grid = np.zeros((10, 10), dtype=bool)
    ids = np.full((10, 10), -1, dtype=np.int32)
    rooms = (
        Region(0, "room", "601", 4.0, 1.0, 1.0, label_x_m=1.2, label_y_m=0.8),
        Region(1, "hallway", "Main Hall", 20.0, 5.0, 5.0),
        Region(2, "room", "Lobby", 9.0, 8.0, 8.0),
        Region(3, "unknown", None, 1.0, 9.0, 1.0),
    )
    lvl = LevelMap(level=6, resolution_m=1.0, origin_x_m=0.0, origin_y_m=0.0, walls=grid,
                   furniture=grid, doors_mask=grid, region_ids=ids, regions=rooms)
    lvl1 = LevelMap(level=1, resolution_m=1.0, origin_x_m=0.0, origin_y_m=0.0, walls=grid,
                    furniture=grid, doors_mask=grid, region_ids=ids, regions=())
    return SemanticMap(levels=(lvl1, lvl),
                       connectors=(Connector("Elevator", "elevator", 3.0, 3.0, (1, 6)),),
                       pois=(Poi("Water fountain", 4.0, 2.0, 6),))


def test_a_room_stands_for_its_label_point():
    place = resolve_place(tiny_map(), "601")
    assert (place.x_m, place.y_m, place.level, place.kind) == (1.2, 0.8, 6, "room")


def test_a_room_without_a_label_point_stands_for_its_centroid():
    place = resolve_place(tiny_map(), "lobby")
    assert (place.x_m, place.y_m) == (8.0, 8.0)


def test_names_match_without_case_articles_or_the_word_room():
    smap = tiny_map()
    assert resolve_place(smap, "Room 601").name == "601"
    assert resolve_place(smap, "the elevator").name == "Elevator"
    assert normalize_place_name("  The  Room 601 ") == "601"


def test_a_connector_resolves_on_the_requested_level():
    assert resolve_place(tiny_map(), "Elevator", level=6).level == 6
    assert resolve_place(tiny_map(), "Elevator").level == 1


def test_coordinates_resolve_to_a_point_on_the_given_or_first_level():
    smap = tiny_map()
    assert resolve_place(smap, "2.5,3").level == 1
    p = resolve_place(smap, "2.5, 3, 6")
    assert (p.x_m, p.y_m, p.level, p.kind) == (2.5, 3.0, 6, "point")


def test_unknown_names_suggest_the_closest_ones():
    with pytest.raises(PlanningError, match="did you mean '601'"):
        resolve_place(tiny_map(), "room 610")


def test_an_unknown_level_in_coordinates_is_refused():
    with pytest.raises(PlanningError, match="level 3 is not in the map"):
        resolve_place(tiny_map(), "1,1,3")


def test_destinations_list_rooms_hallways_pois_and_connectors_once():
    names = [p.name for p in destinations(tiny_map())]
    assert names == ["601", "Main Hall", "Lobby", "Water fountain", "Elevator"]
