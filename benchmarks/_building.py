"""A synthetic office floor for planning benchmarks: rooms, corridors, doors and furniture.

Deterministic for a seed. 700 × 640 cells at 5 cm is a 35 × 32 m floor, the size the planning
issue names; walls are 15 cm thick, doors 90 cm wide, corridors 2 m wide.
"""

from __future__ import annotations

import numpy as np

__all__ = ["building_blocked", "long_queries"]


def building_blocked(rows: int = 700, cols: int = 640, seed: int = 7, res_m: float = 0.05) -> np.ndarray:
    """Blocked cells (walls and furniture) of a synthetic office floor."""
    rng = np.random.default_rng(seed)
    cell = lambda m: max(1, round(m / res_m))  # noqa: E731
    wall, door, corridor = cell(0.15), cell(0.9), cell(2.0)
    b = np.zeros((rows, cols), dtype=bool)
    b[:wall, :] = b[-wall:, :] = True
    b[:, :wall] = b[:, -wall:] = True
    # two horizontal corridors and one vertical spine split the floor into room bands
    h_rows = [rows // 3, 2 * rows // 3]
    v_col = cols // 2
    bands: list[tuple[int, int]] = []
    edges = [0, *[r for hr in h_rows for r in (hr - corridor // 2, hr + corridor // 2)], rows]
    for top, bottom in zip(edges[0::2], edges[1::2]):
        bands.append((top, bottom))
    for hr in h_rows:  # corridor walls, with doors into every room
        for r in (hr - corridor // 2 - wall, hr + corridor // 2):
            b[r : r + wall, :] = True
    for side in (v_col - corridor // 2 - wall, v_col + corridor // 2):
        b[:, side : side + wall] = True
    for hr in h_rows:  # open the corridor crossings
        b[
            hr - corridor // 2 : hr + corridor // 2,
            v_col - corridor // 2 - wall : v_col + corridor // 2 + wall,
        ] = False
        b[
            hr - corridor // 2 - wall : hr + corridor // 2 + wall,
            v_col - corridor // 2 : v_col + corridor // 2,
        ] = False
    b[: h_rows[0] - corridor // 2 - wall, v_col - corridor // 2 : v_col + corridor // 2] = False
    b[h_rows[-1] + corridor // 2 + wall :, v_col - corridor // 2 : v_col + corridor // 2] = False
    b[
        h_rows[0] + corridor // 2 + wall : h_rows[1] - corridor // 2 - wall,
        v_col - corridor // 2 : v_col + corridor // 2,
    ] = False
    for top, bottom in bands:
        top_i = top + wall  # inside the outer or corridor wall
        bottom_i = bottom - wall
        for left, right in (
            (wall, v_col - corridor // 2 - wall),
            (v_col + corridor // 2 + wall, cols - wall),
        ):
            x = left
            while x < right - cell(3.0):
                w = int(rng.integers(cell(3.0), cell(6.0)))
                x2 = min(right, x + w)
                if right - x2 < cell(3.0):
                    x2 = right
                if x2 < right:
                    b[top_i:bottom_i, x2 : x2 + wall] = True
                # a door from the room to the nearest corridor (above or below the band)
                d0 = int(rng.integers(x + wall + 1, max(x + wall + 2, x2 - door - wall)))
                if top > 0:
                    b[top : top + wall, d0 : d0 + door] = False
                if bottom < rows:
                    b[bottom - wall : bottom, d0 : d0 + door] = False
                # furniture: a desk or two, clear of the door
                for _ in range(int(rng.integers(1, 3))):
                    fw, fh = int(rng.integers(cell(0.6), cell(1.6))), int(rng.integers(cell(0.6), cell(1.2)))
                    fx = int(
                        rng.integers(x + wall + cell(0.8), max(x + wall + cell(0.8) + 1, x2 - fw - cell(0.8)))
                    )
                    fy = int(
                        rng.integers(top_i + cell(1.2), max(top_i + cell(1.2) + 1, bottom_i - fh - cell(1.2)))
                    )
                    b[fy : fy + fh, fx : fx + fw] = True
                x = x2 + wall
    return b


def long_queries(
    free: np.ndarray, n: int = 300, seed: int = 11, min_frac: float = 0.6
) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """``n`` (start, goal) cell pairs on free cells at least ``min_frac`` of the diagonal apart."""
    rng = np.random.default_rng(seed)
    rows, cols = free.shape
    cells = np.argwhere(free)
    need = min_frac * float(np.hypot(rows, cols))
    out: list[tuple[tuple[int, int], tuple[int, int]]] = []
    while len(out) < n:
        a, b = cells[rng.integers(len(cells))], cells[rng.integers(len(cells))]
        if float(np.hypot(*(a - b))) >= need:
            out.append(((int(a[0]), int(a[1])), (int(b[0]), int(b[1]))))
    return out
