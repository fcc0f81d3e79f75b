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


TOUR = ("620", "609", "613", "616", "601", "605", "Water fountain", "604", "Elevator")


def record_tour(name: str, start: str, stops: tuple[str, ...]) -> Path:
    """A guided walk of several minutes: the walker visits each stop in turn, recorded."""
    bag = OUT / f"{name}.bag"
    if bag.exists():
        return bag
    OUT.mkdir(parents=True, exist_ok=True)
    from isana.io.bags import BagRecorder
    from isana.io.sources.scene_file import load_scene
    from isana.io.sources.simulator import SimulatorSource
    from isana.mapping.places import resolve_place
    from isana.pipeline import Engine
    from isana.runner import SessionRunner, TimedCommand
    from isana.session import load_map_or_demo, open_log, open_speech
    from isana.sim.settings import SimSettings
    from isana.sim.walker import Walker
    from isana.types import Command

    smap, _ = load_map_or_demo(None)
    here = resolve_place(smap, start)
    walker = Walker(smap.level(here.level), here.x_m, here.y_m)
    source = SimulatorSource(smap, load_scene(REPO / "maps/demo/scene.json"), walker, SimSettings())
    speech, _backend = open_speech("silent")
    log = open_log(OUT / f"{name}.sim.jsonl", {"map": "demo", "source": "tour"})
    runner = SessionRunner(Engine(smap), speech=speech, log=log, walker=walker, follow_route=True,
                           connectors=smap)
    with BagRecorder(bag) as rec:
        for stop in stops:
            runner.pending.append(TimedCommand(runner.t_of(runner.state.stamp_ns),
                                               Command("navigate", source="script", destination=stop)))
            deadline = runner.t_of(runner.state.stamp_ns) + 240.0
            arrived_before = runner.counts.get("arrived", 0)
            while runner.counts.get("arrived", 0) == arrived_before:
                frame = source.next_frame()
                rec.write(frame)
                runner.step_frame(frame)
                if runner.t_of(frame.stamp_ns) > deadline:
                    raise SystemExit(f"tour: the walker did not reach {stop}")
    log.close()
    return bag


def bag_duration_s(log: Path) -> float:
    from isana.io.log import read_log

    poses = read_log(log).of_type("pose")
    return poses[-1]["t"] - poses[0]["t"]


def _replay(bag: Path) -> int:
    import argparse

    from isana.commands.replay import replay

    result = replay(argparse.Namespace(
        bag=str(bag), map=str(REPO / "maps/demo/building.json"), align=None, to_place=None,
        depth_topic=None, pose_topic=None, pose_frames=None, speed="max",
        log=str(OUT / "replay.jsonl"), trainee=None, quiet=True))
    return result.frames


def in_process(bag: Path) -> tuple[float, float, str]:
    """Median wall time of three replays (no profiler), then one profiled run for the breakdown."""
    walls = []
    frames = 0
    for _ in range(3):
        t0 = time.perf_counter()
        frames = _replay(bag)
        walls.append(time.perf_counter() - t0)
    prof = cProfile.Profile()
    prof.enable()
    _replay(bag)
    prof.disable()
    s = io.StringIO()
    pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(25)
    return statistics.median(walls), float(frames), s.getvalue()


def whole_process(bag: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run([*ISANA, "replay", str(bag), "--map", "maps/demo/building.json", "--headless",
                    "--quiet", "--log", str(OUT / "replay_short.jsonl")], check=True, cwd=REPO,
                   capture_output=True)
    return time.perf_counter() - t0


def main() -> None:
    long_bag = record_tour("walk_long", "Lobby", TOUR)
    short_bag = record("walk_short", "601", "605")
    long_s = bag_duration_s(OUT / "walk_long.sim.jsonl")
    short_s = bag_duration_s(OUT / "walk_short.sim.jsonl")
    wall, frames, profile = in_process(long_bag)
    print(f"long walk: {long_s:.1f} s of bag time, {frames:.0f} frames")
    print(f"in-process replay, median of 3: {wall:.2f} s wall, {frames / wall:.0f} frames/s, "
          f"{long_s / wall:.1f}x real time (target >= 25x)")
    times = [whole_process(short_bag) for _ in range(3)]
    med = statistics.median(times)
    print(f"short walk: {short_s:.1f} s of bag time; whole process median of 3: {med:.2f} s, "
          f"{short_s / med:.1f}x real time (target >= 15x)")
    print("where the time goes (own time, top 25, one profiled run):")
    print(profile)


if __name__ == "__main__":
    main()
