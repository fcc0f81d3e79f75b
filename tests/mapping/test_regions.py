"""Region growing: Prim's MST (Algorithm 1) and component labelling give the same regions."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from isana.mapping.raster import GridFrame, draw_segments
from isana.mapping.regions import grow_region_prim, label_regions


@settings(max_examples=60, deadline=None)
@given(arrays(np.bool_, st.tuples(st.integers(1, 14), st.integers(1, 14)), elements=st.booleans()), st.data())
def test_prim_region_from_any_seed_is_the_labelled_component(free: np.ndarray, data: st.DataObject) -> None:
    labels, _ = label_regions(free)
    r = data.draw(st.integers(0, free.shape[0] - 1))
    c = data.draw(st.integers(0, free.shape[1] - 1))
    grown = grow_region_prim(free, (r, c))
    if not free[r, c]:
        assert not grown.any()
    else:
        assert np.array_equal(grown, labels == labels[r, c])


def test_prim_region_does_not_leave_the_grid_or_cross_barriers() -> None:
    free = np.ones((5, 7), dtype=bool)
    free[:, 3] = False
    grown = grow_region_prim(free, (2, 1))
    assert grown[:, :3].all()
    assert not grown[:, 3:].any()


def test_a_one_cell_diagonal_wall_line_stops_four_connected_growth() -> None:
    frame = GridFrame(0.0, 0.0, 0.1, 40, 40)
    wall = frame.empty()
    draw_segments(wall, frame, [((0.0, 0.03), (4.0, 3.7))])  # steep-ish diagonal across the grid
    labels, count = label_regions(~wall.astype(bool))
    assert count == 3  # the wall (label 0) and the two sides
    assert labels[0, 39] != labels[39, 0]


def test_an_empty_grid_has_one_region() -> None:
    labels, count = label_regions(np.ones((3, 3), dtype=bool))
    assert count == 2
    assert (labels == 1).all()
