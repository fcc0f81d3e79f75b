"""A small level built from numpy arrays: a hallway with rooms 101, 102 and the Lobby north of it.

Resolution 0.1 m, x 0–20 m, y 0–10 m. The hallway is y < 2; a wall at y 2.0–2.2 has three door
openings (x 2.0–3.0 into room 101, 7.0–8.0 into room 102, 14.5–15.5 into the Lobby); walls at
x 5.0–5.2 and 10.0–10.2 separate the rooms.
"""

from __future__ import annotations

import numpy as np

from isana.mapping.model import Connector, Door, LevelMap, Poi, Region, SemanticMap

RES = 0.1


def build_demo_level(level: int = 1) -> LevelMap:
    rows, cols = 100, 200
    walls = np.zeros((rows, cols), dtype=bool)
    doors_mask = np.zeros((rows, cols), dtype=bool)
    ids = np.full((rows, cols), -1, dtype=np.int32)
    ids[0:20, :] = 0
    ids[22:, 0:50] = 1
    ids[22:, 52:100] = 2
    ids[22:, 102:] = 3
    walls[20:22, :] = True
    walls[22:, 50:52] = True
    walls[22:, 100:102] = True
    door_cols = [(20, 30), (70, 80), (145, 155)]
    doors = []
    for i, (c0, c1) in enumerate(door_cols):
        walls[20:22, c0:c1] = False
        doors_mask[20:22, c0:c1] = True
        doors.append(Door(i, (c0 + c1) / 2 * RES, 2.1, (c1 - c0) * RES, (0, i + 1)))
    regions = (
        Region(0, "hallway", None, 40.0, 10.0, 1.0, door_ids=(0, 1, 2)),
        Region(1, "room", "101", 39.0, 2.5, 6.1, door_ids=(0,), label_x_m=2.5, label_y_m=6.0),
        Region(2, "room", "102", 37.4, 7.6, 6.1, door_ids=(1,), label_x_m=7.5, label_y_m=6.0),
        Region(3, "room", "Lobby", 76.0, 15.1, 6.1, door_ids=(2,), label_x_m=15.0, label_y_m=6.0),
    )
    return LevelMap(level, RES, 0.0, 0.0, walls, np.zeros_like(walls), doors_mask, ids, regions,
                    tuple(doors), name=f"level {level}")


def build_demo_map() -> SemanticMap:
    return SemanticMap(
        levels=(build_demo_level(1), build_demo_level(2)),
        connectors=(Connector("elevator", "elevator", 0.5, 1.0, (1, 2)),),
        pois=(Poi("water fountain", 18.0, 1.0, 1),),
        name="test building",
    )
