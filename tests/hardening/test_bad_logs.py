"""Bad session logs for ``isana review``: unusable ones exit 2 in one line; bad records are
skipped and counted (never read as a position), and the last line may be cut off."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.hardening._cli import assert_bad_input, assert_clean, run_cli
from tests.hardening.conftest import JUNK

HEADER = '{"t": 0, "type": "session", "schema": 1}\n'


def _pose(t: float, x: object, y: object = 1.0) -> str:
    return f'{{"t": {t}, "type": "pose", "x_m": {x}, "y_m": {y}, "yaw_rad": 0, "level": 1}}\n'


UNUSABLE: dict[str, tuple[str | bytes, str]] = {
    "empty file": ("", "empty session log"),
    "binary junk": (JUNK, "not UTF-8"),
    "UTF-16": (HEADER.encode("utf-16"), "not UTF-8"),
    "no header": (_pose(0, 1), "not a session header"),
    "a map file instead": ('{"format": "isana-map", "version": 1}\n', "not a session header"),
    "a newer schema": ('{"t": 0, "type": "session", "schema": 9}\n', "schema 9"),
}

OUTPUTS = {"json": ("--json",), "table": ("--table",), "timeline": ("--timeline",),
           "redacted json": ("--json", "--redact")}


def _write(tmp_path: Path, content: str | bytes) -> Path:
    p = tmp_path / "session.jsonl"
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    return p


@pytest.mark.parametrize("output", OUTPUTS, ids=list(OUTPUTS))
@pytest.mark.parametrize("case", UNUSABLE, ids=list(UNUSABLE))
def test_an_unusable_log_is_refused_in_one_line(case: str, output: str, tmp_path: Path) -> None:
    content, match = UNUSABLE[case]
    p = _write(tmp_path, content)
    assert_bad_input(run_cli("review", p, *OUTPUTS[output]), p.name, match=match)


#: damaged records: each log holds two good poses 3 m apart plus the damage; distance stays 3 m
DAMAGED = {
    "position NaN": _pose(1.5, "NaN"),
    "position infinite": _pose(1.5, "Infinity"),
    "position as text": _pose(1.5, '"here"'),
    "position 1e308 (wrong units)": _pose(1.5, "1e308", "-1e308"),
    "position missing": '{"t": 1.5, "type": "pose", "level": 1}\n',
    "position a 400-digit integer (found by the fuzz)": _pose(1.5, "1" * 400),
    "a line of junk": "\x00\x01garbage{{{\n",
    "a record without t": '{"type": "pose", "x_m": 9, "y_m": 9}\n',
}


@pytest.mark.parametrize("case", DAMAGED, ids=list(DAMAGED))
def test_a_damaged_record_is_skipped_counted_and_never_read_as_a_position(case: str, tmp_path: Path) -> None:
    p = _write(tmp_path, HEADER + _pose(1, 0.0) + DAMAGED[case] + _pose(2, 3.0))
    result = run_cli("review", p, "--json")
    assert result.code == 0, result.stderr
    review = json.loads(result.stdout)
    assert review["distance_m"] == pytest.approx(3.0)
    assert review["skipped_lines"] == 1
    assert result.stderr_lines == [f"isana: warning: {p}: skipped 1 unreadable line(s)"]


ODD = {
    "route waypoints as text": ('{"t": 1, "type": "route", "waypoints": "x", "length_m": 1, '
                                '"reason": "start"}\n'),
    "route waypoint without y": '{"t": 1, "type": "route", "waypoints": [{"x_m": 1}], "length_m": 1}\n',
    "route waypoint level as text": ('{"t": 1, "type": "route", "waypoints": [{"x_m": 1, "y_m": 1, '
                                     '"level": "six"}], "length_m": 1, "reason": "start"}\n'),
    "alert kind a list": '{"t": 1, "type": "alert", "kind": [1]}\n',
    "announce with text a number": '{"t": 1, "type": "announce", "text": 1, "end": {"a": 1}}\n',
    "time going backwards": _pose(5, 1) + _pose(1, 2),
    "time infinite": '{"t": Infinity, "type": "arrived"}\n',
    "unknown record type": '{"t": 1, "type": "teleport"}\n',
    "tracks is true (found by the fuzz)": '{"t": 1, "type": "tracks", "tracks": true}\n',
    "track id a list (found by the fuzz)": ('{"t": 1, "type": "tracks", "tracks": [{"id": [1], "x_m": 1, '
                                            '"y_m": 1, "confirmed": true}]}\n'),
    "waypoints is a number (found by the fuzz)": '{"t": 1, "type": "route", "waypoints": 7}\n',
    "waypoint as a list with a text level": '{"t": 1, "type": "route", "waypoints": [[1, 2, "six"]]}\n',
    "destination holding Infinity (found by the fuzz)": ('{"t": 1, "type": "route", "waypoints": [], '
                                                         '"destination": [[Infinity]]}\n'),
    "numbers too large for a float (found by the fuzz)": (
        '{"t": 1, "type": "route", "waypoints": [{"x_m": 1, "y_m": 2, "level": ' + "9" * 400 + '}], '
        '"length_m": ' + "9" * 400 + ', "reason": "start"}\n'),
    "header with odd fields": '{"t": 0, "type": "session", "schema": 1, "map": 5, "level": "x"}\n',
    "header fields NaN and infinite (found by the fuzz)": (
        '{"t": 0, "type": "session", "schema": 1, "map": Infinity, "source": NaN, "started_at": -1e999}\n'),
}


#: plots are slow: three representative cases get one
_PLOTTED = ("route waypoints as text", "time infinite", "header with odd fields")
_ODD_RUNS = [(c, o) for c in ODD for o in (*OUTPUTS, "csv")] + [(c, "plot") for c in _PLOTTED]


@pytest.mark.parametrize(("case", "output"), _ODD_RUNS, ids=[f"{c}-{o}" for c, o in _ODD_RUNS])
def test_odd_records_never_crash_any_review_output(case: str, output: str, tmp_path: Path) -> None:
    body = ODD[case]
    content = body if body.startswith('{"t": 0, "type": "session"') else HEADER + body
    p = _write(tmp_path, content + _pose(9, 1))
    if output == "csv":
        args: tuple[str, ...] = ("--csv", str(tmp_path / "out.csv"))
    elif output == "plot":
        args = ("--plot", str(tmp_path / "out.png"))
    else:
        args = OUTPUTS[output]
    result = run_cli("review", p, *args)
    assert_clean(result)
    assert result.code == 0, result.stderr


def test_a_log_cut_off_mid_line_is_reviewed_and_the_cut_is_said(tmp_path: Path) -> None:
    p = _write(tmp_path, HEADER + _pose(1, 0) + _pose(2, 3) + '{"t": 3, "type": "po')
    result = run_cli("review", p, "--json")
    assert result.code == 0, result.stderr
    review = json.loads(result.stdout)
    assert review["truncated"] is True and review["skipped_lines"] == 0
    assert review["distance_m"] == pytest.approx(3.0)
    assert any("cut off" in line or "truncated" in line for line in result.stderr_lines), result.stderr
