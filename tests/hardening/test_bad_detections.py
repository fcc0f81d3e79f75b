"""Bad detections files for ``isana track``: exit 2 and one line naming the file and the line."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.hardening._cli import assert_bad_input, run_cli
from tests.hardening.conftest import JUNK

OK = '{"t": 0, "detections": [{"x_m": 1, "z_m": 2, "width_m": 0.5, "length_m": 0.4}]}\n'

CASES: dict[str, tuple[str | bytes, str]] = {
    "binary junk": (JUNK, "not UTF-8"),
    "UTF-16": (OK.encode("utf-16"), "not UTF-8"),
    "a JSON list per line": ("[1, 2]\n", ":1: expected a JSON object"),
    "no detections key": ('{"t": 0}\n', ':1: "detections" is missing'),
    "detections is text": ('{"t": 0, "detections": "none"}\n', ':1: "detections" is a str'),
    "a detection without z_m": ('{"t": 0, "detections": [{"x_m": 1}]}\n', ':1: detection 0 has no "z_m"'),
    "a detection that is a number": ('{"t": 0, "detections": [3]}\n', ":1: detection 0 is not an object"),
    "NaN time (Python's json writes it)": ('{"t": NaN, "detections": []}\n', ":1: t=nan"),
    "infinite position": ('{"t": 0, "detections": [{"x_m": Infinity, "z_m": 1}]}\n', "x_m=inf"),
    "time as a string": ('{"t": "0.4", "detections": []}\n', ":1: t='0.4'"),
    "time as a boolean": ('{"t": true, "detections": []}\n', ":1: t=True"),
    "negative size": ('{"t": 0, "detections": [{"x_m": 1, "z_m": 1, "width_m": -1}]}\n', "negative"),
    "time going backwards": (OK.replace('"t": 0', '"t": 1') + OK, ":2: t=0.0 is earlier"),
    "cut off mid-line (not the last complete line)": (OK + '{"t": 1, "detec', ":2: not valid JSON"),
    "huge time (1e300 s)": ('{"t": 1e300, "detections": []}\n', "out of range"),
    "huge position (kilometres written as nanometres)": (
        '{"t": 0, "detections": [{"x_m": 1e300, "z_m": 1}]}\n', "x_m=1e\\+300 is out of range"),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_bad_detections_file_is_refused_in_one_line(case: str, tmp_path: Path) -> None:
    content, match = CASES[case]
    p = tmp_path / "detections.jsonl"
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    assert_bad_input(run_cli("track", p, "--json"), p.name, match=match)


def test_an_empty_detections_file_gives_no_tracks_and_exit_0(tmp_path: Path) -> None:
    p = tmp_path / "detections.jsonl"
    p.write_text("\n\n", encoding="utf-8")
    result = run_cli("track", p, "--json")
    assert (result.code, result.stdout, result.stderr) == (0, "", "")


def test_a_missing_detections_file_is_named(tmp_path: Path) -> None:
    assert_bad_input(run_cli("track", tmp_path / "gone.jsonl", "--json"), "gone.jsonl")
