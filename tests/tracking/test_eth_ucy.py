"""The issue's numbers on real pedestrians (ETH / UCY ground truth, noisy thinned detections)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from isana.tracking.evaluation import FrameTracks, FrameTruth, score_tracks
from isana.tracking.tracker import Tracker
from isana.types import ns_from_s

SEQUENCES = ["ETH__seq_eth", "ETH__seq_hotel", "UCY__zara01", "UCY__zara02"]


def _run(path: Path, seed: int) -> tuple[list[FrameTruth], list[FrameTracks], float]:
    """Truth per frame, the tracker's output per frame, and the raw detections' RMSE."""
    a = np.loadtxt(path)
    frames = np.unique(a[:, 0])
    step = float(np.median(np.diff(frames)))
    rng = np.random.default_rng(seed)
    tracker = Tracker()
    truth, out, sq, n = [], [], 0.0, 0
    t_frame = frames[0]
    for f in frames:
        while f - t_frame > 1.5 * step:  # frames nobody was annotated in: empty detections
            t_frame += step
            truth.append(FrameTruth(np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros((0, 2))))
            out.append(_arrays(tracker.update([], ns_from_s((t_frame - frames[0]) / step * 0.4))))
        t_frame = f
        rows = a[a[:, 0] == f]
        xy = rows[:, [2, 4]]
        truth.append(FrameTruth(rows[:, 1].astype(np.int64), xy, rows[:, [5, 7]]))
        keep = rng.random(len(rows)) >= 0.10
        det = xy[keep] + rng.normal(0.0, 0.15, (int(keep.sum()), 2))
        sq += float(np.sum((det - xy[keep]) ** 2))
        n += len(det)
        dets = [(x, y, 0.5, 0.4) for x, y in det.tolist()]
        out.append(_arrays(tracker.update(dets, ns_from_s((f - frames[0]) / step * 0.4))))
    return truth, out, math.sqrt(sq / n)


def _arrays(tracks) -> FrameTracks:
    return FrameTracks(
        np.array([t.track_id for t in tracks], np.int64),
        np.array([t.confirmed for t in tracks], bool),
        np.array([(t.x_m, t.y_m) for t in tracks]).reshape(-1, 2),
        np.array([(t.vx_mps, t.vy_mps) for t in tracks]).reshape(-1, 2),
    )


@pytest.fixture(scope="module")
def scores(shared_data: Path) -> dict:
    result = {}
    for i, name in enumerate(SEQUENCES):
        truth, out, raw = _run(shared_data / "trajectories" / f"{name}__obsmat.txt", seed=100 + i)
        result[name] = (score_tracks(truth, out, gate_m=1.0), raw)
    return result


@pytest.mark.parametrize("name", SEQUENCES)
def test_tracks_cover_real_pedestrians_and_beat_the_raw_detections(scores: dict, name: str) -> None:
    s, raw = scores[name]
    assert s.coverage >= 0.97
    assert s.position_rmse_m <= 0.93 * raw
    assert s.velocity_rmse_mps <= 0.45


def test_identity_switches_average_under_the_issue_bound(scores: dict) -> None:
    per_pedestrian = [s.id_switches_per_pedestrian for s, _ in scores.values()]
    assert np.mean(per_pedestrian) <= 0.8
