"""The scoring used on ETH/UCY: coverage, RMSEs on confirmed tracks, identity switches."""

from __future__ import annotations

import numpy as np
import pytest

from isana.tracking.evaluation import FrameTracks, FrameTruth, match_frame, score_tracks


def _truth(ids, xy):
    xy = np.asarray(xy, float).reshape(-1, 2)
    return FrameTruth(np.asarray(ids), xy, np.ones_like(xy))


def _tracks(ids, xy, confirmed=True):
    xy = np.asarray(xy, float).reshape(-1, 2)
    return FrameTracks(np.asarray(ids), np.full(len(ids), confirmed), xy, np.ones_like(xy))


def test_perfect_tracks_score_full_coverage_no_error_and_no_switch() -> None:
    truth = [_truth([1, 2], [[0, 0], [5, 5]]), _truth([1, 2], [[1, 0], [5, 6]])]
    tracks = [_tracks([7, 8], [[0, 0], [5, 5]]), _tracks([7, 8], [[1, 0], [5, 6]])]
    s = score_tracks(truth, tracks)
    assert (s.coverage, s.position_rmse_m, s.velocity_rmse_mps, s.id_switches) == (1.0, 0.0, 0.0, 0)
    assert s.pedestrians == 2


def test_a_new_track_id_for_the_same_person_is_one_switch_and_far_tracks_do_not_match() -> None:
    truth = [_truth([1], [[0, 0]]), _truth([1], [[1, 0]]), _truth([1], [[2, 0]]), _truth([1], [[3, 0]])]
    tracks = [_tracks([1], [[0, 0.3]]), _tracks([], []), _tracks([2], [[2, 0]]), _tracks([2], [[9, 0]])]
    s = score_tracks(truth, tracks, gate_m=1.0)
    assert s.coverage == pytest.approx(0.5)
    assert s.id_switches == 1 and s.id_switches_per_pedestrian == 1.0
    assert s.position_rmse_m == pytest.approx(np.sqrt(0.09 / 2))


def test_tentative_tracks_count_for_coverage_but_not_for_the_errors() -> None:
    s = score_tracks([_truth([1], [[0, 0]])], [_tracks([3], [[0.5, 0]], confirmed=False)])
    assert s.coverage == 1.0 and s.matched_confirmed == 0 and np.isnan(s.position_rmse_m)


def test_matching_is_optimal_not_greedy() -> None:
    rows, cols = match_frame(np.array([[0.0, 0.0], [0.9, 0.0]]), np.array([[0.5, 0.0], [1.3, 0.0]]), 1.0)
    assert dict(zip(rows.tolist(), cols.tolist())) == {0: 0, 1: 1}
