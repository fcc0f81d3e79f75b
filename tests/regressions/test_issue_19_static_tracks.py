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
