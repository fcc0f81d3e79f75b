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
from dataclasses import dataclass, field

import numpy as np

from isana.errors import MapError
from isana.mapping.classify import Classified, DoorSwing, classify_plan
from isana.mapping.model import Connector, Door, LevelMap, MapIssue, Region, SemanticMap
from isana.mapping.plan import FloorPlan, PlanShape, PlanText
from isana.mapping.raster import GridFrame, dilate, draw_polylines, draw_segments, fill_polygons
from isana.mapping.regions import label_regions

__all__ = [
    "DEFAULT_DOOR_MIN",
    "DEFAULT_RESOLUTION_M",
    "MAX_GRID_CELLS",
    "MIN_UNKNOWN_AREA_M2",
    "build_level",
    "build_semantic_map",
    "grid_frame_for",
]

DEFAULT_RESOLUTION_M = 0.1
DEFAULT_DOOR_MIN = 10
MIN_UNKNOWN_AREA_M2 = 0.5
MAX_GRID_CELLS = 60_000_000
SLIVER_HALF_WIDTH_M = 0.2  # free strips narrower than 2× this (wall interiors) are wall
MARGIN_M = 1.0
LABEL_SNAP_M = 0.6  # a label drawn on a wall line moves to the nearest free cell within this
CONNECTOR_MATCH_M = 1.5
OUTLINE_GAP_M = 2.5  # exterior gaps up to this wide are part of the outline (undrawn windows)
GAP_CLOSE_M = 0.5  # gaps between walls narrower than this are drawing slips, not openings


@dataclass(slots=True)
class _Opening:
    hinge: tuple[float, float]
    tip: tuple[float, float]
    rule: str
    marker: PlanShape | None = None
    has_wall: bool = True

    @property
    def mid(self) -> tuple[float, float]:
        return ((self.hinge[0] + self.tip[0]) / 2, (self.hinge[1] + self.tip[1]) / 2)

    @property
    def width_m(self) -> float:
        return math.hypot(self.tip[0] - self.hinge[0], self.tip[1] - self.hinge[1])


@dataclass(slots=True)
class LevelBuild:
    """A built level plus what the build learnt about it (audit, provenance, connector symbols)."""

    level: LevelMap
    issues: list[MapIssue] = field(default_factory=list)
    source: dict[str, object] = field(default_factory=dict)
    connector_symbols: list[tuple[str, float, float]] = field(default_factory=list)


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
    if not (math.isfinite(resolution_m) and 0.01 <= resolution_m <= 2.0):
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
    classified = [classify_plan(p) for p in plans]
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
        connectors = _join_connector_symbols(builds)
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
    """Build one level's grids, regions and doors from its plan."""
    cls = classified if classified is not None else classify_plan(plan)
    if frame is None:
        frame = grid_frame_for([plan], resolution_m, [cls])
    res = frame.resolution_m
    issues: list[MapIssue] = []
    name = plan.source.rsplit("/", 1)[-1]
    if not cls.walls:
        raise MapError(
            f"{plan.source}: no walls found (layers: {', '.join(plan.layers) or 'none'}); "
            "name the wall layer with --layers wall=NAME"
        )

    # 1. walls, one cell wide (8-connected) ------------------------------------------------
    walls1 = frame.empty()
    draw_polylines(walls1, frame, ((s.points_m, s.closed) for s in cls.walls))
    solid = [s.points_m for s in cls.walls if s.dxftype in ("SOLID", "TRACE", "HATCH") and s.closed]
    if solid:
        fill_polygons(walls1, frame, solid)
    walls1b = walls1.astype(bool)

    # 2. doors: choose each swing's closed-leaf side, close the opening ----------------------
    near_wall = dilate(walls1b, 1)
    openings = []
    for op in _door_openings(cls.doors, near_wall, frame):
        if op.has_wall:
            openings.append(op)
            continue
        issues.append(
            MapIssue(
                "door_without_wall",
                f"a door ({op.rule}, {op.width_m:.2f} m) is not set in any wall; it is left out of the map",
                level,
                round(op.mid[0], 2),
                round(op.mid[1], 2),
            )
        )
    doors1 = frame.empty()
    ext = 1.2 * res
    segs = []
    for op in openings:
        if op.marker is not None:
            fill_polygons(doors1, frame, [op.marker.points_m])
            continue
        hx, hy = op.hinge
        tx, ty = op.tip
        w = op.width_m or 1e-9
        ux, uy = (tx - hx) / w, (ty - hy) / w
        segs.append(((hx - ux * ext, hy - uy * ext), (tx + ux * ext, ty + uy * ext)))
    draw_segments(doors1, frame, segs)
    doors1b = doors1.astype(bool)
    walls1b, gap_issues = _close_gaps(walls1b, doors1b, frame, level)
    issues += gap_issues

    # 3. regions: 4-connected components of what is neither wall nor door ----------------------
    barrier = walls1b | doors1b
    if cls.boundaries:  # area outlines bound regions but do not block walking
        zones1 = frame.empty()
        draw_polylines(zones1, frame, ((s.points_m, s.closed) for s in cls.boundaries))
        barrier = barrier | zones1.astype(bool)
    seal, seal_issues = _seal_outline(barrier, walls1b, frame, level)
    barrier = barrier | seal
    issues += seal_issues
    comps, n = label_regions(~barrier)
    border = np.unique(np.concatenate([comps[0, :], comps[-1, :], comps[:, 0], comps[:, -1]]))
    outside = np.zeros(n, dtype=bool)
    outside[border] = True
    outside[0] = True  # label 0 = barrier cells
    sizes = np.bincount(comps.ravel(), minlength=n)
    import cv2
    from scipy import ndimage

    dist = cv2.distanceTransform((~barrier).astype(np.uint8), cv2.DIST_L2, 3)
    max_half = np.zeros(n)
    if n > 1:
        max_half[1:] = ndimage.maximum(dist, comps, index=np.arange(1, n))
    sliver = (~outside) & (max_half * res < SLIVER_HALF_WIDTH_M)
    sliver[0] = False

    # 4. seeds: labels and doors ---------------------------------------------------------------
    comp_labels: dict[int, list[PlanText]] = {}
    for t in cls.labels:
        cid = _component_at(comps, frame, t.x_m, t.y_m, outside | sliver)
        if cid is None:
            issues.append(
                MapIssue(
                    "label_outside",
                    f"label {t.text!r} lies outside every enclosed region (an open wall nearby, or a note)",
                    level,
                    round(t.x_m, 2),
                    round(t.y_m, 2),
                )
            )
            continue
        comp_labels.setdefault(cid, []).append(t)
    door_comps: list[tuple[int, ...]] = []
    for op in openings:
        door_comps.append(_door_sides(op, comps, frame, outside | sliver))

    # 5. kinds ------------------------------------------------------------------------------
    comp_doors: dict[int, list[int]] = {}
    for di, cs in enumerate(door_comps):
        for c in cs:
            comp_doors.setdefault(c, []).append(di)
    edges = _wall_edges(comps, n)
    cell_area = res * res
    areas = (sizes + 0.5 * edges) * cell_area
    centroids = _centroids(comps, n, frame)

    entries: list[tuple[str, int, str | None, PlanText | None]] = []  # kind, comp, label, label text
    for cid in range(1, n):
        if outside[cid] or sliver[cid]:
            continue
        labels = sorted(comp_labels.get(cid, []), key=lambda t: _dist_to(centroids[cid], t))
        ndoors = len(comp_doors.get(cid, []))
        if ndoors >= door_min:
            entries.append(
                ("hallway", cid, labels[0].text if labels else None, labels[0] if labels else None)
            )
        elif labels:
            entries.append(("room", cid, labels[0].text, labels[0]))
        elif areas[cid] >= MIN_UNKNOWN_AREA_M2:
            entries.append(("unknown", cid, None, None))
        if len(labels) > 1:
            others = ", ".join(repr(t.text) for t in labels[1:])
            issues.append(
                MapIssue(
                    "two_labels",
                    f"region {labels[0].text!r} also holds {others}: "
                    "a wall or door between them may be missing",
                    level,
                    round(centroids[cid][0], 2),
                    round(centroids[cid][1], 2),
                )
            )
    order = {"room": 0, "hallway": 1, "unknown": 2}
    entries.sort(key=lambda e: (order[e[0]], _natural(e[2] or ""), centroids[e[1]][1], centroids[e[1]][0]))
    comp_to_region = np.full(n, -1, dtype=np.int32)
    for rid, (_, cid, _, _) in enumerate(entries):
        comp_to_region[cid] = rid

    doors: list[Door] = []
    for di, op in enumerate(openings):
        rids = tuple(sorted(int(comp_to_region[c]) for c in door_comps[di] if comp_to_region[c] >= 0))
        doors.append(Door(di, round(op.mid[0], 3), round(op.mid[1], 3), round(op.width_m, 3), rids))
    regions: list[Region] = []
    for rid, (kind, cid, label, lt) in enumerate(entries):
        door_ids = tuple(d.door_id for d in doors if rid in d.region_ids)
        regions.append(
            Region(
                region_id=rid,
                kind=kind,  # type: ignore[arg-type]
                label=label,
                area_m2=round(float(areas[cid]), 3),
                centroid_x_m=round(centroids[cid][0], 3),
                centroid_y_m=round(centroids[cid][1], 3),
                door_ids=door_ids,
                label_x_m=None if lt is None else round(lt.x_m, 3),
                label_y_m=None if lt is None else round(lt.y_m, 3),
            )
        )

    # 6. traversable grid: thick walls (≥ 3 cells), door cells walkable, furniture blocked --------
    region_ids = comp_to_region[comps]
    wall_core = walls1b | sliver[comps]
    doors_t = dilate(doors1b, 1)
    walls_t = dilate(wall_core, 1) & ~doors_t
    furn = frame.empty()
    closed_f = [s.points_m for s in cls.furniture if s.closed and len(s.points_m) >= 3]
    open_f = [(s.points_m, False) for s in cls.furniture if not (s.closed and len(s.points_m) >= 3)]
    fill_polygons(furn, frame, closed_f)
    draw_polylines(furn, frame, open_f)
    furniture_t = furn.astype(bool) & ~doors_t & ~walls_t
    region_ids = np.where(walls1b, -1, region_ids).astype(np.int32)

    for arr in (walls_t, furniture_t, doors_t, region_ids):
        arr.setflags(write=False)
    lvl = LevelMap(
        level=level,
        resolution_m=res,
        origin_x_m=frame.origin_x_m,
        origin_y_m=frame.origin_y_m,
        walls=walls_t,
        furniture=furniture_t,
        doors_mask=doors_t,
        region_ids=region_ids,
        regions=tuple(regions),
        doors=tuple(doors),
        name=name,
    )
    for r in regions:
        if r.kind == "room" and not r.door_ids:
            issues.append(
                MapIssue(
                    "room_without_door",
                    f"room {r.label!r} has no door",
                    level,
                    r.centroid_x_m,
                    r.centroid_y_m,
                )
            )
    if not cls.labels:
        issues.append(
            MapIssue(
                "no_labels",
                f"{name}: no room names found ({len(cls.rejected_texts)} texts were notes, areas or "
                "object names); every region is an unknown area or a hallway; "
                "name the label layer with --layers label=NAME",
                level,
            )
        )
    if not openings:
        issues.append(
            MapIssue(
                "no_doors",
                f"{name}: no doors found (no door-sized swing, door block or marker); "
                "regions meet only where walls are open; name the door layer with --layers door=NAME",
                level,
            )
        )
    symbols = _connector_symbols(cls, frame)
    source = {
        "level": level,
        "file": name,
        "sha256": plan.sha256,
        "units": plan.units,
        "metres_per_unit": plan.metres_per_unit,
        "entities": dict(plan.entity_counts),
        "layers": dict(cls.layer_categories),
        "rules": {k: dict(sorted(v.items())) for k, v in sorted(cls.rules.items())},
        "rejected_texts": [{"text": t.text, "why": why} for t, why in cls.rejected_texts[:50]],
    }
    return LevelBuild(lvl, issues, source, symbols)


# ---------------------------------------------------------------------------------------------


def _natural(s: str) -> tuple[object, ...]:
    import re

    return tuple(int(p) if p.isdigit() else p.lower() for p in re.split(r"(\d+)", s))


def _dist_to(c: tuple[float, float], t: PlanText) -> float:
    return math.hypot(c[0] - t.x_m, c[1] - t.y_m)


def _component_at(comps: np.ndarray, frame: GridFrame, x: float, y: float, bad: np.ndarray) -> int | None:
    r, c = frame.cell_of(x, y)
    rows, cols = comps.shape
    reach = max(1, round(LABEL_SNAP_M / frame.resolution_m))
    best: tuple[float, int] | None = None
    r0, r1 = max(r - reach, 0), min(r + reach + 1, rows)
    c0, c1 = max(c - reach, 0), min(c + reach + 1, cols)
    if r0 >= r1 or c0 >= c1:
        return None
    if 0 <= r < rows and 0 <= c < cols:
        cid = int(comps[r, c])
        if cid > 0:
            return None if bad[cid] else cid
    window = comps[r0:r1, c0:c1]
    for rr, cc in zip(*np.nonzero(window > 0), strict=True):
        cid = int(window[rr, cc])
        if bad[cid]:
            continue
        d = (rr + r0 - r) ** 2 + (cc + c0 - c) ** 2
        if best is None or d < best[0]:
            best = (d, cid)
    return None if best is None else best[1]


def _door_sides(op: _Opening, comps: np.ndarray, frame: GridFrame, bad: np.ndarray) -> tuple[int, ...]:
    """Components on either side of a door opening (sampled just off the door line)."""
    res = frame.resolution_m
    rows, cols = comps.shape
    found: dict[int, int] = {}
    if op.marker is not None:
        pts = op.marker.points_m
        cx, cy = pts.mean(axis=0)
        rad = float(np.hypot(pts[:, 0] - cx, pts[:, 1] - cy).max()) + 2 * res
        samples = [
            (cx + rad * math.cos(a), cy + rad * math.sin(a))
            for a in np.linspace(0, 2 * math.pi, 24, endpoint=False)
        ]
    else:
        hx, hy = op.hinge
        tx, ty = op.tip
        w = op.width_m or 1e-9
        nx, ny = -(ty - hy) / w, (tx - hx) / w
        samples = []
        for f in (0.3, 0.5, 0.7):
            px, py = hx + (tx - hx) * f, hy + (ty - hy) * f
            for side in (1, -1):
                for off in (1.6, 2.6):
                    samples.append((px + side * nx * off * res, py + side * ny * off * res))
    for x, y in samples:
        r, c = frame.cell_of(x, y)
        if 0 <= r < rows and 0 <= c < cols:
            cid = int(comps[r, c])
            if cid > 0 and not bad[cid]:
                found[cid] = found.get(cid, 0) + 1
    best = sorted(found.items(), key=lambda kv: -kv[1])[:2]
    return tuple(sorted(cid for cid, _ in best))


def _wall_edges(comps: np.ndarray, n: int) -> np.ndarray:
    """Per component, the number of 4-neighbour edges it shares with barrier cells."""
    edges = np.zeros(n, dtype=np.float64)
    for a, b in ((comps[1:, :], comps[:-1, :]), (comps[:, 1:], comps[:, :-1])):
        m1 = (a > 0) & (b == 0)
        m2 = (b > 0) & (a == 0)
        edges += np.bincount(a[m1], minlength=n)[:n]
        edges += np.bincount(b[m2], minlength=n)[:n]
    return edges


def _centroids(comps: np.ndarray, n: int, frame: GridFrame) -> list[tuple[float, float]]:
    rows, cols = np.indices(comps.shape)
    flat = comps.ravel()
    cnt = np.bincount(flat, minlength=n).astype(np.float64)
    cnt[cnt == 0] = 1
    sr = np.bincount(flat, weights=rows.ravel(), minlength=n) / cnt
    sc = np.bincount(flat, weights=cols.ravel(), minlength=n) / cnt
    return [frame.centre_of(float(sr[i]), float(sc[i])) for i in range(n)]


def _door_openings(swings: list[DoorSwing], near_wall: np.ndarray, frame: GridFrame) -> list[_Opening]:
    """Pick, for each swing, the end point where the closed leaf would lie (in line with the wall)."""
    res = frame.resolution_m
    rows, cols = near_wall.shape

    def wall_at(x: float, y: float) -> bool:
        r, c = frame.cell_of(x, y)
        return 0 <= r < rows and 0 <= c < cols and bool(near_wall[r, c])

    out: list[_Opening] = []
    for sw in swings:
        if sw.marker is not None:
            out.append(
                _Opening((sw.hinge_x_m, sw.hinge_y_m), (sw.hinge_x_m, sw.hinge_y_m), sw.rule, sw.marker)
            )
            continue
        best: tuple[float, tuple[float, float]] | None = None
        for tip in sw.tips_m:
            h = (sw.hinge_x_m, sw.hinge_y_m)
            w = math.hypot(tip[0] - h[0], tip[1] - h[1])
            if w <= 1e-9:
                continue
            ux, uy = (tip[0] - h[0]) / w, (tip[1] - h[1]) / w
            score = 0.0
            for k in (1.0, 2.0, 3.0):  # beyond the tip (the far jamb) and behind the hinge (the wall)
                d = k * res
                score += wall_at(tip[0] + ux * d, tip[1] + uy * d)
                score += wall_at(h[0] - ux * d, h[1] - uy * d)
            inner = sum(wall_at(h[0] + ux * w * f, h[1] + uy * w * f) for f in (0.3, 0.5, 0.7))
            score -= 0.7 * inner
            if best is None or score > best[0]:
                best = (score, tip)
        if best is None:
            continue
        out.append(_Opening((sw.hinge_x_m, sw.hinge_y_m), best[1], sw.rule, None, has_wall=best[0] > 0))
    return _merge_openings(out)


def _merge_openings(ops: list[_Opening]) -> list[_Opening]:
    """Drop duplicate swings drawn twice at the same door and join double doors into one opening."""
    kept: list[_Opening] = []
    for op in ops:
        dup = False
        for i, k in enumerate(kept):
            if op.marker is not None or k.marker is not None:
                if math.dist(op.mid, k.mid) < 0.2:
                    dup = True
                    break
                continue
            if math.dist(op.mid, k.mid) < 0.25 and abs(op.width_m - k.width_m) < 0.25:
                dup = True
                break
            # double door: the two leaves meet tip to tip along one line
            if math.dist(op.tip, k.tip) < 0.15 and _parallel(op, k):
                kept[i] = _Opening(
                    k.hinge, op.hinge, k.rule + " (double door)", None, k.has_wall or op.has_wall
                )
                dup = True
                break
        if not dup:
            kept.append(op)
    return kept


def _parallel(a: _Opening, b: _Opening) -> bool:
    ax, ay = a.tip[0] - a.hinge[0], a.tip[1] - a.hinge[1]
    bx, by = b.tip[0] - b.hinge[0], b.tip[1] - b.hinge[1]
    na, nb = math.hypot(ax, ay), math.hypot(bx, by)
    if na == 0 or nb == 0:
        return False
    return abs(ax * by - ay * bx) / (na * nb) < 0.2 and (ax * bx + ay * by) < 0


def _seal_outline(
    barrier: np.ndarray, walls: np.ndarray, frame: GridFrame, level: int
) -> tuple[np.ndarray, list[MapIssue]]:
    """The building's outline across exterior gaps up to OUTLINE_GAP_M (undrawn windows, open fronts).

    The outside is what stays connected to the grid's border once every gap narrower than
    OUTLINE_GAP_M is closed; the inside cells touching it bound regions (they do not block
    walking), so a room with an open outer wall is still a room. Each stretch of outline that
    no wall supports is reported as ``open_outline``.
    """
    import cv2
    from scipy import ndimage

    g = max(1, round(OUTLINE_GAP_M / 2 / frame.resolution_m))
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * g + 1, 2 * g + 1))
    pad = 2 * g + 2  # free margin so the closing never sees the grid's edge
    padded = np.pad(barrier.astype(np.uint8), pad)
    closed = cv2.morphologyEx(padded, cv2.MORPH_CLOSE, k).astype(bool)
    comps, _ = label_regions(~closed)
    outside = (comps == comps[0, 0])[pad:-pad, pad:-pad]
    seal = ~outside & dilate(outside, 1) & ~barrier
    seal &= ~dilate(walls, 1)  # only where no wall already stands
    if not seal.any():
        return seal, []
    pieces, count = ndimage.label(seal, structure=np.ones((3, 3), dtype=bool))
    issues: list[MapIssue] = []
    for i, sl in enumerate(ndimage.find_objects(pieces), start=1):
        if sl is None:
            continue
        rr, cc = np.nonzero(pieces[sl] == i)
        span = max(rr.max() - rr.min(), cc.max() - cc.min()) * frame.resolution_m
        if span < 0.3:
            continue
        x, y = frame.centre_of(float(rr.mean() + sl[0].start), float(cc.mean() + sl[1].start))
        issues.append(
            MapIssue(
                "open_outline",
                f"the building's outline is open for about {span:.1f} m here (no wall drawn); "
                "regions are closed along it",
                level,
                round(x, 2),
                round(y, 2),
            )
        )
    del count
    return seal, issues[:100]


def _close_gaps(
    walls: np.ndarray, doors: np.ndarray, frame: GridFrame, level: int
) -> tuple[np.ndarray, list[MapIssue]]:
    """Bridge gaps narrower than GAP_CLOSE_M between walls (sloppy CAD), never at a door.

    A morphological closing with a disc of that diameter; each bridge that joins two separate
    wall pieces is reported as an ``open_wall`` issue at its place.
    """
    import cv2
    from scipy import ndimage

    g = max(1, round(GAP_CLOSE_M / 2 / frame.resolution_m))
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * g + 1, 2 * g + 1))
    closed = cv2.morphologyEx(walls.astype(np.uint8), cv2.MORPH_CLOSE, k).astype(bool)
    added = closed & ~walls & ~dilate(doors, g + 1)
    if not added.any():
        return walls, []
    eight = np.ones((3, 3), dtype=bool)
    pieces, _ = ndimage.label(walls, structure=eight)
    blobs, _ = ndimage.label(added, structure=eight)
    issues: list[MapIssue] = []
    for i, sl in enumerate(ndimage.find_objects(blobs), start=1):
        if sl is None:
            continue
        r0, r1 = max(sl[0].start - 1, 0), sl[0].stop + 1
        c0, c1 = max(sl[1].start - 1, 0), sl[1].stop + 1
        blob = blobs[r0:r1, c0:c1] == i
        touching = np.unique(pieces[r0:r1, c0:c1][dilate(blob, 1)])
        if np.count_nonzero(touching) >= 2:
            rr, cc = np.nonzero(blob)
            x, y = frame.centre_of(float(rr.mean() + r0), float(cc.mean() + c0))
            span = max(rr.max() - rr.min(), cc.max() - cc.min()) * frame.resolution_m
            issues.append(
                MapIssue(
                    "open_wall",
                    f"closed a gap of about {max(span, frame.resolution_m):.1f} m between wall ends",
                    level,
                    round(x, 2),
                    round(y, 2),
                )
            )
    return walls | added, issues[:200]


def _connector_symbols(cls: Classified, frame: GridFrame) -> list[tuple[str, float, float]]:
    """Centres of stairs and elevator symbol clusters (shapes within 0.5 m of each other)."""
    import cv2

    out: list[tuple[str, float, float]] = []
    for kind, shapes in (("stairs", cls.stairs), ("elevator", cls.elevators)):
        if not shapes:
            continue
        img = frame.empty()
        draw_polylines(img, frame, ((s.points_m, s.closed) for s in shapes))
        grown = dilate(img.astype(bool), max(1, round(0.5 / frame.resolution_m)))
        n, lab, _, _ = cv2.connectedComponentsWithStats(grown.astype(np.uint8), connectivity=8)
        for i in range(1, n):
            m = (lab == i) & img.astype(bool)
            rr, cc = np.nonzero(m)
            if len(rr) == 0:
                continue
            r = (rr.min() + rr.max()) / 2
            c = (cc.min() + cc.max()) / 2
            x, y = frame.centre_of(r, c)
            out.append((kind, round(x, 3), round(y, 3)))
    return out


def _join_connector_symbols(builds: list[LevelBuild]) -> list[Connector]:
    """Connectors from symbols drawn at the same place (within 1.5 m) on two or more levels."""
    groups: list[tuple[str, list[tuple[int, float, float]]]] = []
    for b in builds:
        for kind, x, y in b.connector_symbols:
            for gk, members in groups:
                if (
                    gk == kind
                    and all(m[0] != b.level.level for m in members)
                    and any(math.hypot(x - m[1], y - m[2]) <= CONNECTOR_MATCH_M for m in members)
                ):
                    members.append((b.level.level, x, y))
                    break
            else:
                groups.append((kind, [(b.level.level, x, y)]))
    out: list[Connector] = []
    counts: dict[str, int] = {}
    joined = [(k, m) for k, m in groups if len(m) > 1]
    totals = {k: sum(1 for kk, _ in joined if kk == k) for k, _ in joined}
    for kind, members in joined:
        counts[kind] = counts.get(kind, 0) + 1
        base = "Elevator" if kind == "elevator" else "Stairs"
        name = base if totals[kind] == 1 else f"{base} {counts[kind]}"
        x = round(sum(m[1] for m in members) / len(members), 3)
        y = round(sum(m[2] for m in members) / len(members), 3)
        out.append(Connector(name, kind, x, y, tuple(sorted(m[0] for m in members))))  # type: ignore[arg-type]
    return out
