"""Build one level of a semantic map from its classified plan (pure: grids in, LevelMap out).

Stages: walls one cell wide, door openings closed through the wall's thickness, regions as the
4-connected free components, labels and doors seeded into them, kinds decided (room, hallway,
unknown area), then the traversable grid (thick walls, walkable doors, blocked furniture).
Areas count the floor up to the wall's centre line of the one-cell raster (half a cell is
added back on every edge a region shares with a wall), furniture included.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from isana.mapping.classify import Classified
from isana.mapping.connectors import connector_symbols
from isana.mapping.model import Door, LevelMap, MapIssue, Region
from isana.mapping.openings import Opening, door_openings, door_sides, draw_door_cells, measure_pockets
from isana.mapping.outline import bridge_wall_ends, close_gaps, seal_outline
from isana.mapping.plan import FloorPlan, PlanShape, PlanText
from isana.mapping.raster import GridFrame, dilate, draw_polylines, fill_polygons
from isana.mapping.regions import label_regions
from isana.mapping.seeding import seed_labels
from isana.mapping.split import cut_bays, split_shared_regions
from isana.mapping.wall_shapes import GAP_RULE

__all__ = ["LevelBuild", "MIN_UNKNOWN_AREA_M2", "SLIVER_HALF_WIDTH_M", "build_level_grids"]

MIN_UNKNOWN_AREA_M2 = 0.5
SLIVER_HALF_WIDTH_M = 0.2  # free strips narrower than 2× this (wall interiors) are wall
PASSAGE_DOORS = 2  # a region with this many doors is passed through (a corridor): a bay's label names the bay
_SPLIT_HOW = {
    "narrowing": "across the {cut:.1f} m passage between them, where the space narrows",
    "mouth": "along the {cut:.1f} m opening between the ends of two walls (a bay's, stall's or hall's mouth)",
    "bay": "as the bay it names (a stall, a niche), along the {cut:.1f} m opening between two wall ends",
    "nearest": "half-way between the labels by walking distance (a {cut:.1f} m line; nothing drawn marks it)",
}


@dataclass(slots=True)
class LevelBuild:
    """A built level plus what the build learnt about it (audit, provenance, connector symbols)."""

    level: LevelMap
    issues: list[MapIssue] = field(default_factory=list)
    source: dict[str, object] = field(default_factory=dict)
    connector_symbols: list[tuple[str, float, float]] = field(default_factory=list)


@dataclass(slots=True)
class _Components:
    """Free-space components of a level's barrier grid and what is known about each."""

    comps: np.ndarray
    n: int
    outside: np.ndarray  # bool per component: touches the grid's border (or is the barrier)
    sliver: np.ndarray  # bool per component: too thin to be floor (a wall's interior)
    areas: np.ndarray
    centroids: list[tuple[float, float]]

    @property
    def bad(self) -> np.ndarray:
        return self.outside | self.sliver


@dataclass(slots=True)
class _Entry:
    kind: str
    comp: int
    label: PlanText | None


def build_level_grids(
    plan: FloorPlan, cls: Classified, level: int, frame: GridFrame, door_min: int
) -> LevelBuild:
    """Build one level's grids, regions and doors from its classified plan."""
    issues: list[MapIssue] = []
    name = plan.source.rsplit("/", 1)[-1]
    walls_drawn = _wall_grid(cls, frame)
    openings = _openings(cls, walls_drawn, frame, level, issues)
    grown = _grow(cls, walls_drawn, openings, frame, level, door_min)
    kept = [op for op, cs in zip(openings, grown[4], strict=True) if len(cs) == 2 or GAP_RULE not in op.rule]
    if len(kept) < len(openings):  # doorway gaps onto the outside or into a wall: windows, niches
        openings = kept
        grown = _grow(cls, walls_drawn, openings, frame, level, door_min)
    walls1b, doors1b, comp, comp_labels, door_comps, grow_issues = grown
    issues += grow_issues
    entries = _kinds(comp, comp_labels, door_comps, door_min, level, issues)
    comp_to_region = np.full(comp.n, -1, dtype=np.int32)
    for rid, e in enumerate(entries):
        comp_to_region[e.comp] = rid
    doors = [
        Door(
            di,
            round(op.mid[0], 3),
            round(op.mid[1], 3),
            round(op.width_m, 3),
            tuple(sorted(int(comp_to_region[c]) for c in door_comps[di] if comp_to_region[c] >= 0)),
        )
        for di, op in enumerate(openings)
    ]
    regions = _regions(entries, comp, doors)
    walls_t, furniture_t, doors_t = _traversable(cls, comp, walls1b, doors1b, frame)
    region_ids = np.where(walls1b, -1, comp_to_region[comp.comps]).astype(np.int32)
    for arr in (walls_t, furniture_t, doors_t, region_ids):
        arr.setflags(write=False)
    lvl = LevelMap(
        level=level,
        resolution_m=frame.resolution_m,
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
    issues += _audit(regions, cls, openings, name, level)
    return LevelBuild(lvl, issues, _source(plan, cls, level, name), connector_symbols(cls, frame))


def _grow(  # noqa: PLR0917 - one stage's inputs
    cls: Classified,
    walls_drawn: np.ndarray,
    openings: list[Opening],
    frame: GridFrame,
    level: int,
    door_min: int,
) -> tuple[
    np.ndarray, np.ndarray, _Components, dict[int, list[PlanText]], list[tuple[int, ...]], list[MapIssue]
]:
    """Door cells, closed wall slips, regions, their labels (split where two places share one)
    and each door's sides."""
    issues: list[MapIssue] = []
    doors1 = frame.empty()
    draw_door_cells(doors1, frame, openings)
    doors1b = doors1.astype(bool)
    walls1b, gap_issues = close_gaps(walls_drawn, doors1b, frame, level)
    walls1b, end_issues = bridge_wall_ends(walls1b, doors1b, frame, level, cls.walls)
    issues += gap_issues + end_issues
    comp = _components(cls, walls1b, doors1b, frame, level, issues)
    comp_labels = seed_labels(cls.labels, comp.comps, comp.bad, frame, level, issues, walls_drawn)
    comp = _split(comp, comp_labels, frame, level, issues, (cls.walls, None))
    door_comps = [door_sides(op, comp.comps, frame, comp.bad) for op in openings]
    counts = np.bincount([c for cs in door_comps for c in cs], minlength=comp.n)
    halls = {int(c) for c in np.flatnonzero(counts >= min(PASSAGE_DOORS, door_min))}
    n_before = comp.n
    comp = _split(comp, comp_labels, frame, level, issues, (cls.walls, halls))
    if comp.n != n_before:
        door_comps = [door_sides(op, comp.comps, frame, comp.bad) for op in openings]
    return walls1b, doors1b, comp, comp_labels, door_comps, issues


def _wall_grid(cls: Classified, frame: GridFrame) -> np.ndarray:
    """Walls one cell wide (8-connected); solid fills (SOLID, TRACE, HATCH) filled."""
    walls1 = frame.empty()
    draw_polylines(walls1, frame, ((s.points_m, s.closed) for s in cls.walls))
    solid = [s.points_m for s in cls.walls if s.dxftype in ("SOLID", "TRACE", "HATCH") and s.closed]
    if solid:
        fill_polygons(walls1, frame, solid)
    return walls1.astype(bool)


def _openings(
    cls: Classified, walls1b: np.ndarray, frame: GridFrame, level: int, issues: list[MapIssue]
) -> list[Opening]:
    """Each swing's closed-leaf side and pocket; swings in no wall are reported and left out."""
    near_wall = dilate(walls1b, 1)
    openings = []
    for op in door_openings(cls.doors, near_wall, frame):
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
    return measure_pockets(openings, walls1b, frame)


def _components(  # noqa: PLR0917 - one stage's inputs
    cls: Classified,
    walls1b: np.ndarray,
    doors1b: np.ndarray,
    frame: GridFrame,
    level: int,
    issues: list[MapIssue],
) -> _Components:
    """4-connected components of what is neither wall, door, area outline nor sealed outline."""
    import cv2
    from scipy import ndimage

    barrier = walls1b | doors1b
    if cls.boundaries:  # area outlines bound regions but do not block walking
        zones1 = frame.empty()
        draw_polylines(zones1, frame, ((s.points_m, s.closed) for s in cls.boundaries))
        barrier = barrier | zones1.astype(bool)
    seal, seal_issues = seal_outline(barrier, walls1b, frame, level)
    barrier = barrier | seal
    issues += seal_issues
    comps, n = label_regions(~barrier)
    border = np.unique(np.concatenate([comps[0, :], comps[-1, :], comps[:, 0], comps[:, -1]]))
    outside = np.zeros(n, dtype=bool)
    outside[border] = True
    outside[0] = True  # label 0 = barrier cells
    dist = cv2.distanceTransform((~barrier).astype(np.uint8), cv2.DIST_L2, 3)
    max_half = np.zeros(n)
    if n > 1:
        max_half[1:] = ndimage.maximum(dist, comps, index=np.arange(1, n))
    sliver = (~outside) & (max_half * frame.resolution_m < SLIVER_HALF_WIDTH_M)
    sliver[0] = False
    sizes = np.bincount(comps.ravel(), minlength=n)
    areas = (sizes + 0.5 * _wall_edges(comps, n)) * frame.resolution_m**2
    return _Components(comps, n, outside, sliver, areas, _centroids(comps, n, frame))


def _split(  # noqa: PLR0917 - one stage's inputs
    comp: _Components,
    comp_labels: dict[int, list[PlanText]],
    frame: GridFrame,
    level: int,
    issues: list[MapIssue],
    walls_halls: tuple[list[PlanShape], set[int] | None],
) -> _Components:
    """Regions holding labels of two places are cut at the narrowest passage between them."""
    walls, halls = walls_halls
    if halls is None:  # regions holding two places
        n, splits = split_shared_regions(comp.comps, comp.n, comp_labels, frame, comp.bad, walls)
    else:  # corridors named by a bay's label
        good = {c for c in halls if not comp.bad[c]}
        n, splits = cut_bays(comp.comps, comp.n, comp_labels, frame, good, walls)
    if not splits:
        return comp
    for sp in splits:
        how = _SPLIT_HOW[sp.how].format(cut=sp.cut_m)
        names = ", ".join(map(repr, sp.labels_a))
        what = (
            f"{names} lay in a corridor (no wall or door is drawn around it); it is cut off {how}"
            if sp.how == "bay"
            else f"{names} and {', '.join(map(repr, sp.labels_b))} shared one region (no wall or door "
            f"is drawn between them); it is split {how}"
        )
        issues.append(
            MapIssue(
                "split_region",
                f"{what}; check the cut",
                level,
                round(sp.x_m, 2),
                round(sp.y_m, 2),
            )
        )
    more = n - comp.n
    sizes = np.bincount(comp.comps.ravel(), minlength=n)
    return _Components(
        comp.comps,
        n,
        np.concatenate([comp.outside, np.zeros(more, dtype=bool)]),
        np.concatenate([comp.sliver, np.zeros(more, dtype=bool)]),
        (sizes + 0.5 * _wall_edges(comp.comps, n)) * frame.resolution_m**2,
        _centroids(comp.comps, n, frame),
    )


def _kinds(  # noqa: PLR0917 - one stage's inputs
    comp: _Components,
    comp_labels: dict[int, list[PlanText]],
    door_comps: list[tuple[int, ...]],
    door_min: int,
    level: int,
    issues: list[MapIssue],
) -> list[_Entry]:
    """Room, hallway or unknown area per component, sorted rooms first by natural label order."""
    comp_doors: dict[int, int] = {}
    for cs in door_comps:
        for c in cs:
            comp_doors[c] = comp_doors.get(c, 0) + 1
    entries: list[_Entry] = []
    for cid in range(1, comp.n):
        if comp.bad[cid]:
            continue
        centre = comp.centroids[cid]
        labels = sorted(
            comp_labels.get(cid, []), key=lambda t: math.hypot(centre[0] - t.x_m, centre[1] - t.y_m)
        )
        if comp_doors.get(cid, 0) >= door_min:
            entries.append(_Entry("hallway", cid, labels[0] if labels else None))
        elif labels:
            entries.append(_Entry("room", cid, labels[0]))
        elif comp.areas[cid] >= MIN_UNKNOWN_AREA_M2:
            entries.append(_Entry("unknown", cid, None))
        if len(labels) > 1:
            others = ", ".join(repr(t.text) for t in labels[1:])
            issues.append(
                MapIssue(
                    "two_labels",
                    f"region {labels[0].text!r} also holds {others}: "
                    "a wall or door between them may be missing",
                    level,
                    round(centre[0], 2),
                    round(centre[1], 2),
                )
            )
    issues += _shared_labels(entries, comp, level)
    order = {"room": 0, "hallway": 1, "unknown": 2}
    entries.sort(
        key=lambda e: (
            order[e.kind],
            _natural(e.label.text if e.label else ""),
            comp.centroids[e.comp][1],
            comp.centroids[e.comp][0],
        )
    )
    return entries


def _shared_labels(entries: list[_Entry], comp: _Components, level: int) -> list[MapIssue]:
    """One issue per label text that names two or more regions (a route to it would be ambiguous)."""
    by_text: dict[str, list[_Entry]] = {}
    for e in entries:
        if e.label is not None:
            by_text.setdefault(" ".join(e.label.text.lower().split()), []).append(e)
    out = []
    for group in by_text.values():
        if len(group) < 2:
            continue
        where = "; ".join(
            f"({comp.centroids[e.comp][0]:.1f}, {comp.centroids[e.comp][1]:.1f})" for e in group[:6]
        )
        first = group[0]
        out.append(
            MapIssue(
                "shared_label",
                f"label {first.label.text!r} names {len(group)} regions, at {where}; "  # type: ignore[union-attr]
                "add a number to tell them apart",
                level,
                round(comp.centroids[first.comp][0], 2),
                round(comp.centroids[first.comp][1], 2),
            )
        )
    return out


def _regions(entries: list[_Entry], comp: _Components, doors: list[Door]) -> list[Region]:
    out = []
    for rid, e in enumerate(entries):
        lt = e.label
        out.append(
            Region(
                region_id=rid,
                kind=e.kind,  # type: ignore[arg-type]
                label=None if lt is None else lt.text,
                area_m2=round(float(comp.areas[e.comp]), 3),
                centroid_x_m=round(comp.centroids[e.comp][0], 3),
                centroid_y_m=round(comp.centroids[e.comp][1], 3),
                door_ids=tuple(d.door_id for d in doors if rid in d.region_ids),
                label_x_m=None if lt is None else round(lt.x_m, 3),
                label_y_m=None if lt is None else round(lt.y_m, 3),
            )
        )
    return out


def _traversable(
    cls: Classified, comp: _Components, walls1b: np.ndarray, doors1b: np.ndarray, frame: GridFrame
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Thick walls (≥ 3 cells), walkable door cells, blocked furniture."""
    wall_core = walls1b | comp.sliver[comp.comps]
    doors_t = dilate(doors1b, 1)
    walls_t = dilate(wall_core, 1) & ~doors_t
    furn = frame.empty()
    closed_f = [s.points_m for s in cls.furniture if s.closed and len(s.points_m) >= 3]
    open_f = [(s.points_m, False) for s in cls.furniture if not (s.closed and len(s.points_m) >= 3)]
    fill_polygons(furn, frame, closed_f)
    draw_polylines(furn, frame, open_f)
    return walls_t, furn.astype(bool) & ~doors_t & ~walls_t, doors_t


def _audit(
    regions: list[Region], cls: Classified, openings: list[Opening], name: str, level: int
) -> list[MapIssue]:
    """Rooms without doors, a plan without labels or without doors."""
    issues = [
        MapIssue("room_without_door", f"room {r.label!r} has no door", level, r.centroid_x_m, r.centroid_y_m)
        for r in regions
        if r.kind == "room" and not r.door_ids
    ]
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
    return issues


def _source(plan: FloorPlan, cls: Classified, level: int, name: str) -> dict[str, object]:
    return {
        "level": level,
        "file": name,
        "sha256": plan.sha256,
        "units": plan.units,
        "metres_per_unit": plan.metres_per_unit,
        "unit_reason": plan.unit_reason,
        "entities": dict(plan.entity_counts),
        "layers": dict(cls.layer_categories),
        "rules": {k: dict(sorted(v.items())) for k, v in sorted(cls.rules.items())},
        "rejected_texts": [{"text": t.text, "why": why} for t, why in cls.rejected_texts[:50]],
    }


def _natural(s: str) -> tuple[object, ...]:
    return tuple(int(p) if p.isdigit() else p.lower() for p in re.split(r"(\d+)", s))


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
