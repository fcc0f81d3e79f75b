"""The simulator as a frame source: the walker's pose at 30 Hz, a rendered depth image every 6th frame.

The integrator's loop calls :meth:`SimulatorSource.next_frame`, runs the engine, then steers the
walker (``walker.apply(key)`` or ``walker.follow(x, y, dt)``) before the next frame. Everything is
deterministic: the same map, scene, settings and steering give the same frames.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from isana.errors import UsageError
from isana.geometry import wrap_angle_rad
from isana.io.sources.base import SourceStats
from isana.mapping.model import SemanticMap
from isana.sim.render import DepthRenderer
from isana.sim.scene import Scene, SceneBox
from isana.sim.settings import SimSettings
from isana.sim.walker import Walker
from isana.types import DepthFrame, Frame, Pose

__all__ = ["SimulatorSource"]


class SimulatorSource:
    """Frames of a simulated walk through ``smap`` with the obstacles of ``scene``."""

    def __init__(
        self,
        smap: SemanticMap,
        scene: Scene | None,
        walker: Walker,
        settings: SimSettings | None = None,
        start_ns: int = 0,
        *,
        duration_s: float | None = None,
    ) -> None:
        self.smap = smap
        self.scene = scene if scene is not None else Scene()
        self.settings = settings if settings is not None else SimSettings()
        self.start_ns = int(start_ns)
        self.duration_s = duration_s
        self.stats = SourceStats()
        self.renderer = DepthRenderer(self.settings)
        self._walker = walker
        self._index = 0
        self._closed = False
        self._last_reported: tuple[Pose, Pose] | None = None
        drift = self.settings.drift
        self._odom: list[float] | None = None
        if drift is not None:
            # odometry frame: map = R(theta)·odom + t, so odom = R(-theta)·(map - t)
            c, s = math.cos(drift.theta_rad), math.sin(drift.theta_rad)
            mx, my = walker.x_m - drift.tx_m, walker.y_m - drift.ty_m
            self._odom = [c * mx + s * my, -s * mx + c * my, wrap_angle_rad(walker.yaw_rad - drift.theta_rad)]
            self._last_true = (walker.x_m, walker.y_m, walker.yaw_rad, walker.level)
        if walker.level not in smap.level_numbers:
            raise UsageError(
                f"simulator: the walker is on level {walker.level}, which the map does not have "
                f"(levels {list(smap.level_numbers)})"
            )

    @property
    def walker(self) -> Walker:
        """The simulated trainee, steered between frames."""
        return self._walker

    @property
    def frame_index(self) -> int:
        """How many frames have been produced."""
        return self._index

    def next_stamp_ns(self) -> int:
        """The stamp the next frame will carry."""
        return self.settings.stamp_of_frame(self._index, self.start_ns)

    def scene_obstacles_at(self, stamp_ns: int) -> tuple[SceneBox, ...]:
        """The scene's obstacles on the walker's level at ``stamp_ns`` (truth, map frame)."""
        return self.scene.obstacles_at(stamp_ns, level=self._walker.level, start_ns=self.start_ns)

    def true_pose(self, stamp_ns: int = 0) -> Pose:
        """The walker's pose in the map frame, with the camera's pitch."""
        return self._walker.pose(stamp_ns, pitch_rad=self.settings.tilt_down_rad)

    def control_point(self) -> tuple[float, float, float, float]:
        """``(x_src, y_src, x_map, y_map)`` where the walker stood at the last frame: a row of an
        ``isana align`` control-point CSV (source = the reported, possibly drifting, odometry frame)."""
        if self._last_reported is None:
            raise UsageError("simulator: no frame yet; call next_frame() before taking a control point")
        src, truth = self._last_reported
        return (src.x_m, src.y_m, truth.x_m, truth.y_m)

    def _reported_pose(self, stamp_ns: int) -> Pose:
        truth = self.true_pose(stamp_ns)
        drift = self.settings.drift
        if drift is None or self._odom is None:
            return truth
        lx, ly, lyaw, llevel = self._last_true
        if llevel != truth.level:
            lx, ly, lyaw = truth.x_m, truth.y_m, truth.yaw_rad  # a level change is a jump, not a walk
        # the true motion in the walker's previous body frame, replayed in the odometry frame
        dx, dy = truth.x_m - lx, truth.y_m - ly
        c, s = math.cos(lyaw), math.sin(lyaw)
        fwd, left = dx * c + dy * s, -dx * s + dy * c
        ox, oy, oyaw = self._odom
        co, so = math.cos(oyaw), math.sin(oyaw)
        ox += drift.scale * (fwd * co - left * so)
        oy += drift.scale * (fwd * so + left * co)
        dt_s = self.settings.pose_period_s if self._index > 0 else 0.0
        oyaw = wrap_angle_rad(
            oyaw
            + wrap_angle_rad(truth.yaw_rad - lyaw)
            + math.radians(drift.yaw_drift_deg_per_min) * dt_s / 60.0
        )
        self._odom = [ox, oy, oyaw]
        self._last_true = (truth.x_m, truth.y_m, truth.yaw_rad, truth.level)
        return Pose(ox, oy, oyaw, truth.level, stamp_ns, truth.roll_rad, truth.pitch_rad)

    def render_depth(self, stamp_ns: int | None = None) -> DepthFrame:
        """A depth image from the walker's current pose with the obstacles at ``stamp_ns``."""
        stamp = self.next_stamp_ns() if stamp_ns is None else stamp_ns
        w = self._walker
        depth = self.renderer.render(w.level_map, w.x_m, w.y_m, w.yaw_rad, self.scene_obstacles_at(stamp))
        s = self.settings
        if s.depth_noise_m_per_m2 > 0 or s.dropout_fraction > 0:
            depth = self._add_noise(depth)
        return DepthFrame(
            stamp_ns=stamp, depth=depth, intrinsics=self.settings.intrinsics, depth_scale_m=0.001
        )

    def _add_noise(self, depth_mm: np.ndarray) -> np.ndarray:
        """Range-dependent Gaussian noise and random dropouts, drawn from (seed, frame index)."""
        s = self.settings
        rng = np.random.default_rng([s.noise_seed, self._index])
        valid = depth_mm > 0
        z = depth_mm.astype(np.float32) / np.float32(1000.0)
        if s.depth_noise_m_per_m2 > 0:
            z += rng.standard_normal(z.shape, dtype=np.float32) * np.float32(s.depth_noise_m_per_m2) * z * z
        if s.dropout_fraction > 0:
            valid &= rng.random(z.shape, dtype=np.float32) >= s.dropout_fraction
        valid &= (z >= s.min_range_m) & (z <= s.max_range_m)
        return np.where(valid, np.rint(z * np.float32(1000.0)), 0).astype(np.uint16)

    def next_frame(self) -> Frame:
        """The frame at the next pose period: the walker's pose, with depth on every 6th frame."""
        if self._closed:
            raise UsageError("simulator: the source is closed")
        stamp = self.next_stamp_ns()
        depth = self.render_depth(stamp) if self._index % self.settings.depth_every == 0 else None
        frame = Frame(stamp_ns=stamp, depth=depth, pose=self._reported_pose(stamp))
        assert frame.pose is not None
        self._last_reported = (frame.pose, self.true_pose(stamp))
        if self.settings.obstacles_block:
            self._walker.blockers = self.scene_obstacles_at(stamp)
        self._index += 1
        self.stats.count_frame(frame)
        return frame

    def __iter__(self) -> Iterator[Frame]:
        """Frames until ``duration_s`` (forever when None); steer the walker between them."""
        while not self._closed:
            if self.duration_s is not None and (self.next_stamp_ns() - self.start_ns) > self.duration_s * 1e9:
                return
            yield self.next_frame()

    def describe(self) -> str:
        """What is simulated, in one line."""
        s = self.settings
        drift = ""
        if s.drift is not None:
            d = s.drift
            drift = (
                f"; poses in an odometry frame (θ={math.degrees(d.theta_rad):.1f}°, t=({d.tx_m:.2f}, "
                f"{d.ty_m:.2f}) m, drift {d.yaw_drift_deg_per_min:g}°/min, scale {d.scale:g})"
            )
        name = self.smap.name or "map"
        return (
            f"simulator on {name}: {s.width_px}×{s.height_px} depth at {s.depth_rate_hz:g} Hz, pose at "
            f"{s.pose_rate_hz:g} Hz, camera {s.camera_height_m:g} m high tilted {s.tilt_down_deg:g}° down, "
            f"walls {s.wall_height_m:g} m, {len(self.scene.obstacles)} scripted obstacles{drift}"
        )

    def close(self) -> None:
        """Stop producing frames; safe to call twice."""
        self._closed = True
