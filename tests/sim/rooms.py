"""Small level maps for simulator tests, built in code."""

from __future__ import annotations

import numpy as np

from isana.mapping.model import LevelMap, SemanticMap


def box_room(
    width_m: float = 10.0,
    depth_m: float = 6.0,
    res: float = 0.1,
    *,
    level: int = 0,
    furniture: tuple[tuple[float, float, float, float], ...] = (),
    inner_walls: tuple[tuple[float, float, float, float], ...] = (),
) -> LevelMap:
    """A walled rectangle [0, width] × [0, depth]; furniture and inner walls as (x0, y0, x1, y1) boxes."""
    cols, rows = round(width_m / res), round(depth_m / res)
    walls = np.zeros((rows, cols), dtype=bool)
    walls[0, :] = walls[-1, :] = True
    walls[:, 0] = walls[:, -1] = True
    furn = np.zeros_like(walls)
    for x0, y0, x1, y1 in inner_walls:
        walls[round(y0 / res) : round(y1 / res), round(x0 / res) : round(x1 / res)] = True
    for x0, y0, x1, y1 in furniture:
        furn[round(y0 / res) : round(y1 / res), round(x0 / res) : round(x1 / res)] = True
    return LevelMap(
        level,
        res,
        0.0,
        0.0,
        walls,
        furn,
        np.zeros_like(walls),
        np.full((rows, cols), -1, np.int32),
        name=f"room {level}",
    )


def one_level_map(level_map: LevelMap | None = None) -> SemanticMap:
    """A building of one level."""
    return SemanticMap((level_map or box_room(),), name="test building")
