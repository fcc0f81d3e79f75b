"""The demo building: every room reachable from every other, sensible routes from the lobby."""

from __future__ import annotations

import pytest
from scipy import ndimage

from isana.planning import RoutePlanner
from isana.types import Waypoint


@pytest.fixture(scope="module")
def demo(repo_root):
    path = repo_root / "maps/demo/building.json"
    if not path.is_file():
        pytest.skip("the demo building map is not built yet")
    from isana.io.mapfile import load_map

    return load_map(path)


def test_every_room_and_connector_lies_in_one_walkable_part_of_its_floor(demo):
    planner = RoutePlanner(demo)
    for lvl in demo.levels:
        free = planner.traversable(lvl.level)
        labels, _ = ndimage.label(free, structure=[[1, 1, 1], [1, 1, 1], [1, 1, 1]])
        parts = set()
        for room in lvl.rooms:
            r, c = planner.snap(lvl.level, *room.anchor, f"room {room.label}")
            parts.add(labels[r, c])
        for conn in demo.connectors:
            if lvl.level in conn.levels:
                r, c = planner.snap(lvl.level, conn.x_m, conn.y_m, conn.name)
                parts.add(labels[r, c])
        assert len(parts) == 1, f"level {lvl.level}: rooms split into {len(parts)} parts"


def test_routes_from_the_lobby_to_every_room_have_few_turns(demo):
    from isana.mapping.places import resolve_place

    planner = RoutePlanner(demo)
    lobby = resolve_place(demo, "Lobby")
    start = Waypoint(lobby.x_m, lobby.y_m, lobby.level)
    turns = []
    for lvl in demo.levels:
        for room in lvl.rooms:
            if room.label == "Lobby":
                continue
            x, y = room.anchor
            route = planner.plan(start, Waypoint(x, y, lvl.level), destination=room.label)
            assert route.levels[0] == 1 and route.levels[-1] == lvl.level
            turns.append(route.turns)
    assert max(turns) <= 6
    assert sum(turns) / len(turns) <= 4
