"""The traversable grid: blocked cells inflated by the user's safety radius, doors kept open.

A cell is unsafe when the user, a disc of ``safety_radius_m`` centred on the cell centre,
would overlap a blocked cell (a square of the grid). Door openings are often narrower than two
radii, so inflation would close them: around every door cell the inflation is lifted (never the
walls themselves), which keeps a passage through each door.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

__all__ = [
    "blocked_disc_cells",
    "carve_doors",
    "disc_kernel",
    "inflate",
    "nearest_free_cell",
    "traversable",
]


def disc_kernel(radius_cells: float) -> np.ndarray:
    """Offsets whose square cell comes closer than ``radius_cells`` to the centre cell's centre."""
    reach = max(0, math.ceil(radius_cells + 0.5) - 1) if radius_cells > 0 else 0
    offsets = np.arange(-reach, reach + 1)
    gap = np.maximum(np.abs(offsets) - 0.5, 0.0)
    dist2 = gap[:, None] ** 2 + gap[None, :] ** 2
    return (dist2 < radius_cells**2) | (dist2 == 0)


def inflate(blocked: np.ndarray, radius_cells: float) -> np.ndarray:
    """Blocked cells grown by a disc of ``radius_cells`` (exact disc, see :func:`disc_kernel`).

    Uses OpenCV's dilation (vectorised, well under a millisecond on a 700×640 grid).
    """
    blocked = np.asarray(blocked, dtype=bool)
    if radius_cells <= 0:
        return blocked.copy()
    import cv2

    kernel = disc_kernel(radius_cells).astype(np.uint8)
    grown = cv2.dilate(blocked.view(np.uint8), kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0)
    return grown.view(bool)


def carve_doors(inflated: np.ndarray, blocked: np.ndarray, door_cells: np.ndarray,
                radius_cells: float, min_radius_cells: float = 0.0) -> np.ndarray:
    """``inflated`` with every door that inflation closed opened again, as wide as it allows.

    A door (a connected group of door cells) is closed when none of its cells is free after
    inflation. Near such a door (within ``radius_cells`` + 1 of its cells) the blocked cells
    are inflated only by the radius the opening leaves room for (half its width less one
    cell), so the passage runs through the middle of the doorway. Raw ``blocked`` cells stay
    blocked, and the passage keeps at least ``min_radius_cells`` (the body) from the jambs: a door
    narrower than the body stays closed.
    """
    door_cells = np.asarray(door_cells, dtype=bool)
    if not door_cells.any():
        return inflated
    from scipy import ndimage

    labels, _ = ndimage.label(door_cells, structure=np.ones((3, 3), dtype=bool))
    out = inflated.copy()
    by_radius: dict[float, list[int]] = {}
    for k, sl in enumerate(ndimage.find_objects(labels), 1):
        if sl is None:
            continue
        mine = labels[sl] == k
        if (~inflated[sl] & mine).any():
            continue  # still open
        width = max(sl[0].stop - sl[0].start, sl[1].stop - sl[1].start)
        small = max(min_radius_cells, min(radius_cells, width / 2.0 - 1.0))
        by_radius.setdefault(min(small, radius_cells), []).append(k)
    for small, ids in by_radius.items():
        zone = inflate(np.isin(labels, ids), radius_cells + 1.0) & ~blocked
        out[zone] = inflate(blocked, small)[zone]
    return out


def traversable(blocked: np.ndarray, radius_cells: float, door_cells: np.ndarray | None = None,
                min_radius_cells: float = 0.0) -> np.ndarray:
    """Free cells (True) of a grid after inflation by ``radius_cells``, door openings kept as
    wide as they allow but never closer than ``min_radius_cells`` to their jambs."""
    blocked = np.asarray(blocked, dtype=bool)
    grown = inflate(blocked, radius_cells)
    if door_cells is not None:
        grown = carve_doors(grown, blocked, door_cells, radius_cells, min_radius_cells)
    return ~grown


def nearest_free_cell(free: np.ndarray, row: int, col: int, max_cells: float) -> tuple[int, int] | None:
    """The free cell nearest to (row, col) within ``max_cells`` (centre distance), or None.

    (row, col) may lie outside the grid; ties go to the lowest (row, col).
    """
    rows, cols = free.shape
    reach = math.floor(max_cells)
    r0, r1 = max(0, row - reach), min(rows, row + reach + 1)
    c0, c1 = max(0, col - reach), min(cols, col + reach + 1)
    if r0 >= r1 or c0 >= c1:
        return None
    window = free[r0:r1, c0:c1]
    if not window.any():
        return None
    rr, cc = np.nonzero(window)
    d2 = (rr + r0 - row) ** 2 + (cc + c0 - col) ** 2
    best = int(np.argmin(d2))
    if d2[best] > max_cells**2:
        return None
    return (int(rr[best] + r0), int(cc[best] + c0))


def blocked_disc_cells(shape: tuple[int, int], discs: Iterable[tuple[float, float, float]],
                       keep_clear: Sequence[tuple[int, int]] = ()) -> np.ndarray:
    """Flat indices of cells whose centres lie within discs given in cell units (row, col, radius).

    A disc that would cover a cell of ``keep_clear`` (the user's own cell, the goal) is not
    used: nothing can be planned around an obstacle one stands in, and the caller alerts instead.
    """
    rows, cols = shape
    out: list[np.ndarray] = []
    for rc, cc, rad in discs:
        if rad <= 0 or any((kr - rc) ** 2 + (kc - cc) ** 2 <= rad**2 for kr, kc in keep_clear):
            continue
        r0, r1 = max(0, math.floor(rc - rad)), min(rows - 1, math.ceil(rc + rad))
        c0, c1 = max(0, math.floor(cc - rad)), min(cols - 1, math.ceil(cc + rad))
        if r0 > r1 or c0 > c1:
            continue
        rr, cs = np.mgrid[r0:r1 + 1, c0:c1 + 1]
        inside = (rr - rc) ** 2 + (cs - cc) ** 2 <= rad**2
        out.append((rr[inside] * cols + cs[inside]).astype(np.int64))
    if not out:
        return np.empty(0, dtype=np.int64)
    return np.unique(np.concatenate(out))
