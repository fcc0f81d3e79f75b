"""Semantic localization: places with hysteresis, passing events, where am I, what is around."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.errors import PlanningError
from isana.localization.place import (
    PlaceSettings,
    PlaceTracker,
    format_distance,
    locate_spoken_place,
    region_name,
)
from isana.types import Pose, Priority
from tests.localization._maps import build_demo_map

NORTH = math.pi / 2
EAST = 0.0
SHARED_TRACKER = PlaceTracker(build_demo_map())


def walk(points: list[tuple[float, float]], hz: float = 10.0, speed: float = 1.0, yaw: float = 0.0,
         level: int = 1) -> list[Pose]:
    """Poses at ``hz`` walking the polyline at ``speed``."""
    poses: list[Pose] = []
    t = 0.0
    for (x0, y0), (x1, y1) in itertools.pairwise(points):
        n = max(1, round(math.hypot(x1 - x0, y1 - y0) / speed * hz))
        for i in range(n):
            u = i / n
            poses.append(Pose(x0 + u * (x1 - x0), y0 + u * (y1 - y0), yaw, level, round(t * 1e9)))
            t += 1 / hz
    poses.append(Pose(*points[-1], yaw, level, round(t * 1e9)))
    return poses


def run(tracker: PlaceTracker, poses: list[Pose]) -> list[str]:
    return [a.text for p in poses for a in tracker.update(p)]


def test_walking_through_a_door_changes_the_place_once():
    tracker = PlaceTracker(build_demo_map())
    said = run(tracker, walk([(2.5, 1.0), (2.5, 6.0)], yaw=NORTH))
    places = [s for s in said if s.startswith("You are")]
    assert places == ["You are in the hallway", "You are in room 101"]
    assert tracker.place is not None
    assert tracker.place.label == "101"


def test_jitter_on_a_boundary_does_not_flicker():
    tracker = PlaceTracker(build_demo_map())
    run(tracker, walk([(2.5, 1.0), (2.5, 1.9)], yaw=NORTH))
    jitter = [Pose(2.5, 2.25 if i % 2 else 1.95, NORTH, 1, round((1 + i * 0.1) * 1e9)) for i in range(100)]
    said = run(tracker, jitter)
    assert [s for s in said if s.startswith("You are")] == []
    assert tracker.place is not None
    assert tracker.place.kind == "hallway"


def test_standing_just_inside_a_room_changes_the_place_after_the_dwell_time():
    tracker = PlaceTracker(build_demo_map(), PlaceSettings(confirm_s=1.0))
    run(tracker, [Pose(2.5, 1.0, NORTH, 1, 0)])
    said = run(tracker, [Pose(2.5, 2.3, NORTH, 1, round(t * 1e8)) for t in range(1, 12)])
    assert said == ["You are in room 101"]


def test_walking_the_hallway_passes_each_door_once_in_order():
    tracker = PlaceTracker(build_demo_map())
    said = run(tracker, walk([(0.0, 1.0), (19.5, 1.0)], yaw=EAST))
    assert said == ["You are in the hallway", "passing room 101", "passing room 102", "passing the Lobby",
                    "passing the water fountain"]
    back = run(tracker, walk([(19.5, 1.0), (13.0, 1.0)], yaw=math.pi))
    # the fountain was never 3 m behind, so it is not passed again; the Lobby's door was
    assert back == ["passing the Lobby"]


def test_location_events_are_location_priority_with_a_key_and_stamp():
    tracker = PlaceTracker(build_demo_map())
    events = tracker.update(Pose(15.0, 6.0, 0.0, 1, 42))
    assert len(events) == 1
    event = events[0]
    assert (event.text, event.priority, event.key, event.stamp_ns) == (
        "You are in the Lobby", Priority.LOCATION, "place", 42)


def test_changing_level_says_the_level():
    tracker = PlaceTracker(build_demo_map())
    tracker.update(Pose(0.5, 1.0, 0.0, 1, 0))
    said = [a.text for a in tracker.update(Pose(0.5, 1.0, 0.0, 2, 10))]
    assert said == ["You are in the hallway, on level 2"]
    assert [a.text for a in tracker.update(Pose(0.5, 1.0, 0.0, 7, 20))] == [
        "You are on level 7, which is not on the map"]


def test_where_am_i_names_the_place_level_and_nearest_door():
    tracker = PlaceTracker(build_demo_map())
    assert tracker.describe(Pose(7.5, 1.0, NORTH, 1)) == (
        "You are in the hallway, on level 1, near the door of room 102, 2 steps at 12 o'clock.")
    assert tracker.describe(Pose(15.0, 3.5, EAST, 1)) == (
        "You are in the Lobby, on level 1, near the door to the hallway, 2 steps at 3 o'clock.")
    assert tracker.describe(Pose(2.5, 2.1, NORTH, 1)) == "You are at the door of room 101, on level 1."
    assert tracker.describe(Pose(2.5, 8.0, NORTH, 1)) == "You are in room 101, on level 1."
    assert tracker.describe(Pose(50.0, 50.0, 0.0, 1)) == "You are outside the mapped area, on level 1."


@settings(deadline=None)  # a loaded CI machine must not fail a correct test
@given(st.floats(-5, 25), st.floats(-5, 15), st.floats(-math.pi, math.pi), st.integers(0, 3))
def test_where_am_i_always_begins_you_are(x, y, yaw, level):
    tracker = SHARED_TRACKER
    tracker.reset()  # the level indexes stay cached between examples
    tracker.update(Pose(x, y, yaw, level))
    assert tracker.describe(Pose(x, y, yaw, level)).startswith("You are")


def test_what_is_around_lists_nearest_first_with_clock_directions():
    tracker = PlaceTracker(build_demo_map(), PlaceSettings(distance_unit="meters"))
    text = tracker.around(Pose(7.5, 1.0, NORTH, 1), 6.0)
    assert text.startswith("Within 6 meters: the door of room 102, 1.1 meters at 12 o'clock; ")
    assert "the door of room 101, 5.1 meters at 9 o'clock" in text
    assert "the door of room 102" in text
    assert tracker.around(Pose(7.5, 9.0, NORTH, 1), 2.0) == "Nothing mapped within 2 meters."
    assert "the elevator" in tracker.around(Pose(1.0, 1.0, EAST, 1), 3.0)


def test_distances_are_spoken_in_the_chosen_unit():
    assert format_distance(2.1, "steps", 0.7) == "3 steps"
    assert format_distance(0.1, "steps", 0.7) == "1 step"
    assert format_distance(3.048, "feet") == "10 feet"
    assert format_distance(2.46, "meters") == "2.5 meters"
    assert format_distance(12.4, "meters") == "12 meters"


def test_region_names_read_naturally():
    smap = build_demo_map()
    regions = smap.level(1).regions
    assert [region_name(r) for r in regions] == ["the hallway", "room 101", "room 102", "the Lobby"]
    assert region_name(None) == "an unmapped area"


def test_a_helper_names_a_control_point_in_words():
    smap = build_demo_map()
    door = locate_spoken_place(smap, "I am at room 101's door")
    assert (door.x_m, door.y_m, door.level, door.kind) == (2.5, 2.1, 1, "door")
    assert locate_spoken_place(smap, "door of the Lobby").x_m == pytest.approx(15.0)
    assert locate_spoken_place(smap, "102 door").x_m == pytest.approx(7.5)
    fountain = locate_spoken_place(smap, "the water fountain")
    assert (fountain.x_m, fountain.y_m) == (18.0, 1.0)
    with pytest.raises(PlanningError, match="unknown place 'room 909'"):
        locate_spoken_place(smap, "room 909's door")


@pytest.fixture(scope="module")
def demo_building():
    from isana.io.mapfile import load_map
    from tests.conftest import REPO

    return load_map(REPO / "maps" / "demo" / "building.json")


def test_on_the_demo_building_walking_out_of_the_lobby_changes_the_place_once(demo_building):
    tracker = PlaceTracker(demo_building)
    said = run(tracker, walk([(21.45, 3.0), (21.45, 7.0), (8.0, 7.0)], yaw=math.pi))
    assert [s for s in said if s.startswith("You are")] == ["You are in the Lobby", "You are in the Corridor"]
    assert "passing the Restroom" in said
    assert said.count("passing Elevator 1") == 1


def test_on_the_demo_building_dithering_in_a_doorway_keeps_one_place(demo_building):
    tracker = PlaceTracker(demo_building)
    run(tracker, walk([(21.45, 3.0), (21.45, 5.6)], yaw=NORTH))
    dither = [Pose(21.45, 5.6 + 0.8 * ((i // 3) % 2), NORTH, 1, round((3 + i * 0.1) * 1e9))
              for i in range(90)]
    said = run(tracker, dither)
    assert [s for s in said if s.startswith("You are")] == []
    assert tracker.place is not None
    assert tracker.place.label == "Lobby"


def test_on_the_demo_building_where_am_i_in_the_lobby(demo_building):
    tracker = PlaceTracker(demo_building)
    text = tracker.describe(Pose(14.0, 4.5, math.pi, 1))
    assert text.startswith("You are in the Lobby, on level 1, near the door to the Corridor")
    assert tracker.describe(Pose(4.5, 3.0, 0.0, 6)).startswith("You are in room 601, on level 6")


def test_long_distances_round_to_fives_like_guidance_and_a_phrasebook_can_word_them():
    assert format_distance(14.7, "steps", 0.7) == "20 steps"
    assert format_distance(16.1, "steps", 0.7) == "25 steps"
    tracker = PlaceTracker(build_demo_map(), distance_words=lambda d: f"{d:.0f} m")
    text = tracker.around(Pose(7.5, 1.0, NORTH, 1), 2.0)
    assert text == "Within 2 m: the door of room 102, 1 m at 12 o'clock."


def test_what_is_around_says_a_few_and_goes_on_when_asked_again(demo_building):
    """Issue 17: a 6-item answer took 7-22 s and held up the directions; now the nearest three,
    and asking again soon at the same spot says the rest (then starts over)."""
    tracker = PlaceTracker(demo_building)
    s = 1_000_000_000

    def ask(t_s: float, x: float = 14.0) -> str:
        return tracker.around(Pose(x, 4.5, 0.0, 1, stamp_ns=int(t_s * s)), 5.0)

    first = ask(0.0)
    assert first.startswith("Within 7 steps: ") and first.count(" o'clock") == 3, first
    assert first.endswith("; 1 more, ask again for it."), first
    second = ask(10.0)
    assert second.startswith("Also within 7 steps: ") and second.count(" o'clock") == 1, second
    said = [part.split(",")[0] for part in (first + " " + second).replace("Also within 7 steps: ", "; ")
            .replace("Within 7 steps: ", "").split("; ") if "o'clock" in part]
    assert len(said) == len(set(said)) == 4, said
    assert ask(20.0) == first  # everything was said: from the nearest again
    ask(30.0)
    assert ask(61.0) == first  # too long after
    ask(70.0)
    assert ask(71.0, x=15.5).startswith("Within 7 steps: ")  # moved on: from the nearest
