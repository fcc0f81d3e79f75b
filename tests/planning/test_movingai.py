"""MovingAI file parsing: passable characters, coordinates, errors that name the line."""

from __future__ import annotations

import pytest

from isana.errors import InputFileError
from isana.planning.movingai import parse_map, parse_scen

MAP = "type octile\nheight 2\nwidth 3\nmap\n.@G\nST.\n"


def test_only_dot_g_and_s_are_passable():
    grid = parse_map(MAP)
    assert grid.tolist() == [[True, False, True], [True, False, True]]


def test_scenario_x_is_the_column_and_y_the_row():
    (sc,) = parse_scen("version 1\n0\tm.map\t3\t2\t2\t0\t0\t1\t2.41421356\n")
    assert sc.start == (0, 2)
    assert sc.goal == (1, 0)
    assert sc.optimal_length == pytest.approx(2.41421356)


def test_a_short_map_row_is_reported_with_its_line_number():
    with pytest.raises(InputFileError, match=r"m.map:6: map row has 2 cells, expected 3"):
        parse_map("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "m.map")


def test_a_map_without_its_header_is_refused():
    with pytest.raises(InputFileError, match="no 'map' line"):
        parse_map("....\n", "x.map")


def test_a_scenario_line_with_missing_fields_is_refused():
    with pytest.raises(InputFileError, match=r"s.scen:2: expected 9 fields"):
        parse_scen("version 1\n0\tm.map\t3\t2\n", "s.scen")
