"""Topic selection: which depth, camera-info and pose streams of a bag to read, found by message
type when not given (a map-frame pose first, then odometry, then the longest /tf chain)."""

from __future__ import annotations

import math
import re
from array import array
from dataclasses import dataclass, field

import numpy as np

from isana.errors import BagError
from isana.io.bags.interpolation import _poses_of_track, _track_of_arrays
from isana.io.bags.messages import (
    _GROUND_TRUTH,
    _POSE_TYPES,
    CAMERA_INFO,
    COMPRESSED_IMAGE,
    DEPTH_ENCODINGS,
    IMAGE,
    ODOMETRY,
    _frame_of,
    _pose_parts,
    _stamp_of,
    intrinsics_from_camera_info,
)
from isana.io.bags.tf import _chain_text, _TfReading, _TfTree
from isana.types import Intrinsics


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



class _TopicSelection(_TfReading):
    """Chooses the streams (and says which, and which others there were) when a bag is opened."""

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
        value = getattr(first[0], "encoding" if msgtype == IMAGE else "format", None)
        return None if value is None else str(value)

    @staticmethod
    def _is_depth_encoding(topic: str, msgtype: str, encoding: str) -> bool:
        if msgtype == IMAGE:
            return encoding in DEPTH_ENCODINGS
        fmt = encoding.lower()
        return "png" in fmt and (
            "depth" in topic.lower() or "16uc1" in fmt or "compresseddepth" in fmt or "32fc1" in fmt
        )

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
            frame_id = _frame_of(first[0]) if first else ""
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
        candidates = self._pose_candidates(tf)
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

    def _pose_candidates(self, tf: _TfTree) -> list[_PoseChoice]:
        """Every pose topic and /tf chain in the bag, ranked (map frame first)."""
        candidates: list[_PoseChoice] = []
        for topic, (msgtype, count) in sorted(self._topics.items()):
            if msgtype not in _POSE_TYPES or count == 0:
                continue
            first = self._first_message(topic)
            if first is None:
                continue
            frame_id = _frame_of(first[0])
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
        return candidates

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
                intr = intrinsics_from_camera_info(msg)
            except Exception:  # noqa: BLE001 - a corrupt or mistyped camera_info is skipped
                continue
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
            stamps, xyzs, quats = array("q"), array("d"), array("d")  # 64 bytes a pose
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
                stamps.append(stamp)
                xyzs.extend(xyz.tolist())
                quats.extend((quat / norm).tolist())
            self._track = _track_of_arrays(
                np.frombuffer(stamps, np.int64) if stamps else np.zeros(0, np.int64),
                np.frombuffer(xyzs, np.float64).reshape(-1, 3) if xyzs else np.zeros((0, 3)),
                np.frombuffer(quats, np.float64).reshape(-1, 4).copy() if quats else np.zeros((0, 4)),
                self.stats, self._pose.topic, frame_id=frame_id, child=child)
        else:
            self._track = self._chain_track(tf, self._pose.links)
        if self._track.size == 0:
            raise BagError(f"{self.path}: pose source {self._pose.label} holds no usable poses")
        self._pose_frames_list = _poses_of_track(self._track)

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
