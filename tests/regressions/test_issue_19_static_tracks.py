"""Issue 19: a static scene gives static tracks.

The 50 real 7-Scenes kitchen frames (nothing in them moves) imported as a bag and replayed
through the whole engine: before, the floor was fitted around a fixed tilt, the KinectFusion
world was taken as level, and the footprint centres of the counter and the table group slid
along them as the camera turned, so the tracker reported them walking (median 0.33 m/s, 29 %
of confirmed samples under 0.3 m/s). Now 95 % of the confirmed-track speed samples must be
under 0.3 m/s.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


def test_replaying_the_seven_scenes_frames_gives_static_tracks(shared_data: Path, isana_cli,
                                                               tmp_path: Path) -> None:
    frames = shared_data / "depth" / "7scenes_tsdf_fusion_50frames"
    bag, log = tmp_path / "kitchen.bag", tmp_path / "kitchen.jsonl"
    made = isana_cli("import", "7scenes", str(frames), "-o", str(bag))
    assert made.returncode == 0, made.stderr
    out = isana_cli("replay", str(bag), "--headless", "--log", str(log))
    assert out.returncode == 0, out.stderr
    speeds, confirmed_ids, frames_seen = [], set(), 0
    for line in log.read_text().splitlines():
        record = json.loads(line)
        if record["type"] != "tracks":
            continue
        frames_seen += 1
        assert record["obstacles"], "the counter and the table are seen in every frame"
        for track in record["tracks"]:
            if track["confirmed"]:
                confirmed_ids.add(track["id"])
                speeds.append(float(np.hypot(track["vx_mps"], track["vy_mps"])))
    assert frames_seen == 50
    assert speeds and len(confirmed_ids) <= 4  # the counter and the chairs/table, not dozens
    assert float(np.percentile(speeds, 95)) < 0.3


def test_the_same_frames_as_a_tum_sequence_give_static_tracks(shared_data: Path, isana_cli,
                                                              tmp_path: Path) -> None:
    """The TUM path (5000 per metre, quaternion ground truth in a z-up world, interpolated at
    the depth stamps): the kitchen frames written as a TUM folder, imported and replayed."""
    import cv2

    from isana.io.sources.datasets import open_dataset

    frames = shared_data / "depth" / "7scenes_tsdf_fusion_50frames"
    seven = open_dataset("7scenes", frames)
    level = seven._levelling(seven._items, seven.intrinsics)  # z-up world of the sequence
    folder = tmp_path / "rgbd_dataset_freiburg1_kitchen"
    (folder / "depth").mkdir(parents=True)
    depth_lines, truth_lines = [], []
    for i, item in enumerate(seven._items):
        stamp = 1000.0 + i / 30
        raw = cv2.imread(str(item.depth_path), cv2.IMREAD_UNCHANGED)
        tum = np.clip(np.where(raw == 65535, 0, raw).astype(np.float64) * 5, 0, 65535).astype(np.uint16)
        cv2.imwrite(str(folder / "depth" / f"{stamp:.6f}.png"), tum)
        depth_lines.append(f"{stamp:.6f} depth/{stamp:.6f}.png")
        m = item.world_from_camera
        rot, pos = level @ m[:3, :3], level @ m[:3, 3]
        qw = np.sqrt(max(1e-12, 1 + rot[0, 0] + rot[1, 1] + rot[2, 2])) / 2
        qx = (rot[2, 1] - rot[1, 2]) / (4 * qw)
        qy = (rot[0, 2] - rot[2, 0]) / (4 * qw)
        qz = (rot[1, 0] - rot[0, 1]) / (4 * qw)
        for dt in (-0.004, 0.004):  # ground truth at its own stamps, around each depth frame
            truth_lines.append(f"{stamp + dt:.6f} {pos[0]} {pos[1]} {pos[2]} {qx} {qy} {qz} {qw}")
    (folder / "depth.txt").write_text("# depth\n" + "\n".join(depth_lines) + "\n")
    (folder / "groundtruth.txt").write_text("\n".join(truth_lines) + "\n")
    bag, log = tmp_path / "tum.bag", tmp_path / "tum.jsonl"
    made = isana_cli("import", "tum", str(folder), "-o", str(bag))
    assert made.returncode == 0, made.stderr
    out = isana_cli("replay", str(bag), "--headless", "--log", str(log))
    assert out.returncode == 0, out.stderr
    speeds = [float(np.hypot(t["vx_mps"], t["vy_mps"]))
              for line in log.read_text().splitlines() if (r := json.loads(line))["type"] == "tracks"
              for t in r["tracks"] if t["confirmed"]]
    assert speeds
    assert float(np.percentile(speeds, 95)) < 0.3
