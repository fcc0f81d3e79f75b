"""User-frame obstacles become map-frame detections through the pose."""

from __future__ import annotations

import math

import pytest

from isana.tracking.detections import detection_in_map, detections_in_map, update_tracks
from isana.tracking.tracker import Tracker
from isana.types import Obstacle, Pose, ns_from_s


def _obstacle(x_m: float, z_m: float, width_m: float = 0.6, length_m: float = 0.2) -> Obstacle:
    return Obstacle(x_m=x_m, z_m=z_m, width_m=width_m, length_m=length_m, bottom_m=0.0, top_m=1.7,
                    head_level=False)


def test_an_obstacle_ahead_of_a_user_facing_north_is_north_of_the_user() -> None:
    pose = Pose(x_m=10.0, y_m=5.0, yaw_rad=math.pi / 2)
    x, y, w, ln = detection_in_map(_obstacle(0.0, 2.0), pose)
    assert (x, y) == pytest.approx((10.0, 7.0))
    # the user's right axis points east: width stays along map x, length along map y
    assert (w, ln) == pytest.approx((0.6, 0.2))


def test_facing_east_swaps_the_footprint_axes_and_right_is_south() -> None:
    pose = Pose(x_m=0.0, y_m=0.0, yaw_rad=0.0)
    x, y, w, ln = detection_in_map(_obstacle(1.0, 0.0), pose)
    assert (x, y) == pytest.approx((0.0, -1.0))
    assert (w, ln) == pytest.approx((0.2, 0.6))


def test_a_standing_obstacle_stays_put_in_the_map_while_the_user_walks_and_turns() -> None:
    tracker = Tracker()
    person = (3.0, 4.0)
    for k in range(25):
        pose = Pose(x_m=0.1 * k, y_m=0.0, yaw_rad=0.05 * k)
        dx, dy = person[0] - pose.x_m, person[1] - pose.y_m
        c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        seen = _obstacle(dx * s - dy * c, dx * c + dy * s)
        tracks = update_tracks(tracker, [seen], pose, ns_from_s(0.2 * k))
    (track,) = tracks
    assert (track.x_m, track.y_m) == pytest.approx(person, abs=1e-3)
    assert math.hypot(track.vx_mps, track.vy_mps) < 1e-3
    assert len(detections_in_map([seen, seen], pose)) == 2
