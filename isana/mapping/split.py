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

A region holding labels with no narrowing between them (two names in one open-plan space) is
kept whole and reported as ``two_labels``. Each cut is reported as ``split_region``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from isana.mapping.plan import PlanText
from isana.mapping.raster import GridFrame

__all__ = ["MIN_LABEL_GAP_M", "MIN_PART_M2", "NARROWING", "SPLIT_MAX_CUT_M", "Split", "split_shared_regions"]

SPLIT_MAX_CUT_M = 1.8  # at most a double door: a wider passage is part of one open space
NARROWING = 1.25  # the middle of each place must be this much clearer of walls than the cut
MIN_PART_M2 = 1.0  # each part at least a toilet stall
MIN_LABEL_GAP_M = 1.0  # labels closer than this name one place
_MAX_CELLS = 100_000  # larger regions are not searched (an open yard, a whole floor)


@dataclass(frozen=True, slots=True)
class Split:
    """One cut: the labels on either side, the passage's length and its centre."""

    labels_a: tuple[str, ...]
    labels_b: tuple[str, ...]
    cut_m: float
    x_m: float
    y_m: float


def split_shared_regions(
    comps: np.ndarray, n: int, comp_labels: dict[int, list[PlanText]], frame: GridFrame, bad: np.ndarray
) -> tuple[int, list[Split]]:
    """Cut every good component holding two or more labels at its narrowest passage, in place.

    ``comps`` gets new component numbers n, n+1, … for the parts cut off; ``comp_labels`` is
    updated. Returns the new component count and the cuts made.
    """
    queue = [cid for cid, ts in comp_labels.items() if len(ts) >= 2 and not bad[cid]]
    splits: list[Split] = []
    while queue:
        cid = queue.pop()
        rr, cc = np.nonzero(comps == cid)
        if len(rr) > _MAX_CELLS or len(rr) == 0:
            continue
        r0, r1, c0, c1 = int(rr.min()), int(rr.max()) + 1, int(cc.min()), int(cc.max()) + 1
        window = comps[r0:r1, c0:c1]
        mask = window == cid
        cut = _best_cut(mask, comp_labels[cid], frame, (r0, c0))
        if cut is None:
            continue
        part_a, labels_a, labels_b, cut_m, (ra, ca) = cut
        window[part_a] = n
        comp_labels[n] = labels_a
        comp_labels[cid] = labels_b
        x, y = frame.centre_of(ra + r0, ca + c0)
        splits.append(Split(tuple(t.text for t in labels_a), tuple(t.text for t in labels_b), cut_m, x, y))
        queue += [c for c in (cid, n) if len(comp_labels[c]) >= 2]
        n += 1
    return n, splits


def _best_cut(
    mask: np.ndarray, labels: list[PlanText], frame: GridFrame, offset: tuple[int, int]
) -> tuple[np.ndarray, list[PlanText], list[PlanText], float, tuple[float, float]] | None:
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
