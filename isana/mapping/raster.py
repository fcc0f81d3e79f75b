"""Rasterise plan shapes onto the map grid (row 0 = southernmost, as in :mod:`isana.mapping.model`).

Lines are drawn one cell wide and 8-connected, so 4-connected region growing cannot cross
them; the walkable grid then thickens walls so 8-connected paths cannot slip through either.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["GridFrame", "dilate", "draw_polylines", "draw_segments", "fill_polygons"]

_SHIFT = 4  # cv2 sub-pixel bits
_ONE = 1 << _SHIFT


@dataclass(frozen=True, slots=True)
class GridFrame:
    """Where the grid lies: cell (row, col) has its centre at origin + (idx + 0.5) * resolution."""

    origin_x_m: float
    origin_y_m: float
    resolution_m: float
    rows: int
    cols: int

    @classmethod
    def around(
        cls, bounds: tuple[float, float, float, float], resolution_m: float, margin_m: float
    ) -> GridFrame:
        """A frame covering ``bounds`` (min_x, min_y, max_x, max_y) plus a margin, snapped to cells."""
        x0, y0, x1, y1 = bounds
        # shifted half a cell so round drawing coordinates (wall lines) fall on cell centres
        ox = (math.floor((x0 - margin_m) / resolution_m) - 0.5) * resolution_m
        oy = (math.floor((y0 - margin_m) / resolution_m) - 0.5) * resolution_m
        cols = math.ceil((x1 + margin_m - ox) / resolution_m)
        rows = math.ceil((y1 + margin_m - oy) / resolution_m)
        return cls(round(ox, 9), round(oy, 9), resolution_m, max(rows, 1), max(cols, 1))

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols)."""
        return (self.rows, self.cols)

    def empty(self, dtype: type = np.uint8) -> np.ndarray:
        """A zeroed grid."""
        return np.zeros(self.shape, dtype=dtype)

    def to_pixels(self, pts_m: np.ndarray) -> np.ndarray:
        """Map points -> cv2 fixed-point pixel coordinates (x = col, y = row), int32 (N, 1, 2)."""
        px = (pts_m[:, 0] - self.origin_x_m) / self.resolution_m - 0.5
        py = (pts_m[:, 1] - self.origin_y_m) / self.resolution_m - 0.5
        out = np.empty((len(pts_m), 1, 2), dtype=np.int32)
        out[:, 0, 0] = np.clip(np.round(px * _ONE), -(2**28), 2**28)
        out[:, 0, 1] = np.clip(np.round(py * _ONE), -(2**28), 2**28)
        return out

    def cell_of(self, x_m: float, y_m: float) -> tuple[int, int]:
        """(row, col) holding a map point."""
        return (
            math.floor((y_m - self.origin_y_m) / self.resolution_m),
            math.floor((x_m - self.origin_x_m) / self.resolution_m),
        )

    def centre_of(self, row: float, col: float) -> tuple[float, float]:
        """Map point at the centre of a cell."""
        return (
            self.origin_x_m + (col + 0.5) * self.resolution_m,
            self.origin_y_m + (row + 0.5) * self.resolution_m,
        )


def _pixel_lists(frame: GridFrame, arrays: list[np.ndarray]) -> list[np.ndarray]:
    """Convert many point arrays at once (one numpy pass instead of one per shape)."""
    arrays = [np.asarray(a, dtype=np.float64).reshape(-1, 2) for a in arrays if len(a)]
    if not arrays:
        return []
    px = frame.to_pixels(np.concatenate(arrays))
    cuts = np.cumsum([len(a) for a in arrays])[:-1]
    return [p if len(p) > 1 else np.concatenate([p, p]) for p in np.split(px, cuts)]


def draw_polylines(
    img: np.ndarray, frame: GridFrame, polylines: Iterable[tuple[np.ndarray, bool]], value: int = 1
) -> None:
    """Draw (points_m, closed) polylines one cell wide (8-connected) into ``img`` in place."""
    items = [(pts, is_closed) for pts, is_closed in polylines if len(pts)]
    open_ = _pixel_lists(frame, [p for p, c in items if not c])
    closed = _pixel_lists(frame, [p for p, c in items if c])
    if open_:
        cv2.polylines(img, open_, False, value, 1, cv2.LINE_8, _SHIFT)
    if closed:
        cv2.polylines(img, closed, True, value, 1, cv2.LINE_8, _SHIFT)


def draw_segments(
    img: np.ndarray,
    frame: GridFrame,
    segments: Iterable[tuple[tuple[float, float], tuple[float, float]]],
    value: int = 1,
) -> None:
    """Draw straight segments one cell wide into ``img`` in place."""
    draw_polylines(img, frame, ((np.array([a, b], dtype=np.float64), False) for a, b in segments), value)


def fill_polygons(img: np.ndarray, frame: GridFrame, polygons: Iterable[np.ndarray], value: int = 1) -> None:
    """Fill closed polygons (their outline included) into ``img`` in place."""
    pts = _pixel_lists(frame, [p for p in polygons if len(p) >= 3])
    if pts:
        cv2.fillPoly(img, pts, value, cv2.LINE_8, _SHIFT)
        cv2.polylines(img, pts, True, value, 1, cv2.LINE_8, _SHIFT)


def dilate(mask: np.ndarray, cells: int = 1) -> np.ndarray:
    """Grow a bool mask by ``cells`` in every direction (a square structuring element)."""
    if cells <= 0:
        return mask.copy()
    k = np.ones((2 * cells + 1, 2 * cells + 1), np.uint8)
    return cv2.dilate(mask.astype(np.uint8), k).astype(bool)
