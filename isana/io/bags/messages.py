"""ROS message conversions: pose, camera info and depth messages to ISANA types, CDR decoding.

Quaternions are ``(x, y, z, w)``. A pose in an ``..._optical_frame`` child frame is turned into
the body convention (x forward, y left, z up) before its yaw, pitch and roll are taken.
"""

from __future__ import annotations

import math
import re
import struct
from typing import Any

import numpy as np

from isana.errors import BagError
from isana.types import Intrinsics, Pose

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
    """The header stamp in ns; 0 when the message has none (or not the fields its type says)."""
    try:
        stamp = msg.header.stamp
        return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
    except (AttributeError, TypeError, ValueError, OverflowError):
        return 0


def _frame_of(msg: Any) -> str:
    """The header's frame id without a leading slash; "" when there is none."""
    try:
        return str(msg.header.frame_id).lstrip("/")
    except (AttributeError, TypeError, ValueError):
        return ""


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
    """Pinhole intrinsics of a CameraInfo message (ROS1 ``K`` or ROS 2 ``k``); None when unset
    (or when the message lacks the fields its type promises)."""
    try:
        k = msg.k if hasattr(msg, "k") else msg.K
        k = np.asarray(k, dtype=np.float64).ravel()
        width, height = int(msg.width), int(msg.height)
    except (AttributeError, TypeError, ValueError, OverflowError):
        return None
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
    if msgtype not in (IMAGE, COMPRESSED_IMAGE):
        raise ValueError(f"{msgtype} is not a depth image type")
    try:
        return _decode_depth_or_skip(msg, msgtype)
    except _SkipFrame as err:
        raise ValueError(f"{err.reason}" + (f" ({err.detail})" if err.detail else "")) from None


def _decode_depth_or_skip(msg: Any, msgtype: str) -> tuple[np.ndarray, float]:
    try:
        if msgtype == IMAGE:
            return _decode_image(msg)
        return _decode_png_depth(msg)
    except (AttributeError, TypeError, OverflowError) as err:  # a definition that does not match
        raise _SkipFrame("depth message does not match its type", type(err).__name__) from None


def _scaled_intrinsics(intr: Intrinsics, width: int, height: int) -> Intrinsics:
    if intr.width_px == width and intr.height_px == height:
        return intr
    sx, sy = width / intr.width_px, height / intr.height_px
    return Intrinsics(width, height, intr.fx * sx, intr.fy * sy, intr.cx * sx, intr.cy * sy)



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

    @property
    def typestore(self) -> Any:
        """The rosbags typestore holding the standard and the registered types."""
        return self._store

    def rihs01(self, msgtype: str) -> str:
        """The ROS 2 type hash of a known or registered type (what a ROS 2 bag's metadata names)."""
        return str(self._store.hash_rihs01(msgtype))

    def decode(self, raw: bytes | memoryview, msgtype: str) -> Any:
        """The message object; ValueError when the bytes do not match the type."""
        try:
            return self._store.deserialize_cdr(bytes(raw), msgtype)
        except Exception as err:  # noqa: BLE001 - SerdeError and struct errors
            raise ValueError(f"cannot decode {msgtype}: {err}") from None



#: public names for the conversions other packages (the live sources) share
pose_from_arrays = _pose_from_arrays
quat_multiply = _quat_multiply
quat_rotate = _quat_rotate
