"""Exact octile A*: MovingAI optima, a plain Dijkstra reference, heuristics that agree."""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.planning.astar import GridSearch, _jps, _search, octile_distance
from isana.planning.movingai import parse_map, parse_scen

MOVINGAI = ["room-32-32-4", "room-64-64-8", "maze-32-32-4", "maze-128-128-1", "den312d", "lak303d",
            "Berlin_1_256", "warehouse-10-20-10-2-1", "random-32-32-10"]


def dijkstra_length(free: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> float:
    """A reference written independently: heapq Dijkstra, octile moves, no corner cutting."""
    rows, cols = free.shape
    if not (free[start] and free[goal]):
        return math.inf
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if (r, c) == goal:
            return d
        if d > dist[(r, c)]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr == dc == 0:
                    continue
                nr, nc = r + dr, c + dc
                if not (0 <= nr < rows and 0 <= nc < cols) or not free[nr, nc]:
                    continue
                if dr and dc and not (free[r + dr, c] and free[r, c + dc]):
                    continue
                nd = d + (math.sqrt(2.0) if dr and dc else 1.0)
                if nd < dist.get((nr, nc), math.inf):
                    dist[(nr, nc)] = nd
                    heapq.heappush(heap, (nd, (nr, nc)))
    return math.inf


@pytest.mark.parametrize("name", MOVINGAI)
def test_every_movingai_scenario_matches_the_published_optimum(shared_data, name):
    folder = shared_data / "movingai"
    grid = parse_map((folder / f"{name}.map").read_text(encoding="latin-1"), name)
    scenarios = parse_scen((folder / f"{name}.scen").read_text(), name)
    search = GridSearch(grid)
    worst = max(abs(search.length(s.start, s.goal) - s.optimal_length) for s in scenarios)
    assert worst <= 1e-3


def test_landmark_searches_give_the_same_lengths_on_a_movingai_map(shared_data):
    folder = shared_data / "movingai"
    grid = parse_map((folder / "den312d.map").read_text(encoding="latin-1"))
    scenarios = parse_scen((folder / "den312d.scen").read_text())[::5]
    search = GridSearch(grid)
    search.add_landmarks(6)
    for s in scenarios:
        assert search.length(s.start, s.goal) == pytest.approx(s.optimal_length, abs=1e-3)


grids = st.integers(min_value=2, max_value=14).flatmap(
    lambda n: st.lists(st.lists(st.booleans(), min_size=n, max_size=n), min_size=2, max_size=12))


@settings(max_examples=120, deadline=None)
@given(rows=grids, data=st.data())
def test_search_length_equals_a_plain_dijkstra_and_is_at_least_the_octile_distance(rows, data):
    noise = np.random.default_rng(len(rows)).random((len(rows), len(rows[0]))) < 0.5
    free = ~np.array(rows, dtype=bool) | noise
    cells = [tuple(int(v) for v in rc) for rc in np.argwhere(free)]
    if len(cells) < 2:
        return
    a = data.draw(st.sampled_from(cells))
    b = data.draw(st.sampled_from(cells))
    search = GridSearch(free)
    got = search.length(a, b)
    want = dijkstra_length(free, a, b)
    if math.isinf(want):
        assert math.isinf(got)
        return
    assert got == pytest.approx(want, abs=1e-9)
    assert got >= octile_distance(a[0] - b[0], a[1] - b[1]) - 1e-9
    path, length = search.path(a, b)
    assert length == pytest.approx(got)
    steps = np.abs(np.diff(path, axis=0))
    assert (steps.max(axis=1) == 1).all()  # 8-connected, one cell at a time
    assert free[path[:, 0], path[:, 1]].all()
    for (r0, c0), (r1, c1) in itertools.pairwise(path):
        if r0 != r1 and c0 != c1:  # no corner cutting
            assert free[r1, c0] and free[r0, c1]
    walked = float(np.where(steps.sum(axis=1) == 2, math.sqrt(2.0), 1.0).sum())
    assert walked == pytest.approx(length)


def test_a_diagonal_between_two_blocked_corners_is_refused():
    free = np.array([[True, False], [False, True]])
    assert math.isinf(GridSearch(free).length((0, 0), (1, 1)))


def test_the_cost_to_go_field_as_heuristic_stays_exact_when_cells_are_blocked_later():
    rng = np.random.default_rng(3)
    free = rng.random((60, 70)) > 0.25
    free[30, :] = True
    search = GridSearch(free)
    goal = (30, 69)
    field = search.padded_field(search.cost_to_go(goal))
    extra = np.array([r * 70 + 35 for r in range(20, 40)], dtype=np.int64)
    blocked = free.copy()
    blocked.ravel()[extra] = False
    reference = GridSearch(blocked)
    for start in [(30, 0), (10, 5), (50, 3)]:
        if not free[start]:
            continue
        _, with_field = search.path(start, goal, field=field, extra_blocked=extra)
        assert with_field == pytest.approx(reference.length(start, goal))
    assert search.free.ravel()[extra].any()  # blocking was temporary


def test_the_plain_python_kernel_gives_the_compiled_answer():
    rng = np.random.default_rng(5)
    free = rng.random((20, 25)) > 0.3
    cells = np.argwhere(free)
    a, b = tuple(cells[0]), tuple(cells[-1])
    search = GridSearch(free)
    compiled = search.length(a, b)
    s, t = search._index(a), search._index(b)
    plain = search._run(s, t, 0, None, kernel=getattr(_search, "py_func", _search))
    assert plain == pytest.approx(compiled)


def test_a_cell_outside_the_grid_is_refused():
    with pytest.raises(ValueError, match=r"outside the 3×3 grid"):
        GridSearch(np.ones((3, 3), dtype=bool)).length((0, 0), (5, 1))


def test_plain_a_star_and_jump_point_search_agree_on_a_game_map(shared_data):
    folder = shared_data / "movingai"
    grid = parse_map((folder / "lak303d.map").read_text(encoding="latin-1"))
    scenarios = parse_scen((folder / "lak303d.scen").read_text())[::7]
    search = GridSearch(grid)
    for sc in scenarios:
        a_star = search._run(search._index(sc.start), search._index(sc.goal), 0, None)
        assert a_star == pytest.approx(sc.optimal_length, abs=1e-3)
        assert search.length(sc.start, sc.goal) == pytest.approx(a_star, abs=1e-9)


def test_the_plain_python_jump_point_search_gives_the_compiled_answer():
    rng = np.random.default_rng(8)
    free = rng.random((25, 30)) > 0.25
    cells = np.argwhere(free)
    search = GridSearch(free)
    for a, b in [(tuple(cells[0]), tuple(cells[-1])), (tuple(cells[5]), tuple(cells[-9]))]:
        compiled = search.length(a, b)
        plain = search._run_jps(search._index(a), search._index(b), kernel=getattr(_jps, "py_func", _jps))
        assert plain == pytest.approx(compiled)


def test_a_jump_point_path_is_filled_in_cell_by_cell():
    free = np.ones((30, 30), dtype=bool)
    free[5:25, 15] = False
    path, length = GridSearch(free).path((15, 2), (15, 28))
    steps = np.abs(np.diff(path, axis=0))
    assert (steps.max(axis=1) == 1).all()
    assert length == pytest.approx(float(np.where(steps.sum(axis=1) == 2, math.sqrt(2.0), 1.0).sum()))
