"""``isana track`` as CONTRACT.md states it: JSON lines in, one JSON line of live tracks out per line."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from isana.cli import main

TRACK_KEYS = {"id", "confirmed", "x_m", "z_m", "vx_mps", "vz_mps", "width_m", "length_m"}


def _write(path: Path, lines: list) -> Path:
    path.write_text("".join((ln if isinstance(ln, str) else json.dumps(ln)) + "\n" for ln in lines))
    return path


def _walk_lines(n: int = 8) -> list[dict]:
    return [
        {"t": 0.2 * k, "detections": [{"x_m": 0.2 * k, "z_m": 3.0, "width_m": 0.5, "length_m": 0.4}]}
        for k in range(n)
    ]


def test_track_prints_one_line_per_input_with_the_contract_keys(tmp_path: Path, isana_cli) -> None:
    lines = _walk_lines(9)
    lines[4] = {"t": lines[4]["t"], "detections": []}  # a frame with nothing seen: the track coasts
    proc = isana_cli("track", str(_write(tmp_path / "d.jsonl", lines)), "--json")
    assert proc.returncode == 0, proc.stderr
    out = [json.loads(ln) for ln in proc.stdout.splitlines()]
    assert len(out) == len(lines)
    assert [o["t"] for o in out] == pytest.approx([ln["t"] for ln in lines])
    for o in out:
        assert set(o) == {"t", "tracks"}
        assert [set(tr) for tr in o["tracks"]] == [TRACK_KEYS]
        assert o["tracks"][0]["id"] == 1
    assert [o["tracks"][0]["confirmed"] for o in out[:5]] == [False, False, True, True, True]
    last = out[-1]["tracks"][0]
    assert last["z_m"] == pytest.approx(3.0, abs=0.01)
    assert last["vx_mps"] == pytest.approx(1.0, abs=0.05)


def test_track_reads_standard_input_and_prints_plain_lines_without_json(isana_cli) -> None:
    stdin = "".join(json.dumps(ln) + "\n" for ln in _walk_lines(3))
    proc = isana_cli("track", "-", stdin=stdin)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1].startswith("t=0.400 s: 1 track, 1 confirmed; #1 confirmed at")


def test_track_adds_a_predicted_ellipse_when_asked(tmp_path: Path, isana_cli) -> None:
    proc = isana_cli("track", str(_write(tmp_path / "d.jsonl", _walk_lines())), "--json", "--horizon-s", "3")
    pred = json.loads(proc.stdout.splitlines()[-1])["tracks"][0]["predicted"]
    assert pred["horizon_s"] == 3.0
    assert pred["x_m"] == pytest.approx(1.4 + 3.0, abs=0.2)
    assert pred["semi_major_m"] >= pred["semi_minor_m"] > 0


@pytest.mark.parametrize(
    ("lines", "message"),
    [
        (["{not json"], r"d.jsonl:1: not valid JSON"),
        ([{"detections": []}], r'd.jsonl:1: missing "t"'),
        ([{"t": 0.0}], r'd.jsonl:1: "detections" is missing; expected a list'),
        ([{"t": 0.0, "detections": [{"x_m": 1.0}]}], r'd.jsonl:1: detection 0 has no "z_m"'),
        ([{"t": 0.0, "detections": [{"x_m": "a", "z_m": 1}]}], r"detection 0 x_m='a' is not a finite number"),
        ([{"t": 1.0, "detections": []}, {"t": 0.5, "detections": []}],
         r"d.jsonl:2: t=0.5 is earlier than the previous line's t=1.0"),
        ([{"t": 0.0, "detections": [{"x_m": 1, "z_m": 1, "width_m": -1}]}], r"negative width_m or length_m"),
    ],
)
def test_track_refuses_bad_lines_with_one_line_naming_file_and_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], lines: list, message: str
) -> None:
    status = main(["track", str(_write(tmp_path / "d.jsonl", lines)), "--json"])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1
    assert err.startswith("isana: ")
    assert re.search(message, err), err


def test_track_says_so_when_the_file_is_missing(tmp_path: Path, isana_cli) -> None:
    proc = isana_cli("track", str(tmp_path / "nope.jsonl"), "--json")
    assert proc.returncode == 2
    assert "no such detections file" in proc.stderr


def test_track_help_describes_the_input_format(isana_cli) -> None:
    proc = isana_cli("track", "--help")
    assert proc.returncode == 0
    assert '"detections"' in proc.stdout and "--confirm-hits" in proc.stdout


@pytest.mark.parametrize(
    ("flag", "value", "message"),
    [
        ("--max-tracks", "0", r"isana: --max-tracks 0: must be at least 1"),
        ("--position-noise-m", "0", r"isana: --position-noise-m 0.0: measurement noise must be"),
        ("--max-misses", "-1", r"isana: --max-misses -1: must be 0 or more"),
        ("--horizon-s", "-2", r"isana: --horizon-s -2.0: must be a number of seconds >= 0"),
    ],
)
def test_track_names_the_flag_with_a_bad_value(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flag: str, value: str, message: str
) -> None:
    path = _write(tmp_path / "d.jsonl", _walk_lines(2))
    assert main(["track", str(path), flag, value]) == 2
    assert re.match(message, capsys.readouterr().err)


def test_track_prints_nothing_for_an_empty_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "empty.jsonl"
    path.write_text("")
    assert main(["track", str(path), "--json"]) == 0
    assert capsys.readouterr().out == ""
