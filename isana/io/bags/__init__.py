"""ROS bags in and out: the only package that imports ``rosbags``.

- :mod:`~isana.io.bags.reader`: :func:`open_bag_source` / :class:`BagSource` (ROS1 ``.bag``,
  ROS 2 folders, ``.mcap``);
- :mod:`~isana.io.bags.selection`: which depth, camera-info and pose streams to read;
- :mod:`~isana.io.bags.tf`: /tf trees and chains;
- :mod:`~isana.io.bags.interpolation`: pose tracks sampled at depth stamps;
- :mod:`~isana.io.bags.messages`: ROS messages to ISANA types, CDR decoding;
- :mod:`~isana.io.bags.writer`: :class:`BagRecorder`.

Importing this package imports neither ``rosbags`` nor OpenCV; they load on first use.
"""

from __future__ import annotations

from isana.io.bags.interpolation import MAX_POSE_GAP_NS, MAX_POSE_HOLD_NS, MAX_TF_HOLD_NS
from isana.io.bags.messages import (
    CAMERA_INFO,
    COMPRESSED_IMAGE,
    DEPTH_ENCODINGS,
    IMAGE,
    ODOMETRY,
    POSE_STAMPED,
    POSE_WITH_COVARIANCE,
    TF_MESSAGE,
    TRANSFORM_STAMPED,
    CdrDecoder,
    decode_depth,
    intrinsics_from_camera_info,
    pose_from_arrays,
    pose_from_message,
    pose_from_transform,
    quat_multiply,
    quat_rotate,
)
from isana.io.bags.reader import BagSource, open_bag_source
from isana.io.bags.writer import BagRecorder, remove_recording

__all__ = [
    "CAMERA_INFO",
    "COMPRESSED_IMAGE",
    "DEPTH_ENCODINGS",
    "IMAGE",
    "MAX_POSE_GAP_NS",
    "MAX_POSE_HOLD_NS",
    "MAX_TF_HOLD_NS",
    "ODOMETRY",
    "POSE_STAMPED",
    "POSE_WITH_COVARIANCE",
    "TF_MESSAGE",
    "TRANSFORM_STAMPED",
    "BagRecorder",
    "BagSource",
    "CdrDecoder",
    "decode_depth",
    "intrinsics_from_camera_info",
    "open_bag_source",
    "pose_from_arrays",
    "pose_from_message",
    "pose_from_transform",
    "quat_multiply",
    "quat_rotate",
    "remove_recording",
]
