"""A live ROS 2 system through the MCAP file ``ros2 bag record -s mcap`` is writing.

:class:`McapFollowSource` tails a growing MCAP file: it parses records as they are flushed
(chunks uncompressed, zstd or lz4), deserialises depth, camera info and pose messages with the
schemas the file carries, and yields frames in stamp order through a short re-order window
(``latency_s``) so a depth image can take the pose interpolated around its stamp. It ends at the
file's footer, or when nothing new arrives for ``idle_timeout_s``.

On the robot: ``ros2 bag record -s mcap -o live /camera/depth/image_rect_raw
/camera/depth/camera_info /pose`` and ``--source live:ros2:live/live_0.mcap``.
"""

from __future__ import annotations

import importlib
import math
import struct
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from isana.errors import BagError, SensorLost
from isana.io.sources.base import CAMERA_INFO_TYPE, IMAGE_TYPE, POSE_TYPES, SourceStats
from isana.io.sources.sync import FrameSynchroniser, TfChainTracker
from isana.types import Frame

__all__ = ["MCAP_MAGIC", "McapFollowSource", "McapRecord", "parse_mcap_records"]

MCAP_MAGIC = b"\x89MCAP0\r\n"
_OP_HEADER, _OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK, _OP_DATA_END = 1, 2, 3, 4, 5, 6, 15

_TF_TYPES = ("tf2_msgs/msg/TFMessage", "tf/msg/tfMessage")
_IMAGE = IMAGE_TYPE
_COMPRESSED = "sensor_msgs/msg/CompressedImage"
_CAMERA_INFO = CAMERA_INFO_TYPE
_POSE_TYPES = POSE_TYPES


@dataclass(frozen=True, slots=True)
class McapRecord:
    """One top-level or chunk-inner record: its opcode and content bytes."""

    opcode: int
    content: bytes


def _string(buf: bytes, pos: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    pos += 4
    return buf[pos : pos + n].decode("utf-8"), pos + n


def _decompress(kind: str, data: bytes, size: int) -> bytes:
    if kind == "":
        return data
    if kind == "zstd":
        try:
            zstd = importlib.import_module("compression.zstd")  # Python 3.14
        except ImportError:
            zstd = importlib.import_module("backports.zstd")
        return bytes(zstd.decompress(data))
    if kind == "lz4":
        lz4_frame = importlib.import_module("lz4.frame")
        return bytes(lz4_frame.decompress(data))
    raise BagError(f"MCAP chunk compression {kind!r} is not supported (expected none, zstd or lz4)")


def parse_mcap_records(buf: bytes, pos: int = 0) -> tuple[list[McapRecord], int]:
    """Complete records in ``buf`` from ``pos`` (chunks expanded); returns them and the next position.

    A record cut off at the end of ``buf`` is left for later: the position stops before it.
    """
    out: list[McapRecord] = []
    while pos + 9 <= len(buf):
        opcode = buf[pos]
        (length,) = struct.unpack_from("<Q", buf, pos + 1)
        end = pos + 9 + length
        if end > len(buf):
            break
        content = buf[pos + 9 : end]
        if opcode == _OP_CHUNK:
            _start, _end, size = struct.unpack_from("<QQQ", content, 0)
            cpos = 8 * 3 + 4
            compression, cpos = _string(content, cpos)
            (rec_len,) = struct.unpack_from("<Q", content, cpos)
            cpos += 8
            inner = _decompress(compression, content[cpos : cpos + rec_len], size)
            records, _ = parse_mcap_records(inner, 0)
            out.extend(records)
        else:
            out.append(McapRecord(opcode, content))
        pos = end
    return out, pos


@dataclass
class _Channel:
    topic: str
    msgtype: str


class McapFollowSource:
    """Frames from an MCAP file that another process is still writing."""

    def __init__(
        self,
        path: str | Path,
        *,
        depth_topic: str | None = None,
        pose_topic: str | None = None,
        pose_frames: tuple[str, str] | str | None = None,
        latency_s: float = 0.3,
        poll_s: float = 0.05,
        idle_timeout_s: float = 5.0,
        wait_for_file_s: float = 10.0,
        sleep: Callable[[float], None] = time.sleep,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        from isana.io.bags import CdrDecoder

        self.path = Path(path)
        self.depth_topic = depth_topic
        self.pose_topic = pose_topic
        if isinstance(pose_frames, str):
            parts = [p.strip() for p in pose_frames.split(",")]
            if len(parts) != 2 or not all(parts):
                raise BagError(f"pose frames {pose_frames!r}: expected PARENT,CHILD (e.g. map,base_link)")
            pose_frames = (parts[0], parts[1])
        self.pose_frames = pose_frames
        #: the /tf chain followed when there is no pose topic (or the frames were named)
        self.tf = TfChainTracker(pose_frames) if pose_topic is None else None
        self._tf_channel = False
        self.latency_ns = int(latency_s * 1e9)
        self.poll_s = poll_s
        self.idle_timeout_s = idle_timeout_s
        self.wait_for_file_s = wait_for_file_s
        self.stats = SourceStats()
        self._sleep = sleep
        self._clock = clock
        self._decoder = CdrDecoder()
        self._schemas: dict[int, tuple[str, str, str]] = {}
        self._channels: dict[int, _Channel] = {}
        self._closed = False
        self._sync = FrameSynchroniser(self.stats, self.latency_ns, require_pose=self._has_pose_source)

    def describe(self) -> str:
        """What is followed, in one line."""
        depth = self.depth_topic or "the first depth image topic"
        if self.pose_topic:
            pose = self.pose_topic
        elif self.tf is not None and self.pose_frames is not None:
            pose = f"/tf {self.tf.label}"
        elif self.tf is not None:
            pose = f"the first pose topic, else /tf {self.tf.label}"
        else:
            pose = "the first pose topic"
        return f"live ROS 2 recording {self.path}: depth from {depth}, pose from {pose}"

    def close(self) -> None:
        """Stop following the file; safe to call twice."""
        self._closed = True

    # ---------------------------------------------------------------- topics

    def _wants_depth(self, ch: _Channel) -> bool:
        if self.depth_topic is not None:
            return ch.topic == self.depth_topic
        if ch.msgtype in (_IMAGE, _COMPRESSED) and "depth" in ch.topic.lower():
            self.depth_topic = ch.topic
            return True
        return False

    def _has_pose_source(self) -> bool:
        """Whether depth frames must wait for a pose: a pose topic, or a /tf stream to follow."""
        return self.pose_topic is not None or (self.tf is not None and self._tf_channel)

    def _wants_pose(self, ch: _Channel) -> bool:
        if self.pose_topic is not None:
            return ch.topic == self.pose_topic
        if self.pose_frames is not None:
            return False
        if ch.msgtype in _POSE_TYPES:
            self.pose_topic = ch.topic
            return True
        return False

    def _handle(self, record: McapRecord) -> bool:
        """Take one record; False at the footer (the recording is finished)."""
        c = record.content
        if record.opcode == _OP_FOOTER:
            return False
        if record.opcode == _OP_SCHEMA:
            (sid,) = struct.unpack_from("<H", c, 0)
            name, pos = _string(c, 2)
            encoding, pos = _string(c, pos)
            (n,) = struct.unpack_from("<I", c, pos)
            data = c[pos + 4 : pos + 4 + n].decode("utf-8", errors="replace")
            self._schemas[sid] = (name, encoding, data)
        elif record.opcode == _OP_CHANNEL:
            cid, sid = struct.unpack_from("<HH", c, 0)
            topic, _ = _string(c, 4)
            name, encoding, data = self._schemas.get(sid, ("", "", ""))
            if name:
                self._decoder.register(name, encoding, data)
            self._channels[cid] = _Channel(topic, name)
            if name in _TF_TYPES and topic.lstrip("/") == "tf":
                self._tf_channel = True
            if self.pose_topic is None and self.pose_frames is None and name in _POSE_TYPES:
                self.pose_topic, self.tf = topic, None  # a pose topic beats /tf
        elif record.opcode == _OP_MESSAGE:
            cid, _seq, log_ns, _pub = struct.unpack_from("<HIQQ", c, 0)
            ch = self._channels.get(cid)
            if ch is not None:
                self._message(ch, c[22:], int(log_ns))
        return True

    def _tf_message(self, ch: _Channel, raw: bytes, log_ns: int) -> None:
        assert self.tf is not None
        try:
            msg = self._decoder.decode(raw, ch.msgtype)
        except ValueError as err:
            self.stats.skip(f"{ch.topic}: message cannot be decoded", str(err))
            return
        static = ch.topic.endswith("tf_static")
        for tr in msg.transforms:
            t, r = tr.transform.translation, tr.transform.rotation
            xyz = np.array([t.x, t.y, t.z], dtype=np.float64)
            quat = np.array([r.x, r.y, r.z, r.w], dtype=np.float64)
            norm = math.hypot(*quat.tolist())
            if not (math.isfinite(float(xyz.sum())) and math.isfinite(norm)) or norm < 1e-6:
                continue
            stamp = int(tr.header.stamp.sec) * 1_000_000_000 + int(tr.header.stamp.nanosec) or log_ns
            pose = self.tf.add(
                str(tr.header.frame_id), str(tr.child_frame_id), stamp, xyz, quat / norm, static=static
            )
            if pose is not None:
                self._sync.add_pose(pose)

    def _message(self, ch: _Channel, raw: bytes, log_ns: int) -> None:
        from isana.io.bags import decode_depth, intrinsics_from_camera_info, pose_from_message

        if self.tf is not None and ch.msgtype in _TF_TYPES and ch.topic.lstrip("/") in ("tf", "tf_static"):
            self._tf_message(ch, raw, log_ns)
            return

        kind = (
            "info"
            if ch.msgtype == _CAMERA_INFO
            else "depth"
            if self._wants_depth(ch)
            else "pose"
            if self._wants_pose(ch)
            else None
        )
        if kind is None:
            return
        try:
            msg = self._decoder.decode(raw, ch.msgtype)
        except ValueError as err:
            self.stats.skip(f"{ch.topic}: message cannot be decoded", str(err))
            return
        header = msg.header.stamp
        stamp = int(header.sec) * 1_000_000_000 + int(header.nanosec) or log_ns
        if kind == "info":
            intr = intrinsics_from_camera_info(msg)
            if intr is not None:
                self._sync.intrinsics = intr
            return
        if kind == "pose":
            pose = pose_from_message(msg, ch.msgtype, stamp)
            if pose is None:
                self.stats.skip("invalid pose (NaN or zero quaternion)", ch.topic)
                return
            self._sync.add_pose(pose)
        else:
            try:
                depth, scale = decode_depth(msg, ch.msgtype)
            except ValueError as err:
                self.stats.skip("unusable depth image", str(err))
                return
            self._sync.add_depth(stamp, depth, scale)

    def __iter__(self) -> Iterator[Frame]:
        start = self._clock()
        while not self.path.exists():
            if self._closed:
                return
            if self._clock() - start > self.wait_for_file_s:
                raise SensorLost(
                    f"{self.path}: the recording did not appear within {self.wait_for_file_s:g} s; "
                    "start 'ros2 bag record -s mcap' first"
                )
            self._sleep(self.poll_s)
        buf = b""  # bytes not parsed yet
        started = False  # the magic bytes have been checked
        last_data = self._clock()
        with self.path.open("rb") as fh:
            while not self._closed:
                chunk = fh.read(1 << 20)
                if chunk:
                    buf += chunk
                    last_data = self._clock()
                if not started and len(buf) >= len(MCAP_MAGIC):
                    if not buf.startswith(MCAP_MAGIC):
                        raise BagError(
                            f"{self.path}: not an MCAP file (bad magic bytes); record with "
                            "'ros2 bag record -s mcap'"
                        )
                    buf, started = buf[len(MCAP_MAGIC) :], True
                if started:
                    try:
                        records, used = parse_mcap_records(buf, 0)
                    except Exception as err:  # noqa: BLE001 - struct, UTF-8, zstd and lz4 errors of damaged bytes
                        raise BagError(
                            f"{self.path}: corrupt MCAP record ({type(err).__name__}: {err}); the recording "
                            "is damaged"
                        ) from None
                    buf = buf[used:]
                    finished = False
                    for record in records:
                        try:
                            more = self._handle(record)
                        except (struct.error, UnicodeDecodeError, IndexError, BagError) as err:
                            self.stats.skip("corrupt MCAP record", f"opcode {record.opcode}: {err}")
                            continue
                        if not more:
                            finished = True
                            break
                        if record.opcode == _OP_MESSAGE:
                            yield from self._sync.ready(flush=False)  # in arrival order, as a live stream
                    yield from self._sync.ready(flush=finished)
                    if finished:
                        return
                if not chunk:
                    if self._clock() - last_data > self.idle_timeout_s:
                        self.stats.warn(f"{self.path}: no new data for {self.idle_timeout_s:g} s; stopping")
                        yield from self._sync.ready(flush=True)
                        return
                    self._sleep(self.poll_s)
        yield from self._sync.ready(flush=True)
