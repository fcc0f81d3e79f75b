"""Bad control-point files for ``isana align``: exit 2 and one line naming the file and the line."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.hardening._cli import assert_bad_input, run_cli
from tests.hardening.conftest import JUNK

HEADER = "x_src,y_src,x_map,y_map\n"

CASES: dict[str, tuple[str | bytes, str]] = {
    "empty file": ("", "empty control-point file"),
    "header only": (HEADER, "no control points"),
    "binary junk": (JUNK, "not UTF-8"),
    "UTF-16 from a spreadsheet": ((HEADER + "0,0,1,1\n4,0,5,1\n").encode("utf-16"), "not UTF-8"),
    "wrong header": ("a,b,c,d\n1,2,3,4\n5,6,7,8\n", "lacks column"),
    "semicolons (European spreadsheet)": ("x_src;y_src;x_map;y_map\n0;0;1;1\n4;0;5;1\n", "lacks column"),
    "text in a number": (HEADER + "1,2,a,4\n3,4,5,6\n", r":2: x_map 'a' is not a number"),
    "NaN": (HEADER + "1,2,nan,4\n3,4,5,6\n", r":2: x_map must be finite"),
    "infinity": (HEADER + "1,2,3,4\n3,4,-inf,6\n", r":3: x_map must be finite"),
    "a short row": (HEADER + "1,2,3\n3,4,5,6\n", r":2: y_map '' is not a number"),
    "one point": (HEADER + "1,2,3,4\n", "fewer than 2 distinct"),
    "the same point twice": (HEADER + "1,2,3,4\n1,2.0004,3,4\n", "fewer than 2 distinct"),
    "huge values": (HEADER + "1e308,1e308,1e308,1e308\n-1e308,-1e308,3,4\n", "out of range"),
    "decimal commas (issue 22)": (HEADER + "1,5,2,5,3,5,4,5\n0,0,1,1\n", "decimal comma"),
    "a quoted decimal comma": (HEADER + '"1,5",2,3,4\n0,0,1,1\n', "decimal comma"),
    "a field over 131,072 characters (issue 22)": (HEADER + "1,2,3," + "4" * 140_000 + "\n0,0,1,1\n",
                                                   r":2: .*field"),
    "a broken quote in a huge field": (HEADER + '"' + "x" * 140_000 + "\n", r":2: "),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_bad_control_point_file_is_refused_in_one_line(case: str, tmp_path: Path) -> None:
    content, match = CASES[case]
    p = tmp_path / "control.csv"
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    assert_bad_input(run_cli("align", p, "--json"), p.name, match=match)


def test_a_byte_order_mark_from_a_spreadsheet_is_accepted(tmp_path: Path) -> None:
    p = tmp_path / "control.csv"
    p.write_text("\ufeff" + HEADER + "0,0,10,20\n4,0,10,24\n0,3,7,20\n", encoding="utf-8")
    result = run_cli("align", p, "--json")
    assert result.code == 0, result.stderr
    assert '"n":3' in result.stdout


@pytest.mark.parametrize("device", ["/dev/zero", "fifo"])
def test_a_device_or_fifo_as_control_points_is_refused_without_hanging(device: str,
                                                                        tmp_path: Path) -> None:
    import os

    p = tmp_path / "control.csv"
    if device == "fifo":
        os.mkfifo(p)
    else:
        p.symlink_to(device)
    assert_bad_input(run_cli("align", p, "--json", timeout_s=10), p.name, match="not a (regular )?file")
