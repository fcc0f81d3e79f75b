"""Settings of the simulated camera and walker (defaults as in CONTRACT.md and the paper)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from isana.errors import UsageError
from isana.types import NS_PER_S, Intrinsics

__all__ = ["PoseDrift", "SimSettings"]


@dataclass(frozen=True, slots=True)
class PoseDrift:
    """Report poses in an odometry frame that differs from the map, and let it drift.

    ``map = R(theta_rad) · odom + (tx_m, ty_m)`` at the start (the transform ``isana align``
    recovers from control points); then the odometry's heading drifts by
    ``yaw_drift_deg_per_min`` and its distances are scaled by ``scale``.
    """

    theta_rad: float = 0.0
    tx_m: float = 0.0
    ty_m: float = 0.0
    yaw_drift_deg_per_min: float = 0.0
    scale: float = 1.0

    def __post_init__(self) -> None:
        values = (self.theta_rad, self.tx_m, self.ty_m, self.yaw_drift_deg_per_min, self.scale)
        if not all(math.isfinite(v) for v in values):
            raise UsageError("pose drift: every value must be finite")
        if self.scale <= 0:
            raise UsageError(f"pose drift: scale {self.scale} must be positive")


@dataclass(frozen=True, slots=True)
class SimSettings:
    """The simulated depth camera (640×480 at 5 Hz), pose stream (30 Hz) and walker."""

    width_px: int = 640
    height_px: int = 480
    fx: float = 525.0
    fy: float = 525.0
    cx: float = 319.5
    cy: float = 239.5
    depth_rate_hz: float = 5.0
    pose_rate_hz: float = 30.0
    camera_height_m: float = 1.2
    #: camera pitched toward the floor; reported as ``Pose.pitch_rad`` > 0 (ROS: positive pitch looks down)
    tilt_down_deg: float = 10.0
    wall_height_m: float = 2.6
    furniture_height_m: float = 0.75
    ceiling: bool = True
    min_range_m: float = 0.2
    max_range_m: float = 8.0
    walk_speed_mps: float = 1.0
    turn_rate_deg_s: float = 180.0
    step_m: float = 0.7
    turn_deg: float = 15.0
    walker_radius_m: float = 0.2
    azimuth_step_deg: float = 0.1
    drift: PoseDrift | None = field(default=None)
    #: scene obstacles stop the walker (a bump) as walls do; off by default so a guided walk cannot stall
    obstacles_block: bool = False
    #: depth noise: standard deviation ``depth_noise_m_per_m2 · z²`` (Kinect-like sensors: about 0.0012)
    depth_noise_m_per_m2: float = 0.0
    #: share of valid pixels that randomly give no return
    dropout_fraction: float = 0.0
    #: seed of the (deterministic) noise; frame ``i`` draws from ``(noise_seed, i)``
    noise_seed: int = 0

    def __post_init__(self) -> None:
        if self.width_px < 8 or self.height_px < 8:
            raise UsageError(f"simulator: image {self.width_px}×{self.height_px} is too small (at least 8×8)")
        positive = {
            "fx": self.fx,
            "fy": self.fy,
            "depth_rate_hz": self.depth_rate_hz,
            "pose_rate_hz": self.pose_rate_hz,
            "camera_height_m": self.camera_height_m,
            "wall_height_m": self.wall_height_m,
            "max_range_m": self.max_range_m,
            "walk_speed_mps": self.walk_speed_mps,
            "turn_rate_deg_s": self.turn_rate_deg_s,
            "step_m": self.step_m,
            "turn_deg": self.turn_deg,
            "azimuth_step_deg": self.azimuth_step_deg,
            "walker_radius_m": self.walker_radius_m,
        }
        for name, value in positive.items():
            if not (math.isfinite(value) and value > 0):
                raise UsageError(f"simulator setting {name}={value}: must be a positive number")
        if self.depth_rate_hz > self.pose_rate_hz:
            raise UsageError(
                f"simulator: depth rate {self.depth_rate_hz} Hz exceeds the pose rate "
                f"{self.pose_rate_hz} Hz; depth is attached to pose frames"
            )
        if not (math.isfinite(self.depth_noise_m_per_m2) and self.depth_noise_m_per_m2 >= 0):
            raise UsageError(f"simulator: depth noise {self.depth_noise_m_per_m2} must be a number ≥ 0")
        if not 0.0 <= self.dropout_fraction < 1.0:
            raise UsageError(f"simulator: dropout fraction {self.dropout_fraction} must be in [0, 1)")
        if not -80.0 <= self.tilt_down_deg <= 80.0:
            raise UsageError(f"simulator: tilt {self.tilt_down_deg}° is outside -80°..80°")
        if self.camera_height_m >= self.wall_height_m:
            raise UsageError(
                f"simulator: camera height {self.camera_height_m} m must be below the wall height "
                f"{self.wall_height_m} m"
            )

    @property
    def intrinsics(self) -> Intrinsics:
        """The pinhole intrinsics of the simulated camera."""
        return Intrinsics(self.width_px, self.height_px, self.fx, self.fy, self.cx, self.cy)

    @property
    def depth_every(self) -> int:
        """Depth is attached to every n-th pose frame (6 at 30 Hz pose, 5 Hz depth)."""
        return max(1, round(self.pose_rate_hz / self.depth_rate_hz))

    @property
    def pose_period_s(self) -> float:
        """Simulated time between frames."""
        return 1.0 / self.pose_rate_hz

    def stamp_of_frame(self, index: int, start_ns: int = 0) -> int:
        """Stamp of the ``index``-th frame, exact integer nanoseconds (no accumulated rounding)."""
        return start_ns + round(index * NS_PER_S / self.pose_rate_hz)

    @property
    def tilt_down_rad(self) -> float:
        """The camera tilt in radians, positive toward the floor."""
        return math.radians(self.tilt_down_deg)
