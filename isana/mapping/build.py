"""Build a semantic map from classified floor plans (pure: plans in, SemanticMap out).

Per level: rasterise walls one cell wide, close each door opening with a line of door cells,
grow regions over the free cells (see :mod:`isana.mapping.regions`), then name them: a region
holding a label is a room, one with at least ``door_min`` doors a hallway (its label becomes its
name), any other enclosed region of 0.5 m² or more an unknown area. Furniture, door swings and
connector symbols never bound a region; furniture blocks walking in the traversable grid.
Areas count the floor up to the wall's centre line of the one-cell raster (half a cell is
added back on every edge a region shares with a wall), furniture included.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from isana.errors import MapError
from isana.mapping.align_floors import align_floors, move_plan
from isana.mapping.classify import Classified, classify_plan
from isana.mapping.connectors import join_connector_symbols
from isana.mapping.level import MIN_UNKNOWN_AREA_M2, LevelBuild, build_level_grids
from isana.mapping.model import MAX_GRID_CELLS, RESOLUTION_RANGE_M, Connector, MapIssue, SemanticMap
from isana.mapping.plan import FloorPlan, PlanShape
from isana.mapping.raster import GridFrame

__all__ = [
    "DEFAULT_DOOR_MIN",
    "DEFAULT_RESOLUTION_M",
    "LevelBuild",
    "MAX_GRID_CELLS",
    "MIN_UNKNOWN_AREA_M2",
    "build_level",
    "build_semantic_map",
    "grid_frame_for",
]

DEFAULT_RESOLUTION_M = 0.1
DEFAULT_DOOR_MIN = 10
MARGIN_M = 1.0


def grid_frame_for(
    plans: Sequence[FloorPlan],
    resolution_m: float,
    classified: Sequence[Classified] | None = None,
    issues: list[MapIssue] | None = None,
) -> GridFrame:
    """One grid frame covering every plan's walls, doors and furniture (shared by all levels).

    When stray geometry far from the rest (a title block, a point at 10⁹) would make the grid
    too large, the frame covers the bulk of the drawing instead (the 5–95 % range of shape
    centres, widened by half its size and 5 m), and an ``outlying_geometry`` issue says so.
    """
    lo_list: list[np.ndarray] = []
    hi_list: list[np.ndarray] = []
    for i, plan in enumerate(plans):
        shapes: list[PlanShape]
        if classified is not None:
            c = classified[i]
            shapes = c.walls + c.door_symbols + c.furniture + c.stairs + c.elevators
        else:
            shapes = list(plan.shapes)
        for s in shapes:
            if len(s.points_m) and np.isfinite(s.points_m).all():
                lo_list.append(s.points_m.min(axis=0))
                hi_list.append(s.points_m.max(axis=0))
    if not lo_list:
        raise MapError(f"{plans[0].source}: no walls found; nothing to build a map from")
    lo = np.array(lo_list)
    hi = np.array(hi_list)
    bounds = (float(lo[:, 0].min()), float(lo[:, 1].min()), float(hi[:, 0].max()), float(hi[:, 1].max()))
    frame = GridFrame.around(bounds, resolution_m, MARGIN_M)
    if frame.rows * frame.cols > MAX_GRID_CELLS and len(lo) >= 20:
        centres = (lo + hi) / 2
        q0 = np.percentile(centres, 5, axis=0)
        q1 = np.percentile(centres, 95, axis=0)
        pad = 0.5 * (q1 - q0) + 5.0  # the building spans about q0..q1; keep what lies near it
        inner = (float(q0[0] - pad[0]), float(q0[1] - pad[1]), float(q1[0] + pad[0]), float(q1[1] + pad[1]))
        trimmed = GridFrame.around(inner, resolution_m, 0.0)
        if trimmed.rows * trimmed.cols <= MAX_GRID_CELLS:
            outside = int(
                np.count_nonzero(
                    (hi[:, 0] < inner[0])
                    | (lo[:, 0] > inner[2])
                    | (hi[:, 1] < inner[1])
                    | (lo[:, 1] > inner[3])
                )
            )
            if issues is not None:
                issues.append(
                    MapIssue(
                        "outlying_geometry",
                        f"{outside} shapes lie far from the rest of the drawing "
                        f"(bounds {bounds[0]:.0f}..{bounds[2]:.0f} × {bounds[1]:.0f}..{bounds[3]:.0f} m); "
                        "the map covers the bulk of the plan",
                    )
                )
            return trimmed
    if frame.rows * frame.cols > MAX_GRID_CELLS:
        w = frame.cols * resolution_m
        h = frame.rows * resolution_m
        raise MapError(
            f"{plans[0].source}: the drawing spans {w:.0f} m × {h:.0f} m, too large for a "
            f"{resolution_m} m grid; check --units, or pass a coarser --resolution-m"
        )
    return frame


def build_semantic_map(
    plans: Sequence[FloorPlan],
    levels: Sequence[int] | None = None,
    *,
    resolution_m: float = DEFAULT_RESOLUTION_M,
    door_min: int = DEFAULT_DOOR_MIN,
    name: str = "",
    auto_connect: bool = True,
) -> SemanticMap:
    """Build one SemanticMap from one plan per level (levels default to 1, 2, ...).

    With several levels, stairs and elevator symbols drawn at the same place on two or more
    floors become connectors joining those levels (``auto_connect``).

    Raises:
        MapError: no plans, mismatched ``levels``, a bad resolution, or a plan without walls.
    """
    if not plans:
        raise MapError("no floor plans given; pass at least one DXF file")
    if not (math.isfinite(resolution_m) and RESOLUTION_RANGE_M[0] <= resolution_m <= RESOLUTION_RANGE_M[1]):
        raise MapError(f"--resolution-m {resolution_m}: expected a cell size between 0.01 and 2 metres")
    if door_min < 1:
        raise MapError(f"--door-min {door_min}: expected a whole number of at least 1")
    level_numbers = list(levels) if levels is not None else list(range(1, len(plans) + 1))
    if len(level_numbers) != len(plans):
        raise MapError(
            f"--levels gives {len(level_numbers)} level numbers for {len(plans)} plans; give one per DXF file"
        )
    if len(set(level_numbers)) != len(level_numbers):
        raise MapError(f"--levels {','.join(map(str, level_numbers))}: level numbers must differ")
    plans = list(plans)
    classified = [classify_plan(p) for p in plans]
    alignments = align_floors(plans, classified) if len(plans) > 1 else []
    for i, al in enumerate(alignments):
        if al.moves:
            plans[i] = move_plan(plans[i], al)
            classified[i] = classify_plan(plans[i])
    frame_issues: list[MapIssue] = []
    frame = grid_frame_for(plans, resolution_m, classified, frame_issues)
    builds = [
        build_level(p, lvl, frame, door_min=door_min, classified=c)
        for p, lvl, c in zip(plans, level_numbers, classified, strict=True)
    ]
    issues: list[MapIssue] = list(frame_issues)
    for p, lvl in zip(plans, level_numbers, strict=True):
        issues += [
            MapIssue(i.code, i.message, lvl if i.level is None else i.level, i.x_m, i.y_m) for i in p.issues
        ]
    for b in builds:
        issues += b.issues
    connectors: list[Connector] = []
    if auto_connect and len(builds) > 1:
        connectors = join_connector_symbols([(b.level.level, b.connector_symbols) for b in builds])
    for b, al in zip(builds, alignments, strict=False):
        b.source.update(al.source_fields())
    meta: dict[str, object] = {
        "build": {"resolution_m": resolution_m, "door_min": door_min},
        "sources": [b.source for b in builds],
    }
    if any(b.connector_symbols for b in builds):
        meta["connector_symbols"] = [
            {"level": b.level.level, "kind": k, "x_m": round(x, 3), "y_m": round(y, 3)}
            for b in builds
            for k, x, y in b.connector_symbols
        ]
    return SemanticMap(
        levels=tuple(b.level for b in builds),
        connectors=tuple(connectors),
        issues=tuple(_fill_levels(issues, builds)),
        name=name,
        meta=meta,
    )


def _fill_levels(issues: list[MapIssue], builds: list[LevelBuild]) -> list[MapIssue]:
    if len(builds) != 1:
        return issues
    lvl = builds[0].level.level
    return [i if i.level is not None else MapIssue(i.code, i.message, lvl, i.x_m, i.y_m) for i in issues]


def build_level(
    plan: FloorPlan,
    level: int,
    frame: GridFrame | None = None,
    *,
    door_min: int = DEFAULT_DOOR_MIN,
    resolution_m: float = DEFAULT_RESOLUTION_M,
    classified: Classified | None = None,
) -> LevelBuild:
    """Build one level's grids, regions and doors from its plan.

    Raises:
        MapError: the plan has no walls.
    """
    cls = classified if classified is not None else classify_plan(plan)
    if frame is None:
        frame = grid_frame_for([plan], resolution_m, [cls])
    if not cls.walls:
        raise MapError(
            f"{plan.source}: no walls found (layers: {', '.join(plan.layers) or 'none'}); "
            "name the wall layer with --layers wall=NAME"
        )
    return build_level_grids(plan, cls, level, frame, door_min)
