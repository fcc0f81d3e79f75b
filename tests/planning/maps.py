"""Small semantic maps built from numpy arrays for planning and guidance tests."""

from __future__ import annotations

import numpy as np

from isana.mapping.model import Connector, Door, LevelMap, Poi, Region, SemanticMap

RES_M = 0.1


def level_from_blocked(blocked: np.ndarray, level: int = 1, *, doors: np.ndarray | None = None,
                       res_m: float = RES_M, regions: tuple[Region, ...] = (),
                       region_ids: np.ndarray | None = None,
                       door_list: tuple[Door, ...] = ()) -> LevelMap:
    """A LevelMap whose walls are ``blocked`` (row 0 = south), origin (0, 0)."""
    shape = blocked.shape
    return LevelMap(
        level=level,
        resolution_m=res_m,
        origin_x_m=0.0,
        origin_y_m=0.0,
        walls=np.asarray(blocked, dtype=bool),
        furniture=np.zeros(shape, dtype=bool),
        doors_mask=np.zeros(shape, dtype=bool) if doors is None else doors,
        region_ids=np.full(shape, -1, dtype=np.int32) if region_ids is None else region_ids,
        regions=regions,
        doors=door_list,
    )


def two_rooms(door_width_cells: int = 5, level: int = 1) -> LevelMap:
    """A 6 × 4 m box (60 × 40 cells at 10 cm) split by a wall at x = 3 m with one door.

    The door (``door_width_cells`` wide, centred at y = 2 m) is narrower than two safety radii
    when below 6 cells. Left room = region 0 ("room 101"), right = region 1 ("lobby").
    """
    b = np.zeros((40, 60), dtype=bool)
    b[0, :] = b[-1, :] = True
    b[:, 0] = b[:, -1] = True
    b[:, 29:31] = True
    doors = np.zeros_like(b)
    lo = 20 - door_width_cells // 2
    b[lo:lo + door_width_cells, 29:31] = False
    doors[lo:lo + door_width_cells, 29:31] = True
    ids = np.full(b.shape, -1, dtype=np.int32)
    ids[1:-1, 1:29] = 0
    ids[1:-1, 31:-1] = 1
    regions = (
        Region(0, "room", "room 101", 7.8, 1.5, 2.0, (0,), 1.0, 1.0),
        Region(1, "hallway", "lobby", 7.8, 4.5, 2.0, (0,)),
    )
    door = Door(0, 3.0, 2.0, door_width_cells * RES_M, (0, 1))
    return level_from_blocked(b, level, doors=doors, regions=regions, region_ids=ids, door_list=(door,))


def two_floors(stairs: bool = True, elevator: bool = True) -> SemanticMap:
    """Two copies of :func:`two_rooms` (levels 1 and 6) joined by stairs and/or an elevator."""
    conns = []
    if elevator:
        conns.append(Connector("elevator A", "elevator", 5.5, 3.5, (1, 6)))
    if stairs:
        conns.append(Connector("north stairs", "stairs", 4.5, 0.5, (1, 6)))
    return SemanticMap(levels=(two_rooms(level=1), two_rooms(level=6)), connectors=tuple(conns),
                       pois=(Poi("water fountain", 5.0, 1.0, 1),))
