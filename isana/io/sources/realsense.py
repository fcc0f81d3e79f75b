"""A live Intel RealSense depth camera through ``pyrealsense2`` (``pip install 'isana[realsense]'``).

Depth (``z16``) is delivered at ``depth_rate_hz`` (5 Hz, the paper's detection rate) out of the
camera's stream; a tracking camera's pose stream (T265) or any pose callable gives the pose.
RealSense pose axes (x right, y up, z backward) are turned into the map convention (x forward,
y left, z up). Everything except talking to the device is tested with a stand-in module.
"""

from __future__ import annotations

import contextlib
import importlib
import math
from collections.abc import Callable, Iterator
from types import ModuleType
from typing import Any

import numpy as np

from isana.errors import BackendUnavailable, SensorLost
from isana.io.sources.base import SourceStats
from isana.types import DepthFrame, Frame, Intrinsics, Pose

__all__ = ["RealSenseSource", "pose_from_realsense"]


def _load_rs() -> ModuleType:
    try:
        rs = importlib.import_module("pyrealsense2")
    except ImportError:
        raise BackendUnavailable(
            "pyrealsense2 is not installed: pip install 'isana[realsense]', or use --source sim or a bag"
        ) from None
    return rs


def pose_from_realsense(translation: Any, rotation: Any, stamp_ns: int) -> Pose:
    """A planar pose from RealSense pose data (x right, y up, z backward; quaternion x, y, z, w)."""
    # map vector = (−z, −x, y) of the RealSense vector; the same change of basis for the rotation
    qx, qy, qz, qw = float(rotation.x), float(rotation.y), float(rotation.z), float(rotation.w)
    bx, by, bz = -qz, -qx, qy
    yaw = math.atan2(2 * (qw * bz + bx * by), 1 - 2 * (by * by + bz * bz))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (qw * by - bz * bx))))
    roll = math.atan2(2 * (qw * bx + by * bz), 1 - 2 * (bx * bx + by * by))
    return Pose(-float(translation.z), -float(translation.x), yaw, 0, stamp_ns, roll, pitch)


class RealSenseSource:
    """Frames from a RealSense camera: depth at ``depth_rate_hz``, pose with every frame that has one."""

    def __init__(
        self,
        *,
        width_px: int = 640,
        height_px: int = 480,
        fps: int = 30,
        depth_rate_hz: float = 5.0,
        serial: str | None = None,
        with_pose_stream: bool = False,
        pose_provider: Callable[[int], Pose | None] | None = None,
        timeout_ms: int = 2000,
        rs_module: ModuleType | Any | None = None,
    ) -> None:
        self.rs = rs_module if rs_module is not None else _load_rs()
        self.width_px, self.height_px, self.fps = width_px, height_px, fps
        self.depth_period_ns = round(1e9 / depth_rate_hz)
        self.serial = serial
        self.with_pose_stream = with_pose_stream
        self.pose_provider = pose_provider
        self.timeout_ms = timeout_ms
        self.stats = SourceStats()
        self._pipeline: Any = None
        self._intrinsics: Intrinsics | None = None
        self._depth_scale_m = 0.001
        self._last_depth_ns: int | None = None
        self._last_ns: int | None = None

    def start(self) -> None:
        """Open the camera; BackendUnavailable when none is connected."""
        rs = self.rs
        pipeline = rs.pipeline()
        config = rs.config()
        if self.serial:
            config.enable_device(self.serial)
        config.enable_stream(rs.stream.depth, self.width_px, self.height_px, rs.format.z16, self.fps)
        if self.with_pose_stream:
            config.enable_stream(rs.stream.pose)
        try:
            profile = pipeline.start(config)
        except RuntimeError as err:
            raise BackendUnavailable(
                f"no RealSense camera could be started ({err}); check the USB cable and "
                "'rs-enumerate-devices'"
            ) from None
        self._depth_scale_m = float(profile.get_device().first_depth_sensor().get_depth_scale())
        vsp = profile.get_stream(rs.stream.depth).as_video_stream_profile()
        i = vsp.get_intrinsics()
        self._intrinsics = Intrinsics(
            int(i.width), int(i.height), float(i.fx), float(i.fy), float(i.ppx), float(i.ppy)
        )
        self._pipeline = pipeline

    def describe(self) -> str:
        """What is read, in one line."""
        pose = (
            "pose stream" if self.with_pose_stream else ("pose provider" if self.pose_provider else "no pose")
        )
        return (
            f"RealSense {self.serial or 'camera'}: {self.width_px}×{self.height_px} depth, "
            f"{1e9 / self.depth_period_ns:g} Hz delivered of {self.fps} Hz, {pose}"
        )

    def __iter__(self) -> Iterator[Frame]:
        if self._pipeline is None:
            self.start()
        while self._pipeline is not None:
            try:
                frames = self._pipeline.wait_for_frames(self.timeout_ms)
            except RuntimeError as err:
                raise SensorLost(
                    f"RealSense: no frames for {self.timeout_ms / 1000:g} s ({err}); check the camera"
                ) from None
            frame = self._frame_of(frames)
            if frame is not None:
                yield frame

    def _frame_of(self, frames: Any) -> Frame | None:
        depth_frame = frames.get_depth_frame()
        pose_frame = frames.get_pose_frame() if self.with_pose_stream else None
        source = depth_frame if depth_frame else pose_frame
        if not source:
            self.stats.skip("empty frameset")
            return None
        stamp = round(float(source.get_timestamp()) * 1e6)  # milliseconds -> ns
        if self._last_ns is not None and stamp <= self._last_ns:
            self.stats.skip("stamp not after the previous frame", f"t={stamp / 1e9:.3f} s")
            return None
        pose = None
        if pose_frame:
            data = pose_frame.get_pose_data()
            pose = pose_from_realsense(data.translation, data.rotation, stamp)
        elif self.pose_provider is not None:
            pose = self.pose_provider(stamp)
        depth = None
        if depth_frame and (
            self._last_depth_ns is None
            or stamp - self._last_depth_ns >= self.depth_period_ns - self.depth_period_ns // 10
        ):
            arr = np.array(depth_frame.get_data(), dtype=np.uint16, copy=True)
            if arr.ndim != 2 or arr.size == 0:
                self.stats.skip("depth frame with no image", f"shape {arr.shape}")
            else:
                intr = self._intrinsics or Intrinsics(arr.shape[1], arr.shape[0], 1.0, 1.0, 0.0, 0.0)
                depth = DepthFrame(stamp, arr, intr, self._depth_scale_m)
                self._last_depth_ns = stamp
        if depth is None and pose is None:
            return None
        self._last_ns = stamp
        frame = Frame(stamp, depth=depth, pose=pose)
        self.stats.count_frame(frame)
        return frame

    def close(self) -> None:
        """Stop the camera; safe to call twice."""
        pipeline, self._pipeline = self._pipeline, None
        if pipeline is not None:
            with contextlib.suppress(RuntimeError):
                pipeline.stop()
