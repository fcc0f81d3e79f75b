"""Split a region that holds the labels of two places across the narrowest passage between them.

Real plans often draw no wall, door or partition between two named places (a kitchen niche off
a corridor, toilet stalls whose fronts are open, a lobby running into a room). The walls alone
then give one region with two labels, and a route to either name would end in the other. When
the labels lie apart and the space narrows between them, the region is cut there:

* each label climbs the clearance (the distance to the nearest wall) to the middle of its place;
* from those two peaks the region is flooded downhill in clearance (a marker watershed), so the
  two floods meet at the narrowest saddle between the places (a doorway, a niche's mouth);
* the cut is taken only when it is a *narrowing*: both peaks are at least NARROWING times as
  clear of walls as the saddle, the cut is at most SPLIT_MAX_CUT_M long (a double door; a
  wider passage belongs to one open space) and both parts are at least MIN_PART_M2;
* labels closer than MIN_LABEL_GAP_M (a number above a name) name one place and never split it.

With no narrowing, the region is cut along the mouth between the free ends of walls (a stall's
open front, a hall's opening onto a corridor, :mod:`isana.mapping.mouths`), and failing that it
is shared out among its places by walking distance from their labels. Each cut is reported as
``split_region`` with how it was made; ``two_labels`` remains for regions too large to search.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from isana.mapping.mouths import mouth_cut, nearest_label_parts
from isana.mapping.plan import PlanShape, PlanText
from isana.mapping.raster import GridFrame
from isana.mapping.wall_shapes import wall_segment_ends

__all__ = [
    "BAY_SHARE",
    "MIN_LABEL_GAP_M",
    "MIN_PART_M2",
    "NARROWING",
    "SPLIT_MAX_CUT_M",
    "Split",
    "split_shared_regions",
]

SPLIT_MAX_CUT_M = 1.8  # at most a double door: a wider passage is part of one open space
NARROWING = 1.25  # the middle of each place must be this much clearer of walls than the cut
MIN_PART_M2 = 1.0  # each part at least a toilet stall
MIN_LABEL_GAP_M = 1.0  # labels closer than this name one place
BAY_SHARE = 0.2  # a hallway's label in a bay this small (share of its floor) names the bay ...
BAY_MAX_M2 = 20.0  # ... and no larger than a lift lobby (a corridor's stretch between columns is no bay)
_MAX_CELLS = 100_000  # larger regions are not searched (an open yard, a whole floor)


@dataclass(frozen=True, slots=True)
class Split:
    """One cut: the labels on either side, the cut's length and centre, and how it was found
    (``narrowing``, ``mouth`` or ``nearest``)."""

    labels_a: tuple[str, ...]
    labels_b: tuple[str, ...]
    cut_m: float
    x_m: float
    y_m: float
    how: str = "narrowing"


_Cut = tuple[np.ndarray, list[PlanText], list[PlanText], float, tuple[float, float]]


def split_shared_regions(  # noqa: PLR0917 - one stage's inputs
    comps: np.ndarray,
    n: int,
    comp_labels: dict[int, list[PlanText]],
    frame: GridFrame,
    bad: np.ndarray,
    walls: Sequence[PlanShape] = (),
) -> tuple[int, list[Split]]:
    """Cut every good component holding two or more places, in place: at its narrowest passage,
    else along the mouth between wall ends, else between its labels by walking distance.

    ``comps`` gets new component numbers n, n+1, … for the parts cut off; ``comp_labels`` is
    updated. Returns the new component count and the
    cuts made.
    """
    queue = [cid for cid, ts in comp_labels.items() if len(ts) >= 2 and not bad[cid]]
    splits: list[Split] = []
    ends: tuple[np.ndarray, np.ndarray] | None = None
    while queue:
        cid = queue.pop()
        rr, cc = np.nonzero(comps == cid)
        if len(rr) > _MAX_CELLS or len(rr) == 0 or len(_places(comp_labels[cid])) < 2:
            continue
        r0, r1, c0, c1 = int(rr.min()), int(rr.max()) + 1, int(cc.min()), int(cc.max()) + 1
        window = comps[r0:r1, c0:c1]
        mask = window == cid
        how = "narrowing"
        cut = _best_cut(mask, comp_labels[cid], frame, (r0, c0))
        if cut is None:
            if ends is None:
                ends = _wall_ends_cells(walls, frame)
            how = "mouth"
            cut = _mouth(mask, comp_labels[cid], frame, (r0, c0), ends)
        if cut is None:
            n, parted = _share_out(window, mask, cid, n, comp_labels, frame, (r0, c0))
            splits += parted
            continue
        part_a, labels_a, labels_b, cut_m, (ra, ca) = cut
        window[part_a] = n
        comp_labels[n] = labels_a
        comp_labels[cid] = labels_b
        x, y = frame.centre_of(ra + r0, ca + c0)
        splits.append(
            Split(tuple(t.text for t in labels_a), tuple(t.text for t in labels_b), cut_m, x, y, how)
        )
        queue += [c for c in (cid, n) if len(comp_labels[c]) >= 2]
        n += 1
    return n, splits


def cut_bays(  # noqa: PLR0917 - one stage's inputs
    comps: np.ndarray,
    n: int,
    comp_labels: dict[int, list[PlanText]],
    frame: GridFrame,
    halls: set[int],
    walls: Sequence[PlanShape] = (),
) -> tuple[int, list[Split]]:
    """Cut off the bay that names a corridor, in place: a region passed through (``halls``: two
    or more doors) whose one place's label lies in a bay off it, behind a mouth between two wall
    ends and at most BAY_SHARE of its floor and BAY_MAX_M2 (an open-fronted stall, a lift
    lobby), gets the bay cut off, and the label names the bay, not the corridor."""
    splits: list[Split] = []
    ends: tuple[np.ndarray, np.ndarray] | None = None
    for cid in sorted(halls or ()):
        labels = comp_labels.get(cid, [])
        if not labels or len(_places(labels)) != 1:
            continue
        if ends is None:
            ends = _wall_ends_cells(walls, frame)
        bay = _bay(comps, (cid, n), labels, frame, ends)
        if bay is not None:
            comp_labels[n] = comp_labels.pop(cid)
            splits.append(Split(tuple(t.text for t in labels), (), *bay, "bay"))
            n += 1
    return n, splits


def _bay(
    comps: np.ndarray,
    ids: tuple[int, int],
    labels: list[PlanText],
    frame: GridFrame,
    ends: tuple[np.ndarray, np.ndarray],
) -> tuple[float, float, float] | None:
    """Cut the bay holding hallway ``ids[0]``'s label off it, in place (its cells become ``ids[1]``)."""
    cid = ids[0]
    rr, cc = np.nonzero(comps == cid)
    if len(rr) > _MAX_CELLS or len(rr) == 0:
        return None
    r0, c0 = int(rr.min()), int(cc.min())
    window = comps[r0 : int(rr.max()) + 1, c0 : int(cc.max()) + 1]
    mask = window == cid
    local = ends[0] - np.array((r0, c0), dtype=np.float64)
    seed = _seed_cell(mask, frame, labels[0], (r0, c0))
    found = mouth_cut(
        mask, [seed], (local, ends[1]), frame.resolution_m, MIN_PART_M2, bay=(BAY_SHARE, BAY_MAX_M2)
    )
    if found is None:
        return None
    part, cut_m, (mr, mc) = found
    window[part] = ids[1]
    x, y = frame.centre_of(mr - 0.5 + r0, mc - 0.5 + c0)
    return cut_m, x, y


def _places(labels: list[PlanText]) -> list[list[PlanText]]:
    """Labels grouped into places: those closer than MIN_LABEL_GAP_M (chained) name one place."""
    groups: list[list[PlanText]] = []
    for t in labels:
        near = [
            g for g in groups if any(math.hypot(t.x_m - u.x_m, t.y_m - u.y_m) < MIN_LABEL_GAP_M for u in g)
        ]
        merged = [t] + [u for g in near for u in g]
        groups = [g for g in groups if g not in near] + [merged]
    return groups


def _wall_ends_cells(walls: Sequence[PlanShape], frame: GridFrame) -> tuple[np.ndarray, np.ndarray]:
    """Wall segment ends in grid cell coordinates (row, col as floats) and their heads (row, col)."""
    e, h, _, _ = wall_segment_ends(list(walls))
    if not len(e):
        return e, h
    res = frame.resolution_m
    cells = np.column_stack([(e[:, 1] - frame.origin_y_m) / res, (e[:, 0] - frame.origin_x_m) / res])
    return cells, np.column_stack([h[:, 1], h[:, 0]])


def _mouth(
    mask: np.ndarray,
    labels: list[PlanText],
    frame: GridFrame,
    offset: tuple[int, int],
    ends: tuple[np.ndarray, np.ndarray],
) -> _Cut | None:
    """The cut along the mouth between wall ends that parts the region's places (mouths.py)."""
    cells, heads = ends
    if not len(cells):
        return None
    local = cells - np.array(offset, dtype=np.float64)
    rows, cols = mask.shape
    near = (local[:, 0] >= -1) & (local[:, 0] <= rows + 1) & (local[:, 1] >= -1) & (local[:, 1] <= cols + 1)
    places = _places(labels)
    seeds = [_seed_cell(mask, frame, g[0], offset) for g in places]
    found = mouth_cut(mask, seeds, (local[near], heads[near]), frame.resolution_m, MIN_PART_M2)
    if found is None:
        return None
    part_a, cut_m, (mr, mc) = found
    flat = part_a.ravel()
    side = {id(t): bool(flat[_seed_cell(mask, frame, t, offset)]) for t in labels}
    side_a = [t for t in labels if side[id(t)]]
    side_b = [t for t in labels if not side[id(t)]]
    if not side_a or not side_b:
        return None
    return part_a, side_a, side_b, cut_m, (mr - 0.5, mc - 0.5)


def _share_out(  # noqa: PLR0917 - one stage's inputs
    window: np.ndarray,
    mask: np.ndarray,
    cid: int,
    n: int,
    comp_labels: dict[int, list[PlanText]],
    frame: GridFrame,
    offset: tuple[int, int],
) -> tuple[int, list[Split]]:
    """Share the region out among its places by walking distance from their labels, in place."""
    import cv2

    places = _places(comp_labels[cid])
    seeds = [_seed_cell(mask, frame, t, offset) for g in places for t in g]
    which = [k for k, g in enumerate(places) for _ in g]
    owner = nearest_label_parts(mask, seeds)
    place_of = np.where(owner >= 0, np.array([*which, 0])[owner], -1)
    ids = [cid, *range(n, n + len(places) - 1)]
    parts = [mask & (place_of == k) for k in range(len(places))]
    for k in range(1, len(places)):
        window[parts[k]] = ids[k]
    for k, g in enumerate(places):
        comp_labels[ids[k]] = g
    clear = cv2.distanceTransform(np.pad(mask, 1).astype(np.uint8), cv2.DIST_L2, 5)[1:-1, 1:-1]
    res = frame.resolution_m
    splits = []
    for a in range(len(places)):
        for b in range(a + 1, len(places)):
            cut_m, (ra, ca), _ = _cut_between(parts[a], parts[b], clear, res)
            if cut_m <= res * 1.01:  # not neighbours
                continue
            x, y = frame.centre_of(ra + offset[0], ca + offset[1])
            splits.append(
                Split(
                    tuple(t.text for t in places[a]), tuple(t.text for t in places[b]), cut_m, x, y, "nearest"
                )
            )
    return n + len(places) - 1, splits


def _best_cut(
    mask: np.ndarray, labels: list[PlanText], frame: GridFrame, offset: tuple[int, int]
) -> _Cut | None:
    """The watershed cut between the two labels farthest apart that a narrowing separates."""
    import cv2

    res = frame.resolution_m
    clear = cv2.distanceTransform(np.pad(mask, 1).astype(np.uint8), cv2.DIST_L2, 5)[1:-1, 1:-1]
    seeds = [_seed_cell(mask, frame, t, offset) for t in labels]
    peaks = [_climb(clear, s) for s in seeds]
    cols = mask.shape[1]
    pairs = sorted(
        (
            (math.dist(divmod(seeds[i], cols), divmod(seeds[j], cols)), i, j)
            for i in range(len(labels))
            for j in range(i + 1, len(labels))
        ),
        reverse=True,
    )
    for gap, i, j in pairs:
        if gap * res < MIN_LABEL_GAP_M or peaks[i] == peaks[j]:
            continue
        parts = _watershed(mask, clear, peaks[i], peaks[j])
        if parts is None:
            continue
        part_a, part_b = parts
        if not (part_a.ravel()[seeds[i]] and part_b.ravel()[seeds[j]]):
            continue
        if min(part_a.sum(), part_b.sum()) * res * res < MIN_PART_M2:
            continue
        cut_m, where, saddle = _cut_between(part_a, part_b, clear, res)
        peak = min(float(clear.ravel()[peaks[i]]), float(clear.ravel()[peaks[j]]))
        if cut_m > SPLIT_MAX_CUT_M or peak < NARROWING * saddle:
            continue
        side_a = [t for t, s in zip(labels, seeds, strict=True) if part_a.ravel()[s]]
        side_b = [t for t, s in zip(labels, seeds, strict=True) if not part_a.ravel()[s]]
        return part_a, side_a, side_b, cut_m, where
    return None


def _seed_cell(mask: np.ndarray, frame: GridFrame, t: PlanText, offset: tuple[int, int]) -> int:
    """The flat index (in the window) of the region cell nearest the label."""
    r, c = frame.cell_of(t.x_m, t.y_m)
    r -= offset[0]
    c -= offset[1]
    rows, cols = mask.shape
    if 0 <= r < rows and 0 <= c < cols and mask[r, c]:
        return r * cols + c
    rr, cc = np.nonzero(mask)
    k = int(np.argmin((rr - r) ** 2 + (cc - c) ** 2))
    return int(rr[k]) * cols + int(cc[k])


def _climb(clear: np.ndarray, start: int) -> int:
    """Hill-climb the clearance from a label to the middle of the space it names."""
    rows, cols = clear.shape
    r, c = divmod(start, cols)
    for _ in range(rows + cols):
        r0, r1, c0, c1 = max(r - 1, 0), min(r + 2, rows), max(c - 1, 0), min(c + 2, cols)
        win = clear[r0:r1, c0:c1]
        k = int(np.argmax(win))
        nr, nc = r0 + k // win.shape[1], c0 + k % win.shape[1]
        if win.flat[k] <= clear[r, c]:
            break
        r, c = nr, nc
    return r * cols + c


def _watershed(
    mask: np.ndarray, clear: np.ndarray, peak_a: int, peak_b: int
) -> tuple[np.ndarray, np.ndarray] | None:
    """Flood the region from both peaks downhill in clearance (Meyer's priority flood).

    Cells are taken highest clearance first, ties in the order they were reached, so the two
    floods meet at the narrowest saddle between the peaks.
    """
    import heapq

    rows, cols = mask.shape
    free = mask.ravel()
    height = (-clear).ravel().tolist()
    owner = np.zeros(mask.size, dtype=np.int8)
    heap: list[tuple[float, int, int, int]] = [(height[peak_a], 0, peak_a, 1), (height[peak_b], 1, peak_b, 2)]
    order = 2
    while heap:
        _, _, cell, who = heapq.heappop(heap)
        if owner[cell]:
            continue
        owner[cell] = who
        r, c = divmod(cell, cols)
        for nb, ok in (
            (cell - cols, r > 0),
            (cell + cols, r < rows - 1),
            (cell - 1, c > 0),
            (cell + 1, c < cols - 1),
        ):
            if ok and free[nb] and not owner[nb]:
                heapq.heappush(heap, (height[nb], order, nb, who))
                order += 1
    basins = owner.reshape(mask.shape)
    part_a = basins == 1
    part_b = basins == 2
    if not part_a.any() or not part_b.any():
        return None
    return part_a, part_b


def _cut_between(
    part_a: np.ndarray, part_b: np.ndarray, clear: np.ndarray, res: float
) -> tuple[float, tuple[float, float], float]:
    """The boundary's length (wall centre to centre), its middle, and its widest clearance (m)."""
    h = (part_a[:, :-1] & part_b[:, 1:]) | (part_b[:, :-1] & part_a[:, 1:])
    v = (part_a[:-1, :] & part_b[1:, :]) | (part_b[:-1, :] & part_a[1:, :])
    rh, ch = np.nonzero(h)
    rv, cv = np.nonzero(v)
    rr = np.concatenate([rh, rv + 0.5])
    cc = np.concatenate([ch + 0.5, cv])
    where = (float(rr.mean()), float(cc.mean())) if len(rr) else (0.0, 0.0)
    saddle = max(float(clear[rh, ch].max(initial=0.0)), float(clear[rv, cv].max(initial=0.0)))
    return float((math.hypot(len(rh), len(rv)) + 1.0) * res), where, saddle
