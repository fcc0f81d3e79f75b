"""The 50 real 7-Scenes kitchen frames: all process, the furniture stays put frame to frame."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from isana.io.depth_png import read_depth_image
from isana.perception.deskew import camera_to_user_rotation
from isana.perception.detector import ObstacleDetector
from isana.perception.floor import level_sequence
from isana.types import Intrinsics

KINECT = Intrinsics(640, 480, 585.0, 585.0, 320.0, 240.0)


@pytest.fixture(scope="module")
def kitchen(shared_data: Path) -> tuple[list[Path], list[np.ndarray], list[np.ndarray]]:
    folder = shared_data / "depth" / "7scenes_tsdf_fusion_50frames"
    files = sorted(folder.glob("frame-*.depth.png"))
    if len(files) != 50:
        pytest.skip(f"expected 50 7-Scenes frames in {folder}, found {len(files)}")
    poses = [np.loadtxt(str(f).replace(".depth.png", ".pose.txt")) for f in files]
    return files, [read_depth_image(f) for f in files], poses


def test_the_poses_level_the_sequence_to_a_plausible_camera(kitchen) -> None:
    _, depths, poses = kitchen
    up, levels = level_sequence([d / 1000.0 for d in depths], poses, KINECT)
    assert np.linalg.norm(up) == pytest.approx(1.0)
    pitches = [math.degrees(lv.pitch_rad) for lv in levels]
    heights = [lv.camera_height_m for lv in levels]
    assert min(pitches) > 20 and max(pitches) < 35  # looking down at the counter
    assert max(pitches) - min(pitches) < 5  # the camera moves 0.25 m, smoothly
    assert min(heights) > 1.4 and max(heights) < 2.0


def test_every_frame_processes_and_the_chair_and_counter_stay_put(kitchen) -> None:
    _, depths, poses = kitchen
    _, levels = level_sequence([d / 1000.0 for d in depths], poses, KINECT)
    detector = ObstacleDetector()
    world_centres: list[list[tuple[np.ndarray, float]]] = []
    chair_tops: list[float] = []
    for depth, lv, pose in zip(depths, levels, poses):
        result = detector.detect(depth, KINECT, depth_scale_m=0.001, roll_rad=lv.roll_rad,
                                 pitch_rad=lv.pitch_rad, camera_height_m=lv.camera_height_m)
        assert 1 <= len(result.obstacles) <= 6
        rot = camera_to_user_rotation(lv.roll_rad, lv.pitch_rad)
        centres = []
        for o in result.obstacles:
            cam = rot.T @ np.array([o.x_m, 0.0, o.z_m])  # the footprint centre at camera height
            centres.append((pose[:3, :3] @ cam + pose[:3, 3], o.width_m))
        world_centres.append(centres)
        chair_tops.append(result.obstacles[0].top_m)  # the nearest: chairs and table
    # The chair/table group near the camera and the counter with the wall behind it are found
    # in every frame, each close to where it was one frame before (the boxes grow as more of the
    # table and the counter come into view, so frame 0 is not the reference).
    for before, after in itertools.pairwise(world_centres):
        for centre, _ in before[:2]:
            assert min(float(np.linalg.norm(c - centre)) for c, _ in after) < 0.2
    assert max(chair_tops) - min(chair_tops) <= 0.1


def test_isana_detect_processes_all_fifty_frames_in_one_run(kitchen, isana_cli) -> None:
    files, _, _ = kitchen
    out = isana_cli("detect", *map(str, files), "--fx", "585", "--fy", "585", "--cx", "320", "--cy", "240",
                    "--camera-height-m", "1.72", "--tilt-down-deg", "28", "--json")
    assert out.returncode == 0, out.stderr
    lines = [json.loads(line) for line in out.stdout.splitlines()]
    assert [line["frame"] for line in lines] == list(map(str, files))
    assert all(line["obstacles"] for line in lines)
