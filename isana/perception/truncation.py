"""Which obstacle boxes the edge of the camera's view cuts (issue 19: no phantom motion).

A cabinet, a counter or a table group partly out of view is a box whose footprint ends at the
edge of the image, not at the object's end; as the camera turns, the visible part and with it
the box centre slide along the object although nothing moves. Such boxes are marked
``truncated``, so the tracker keeps them alive without reading motion into them.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from isana.types import Obstacle

__all__ = ["mark_truncated"]


def mark_truncated(obstacles: list[Obstacle], fov_deg: tuple[float, float],
                   border_rays: tuple[np.ndarray, np.ndarray, np.ndarray], *, height_m: float,
                   sector_deg: float, cell_m: float) -> list[Obstacle]:
    """The obstacles, those touching the edge of the view marked ``truncated``.

    ``border_rays``: user-frame (x, y, z) directions of the image border's pixels.

    A box is cut when a corner of its footprint lies within one VFH sector of the left or right
    edge of the view, or its near edge lies where the lowest image row meets the box's top (the
    object may go on below the image). Its centre then moves as the view moves.
    """
    lo, hi = fov_deg
    margin = sector_deg
    rx, ry, rz = border_rays
    down = ry < -1e-6
    # Planar distance per metre of drop along the steepest border rays (the lowest image row).
    run_per_drop = float(np.min(np.hypot(rx[down], rz[down]) / -ry[down])) if down.any() else math.inf
    marked = []
    for o in obstacles:
        xs = (o.x_m - o.width_m / 2, o.x_m + o.width_m / 2)
        zs = (max(o.z_m - o.length_m / 2, 1e-3), o.z_m + o.length_m / 2)
        bearings = [math.degrees(math.atan2(x, z)) for x in xs for z in zs]
        near_m = (height_m - o.top_m) * run_per_drop if o.top_m < height_m else 0.0
        cut = (min(bearings) <= lo + margin or max(bearings) >= hi - margin
               or zs[0] <= near_m + cell_m)
        marked.append(replace(o, truncated=True) if cut else o)
    return marked
