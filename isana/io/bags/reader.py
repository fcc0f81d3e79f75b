"""Reading bags: :func:`open_bag_source` opens a ROS1 ``.bag``, a ROS 2 folder (sqlite3 or MCAP)
or an ``.mcap`` file through ``rosbags``' ``AnyReader`` and yields frames in stamp order, the pose
interpolated at depth stamps; the bag's own stamps drive everything, never the wall clock."""

from __future__ import annotations

import bisect
from collections.abc import Iterator, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from isana.errors import BagError
from isana.io.bags._base import _raised_outside_isana
from isana.io.bags.interpolation import MAX_POSE_GAP_NS, MAX_POSE_HOLD_NS, _sample_track, _Track
from isana.io.bags.messages import (
    _decode_depth_or_skip,
    _pose_from_arrays,
    _scaled_intrinsics,
    _SkipFrame,
    _stamp_of,
)
from isana.io.bags.selection import _DepthChoice, _PoseChoice, _TopicSelection
from isana.io.bags.tf import _TfTree
from isana.io.sources.base import SourceStats
from isana.types import DepthFrame, Frame, Intrinsics, Pose

_BAG_HINT = "expected a ROS1 .bag, a ROS 2 bag folder (metadata.yaml) or an .mcap file"


def _repair_hint(path: Path) -> str:
    """What to do with a bag that cannot be read: usually a recording that was cut off."""
    fix = f"'isana record recover {path}'"
    if path.suffix == ".bag":
        return f"{_BAG_HINT}; a ROS1 bag cut off while recording needs {fix} (or 'rosbag reindex')"
    if path.suffix == ".mcap":
        return f"{_BAG_HINT}; an MCAP file cut off while recording needs {fix}"
    return f"{_BAG_HINT}; a ROS 2 bag cut off while recording needs {fix} (or 'ros2 bag reindex')"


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
            cut = " (a recording cut off before its end? 'isana record recover "\
                  f"{path}')" if list(path.glob("*.mcap")) else ""
            raise BagError(f"{path}: is a folder but not a ROS 2 bag (no metadata.yaml inside{cut}); "
                           f"{_BAG_HINT}")
        return
    if path.suffix not in {".bag", ".mcap", ".db3"}:
        raise BagError(f"{path}: unknown bag file type {path.suffix!r}; {_BAG_HINT}")
    if path.stat().st_size == 0:
        raise BagError(f"{path}: the file is empty; {_BAG_HINT}")


class BagSource(_TopicSelection):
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
        self._pose_frames_list: Sequence[Pose] = []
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
            if conn.msgtype != msgtype:  # one topic, two types: the first is read, said once
                self.stats.warn(f"{self.path.name}: topic {conn.topic} also carries {conn.msgtype} "
                                f"messages besides {msgtype}; only the {msgtype} ones are read")
                continue
            topics[conn.topic] = (msgtype, count + int(conn.msgcount or 0))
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
