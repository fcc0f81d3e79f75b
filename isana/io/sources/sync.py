"""Live depth and pose messages into frames in stamp order, through a short re-order window.

Live streams deliver depth images and poses on their own schedules (a depth image often arrives
after the poses around it). :class:`FrameSynchroniser` holds everything younger than
``latency_ns`` behind the newest stamp seen, then releases it in stamp order, each depth image with
the pose interpolated at its stamp (or the nearest within 0.1 s). Used by the live ROS 2 sources.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from isana.io.sources.base import SourceStats
from isana.types import DepthFrame, Frame, Intrinsics, Pose

__all__ = ["DEFAULT_CHAINS", "FrameSynchroniser", "TfChainTracker"]

#: poses kept for interpolation behind the newest one
_TRACK_NS = 5_000_000_000


class FrameSynchroniser:
    """Pending poses and depth images, released as frames once the re-order window has passed."""

    def __init__(
        self, stats: SourceStats, latency_ns: int, *, require_pose: Callable[[], bool] = lambda: True
    ) -> None:
        self.stats = stats
        self.latency_ns = int(latency_ns)
        self.intrinsics: Intrinsics | None = None
        self._require_pose = require_pose
        self._poses: list[Pose] = []  # pending pose frames
        self._track: list[Pose] = []  # recent poses for interpolation
        self._depth: list[tuple[int, np.ndarray, float]] = []
        self._newest_ns = 0
        self._last_out_ns: int | None = None

    def add_pose(self, pose: Pose) -> None:
        """A pose message (its own pose-only frame, and a sample for interpolation)."""
        self._poses.append(pose)
        self._track.append(pose)
        self._track = [p for p in self._track if p.stamp_ns >= pose.stamp_ns - _TRACK_NS]
        self._newest_ns = max(self._newest_ns, pose.stamp_ns)

    def add_depth(self, stamp_ns: int, depth: np.ndarray, depth_scale_m: float) -> None:
        """A decoded depth image."""
        self._depth.append((stamp_ns, depth, depth_scale_m))
        self._newest_ns = max(self._newest_ns, stamp_ns)

    def pose_at(self, stamp_ns: int) -> Pose | None:
        from isana.io.bags import MAX_POSE_GAP_NS, MAX_POSE_HOLD_NS

        track = sorted(self._track, key=lambda p: p.stamp_ns)
        before = [p for p in track if p.stamp_ns <= stamp_ns]
        after = [p for p in track if p.stamp_ns >= stamp_ns]
        if before and after:
            a, b = before[-1], after[0]
            if b.stamp_ns == a.stamp_ns:
                return Pose(a.x_m, a.y_m, a.yaw_rad, a.level, stamp_ns, a.roll_rad, a.pitch_rad)
            if b.stamp_ns - a.stamp_ns <= MAX_POSE_GAP_NS:
                w = (stamp_ns - a.stamp_ns) / (b.stamp_ns - a.stamp_ns)
                dyaw = math.atan2(math.sin(b.yaw_rad - a.yaw_rad), math.cos(b.yaw_rad - a.yaw_rad))
                return Pose(
                    a.x_m + (b.x_m - a.x_m) * w,
                    a.y_m + (b.y_m - a.y_m) * w,
                    a.yaw_rad + dyaw * w,
                    a.level,
                    stamp_ns,
                    a.roll_rad + (b.roll_rad - a.roll_rad) * w,
                    a.pitch_rad + (b.pitch_rad - a.pitch_rad) * w,
                )
        near = min(track, key=lambda p: abs(p.stamp_ns - stamp_ns), default=None)
        if near is not None and abs(near.stamp_ns - stamp_ns) <= MAX_POSE_HOLD_NS:
            return Pose(near.x_m, near.y_m, near.yaw_rad, near.level, stamp_ns, near.roll_rad, near.pitch_rad)
        return None

    def ready(self, flush: bool) -> Iterator[Frame]:
        watermark = None if flush else self._newest_ns - self.latency_ns
        items: list[tuple[int, int, Any]] = []
        keep_poses: list[Pose] = []
        keep_depth: list[tuple[int, np.ndarray, float]] = []
        for sample in self._poses:
            if watermark is None or sample.stamp_ns <= watermark:
                items.append((sample.stamp_ns, 1, sample))
            else:
                keep_poses.append(sample)
        for entry in self._depth:
            if watermark is None or entry[0] <= watermark:
                items.append((entry[0], 0, entry))
            else:
                keep_depth.append(entry)
        self._poses, self._depth = keep_poses, keep_depth
        items.sort(key=lambda it: (it[0], it[1]))
        i = 0
        while i < len(items):
            stamp, kind, payload = items[i]
            if self._last_out_ns is not None and stamp <= self._last_out_ns:
                self.stats.skip("arrived too late for stamp order", f"t={stamp / 1e9:.3f} s")
                i += 1
                continue
            if kind == 0:
                _, depth, scale = payload
                wants_pose = self._require_pose()
                pose = self.pose_at(stamp) if wants_pose else None
                if wants_pose and pose is None:
                    self.stats.skip("depth frame without a pose", f"t={stamp / 1e9:.3f} s")
                    i += 1
                    continue
                if i + 1 < len(items) and items[i + 1][0] == stamp and items[i + 1][1] == 1:
                    pose = items[i + 1][2]
                    i += 1
                if self.intrinsics is None:
                    self.stats.skip("depth before any camera_info", f"t={stamp / 1e9:.3f} s")
                    i += 1
                    continue
                intr = self.intrinsics
                if (intr.width_px, intr.height_px) != (depth.shape[1], depth.shape[0]):
                    sx, sy = depth.shape[1] / intr.width_px, depth.shape[0] / intr.height_px
                    intr = Intrinsics(
                        depth.shape[1], depth.shape[0], intr.fx * sx, intr.fy * sy, intr.cx * sx, intr.cy * sy
                    )
                frame = Frame(stamp, depth=DepthFrame(stamp, depth, intr, scale), pose=pose)
            else:
                frame = Frame(stamp, pose=payload)
            self._last_out_ns = stamp
            self.stats.count_frame(frame)
            yield frame
            i += 1


#: chains tried, best first, when a live source was not told which frames to follow
DEFAULT_CHAINS = (
    ("map", "base_footprint"),
    ("map", "base_link"),
    ("odom", "base_footprint"),
    ("odom", "base_link"),
)
#: how much /tf time to wait for a better (map-rooted) chain before settling on a worse one
_SETTLE_NS = 1_000_000_000


class TfChainTracker:
    """Poses of a /tf chain parent → … → child from transforms as they arrive.

    Each transform of the chain's moving link nearest the child (odom → base_link, at odometry
    rate) gives a pose, composed with the latest transform of every other link (static ones from
    /tf_static; a slow map → odom is held). Without ``frames`` the first of
    :data:`DEFAULT_CHAINS` that the transforms join is used (a map-rooted chain is preferred for
    the first second of /tf).
    """

    def __init__(self, frames: tuple[str, str] | None = None) -> None:
        self.candidates = (frames,) if frames is not None else DEFAULT_CHAINS
        self.links: list[tuple[str, str]] | None = None
        self._parent_of: dict[str, str] = {}
        self._static: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]] = {}
        self._latest: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]] = {}
        self._first_ns: int | None = None

    @property
    def label(self) -> str:
        """The chain followed, as ``map→odom→base_link`` (or what is wanted until it is joined)."""
        if self.links:
            return "→".join([self.links[0][0], *(c for _, c in self.links)])
        return " or ".join(f"{p}→…→{c}" for p, c in self.candidates)

    def _chain(self, parent: str, child: str) -> list[tuple[str, str]] | None:
        links, node, seen = [], child, {child}
        while node != parent:
            up = self._parent_of.get(node)
            if up is None or up in seen:
                return None
            links.append((up, node))
            seen.add(up)
            node = up
        return links[::-1]

    def _resolve(self, stamp_ns: int) -> None:
        """Settle on the best candidate the transforms join (a worse one only after a second of /tf)."""
        settled = self._first_ns is not None and stamp_ns - self._first_ns >= _SETTLE_NS
        for rank, (parent, child) in enumerate(self.candidates):
            links = self._chain(parent, child)
            if links and any(link not in self._static for link in links):
                if rank == 0 or settled:
                    self.links = links
                return

    def add(
        self, parent: str, child: str, stamp_ns: int, xyz: np.ndarray, quat: np.ndarray, *, static: bool
    ) -> Pose | None:
        """Take one transform; the chain's pose at ``stamp_ns`` when this transform drives it."""
        from isana.io.bags import pose_from_arrays, quat_multiply, quat_rotate

        link = (parent.lstrip("/"), child.lstrip("/"))
        self._parent_of[link[1]] = link[0]
        if static:
            self._static[link] = (xyz, quat)
            return None
        self._latest[link] = (xyz, quat)
        if self._first_ns is None:
            self._first_ns = stamp_ns
        if self.links is None:
            self._resolve(stamp_ns)
            if self.links is None:
                return None
        dynamic = [lk for lk in self.links if lk not in self._static]
        if not dynamic or link != dynamic[-1]:
            return None
        pos = np.zeros(3)
        rot = np.array([0.0, 0.0, 0.0, 1.0])
        for lk in self.links:
            value = self._static.get(lk) or self._latest.get(lk)
            if value is None:
                return None  # a link not seen yet (AMCL's map → odom before localisation)
            pos = pos + quat_rotate(rot, value[0])
            rot = quat_multiply(rot, value[1])
        return pose_from_arrays(
            pos, rot / np.linalg.norm(rot), stamp_ns, self.links[0][0], self.links[-1][1]
        )
