"""Bad MovingAI benchmark files for ``isana plan --grid --scen``: exit 2, one line (issue 22)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.hardening._cli import assert_bad_input, run_cli

GOOD_MAP = "type octile\nheight 2\nwidth 3\nmap\n...\n...\n"
GOOD_SCEN = "version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\t2.41421356\n"

MAPS: dict[str, tuple[str, str]] = {
    "negative height": ("type octile\nheight -2\nwidth 3\nmap\n...\n...\n", "out of range"),
    "10^20 width": ("type octile\nheight 2\nwidth 100000000000000000000\nmap\n...\n...\n",
                    "out of range"),
    "a 10^5 × 10^5 bomb": ("type octile\nheight 100000\nwidth 100000\nmap\n...\n", "out of range"),
    "an unknown type": ("type hexagonal\nheight 2\nwidth 3\nmap\n...\n...\n", "type octile"),
    "no type line": ("height 2\nwidth 3\nmap\n...\n...\n", "type octile"),
    "a long row": ("type octile\nheight 2\nwidth 3\nmap\n....\n...\n", ":5: map row has 4 cells"),
    "rows past the height": ("type octile\nheight 2\nwidth 3\nmap\n...\n...\n...\n", "more rows"),
}
SCENS: dict[str, tuple[str, str]] = {
    "no version line": ("0\tm.map\t3\t2\t0\t0\t2\t1\t2.4\n", "version 1"),
    "version 7": ("version 7\n0\tm.map\t3\t2\t0\t0\t2\t1\t2.4\n", "version 1"),
    "another map's scenarios": ("version 1\n0\tm.map\t30\t20\t0\t0\t2\t1\t2.4\n", "is this the map"),
    "a huge integer": ("version 1\n0\tm.map\t3\t2\t0\t0\t2\t" + "1" * 5000 + "\t2.4\n", "numbers"),
}


@pytest.mark.parametrize("case", MAPS, ids=list(MAPS))
def test_a_bad_map_is_refused_in_one_line(case: str, tmp_path: Path) -> None:
    text, match = MAPS[case]
    grid, scen = tmp_path / "m.map", tmp_path / "m.scen"
    grid.write_text(text)
    scen.write_text(GOOD_SCEN)
    assert_bad_input(run_cli("plan", "--grid", grid, "--scen", scen, "--json"), "m.map", match=match)


@pytest.mark.parametrize("case", SCENS, ids=list(SCENS))
def test_a_bad_scenario_file_is_refused_in_one_line(case: str, tmp_path: Path) -> None:
    text, match = SCENS[case]
    grid, scen = tmp_path / "m.map", tmp_path / "m.scen"
    grid.write_text(GOOD_MAP)
    scen.write_text(text)
    assert_bad_input(run_cli("plan", "--grid", grid, "--scen", scen, "--json"), "m.scen", match=match)


def test_the_good_pair_still_plans(tmp_path: Path) -> None:
    grid, scen = tmp_path / "m.map", tmp_path / "m.scen"
    grid.write_text(GOOD_MAP)
    scen.write_text(GOOD_SCEN)
    result = run_cli("plan", "--grid", grid, "--scen", scen, "--json")
    assert result.code == 0, result.stderr
    assert result.stdout == '{"index":0,"length":2.41421356}\n'
