"""Issue 19: removing phantom motion must not remove real motion.

A simulated person walks west at 0.5 m/s along the corridor ahead of the simulated walker on
the demo building: the whole engine (floor estimated from the depth, boxes cut by the view
marked, per-detection noise) still tracks them at their speed.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


def test_a_person_walking_ahead_is_tracked_at_their_speed(isana_cli, tmp_path: Path) -> None:
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"obstacles": [
        {"kind": "person", "name": "ahead", "level": 6, "path": [[9.0, 7.6], [2.0, 7.6]],
         "speed_mps": 0.5, "mode": "once", "start_s": 7}]}))
    log = tmp_path / "walk.jsonl"
    out = isana_cli("sim", "--map", "maps/demo/building.json", "--from", "603", "--to", "616",
                    "--obstacles", str(scene), "--headless", "--log", str(log))
    assert out.returncode == 0, out.stderr
    samples = []
    for line in log.read_text().splitlines():
        record = json.loads(line)
        if record["type"] == "tracks":
            samples += [(t["vx_mps"], t["vy_mps"]) for t in record["tracks"]
                        if t["confirmed"] and abs(t["y_m"] - 7.6) < 0.5]
    assert len(samples) >= 5
    vx, vy = np.median(np.array(samples), axis=0)
    assert -0.65 <= vx <= -0.35  # west at 0.5 m/s
    assert abs(vy) < 0.15
