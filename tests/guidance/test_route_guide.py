"""RouteGuide: the start description, one instruction per waypoint, a few reminders,
floor changes, arrival; units and direction styles from the settings; wording from the TOML."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.guidance.phrases import load_phrasebook
from isana.guidance.route_guide import GuideSettings, RouteGuide
from isana.planning import RoutePlanner
from isana.types import Pose, Priority, Route, Waypoint
from tests.planning.maps import two_floors

# an L: 10 m east, then 7 m north (a left turn)
L_ROUTE = Route(waypoints=(Waypoint(0.0, 0.0, 1), Waypoint(10.0, 0.0, 1), Waypoint(10.0, 7.0, 1)),
                length_m=17.0, turns=1, levels=(1,), destination="room 601")


def walk(guide: RouteGuide, start: Pose, step_m: float = 0.25, limit: int = 4000):
    """Walk straight at each next waypoint; returns (time s, announcement) pairs."""
    pose, said = start, []
    for k in range(limit):
        if guide.arrived:
            break
        wp = guide.next_waypoint
        assert wp is not None
        if wp.level != pose.level:  # the ride: arrive on the new floor at the same spot
            pose = Pose(pose.x_m, pose.y_m, pose.yaw_rad, wp.level, pose.stamp_ns + 10**9)
        else:
            d = pose.distance_to(wp.x_m, wp.y_m)
            yaw = math.atan2(wp.y_m - pose.y_m, wp.x_m - pose.x_m) if d > 1e-9 else pose.yaw_rad
            s = min(step_m, d)
            pose = Pose(pose.x_m + s * math.cos(yaw), pose.y_m + s * math.sin(yaw), yaw, pose.level,
                        (k + 1) * 250_000_000)
        said += [(pose.stamp_ns / 1e9, a) for a in guide.update(pose)]
    return said


def test_the_description_counts_waypoints_and_turns_and_gives_the_first_instruction():
    guide = RouteGuide(L_ROUTE)
    texts = [a.text for a in guide.describe(Pose(0.0, 0.0, math.pi / 2, 1))]
    # the next action first (docs/SPEECH.md, timing policy), the overview after it
    assert texts[0] == "Turn to 3 o'clock, then walk 14 steps."
    assert texts[1] == "Route to room 601: 2 waypoints, 1 turn, about 25 steps."


def test_each_waypoint_is_announced_once_with_reminders_before_the_turn_and_arrival_once():
    guide = RouteGuide(L_ROUTE)
    guide.describe(Pose(0.0, 0.0, 0.0, 1))
    said = walk(guide, Pose(0.0, 0.0, 0.0, 1))
    texts = [a.text for _, a in said]
    assert texts == [
        "In 9 steps, turn to 9 o'clock.",  # the 2 m reminder would fall within this one's walk
        "Turn to 9 o'clock, then walk 10 steps.",
        "In 6 steps, room 601.",  # the 7 m leg is too short for the 6 m reminder; 2 m + lead
        "You have arrived at room 601.",
    ]
    # each reminder can be said whole before the point at the walker's 1 m/s (its ttl says when
    # it must have started at the latest)
    for _t, a in said:
        if a.key == "approach":
            assert a.ttl_s is not None and a.ttl_s >= 0
    assert guide.arrived and guide.next_waypoint is None
    assert all(a.priority == Priority.GUIDANCE for _, a in said)
    assert guide.update(Pose(10.0, 7.0, 0.0, 1)) == []


def test_standing_still_says_nothing_more():
    guide = RouteGuide(L_ROUTE)
    guide.describe()
    here = Pose(1.0, 0.0, 0.0, 1)
    assert guide.update(here) == []
    assert guide.update(here) == []


def test_feet_and_left_right_follow_the_settings():
    guide = RouteGuide(L_ROUTE, GuideSettings(units="feet", direction_style="leftright"))
    said = walk(guide, Pose(0.0, 0.0, 0.0, 1))
    texts = [a.text for _, a in said]
    assert "Turn left, then walk 25 feet." in texts
    assert texts[-1] == "You have arrived at room 601."


def test_the_step_length_changes_the_count():
    long_steps = RouteGuide(L_ROUTE, GuideSettings(step_m=1.0))
    assert long_steps.describe()[1].text == "Route to room 601: 2 waypoints, 1 turn, about 17 steps."


def test_a_multi_floor_route_names_the_floor_and_the_connector():
    smap = two_floors()
    planner = RoutePlanner(smap)
    route = planner.plan(Waypoint(1.0, 1.0, 1), Waypoint(1.0, 3.0, 6), destination="601")
    guide = RouteGuide(route, smap=smap)
    start = Pose(1.0, 1.0, 0.0, 1)
    description = [a.text for a in guide.describe(start)]
    assert "o'clock" in description[0]  # the next action first; the place module says where
    first, last = ("1 waypoint" if n == 1 else f"{n} waypoints"
                   for n in (len(leg.points) - 1 for leg in planner.legs))
    assert description[1] == (
        f"Your destination is on the sixth floor. {first} to the north stairs, "
        f"then take the north stairs to the sixth floor, then {last} to room 601.")
    texts = [a.text for _, a in walk(guide, start, step_m=0.1)]
    assert "You are at the north stairs. Go up to the sixth floor." in texts
    on_floor = [t for t in texts if t.startswith("You are on the sixth floor.")]
    assert len(on_floor) == 1
    assert texts[-1] == "You have arrived at room 601."


def test_repeat_gives_the_last_guidance_and_how_far_the_rest_of_the_way():
    guide = RouteGuide(L_ROUTE)
    guide.describe(Pose(0.0, 0.0, 0.0, 1))
    assert guide.repeat_text() == "Continue straight ahead for 14 steps."
    assert guide.how_far_text(Pose(4.0, 0.0, 0.0, 1)) == (
        "Room 601 is 19 steps away, 2 waypoints to go. Next waypoint in 9 steps, straight ahead.")


def test_the_heading_error_points_at_the_next_waypoint():
    guide = RouteGuide(L_ROUTE)
    assert guide.heading_error_rad(Pose(0.0, 0.0, 0.0, 1)) == pytest.approx(0.0)
    assert guide.heading_error_rad(Pose(0.0, 0.0, -math.pi / 2, 1)) == pytest.approx(math.pi / 2)


def test_obstacle_alerts_are_warnings_in_the_user_s_terms():
    guide = RouteGuide(L_ROUTE)
    alert = guide.obstacle_alert(3.0, -1.0, 0.2, Pose(0.0, 0.0, 0.0, 1))
    assert alert.priority == Priority.WARNING
    assert alert.text == "Obstacle on your route at 1 o'clock, 4 steps."
    beside = RouteGuide(L_ROUTE, GuideSettings(direction_style="leftright")).obstacle_alert(
        0.0, -2.0, 0.2, Pose(0.0, 0.0, 0.0, 1), kind="beside")
    assert beside.text == "Obstacle right, 3 steps, clear of your route."


def test_a_replanned_route_is_not_described_from_the_start_again():
    route = Route(L_ROUTE.waypoints, 17.0, 1, (1,), reason="replan", destination="room 601")
    texts = [a.text for a in RouteGuide(route).describe(Pose(0.0, 0.0, 0.0, 1))]
    assert texts == ["Continue straight ahead for 14 steps.", "2 waypoints to room 601."]


def test_the_static_instruction_list_ends_in_arrival():
    assert RouteGuide(L_ROUTE).instructions() == (
        "Walk 14 steps to the first waypoint.",
        "Turn to 9 o'clock, then walk 10 steps.",
        "You have arrived at room 601.",
    )


def test_spoken_numbers_round_to_fives_from_twenty_and_say_one_in_the_singular():
    words = load_phrasebook("en")
    assert words.distance(0.1, "steps") == "1 step"
    assert words.distance(8.0, "steps") == "11 steps"
    assert words.distance(30.0, "steps") == "45 steps"
    assert words.distance(3.0, "feet") == "10 feet"
    assert words.floor(6) == "the sixth floor"
    assert words.floor(0) == "the ground floor"
    assert words.floor(40) == "floor 40"


def test_an_unknown_language_is_refused_with_the_available_ones():
    with pytest.raises(ValueError, match="no guidance wording for language 'xx'; available: en"):
        load_phrasebook("xx")


def test_settings_refuse_unknown_units():
    with pytest.raises(ValueError, match="units 'metres'"):
        GuideSettings(units="metres")  # type: ignore[arg-type]


def test_being_on_the_wrong_floor_is_said_once():
    guide = RouteGuide(L_ROUTE)
    first = guide.update(Pose(0.0, 0.0, 0.0, 6))
    assert [a.text for a in first] == ["You are on the sixth floor. The route continues on the first floor."]
    assert guide.update(Pose(0.5, 0.0, 0.0, 6)) == []


def test_the_route_can_carry_its_instructions():
    route = RouteGuide(L_ROUTE).route_with_instructions()
    assert route.instructions[-1] == "You have arrived at room 601."
    assert route.waypoints == L_ROUTE.waypoints


@settings(max_examples=40, deadline=None)
@given(points=st.lists(st.tuples(st.floats(-30, 30), st.floats(-30, 30)), min_size=2, max_size=7),
       units=st.sampled_from(["steps", "feet"]), style=st.sampled_from(["clock", "leftright"]))
def test_walking_any_route_ends_in_one_arrival_and_at_most_three_messages_a_waypoint(points, units, style):
    wps = tuple(Waypoint(x, y, 1) for x, y in points)
    length = sum(math.hypot(b.x_m - a.x_m, b.y_m - a.y_m) for a, b in itertools.pairwise(wps))
    route = Route(wps, length, 0, (1,), destination="the exit")
    guide = RouteGuide(route, GuideSettings(units=units, direction_style=style))
    start = Pose(wps[0].x_m, wps[0].y_m, 0.0, 1)
    said = [a for a in guide.describe(start)]
    said += [a for _, a in walk(guide, start, step_m=0.3, limit=20_000)]
    assert guide.arrived
    arrivals = [a for a in said if a.key == "arrived"]
    assert len(arrivals) == 1 and said[-1] is arrivals[0]
    assert len(said) <= 3 * len(wps) + 2
    assert all(a.text and "{" not in a.text for a in said)


@pytest.mark.parametrize(("kind", "name", "spoken"), [
    ("elevator", "Elevator", "the elevator"),
    ("elevator", "Elevator A", "the elevator A"),
    ("stairs", "North stairs", "the north stairs"),
    ("elevator", "B", "the elevator, B"),
    ("stairs", None, "the stairs"),
])
def test_connectors_are_named_as_spoken(kind, name, spoken):
    assert load_phrasebook("en").connector(kind, name) == spoken
