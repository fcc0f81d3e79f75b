"""Issue 22 (found by the per-kind fuzz): a session log line holding a 5,000-digit integer or
50,000 nested lists crashed ``review`` (ValueError / RecursionError, exit 1); it is now an
unreadable line, skipped and counted like any other."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.hardening._cli import run_cli

HEADER = '{"t": 0, "type": "session", "schema": 1, "map": "m.json", "source": "sim", ' \
         '"started_at": "2026-01-01T00:00:00+00:00"}\n'


@pytest.mark.parametrize("bomb", ["9" * 5000, "[" * 50000 + "]" * 50000])
def test_a_bomb_in_a_log_line_is_skipped_not_a_crash(bomb: str, tmp_path: Path) -> None:
    log = tmp_path / "walk.jsonl"
    log.write_text(HEADER
                   + '{"t": 0.1, "type": "pose", "x_m": 1, "y_m": 2, "yaw_rad": 0, "level": 1}\n'
                   + '{"t": 0.2, "type": "pose", "x_m": ' + bomb + ', "y_m": 2, "yaw_rad": 0, "level": 1}\n'
                   + '{"t": 0.3, "type": "pose", "x_m": 4, "y_m": 6, "yaw_rad": 0, "level": 1}\n')
    result = run_cli("review", log, "--json")
    assert result.code == 0, result.stderr
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr
    assert '"distance_m":5.0' in result.stdout
