"""Replay speed of a recorded simulated walk through the full pipeline (issue 10's numbers).

1. Records a guided walk on the demo building with ``isana sim --record`` (640x480 depth at
   5 Hz, pose at 30 Hz, 1.0 m/s) — a long one (several minutes) and a short one (~30 s).
2. Replays the long one in-process (detect, track, plan, guide, silent speech, log) and reports
   frames per second, × real time, and where the time goes (cProfile by stage).
3. Replays the short one as a whole process (start-up included), median of three.
Baseline: real time itself (1×); targets ≥ 25× in-process, ≥ 15× whole process.
"""

from __future__ import annotations

import cProfile
import io
import pstats
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "benchmarks" / "out"
ISANA = [sys.executable, "-m", "isana"]


def record(name: str, src: str, dst: str) -> Path:
    bag = OUT / f"{name}.bag"
    if not bag.exists():
        OUT.mkdir(parents=True, exist_ok=True)
        subprocess.run([*ISANA, "sim", "--from", src, "--to", dst, "--headless", "--quiet",
                        "--record", str(bag), "--log", str(OUT / f"{name}.sim.jsonl")],
                       check=True, cwd=REPO)
    return bag


def bag_duration_s(log: Path) -> float:
    from isana.io.log import read_log

    poses = read_log(log).of_type("pose")
    return poses[-1]["t"] - poses[0]["t"]


def in_process(bag: Path) -> tuple[float, float, str]:
    from isana.commands._session import run_replay_session

    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    result = run_replay_session(bag_path=bag, map_path=REPO / "maps/demo/building.json",
                                align_path=None, to_place=None, depth_topic=None, pose_topic=None,
                                pose_frames=None, speed="max", log_path=OUT / "replay.jsonl",
                                echo=False)
    prof.disable()
    wall = time.perf_counter() - t0
    s = io.StringIO()
    pstats.Stats(prof, stream=s).sort_stats("cumulative").print_stats(25)
    return wall, float(result.frames), s.getvalue()


def whole_process(bag: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run([*ISANA, "replay", str(bag), "--map", "maps/demo/building.json", "--headless",
                    "--quiet", "--log", str(OUT / "replay_short.jsonl")], check=True, cwd=REPO,
                   capture_output=True)
    return time.perf_counter() - t0


def main() -> None:
    long_bag = record("walk_long", "Lobby", "620")
    short_bag = record("walk_short", "601", "605")
    long_s = bag_duration_s(OUT / "walk_long.sim.jsonl")
    short_s = bag_duration_s(OUT / "walk_short.sim.jsonl")
    wall, frames, profile = in_process(long_bag)
    print(f"long walk: {long_s:.1f} s of bag time, {frames:.0f} frames")
    print(f"in-process replay: {wall:.2f} s wall, {frames / wall:.0f} frames/s, "
          f"{long_s / wall:.1f}x real time (target >= 25x)")
    times = [whole_process(short_bag) for _ in range(3)]
    med = statistics.median(times)
    print(f"short walk: {short_s:.1f} s of bag time; whole process median of 3: {med:.2f} s, "
          f"{short_s / med:.1f}x real time (target >= 15x)")
    print("where the time goes (cumulative, top 25):")
    print(profile)


if __name__ == "__main__":
    main()
