"""Association, lifecycle and prediction of the multi-obstacle tracker."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.errors import UsageError
from isana.tracking.tracker import Tracker, TrackerSettings
from isana.types import ns_from_s

STEP_S = 0.2


def _walk(tracker: Tracker, frames) -> list:
    """Feed ``(t_s, detections)`` frames; the tracks after each."""
    return [tracker.update(dets, ns_from_s(t)) for t, dets in frames]


def test_a_constant_velocity_target_is_tracked_with_vanishing_error() -> None:
    tracker = Tracker()
    vx, vy = 1.2, -0.5
    for k in range(80):
        t = k * STEP_S
        (track,) = tracker.update([(2.0 + vx * t, 1.0 + vy * t, 0.5, 0.4)], ns_from_s(t))
    assert track.track_id == 1 and track.confirmed
    assert math.hypot(track.x_m - (2.0 + vx * t), track.y_m - (1.0 + vy * t)) < 1e-3
    assert math.hypot(track.vx_mps - vx, track.vy_mps - vy) < 1e-3
    assert track.width_m == pytest.approx(0.5, abs=1e-3) and track.length_m == pytest.approx(0.4, abs=1e-3)


def test_filtered_positions_beat_noisy_detections_on_a_straight_walk() -> None:
    rng = np.random.default_rng(7)
    tracker = Tracker()
    err_det, err_trk = [], []
    for k in range(200):
        t = k * 0.4
        truth = np.array([1.3 * t, 0.2 * t])
        det = truth + rng.normal(0.0, 0.15, 2)
        (track,) = tracker.update([(*det, 0.5, 0.4)], ns_from_s(t))
        if k >= 10:
            err_det.append(np.sum((det - truth) ** 2))
            err_trk.append((track.x_m - truth[0]) ** 2 + (track.y_m - truth[1]) ** 2)
    assert math.sqrt(np.mean(err_trk)) < 0.8 * math.sqrt(np.mean(err_det))


def test_velocity_follows_the_stamps_not_a_fixed_period() -> None:
    rng = np.random.default_rng(3)
    stamps = np.cumsum(rng.uniform(0.05, 0.5, 60))
    tracker = Tracker()
    for t in stamps:
        (track,) = tracker.update([(0.8 * t, 1.5 * t, 0.5, 0.5)], ns_from_s(float(t)))
    assert track.vx_mps == pytest.approx(0.8, abs=0.01)
    assert track.vy_mps == pytest.approx(1.5, abs=0.01)


def _crossing_frames(seed: int, n: int = 40, noise_m: float = 0.05):
    """Two people crossing at right angles through the same point at the same instant."""
    rng = np.random.default_rng(seed)
    frames = []
    for k in range(n):
        t = k * STEP_S
        a = (-4.0 + 1.2 * t, 0.0)  # walking east
        b = (0.0, -4.0 + 1.2 * t)  # walking north
        dets = [(*(np.array(p) + rng.normal(0.0, noise_m, 2)), 0.5, 0.4) for p in (a, b)]
        if k % 2:
            dets.reverse()  # detection order must not matter
        frames.append((t, dets))
    return frames


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_two_targets_crossing_keep_their_ids(seed: int) -> None:
    out = _walk(Tracker(), _crossing_frames(seed))
    first = {t.track_id: (t.x_m, t.y_m) for t in out[3]}
    last = {t.track_id: (t.x_m, t.y_m) for t in out[-1]}
    assert sorted(first) == sorted(last) == [1, 2]
    east = min(first, key=lambda i: first[i][0])  # the one starting at x = -4
    assert last[east][0] > 3.0 and abs(last[east][1]) < 0.5
    north = 3 - east
    assert last[north][1] > 3.0 and abs(last[north][0]) < 0.5
    assert all(len(frame) == 2 for frame in out)


def test_two_people_passing_head_on_keep_their_ids() -> None:
    rng = np.random.default_rng(11)
    frames = []
    for k in range(40):
        t = k * 0.4
        a = (-6.0 + 1.3 * t, 0.3)
        b = (6.0 - 1.3 * t, -0.3)
        frames.append((t, [(*(np.array(p) + rng.normal(0, 0.1, 2)), 0.5, 0.4) for p in (a, b)]))
    out = _walk(Tracker(), frames)
    start = {t.track_id: t.x_m for t in out[2]}
    end = {t.track_id: t.x_m for t in out[-1]}
    assert sorted(start) == sorted(end) == [1, 2]
    walker_east = min(start, key=start.get)
    assert end[walker_east] > 5.0


def test_a_target_lost_for_a_few_frames_keeps_its_id() -> None:
    tracker = Tracker()
    lost = range(20, 24)  # four frames without a detection (max_misses_confirmed = 4)
    for k in range(40):
        t = k * STEP_S
        dets = [] if k in lost else [(1.0 * t, 0.5 * t, 0.5, 0.4)]
        tracks = tracker.update(dets, ns_from_s(t))
        assert [tr.track_id for tr in tracks] == [1]
        if k in lost:
            assert tracks[0].misses == k - lost.start + 1
            # coasting on the prediction: still where the person walked to
            assert math.hypot(tracks[0].x_m - 1.0 * t, tracks[0].y_m - 0.5 * t) < 0.05
    assert tracks[0].misses == 0 and tracks[0].confirmed


def test_a_target_lost_for_too_long_is_deleted_and_comes_back_under_a_new_id() -> None:
    s = TrackerSettings(max_misses_confirmed=2)
    tracker = Tracker(s)
    for k in range(10):
        tracker.update([(0.0, 0.0, 0.5, 0.5)], ns_from_s(k * STEP_S))
    tracker.update([], ns_from_s(10 * STEP_S))
    assert len(tracker.update([], ns_from_s(11 * STEP_S))) == 1
    assert tracker.update([], ns_from_s(12 * STEP_S)) == ()
    (back,) = tracker.update([(0.0, 0.0, 0.5, 0.5)], ns_from_s(13 * STEP_S))
    assert back.track_id == 2 and not back.confirmed


def test_a_track_is_confirmed_after_the_configured_hits_and_a_lone_blip_is_dropped() -> None:
    tracker = Tracker(TrackerSettings(confirm_hits=3, max_misses_tentative=1))
    flags = [tracker.update([(0.0, 0.0, 0.5, 0.5)], ns_from_s(k * STEP_S))[0].confirmed for k in range(4)]
    assert flags == [False, False, True, True]
    tracker.update([(0.0, 0.0, 0.5, 0.5), (5.0, 5.0, 0.3, 0.3)], ns_from_s(4 * STEP_S))
    assert [t.track_id for t in tracker.tracks] == [1, 2]
    tracker.update([(0.0, 0.0, 0.5, 0.5)], ns_from_s(5 * STEP_S))
    assert [t.track_id for t in tracker.tracks] == [1, 2]  # one miss: the blip coasts
    tracker.update([(0.0, 0.0, 0.5, 0.5)], ns_from_s(6 * STEP_S))
    assert [t.track_id for t in tracker.tracks] == [1]


def test_a_far_detection_is_never_associated_and_starts_its_own_track() -> None:
    tracker = Tracker()
    for k in range(5):
        tracker.update([(0.0, 0.0, 0.5, 0.5)], ns_from_s(k * STEP_S))
    tracks = tracker.update([(2.0, 0.0, 0.5, 0.5)], ns_from_s(5 * STEP_S))
    assert [(t.track_id, t.misses) for t in tracks] == [(1, 1), (2, 0)]


def _clutter(seed: int, n_frames: int, per_frame: int):
    rng = np.random.default_rng(seed)
    for k in range(n_frames):
        d = np.column_stack([rng.uniform(-20, 20, (per_frame, 2)), rng.uniform(0.1, 1.0, (per_frame, 2))])
        yield k * STEP_S, [tuple(row) for row in d.tolist()]


def test_the_same_input_gives_the_same_ids_and_tracks() -> None:
    frames = list(_clutter(5, 60, 8)) + [(t + 20.0, d) for t, d in _crossing_frames(9)]
    a = _walk(Tracker(), frames)
    b = _walk(Tracker(), frames)
    assert a == b


def test_live_tracks_stay_under_the_cap_in_a_long_cluttered_session() -> None:
    s = TrackerSettings(max_tracks=40)
    tracker = Tracker(s)
    peak = 0
    for t, dets in _clutter(1, 3000, 25):  # ten minutes at 5 Hz of pure clutter
        peak = max(peak, len(tracker.update(dets, ns_from_s(t))))
    assert peak == 40
    assert tracker._X.shape[0] == 40 and tracker._V.shape[0] == 40
    for k in range(1, 8):
        tracker.update([], ns_from_s(3000 * STEP_S + k))
    assert tracker.tracks == ()


def test_at_the_cap_a_coasting_track_makes_room_for_a_new_detection() -> None:
    tracker = Tracker(TrackerSettings(max_tracks=2, max_misses_tentative=3))
    tracker.update([(0.0, 0.0, 0.5, 0.5), (5.0, 0.0, 0.5, 0.5)], ns_from_s(0.0))
    tracks = tracker.update([(0.0, 0.0, 0.5, 0.5), (10.0, 0.0, 0.5, 0.5)], ns_from_s(STEP_S))
    assert [t.track_id for t in tracks] == [1, 3]  # track 2 (coasting) evicted for the newcomer
    tracks = tracker.update([(0.0, 0.0, 0.5, 0.5), (10.0, 0.0, 0.5, 0.5), (20.0, 0.0, 0.5, 0.5)],
                            ns_from_s(2 * STEP_S))
    assert [t.track_id for t in tracks] == [1, 3]  # nobody coasting: the birth is refused


def test_prediction_at_a_horizon_moves_with_the_velocity_and_widens() -> None:
    tracker = Tracker()
    for k in range(30):
        t = k * STEP_S
        tracker.update([(1.0 * t, 0.0, 0.5, 0.4)], ns_from_s(t))
    (now,) = tracker.predict(0.0)
    (later,) = tracker.predict(3.0)
    assert now.x_m == pytest.approx(tracker.tracks[0].x_m)
    assert later.x_m == pytest.approx(now.x_m + 3.0 * now.vx_mps)
    assert later.y_m == pytest.approx(0.0, abs=1e-6)
    assert later.var_x_m2 > now.var_x_m2 and later.var_y_m2 > now.var_y_m2
    assert later.ellipse(0.95).semi_major_m > now.ellipse(0.95).semi_major_m
    assert later.contains(later.x_m + 0.1, later.y_m)
    assert later.stamp_ns == tracker.stamp_ns + ns_from_s(3.0)
    assert tracker.tracks[0].x_m == pytest.approx(now.x_m)  # predicting does not move the tracks


def test_a_frame_gap_is_predicted_in_sub_steps() -> None:
    s = TrackerSettings(max_step_s=0.5)
    one, many = Tracker(s), Tracker(replace(s, max_step_s=10.0))
    for tr in (one, many):
        tr.update([(0.0, 0.0, 0.5, 0.5)], 0)
    gap_sub = one.predict(2.0)[0]
    gap_one = many.predict(2.0)[0]
    assert gap_sub.x_m == pytest.approx(gap_one.x_m)
    assert gap_sub.var_x_m2 < gap_one.var_x_m2  # four white-noise steps, not one constant push


def test_bad_input_is_refused_with_a_clear_message() -> None:
    tracker = Tracker()
    tracker.update([], ns_from_s(1.0))
    with pytest.raises(UsageError, match="come before the previous frame's"):
        tracker.update([], ns_from_s(0.5))
    with pytest.raises(UsageError, match="non-finite number"):
        tracker.update([(float("nan"), 0.0, 0.5, 0.5)], ns_from_s(2.0))
    with pytest.raises(UsageError, match="negative width_m or length_m"):
        tracker.update([(0.0, 0.0, -0.5, 0.5)], ns_from_s(2.0))
    with pytest.raises(UsageError, match=r"expected \(x_m, y_m, width_m, length_m\)"):
        tracker.update([(0.0, 0.0)], ns_from_s(2.0))
    with pytest.raises(UsageError, match="prediction horizon"):
        tracker.predict(-1.0)
    with pytest.raises(UsageError, match="confirm_hits=0: must be at least 1"):
        TrackerSettings(confirm_hits=0)


def test_covariance_of_a_live_track_is_available_and_copy_is_independent() -> None:
    tracker = Tracker()
    tracker.update([(0.0, 0.0, 0.5, 0.5)], 0)
    tracker.update([(0.1, 0.0, 0.5, 0.5)], ns_from_s(0.2))
    P = tracker.covariance(1)
    assert P.shape == (8, 8)
    np.testing.assert_allclose(P, P.T)
    with pytest.raises(KeyError, match="no live track with id 9"):
        tracker.covariance(9)
    snapshot = tracker.copy()
    tracker.update([], ns_from_s(0.4))
    assert snapshot.tracks[0].misses == 0 and tracker.tracks[0].misses == 1


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(st.tuples(st.floats(-30, 30), st.floats(-30, 30)), max_size=8), min_size=1,
                max_size=25),
       st.lists(st.floats(0.0, 2.0), min_size=25, max_size=25))
def test_every_track_covariance_stays_symmetric_positive_semidefinite(frames, gaps) -> None:
    tracker = Tracker(TrackerSettings(max_tracks=12))
    t = 0.0
    for dets, gap in zip(frames, gaps):
        t += gap
        tracker.update([(x, y, 0.5, 0.5) for x, y in dets], ns_from_s(t))
        assert len(tracker.tracks) <= 12
        for tr in tracker.tracks:
            P = tracker.covariance(tr.track_id)
            np.testing.assert_allclose(P, P.T, atol=1e-12)
            assert np.linalg.eigvalsh(P).min() >= -1e-9


def test_a_person_walking_toward_the_route_is_reported_as_crossing_within_the_horizon() -> None:
    tracker = Tracker()
    for k in range(15):
        t = k * STEP_S
        tracker.update([(2.0, -4.0 + 1.2 * t, 0.5, 0.4), (8.0, 3.0, 0.5, 0.4), (-3.0, 3.0, 0.5, 0.4)],
                       ns_from_s(t))
    route = [(-10.0, 0.0), (10.0, 0.0)]  # the walker's route along y = 0; person 1 is at y = -0.6
    assert tracker.tracks_crossing(route, horizon_s=3.0, confidence=0.5, margin_m=0.3) == (1,)
    assert tracker.tracks_crossing(route, horizon_s=0.0, confidence=0.5, margin_m=0.0) == ()
    assert tracker.tracks_crossing([(-10.0, 3.0), (10.0, 3.0)], horizon_s=0.0) == (2, 3)  # standing on it
    tracker.update([(30.0, 0.0, 0.5, 0.5)], ns_from_s(15 * STEP_S))  # a tentative newcomer on the route
    assert 4 not in tracker.tracks_crossing(route, horizon_s=0.0)
    assert 4 in tracker.tracks_crossing([(25.0, 0.0), (35.0, 0.0)], horizon_s=0.0, confirmed_only=False)
