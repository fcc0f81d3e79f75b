"""The semantic map: grids and context-aware layers for every level of a building.

Grid convention (all levels): cell ``(row, col)`` has its centre at
``x = origin_x_m + (col + 0.5) * resolution_m`` and ``y = origin_y_m + (row + 0.5) * resolution_m``,
so row 0 is the southernmost row (y up, as in DXF). Arrays are read-only numpy arrays.

Builders live in :mod:`isana.mapping`; the file format in :mod:`isana.io.mapfile`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    import numpy as np

__all__ = [
    "Connector",
    "Door",
    "LevelMap",
    "MAX_GRID_CELLS",
    "MapIssue",
    "Poi",
    "RESOLUTION_RANGE_M",
    "Region",
    "SemanticMap",
]

#: the largest grid one level may have (the builder refuses more; a map file claiming more is damaged)
MAX_GRID_CELLS = 60_000_000
#: the grid cell sizes a map may use (metres)
RESOLUTION_RANGE_M = (0.01, 2.0)

RegionKind = Literal["room", "hallway", "unknown"]


@dataclass(frozen=True, slots=True)
class MapIssue:
    """A recoverable problem found while building a map (audit entry, not an exception)."""

    code: str
    message: str
    level: int | None = None
    x_m: float | None = None
    y_m: float | None = None


@dataclass(frozen=True, slots=True)
class Region:
    """A room, hallway or unknown area of one level; ``region_id`` indexes ``LevelMap.regions``."""

    region_id: int
    kind: RegionKind
    label: str | None
    area_m2: float
    centroid_x_m: float
    centroid_y_m: float
    door_ids: tuple[int, ...] = ()
    label_x_m: float | None = None
    label_y_m: float | None = None

    @property
    def anchor(self) -> tuple[float, float]:
        """The point that stands for the region: its label's point, else its centroid."""
        if self.label_x_m is not None and self.label_y_m is not None:
            return (self.label_x_m, self.label_y_m)
        return (self.centroid_x_m, self.centroid_y_m)


@dataclass(frozen=True, slots=True)
class Door:
    """A door opening (closed with door cells in the grid), joining up to two regions."""

    door_id: int
    x_m: float
    y_m: float
    width_m: float
    region_ids: tuple[int, ...] = ()


@dataclass(frozen=True, slots=True)
class Poi:
    """A named point of interest."""

    name: str
    x_m: float
    y_m: float
    level: int
    kind: str = "poi"


@dataclass(frozen=True, slots=True)
class Connector:
    """An elevator or stairs joining levels at the same map position."""

    name: str
    kind: Literal["elevator", "stairs"]
    x_m: float
    y_m: float
    levels: tuple[int, ...]


@dataclass(frozen=True, slots=True, eq=False)
class LevelMap:
    """One floor: the traversable grid and the context-aware layers.

    ``walls``: bool, walls (closed door openings are *not* walls: see ``doors_mask``).
    ``furniture``: bool, obstacles that block walking but never bound a region.
    ``doors_mask``: bool, door cells that close door openings for region growing.
    ``region_ids``: int32, the region each cell belongs to (-1 for none / outside).
    """

    level: int
    resolution_m: float
    origin_x_m: float
    origin_y_m: float
    walls: np.ndarray
    furniture: np.ndarray
    doors_mask: np.ndarray
    region_ids: np.ndarray
    regions: tuple[Region, ...] = ()
    doors: tuple[Door, ...] = ()
    name: str = ""

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the grids."""
        return (int(self.walls.shape[0]), int(self.walls.shape[1]))

    @property
    def blocked(self) -> np.ndarray:
        """Cells a person cannot stand in: walls and furniture."""
        return self.walls | self.furniture

    def cell_of(self, x_m: float, y_m: float) -> tuple[int, int]:
        """The (row, col) holding a map point (may lie outside the grid)."""
        col = math.floor((x_m - self.origin_x_m) / self.resolution_m)
        row = math.floor((y_m - self.origin_y_m) / self.resolution_m)
        return (row, col)

    def centre_of(self, row: int, col: int) -> tuple[float, float]:
        """The map point at the centre of a cell."""
        return (
            self.origin_x_m + (col + 0.5) * self.resolution_m,
            self.origin_y_m + (row + 0.5) * self.resolution_m,
        )

    def in_grid(self, row: int, col: int) -> bool:
        """Whether (row, col) lies inside the grid."""
        rows, cols = self.shape
        return 0 <= row < rows and 0 <= col < cols

    def region_at(self, x_m: float, y_m: float) -> Region | None:
        """The region containing a map point, or None."""
        row, col = self.cell_of(x_m, y_m)
        if not self.in_grid(row, col):
            return None
        rid = int(self.region_ids[row, col])
        if rid < 0 or rid >= len(self.regions):
            return None
        return self.regions[rid]

    @property
    def rooms(self) -> tuple[Region, ...]:
        """Regions that are rooms."""
        return tuple(r for r in self.regions if r.kind == "room")

    @property
    def hallways(self) -> tuple[Region, ...]:
        """Regions that are hallways."""
        return tuple(r for r in self.regions if r.kind == "hallway")

    @property
    def unknown_areas(self) -> tuple[Region, ...]:
        """Regions that are neither rooms nor hallways."""
        return tuple(r for r in self.regions if r.kind == "unknown")


@dataclass(frozen=True, slots=True, eq=False)
class SemanticMap:
    """A building: levels, connectors between them, points of interest and the audit list."""

    levels: tuple[LevelMap, ...]
    connectors: tuple[Connector, ...] = ()
    pois: tuple[Poi, ...] = ()
    issues: tuple[MapIssue, ...] = ()
    name: str = ""
    meta: dict[str, object] = field(default_factory=dict)

    def level(self, number: int) -> LevelMap:
        """The level numbered ``number``; KeyError when absent."""
        for lvl in self.levels:
            if lvl.level == number:
                return lvl
        raise KeyError(number)

    @property
    def level_numbers(self) -> tuple[int, ...]:
        """The level numbers, in file order."""
        return tuple(lvl.level for lvl in self.levels)
