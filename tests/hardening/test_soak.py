"""A short soak (slow): ten minutes of guided walks with people walking, memory flat, tracks bounded.

The full hour is ``python benchmarks/bench_soak.py``; its figures are in docs/RELIABILITY.md.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

REPO = Path(__file__).resolve().parents[2]


def _bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_soak", REPO / "benchmarks" / "bench_soak.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_ten_minutes_of_walking_keep_memory_flat_and_tracks_bounded(tmp_path: Path) -> None:
    from isana.io.log import read_log
    from isana.tracking.tracker import TrackerSettings

    bench = _bench()
    log = tmp_path / "soak.jsonl"
    result = bench.soak(600.0, people=True, seed=5, sample_every_s=30.0, warmup_s=120.0, log_path=log)
    assert result.legs >= 3 and result.arrived_legs >= 2
    assert result.rss_growth < 0.05, [s.rss_kb for s in result.samples]
    assert result.max_live_tracks <= TrackerSettings().max_tracks
    assert result.late_early_ratio < 2.0
    session = read_log(log)  # the whole session's record is intact
    assert session.skipped_lines == 0 and not session.truncated
    assert len(session.of_type("arrived")) == result.arrived_legs
