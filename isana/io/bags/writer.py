"""Writing bags: :class:`BagRecorder` records depth (``sensor_msgs/Image`` ``16UC1`` or PNG
``CompressedImage``), camera info and pose (``geometry_msgs/PoseStamped``) with ``rosbags``'
writers, ROS1 for ``.bag``, otherwise ROS 2 MCAP."""

from __future__ import annotations

import contextlib
import shutil
import struct
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from isana.errors import BagError
from isana.io.bags.messages import CAMERA_INFO, COMPRESSED_IMAGE, IMAGE, POSE_STAMPED, _quat_from_euler
from isana.types import DepthFrame, Frame, Pose

#: a ROS1 chunk is written (and flushed) once it holds this much: about one 640×480 depth frame
_CHUNK_BYTES = 256 * 1024


#: the file isana puts in every ROS 2 bag folder it writes, so it removes only its own
MARKER = ".isana-recording"


def remove_recording(path: Path) -> None:
    """Remove a recording isana wrote (to replace it): a ``.bag``/``.mcap`` file, or a folder
    holding :data:`MARKER`, and then only the files a recording holds. BagError for anything
    else: a folder of the user's is never deleted."""
    if path.is_symlink() or path.is_file():
        if path.suffix not in (".bag", ".mcap") and not path.is_symlink():
            raise BagError(f"{path}: is not a bag isana wrote (not .bag or .mcap); remove it yourself "
                           "or choose another name")
        path.unlink()
        return
    if not path.is_dir():
        return
    if not (path / MARKER).is_file():
        raise BagError(f"{path}: is a folder isana did not write (no {MARKER} in it); remove it "
                       "yourself or choose another name")
    ours = [p for p in path.iterdir()
            if p.is_file() and (p.name in (MARKER, "metadata.yaml") or p.suffix in (".mcap", ".db3"))]
    others = [p.name for p in path.iterdir() if p not in ours]
    if others:
        raise BagError(f"{path}: also holds {', '.join(sorted(others)[:3])}, which isana did not "
                       "write; remove them yourself or choose another name")
    for p in ours:
        p.unlink()
    path.rmdir()


def _make_private(path: Path) -> None:
    """Owner-only modes for a recording: 0600 files, 0700 folders (best effort)."""
    with contextlib.suppress(OSError):
        if path.is_dir():
            path.chmod(0o700)
            for child in path.iterdir():
                child.chmod(0o600)
        elif path.exists():
            path.chmod(0o600)


def _flushing_ros1_writer_class() -> type:
    """rosbags' ROS1 writer, made crash-safe and constant-memory.

    Every chunk is flushed to the OS as soon as it is written (a SIGKILL loses at most the open
    chunk, under a frame), and a written chunk keeps only its per-connection message counts, not
    one (time, offset) pair per message: the index at close needs no more.
    """
    from rosbags.rosbag1 import Writer

    class FlushingWriter(Writer):  # type: ignore[misc]
        def __init__(self, path: Path) -> None:
            super().__init__(path)
            self.chunk_threshold = _CHUNK_BYTES

        def write_chunk(self, chunk: Any) -> None:
            super().write_chunk(chunk)
            if chunk.pos != -1:  # written: keep what the index at close needs, no more
                i = next(i for i in range(len(self.chunks) - 1, -1, -1) if self.chunks[i] is chunk)
                self.chunks[i] = _DoneChunk(  # type: ignore[call-overload]
                    chunk.pos, chunk.start, chunk.end,
                    {cid: _Count(len(v)) for cid, v in chunk.connections.items()})
            assert self.bio is not None
            self.bio.flush()

    return FlushingWriter


class _DoneChunk:
    """A chunk already on disk, as rosbags' writer's close() reads it (pos, start, end and the
    message count per connection)."""

    __slots__ = ("connections", "end", "pos", "start")

    def __init__(self, pos: int, start: int, end: int, connections: dict[int, _Count]) -> None:
        self.pos, self.start, self.end, self.connections = pos, start, end, connections


class _Count(list):  # type: ignore[type-arg]
    """Stands for a written chunk's message list: only its length is used again."""

    __slots__ = ("_n",)

    def __init__(self, n: int) -> None:
        super().__init__()
        self._n = n

    def __len__(self) -> int:
        return self._n


def _FlushingRos1Writer(path: Path) -> Any:  # noqa: N802 - a class made on first use
    return _flushing_ros1_writer_class()(path)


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
        if exc_type is not None and self.frames_written == 0:
            self.abort()  # a refused import or session leaves no empty bag behind
            return
        self.close()

    def abort(self) -> None:
        """Stop and remove the bag this recorder created (nothing else); safe to call twice."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        with contextlib.suppress(Exception):
            writer.close()
        with contextlib.suppress(OSError):
            if self._target.is_dir():
                shutil.rmtree(self._target)
            else:
                self._target.unlink()

    def open(self) -> None:
        """Create the bag; BagError when it exists already or cannot be created."""
        from rosbags.typesys import Stores, get_typestore

        if self.path.exists() or self.path.is_symlink():
            raise BagError(f"{self.path}: exists already; choose a new name for the recording "
                           f"(if it was cut off, 'isana record recover {self.path}' makes it replayable)")
        if self._single_mcap and self._target.exists():
            raise BagError(f"{self._target}: a recording to {self.path.name} was cut off and is kept; "
                           f"run 'isana record recover {self.path}' or remove it, then record again")
        if not self.path.parent.is_dir():
            raise BagError(f"{self.path}: the folder {self.path.parent} does not exist")
        try:
            if self._ros1:
                from rosbags.rosbag1 import Writer as Writer1

                self._store = get_typestore(Stores.ROS1_NOETIC)
                self._writer = _FlushingRos1Writer(self.path)
                if self.compression != "none":
                    self._writer.set_compression(Writer1.CompressionFormat[self.compression.upper()])
            else:
                from rosbags.rosbag2 import StoragePlugin
                from rosbags.rosbag2 import Writer as Writer2

                self._store = get_typestore(Stores.ROS2_HUMBLE)
                self._writer = Writer2(self._target, version=8, storage_plugin=StoragePlugin.MCAP)
                if self.compression == "zstd":
                    from rosbags.rosbag2 import CompressionFormat, CompressionMode

                    self._writer.set_compression(CompressionMode.MESSAGE, CompressionFormat.ZSTD)
            self._writer.open()
            if self._target.is_dir():  # what 'import --force' may remove: recognised by this
                (self._target / MARKER).write_text("a recording made by isana\n", encoding="utf-8")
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
            if frame.depth is not None:
                self._flush()
        except OSError as err:
            raise BagError(f"{self.path}: cannot write the recording ({err})") from None
        self.frames_written += 1
        self._last_ns = max(self._last_ns, stamp)

    def _flush(self) -> None:
        """End the open chunk and hand it to the OS, so a SIGKILL loses at most one frame.

        rosbags' writers only write a chunk once it holds 1 MB and keep the file buffered;
        the chunk and buffer attributes used here are theirs (rosbags 0.11).
        """
        if self._ros1:
            chunk = self._writer.chunks[-1]
            if chunk.data.tell():
                self._writer.write_chunk(chunk)
            return
        storage: Any = getattr(self._writer, "storage", None)
        pending: Any = getattr(storage, "chunk", None)
        if pending is not None and pending.bio.tell():
            storage.close_chunk()
            storage.bio.flush()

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
