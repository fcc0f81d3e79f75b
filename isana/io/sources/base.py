"""The ``FrameSource`` protocol every source implements, and the counters it keeps.

A source yields :class:`isana.types.Frame` values in stamp order. A frame it cannot use (a
corrupt image, a depth frame without a pose) is skipped with a warning on the
``isana.io.sources`` logger and counted in :class:`SourceStats`, never raised mid-stream.
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from isana.types import Frame

__all__ = ["CAMERA_INFO_TYPE", "IMAGE_TYPE", "LOGGER", "POSE_TYPES", "FrameSource", "SourceStats"]

#: ROS 2 message types the live sources (MCAP follower, rosbridge) read
IMAGE_TYPE = "sensor_msgs/msg/Image"
CAMERA_INFO_TYPE = "sensor_msgs/msg/CameraInfo"
POSE_TYPES = (
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "nav_msgs/msg/Odometry",
    "geometry_msgs/msg/TransformStamped",
)

LOGGER = logging.getLogger("isana.io.sources")

#: At most this many warnings of one reason are logged; the rest are only counted.
_WARNINGS_PER_REASON = 3


@dataclass
class SourceStats:
    """What a source has delivered so far: frames read and frames skipped, by reason."""

    frames_read: int = 0
    depth_frames: int = 0
    pose_frames: int = 0
    skipped: Counter[str] = field(default_factory=Counter)
    warnings: list[str] = field(default_factory=list)
    truncated: bool = False

    @property
    def frames_skipped(self) -> int:
        """Total frames skipped, all reasons together."""
        return sum(self.skipped.values())

    def count_frame(self, frame: Frame) -> None:
        """Count a frame that is about to be delivered."""
        self.frames_read += 1
        if frame.depth is not None:
            self.depth_frames += 1
        if frame.pose is not None:
            self.pose_frames += 1

    def skip(self, reason: str, detail: str = "") -> None:
        """Count a skipped frame under ``reason``; log the first few of each reason."""
        self.skipped[reason] += 1
        if self.skipped[reason] <= _WARNINGS_PER_REASON:
            text = f"skipped a frame: {reason}" + (f" ({detail})" if detail else "")
            if self.skipped[reason] == _WARNINGS_PER_REASON:
                text += "; further frames skipped for this reason are only counted"
            self.warn(text)

    def warn(self, text: str) -> None:
        """Record and log one warning."""
        self.warnings.append(text)
        LOGGER.warning("%s", text)

    def as_dict(self) -> dict[str, object]:
        """Plain values for a session log record."""
        return {
            "frames_read": self.frames_read,
            "depth_frames": self.depth_frames,
            "pose_frames": self.pose_frames,
            "frames_skipped": self.frames_skipped,
            "skipped": dict(sorted(self.skipped.items())),
            "truncated": self.truncated,
        }


@runtime_checkable
class FrameSource(Protocol):
    """Anything that yields frames in stamp order: a bag, the simulator, a live camera."""

    stats: SourceStats

    def __iter__(self) -> Iterator[Frame]:
        """Frames in stamp order (depth and/or pose)."""
        ...

    def describe(self) -> str:
        """One line saying what the source is and which topics or settings it uses."""
        ...

    def close(self) -> None:
        """Release files and devices; safe to call twice."""
        ...
