"""Scoring printed tracks against ground-truth trajectories (pure; used by tests and benchmarks).

Per frame, truth points and tracks are matched one-to-one by optimal assignment on the centre
distance, accepting pairs closer than ``gate_m``. Over a sequence:

* coverage: matched truth points / all truth points (any printed track, tentative included);
* position and velocity RMSE: over matches whose track is confirmed (2-D errors);
* identity switches: per truth id, how often its matched track id differs from the id it was last
  matched to (a gap without a match does not count by itself; re-appearing under a new id does).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["FrameTracks", "FrameTruth", "TrackingScores", "match_frame", "score_tracks"]


@dataclass(frozen=True, slots=True, eq=False)
class FrameTruth:
    """Ground truth at one frame: ids (n,), positions (n, 2) in m, velocities (n, 2) in m/s."""

    ids: np.ndarray
    xy_m: np.ndarray
    v_mps: np.ndarray


@dataclass(frozen=True, slots=True, eq=False)
class FrameTracks:
    """Printed tracks at one frame: ids (k,), confirmed (k,), positions (k, 2), velocities (k, 2)."""

    ids: np.ndarray
    confirmed: np.ndarray
    xy_m: np.ndarray
    v_mps: np.ndarray


@dataclass(frozen=True, slots=True)
class TrackingScores:
    """How well tracks followed the truth over a sequence."""

    truth_points: int
    pedestrians: int
    matched: int
    matched_confirmed: int
    coverage: float
    position_rmse_m: float
    velocity_rmse_mps: float
    id_switches: int

    @property
    def id_switches_per_pedestrian(self) -> float:
        """Identity switches divided by the number of truth ids."""
        return self.id_switches / self.pedestrians if self.pedestrians else 0.0


def match_frame(
    truth_xy_m: np.ndarray, track_xy_m: np.ndarray, gate_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """(truth rows, track rows) of the optimal one-to-one matching within ``gate_m``."""
    empty = np.zeros(0, dtype=np.int64)
    if not len(truth_xy_m) or not len(track_xy_m):
        return empty, empty
    d = np.linalg.norm(truth_xy_m[:, None, :] - track_xy_m[None, :, :], axis=2)
    cost = np.where(d <= gate_m, d, 1.0e6)
    rows, cols = linear_sum_assignment(cost)
    good = d[rows, cols] <= gate_m
    return rows[good].astype(np.int64), cols[good].astype(np.int64)


def score_tracks(
    truth: Iterable[FrameTruth], tracks: Iterable[FrameTracks], gate_m: float = 1.0
) -> TrackingScores:
    """Coverage, confirmed-track RMSEs and identity switches of ``tracks`` against ``truth``."""
    total = matched = matched_confirmed = switches = 0
    pos_sq = vel_sq = 0.0
    last_track: dict[int, int] = {}
    truth_ids: set[int] = set()
    for gt, tr in zip(truth, tracks, strict=True):
        total += len(gt.ids)
        truth_ids.update(gt.ids.tolist())
        rows, cols = match_frame(gt.xy_m, tr.xy_m, gate_m)
        matched += len(rows)
        for truth_id, track_id in zip(gt.ids[rows].tolist(), tr.ids[cols].tolist()):
            previous = last_track.get(truth_id)
            if previous is not None and previous != track_id:
                switches += 1
            last_track[truth_id] = track_id
        conf = tr.confirmed[cols]
        if conf.any():
            r, c = rows[conf], cols[conf]
            matched_confirmed += len(r)
            pos_sq += float(np.sum((gt.xy_m[r] - tr.xy_m[c]) ** 2))
            vel_sq += float(np.sum((gt.v_mps[r] - tr.v_mps[c]) ** 2))
    return TrackingScores(
        truth_points=total,
        pedestrians=len(truth_ids),
        matched=matched,
        matched_confirmed=matched_confirmed,
        coverage=matched / total if total else 0.0,
        position_rmse_m=math.sqrt(pos_sq / matched_confirmed) if matched_confirmed else math.nan,
        velocity_rmse_mps=math.sqrt(vel_sq / matched_confirmed) if matched_confirmed else math.nan,
        id_switches=switches,
    )
