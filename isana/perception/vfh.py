"""Vector field histogram (Borenstein and Koren 1991) over the horizontal occupancy map.

Each occupied cell within ``range_m`` adds ``1 - r/range_m`` (nearer weighs more) to every
sector its bearing falls in once the cell is widened by the walker's radius
(``asin((radius + half cell) / r)`` either side). A sector is free when its cost is at most
``threshold`` and it lies inside the camera's field of view: what was not seen is never free.
Bearings are in degrees, positive to the right of straight ahead (as ``Obstacle.bearing_rad``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from isana.perception.occupancy import OccupancyMap

__all__ = [
    "PolarHistogram",
    "VfhModel",
]


@dataclass(frozen=True, slots=True, eq=False)
class PolarHistogram:
    """The VFH of one frame: cost per sector, which sectors were seen, which are free."""

    stamp_ns: int
    centres_deg: np.ndarray
    sector_deg: float
    cost: np.ndarray
    seen: np.ndarray
    free: np.ndarray
    range_m: float

    @property
    def free_directions_deg(self) -> tuple[float, ...]:
        """Centres of the free sectors, left to right."""
        return tuple(float(c) for c in self.centres_deg[self.free])

    def free_valleys_deg(self) -> tuple[tuple[float, float], ...]:
        """Runs of adjacent free sectors as (leftmost edge, rightmost edge) bearings."""
        valleys: list[tuple[float, float]] = []
        start = None
        half = self.sector_deg / 2
        for i, is_free in enumerate([*self.free.tolist(), False]):
            if is_free and start is None:
                start = i
            elif not is_free and start is not None:
                valleys.append((float(self.centres_deg[start] - half), float(self.centres_deg[i - 1] + half)))
                start = None
        return tuple(valleys)


class VfhModel:
    """Precomputed sector spans of every horizontal-map cell, so a frame costs one bincount."""

    def __init__(self, *, cell_m: float, x0_m: float, z0_m: float, nx: int, nz: int,
                 sector_deg: float, range_m: float, radius_m: float, threshold: float) -> None:
        if sector_deg <= 0 or abs(90.0 / sector_deg - round(90.0 / sector_deg)) > 1e-6:
            raise ValueError(f"VFH sector of {sector_deg}° must divide 90° evenly (e.g. 5 or 10)")
        self.sector_deg = sector_deg
        self.range_m = range_m
        self.threshold = threshold
        half_count = round(90.0 / sector_deg)
        self.centres_deg = np.arange(-half_count, half_count + 1) * sector_deg
        n_sectors = self.centres_deg.size
        x = x0_m + (np.arange(nx) + 0.5) * cell_m
        z = z0_m + (np.arange(nz) + 0.5) * cell_m
        xx, zz = np.meshgrid(x, z)  # [iz, ix]
        r = np.hypot(xx, zz)
        bearing = np.degrees(np.arctan2(xx, zz))
        widen = np.degrees(np.arcsin(np.clip((radius_m + 0.5 * cell_m) / np.maximum(r, 1e-6), 0.0, 1.0)))
        lo = np.ceil((bearing - widen) / sector_deg - 0.5).astype(int) + half_count
        hi = np.floor((bearing + widen) / sector_deg + 0.5).astype(int) + half_count
        self._lo = np.clip(lo, 0, n_sectors).ravel()
        self._hi = np.clip(hi + 1, 0, n_sectors).ravel()
        self._weight = np.where(r < range_m, 1.0 - r / range_m, 0.0).ravel()
        self._n_sectors = n_sectors

    def histogram(self, horizontal: OccupancyMap, fov_deg: tuple[float, float]) -> PolarHistogram:
        """The VFH of an occupancy map seen through bearings ``fov_deg`` = (leftmost, rightmost)."""
        cells = np.flatnonzero(horizontal.occupied.ravel())
        cells = cells[self._weight[cells] > 0]
        n = self._n_sectors
        diff = np.bincount(self._lo[cells], weights=self._weight[cells], minlength=n + 1)
        diff -= np.bincount(self._hi[cells], weights=self._weight[cells], minlength=n + 1)
        cost = np.cumsum(diff)[:n]
        cost[np.abs(cost) < 1e-9] = 0.0
        half = self.sector_deg / 2
        left, right = fov_deg
        seen = (self.centres_deg - half >= left - 1e-9) & (self.centres_deg + half <= right + 1e-9)
        free = seen & (cost <= self.threshold)
        return PolarHistogram(horizontal.stamp_ns, self.centres_deg, self.sector_deg, cost, seen, free,
                              self.range_m)

    @staticmethod
    def field_of_view_deg(ray_x: np.ndarray, ray_z: np.ndarray) -> tuple[float, float]:
        """Leftmost and rightmost bearing of the given user-frame ray directions looking forward."""
        ahead = ray_z > 1e-6
        if not np.any(ahead):
            return (0.0, 0.0)
        bearings = np.degrees(np.arctan2(ray_x[ahead], ray_z[ahead]))
        return (float(bearings.min()), float(bearings.max()))

