"""RoutePlanner: single-floor and multi-floor routes, snapping, obstacles, clear refusals."""

from __future__ import annotations

import itertools
import math
import time

import numpy as np
import pytest

from isana.errors import PlanningError
from isana.mapping.model import SemanticMap
from isana.planning import PlannerSettings, RoutePlanner
from isana.planning.prune import line_of_sight
from isana.types import Waypoint
from tests.planning.maps import level_from_blocked, two_floors, two_rooms


def one_floor(door: int = 5) -> SemanticMap:
    return SemanticMap(levels=(two_rooms(door),))


def test_a_door_narrower_than_the_body_is_never_routed_through():
    """The trainer's body (0.4 m wide) does not fit a 0.4 m opening: no route into the jambs."""
    from isana.errors import PlanningError

    with pytest.raises(PlanningError):
        RoutePlanner(one_floor(4)).plan(Waypoint(1.0, 1.0, 1), Waypoint(5.0, 3.0, 1))


def test_the_planner_keeps_the_body_of_the_simulated_walker_clear():
    from isana.planning.planner import PlannerSettings
    from isana.sim.settings import SimSettings

    planner = PlannerSettings()
    assert SimSettings().walker_radius_m <= planner.body_radius_m <= planner.safety_radius_m


def test_a_route_through_a_narrow_door_starts_and_ends_at_the_requested_points():
    route = RoutePlanner(one_floor(5)).plan(Waypoint(1.0, 1.0, 1), Waypoint(5.0, 3.0, 1), destination="lobby")
    assert route.waypoints[0] == Waypoint(1.0, 1.0, 1)
    assert route.waypoints[-1] == Waypoint(5.0, 3.0, 1)
    assert route.levels == (1,)
    assert route.destination == "lobby"
    assert route.length_m >= math.hypot(4.0, 2.0) - 1e-9
    # every leg crosses the wall at the door (y between 1.8 and 2.2 m) or not at all
    for a, b in zip(route.waypoints[:-1], route.waypoints[1:]):
        if (a.x_m - 3.0) * (b.x_m - 3.0) < 0:
            t = (3.0 - a.x_m) / (b.x_m - a.x_m)
            assert 1.75 <= a.y_m + t * (b.y_m - a.y_m) <= 2.25


def test_every_leg_is_a_straight_walk_that_crosses_no_wall():
    planner = RoutePlanner(one_floor(8))
    route = planner.plan(Waypoint(0.5, 0.5, 1), Waypoint(5.5, 0.5, 1))
    lvl = planner.grids(1).level
    bare = planner.clearance_grid(1, 0.0)
    assert len(route.waypoints) >= 3  # it has to pass the door
    for a, b in itertools.pairwise(route.waypoints):
        assert line_of_sight(bare, lvl.cell_of(a.x_m, a.y_m), lvl.cell_of(b.x_m, b.y_m))


def test_a_start_inside_a_wall_snaps_to_the_nearest_free_floor():
    route = RoutePlanner(one_floor()).plan(Waypoint(3.0, 0.5, 1), Waypoint(5.0, 3.0, 1))
    first = route.waypoints[0]
    assert abs(first.x_m - 3.0) <= 0.6 and first.level == 1


def test_a_goal_far_inside_a_wall_is_refused_with_the_reason():
    b = np.zeros((40, 60), dtype=bool)
    b[:, 20:45] = True
    smap = SemanticMap(levels=(level_from_blocked(b),))
    with pytest.raises(PlanningError, match=r"goal \(3.20, 2.00\) on level 1 is inside a wall or furniture"):
        RoutePlanner(smap).plan(Waypoint(0.5, 0.5, 1), Waypoint(3.2, 2.0, 1))


def test_a_goal_off_the_map_is_refused():
    with pytest.raises(PlanningError, match="outside the map"):
        RoutePlanner(one_floor()).plan(Waypoint(1.0, 1.0, 1), Waypoint(50.0, 3.0, 1))


def test_no_route_between_sealed_rooms_says_why():
    b = np.zeros((40, 60), dtype=bool)
    b[:, 29:31] = True
    smap = SemanticMap(levels=(level_from_blocked(b),))
    with pytest.raises(PlanningError, match=r"no route on level 1 .* walls, closed doors or obstacles"):
        RoutePlanner(smap).plan(Waypoint(1.0, 1.0, 1), Waypoint(5.0, 3.0, 1))


def test_an_unknown_level_is_refused_with_the_known_levels():
    with pytest.raises(PlanningError, match=r"level 3 is not in the map \(levels: 1\)"):
        RoutePlanner(one_floor()).plan(Waypoint(1.0, 1.0, 1), Waypoint(5.0, 3.0, 3))


def test_an_obstacle_on_the_route_gives_a_detour_that_keeps_clear_of_it():
    planner = RoutePlanner(SemanticMap(levels=(level_from_blocked(np.zeros((40, 80), dtype=bool)),)))
    start, goal = Waypoint(0.5, 2.0, 1), Waypoint(7.5, 2.0, 1)
    direct = planner.plan(start, goal)
    assert direct.turns == 0 and len(direct.waypoints) == 2
    obstacle = (4.0, 2.0, 0.4)
    detour = planner.plan(start, goal, reason="replan", extra_blocked=[obstacle])
    assert detour.reason == "replan"
    assert detour.length_m > direct.length_m
    for a, b in zip(detour.waypoints[:-1], detour.waypoints[1:]):
        from isana.planning.replan import segment_distance_m

        assert segment_distance_m((4.0, 2.0), (a.x_m, a.y_m), (b.x_m, b.y_m)) >= 0.4 + 0.3 - 0.1


def test_an_obstacle_covering_the_user_does_not_make_the_route_impossible():
    planner = RoutePlanner(SemanticMap(levels=(level_from_blocked(np.zeros((40, 80), dtype=bool)),)))
    route = planner.plan(Waypoint(0.5, 2.0, 1), Waypoint(7.5, 2.0, 1), extra_blocked=[(0.9, 2.0, 0.3)])
    assert route.waypoints[-1] == Waypoint(7.5, 2.0, 1)


def test_a_multi_floor_route_rides_a_connector_and_lists_its_levels():
    planner = RoutePlanner(two_floors())
    route = planner.plan(Waypoint(1.0, 1.0, 1), Waypoint(1.0, 3.0, 6))
    assert route.levels == (1, 6)
    assert [leg.level for leg in planner.legs] == [1, 6]
    via = planner.legs[0].via
    assert via is not None and via.name == "north stairs"  # cheaper than the elevator here
    switch = [i for i in range(1, len(route.waypoints))
              if route.waypoints[i].level != route.waypoints[i - 1].level]
    assert len(switch) == 1
    a, b = route.waypoints[switch[0] - 1], route.waypoints[switch[0]]
    assert (a.x_m, a.y_m) == pytest.approx((b.x_m, b.y_m))


def test_avoiding_stairs_takes_the_elevator():
    planner = RoutePlanner(two_floors(), PlannerSettings(avoid_stairs=True))
    planner.plan(Waypoint(1.0, 1.0, 1), Waypoint(1.0, 3.0, 6))
    assert planner.legs[0].via is not None and planner.legs[0].via.kind == "elevator"


def test_avoiding_stairs_when_only_stairs_join_the_floors_says_so():
    planner = RoutePlanner(two_floors(elevator=False), PlannerSettings(avoid_stairs=True))
    with pytest.raises(PlanningError, match="without stairs; allow stairs"):
        planner.plan(Waypoint(1.0, 1.0, 1), Waypoint(1.0, 3.0, 6))


def test_floors_without_connectors_have_no_route():
    planner = RoutePlanner(two_floors(stairs=False, elevator=False))
    with pytest.raises(PlanningError, match="no elevator or stairs joins them"):
        planner.plan(Waypoint(1.0, 1.0, 1), Waypoint(1.0, 3.0, 6))


def test_a_replan_around_a_new_obstacle_reuses_the_goal_field_and_is_fast():
    planner = RoutePlanner(SemanticMap(levels=(level_from_blocked(np.zeros((300, 300), dtype=bool)),)))
    start, goal = Waypoint(1.0, 1.0, 1), Waypoint(29.0, 29.0, 1)
    direct = planner.plan(start, goal)  # builds the goal's cost-to-go field
    t0 = time.perf_counter()
    route = planner.plan(start, goal, reason="replan", extra_blocked=[(15.0, 15.0, 1.0)])
    elapsed = time.perf_counter() - t0
    assert len(route.waypoints) >= 3 and route.length_m > direct.length_m
    assert elapsed < 0.25  # 50 ms is the target on a quiet machine; this one is shared
