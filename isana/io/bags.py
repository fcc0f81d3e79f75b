"""ROS bags in and out: the only module that imports ``rosbags``.

Reading (:func:`open_bag_source`): ROS1 ``.bag``, ROS 2 folders (sqlite3 or MCAP) and ``.mcap``
files through ``rosbags``' ``AnyReader``. Depth comes from ``sensor_msgs/Image`` (``16UC1``,
``mono16``, ``32FC1``) or ``sensor_msgs/CompressedImage`` (PNG, plain or ``compressedDepth``),
intrinsics from ``sensor_msgs/CameraInfo``; pose from ``geometry_msgs/PoseStamped``,
``PoseWithCovarianceStamped``, ``nav_msgs/Odometry`` or a ``/tf`` chain (with ``/tf_static``).
Topics are found by message type when not given; the pose is interpolated at depth stamps; the
bag's own stamps (header stamps when every chosen stream has them, else the record time) drive
everything, never the wall clock.

Writing (:class:`BagRecorder`): depth (``sensor_msgs/Image`` ``16UC1``), camera info and pose
(``geometry_msgs/PoseStamped``) with ``rosbags``' writers, ROS1 for ``.bag``, otherwise ROS 2 MCAP.
"""

from __future__ import annotations

import bisect
import contextlib
import math
import re
import shutil
import struct
from collections import Counter, defaultdict
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from isana.errors import BagError
from isana.io.sources.base import SourceStats
from isana.types import DepthFrame, Frame, Intrinsics, Pose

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
    "pose_from_message",
    "pose_from_transform",
]

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED_IMAGE = "sensor_msgs/msg/CompressedImage"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
POSE_WITH_COVARIANCE = "geometry_msgs/msg/PoseWithCovarianceStamped"
ODOMETRY = "nav_msgs/msg/Odometry"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
TRANSFORM_STAMPED = "geometry_msgs/msg/TransformStamped"
#: tf2's message and the old ROS1 tf package's, same layout
_TF_TYPES = (TF_MESSAGE, "tf/msg/tfMessage")

#: encoding -> (numpy dtype name, metres per unit)
DEPTH_ENCODINGS: dict[str, tuple[str, float]] = {
    "16UC1": ("u2", 0.001),
    "mono16": ("u2", 0.001),
    "32FC1": ("f4", 1.0),
}
_POSE_TYPES = (POSE_STAMPED, POSE_WITH_COVARIANCE, ODOMETRY, TRANSFORM_STAMPED)
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_TF_TOPICS = ("/tf", "tf")
_TF_STATIC_TOPICS = ("/tf_static", "tf_static")
_GROUND_TRUTH = re.compile(r"ground_?truth|(^|[/_])gt($|[/_])", re.IGNORECASE)
_LEVEL_IN_FRAME = re.compile(r"level_?(-?\d+)$")

#: A depth frame takes the pose interpolated between poses at most this far apart ...
MAX_POSE_GAP_NS = 1_000_000_000
#: ... or the nearest pose when it is at most this far from the depth stamp.
MAX_POSE_HOLD_NS = 100_000_000
#: A slow /tf link (map -> odom) is held this long past its last transform.
MAX_TF_HOLD_NS = 2_000_000_000

_ISANA_DIR = Path(str(files("isana")))
_BAG_HINT = "expected a ROS1 .bag, a ROS 2 bag folder (metadata.yaml) or an .mcap file"


# --------------------------------------------------------------------------- quaternions


def _quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (..., 4) xyzw quaternions."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def _quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate (..., 3) vectors by (..., 4) xyzw unit quaternions."""
    u = q[..., :3]
    w = q[..., 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _quat_from_matrix(m: np.ndarray) -> np.ndarray:
    """An xyzw quaternion from a 3×3 rotation matrix (Shepperd's method)."""
    tr = float(np.trace(m))
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    arr = np.asarray(q, dtype=np.float64)
    return arr / np.linalg.norm(arr)


def _quat_from_euler(roll_rad: float, pitch_rad: float, yaw_rad: float) -> tuple[float, float, float, float]:
    """xyzw quaternion of the ZYX (yaw, pitch, roll) rotation, as ROS's ``setRPY``."""
    cr, sr = math.cos(roll_rad / 2), math.sin(roll_rad / 2)
    cp, sp = math.cos(pitch_rad / 2), math.sin(pitch_rad / 2)
    cy, sy = math.cos(yaw_rad / 2), math.sin(yaw_rad / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def _euler_from_quat(q: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) in radians of an xyzw quaternion (ZYX convention)."""
    x, y, z, w = (float(c) for c in q)
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


#: body (x forward, y left, z up) -> optical (x right, y down, z forward)
_OPTICAL_FROM_BODY = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
_Q_OPTICAL_FROM_BODY = _quat_from_matrix(_OPTICAL_FROM_BODY)


def _level_of_frame(frame_id: str) -> int:
    match = _LEVEL_IN_FRAME.search(frame_id)
    return int(match.group(1)) if match else 0


def _pose_from_arrays(xyz: np.ndarray, quat: np.ndarray, stamp_ns: int, frame_id: str, child: str) -> Pose:
    q = quat
    if child.endswith(("optical_frame", "_optical")):
        q = _quat_multiply(
            q, _Q_OPTICAL_FROM_BODY
        )  # world_from_body = world_from_optical · optical_from_body
    roll, pitch, yaw = _euler_from_quat(q)
    return Pose(
        x_m=float(xyz[0]),
        y_m=float(xyz[1]),
        yaw_rad=yaw,
        level=_level_of_frame(frame_id),
        stamp_ns=int(stamp_ns),
        roll_rad=roll,
        pitch_rad=pitch,
    )


# --------------------------------------------------------------------------- messages


def _stamp_of(msg: Any) -> int:
    header = getattr(msg, "header", None)
    if header is None:
        return 0
    stamp = header.stamp
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _pose_parts(msg: Any, msgtype: str) -> tuple[np.ndarray, np.ndarray, str, str]:
    """(xyz, xyzw, frame_id, child_frame) of a pose message."""
    if msgtype == POSE_STAMPED:
        pose = msg.pose
        child = ""
    elif msgtype == POSE_WITH_COVARIANCE:
        pose = msg.pose.pose
        child = ""
    elif msgtype == ODOMETRY:
        pose = msg.pose.pose
        child = str(msg.child_frame_id)
    elif msgtype == TRANSFORM_STAMPED:  # motion capture (vicon_bridge) and the like
        t, r = msg.transform.translation, msg.transform.rotation
        xyz = np.array([t.x, t.y, t.z], dtype=np.float64)
        quat = np.array([r.x, r.y, r.z, r.w], dtype=np.float64)
        return xyz, quat, str(msg.header.frame_id).lstrip("/"), str(msg.child_frame_id).lstrip("/")
    else:
        raise BagError(f"{msgtype} is not a pose message; expected one of {', '.join(_POSE_TYPES)}")
    p, o = pose.position, pose.orientation
    xyz = np.array([p.x, p.y, p.z], dtype=np.float64)
    quat = np.array([o.x, o.y, o.z, o.w], dtype=np.float64)
    return xyz, quat, str(msg.header.frame_id).lstrip("/"), child.lstrip("/")


def pose_from_message(msg: Any, msgtype: str, stamp_ns: int | None = None) -> Pose | None:
    """The pose a PoseStamped / PoseWithCovarianceStamped / Odometry message holds (None if invalid)."""
    xyz, quat, frame_id, child = _pose_parts(msg, msgtype)
    norm = math.hypot(*quat.tolist())
    if not (math.isfinite(float(xyz.sum())) and math.isfinite(norm)) or norm < 1e-6:
        return None
    stamp = _stamp_of(msg) if stamp_ns is None else stamp_ns
    return _pose_from_arrays(xyz, quat / norm, stamp, frame_id, child)


def pose_from_transform(
    translation_xyz: tuple[float, float, float],
    rotation_xyzw: tuple[float, float, float, float],
    stamp_ns: int,
    frame_id: str = "map",
    child_frame_id: str = "base_link",
) -> Pose:
    """The planar pose of a transform parent→child (level from a ``..._level_N`` parent frame)."""
    quat = np.asarray(rotation_xyzw, dtype=np.float64)
    return _pose_from_arrays(
        np.asarray(translation_xyz, dtype=np.float64),
        quat / np.linalg.norm(quat),
        stamp_ns,
        frame_id,
        child_frame_id,
    )


def intrinsics_from_camera_info(msg: Any) -> Intrinsics | None:
    """Pinhole intrinsics of a CameraInfo message (ROS1 ``K`` or ROS 2 ``k``); None when unset."""
    k = msg.k if hasattr(msg, "k") else msg.K
    k = np.asarray(k, dtype=np.float64).ravel()
    width, height = int(msg.width), int(msg.height)
    if k.size < 9 or not np.all(np.isfinite(k)) or k[0] <= 0 or k[4] <= 0 or width <= 0 or height <= 0:
        return None
    return Intrinsics(
        width_px=width, height_px=height, fx=float(k[0]), fy=float(k[4]), cx=float(k[2]), cy=float(k[5])
    )


class _SkipFrame(Exception):
    """A frame that cannot be used; the reason goes into the source's stats."""

    def __init__(self, reason: str, detail: str = "") -> None:
        super().__init__(reason)
        self.reason = reason
        self.detail = detail


def _decode_image(msg: Any) -> tuple[np.ndarray, float]:
    encoding = str(msg.encoding)
    if encoding not in DEPTH_ENCODINGS:
        raise _SkipFrame(
            f"unknown depth encoding {encoding!r}", f"expected one of {', '.join(DEPTH_ENCODINGS)}"
        )
    kind, scale = DEPTH_ENCODINGS[encoding]
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    itemsize = 2 if kind == "u2" else 4
    if height <= 0 or width <= 0:
        raise _SkipFrame("empty depth image", f"{width}×{height}")
    if step < width * itemsize or step % itemsize:
        raise _SkipFrame("bad image step", f"step {step} for width {width} of {encoding}")
    data = np.asarray(msg.data, dtype=np.uint8)
    if data.size < height * step:
        raise _SkipFrame("depth image data too short", f"{data.size} bytes for {height} rows of {step}")
    dtype = np.dtype((">" if msg.is_bigendian else "<") + kind)
    arr = data[: height * step].view(dtype).reshape(height, step // itemsize)
    arr = arr[:, :width]
    if kind == "u2":
        return np.ascontiguousarray(arr, dtype=np.uint16), scale
    out = np.array(arr, dtype=np.float32, copy=True)
    out[~np.isfinite(out) | (out < 0)] = 0.0
    return out, scale


def _decode_png_depth(msg: Any) -> tuple[np.ndarray, float]:
    import cv2

    fmt = str(msg.format)
    data = bytes(np.asarray(msg.data, dtype=np.uint8).tobytes())
    quant: tuple[float, float] | None = None
    if not data.startswith(_PNG_SIGNATURE):
        # compressed_depth_image_transport: 12-byte header (int32 format, float32 quantA, quantB)
        if len(data) > 12 and data[12:20] == _PNG_SIGNATURE:
            _, quant_a, quant_b = struct.unpack("<iff", data[:12])
            quant = (quant_a, quant_b)
            data = data[12:]
        else:
            raise _SkipFrame("compressed depth is not PNG", f"format {fmt!r}")
    image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise _SkipFrame("corrupt PNG depth image", f"format {fmt!r}")
    if image.ndim != 2 or image.dtype != np.uint16:
        raise _SkipFrame("PNG is not 16-bit single-channel depth", f"{image.dtype} {image.shape}")
    if quant is not None and "32FC1" in fmt:
        quant_a, quant_b = quant
        values = image.astype(np.float32)
        with np.errstate(divide="ignore", invalid="ignore"):
            depth = np.where(image > 0, quant_a / (values - quant_b), 0.0).astype(np.float32)
        depth[~np.isfinite(depth) | (depth < 0)] = 0.0
        return depth, 1.0
    return image, 0.001


def decode_depth(msg: Any, msgtype: str) -> tuple[np.ndarray, float]:
    """(depth array, metres per unit) of an Image or PNG CompressedImage; ValueError when unusable."""
    try:
        if msgtype == IMAGE:
            return _decode_image(msg)
        if msgtype == COMPRESSED_IMAGE:
            return _decode_png_depth(msg)
    except _SkipFrame as err:
        raise ValueError(f"{err.reason}" + (f" ({err.detail})" if err.detail else "")) from None
    raise ValueError(f"{msgtype} is not a depth image type")


def _decode_depth_or_skip(msg: Any, msgtype: str) -> tuple[np.ndarray, float]:
    if msgtype == IMAGE:
        return _decode_image(msg)
    return _decode_png_depth(msg)


def _scaled_intrinsics(intr: Intrinsics, width: int, height: int) -> Intrinsics:
    if intr.width_px == width and intr.height_px == height:
        return intr
    sx, sy = width / intr.width_px, height / intr.height_px
    return Intrinsics(width, height, intr.fx * sx, intr.fy * sy, intr.cx * sx, intr.cy * sy)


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


def _poses_of_track(track: _Track) -> list[Pose]:
    """Every sample of a track as a Pose (the vectorised form of :func:`_pose_from_arrays`)."""
    q = track.quat
    if track.child.endswith(("optical_frame", "_optical")):
        q = _quat_multiply(q, _Q_OPTICAL_FROM_BODY[None, :])
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    level = _level_of_frame(track.frame_id)
    return [
        Pose(px, py, yw, level, st, rl, pt)
        for px, py, yw, st, rl, pt in zip(
            track.xyz[:, 0].tolist(),
            track.xyz[:, 1].tolist(),
            yaw.tolist(),
            track.stamps.tolist(),
            roll.tolist(),
            pitch.tolist(),
        )
    ]


# --------------------------------------------------------------------------- tf chains


@dataclass
class _TfTree:
    """Every parent→child link seen on /tf (dynamic) and /tf_static."""

    #: (parent, child) -> [(header stamp, record time, xyz, xyzw), ...]
    dynamic: dict[tuple[str, str], list[tuple[int, int, np.ndarray, np.ndarray]]] = field(
        default_factory=lambda: defaultdict(list)
    )
    static: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    first_stamp: dict[tuple[str, str], int] = field(default_factory=dict)

    def parent_of(self) -> dict[str, str]:
        """child -> parent (the most used parent when a child has several)."""
        uses: dict[str, Counter[str]] = defaultdict(Counter)
        for parent, child in self.static:
            uses[child][parent] += 1
        for (parent, child), samples in self.dynamic.items():
            uses[child][parent] += len(samples)
        return {child: counts.most_common(1)[0][0] for child, counts in uses.items()}

    def chain(self, parent: str, child: str) -> list[tuple[str, str]] | None:
        """Links from ``parent`` down to ``child``, or None when ``parent`` is not an ancestor."""
        parents = self.parent_of()
        links: list[tuple[str, str]] = []
        node = child
        seen = {node}
        while node != parent:
            if node not in parents:
                return None
            up = parents[node]
            links.append((up, node))
            if up in seen:
                return None
            seen.add(up)
            node = up
        return links[::-1]

    def candidate_chains(self) -> list[list[tuple[str, str]]]:
        """Chains from each root to each base-like frame that hold at least one dynamic link."""
        parents = self.parent_of()
        frames = set(parents) | set(parents.values())
        roots = sorted(f for f in frames if f not in parents)
        out = []
        for frame in sorted(frames):
            if "base" not in frame.lower():
                continue
            for root in roots:
                links = self.chain(root, frame)
                if links and any(link in self.dynamic for link in links):
                    out.append(links)
        # a chain that another candidate extends (odom→base_footprint inside odom→…→base_link) is no choice
        return [c for c in out if not any(len(o) > len(c) and o[: len(c)] == c for o in out)]

    def dynamic_count(self, links: list[tuple[str, str]]) -> int:
        return max((len(self.dynamic.get(link, ())) for link in links), default=0)


def _chain_text(links: list[tuple[str, str]]) -> str:
    return "→".join([links[0][0], *(child for _, child in links)])


# --------------------------------------------------------------------------- the bag source


@dataclass
class _PoseChoice:
    kind: str  # "topic" | "tf"
    label: str
    rank: int
    count: int
    topic: str = ""
    msgtype: str = ""
    frame_id: str = ""
    links: list[tuple[str, str]] = field(default_factory=list)


@dataclass
class _DepthChoice:
    topic: str
    msgtype: str
    encoding: str
    count: int


def _is_map_frame(frame_id: str) -> bool:
    name = frame_id.lstrip("/")
    return name == "map" or re.match(r"map[_/]", name) is not None


def _repair_hint(path: Path) -> str:
    """What to do with a bag that cannot be read: usually a recording that was cut off."""
    if path.suffix == ".bag":
        return f"{_BAG_HINT}; a ROS1 bag cut off while recording needs 'rosbag reindex {path.name}'"
    if path.suffix == ".mcap":
        return f"{_BAG_HINT}; an MCAP file cut off while recording can be repaired with 'mcap recover'"
    return f"{_BAG_HINT}; a ROS 2 bag cut off while recording needs 'ros2 bag reindex {path.name}'"


def _raised_outside_isana(err: BaseException) -> bool:
    """Whether the innermost frame of ``err``'s traceback is library code (rosbags, sqlite, ...), not ours."""
    tb = err.__traceback__
    last = None
    while tb is not None:
        last = tb
        tb = tb.tb_next
    if last is None:
        return True
    filename = Path(last.tb_frame.f_code.co_filename).resolve()
    return _ISANA_DIR not in filename.parents


@contextmanager
def _bag_errors(path: Path) -> Iterator[None]:
    """Turn what the readers raise on a damaged bag into one BagError line.

    A corrupt file can make rosbags, its storage plugins or its type-code generator raise almost
    anything (ReaderError, apsw.CorruptError, OverflowError, even SyntaxError for a mangled
    message definition); an exception raised in ISANA's own code is a bug and propagates.
    """
    try:
        yield
    except BagError:
        raise
    except FileNotFoundError as err:
        raise BagError(f"{path}: cannot open the bag ({err}); {_BAG_HINT}") from None
    except Exception as err:
        if not _raised_outside_isana(err):
            raise
        detail = " ".join(str(err).split()) or type(err).__name__
        raise BagError(
            f"{path}: not a readable bag ({type(err).__name__}: {detail}); {_repair_hint(path)}"
        ) from None


def _check_path(path: Path) -> None:
    if not path.exists():
        raise BagError(f"{path}: no such bag; check the path ({_BAG_HINT})")
    if path.is_dir():
        if not (path / "metadata.yaml").is_file():
            raise BagError(f"{path}: is a folder but not a ROS 2 bag (no metadata.yaml inside); {_BAG_HINT}")
        return
    if path.suffix not in {".bag", ".mcap", ".db3"}:
        raise BagError(f"{path}: unknown bag file type {path.suffix!r}; {_BAG_HINT}")
    if path.stat().st_size == 0:
        raise BagError(f"{path}: the file is empty; {_BAG_HINT}")


class BagSource:
    """Frames from a recorded bag, in stamp order (see :func:`open_bag_source`)."""

    def __init__(
        self,
        path: str | Path,
        *,
        depth_topic: str | None = None,
        pose_topic: str | None = None,
        pose_frames: tuple[str, str] | list[str] | str | None = None,
        intrinsics: Intrinsics | None = None,
        include_pose_frames: bool = True,
    ) -> None:
        self.path = Path(path)
        self.stats = SourceStats()
        self.include_pose_frames = include_pose_frames
        self._reader: Any = None
        self._closed = False
        self._intrinsics_override = intrinsics
        self._depth: _DepthChoice | None = None
        self._pose: _PoseChoice | None = None
        self._camera_infos: list[tuple[int, Intrinsics]] = []
        self._camera_info_topic: str | None = None
        self._track: _Track | None = None
        self._pose_frames_list: list[Pose] = []
        self._use_header = True
        self._selection = ""
        if isinstance(pose_frames, str):
            parts = [p.strip() for p in pose_frames.split(",")]
            if len(parts) != 2 or not all(parts):
                raise BagError(f"pose frames {pose_frames!r}: expected PARENT,CHILD (e.g. map,base_link)")
            pose_frames = (parts[0], parts[1])
        if pose_frames is not None and pose_topic is not None:
            raise BagError(f"{self.path}: give either a pose topic or pose frames, not both")
        _check_path(self.path)
        try:
            with _bag_errors(self.path):
                self._open(depth_topic, pose_topic, tuple(pose_frames) if pose_frames else None)
        except BaseException:
            self.close()
            raise

    # ---------------------------------------------------------------- opening

    def _open(
        self, depth_topic: str | None, pose_topic: str | None, pose_frames: tuple[str, ...] | None
    ) -> None:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore

        reader = AnyReader([self.path])
        try:
            reader.open()
        except Exception as err:
            if "no type definitions" not in str(err):
                raise
            # an older ROS 2 bag without embedded definitions: use the standard ones (costs ~0.2 s)
            reader = AnyReader([self.path], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
            reader.open()
        self._reader = reader
        topics: dict[str, tuple[str, int]] = {}
        for conn in reader.connections:
            msgtype, count = topics.get(conn.topic, (conn.msgtype, 0))
            topics[conn.topic] = (msgtype, count + conn.msgcount)
        if not topics:
            raise BagError(f"{self.path}: the bag holds no topics; record depth and/or pose topics into it")
        self._topics = topics
        notes: list[str] = []
        self._depth = self._choose_depth(depth_topic, notes)
        tf = self._read_tf() if pose_topic is None else _TfTree()
        self._pose = self._choose_pose(pose_topic, pose_frames, tf, notes)
        if self._depth is None and self._pose is None:
            listing = ", ".join(f"{t} ({m})" for t, (m, _) in sorted(topics.items()))
            raise BagError(
                f"{self.path}: no depth image and no pose topic found; topics present: {listing}; "
                "name them with --depth-topic / --pose-topic"
            )
        if self._depth is not None:
            self._read_camera_info(notes)
        self._use_header = self._decide_clock(tf)
        if self._pose is not None:
            self._build_poses(tf)
        self._selection = self._selection_text(notes)

    def _messages(self, conns: list[Any]) -> Iterator[tuple[Any, int, bytes]]:
        """The bag's messages on ``conns``; a read error part-way ends them with a warning (truncated)."""
        it = self._reader.messages(conns)
        while True:
            try:
                item = next(it)
            except StopIteration:
                return
            except Exception as err:
                if not _raised_outside_isana(err):
                    raise
                if not self.stats.truncated:
                    self.stats.truncated = True
                    self.stats.warn(
                        f"{self.path.name}: reading stopped early, the bag is truncated or corrupt "
                        f"({type(err).__name__}: {' '.join(str(err).split())}); frames up to here were used"
                    )
                return
            yield item

    def _connections(self, topic: str) -> list[Any]:
        return [c for c in self._reader.connections if c.topic == topic]

    def _first_message(self, topic: str) -> tuple[Any, int] | None:
        conns = self._connections(topic)
        for conn, log_ns, raw in self._reader.messages(conns):
            return self._reader.deserialize(raw, conn.msgtype), log_ns
        return None

    def _topic_listing(self, types: tuple[str, ...] | None = None) -> str:
        items = [f"{t} ({m})" for t, (m, _) in sorted(self._topics.items()) if types is None or m in types]
        return ", ".join(items) if items else "none"

    def _choose_depth(self, depth_topic: str | None, notes: list[str]) -> _DepthChoice | None:
        if depth_topic is not None:
            if depth_topic not in self._topics:
                raise BagError(
                    f"{self.path}: depth topic {depth_topic!r} is not in the bag; image topics: "
                    f"{self._topic_listing((IMAGE, COMPRESSED_IMAGE))}"
                )
            msgtype, count = self._topics[depth_topic]
            if msgtype not in (IMAGE, COMPRESSED_IMAGE):
                raise BagError(
                    f"{self.path}: depth topic {depth_topic!r} is {msgtype}, expected {IMAGE} or "
                    f"{COMPRESSED_IMAGE}"
                )
            encoding = self._depth_encoding(depth_topic, msgtype)
            if encoding is None:
                raise BagError(f"{self.path}: depth topic {depth_topic!r} has no messages")
            if not self._is_depth_encoding(depth_topic, msgtype, encoding):
                raise BagError(
                    f"{self.path}: depth topic {depth_topic!r} has unknown encoding {encoding!r}; "
                    f"expected {', '.join(DEPTH_ENCODINGS)} or PNG-compressed depth"
                )
            return _DepthChoice(depth_topic, msgtype, encoding, count)
        candidates: list[tuple[tuple[int, int, int, str], _DepthChoice]] = []
        for topic, (msgtype, count) in self._topics.items():
            if msgtype not in (IMAGE, COMPRESSED_IMAGE) or count == 0:
                continue
            encoding = self._depth_encoding(topic, msgtype)
            if encoding is None or not self._is_depth_encoding(topic, msgtype, encoding):
                continue
            key = (0 if msgtype == IMAGE else 1, 0 if "depth" in topic.lower() else 1, -count, topic)
            candidates.append((key, _DepthChoice(topic, msgtype, encoding, count)))
        if not candidates:
            return None
        candidates.sort(key=lambda kc: kc[0])
        if len(candidates) > 1:
            others = ", ".join(c.topic for _, c in candidates[1:])
            notes.append(f"other depth topics: {others} (choose with --depth-topic)")
        return candidates[0][1]

    def _depth_encoding(self, topic: str, msgtype: str) -> str | None:
        first = self._first_message(topic)
        if first is None:
            return None
        msg = first[0]
        return str(msg.encoding) if msgtype == IMAGE else str(msg.format)

    @staticmethod
    def _is_depth_encoding(topic: str, msgtype: str, encoding: str) -> bool:
        if msgtype == IMAGE:
            return encoding in DEPTH_ENCODINGS
        fmt = encoding.lower()
        return "png" in fmt and (
            "depth" in topic.lower() or "16uc1" in fmt or "compresseddepth" in fmt or "32fc1" in fmt
        )

    def _read_tf(self) -> _TfTree:
        tree = _TfTree()
        conns = [
            c
            for c in self._reader.connections
            if c.msgtype in _TF_TYPES and c.topic in (*_TF_TOPICS, *_TF_STATIC_TOPICS)
        ]
        if not conns:
            return tree
        bad = 0
        for conn, log_ns, raw in self._messages(conns):
            try:
                msg = self._reader.deserialize(raw, conn.msgtype)
            except Exception:  # noqa: BLE001 - a corrupt tf message is counted, not fatal
                bad += 1
                continue
            is_static = conn.topic in _TF_STATIC_TOPICS
            for tr in msg.transforms:
                parent = str(tr.header.frame_id).lstrip("/")
                child = str(tr.child_frame_id).lstrip("/")
                t, r = tr.transform.translation, tr.transform.rotation
                xyz = np.array([t.x, t.y, t.z], dtype=np.float64)
                quat = np.array([r.x, r.y, r.z, r.w], dtype=np.float64)
                norm = math.hypot(*quat.tolist())
                if not (math.isfinite(float(xyz.sum())) and math.isfinite(norm)) or norm < 1e-6:
                    bad += 1
                    continue
                quat /= norm
                if is_static:
                    tree.static[(parent, child)] = (xyz, quat)
                else:
                    tree.dynamic[(parent, child)].append((_stamp_of(tr), log_ns, xyz, quat))
        if bad:
            self.stats.warn(f"{self.path.name}: {bad} /tf transforms could not be decoded and were ignored")
        return tree

    def _choose_pose(
        self, pose_topic: str | None, pose_frames: tuple[str, ...] | None, tf: _TfTree, notes: list[str]
    ) -> _PoseChoice | None:
        if pose_topic is not None:
            if pose_topic not in self._topics:
                raise BagError(
                    f"{self.path}: pose topic {pose_topic!r} is not in the bag; pose topics: "
                    f"{self._topic_listing(_POSE_TYPES)}"
                )
            msgtype, count = self._topics[pose_topic]
            if msgtype not in _POSE_TYPES:
                raise BagError(
                    f"{self.path}: pose topic {pose_topic!r} is {msgtype}; expected one of "
                    f"{', '.join(_POSE_TYPES)} (for /tf use --pose-frames PARENT,CHILD)"
                )
            first = self._first_message(pose_topic)
            frame_id = str(first[0].header.frame_id).lstrip("/") if first else ""
            return _PoseChoice("topic", pose_topic, 0, count, pose_topic, msgtype, frame_id)
        if pose_frames is not None:
            parent, child = pose_frames
            if not tf.dynamic and not tf.static:
                raise BagError(
                    f"{self.path}: pose frames {parent},{child} given but the bag has no /tf "
                    f"messages; pose topics: {self._topic_listing(_POSE_TYPES)}"
                )
            links = tf.chain(parent, child)
            if not links:
                frames = sorted({f for link in [*tf.dynamic, *tf.static] for f in link})
                raise BagError(
                    f"{self.path}: no /tf chain from {parent!r} to {child!r}; frames in /tf: "
                    f"{', '.join(frames)}"
                )
            if not any(link in tf.dynamic for link in links):
                raise BagError(
                    f"{self.path}: the /tf chain {_chain_text(links)} is static only (no moving "
                    "transform); choose frames joined by a /tf (not /tf_static) transform"
                )
            return _PoseChoice(
                "tf", f"/tf {_chain_text(links)}", 0, tf.dynamic_count(links), links=links, frame_id=parent
            )
        candidates: list[_PoseChoice] = []
        for topic, (msgtype, count) in sorted(self._topics.items()):
            if msgtype not in _POSE_TYPES or count == 0:
                continue
            first = self._first_message(topic)
            if first is None:
                continue
            frame_id = str(first[0].header.frame_id).lstrip("/")
            on_map = _is_map_frame(frame_id)
            if msgtype == ODOMETRY:
                rank = 1 if on_map else 3
                kind_text = "odometry"
            else:
                rank = 0 if on_map else 4
                kind_text = "pose"
            candidates.append(
                _PoseChoice(
                    "topic",
                    f"{topic} ({kind_text} in frame {frame_id!r})",
                    rank,
                    count,
                    topic,
                    msgtype,
                    frame_id,
                )
            )
        for links in tf.candidate_chains():
            root = links[0][0]
            rank = 2 if _is_map_frame(root) else 5
            candidates.append(
                _PoseChoice(
                    "tf",
                    f"/tf {_chain_text(links)}",
                    rank,
                    tf.dynamic_count(links),
                    links=links,
                    frame_id=root,
                )
            )
        if not candidates:
            return None

        def key(c: _PoseChoice) -> tuple[int, int, int, int, str]:
            truth = 0 if c.kind == "topic" and _GROUND_TRUTH.search(c.topic) else 1
            return (c.rank, truth, -len(c.links), -c.count, c.label)

        candidates.sort(key=key)
        if len(candidates) > 1:
            others = "; ".join(c.label for c in candidates[1:])
            notes.append(f"other pose sources: {others} (choose with --pose-topic or --pose-frames)")
        return candidates[0]

    def _read_camera_info(self, notes: list[str]) -> None:
        assert self._depth is not None
        if self._intrinsics_override is not None:
            self._camera_infos = [(0, self._intrinsics_override)]
            return
        infos = [t for t, (m, _) in self._topics.items() if m == CAMERA_INFO]
        if not infos:
            raise BagError(
                f"{self.path}: depth topic {self._depth.topic!r} has no {CAMERA_INFO} topic for its "
                "intrinsics; record the camera_info topic with the depth images"
            )
        depth_dir = self._depth.topic.rsplit("/", 1)[0]

        def common(topic: str) -> int:
            info_dir = topic.rsplit("/", 1)[0]
            n = 0
            for a, b in zip(depth_dir, info_dir):
                if a != b:
                    break
                n += 1
            return n

        infos.sort(key=lambda t: (-common(t), 0 if "depth" in t.lower() else 1, t))
        topic = infos[0]
        self._camera_info_topic = topic
        if len(infos) > 1:
            notes.append(f"other camera_info topics: {', '.join(infos[1:])}")
        samples: list[tuple[int, Intrinsics]] = []
        for conn, log_ns, raw in self._messages(self._connections(topic)):
            try:
                msg = self._reader.deserialize(raw, conn.msgtype)
            except Exception:  # noqa: BLE001 - a corrupt camera_info is skipped
                continue
            intr = intrinsics_from_camera_info(msg)
            if intr is not None:
                samples.append((_stamp_of(msg) or log_ns, intr))
        if not samples:
            raise BagError(
                f"{self.path}: camera_info topic {topic!r} holds no usable intrinsics (K is zero); "
                "record calibrated camera info"
            )
        samples.sort(key=lambda s: s[0])
        self._camera_infos = samples

    def _decide_clock(self, tf: _TfTree) -> bool:
        """Header stamps when every chosen stream carries them, else the bags' record times."""
        stamps: list[int] = []
        if self._depth is not None:
            first = self._first_message(self._depth.topic)
            if first is not None:
                stamps.append(_stamp_of(first[0]))
        if self._pose is not None:
            if self._pose.kind == "topic":
                first = self._first_message(self._pose.topic)
                if first is not None:
                    stamps.append(_stamp_of(first[0]))
            else:
                for link in self._pose.links:
                    if link in tf.dynamic:
                        stamps.append(tf.dynamic[link][0][0])
        return all(s > 0 for s in stamps)

    def _build_poses(self, tf: _TfTree) -> None:
        assert self._pose is not None
        if self._pose.kind == "topic":
            samples: list[tuple[int, np.ndarray, np.ndarray]] = []
            frame_id = child = ""
            for conn, log_ns, raw in self._messages(self._connections(self._pose.topic)):
                try:
                    msg = self._reader.deserialize(raw, conn.msgtype)
                    xyz, quat, frame_id, child = _pose_parts(msg, conn.msgtype)
                except Exception as err:  # noqa: BLE001 - corrupt message: counted
                    self.stats.skip("pose message cannot be decoded", f"{type(err).__name__}")
                    continue
                norm = math.hypot(*quat.tolist())
                if not (math.isfinite(float(xyz.sum())) and math.isfinite(norm)) or norm < 1e-6:
                    self.stats.skip("invalid pose (NaN or zero quaternion)", self._pose.topic)
                    continue
                stamp = (_stamp_of(msg) or log_ns) if self._use_header else log_ns
                samples.append((stamp, xyz, quat / norm))
            self._track = _make_track(samples, self.stats, self._pose.topic, frame_id, child)
        else:
            self._track = self._chain_track(tf, self._pose.links)
        if self._track.size == 0:
            raise BagError(f"{self.path}: pose source {self._pose.label} holds no usable poses")
        self._pose_frames_list = _poses_of_track(self._track)

    def _chain_track(self, tf: _TfTree, links: list[tuple[str, str]]) -> _Track:
        label = _chain_text(links)
        tracks: dict[tuple[str, str], _Track] = {}
        for link in links:
            if link in tf.dynamic:
                fixed = [((h or r) if self._use_header else r, x, q) for h, r, x, q in tf.dynamic[link]]
                tracks[link] = _make_track(fixed, self.stats, f"/tf {link[0]}→{link[1]}")
        driver = max(tracks, key=lambda link: tracks[link].size)
        stamps = tracks[driver].stamps
        ok = np.ones(stamps.size, dtype=bool)
        xyz = np.zeros((stamps.size, 3))
        quat = np.zeros((stamps.size, 4))
        quat[:, 3] = 1.0
        for link in links:
            if link in tracks:
                gap = MAX_POSE_GAP_NS if link == driver else max(MAX_POSE_GAP_NS, MAX_TF_HOLD_NS)
                l_xyz, l_quat, l_ok = _sample_track(tracks[link], stamps, gap, MAX_TF_HOLD_NS)
                ok &= l_ok
            else:
                s_xyz, s_quat = tf.static[link]
                l_xyz = np.broadcast_to(s_xyz, (stamps.size, 3))
                l_quat = np.broadcast_to(s_quat, (stamps.size, 4))
            xyz = xyz + _quat_rotate(quat, l_xyz)
            quat = _quat_multiply(quat, l_quat)
        missing = int(np.count_nonzero(~ok))
        for _ in range(missing):
            self.stats.skip(
                f"no /tf {label} transform at this time", "a slower link has no transform near it"
            )
        samples = [(int(stamps[i]), xyz[i], quat[i]) for i in np.flatnonzero(ok)]
        return _make_track(samples, None, label, links[0][0], links[-1][1])

    def _selection_text(self, notes: list[str]) -> str:
        parts: list[str] = []
        if self._depth is not None:
            d = self._depth
            text = f"depth from {d.topic} ({d.msgtype.rsplit('/', 1)[-1]} {d.encoding}, {d.count} messages)"
            if self._camera_info_topic:
                text += f", intrinsics from {self._camera_info_topic}"
            parts.append(text)
        else:
            parts.append("no depth topic (pose only)")
        if self._pose is not None:
            parts.append(f"pose from {self._pose.label}, {self._track.size if self._track else 0} poses")
        else:
            parts.append("no pose topic (depth without pose)")
        parts.append(
            "header stamps" if self._use_header else "record times (messages carry no header stamps)"
        )
        return "; ".join(parts + notes)

    # ---------------------------------------------------------------- reading

    @property
    def depth_topic(self) -> str | None:
        """The depth topic read, or None for a pose-only bag."""
        return self._depth.topic if self._depth else None

    @property
    def pose_source(self) -> str | None:
        """The pose topic or /tf chain read, or None."""
        return self._pose.label if self._pose else None

    @property
    def expected_frames(self) -> int:
        """About how many frames iterating will give (for a progress bar): depth messages plus poses."""
        depth = self._depth.count if self._depth else 0
        poses = self.pose_count if (self._depth is None or self.include_pose_frames) else 0
        return depth + poses

    @property
    def pose_count(self) -> int:
        """Poses available (one pose-only frame each)."""
        return self._track.size if self._track else 0

    def describe(self) -> str:
        """Which topics were chosen and why (the line the command prints on stderr)."""
        return f"{self.path.name}: {self._selection}"

    def _intrinsics_at(self, stamp_ns: int) -> Intrinsics:
        stamps = [s for s, _ in self._camera_infos]
        i = bisect.bisect_right(stamps, stamp_ns) - 1
        return self._camera_infos[max(i, 0)][1]

    def _pose_at(self, stamp_ns: int) -> Pose | None:
        if self._track is None:
            return None
        xyz, quat, ok = _sample_track(self._track, np.array([stamp_ns]), MAX_POSE_GAP_NS, MAX_POSE_HOLD_NS)
        if not ok[0]:
            return None
        return _pose_from_arrays(xyz[0], quat[0], stamp_ns, self._track.frame_id, self._track.child)

    def __iter__(self) -> Iterator[Frame]:
        if self._closed:
            raise BagError(f"{self.path}: the bag source is closed")
        if self._depth is None:
            for pose in self._pose_frames_list:
                frame = Frame(stamp_ns=pose.stamp_ns, pose=pose)
                self.stats.count_frame(frame)
                yield frame
            return
        yield from self._iter_with_depth()

    def _iter_with_depth(self) -> Iterator[Frame]:
        assert self._depth is not None
        poses = self._pose_frames_list if self.include_pose_frames else []
        next_pose = 0
        last_ns: int | None = None
        msgtype = self._depth.msgtype
        for conn, log_ns, raw in self._messages(self._connections(self._depth.topic)):
            try:
                msg = self._reader.deserialize(raw, conn.msgtype)
            except Exception as err:  # noqa: BLE001
                self.stats.skip("depth message cannot be decoded", f"{type(err).__name__}")
                continue
            stamp = (_stamp_of(msg) or log_ns) if self._use_header else log_ns
            if last_ns is not None and stamp <= last_ns:
                self.stats.skip("depth stamp not after the previous frame", f"t={stamp / 1e9:.3f} s")
                continue
            while next_pose < len(poses) and poses[next_pose].stamp_ns < stamp:
                pose_frame = Frame(stamp_ns=poses[next_pose].stamp_ns, pose=poses[next_pose])
                next_pose += 1
                if last_ns is None or pose_frame.stamp_ns > last_ns:
                    last_ns = pose_frame.stamp_ns
                    self.stats.count_frame(pose_frame)
                    yield pose_frame
            try:
                depth, scale = _decode_depth_or_skip(msg, msgtype)
            except _SkipFrame as err:
                self.stats.skip(err.reason, err.detail)
                continue
            pose = self._pose_at(stamp)
            if self._pose is not None and pose is None:
                self.stats.skip(
                    "depth frame without a pose",
                    f"no pose within {MAX_POSE_GAP_NS / 1e9:.1f} s of t={stamp / 1e9:.3f} s",
                )
                continue
            if next_pose < len(poses) and poses[next_pose].stamp_ns == stamp:
                pose = poses[next_pose]
                next_pose += 1
            intr = _scaled_intrinsics(self._intrinsics_at(stamp), depth.shape[1], depth.shape[0])
            frame = Frame(stamp_ns=stamp, depth=DepthFrame(stamp, depth, intr, scale), pose=pose)
            last_ns = stamp
            self.stats.count_frame(frame)
            yield frame
        for pose in poses[next_pose:]:
            if last_ns is not None and pose.stamp_ns <= last_ns:
                continue
            frame = Frame(stamp_ns=pose.stamp_ns, pose=pose)
            self.stats.count_frame(frame)
            yield frame

    def close(self) -> None:
        """Close the bag; safe to call twice."""
        self._closed = True
        reader, self._reader = self._reader, None
        if reader is not None:
            with suppress(Exception):
                reader.close()

    def __enter__(self) -> BagSource:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


def open_bag_source(
    path: str | Path,
    *,
    depth_topic: str | None = None,
    pose_topic: str | None = None,
    pose_frames: tuple[str, str] | list[str] | str | None = None,
    intrinsics: Intrinsics | None = None,
    include_pose_frames: bool = True,
) -> BagSource:
    """Open a ROS1 ``.bag``, ROS 2 bag folder or ``.mcap`` file as a frame source.

    ``pose_frames`` = ``(parent, child)`` (or ``"parent,child"``) reads the pose from a /tf chain.
    With depth, the source yields each pose message as a pose-only frame too, merged in stamp
    order (``include_pose_frames=False`` gives only depth frames). ``source.describe()`` says
    which topics were chosen. Raises :class:`BagError` for an unreadable bag or missing topics.
    """
    return BagSource(
        path,
        depth_topic=depth_topic,
        pose_topic=pose_topic,
        pose_frames=pose_frames,
        intrinsics=intrinsics,
        include_pose_frames=include_pose_frames,
    )


# --------------------------------------------------------------------------- CDR decoding


class CdrDecoder:
    """Deserialise ROS 2 CDR messages whose schemas arrive at run time (a live MCAP stream)."""

    def __init__(self) -> None:
        from rosbags.typesys import Stores, get_typestore

        self._store = get_typestore(Stores.ROS2_HUMBLE)
        self._known: set[str] = set(self._store.fielddefs)

    def register(self, msgtype: str, encoding: str, definition: str) -> None:
        """Register a schema (``ros2msg`` or ``ros2idl``) unless the type is already known."""
        from rosbags.typesys import get_types_from_idl, get_types_from_msg

        if msgtype in self._known or not definition:
            return
        try:
            if encoding == "ros2idl":
                types = get_types_from_idl(definition)
            else:
                types = {}
                sep = "=" * 80 + "\n"
                parts = definition.split(sep)
                types.update(get_types_from_msg(parts[0], msgtype))
                for part in parts[1:]:
                    head, _, body = part.partition("\n")
                    if head.startswith("MSG: "):
                        name = head[5:].strip()
                        if "/msg/" not in name and "/" in name:
                            name = name.replace("/", "/msg/", 1)
                        types.update(get_types_from_msg(body, name))
            self._store.register(types)
            self._known.add(msgtype)
        except Exception as err:  # noqa: BLE001 - rosbags' TypesysError and parser errors
            raise BagError(f"cannot parse the message definition of {msgtype}: {err}") from None

    def decode(self, raw: bytes | memoryview, msgtype: str) -> Any:
        """The message object; ValueError when the bytes do not match the type."""
        try:
            return self._store.deserialize_cdr(bytes(raw), msgtype)
        except Exception as err:  # noqa: BLE001 - SerdeError and struct errors
            raise ValueError(f"cannot decode {msgtype}: {err}") from None


# --------------------------------------------------------------------------- recording


def _make_private(path: Path) -> None:
    """Owner-only modes for a recording: 0600 files, 0700 folders (best effort)."""
    with contextlib.suppress(OSError):
        if path.is_dir():
            path.chmod(0o700)
            for child in path.iterdir():
                child.chmod(0o600)
        elif path.exists():
            path.chmod(0o600)


class BagRecorder:
    """Write what a session saw (depth, camera info, pose) into a bag other ROS tools read.

    ``OUT.bag`` is a ROS1 bag; ``OUT.mcap`` a single ROS 2 MCAP file; any other path a ROS 2 bag
    folder with MCAP storage. Depth is ``sensor_msgs/Image`` ``16UC1`` in millimetres, or with
    ``depth_format="png"`` a ``sensor_msgs/CompressedImage`` ``"16UC1; compressedDepth png"`` on
    ``DEPTH_TOPIC/compressedDepth`` (image_transport's format; about 7× smaller). ``compression``
    compresses the bag itself: ``lz4`` or ``bz2`` chunks for ROS1, ``zstd`` messages for a ROS 2
    folder. The pose is ``geometry_msgs/PoseStamped`` of the user's floor point (z = 0, orientation
    with the camera's roll and pitch) in frame ``map`` (``map_level_N`` for level N ≠ 0).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        depth_topic: str = "/camera/depth/image_rect_raw",
        camera_info_topic: str = "/camera/depth/camera_info",
        pose_topic: str = "/pose",
        camera_frame: str = "camera_depth_optical_frame",
        map_frame: str = "map",
        depth_format: str = "raw",
        compression: str = "none",
    ) -> None:
        self.path = Path(path)
        if depth_format not in ("raw", "png"):
            raise BagError(f"{self.path}: depth format {depth_format!r}: expected 'raw' (16UC1) or 'png'")
        allowed = (
            ("none", "lz4", "bz2")
            if self.path.suffix == ".bag"
            else (("none",) if self.path.suffix == ".mcap" else ("none", "zstd"))
        )
        if compression not in allowed:
            raise BagError(
                f"{self.path}: compression {compression!r} is not available for this kind of bag; "
                f"choose one of {', '.join(allowed)} (zstd needs a ROS 2 bag folder, lz4/bz2 a .bag)"
            )
        self.depth_format = depth_format
        self.compression = compression
        if depth_format == "png":
            depth_topic = depth_topic.rstrip("/") + "/compressedDepth"
        self.depth_topic = depth_topic
        self.camera_info_topic = camera_info_topic
        self.pose_topic = pose_topic
        self.camera_frame = camera_frame
        self.map_frame = map_frame
        self.frames_written = 0
        self.depth_written = 0
        self.poses_written = 0
        self._writer: Any = None
        self._conns: dict[str, Any] = {}
        self._ros1 = self.path.suffix == ".bag"
        self._single_mcap = self.path.suffix == ".mcap"
        self._target = self.path.with_name(self.path.name + ".partial") if self._single_mcap else self.path
        self._last_ns = -1
        self._seq = 0

    def __enter__(self) -> BagRecorder:
        self.open()
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def open(self) -> None:
        """Create the bag; BagError when it exists already or cannot be created."""
        from rosbags.typesys import Stores, get_typestore

        if self.path.exists():
            raise BagError(f"{self.path}: exists already; choose a new name for the recording")
        if not self.path.parent.is_dir():
            raise BagError(f"{self.path}: the folder {self.path.parent} does not exist")
        try:
            if self._ros1:
                from rosbags.rosbag1 import Writer as Writer1

                self._store = get_typestore(Stores.ROS1_NOETIC)
                self._writer = Writer1(self.path)
                if self.compression != "none":
                    self._writer.set_compression(Writer1.CompressionFormat[self.compression.upper()])
            else:
                from rosbags.rosbag2 import StoragePlugin
                from rosbags.rosbag2 import Writer as Writer2

                self._store = get_typestore(Stores.ROS2_HUMBLE)
                if self._target.exists():
                    shutil.rmtree(self._target)
                self._writer = Writer2(self._target, version=8, storage_plugin=StoragePlugin.MCAP)
                if self.compression == "zstd":
                    from rosbags.rosbag2 import CompressionFormat, CompressionMode

                    self._writer.set_compression(CompressionMode.MESSAGE, CompressionFormat.ZSTD)
            self._writer.open()
            _make_private(self._target)  # a recording is a location trace, like a session log
            for topic, msgtype in (
                (self.depth_topic, COMPRESSED_IMAGE if self.depth_format == "png" else IMAGE),
                (self.camera_info_topic, CAMERA_INFO),
                (self.pose_topic, POSE_STAMPED),
            ):
                self._conns[topic] = self._writer.add_connection(topic, msgtype, typestore=self._store)
        except BagError:
            raise
        except Exception as err:  # noqa: BLE001 - rosbags WriterError, OSError
            raise BagError(f"{self.path}: cannot create the recording ({err})") from None

    def _header(self, stamp_ns: int, frame_id: str) -> Any:
        types = self._store.types
        stamp = types["builtin_interfaces/msg/Time"](
            sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000
        )
        if self._ros1:
            self._seq += 1
            return types["std_msgs/msg/Header"](seq=self._seq, stamp=stamp, frame_id=frame_id)
        return types["std_msgs/msg/Header"](stamp=stamp, frame_id=frame_id)

    def _serialize(self, msg: Any, msgtype: str) -> bytes:
        if self._ros1:
            return bytes(self._store.serialize_ros1(msg, msgtype))
        return bytes(self._store.serialize_cdr(msg, msgtype))

    def write(self, frame: Frame) -> None:
        """Append one frame: its depth (with camera info) and its pose, at the frame's stamp."""
        if self._writer is None:
            raise BagError(f"{self.path}: the recorder is not open (use it as a context manager)")
        stamp = int(frame.stamp_ns)
        if stamp < 0:
            raise BagError(f"{self.path}: frame stamp {stamp} is negative; stamps must be ≥ 0 ns")
        try:
            if frame.depth is not None:
                self._write_depth(frame.depth, stamp)
            if frame.pose is not None:
                self._write_pose(frame.pose, stamp)
        except OSError as err:
            raise BagError(f"{self.path}: cannot write the recording ({err})") from None
        self.frames_written += 1
        self._last_ns = max(self._last_ns, stamp)

    def _write_depth(self, depth: DepthFrame, bag_ns: int) -> None:
        types = self._store.types
        arr = np.asarray(depth.depth)
        if arr.ndim != 2:
            raise BagError(f"{self.path}: depth image must be 2-D, got shape {arr.shape}")
        if arr.dtype == np.uint16 and abs(depth.depth_scale_m - 0.001) < 1e-12:
            mm = np.ascontiguousarray(arr)
        else:
            metres = arr.astype(np.float64) * depth.depth_scale_m
            metres[~np.isfinite(metres) | (metres <= 0)] = 0.0
            mm = np.clip(np.rint(metres * 1000.0), 0, 65535).astype(np.uint16)
        mm = mm.astype("<u2", copy=False)
        height, width = mm.shape
        stamp = depth.stamp_ns or bag_ns
        if self.depth_format == "png":
            import cv2

            ok, png = cv2.imencode(".png", mm, [cv2.IMWRITE_PNG_COMPRESSION, 1])
            if not ok:
                raise BagError(f"{self.path}: could not PNG-encode a depth image of shape {mm.shape}")
            # compressed_depth_image_transport's ConfigHeader: int32 format (PNG = 0), float32 quantA, quantB
            payload = struct.pack("<iff", 0, 0.0, 0.0) + png.tobytes()
            image = types[COMPRESSED_IMAGE](
                header=self._header(stamp, self.camera_frame),
                format="16UC1; compressedDepth png",
                data=np.frombuffer(payload, dtype=np.uint8),
            )
            msgtype = COMPRESSED_IMAGE
        else:
            image = types[IMAGE](
                header=self._header(stamp, self.camera_frame),
                height=height,
                width=width,
                encoding="16UC1",
                is_bigendian=0,
                step=width * 2,
                data=np.frombuffer(mm.tobytes(), dtype=np.uint8),
            )
            msgtype = IMAGE
        self._writer.write(self._conns[self.depth_topic], bag_ns, self._serialize(image, msgtype))
        intr = depth.intrinsics
        k = np.array([intr.fx, 0, intr.cx, 0, intr.fy, intr.cy, 0, 0, 1], dtype=np.float64)
        r = np.eye(3).ravel()
        p = np.array([intr.fx, 0, intr.cx, 0, 0, intr.fy, intr.cy, 0, 0, 0, 1, 0], dtype=np.float64)
        roi = types["sensor_msgs/msg/RegionOfInterest"](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
        )
        mats = (
            {"D": np.zeros(5), "K": k, "R": r, "P": p}
            if self._ros1
            else {"d": np.zeros(5), "k": k, "r": r, "p": p}
        )
        info = types[CAMERA_INFO](
            header=self._header(stamp, self.camera_frame),
            height=intr.height_px,
            width=intr.width_px,
            distortion_model="plumb_bob",
            binning_x=0,
            binning_y=0,
            roi=roi,
            **mats,
        )
        self._writer.write(self._conns[self.camera_info_topic], bag_ns, self._serialize(info, CAMERA_INFO))
        self.depth_written += 1

    def _write_pose(self, pose: Pose, bag_ns: int) -> None:
        types = self._store.types
        frame_id = self.map_frame if pose.level == 0 else f"{self.map_frame}_level_{pose.level}"
        qx, qy, qz, qw = _quat_from_euler(pose.roll_rad, pose.pitch_rad, pose.yaw_rad)
        msg = types[POSE_STAMPED](
            header=self._header(pose.stamp_ns or bag_ns, frame_id),
            pose=types["geometry_msgs/msg/Pose"](
                position=types["geometry_msgs/msg/Point"](x=float(pose.x_m), y=float(pose.y_m), z=0.0),
                orientation=types["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw),
            ),
        )
        self._writer.write(self._conns[self.pose_topic], bag_ns, self._serialize(msg, POSE_STAMPED))
        self.poses_written += 1

    def close(self) -> None:
        """Finish the bag (writes its index); safe to call twice."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        try:
            writer.close()
        except Exception as err:  # noqa: BLE001 - rosbags WriterError, OSError
            raise BagError(f"{self.path}: cannot finish the recording ({err})") from None
        if self._single_mcap:
            inner = self._target / f"{self._target.name}.mcap"
            shutil.move(str(inner), str(self.path))
            shutil.rmtree(self._target, ignore_errors=True)
        _make_private(self.path)
