"""`isana import 7scenes|tum`: depth datasets with poses into bags that replay."""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from isana.errors import InputFileError, UsageError
from isana.io.bags import open_bag_source
from isana.io.sources.datasets import open_dataset

NS = 1_000_000_000


def test_the_7scenes_frames_import_and_replay_through_the_cli(
    shared_data: Path, tmp_path: Path, isana_cli
) -> None:
    folder = shared_data / "depth" / "7scenes_tsdf_fusion_50frames"
    out = tmp_path / "kitchen.bag"
    result = isana_cli("import", "7scenes", str(folder), "-o", str(out), "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary == {"output": str(out), "depth_frames": 50, "poses": 50, "skipped": {}}
    assert "wrote 50 depth frames and 50 poses" in result.stderr
    with open_bag_source(out) as source:
        frames = list(source)
        assert source.pose_source == "/pose (pose in frame 'world')"
    assert len(frames) == 50 and all(f.depth is not None and f.pose is not None for f in frames)
    raw = cv2.imread(str(folder / "frame-000150.depth.png"), cv2.IMREAD_UNCHANGED)
    assert np.array_equal(frames[0].depth.depth, raw)
    k = frames[0].depth.intrinsics
    assert (k.fx, k.fy, k.cx, k.cy) == (585.0, 585.0, 320.0, 240.0)
    assert frames[0].stamp_ns == round(150 * NS / 30)
    # the camera moves 0.25 m over the 50 frames (SOURCES.md); its floor point moves at most that
    travel = math.hypot(frames[-1].pose.x_m - frames[0].pose.x_m, frames[-1].pose.y_m - frames[0].pose.y_m)
    assert 0.01 < travel <= 0.26
    small = tmp_path / "kitchen_png.bag"
    result = isana_cli(
        "import", "7scenes", str(folder), "-o", str(small), "--depth-format", "png", "--compression", "lz4"
    )
    assert result.returncode == 0, result.stderr
    assert small.stat().st_size < out.stat().st_size / 2
    with open_bag_source(small) as source:
        assert np.array_equal(next(f for f in source if f.depth is not None).depth.depth, raw)
    bad = isana_cli("import", "7scenes", str(folder), "-o", str(tmp_path / "z.bag"), "--compression", "zstd")
    assert bad.returncode == 2 and "compression 'zstd' is not available" in bad.stderr
    again = isana_cli("import", "7scenes", str(folder), "-o", str(out))
    assert again.returncode == 2 and "exists already; choose another name or pass --force" in again.stderr


def test_7scenes_camera_pose_becomes_heading_and_tilt(tmp_path: Path) -> None:
    folder = tmp_path / "seq"
    folder.mkdir()
    depth = np.full((48, 64), 1500, np.uint16)
    depth[0, 0] = 65535
    cv2.imwrite(str(folder / "frame-000000.depth.png"), depth)
    # KinectFusion world = first camera's optical frame; this camera looks along world +z, pitched 20° down
    a = math.radians(20)
    rot = np.array(
        [[1, 0, 0], [0, math.cos(a), math.sin(a)], [0, -math.sin(a), math.cos(a)]]
    )  # z_cam = (0, s, c)
    m = np.eye(4)
    m[:3, :3] = rot
    m[:3, 3] = [0.5, -1.2, 2.0]
    np.savetxt(folder / "frame-000000.pose.txt", m)
    (frame,) = list(open_dataset("7scenes", folder))
    assert frame.depth.depth[0, 0] == 0  # 65535 = invalid
    pose = frame.pose
    assert pose.yaw_rad == pytest.approx(0.0, abs=1e-9)
    assert pose.pitch_rad == pytest.approx(a)
    assert pose.roll_rad == pytest.approx(0.0, abs=1e-9)
    assert (pose.x_m, pose.y_m) == pytest.approx((2.0, -0.5))  # forward = z, left = -x


def write_tum(folder: Path) -> None:
    (folder / "depth").mkdir(parents=True)
    lines = ["# depth maps", "# timestamp filename"]
    for i in range(4):
        stamp = 100.0 + i * 0.1 + 0.005
        name = f"depth/{stamp:.6f}.png"
        cv2.imwrite(str(folder / name), np.full((48, 64), 5000 + 500 * i, np.uint16))
        lines.append(f"{stamp:.6f} {name}")
    (folder / "depth.txt").write_text("\n".join(lines) + "\n")
    truth = ["# ground truth trajectory", "# timestamp tx ty tz qx qy qz qw"]
    # optical frame looking along world +x: columns x_opt = -y_w, y_opt = -z_w, z_opt = x_w
    rot = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], dtype=float)
    w = math.sqrt(1 + rot[0, 0] + rot[1, 1] + rot[2, 2]) / 2
    q = [
        (rot[2, 1] - rot[1, 2]) / (4 * w),
        (rot[0, 2] - rot[2, 0]) / (4 * w),
        (rot[1, 0] - rot[0, 1]) / (4 * w),
        w,
    ]
    for i in range(50):
        t = 99.9 + i * 0.01
        truth.append(f"{t:.4f} {t - 99.9:.4f} 1.0 1.3 {q[0]:.6f} {q[1]:.6f} {q[2]:.6f} {q[3]:.6f}")
    (folder / "groundtruth.txt").write_text("\n".join(truth) + "\n")


def test_tum_frames_import_with_interpolated_ground_truth(tmp_path: Path, isana_cli) -> None:
    folder = tmp_path / "rgbd_dataset_freiburg1_xyz"
    write_tum(folder)
    out = tmp_path / "tum.mcap"
    result = isana_cli("import", "tum", str(folder), "-o", str(out))
    assert result.returncode == 0, result.stderr
    with open_bag_source(out) as source:
        frames = list(source)
    assert len(frames) == 4
    assert frames[0].depth.depth[3, 3] == 1000  # 5000 per metre -> millimetres
    assert frames[3].depth.depth[3, 3] == 1300
    k = frames[0].depth.intrinsics
    assert (k.fx, k.fy) == (517.3, 516.5)
    assert frames[1].stamp_ns == round(100.105 * NS)
    assert frames[1].pose.x_m == pytest.approx(0.205, abs=1e-4)
    assert frames[1].pose.yaw_rad == pytest.approx(0.0, abs=1e-6)
    assert frames[1].pose.pitch_rad == pytest.approx(0.0, abs=1e-6)


def test_dataset_folders_that_do_not_fit_are_refused(tmp_path: Path, isana_cli) -> None:
    with pytest.raises(UsageError, match="no such folder"):
        open_dataset("7scenes", tmp_path / "nothing")
    with pytest.raises(InputFileError, match=r"no frame-NNNNNN\.depth\.png files"):
        open_dataset("7scenes", tmp_path)
    with pytest.raises(InputFileError, match=r"no depth\.txt"):
        open_dataset("tum", tmp_path)
    folder = tmp_path / "tum"
    write_tum(folder)
    (folder / "groundtruth.txt").write_text("1.0 2.0 oops\n")
    with pytest.raises(InputFileError, match=r"groundtruth.txt:1: expected 8 numbers"):
        open_dataset("tum", folder)
    result = isana_cli("import", "tum", str(tmp_path), "-o", str(tmp_path / "x.bag"))
    assert result.returncode == 2 and result.stderr.startswith("isana: ") and "Traceback" not in result.stderr


def test_frames_without_poses_or_with_broken_images_are_skipped_and_counted(tmp_path: Path) -> None:
    folder = tmp_path / "seq"
    folder.mkdir()
    for i in range(3):
        cv2.imwrite(str(folder / f"frame-{i:06d}.depth.png"), np.full((48, 64), 1000, np.uint16))
        np.savetxt(folder / f"frame-{i:06d}.pose.txt", np.eye(4))
    (folder / "frame-000001.pose.txt").unlink()
    (folder / "frame-000002.depth.png").write_bytes(b"not a png")
    source = open_dataset("7scenes", folder)
    frames = list(source)
    assert len(frames) == 1
    assert source.stats.skipped == {"frame without a pose file": 1, "unreadable depth image": 1}
