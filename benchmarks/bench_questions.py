"""Questions on the way: every demo destination walked from the Lobby by the words alone, with
"w", "f" and "a" asked every 30 s (at 9, 10 and 11 s of each half minute), as issue 17's trainee
does. Prints, per configuration, how many walks arrive within 300 s, their median and worst
durations, the longest "what is around" answer, and answers later than 1.0 s.

Baseline, side by side in the same process: the earlier "what is around" (6 items, no
continuation: ``around_max_items=6, around_more_s=0``).

    python benchmarks/bench_questions.py [--limit N] [--only new|before]
"""

from __future__ import annotations

import argparse
import functools
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

CONFIGS = {"before": {"around_max_items": 6, "around_more_s": 0.0}, "new": {}}


def _destinations() -> list[str]:
    from isana.pipeline import Engine, EngineSettings
    from isana.session import load_map_or_demo

    smap, _ = load_map_or_demo(None)
    engine = Engine(smap, EngineSettings())
    names = [p.name for page in range(engine.pages) for _, p in engine.destination_page(page)]
    return sorted({n for n in names if n != "Lobby"})


def _walk(to: str, log: Path) -> tuple[bool, float, list[float], list[float]]:
    from isana.guidance.cane import command_for_key
    from isana.runner import TimedCommand
    from isana.sim.metrics import timing_figures
    from isana.sim.words_walk import run_words_walk

    keys = [
        TimedCommand(base + dt, command_for_key(k))
        for base in range(0, 300, 30)
        for dt, k in ((9.0, "w"), (10.0, "f"), (11.0, "a"))
    ]
    walk = run_words_walk("Lobby", to, max_s=300.0, log_path=str(log), keys=keys)
    records = [json.loads(line) for line in log.read_text().splitlines()]
    around = [
        r["end_t"] - r["start_t"]
        for r in records
        if r.get("type") == "announce"
        and r.get("key") == "around"
        and r.get("start_t") is not None
        and r.get("end_t") is not None
    ]
    delays = [d for _, _, d in timing_figures(records).answer_s if d is not None]
    return walk.arrived, walk.duration_s, around, delays


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limit", type=int, default=None, help="only the first N destinations")
    ap.add_argument("--only", action="append", choices=sorted(CONFIGS), help="configurations to run")
    args = ap.parse_args(argv)
    from isana.localization import place

    original = place.PlaceSettings
    dests = _destinations()[: args.limit]
    results = {}
    for name in args.only or ["before", "new"]:
        place.PlaceSettings = functools.partial(original, **CONFIGS[name])  # type: ignore[misc]
        arrived, durations, around, late, failed = 0, [], [], 0, []
        t0 = time.process_time()
        with tempfile.TemporaryDirectory() as tmp:
            for i, to in enumerate(dests):
                ok, dur, ar, delays = _walk(to, Path(tmp) / f"{i}.jsonl")
                arrived += ok
                durations.append(dur)
                around += ar
                late += sum(d > 1.0 for d in delays)
                if not ok:
                    failed.append(to)
        place.PlaceSettings = original  # type: ignore[misc]
        results[name] = failed
        print(
            f"{name:7s} arrived {arrived}/{len(dests)}; walk median {statistics.median(durations):.0f} s, "
            f"worst {max(durations):.0f} s; 'what is around' answers: median "
            f"{statistics.median(around) if around else 0:.1f} s, longest {max(around, default=0):.1f} s "
            f"({len(around)}); answers later than 1.0 s: {late}; CPU {time.process_time() - t0:.0f} s",
            flush=True,
        )
        if failed:
            print(f"        not arrived: {', '.join(failed)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
