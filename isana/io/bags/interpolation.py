"""Pose tracks: one pose stream sorted by stamp and sampled at depth stamps (linear position,
nlerp rotation), within a gap and a hold limit."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import overload

import numpy as np

from isana.io.bags.messages import _Q_OPTICAL_FROM_BODY, _level_of_frame, _quat_multiply
from isana.io.sources.base import SourceStats
from isana.types import Pose

#: A depth frame takes the pose interpolated between poses at most this far apart ...
MAX_POSE_GAP_NS = 1_000_000_000
#: ... or the nearest pose when it is at most this far from the depth stamp.
MAX_POSE_HOLD_NS = 100_000_000
#: A slow /tf link (map -> odom) is held this long past its last transform.
MAX_TF_HOLD_NS = 2_000_000_000


# --------------------------------------------------------------------------- pose tracks


@dataclass
class _Track:
    """Poses of one stream, sorted by stamp: stamps (N,), xyz (N, 3), xyzw (N, 4)."""

    stamps: np.ndarray
    xyz: np.ndarray
    quat: np.ndarray
    frame_id: str = ""
    child: str = ""

    @property
    def size(self) -> int:
        return int(self.stamps.size)


def _make_track(
    samples: list[tuple[int, np.ndarray, np.ndarray]],
    stats: SourceStats | None,
    label: str,
    frame_id: str = "",
    child: str = "",
) -> _Track:
    """Sort samples by stamp (warning once when they were out of order) and drop duplicates."""
    if not samples:
        return _Track(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 4)), frame_id, child)
    stamps = np.array([s[0] for s in samples], dtype=np.int64)
    xyz = np.array([s[1] for s in samples], dtype=np.float64)
    quat = np.array([s[2] for s in samples], dtype=np.float64)
    return _track_of_arrays(stamps, xyz, quat, stats, label, frame_id=frame_id, child=child)


def _track_of_arrays(stamps: np.ndarray, xyz: np.ndarray, quat: np.ndarray,
                     stats: SourceStats | None, label: str, *, frame_id: str = "",
                     child: str = "") -> _Track:
    """:func:`_make_track` on arrays (N,), (N, 3), (N, 4) already built."""
    if stamps.size == 0:
        return _Track(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 4)), frame_id, child)
    if np.any(np.diff(stamps) < 0):
        order = np.argsort(stamps, kind="stable")
        stamps, xyz, quat = stamps[order], xyz[order], quat[order]
        if stats is not None:
            stats.warn(f"{label}: stamps not in order in the bag; sorted them by stamp")
    keep = np.ones(stamps.size, dtype=bool)
    keep[1:] = np.diff(stamps) > 0
    dropped = int(np.count_nonzero(~keep))
    if dropped and stats is not None:
        for _ in range(dropped):
            stats.skip("duplicate pose stamp", label)
    # keep the last of equal stamps
    last = np.ones(stamps.size, dtype=bool)
    last[:-1] = np.diff(stamps) > 0
    quat = quat[last]
    # make consecutive quaternions share a hemisphere so interpolation takes the short way
    for i in range(1, quat.shape[0]):
        if float(np.dot(quat[i - 1], quat[i])) < 0:
            quat[i] = -quat[i]
    return _Track(stamps[last], xyz[last], quat, frame_id, child)


def _sample_track(
    track: _Track, query_ns: np.ndarray, max_gap_ns: int, hold_ns: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Interpolate a track at stamps: (xyz, xyzw, ok) with linear position and nlerp rotation."""
    n = track.size
    q = np.asarray(query_ns, dtype=np.int64)
    xyz = np.zeros((q.size, 3))
    quat = np.zeros((q.size, 4))
    quat[:, 3] = 1.0
    ok = np.zeros(q.size, dtype=bool)
    if n == 0:
        return xyz, quat, ok
    hi = np.searchsorted(track.stamps, q, side="left")
    exact = (hi < n) & (track.stamps[np.minimum(hi, n - 1)] == q)
    inner = (hi > 0) & (hi < n) & ~exact
    idx = np.minimum(hi, n - 1)
    xyz[exact] = track.xyz[idx[exact]]
    quat[exact] = track.quat[idx[exact]]
    ok[exact] = True
    if np.any(inner):
        h = hi[inner]
        lo = h - 1
        t0, t1 = track.stamps[lo], track.stamps[h]
        gap_ok = (t1 - t0) <= max_gap_ns
        w = ((q[inner] - t0) / (t1 - t0))[:, None]
        p = track.xyz[lo] * (1 - w) + track.xyz[h] * w
        r = track.quat[lo] * (1 - w) + track.quat[h] * w
        r /= np.linalg.norm(r, axis=1, keepdims=True)
        sel = np.flatnonzero(inner)[gap_ok]
        xyz[sel] = p[gap_ok]
        quat[sel] = r[gap_ok]
        ok[sel] = True
    # outside the track, or inside a gap: the nearest pose when close enough
    rest = np.flatnonzero(~ok)
    if rest.size:
        near = np.clip(np.searchsorted(track.stamps, q[rest]), 0, n - 1)
        prev = np.clip(near - 1, 0, n - 1)
        d_near = np.abs(track.stamps[near] - q[rest])
        d_prev = np.abs(track.stamps[prev] - q[rest])
        best = np.where(d_prev < d_near, prev, near)
        dist = np.minimum(d_prev, d_near)
        close = dist <= hold_ns
        sel = rest[close]
        xyz[sel] = track.xyz[best[close]]
        quat[sel] = track.quat[best[close]]
        ok[sel] = True
    return xyz, quat, ok


class _TrackPoses(Sequence[Pose]):
    """Every sample of a track as a Pose, made when asked for (the vectorised form of
    :func:`_pose_from_arrays`): a long bag costs its arrays, not one object per pose."""

    def __init__(self, track: _Track) -> None:
        q = track.quat
        if track.child.endswith(("optical_frame", "_optical")):
            q = _quat_multiply(q, _Q_OPTICAL_FROM_BODY[None, :])
        x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
        self._roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
        self._pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
        self._yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        self._level = _level_of_frame(track.frame_id)
        self._track = track

    def __len__(self) -> int:
        return self._track.size

    @overload
    def __getitem__(self, i: int) -> Pose: ...

    @overload
    def __getitem__(self, i: slice) -> list[Pose]: ...

    def __getitem__(self, i: int | slice) -> Pose | list[Pose]:
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        t = self._track
        return Pose(float(t.xyz[i, 0]), float(t.xyz[i, 1]), float(self._yaw[i]), self._level,
                    int(t.stamps[i]), float(self._roll[i]), float(self._pitch[i]))


def _poses_of_track(track: _Track) -> Sequence[Pose]:
    """Every sample of a track as a Pose (lazily, see :class:`_TrackPoses`)."""
    return _TrackPoses(track)
