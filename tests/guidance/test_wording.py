"""The one wording module: units, direction styles, phrases."""

from __future__ import annotations

import math

import pytest

from isana.errors import UsageError
from isana.guidance.wording import Wording, clock_hour, load_wording, phrase, where_band
from isana.types import Obstacle


@pytest.mark.parametrize(("deg", "hour"), [(0, 12), (29, 1), (31, 1), (90, 3), (-90, 9), (180, 6)])
def test_the_one_clock_function(deg, hour):
    assert clock_hour(math.radians(deg)) == hour


@pytest.mark.parametrize(("units", "metres", "spoken"), [
    ("steps", 2.8, "4 steps"), ("steps", 0.1, "1 step"), ("feet", 3.0, "10 feet"),
    ("metres", 2.46, "2.5 metres"), ("metres", 1.0, "1 metre"), ("steps", 30.0, "45 steps")])
def test_distances_in_every_unit(units, metres, spoken):
    assert Wording(units=units).distance(metres) == spoken


@pytest.mark.parametrize(("deg", "clock", "leftright"), [
    (0, "straight ahead", "straight ahead"), (60, "at 2 o'clock", "on your right"),
    (30, "at 1 o'clock", "on your right"), (-90, "at 9 o'clock", "on your left"),
    (140, "at 5 o'clock", "behind you on the right"), (180, "at 6 o'clock", "behind you")])
def test_where_a_thing_is_in_both_styles(deg, clock, leftright):
    bearing = math.radians(deg)
    assert Wording(direction_style="clock").where(bearing) == clock
    assert Wording(direction_style="leftright").where(bearing) == leftright
    assert where_band(bearing) in ("ahead", "left", "right", "sharp_left", "sharp_right", "around")


def test_an_obstacle_in_words_follows_the_settings():
    box = Obstacle(x_m=1.0, z_m=1.0, width_m=0.4, length_m=0.4, bottom_m=0, top_m=1,
                   head_level=False)
    assert Wording().obstacle(box, 2.1) == "Obstacle at 2 o'clock, 3 steps."
    words = Wording(units="feet", direction_style="leftright")
    assert words.obstacle(box, 2.1) == "Obstacle on your right, 7 feet."


def test_phrases_come_from_the_wording_files_and_a_missing_language_is_a_usage_error():
    assert phrase("navi.start", name="room 601") == "Going to room 601."
    with pytest.raises(UsageError, match="xx"):
        load_wording("xx", "system")
    with pytest.raises(ValueError, match="units"):
        Wording(units="cubits")  # type: ignore[arg-type]
