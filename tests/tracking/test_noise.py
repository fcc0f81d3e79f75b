"""Per-detection measurement noise: depth noise at range, and boxes the view cuts (issue 19)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from isana.tracking.kalman import KalmanSettings
from isana.tracking.noise import depth_sigma_m, measurement_sigma_m, measurement_sigmas_m
from isana.tracking.tracker import Tracker
from isana.types import Obstacle


def box(x: float, z: float, *, truncated: bool = False) -> Obstacle:
    return Obstacle(x, z, 0.5, 0.5, 0.0, 1.7, False, truncated=truncated)


def test_depth_noise_grows_with_the_square_of_the_range() -> None:
    assert depth_sigma_m(0.4) == pytest.approx(0.0012)
    assert depth_sigma_m(4.4) == pytest.approx(0.0012 + 0.0019 * 16)
    rise = depth_sigma_m(2.4) - depth_sigma_m(0.4)
    assert depth_sigma_m(4.4) - depth_sigma_m(0.4) == pytest.approx(4 * rise)  # twice as far: 4×
    base = KalmanSettings().position_m
    assert measurement_sigma_m(box(0.0, 1.0)) < measurement_sigma_m(box(0.0, 5.0))
    assert measurement_sigma_m(box(0.0, 5.0)) == pytest.approx(math.hypot(base, depth_sigma_m(5.0)))
    assert measurement_sigma_m(box(0.0, 2.0, truncated=True)) == math.inf


def test_a_box_cut_by_the_view_keeps_its_track_but_moves_nothing() -> None:
    tracker = Tracker()
    # The visible part of a counter slides 2 cm a frame at 30 Hz as the camera turns (0.6 m/s).
    for k in range(60):
        obstacles = [box(1.0 + 0.02 * k, 2.0, truncated=True)]
        dets = [(o.x_m, o.z_m, o.width_m, o.length_m) for o in obstacles]
        tracks = tracker.update(dets, round(k * 1e9 / 30), noise_m=measurement_sigmas_m(obstacles))
    assert len(tracks) == 1 and tracks[0].confirmed and tracks[0].track_id == 1
    assert math.hypot(tracks[0].vx_mps, tracks[0].vy_mps) == 0.0


def test_a_person_in_full_view_is_still_tracked_at_walking_speed() -> None:
    tracker = Tracker()
    rng = np.random.default_rng(4)
    for k in range(50):  # 10 s at 5 Hz, 1.2 m/s across, 3 m ahead, 3 cm of detector noise
        t = k / 5
        obstacles = [box(-3.0 + 1.2 * t + rng.normal(0, 0.03), 3.0 + rng.normal(0, 0.03))]
        dets = [(o.x_m, o.z_m, o.width_m, o.length_m) for o in obstacles]
        tracks = tracker.update(dets, round(t * 1e9), noise_m=measurement_sigmas_m(obstacles))
    assert len(tracks) == 1
    assert tracks[0].vx_mps == pytest.approx(1.2, abs=0.1)
    assert abs(tracks[0].vy_mps) < 0.1


def test_noise_must_be_one_non_negative_number_per_detection() -> None:
    from isana.errors import UsageError

    with pytest.raises(UsageError, match="noise_m"):
        Tracker().update([(0.0, 1.0, 0.5, 0.5)], 0, noise_m=[0.1, 0.2])
    with pytest.raises(UsageError, match="noise_m"):
        Tracker().update([(0.0, 1.0, 0.5, 0.5)], 0, noise_m=[float("nan")])
