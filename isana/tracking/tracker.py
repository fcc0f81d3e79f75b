"""Multi-obstacle tracking: association, track lifecycle and prediction around the TSM-KF.

Each :meth:`Tracker.update` takes the detections of one frame, ``(x_m, y_m, width_m, length_m)``
in a fixed world frame (the map frame in the pipeline), and its stamp:

1. every live track is predicted to the stamp (Δt from the previous stamp, eq. (10));
2. association: a detection may go to a track only inside both gates, the Mahalanobis gate on the
   position innovation (``d² ≤ gate_chi2`` with the innovation covariance ``Σ̂_pp + R_pp``) and
   the metric gate (centre distance ≤ ``gate_distance_m``, so a long-coasting track with a wide
   covariance cannot grab a far detection). When every gated pair is alone in its row and column
   of the gate matrix, each is the unambiguous nearest neighbour of the paper's section 7.2 and the
   pairs are taken as they are; otherwise the frame is solved optimally
   (``scipy.optimize.linear_sum_assignment``) on the negative log-likelihood ``d² + ln det S``,
   maximising the number of gated pairs first (it keeps every unambiguous pair);
3. matched tracks are corrected (eqs. (13), (16)); the others coast on their prediction;
4. lifecycle: a track is *tentative* until ``confirm_hits`` detections, then *confirmed*. A
   tentative track is deleted after more than ``max_misses_tentative`` consecutive misses, a
   confirmed one after more than ``max_misses_confirmed``. Every unmatched detection starts a
   tentative track with a fresh id (ids only grow, never reused) while fewer than ``max_tracks``
   are live; at the cap a coasting track (most misses first) makes room, else the birth is refused.

Same input, same output: no randomness, no clock, ties broken by array order.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from isana.errors import UsageError
from isana.tracking import kalman
from isana.tracking.kalman import KalmanSettings
from isana.tracking.prediction import PredictedTrack
from isana.types import NS_PER_S, Track

__all__ = ["Tracker", "TrackerSettings"]

_FORBIDDEN = 1.0e9
_EMPTY = np.zeros(0, dtype=np.int64)
_EMPTY.setflags(write=False)


@dataclass(frozen=True, slots=True)
class TrackerSettings:
    """How tracks are associated, confirmed and let go; defaults tuned on ETH/UCY pedestrians.

    ``kalman``: the filter's noise (:class:`~isana.tracking.kalman.KalmanSettings`).
    ``gate_chi2``: Mahalanobis² gate on the 2-D position innovation (20 ≈ 4.5 σ; χ²₂ at 99.995 %:
    wide, because a walking person turns harder than the smooth constant-velocity model expects).
    ``gate_distance_m``: metric gate on the centre distance, metres.
    ``confirm_hits``: detections needed before a track is reported ``confirmed``.
    ``max_misses_tentative`` / ``max_misses_confirmed``: consecutive missed frames a tentative /
    confirmed track coasts through before it is deleted.
    ``max_tracks``: hard cap on live tracks (bounded memory and time in hour-long sessions).
    ``max_step_s``: a prediction longer than this (a gap between frames, or :meth:`Tracker.predict`
    at a horizon) is taken in equal sub-steps no longer than it, so the white-acceleration noise
    accumulates as it would frame by frame instead of as one constant acceleration over the gap.
    """

    kalman: KalmanSettings = field(default_factory=KalmanSettings)
    gate_chi2: float = 20.0
    gate_distance_m: float = 1.5
    confirm_hits: int = 3
    max_misses_tentative: int = 2
    max_misses_confirmed: int = 4
    max_tracks: int = 100
    max_step_s: float = 0.5

    def __post_init__(self) -> None:
        for name in ("gate_chi2", "gate_distance_m", "max_step_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise UsageError(f"TrackerSettings.{name}={value!r}: must be a finite number > 0")
        if self.confirm_hits < 1:
            raise UsageError(f"TrackerSettings.confirm_hits={self.confirm_hits!r}: must be at least 1")
        for name in ("max_misses_tentative", "max_misses_confirmed"):
            if getattr(self, name) < 0:
                raise UsageError(f"TrackerSettings.{name}={getattr(self, name)!r}: must be 0 or more")
        if self.max_tracks < 1:
            raise UsageError(f"TrackerSettings.max_tracks={self.max_tracks!r}: must be at least 1")


class Tracker:
    """Live obstacle tracks from successive frames of detections (one TSM-KF per track, batched)."""

    def __init__(self, settings: TrackerSettings | None = None) -> None:
        self.settings = settings or TrackerSettings()
        self.reset()

    def reset(self) -> None:
        """Forget every track and the last stamp; ids start again at 1."""
        self._X = np.zeros((0, 2, 4))  # bank state: [values, rates] (see kalman's bank form)
        self._V = np.zeros((0, 3, 4))  # bank covariance: var(value), cov(value, rate), var(rate)
        self._ids = np.zeros(0, dtype=np.int64)
        self._hits = np.zeros(0, dtype=np.int64)
        self._misses = np.zeros(0, dtype=np.int64)
        self._confirmed = np.zeros(0, dtype=bool)
        self._next_id = 1
        self._stamp_ns: int | None = None
        self._tracks: tuple[Track, ...] = ()

    @property
    def tracks(self) -> tuple[Track, ...]:
        """Every live track after the last update (tentative and coasting ones too), by id."""
        return self._tracks

    @property
    def stamp_ns(self) -> int | None:
        """Stamp of the last update, or None before the first."""
        return self._stamp_ns

    def copy(self) -> Tracker:
        """An independent tracker in the same state (for what-if prediction or snapshots)."""
        other = Tracker(self.settings)
        other._X, other._V = self._X.copy(), self._V.copy()
        other._ids, other._hits = self._ids.copy(), self._hits.copy()
        other._misses, other._confirmed = self._misses.copy(), self._confirmed.copy()
        other._next_id, other._stamp_ns, other._tracks = self._next_id, self._stamp_ns, self._tracks
        return other

    def update(
        self, detections: Sequence[tuple[float, float, float, float]], stamp_ns: int, *,
        noise_m: Sequence[float] | None = None,
    ) -> tuple[Track, ...]:
        """Advance to ``stamp_ns`` with one frame's detections ``(x_m, y_m, width_m, length_m)``.

        ``noise_m``: optional per-detection standard deviation (metres) of the centre and size,
        e.g. from :func:`isana.tracking.noise.measurement_sigma_m` (depth noise grows with the
        square of the range; a box cut by the image edge has an unknown centre); the settings'
        ``position_m``/``size_m`` otherwise. Returns every live track after the update, ordered
        by id. Raises UsageError for non-finite values, negative sizes or a stamp earlier than
        the previous one.
        """
        Z = self._validated(detections)
        R = self._variances(noise_m, len(Z))
        stamp_ns = int(stamp_ns)
        if self._stamp_ns is not None and stamp_ns < self._stamp_ns:
            raise UsageError(
                f"detections at stamp {stamp_ns} ns come before the previous frame's {self._stamp_ns} ns; "
                "feed frames in time order"
            )
        ks = self.settings.kalman
        if self._ids.size and self._stamp_ns is not None and stamp_ns > self._stamp_ns:
            dt_s = (stamp_ns - self._stamp_ns) / NS_PER_S
            self._X, self._V = self._propagated(self._X, self._V, dt_s)
        self._stamp_ns = stamp_ns

        rows, cols = self._associate(Z, R)
        informative = np.isfinite(R[cols, 0])  # an infinite R (a box cut by the view) moves nothing
        if informative.any():
            r_, c_ = rows[informative], cols[informative]
            self._X[r_], self._V[r_] = kalman.bank_correct(self._X[r_], self._V[r_], Z[c_], ks, R[c_])
        self._hits[rows] += 1
        self._misses += 1
        self._misses[rows] = 0
        self._confirmed |= self._hits >= self.settings.confirm_hits
        allowed = np.where(
            self._confirmed, self.settings.max_misses_confirmed, self.settings.max_misses_tentative
        )
        self._keep(self._misses <= allowed)

        if len(cols) < len(Z):
            unmatched = np.ones(len(Z), dtype=bool)
            unmatched[cols] = False
            self._give_birth(Z[unmatched], R[unmatched])
        self._tracks = self._snapshot()
        return self._tracks

    def predict(self, horizon_s: float) -> tuple[PredictedTrack, ...]:
        """Every live track propagated ``horizon_s`` seconds past the last update (position + covariance)."""
        if not (math.isfinite(horizon_s) and horizon_s >= 0.0):
            raise UsageError(f"prediction horizon {horizon_s!r} s: must be a finite number >= 0")
        if not self._ids.size:
            return ()
        X, V = self._propagated(self._X, self._V, float(horizon_s))
        stamp_ns = (self._stamp_ns or 0) + round(horizon_s * NS_PER_S)
        h = float(horizon_s)
        return tuple(
            PredictedTrack(
                track_id=tid, confirmed=conf, horizon_s=h, x_m=px, y_m=py, vx_mps=vx, vy_mps=vy,
                width_m=max(sx, 0.0), length_m=max(sy, 0.0),
                var_x_m2=var_x, cov_xy_m2=0.0, var_y_m2=var_y, stamp_ns=stamp_ns,
            )
            for tid, conf, (px, py, sx, sy), (vx, vy, _, _), (var_x, var_y, _, _) in zip(
                self._ids.tolist(), self._confirmed.tolist(), X[:, 0].tolist(), X[:, 1].tolist(),
                V[:, 0].tolist(),
            )
        )

    def tracks_crossing(
        self,
        route_xy: Sequence[tuple[float, float]],
        horizon_s: float = 3.0,
        *,
        step_s: float = 0.25,
        confidence: float = 0.95,
        margin_m: float = 0.3,
        confirmed_only: bool = True,
    ) -> tuple[int, ...]:
        """Ids of tracks whose predicted ellipse touches the route now or within ``horizon_s``.

        The route is map points in order (e.g. the waypoints ahead); predictions are taken every
        ``step_s`` from 0 to ``horizon_s``; ``margin_m`` grows each ellipse by the walker's and the
        obstacle's clearance. A lower ``confidence`` gives tighter ellipses (fewer, surer alarms).
        """
        if not (math.isfinite(step_s) and step_s > 0.0):
            raise UsageError(f"crossing step {step_s!r} s: must be a finite number > 0")
        n = max(0, math.floor(horizon_s / step_s + 1e-9))
        horizons = [k * step_s for k in range(n + 1)]
        if horizons[-1] < horizon_s:
            horizons.append(horizon_s)
        hit: set[int] = set()
        for h in horizons:
            for p in self.predict(h):
                if p.track_id in hit or (confirmed_only and not p.confirmed):
                    continue
                if p.intersects_polyline(route_xy, confidence, margin_m):
                    hit.add(p.track_id)
        return tuple(sorted(hit))

    def covariance(self, track_id: int) -> np.ndarray:
        """The 8×8 state covariance Σ of one live track (a copy); KeyError when it is not live."""
        where = np.flatnonzero(self._ids == track_id)
        if not where.size:
            raise KeyError(f"no live track with id {track_id}")
        P: np.ndarray = kalman.state_from_bank(self._X[where], self._V[where])[1][0]
        return P

    # -- internals -------------------------------------------------------------------------

    def _propagated(self, x: np.ndarray, P: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        steps = max(1, math.ceil(dt_s / self.settings.max_step_s - 1e-9))
        return kalman.bank_predict(x, P, dt_s, self.settings.kalman, steps=steps)

    @staticmethod
    def _validated(detections: Sequence[tuple[float, float, float, float]]) -> np.ndarray:
        Z = np.asarray(detections, dtype=float)
        if Z.size == 0:
            return np.zeros((0, kalman.MEASUREMENT_SIZE))
        if Z.ndim != 2 or Z.shape[1] != kalman.MEASUREMENT_SIZE:
            raise UsageError(
                f"detections of shape {Z.shape}: expected (x_m, y_m, width_m, length_m) per detection"
            )
        if not np.isfinite(Z).all():
            raise UsageError("detections hold a non-finite number (NaN or infinity); drop those detections")
        if (Z[:, 2:] < 0.0).any():
            raise UsageError("a detection has a negative width_m or length_m; sizes must be >= 0")
        return Z

    def _variances(self, noise_m: Sequence[float] | None, n: int) -> np.ndarray:
        """Per-detection R diagonals (n, 4): the settings', or from ``noise_m`` (never below them)."""
        ks = self.settings.kalman
        base = np.array([ks.position_m ** 2] * 2 + [ks.size_m ** 2] * 2)
        if noise_m is None:
            return np.broadcast_to(base, (n, 4)).copy()
        sigma = np.asarray(noise_m, dtype=float).reshape(-1)
        if sigma.shape != (n,) or np.isnan(sigma).any() or (sigma < 0).any():
            raise UsageError(f"noise_m: expected {n} standard deviations >= 0 (inf = no position), "
                             "one per detection")
        return np.maximum(base[None, :], (sigma * sigma)[:, None])

    def _associate(self, Z: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(track rows, detection columns) of the accepted pairs."""
        if not self._ids.size or not len(Z):
            return _EMPTY, _EMPTY
        # innovation covariance of (px, py): Σ̂ has no x–y cross term in this model (see kalman)
        # A detection without a known centre (infinite R) is gated as if it had the settings' R.
        R_gate = np.where(np.isfinite(R[:, :2]), R[:, :2], self.settings.kalman.position_m ** 2)
        S = self._V[:, None, 0, :2] + R_gate[None, :, :]  # (N, M, 2)
        d = Z[None, :, :2] - self._X[:, None, 0, :2]  # (N, M, 2)
        dd = d * d
        d2 = (dd / S).sum(axis=2)
        ok = (d2 <= self.settings.gate_chi2) & (dd.sum(axis=2) <= self.settings.gate_distance_m ** 2)
        rows, cols = np.nonzero(ok)
        n = len(rows)
        if n <= 1:
            return rows, cols
        row_set, col_set = set(rows.tolist()), set(cols.tolist())
        if len(row_set) == n and len(col_set) == n:
            return rows, cols  # unambiguous: every gated pair is the other's only candidate
        rr = np.array(sorted(row_set))
        cc = np.array(sorted(col_set))
        cost = np.where(ok, d2 + np.log(S[..., 0] * S[..., 1]), _FORBIDDEN)[rr][:, cc]
        from scipy.optimize import linear_sum_assignment  # ~0.14 s to import: only when needed

        sr, sc = linear_sum_assignment(cost)
        good = cost[sr, sc] < _FORBIDDEN
        return rr[sr[good]], cc[sc[good]]

    def _keep(self, keep: np.ndarray) -> None:
        if keep.all():
            return
        self._X, self._V = self._X[keep], self._V[keep]
        self._ids, self._hits = self._ids[keep], self._hits[keep]
        self._misses, self._confirmed = self._misses[keep], self._confirmed[keep]

    def _give_birth(self, Z: np.ndarray, R: np.ndarray) -> None:
        if not len(Z):
            return
        room = self.settings.max_tracks - self._ids.size
        if room < len(Z):
            coasting = np.flatnonzero(self._misses > 0)
            if coasting.size:
                # most misses first, tentative before confirmed, older id first on ties
                order = np.lexsort((self._ids[coasting], self._confirmed[coasting], -self._misses[coasting]))
                evict = coasting[order[: len(Z) - room]]
                keep = np.ones(self._ids.size, dtype=bool)
                keep[evict] = False
                self._keep(keep)
                room = self.settings.max_tracks - self._ids.size
            Z, R = Z[:room], R[:room]
            if not len(Z):
                return
        # A track born of a box without a known centre starts with its half size as the spread.
        half2 = (np.maximum(Z[:, 2:4], 0.0) / 2) ** 2
        spread = np.maximum(np.column_stack([half2, half2]), self.settings.kalman.position_m ** 2)
        R = np.where(np.isfinite(R), R, spread)
        X0, V0 = kalman.bank_initial(Z, self.settings.kalman, R)
        n = len(Z)
        self._X = np.concatenate([self._X, X0])
        self._V = np.concatenate([self._V, V0])
        self._ids = np.concatenate([self._ids, np.arange(self._next_id, self._next_id + n, dtype=np.int64)])
        self._next_id += n
        self._hits = np.concatenate([self._hits, np.ones(n, dtype=np.int64)])
        self._misses = np.concatenate([self._misses, np.zeros(n, dtype=np.int64)])
        self._confirmed = np.concatenate([self._confirmed, np.full(n, self.settings.confirm_hits <= 1)])

    def _snapshot(self) -> tuple[Track, ...]:
        stamp_ns = self._stamp_ns or 0
        values = self._X[:, 0].copy()
        np.maximum(values[:, 2:], 0.0, out=values[:, 2:])
        return tuple(
            Track(tid, conf, px, py, vx, vy, sx, sy, stamp_ns, hits, misses)
            for tid, conf, (px, py, sx, sy), (vx, vy, _, _), hits, misses in zip(
                self._ids.tolist(), self._confirmed.tolist(), values.tolist(), self._X[:, 1].tolist(),
                self._hits.tolist(), self._misses.tolist(),
            )
        )
