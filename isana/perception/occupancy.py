"""The voxel grid and the two time-stamped occupancy maps (TSM) projected from it.

The grid lives in the user frame (x right, y up, z forward, metres). Voxel arrays are indexed
``[iy, iz, ix]`` (height layer, forward row, sideways column); cell ``ix`` covers
``x0 + ix·c ≤ x < x0 + (ix+1)·c`` and likewise for z and height, with ``c`` the voxel edge.
The horizontal map (top view) is indexed ``[iz, ix]`` (row 0 = nearest), the vertical map
(front view) ``[iy, ix]`` (row 0 = lowest layer above the floor clearance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

__all__ = [
    "OccupancyMap",
    "VoxelGrid",
]


@dataclass(frozen=True, slots=True)
class VoxelGrid:
    """Extent and cell size of the voxel grid, in the user frame (metres)."""

    cell_m: float
    x0_m: float
    nx: int
    z0_m: float
    nz: int
    y0_m: float
    ny: int

    @classmethod
    def covering(cls, cell_m: float, max_range_m: float, min_range_m: float,
                 floor_clearance_m: float, max_height_m: float) -> VoxelGrid:
        """The grid spanning x ±max range, z from the minimum range, heights clearance..max."""
        nx = 2 * math.ceil(max_range_m / cell_m - 1e-9)
        nz = math.ceil((max_range_m - min_range_m) / cell_m - 1e-9)
        ny = max(1, math.ceil((max_height_m - floor_clearance_m) / cell_m - 1e-9))
        return cls(cell_m, -nx / 2 * cell_m, nx, min_range_m, nz, floor_clearance_m, ny)

    @property
    def shape(self) -> tuple[int, int, int]:
        """(ny, nz, nx): the array shape of voxel counts."""
        return (self.ny, self.nz, self.nx)

    def x_centres_m(self) -> np.ndarray:
        """x of every column centre."""
        return self.x0_m + (np.arange(self.nx) + 0.5) * self.cell_m

    def z_centres_m(self) -> np.ndarray:
        """z of every row centre of the horizontal map."""
        return self.z0_m + (np.arange(self.nz) + 0.5) * self.cell_m

    def y_bottoms_m(self) -> np.ndarray:
        """Height of the bottom of every layer."""
        return self.y0_m + np.arange(self.ny) * self.cell_m


@dataclass(frozen=True, slots=True, eq=False)
class OccupancyMap:
    """One time-stamped 2-D occupancy map (a TSM): point counts and occupied cells.

    ``view`` is ``"horizontal"`` (top view; rows along ``z_m`` forward, columns along ``x_m``)
    or ``"vertical"`` (front view; rows along height above the floor, columns along ``x_m``).
    Row 0 is the nearest row / the lowest layer. Cell ``(r, c)`` has its lower corner at
    ``(x0_m + c·cell_m, row0_m + r·cell_m)``. Arrays are shared, treat them as read-only.
    """

    stamp_ns: int
    view: Literal["horizontal", "vertical"]
    counts: np.ndarray
    occupied: np.ndarray
    cell_m: float
    x0_m: float
    row0_m: float

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns)."""
        return (int(self.occupied.shape[0]), int(self.occupied.shape[1]))

    def cell_centre_m(self, row: int, col: int) -> tuple[float, float]:
        """(x_m, row-axis metres) of a cell centre: (x, z) on the top view, (x, height) on the front."""
        return (self.x0_m + (col + 0.5) * self.cell_m, self.row0_m + (row + 0.5) * self.cell_m)

    def occupied_centres_m(self) -> np.ndarray:
        """(n, 2) array of the occupied cells' centres, as :meth:`cell_centre_m`."""
        rows, cols = np.nonzero(self.occupied)
        return np.column_stack([self.x0_m + (cols + 0.5) * self.cell_m,
                                self.row0_m + (rows + 0.5) * self.cell_m])
