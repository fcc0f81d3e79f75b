"""Inflation by the safety radius, doors kept open, snapping to the nearest free cell."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.planning.grid import disc_kernel, inflate, nearest_free_cell, traversable
from tests.planning.maps import two_rooms


def brute_inflate(blocked: np.ndarray, radius: float) -> np.ndarray:
    """A cell is unsafe when a disc of ``radius`` at its centre overlaps a blocked square."""
    rows, cols = blocked.shape
    out = np.zeros_like(blocked)
    for r in range(rows):
        for c in range(cols):
            for br, bc in np.argwhere(blocked):
                gap_r = max(abs(br - r) - 0.5, 0.0)
                gap_c = max(abs(bc - c) - 0.5, 0.0)
                if gap_r**2 + gap_c**2 < radius**2 or (br == r and bc == c):
                    out[r, c] = True
                    break
    return out


@settings(max_examples=40, deadline=None)
@given(cells=st.lists(st.tuples(st.integers(0, 14), st.integers(0, 16)), max_size=6),
       radius=st.floats(0.0, 4.0))
def test_inflation_equals_the_disc_overlap_definition(cells, radius):
    blocked = np.zeros((15, 17), dtype=bool)
    for r, c in cells:
        blocked[r, c] = True
    assert (inflate(blocked, radius) == brute_inflate(blocked, radius)).all()


def test_the_kernel_of_three_cells_reaches_three_cells_out():
    k = disc_kernel(3.0)
    assert k.shape == (7, 7)
    assert k[3, 0] and not k[0, 0]


def test_a_door_narrower_than_two_radii_stays_open_through_its_middle():
    lvl = two_rooms(door_width_cells=4)  # 0.4 m door, safety radius 0.3 m = 3 cells each side
    closed = ~inflate(lvl.blocked, 3.0)
    assert not closed[:, 29:31].any()  # plain inflation would shut the door
    free = traversable(lvl.blocked, 3.0, lvl.doors_mask)
    assert free[18:22, 29:31].any()
    assert not free[lvl.walls].any()  # walls themselves never open


def test_a_wide_door_keeps_the_full_clearance():
    lvl = two_rooms(door_width_cells=12)
    plain = traversable(lvl.blocked, 3.0)
    with_doors = traversable(lvl.blocked, 3.0, lvl.doors_mask)
    assert (plain == with_doors).all()


def test_the_nearest_free_cell_is_found_within_the_tolerance_only():
    free = np.zeros((10, 10), dtype=bool)
    free[5, 8] = True
    assert nearest_free_cell(free, 5, 5, 3.0) == (5, 8)
    assert nearest_free_cell(free, 5, 5, 2.5) is None
    assert nearest_free_cell(free, -3, 8, 9.0) == (5, 8)


@pytest.mark.parametrize("radius", [0.0, 1.0, 2.5])
def test_inflation_never_unblocks_a_blocked_cell(radius):
    rng = np.random.default_rng(1)
    blocked = rng.random((30, 30)) < 0.1
    assert inflate(blocked, radius)[blocked].all()
