"""ReplanPolicy: re-plan when the way to the next waypoint is blocked, alert otherwise,
re-route after being off the route for too long, re-plans no closer than the period."""

from __future__ import annotations

from isana.planning import PlannerSettings, ReplanPolicy
from isana.types import NS_PER_S, Pose, Route, Track, Waypoint

ROUTE = Route(waypoints=(Waypoint(0.0, 0.0, 1), Waypoint(10.0, 0.0, 1), Waypoint(10.0, 10.0, 1)),
              length_m=20.0, turns=1, levels=(1,))


def track(x, y, vx=0.0, vy=0.0, size=0.4):
    return Track(1, True, x, y, vx, vy, size, size)


def pose(x, y, t_s=0.0):
    return Pose(x, y, 0.0, 1, int(t_s * NS_PER_S))


def test_nothing_around_means_nothing_to_do():
    assert ReplanPolicy().assess(ROUTE, pose(2.0, 0.0), []) == "none"


def test_an_obstacle_on_the_way_to_the_next_waypoint_triggers_a_replan_with_its_disc():
    policy = ReplanPolicy()
    assert policy.assess(ROUTE, pose(2.0, 0.0), [track(4.0, 0.1)]) == "replan"
    assert policy.last is not None
    (x, y, r), = policy.last.blocking
    assert (x, y) == (4.0, 0.1) and r > 0.2


def test_an_obstacle_beside_the_route_gives_an_alert_only():
    assert ReplanPolicy().assess(ROUTE, pose(2.0, 0.0), [track(3.5, 2.0)]) == "alert"


def test_a_person_walking_into_the_route_is_caught_by_the_prediction():
    policy = ReplanPolicy(PlannerSettings(horizon_s=2.0))
    walker = track(5.0, 2.5, vy=-1.2)  # at 2 s it is on the route line
    assert policy.assess(ROUTE, pose(2.0, 0.0), [walker]) == "replan"


def test_given_predictions_replace_the_velocity_guess():
    policy = ReplanPolicy()
    assert policy.assess(ROUTE, pose(2.0, 0.0), [track(5.0, 2.5)], predictions=[(5.0, 0.0, 0.3)]) == "replan"


def test_replans_for_obstacles_are_at_least_the_period_apart():
    policy = ReplanPolicy(PlannerSettings(replan_period_s=4.0))
    blocker = [track(4.0, 0.0)]
    assert policy.assess(ROUTE, pose(2.0, 0.0, 0.0), blocker) == "replan"
    assert policy.assess(ROUTE, pose(2.0, 0.0, 1.0), blocker) == "alert"
    assert policy.assess(ROUTE, pose(2.0, 0.0, 4.5), blocker) == "replan"


def test_off_route_for_longer_than_the_setting_leads_to_a_reroute():
    policy = ReplanPolicy(PlannerSettings(off_route_m=1.0, off_route_s=3.0))
    assert policy.assess(ROUTE, pose(5.0, 2.0, 0.0)) == "none"
    assert policy.assess(ROUTE, pose(5.0, 2.0, 2.0)) == "none"
    assert policy.assess(ROUTE, pose(5.0, 0.5, 2.5)) == "none"  # back on route: timer restarts
    assert policy.assess(ROUTE, pose(5.0, 2.0, 3.0)) == "none"
    assert policy.assess(ROUTE, pose(5.0, 2.0, 6.5)) == "reroute"
    assert policy.last is not None and policy.last.off_route_m == 2.0


def test_the_next_waypoint_is_the_end_of_the_nearest_segment_unless_given():
    policy = ReplanPolicy()
    policy.assess(ROUTE, pose(10.2, 4.0))
    assert policy.last is not None and policy.last.next_index == 2
    policy.assess(ROUTE, pose(10.2, 4.0), next_index=1)
    assert policy.last.next_index == 1
