"""The simulated walker: trainer keys, following, and walls that stop it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.errors import UsageError
from isana.sim import Walker
from isana.types import Command
from tests.sim.rooms import box_room


def test_up_steps_forward_0_7_m_and_arrows_turn_15_degrees() -> None:
    w = Walker(box_room(), 2.0, 3.0, 0.0)
    result = w.apply("up")
    assert result is not None and result.moved_m == pytest.approx(0.7) and not result.bumped
    assert (w.x_m, w.y_m) == pytest.approx((2.7, 3.0))
    w.apply(Command("turn_left"))
    assert w.yaw_rad == pytest.approx(math.radians(15))
    w.apply(Command("turn_right_90", key="shift+right"))
    assert w.yaw_rad == pytest.approx(math.radians(15 - 90))
    w.apply("down")
    assert w.distance_m == pytest.approx(1.4)


def test_keys_that_do_not_walk_return_none() -> None:
    w = Walker(box_room(), 2.0, 3.0)
    assert w.apply("w") is None
    assert w.apply(Command("where_am_i", key="w")) is None
    assert (w.x_m, w.y_m) == (2.0, 3.0)


def test_a_wall_stops_a_step_short_and_counts_a_bump() -> None:
    w = Walker(box_room(10.0, 6.0), 9.3, 3.0, 0.0)  # the east wall's face is at 9.9 m
    result = w.apply("up")
    assert result is not None and result.bumped
    assert w.x_m < 9.9 - w.radius_m + 1e-9
    assert w.bumps == 1
    assert result.moved_m < 0.7


def test_following_walks_at_one_metre_per_second_toward_the_target() -> None:
    w = Walker(box_room(), 2.0, 3.0, 0.0)
    moved = sum(w.follow(6.0, 3.0, 1 / 30) for _ in range(60))
    assert moved == pytest.approx(2.0, abs=1e-6)
    assert w.x_m == pytest.approx(4.0)


def test_following_turns_first_when_the_target_is_behind() -> None:
    w = Walker(box_room(), 5.0, 3.0, 0.0)
    assert w.follow(2.0, 3.0, 1 / 30) == 0.0  # 180° away: turn in place
    for _ in range(60):
        w.follow(2.0, 3.0, 1 / 30)
    assert abs(abs(w.yaw_rad) - math.pi) < 1e-6
    assert w.x_m < 5.0


def test_following_slides_along_a_wall_in_the_way() -> None:
    room = box_room(10.0, 6.0, inner_walls=((5.0, 0.0, 5.2, 3.5),))
    w = Walker(room, 4.0, 3.0, 0.0)
    for _ in range(120):
        w.follow(6.0, 4.5, 1 / 30)
    assert w.is_free(w.x_m, w.y_m)
    assert w.y_m > 3.5  # slid up along the inner wall's end


def test_a_start_inside_a_wall_snaps_to_free_floor_or_is_refused() -> None:
    room = box_room(10.0, 6.0)
    w = Walker(room, 0.05, 3.0)
    assert w.is_free(w.x_m, w.y_m) and w.x_m > 0.2
    solid = box_room(10.0, 6.0, inner_walls=((0.0, 0.0, 10.0, 6.0),))
    with pytest.raises(UsageError, match=r"inside walls or furniture with no free floor within 1\.5 m"):
        Walker(solid, 5.0, 3.0)


def test_place_moves_to_another_level() -> None:
    w = Walker(box_room(), 2.0, 3.0)
    upstairs = box_room(level=6)
    w.place(3.0, 2.0, math.pi / 2, upstairs)
    assert w.level == 6 and (w.x_m, w.y_m) == (3.0, 2.0)
    assert w.pose(5).level == 6 and w.pose(5).stamp_ns == 5


@settings(max_examples=40, deadline=None)
@given(
    keys=st.lists(st.sampled_from(["up", "down", "left", "right", "shift+left", "shift+right"]), max_size=60),
    targets=st.lists(st.tuples(st.floats(-2, 12), st.floats(-2, 8)), max_size=5),
)
def test_the_walker_never_ends_up_in_a_blocked_cell(
    keys: list[str], targets: list[tuple[float, float]]
) -> None:
    room = box_room(10.0, 6.0, furniture=((4.0, 2.0, 5.0, 4.0),), inner_walls=((7.0, 0.0, 7.2, 4.0),))
    w = Walker(room, 2.0, 3.0)
    blocked = np.asarray(room.blocked)
    for key in keys:
        w.apply(key)
        row, col = room.cell_of(w.x_m, w.y_m)
        assert not blocked[row, col]
    for tx, ty in targets:
        for _ in range(30):
            w.follow(tx, ty, 0.1)
            assert w.is_free(w.x_m, w.y_m)


def test_blocking_obstacles_stop_a_step_and_name_what_was_hit() -> None:
    from isana.sim import SceneBox

    w = Walker(box_room(), 2.0, 3.0, 0.0)
    w.blockers = (SceneBox("chair", "the chair", 3.0, 3.0, 0.0, 0.5, 0.5, 0.0, 0.9, 0),)
    result = w.apply("up")
    assert result is not None and result.bumped and result.obstacle == "the chair"
    assert w.x_m + w.radius_m <= 2.75 + 1e-9
    # a sign hanging above head height does not stop the walker
    w2 = Walker(box_room(), 2.0, 3.0, 0.0)
    w2.blockers = (SceneBox("sign", "high sign", 2.6, 3.0, 0.0, 0.8, 0.1, 1.9, 2.3, 0),)
    assert not w2.apply("up").bumped
    # someone who walked into the trainee does not pin them in place
    w3 = Walker(box_room(), 2.0, 3.0, 0.0)
    w3.blockers = (SceneBox("person", "p", 2.1, 3.0, 0.0, 0.5, 0.3, 0.0, 1.7, 0),)
    assert w3.apply("down").moved_m == pytest.approx(0.7)
