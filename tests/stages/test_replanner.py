"""Replanner: routes on the demo building, 'route blocked' once per blockage."""

from __future__ import annotations

import pytest

from isana.errors import PlanningError
from isana.mapping.places import resolve_place
from isana.planning.replanner import Replanner
from isana.types import Pose, Track

LOBBY = Pose(17.5, 3.0, 0.0, 1)


def test_a_route_from_the_lobby_and_no_route_without_a_map(demo_map):
    replanner = Replanner(demo_map)
    route = replanner.plan(LOBBY, resolve_place(demo_map, "101"), reason="start")
    assert route.reason == "start" and route.length_m > 1 and route.waypoints[-1].level == 1
    with pytest.raises(PlanningError):
        Replanner(None).plan(LOBBY, resolve_place(demo_map, "101"), reason="start")


def test_a_track_on_the_way_is_reported_blocked_once(demo_map):
    replanner = Replanner(demo_map)
    route = replanner.plan(LOBBY, resolve_place(demo_map, "101"), reason="start")
    a, b = route.waypoints[0], route.waypoints[1]
    mid = Track(1, True, (a.x_m + b.x_m) / 2, (a.y_m + b.y_m) / 2, 0.0, 0.0, 0.6, 0.6)
    first = replanner.assess(route, LOBBY, [mid], 10**9, next_index=1)
    assert first.decision in ("replan", "alert") and first.newly_blocked and first.blocking
    again = replanner.assess(route, LOBBY, [mid], 2 * 10**9, next_index=1)
    assert not again.newly_blocked
    clear = replanner.assess(route, LOBBY, [], 3 * 10**9, next_index=1)
    assert clear.decision == "none" and not clear.newly_blocked
