"""Depth datasets with camera poses, read as frames: Microsoft 7-Scenes and TUM RGB-D.

* **7-Scenes** (and the andyzeng/tsdf-fusion excerpt of it): ``frame-NNNNNN.depth.png`` (16-bit
  millimetres, 65535 = invalid), ``frame-NNNNNN.pose.txt`` (4×4 camera-to-world, metres), an
  optional ``camera-intrinsics.txt`` (3×3 K; 7-Scenes' nominal 585/585/320/240 otherwise), either
  in the folder itself or in ``seq-XX`` sub-folders. Frames are 30 Hz; stamps are frame number / 30 s.
  The world frame is KinectFusion's (the first camera's optical frame), which is not level: a
  camera looking down 27° at a counter makes a world tilted 27°. So the world's up is found
  from the frames themselves (floor and table normals, :func:`~isana.perception.floor.level_sequence`
  on up to 40 frames spread over the sequence) and the world turned z-up (x along the first
  camera's heading, y left, as ROS) before each camera pose becomes a :class:`Pose` with its
  true roll and pitch; when no level surface is seen, the first camera is taken as level.
* **TUM RGB-D**: ``depth.txt`` (``stamp path`` lines), ``depth/*.png`` (16-bit, 5000 per metre),
  ``groundtruth.txt`` (``stamp tx ty tz qx qy qz qw``, the optical centre in the motion-capture
  world, z up); the ground truth is interpolated at each depth stamp. Intrinsics are TUM's
  per-sensor values when the folder name says ``freiburg1/2/3``, else the ROS default 525/525.

Depth is delivered as ``uint16`` millimetres (``depth_scale_m`` 0.001), as a 16UC1 bag stores it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from isana.errors import InputFileError, UsageError
from isana.io.sources.base import SourceStats
from isana.types import DepthFrame, Frame, Intrinsics, Pose

__all__ = ["DATASET_KINDS", "DatasetSource", "open_dataset"]

DATASET_KINDS = ("7scenes", "tum")
_SEVEN_SCENES_K = Intrinsics(640, 480, 585.0, 585.0, 320.0, 240.0)
_TUM_K = {
    "freiburg1": (517.3, 516.5, 318.6, 255.3),
    "freiburg2": (520.9, 521.0, 325.1, 249.7),
    "freiburg3": (535.4, 539.2, 320.1, 247.6),
}
_TUM_DEFAULT_K = (525.0, 525.0, 319.5, 239.5)
#: body (x forward, y left, z up) vectors to optical (x right, y down, z forward) vectors
_OPTICAL_FROM_BODY = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
_FRAME_NAME = re.compile(r"frame-(\d+)\.depth\.png$")


def _planar_pose(world_from_optical: np.ndarray, position: np.ndarray, stamp_ns: int) -> Pose:
    """The floor point, heading and tilt of a camera whose optical-frame rotation is given (z-up world)."""
    r = world_from_optical @ _OPTICAL_FROM_BODY  # world_from_body
    yaw = math.atan2(r[1, 0], r[0, 0])
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    roll = math.atan2(r[2, 1], r[2, 2])
    return Pose(float(position[0]), float(position[1]), yaw, 0, stamp_ns, roll, pitch)


_MAX_STAMP_S = 1e11  # seconds: Unix time for the next thousand years
_MAX_LIST_BYTES = 64 * 1024 * 1024


def _read_listing(path: Path, what: str) -> str:
    """A dataset's text file: a regular UTF-8 file of bounded size, else one clear error."""
    from isana.io.safe_files import read_regular_text

    return read_regular_text(path, what, max_bytes=_MAX_LIST_BYTES, error=InputFileError)


def _read_png(path: Path) -> np.ndarray:
    import cv2

    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise ValueError("not a readable PNG")
    if image.ndim != 2 or image.dtype != np.uint16:
        raise ValueError(f"not a 16-bit single-channel depth PNG ({image.dtype}, shape {image.shape})")
    return image


@dataclass
class _Item:
    stamp_ns: int
    depth_path: Path
    pose: Pose | None
    world_from_camera: np.ndarray | None = None


_LEVEL_FRAMES = 40  # frames used to find a 7-Scenes world's up


def _level_world(up: np.ndarray, first_forward: np.ndarray) -> np.ndarray:
    """Rotation taking world vectors to a z-up frame whose x is ``first_forward`` made level."""
    z = up / np.linalg.norm(up)
    x = first_forward - (first_forward @ z) * z
    if np.linalg.norm(x) < 1e-6:  # looking straight down: any heading
        x = np.cross(z, [1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.cross(z, [0.0, 1.0, 0.0])
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    return np.vstack([x, y, z])


class DatasetSource:
    """Frames (depth + pose) of a 7-Scenes or TUM RGB-D folder, in stamp order."""

    def __init__(self, kind: str, folder: str | Path) -> None:
        if kind not in DATASET_KINDS:
            raise UsageError(f"dataset kind {kind!r}: expected one of {', '.join(DATASET_KINDS)}")
        self.kind = kind
        self.folder = Path(folder)
        self.stats = SourceStats()
        if not self.folder.is_dir():
            raise UsageError(f"{self.folder}: no such folder; give the dataset folder")
        if kind == "7scenes":
            self.intrinsics, self._items = self._scan_7scenes()
        else:
            self.intrinsics, self._items = self._scan_tum()

    # ---------------------------------------------------------------- 7-Scenes

    def _scan_7scenes(self) -> tuple[Intrinsics, list[_Item]]:
        k_path = self.folder / "camera-intrinsics.txt"
        intr = _SEVEN_SCENES_K
        if k_path.is_file():
            try:
                k = np.loadtxt(k_path, dtype=np.float64)
            except ValueError as err:
                raise InputFileError(f"{k_path}: not a 3×3 matrix of numbers ({err})") from None
            if k.shape != (3, 3) or k[0, 0] <= 0 or k[1, 1] <= 0:
                raise InputFileError(f"{k_path}: expected a 3×3 intrinsic matrix K with fx, fy > 0")
            intr = Intrinsics(640, 480, float(k[0, 0]), float(k[1, 1]), float(k[0, 2]), float(k[1, 2]))
        folders = sorted(p for p in self.folder.glob("seq-*") if p.is_dir()) or [self.folder]
        items: list[_Item] = []
        offset = 0
        for seq in folders:
            depth_files = sorted(p for p in seq.iterdir() if _FRAME_NAME.search(p.name))
            numbers = []
            for depth_path in depth_files:
                number = int(_FRAME_NAME.search(depth_path.name).group(1))  # type: ignore[union-attr]
                numbers.append(number)
                stamp = round((offset + number) * 1e9 / 30.0)
                pose_path = depth_path.with_name(depth_path.name.replace(".depth.png", ".pose.txt"))
                items.append(_Item(stamp, depth_path, None, self._matrix_7scenes(pose_path)))
            offset += (max(numbers) + 31) if numbers else 0  # a one-second gap between sequences
        if not items:
            raise InputFileError(
                f"{self.folder}: no frame-NNNNNN.depth.png files (7-Scenes layout); check the folder"
            )
        level = self._levelling(items, intr)
        for item in items:
            m = item.world_from_camera
            if m is not None:
                item.pose = _planar_pose(level @ m[:3, :3], level @ m[:3, 3], item.stamp_ns)
        return intr, items

    def _matrix_7scenes(self, path: Path) -> np.ndarray | None:
        if not path.is_file():
            self.stats.skip("frame without a pose file", path.name)
            return None
        try:
            m = np.loadtxt(path, dtype=np.float64)
        except ValueError:
            self.stats.skip("pose file is not a 4×4 matrix", path.name)
            return None
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            self.stats.skip("pose file is not a 4×4 matrix", path.name)
            return None
        return m

    def _levelling(self, items: list[_Item], intr: Intrinsics) -> np.ndarray:
        """The rotation turning the KinectFusion world z-up, from the frames' level surfaces."""
        from isana.perception.floor import level_sequence

        posed = [it for it in items if it.world_from_camera is not None]
        # Fallback: the first camera level (x right, y down, z forward -> x forward, y left, z up).
        fallback = _OPTICAL_FROM_BODY.T
        if not posed:
            return fallback
        step = max(1, len(posed) // _LEVEL_FRAMES)
        chosen = posed[::step][:_LEVEL_FRAMES]
        depths, poses = [], []
        for it in chosen:
            try:
                raw = _read_png(it.depth_path)
            except (ValueError, OSError):
                continue
            if (raw.shape[1], raw.shape[0]) != (intr.width_px, intr.height_px):
                continue
            depths.append(np.where(raw == 65535, 0, raw).astype(np.float64) / 1000.0)
            poses.append(it.world_from_camera)
        if not depths:
            return fallback
        try:
            up, _ = level_sequence(depths, poses, intr)  # type: ignore[arg-type]
        except ValueError:
            self.stats.skip("no level surface seen: first camera taken as level", self.folder.name)
            return fallback
        first = posed[0].world_from_camera
        assert first is not None
        return _level_world(up, first[:3, :3] @ np.array([0.0, 0.0, 1.0]))

    # ---------------------------------------------------------------- TUM

    def _scan_tum(self) -> tuple[Intrinsics, list[_Item]]:
        listing = self.folder / "depth.txt"
        if not listing.is_file():
            raise InputFileError(
                f"{self.folder}: no depth.txt (TUM RGB-D layout: depth.txt, depth/, "
                "groundtruth.txt); check the folder"
            )
        name = self.folder.resolve().name.lower()
        fx, fy, cx, cy = next((k for key, k in _TUM_K.items() if key in name), _TUM_DEFAULT_K)
        intr = Intrinsics(640, 480, fx, fy, cx, cy)
        truth = self._read_tum_groundtruth(self.folder / "groundtruth.txt")
        items: list[_Item] = []
        for lineno, line in enumerate(_read_listing(listing, "TUM depth list").splitlines(), 1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            parts = text.split()
            try:
                stamp_s = float(parts[0])
                rel = parts[1]
            except (ValueError, IndexError):
                raise InputFileError(
                    f"{listing}:{lineno}: expected 'timestamp path', found {text[:80]!r}"
                ) from None
            if not (math.isfinite(stamp_s) and 0 <= stamp_s < _MAX_STAMP_S):
                raise InputFileError(f"{listing}:{lineno}: time stamp {parts[0][:40]!r} is not a finite "
                                     f"number of seconds between 0 and {_MAX_STAMP_S:g}; fix the line")
            stamp_ns = round(stamp_s * 1e9)
            items.append(_Item(stamp_ns, self.folder / rel, self._tum_pose_at(truth, stamp_ns)))
        if not items:
            raise InputFileError(f"{listing}: lists no depth images")
        items.sort(key=lambda it: it.stamp_ns)
        return intr, items

    def _read_tum_groundtruth(self, path: Path) -> np.ndarray:
        if not path.is_file():
            raise InputFileError(f"{path}: missing; TUM import needs groundtruth.txt for the poses")
        rows = []
        for lineno, line in enumerate(_read_listing(path, "TUM ground truth").splitlines(), 1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            try:
                values = [float(v) for v in text.split()]
            except ValueError:
                raise InputFileError(
                    f"{path}:{lineno}: expected 8 numbers 'stamp tx ty tz qx qy qz qw'"
                ) from None
            if len(values) != 8 or not all(math.isfinite(v) for v in values):
                raise InputFileError(f"{path}:{lineno}: expected 8 numbers 'stamp tx ty tz qx qy qz qw'")
            rows.append(values)
        if not rows:
            raise InputFileError(f"{path}: holds no poses")
        arr = np.array(rows)
        return arr[np.argsort(arr[:, 0], kind="stable")]

    def _tum_pose_at(self, truth: np.ndarray, stamp_ns: int) -> Pose | None:
        t = stamp_ns / 1e9
        i = int(np.searchsorted(truth[:, 0], t))
        if i == 0 or i >= truth.shape[0]:
            j = min(max(i, 0), truth.shape[0] - 1)
            if abs(truth[j, 0] - t) > 0.02:
                self.stats.skip("depth frame outside the ground truth", f"t={t:.3f}")
                return None
            row = truth[j]
        else:
            a, b = truth[i - 1], truth[i]
            if b[0] - a[0] > 0.5:
                self.stats.skip("depth frame in a gap of the ground truth", f"t={t:.3f}")
                return None
            w = (t - a[0]) / (b[0] - a[0])
            qa, qb = a[4:8], b[4:8] * (1 if np.dot(a[4:8], b[4:8]) >= 0 else -1)
            row = np.concatenate([[t], a[1:4] * (1 - w) + b[1:4] * w, qa * (1 - w) + qb * w])
        qx, qy, qz, qw = row[4:8] / np.linalg.norm(row[4:8])
        rot = np.array(
            [
                [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
            ]
        )
        return _planar_pose(rot, row[1:4], stamp_ns)

    # ---------------------------------------------------------------- frames

    def __len__(self) -> int:
        return len(self._items)

    def __iter__(self) -> Iterator[Frame]:
        for item in self._items:
            if item.pose is None:
                continue  # counted when scanned
            try:
                raw = _read_png(item.depth_path)
            except (ValueError, OSError) as err:
                self.stats.skip("unreadable depth image", f"{item.depth_path.name}: {err}")
                continue
            if self.kind == "7scenes":
                depth = np.where(raw == 65535, 0, raw).astype(np.uint16)
            else:
                depth = np.rint(raw.astype(np.float32) / 5.0).astype(np.uint16)  # 1/5000 m -> mm
            intr = self.intrinsics
            if (intr.width_px, intr.height_px) != (depth.shape[1], depth.shape[0]):
                intr = Intrinsics(depth.shape[1], depth.shape[0], intr.fx, intr.fy, intr.cx, intr.cy)
            frame = Frame(
                stamp_ns=item.stamp_ns, depth=DepthFrame(item.stamp_ns, depth, intr, 0.001), pose=item.pose
            )
            self.stats.count_frame(frame)
            yield frame

    def describe(self) -> str:
        """What is read, in one line."""
        i = self.intrinsics
        return (
            f"{self.kind} dataset {self.folder}: {len(self._items)} depth frames, fx={i.fx:g} fy={i.fy:g} "
            f"cx={i.cx:g} cy={i.cy:g}"
        )

    def close(self) -> None:
        """Nothing to release (files are opened per frame)."""


def open_dataset(kind: str, folder: str | Path) -> DatasetSource:
    """A 7-Scenes (``"7scenes"``) or TUM RGB-D (``"tum"``) folder as a frame source."""
    return DatasetSource(kind, folder)
