"""``isana tui --plain --review``: the same report as ``isana review`` in plain lines."""

from __future__ import annotations

import argparse

from isana_tui.plain_review import run_plain_review
from tests.review.logs import coached_walk


def test_plain_review_gives_the_table_its_footer_each_session_and_timelines(tmp_path, capsys):
    a = coached_walk(tmp_path / "ana-1.jsonl", trainee="Ana", started_at="2026-12-01T09:00:00+00:00")
    b = coached_walk(tmp_path / "ana-2.jsonl", goal="601", strays=False, trainee="Ana",
                     started_at="2026-12-08T09:00:00+00:00")
    assert run_plain_review(argparse.Namespace(review=[str(a), str(b)])) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert [line.split()[0] for line in lines[:4]] == ["Session", "ana-1", "ana-2", "Average"]
    assert any(line.startswith("Cut off: guidance messages cut off") for line in lines)
    assert "ana-1: Ana, 2026-12-01, Lobby to 101: arrived, 1 walking error, 20.0 s" in lines
    assert "ana-2: Ana, 2026-12-08, Lobby to 601: arrived, 0 walking errors, 20.0 s" in lines
    assert "Timeline of ana-1:" in lines and "Timeline of ana-2:" in lines
    assert "\x1b" not in out
