"""Cognitive waypoints: line of sight, string pulling, turn counting."""

from __future__ import annotations

import itertools
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.planning.astar import GridSearch
from isana.planning.prune import corner_cells, count_turns, line_of_sight, polyline_length, prune_path


def test_line_of_sight_is_blocked_by_a_cell_on_the_segment():
    free = np.ones((5, 9), dtype=bool)
    assert line_of_sight(free, (2, 0), (2, 8))
    free[2, 4] = False
    assert not line_of_sight(free, (2, 0), (2, 8))


def test_line_of_sight_does_not_squeeze_between_diagonal_corners():
    free = np.ones((2, 2), dtype=bool)
    free[0, 1] = False
    assert not line_of_sight(free, (0, 0), (1, 1))


def test_an_l_shaped_corridor_prunes_to_one_corner_and_one_turn():
    free = np.zeros((20, 20), dtype=bool)
    free[2:5, 2:18] = True
    free[2:18, 15:18] = True
    search = GridSearch(free)
    path, _ = search.path((3, 2), (17, 16))
    cells = prune_path(free, path)
    assert len(cells) == 3
    assert count_turns([(c, r) for r, c in cells], math.radians(30)) == 1


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_every_pruned_leg_is_in_line_of_sight_and_no_longer_than_the_path(seed):
    rng = np.random.default_rng(seed)
    free = rng.random((40, 40)) > 0.2
    cells = np.argwhere(free)
    a, b = tuple(cells[0]), tuple(cells[-1])
    search = GridSearch(free)
    path, length = search.path(a, b)
    if not len(path):
        return
    pruned = prune_path(free, path)
    assert tuple(pruned[0]) == a and tuple(pruned[-1]) == b
    for p, q in itertools.pairwise(pruned):
        assert line_of_sight(free, tuple(p), tuple(q))
    assert polyline_length(pruned.astype(float)) <= length + 1e-9


def test_corner_cells_keep_only_direction_changes():
    path = np.array([[0, 0], [0, 1], [0, 2], [1, 3], [2, 4], [3, 4]])
    assert corner_cells(path).tolist() == [[0, 0], [0, 2], [2, 4], [3, 4]]


def test_two_chamfers_close_together_count_as_one_turn():
    pts = [(0.0, 0.0), (10.0, 0.0), (11.0, 1.0), (11.0, 10.0)]
    assert count_turns(pts, math.radians(30)) == 2
    assert count_turns(pts, math.radians(30), merge_leg=2.0) == 1
