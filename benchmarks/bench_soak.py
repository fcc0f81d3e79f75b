"""Soak: an hour of simulated walking at maximum speed on the demo building, people walking about.

One session (one engine, one runner, one session log, one speech queue) walks guided legs between
random rooms on both floors, riding the elevator or stairs between them, while eight people walk
back and forth in the corridors (the demo scene's three plus five more). The simulator renders
640×480 depth at 5 Hz, so detection, tracking, planning, guidance and speech all run for the
whole hour. Every ``sample_every_s`` of session time it samples, after a garbage collection:

- the resident set size (``VmRSS``) of this process,
- the number of live tracks the engine holds,
- the wall time per frame of the last stretch.

Memory must stay flat after warm-up (growth < 5 % from the end of warm-up to the end) and the
live-track count bounded. Baseline, side by side: the same walk schedule with no people in the
building (the ratio says what tracking moving obstacles costs); and the late/early per-frame time
ratio of the soak itself (a ratio well above 1 would mean something grows with session length).

    python benchmarks/bench_soak.py                 # an hour (about 10 minutes here)
    python benchmarks/bench_soak.py --minutes 5     # a quick look
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import random
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

#: extra people for the soak: level, path, speed (m/s); they bounce end to end
EXTRA_PEOPLE = (
    (1, [[27.0, 6.6], [9.0, 6.6]], 1.1),
    (1, [[7.5, 9.0], [7.5, 23.5]], 0.7),
    (1, [[28.6, 9.0], [28.6, 23.0]], 1.2),
    (6, [[9.0, 24.5], [27.0, 24.5]], 0.9),
    (6, [[28.6, 23.0], [28.6, 9.0]], 1.0),
)
#: a leg that has not arrived after this long is abandoned (the next leg starts where it stopped)
LEG_LIMIT_S = 240.0
#: the walker stands this long at a destination before the next leg
PAUSE_S = 2.0


@dataclass
class Sample:
    """One sample of the soak."""

    t_s: float
    rss_kb: int
    live_tracks: int
    frames: int
    wall_per_frame_ms: float


@dataclass
class SoakResult:
    """What the soak measured."""

    sim_s: float
    wall_s: float
    frames: int
    legs: int
    arrived_legs: int
    samples: list[Sample] = field(default_factory=list)
    warmup_s: float = 0.0
    max_live_tracks: int = 0
    frames_with_tracks: int = 0
    confirmed_track_ids: int = 0
    log_lines: int = 0
    #: (from, to, arrived, seconds) of every finished leg
    leg_log: list[tuple[str, str, bool, float]] = field(default_factory=list)

    @property
    def after_warmup(self) -> list[Sample]:
        """Samples from the end of warm-up on."""
        return [s for s in self.samples if s.t_s >= self.warmup_s]

    @property
    def rss_growth(self) -> float:
        """Growth of RSS from the end of warm-up to the end, as a fraction (median of 3 samples)."""
        after = self.after_warmup
        if len(after) < 2:
            return math.nan
        k = min(3, max(1, len(after) // 4))
        first = statistics.median(s.rss_kb for s in after[:k])
        last = statistics.median(s.rss_kb for s in after[-k:])
        return (last - first) / first

    @property
    def late_early_ratio(self) -> float:
        """Per-frame wall time of the last quarter over the first quarter after warm-up."""
        after = self.after_warmup
        q = max(1, len(after) // 4)
        early = statistics.median(s.wall_per_frame_ms for s in after[:q])
        late = statistics.median(s.wall_per_frame_ms for s in after[-q:])
        return late / early if early > 0 else math.nan


def rss_kb() -> int:
    """Resident set size of this process (Linux), kB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def soak_scene(people: bool = True) -> Any:
    """The demo scene plus :data:`EXTRA_PEOPLE` (or an empty building)."""
    from isana.session import DEMO_SCENE
    from isana.sim.scene import Scene, scene_from_dict

    if not people:
        return Scene(())
    data = json.loads(DEMO_SCENE.read_text(encoding="utf-8"))
    for i, (level, path, speed) in enumerate(EXTRA_PEOPLE):
        data["obstacles"].append({"kind": "person", "name": f"soak walker {i + 1}", "level": level,
                                  "path": path, "speed_mps": speed, "mode": "bounce"})
    return scene_from_dict(data, source="soak scene")


def soak(sim_s: float = 3600.0, *, people: bool = True, seed: int = 13, sample_every_s: float = 60.0,
         warmup_s: float | None = None, log_path: Path | None = None,
         progress: bool = False) -> SoakResult:
    """Walk random legs for ``sim_s`` seconds of session time in one session; sample as it goes."""
    from isana.io.log import SessionLogWriter
    from isana.io.mapfile import load_map
    from isana.io.sources.simulator import SimulatorSource
    from isana.mapping.places import destinations, resolve_place
    from isana.pipeline import Engine, EngineSettings
    from isana.runner import SessionRunner, TimedCommand
    from isana.session import DEMO_MAP, open_speech
    from isana.sim.settings import SimSettings
    from isana.sim.walker import Walker
    from isana.types import Command

    warmup_s = min(600.0, sim_s / 6) if warmup_s is None else warmup_s
    smap = load_map(DEMO_MAP)
    rooms = sorted({p.name for p in destinations(smap) if p.name[:1].isdigit()})
    rng = random.Random(seed)
    start = resolve_place(smap, "Lobby")
    settings = SimSettings()
    walker = Walker(smap.level(start.level), start.x_m, start.y_m, 0.0, step_m=settings.step_m,
                    turn_deg=settings.turn_deg, speed_mps=settings.walk_speed_mps,
                    radius_m=settings.walker_radius_m)
    source = SimulatorSource(smap, soak_scene(people), walker, settings)
    speech, backend = open_speech("silent")
    tmp = None
    if log_path is None:
        tmp = tempfile.TemporaryDirectory(prefix="isana-soak-")
        log_path = Path(tmp.name) / "soak.jsonl"
    log = SessionLogWriter(log_path, {"map": str(DEMO_MAP), "source": "sim", "from": "Lobby",
                                      "to": None, "speed": "max", "soak": True})
    runner = SessionRunner(Engine(smap, EngineSettings()), speech=speech, log=log, walker=walker,
                           follow_route=True, connectors=smap)
    result = SoakResult(sim_s=sim_s, wall_s=0.0, frames=0, legs=0, arrived_legs=0, warmup_s=warmup_s)
    next_sample_s = 0.0
    last_wall, last_frames = time.perf_counter(), 0
    t0_wall = last_wall
    here = "Lobby"
    seen_ids: set[int] = set()

    def frames() -> Any:
        nonlocal next_sample_s, last_wall, last_frames
        while True:
            frame = source.next_frame()
            result.frames += 1
            yield frame
            t = runner.t_of(frame.stamp_ns)
            live = runner.state.tracks
            result.max_live_tracks = max(result.max_live_tracks, len(live))
            if live:
                result.frames_with_tracks += 1
                seen_ids.update(tr.track_id for tr in live if tr.confirmed)
            if t >= next_sample_s:
                gc.collect()
                now = time.perf_counter()
                n = result.frames - last_frames
                result.samples.append(Sample(t, rss_kb(), len(runner.state.tracks), result.frames,
                                             1000.0 * (now - last_wall) / n if n else 0.0))
                if progress:
                    s = result.samples[-1]
                    print(f"  t={t:7.0f} s  rss={s.rss_kb / 1024:7.1f} MB  tracks={s.live_tracks:2d}  "
                          f"{s.wall_per_frame_ms:5.2f} ms/frame  legs={result.legs}", file=sys.stderr)
                last_wall, last_frames = now, result.frames
                next_sample_s += sample_every_s

    def navigate(t_s: float) -> str:
        goal = rng.choice([r for r in rooms if r != here])
        runner.pending.append(TimedCommand(t_s, Command("navigate", source="script", destination=goal)))
        result.legs += 1
        return goal

    # The runner's own run() ends a session (its speech flush runs the voice clock ahead), so
    # the legs are driven frame by frame here, as the app's loop does.
    goal = navigate(0.0)
    leg_started_s, leg_pending = 0.0, True
    try:
        for frame in frames():
            runner.step_frame(frame)
            t = runner.t_of(frame.stamp_ns)
            if leg_pending and runner.state.mode == "navi" and not runner.state.arrived:
                leg_pending = False  # the navigate command has taken effect
            if t >= sim_s:
                break
            if leg_pending:
                continue
            if runner.state.arrived or t - leg_started_s > LEG_LIMIT_S:
                result.leg_log.append((here, goal, runner.state.arrived, t - leg_started_s))
                if runner.state.arrived:
                    result.arrived_legs += 1
                    here = goal
                goal = navigate(t + PAUSE_S)
                leg_started_s, leg_pending = t + PAUSE_S, True
        runner.speech.flush(runner.t_of(runner._last_frame_ns))
    finally:
        backend.close()
        log.close()
        result.log_lines = log.lines_written
        result.confirmed_track_ids = len(seen_ids)
        if tmp is not None:
            tmp.cleanup()
    result.wall_s = time.perf_counter() - t0_wall
    return result


def report(name: str, r: SoakResult) -> None:
    """Print one soak's figures."""
    after = r.after_warmup
    tracks = [s.live_tracks for s in r.samples]
    print(f"{name}: {r.sim_s / 60:.0f} min of session time in {r.wall_s:.0f} s wall "
          f"({r.sim_s / r.wall_s:.1f}× real time), {r.frames} frames, {r.legs} legs "
          f"({r.arrived_legs} arrived), {r.log_lines} log lines")
    if after:
        print(f"  RSS after warm-up ({r.warmup_s / 60:.0f} min): {after[0].rss_kb / 1024:.1f} MB -> "
              f"{after[-1].rss_kb / 1024:.1f} MB at the end; growth {100 * r.rss_growth:+.2f} % "
              f"(limit 5 %); peak {max(s.rss_kb for s in r.samples) / 1024:.1f} MB")
        print(f"  per-frame wall time: median {statistics.median(s.wall_per_frame_ms for s in after):.2f} "
              f"ms; late/early ratio {r.late_early_ratio:.2f}")
    missed = [leg for leg in r.leg_log if not leg[2]]
    print(f"  legs finished: {len(r.leg_log)}, arrived {len(r.leg_log) - len(missed)}"
          + (f"; not within {LEG_LIMIT_S:.0f} s: " + ", ".join(f"{a}->{b}" for a, b, _, _ in missed)
             if missed else ""))
    if r.leg_log:
        times = [leg[3] for leg in r.leg_log if leg[2]]
        print(f"  leg time: median {statistics.median(times):.0f} s, max {max(times):.0f} s" if times else "")
    print(f"  live tracks: max {r.max_live_tracks} over every frame, median "
          f"{statistics.median(tracks) if tracks else 0:.0f} at samples; tracks alive in "
          f"{100 * r.frames_with_tracks / max(1, r.frames):.1f} % of frames; "
          f"{r.confirmed_track_ids} distinct confirmed tracks")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--minutes", type=float, default=60.0, help="session time to walk (default 60)")
    parser.add_argument("--baseline-minutes", type=float, default=None,
                        help="session time of the no-people baseline (default: a quarter of --minutes)")
    parser.add_argument("--seed", type=int, default=13)
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    sim_s = args.minutes * 60
    base_s = (args.baseline_minutes if args.baseline_minutes is not None else args.minutes / 4) * 60
    soaked = soak(sim_s, people=True, seed=args.seed, progress=not args.quiet)
    report("soak, 8 people walking", soaked)
    base = soak(base_s, people=False, seed=args.seed, progress=False,
                sample_every_s=max(5.0, base_s / 20))
    report("baseline, empty building", base)
    ratio = (statistics.median(s.wall_per_frame_ms for s in soaked.after_warmup)
             / statistics.median(s.wall_per_frame_ms for s in base.after_warmup))
    print(f"per-frame time with people / without: {ratio:.2f}")
    ok = soaked.rss_growth < 0.05 and soaked.max_live_tracks <= 100
    print("PASS" if ok else "FAIL", "(RSS growth < 5 % after warm-up, live tracks bounded)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
