"""Reading stamped trajectories for ``isana localize eval``: bags, CSV and TUM text files.

Bags (ROS1 ``.bag``, ROS2 folders) are read with rosbags' ``AnyReader``; a pose topic may carry
``geometry_msgs/PoseStamped``, ``PoseWithCovarianceStamped`` or ``nav_msgs/Odometry`` (stamps
from the message header, else the bag's receive time). CSV files need a header with a time
column (``t``, ``t_s``, ``time``, ``timestamp`` or ``stamp_ns``) and ``x``, ``y`` (``z``
optional; ``x_m`` … accepted too). Other text files are read as TUM
(``timestamp tx ty tz qx qy qz qw``, ``#`` comments).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np

from isana.errors import BagError, InputFileError
from isana.localization.trajectory import Trajectory

__all__ = ["POSE_TYPES", "list_pose_topics", "read_trajectory", "split_source"]

#: message types holding a pose, and how to reach the position inside each
POSE_TYPES: dict[str, tuple[str, ...]] = {
    "geometry_msgs/msg/PoseStamped": ("pose", "position"),
    "geometry_msgs/msg/PoseWithCovarianceStamped": ("pose", "pose", "position"),
    "nav_msgs/msg/Odometry": ("pose", "pose", "position"),
}
_BAG_SUFFIXES = (".bag", ".mcap", ".db3")
_TIME_COLUMNS = ("t", "t_s", "time", "timestamp", "stamp_s", "stamp_ns", "#timestamp")
#: positions farther than this from the origin are no trajectory of a walk (1e308 would overflow
#: the alignment's squares); the Earth's circumference, generous for any map frame
MAX_POSITION_M = 4.0e7


def split_source(text: str) -> tuple[Path, str | None]:
    """``"run.bag#ORB-SLAM"`` -> (Path("run.bag"), "ORB-SLAM"); no ``#``: no topic."""
    if "#" in text:
        path, topic = text.rsplit("#", 1)
        return Path(path), topic or None
    return Path(text), None


def _is_bag(path: Path) -> bool:
    return path.is_dir() or path.suffix.lower() in _BAG_SUFFIXES


def _open_reader(path: Path) -> Any:
    from rosbags.highlevel import AnyReader

    try:
        return AnyReader([path])
    except Exception as err:  # noqa: BLE001 - rosbags raises several unrelated types here
        raise BagError(f"{path}: cannot open the bag ({err}); expected a ROS1 .bag or a ROS2 bag "
                       "folder") from None


def list_pose_topics(path: str | Path) -> dict[str, str]:
    """Topic -> message type of every pose-carrying topic in a bag."""
    p = Path(path)
    reader = _open_reader(p)
    try:
        reader.open()
    except Exception as err:  # noqa: BLE001 - rosbags' errors are translated into ours here
        raise BagError(f"{p}: cannot read the bag ({err})") from None
    try:
        return {c.topic: c.msgtype for c in reader.connections if c.msgtype in POSE_TYPES}
    finally:
        reader.close()


def _read_bag(path: Path, topic: str | None) -> Trajectory:
    reader = _open_reader(path)
    try:
        reader.open()
    except Exception as err:  # noqa: BLE001
        raise BagError(f"{path}: cannot read the bag ({err})") from None
    try:
        topics = {c.topic: c.msgtype for c in reader.connections if c.msgtype in POSE_TYPES}
        if topic is None:
            if len(topics) != 1:
                listed = ", ".join(sorted(topics)) or "none"
                raise BagError(f"{path}: {len(topics)} pose topics ({listed}); choose one as "
                               f"{path}#TOPIC")
            topic = next(iter(topics))
        if topic not in topics:
            alt = topic.lstrip("/") if topic.startswith("/") else "/" + topic
            if alt in topics:
                topic = alt
            else:
                listed = ", ".join(sorted(topics)) or "none"
                raise BagError(f"{path}: no pose topic {topic!r}; pose topics: {listed}")
        fields = POSE_TYPES[topics[topic]]
        conns = [c for c in reader.connections if c.topic == topic]
        stamps: list[float] = []
        rows: list[tuple[float, float, float]] = []
        for conn, bag_ns, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            header = getattr(msg, "header", None)
            stamp = getattr(header, "stamp", None)
            t = (stamp.sec + stamp.nanosec * 1e-9) if stamp is not None else 0.0
            if t == 0.0:
                t = bag_ns * 1e-9
            pos = msg
            for name in fields:
                pos = getattr(pos, name)
            stamps.append(t)
            rows.append((float(pos.x), float(pos.y), float(pos.z)))
    finally:
        reader.close()
    if not rows:
        raise BagError(f"{path}: topic {topic!r} has no messages")
    return Trajectory(np.array(stamps), np.array(rows), name=topic)


def _read_csv(path: Path, lines: list[str]) -> Trajectory:
    reader = csv.reader(lines)
    header = [h.strip().lower() for h in next(reader)]
    tcol = next((c for c in _TIME_COLUMNS if c in header), None)

    def col(*names: str) -> int | None:
        return next((header.index(n) for n in names if n in header), None)

    ix, iy, iz = col("x", "x_m", "tx"), col("y", "y_m", "ty"), col("z", "z_m", "tz")
    if tcol is None or ix is None or iy is None:
        raise InputFileError(f"{path}:1: header {','.join(header)} needs a time column "
                             f"({', '.join(_TIME_COLUMNS[:5])}) and x, y")
    it = header.index(tcol)
    factor = 1e-9 if tcol == "stamp_ns" else 1.0
    stamps, rows = [], []
    for lineno, row in enumerate(reader, 2):
        if not row or not "".join(row).strip():
            continue
        try:
            t = float(row[it]) * factor
            x, y = float(row[ix]), float(row[iy])
            z = float(row[iz]) if iz is not None and iz < len(row) and row[iz].strip() else 0.0
        except (ValueError, IndexError):
            raise InputFileError(f"{path}:{lineno}: expected numbers in the time, x and y columns") \
                from None
        stamps.append(t)
        rows.append((x, y, z))
    return Trajectory(np.array(stamps), np.array(rows).reshape(-1, 3), name=path.stem)


def _read_tum(path: Path, lines: list[str]) -> Trajectory:
    stamps, rows = [], []
    for lineno, line in enumerate(lines, 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        parts = s.replace(",", " ").split()
        try:
            values = [float(v) for v in parts[:4]]
        except ValueError:
            raise InputFileError(f"{path}:{lineno}: expected 'timestamp tx ty tz ...' (TUM format) or a "
                                 "CSV with a header") from None
        if len(values) < 3:
            raise InputFileError(f"{path}:{lineno}: expected at least 'timestamp tx ty'")
        stamps.append(values[0])
        rows.append((values[1], values[2], values[3] if len(values) > 3 else 0.0))
    return Trajectory(np.array(stamps), np.array(rows).reshape(-1, 3), name=path.stem)


def read_trajectory(source: str | Path, topic: str | None = None) -> Trajectory:
    """A trajectory from a bag (``topic`` or ``PATH#TOPIC``), a CSV or a TUM text file."""
    path, hash_topic = split_source(str(source)) if isinstance(source, str) else (Path(source), None)
    topic = topic or hash_topic
    if not path.exists():
        raise InputFileError(f"{path}: no such trajectory file or bag; check the path")
    if _is_bag(path):
        traj = _read_bag(path, topic)
    else:
        try:
            text = path.read_text(encoding="utf-8-sig")
        except UnicodeDecodeError:
            raise InputFileError(f"{path}: not a text trajectory or a bag") from None
        lines = [ln for ln in text.splitlines() if ln.strip()]
        if not lines:
            raise InputFileError(f"{path}: empty trajectory file")
        first = lines[0].strip().lower()
        is_csv = "," in first and any(ch.isalpha() for ch in first.replace("#", ""))
        traj = _read_csv(path, lines) if is_csv else _read_tum(path, lines)
    if len(traj) == 0:
        raise InputFileError(f"{path}: no poses")
    if not (np.all(np.isfinite(traj.stamps_s)) and np.all(np.isfinite(traj.positions_m))):
        raise InputFileError(f"{path}: stamps and positions must be finite numbers")
    far = float(np.max(np.abs(traj.positions_m))) if traj.positions_m.size else 0.0
    if far > MAX_POSITION_M:
        raise InputFileError(f"{path}: a position {far:.3g} m from the origin; expected a trajectory "
                             f"within {MAX_POSITION_M:g} m (is a column in another unit?)")
    if not math.isfinite(float(traj.stamps_s[0])):
        raise InputFileError(f"{path}: bad first stamp")
    return traj
