"""The project's own fuzz suite, one input kind at a time (mutation + grammar-aware edits; see
:mod:`tests.hardening._fuzz_kinds`): every case ends in exit 0 or 2 with no traceback, none
hangs, and the process running them stays under 1 GB of memory (inputs are all under 1 MB).

Default run: 2 cases per kind with fixed seeds (a mutation and a grammar edit), in one process. Under
``-m slow``: 150 per kind. A failure names the kind and seed; rerun one case with
``python -m tests.hardening._fuzz_kinds KIND SEED 1 /tmp/fuzz``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.hardening._fuzz_kinds import KINDS

PEAK_MB = 1024
QUICK, LONG = 2, 150


def _run(kind: str, n: int, tmp_path: Path) -> list[dict[str, object]]:
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    env.pop("ISANA_DEBUG", None)
    proc = subprocess.run([sys.executable, "-m", "tests.hardening._fuzz_kinds", kind, "22000", str(n),
                           str(tmp_path / "fuzz")], capture_output=True, text=True, check=False,
                          timeout=120 + 90 * n * len(kind.split(",")), env=env,
                          cwd=Path(__file__).resolve().parents[2])
    assert proc.returncode == 0, proc.stderr[-3000:]
    cases = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    assert len(cases) == n * len(kind.split(",")), proc.stderr[-3000:]
    return cases


def _judge(cases: list[dict[str, object]]) -> list[str]:
    bad = []
    for c in cases:
        where = f"{c['kind']} seed {c['seed']}"
        if c["hung"]:
            bad.append(f"{where}: hung")
        elif c["traceback"] or c["code"] not in (0, 2):
            bad.append(f"{where}: exit {c['code']}: {c['last']}")
        elif c["code"] == 2 and not str(c["last"]).startswith("isana"):
            bad.append(f"{where}: refusal not said in one isana line: {c['last']}")
        if float(str(c["rss_mb"])) > PEAK_MB and int(str(c["bytes"])) < 1_000_000:
            bad.append(f"{where}: peak memory {c['rss_mb']} MB for a {c['bytes']}-byte input")
    return bad


def test_a_few_fuzz_cases_of_each_input_kind_are_handled(tmp_path: Path) -> None:
    cases = _run(",".join(sorted(KINDS)), QUICK, tmp_path)
    assert sorted({str(c["kind"]) for c in cases}) == sorted(KINDS)
    assert _judge(cases) == []


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(KINDS))
def test_150_fuzz_cases_of_each_input_kind_are_handled(kind: str, tmp_path: Path) -> None:
    assert _judge(_run(kind, LONG, tmp_path)) == []
