"""Cuts for a region holding two places when its space does not narrow between them.

Two rules, tried in turn after the narrowing cut of :mod:`isana.mapping.split`:

* **The mouth between wall ends.** Toilet stalls with open fronts, an elevator hall open onto a
  corridor, a bay off an open office: the walls stop, and what separates the two places is the
  opening between the free ends of walls. A *free end* is a wall segment's end point whose line
  runs out into the region (the cell just beyond it is the region's floor). A candidate cut is a
  straight chord through the region's floor, MOUTH_MIN_M to MOUTH_MAX_M long, either joining two
  free ends whose walls run at each other (within MOUTH_ALIGN_DEG: the stall fronts, the gap in a
  corridor wall), or running on from a free end, in its wall's line, to the first wall it meets.
  The shortest chord that leaves places on both sides, each part at least ``min_part_m2``, is the
  cut. A chord across a corridor from a door jamb is never one: a jamb's wall runs along the
  corridor, and its line runs into the door.
* **Nearest label.** Failing both, the region is shared out among its places by walking
  distance (a geodesic Voronoi partition over its floor, 8-connected, from each place's label):
  each cell goes to the place whose label is nearest on foot.

Both are reported (``split_region``) with how the cut was made, for an instructor to check.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "MOUTH_ALIGN_DEG",
    "MOUTH_MAX_M",
    "MOUTH_MIN_M",
    "free_ends",
    "mouth_cut",
    "nearest_label_parts",
]

MOUTH_MIN_M = 0.5  # narrower than a person: a slip, closed elsewhere
MOUTH_MAX_M = 3.0  # "a few metres": a lobby's or a bay's opening; wider is one open space
MOUTH_ALIGN_DEG = 15.0  # two wall ends "run at each other" within this
_MAX_CANDIDATES = 400  # the shortest chords tested


def free_ends(ends_cells: np.ndarray, heads: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The wall ends (window cell coordinates, row/col floats) whose line runs out into ``mask``.

    ``heads`` are unit vectors (row, col) along each wall towards its end."""
    if not len(ends_cells):
        return ends_cells, heads
    rows, cols = mask.shape
    beyond = np.floor(ends_cells + 1.5 * heads).astype(int)
    inside = (beyond[:, 0] >= 0) & (beyond[:, 0] < rows) & (beyond[:, 1] >= 0) & (beyond[:, 1] < cols)
    ok = np.zeros(len(ends_cells), dtype=bool)
    ok[inside] = mask[beyond[inside, 0], beyond[inside, 1]]
    return ends_cells[ok], heads[ok]


def mouth_cut(
    mask: np.ndarray,
    seeds: list[int],
    ends_heads: tuple[np.ndarray, np.ndarray],
    res: float,
    min_part_m2: float,
    *,
    bay: tuple[float, float] | None = None,
) -> tuple[np.ndarray, float, tuple[float, float]] | None:
    """The shortest mouth chord that puts places on both sides: (part_a, length m, middle cell).

    ``seeds`` are flat window indices of each place's label cell; part_a holds the smaller
    side's places (the stall, the hall), the chord's cells stay with the rest. With
    ``bay`` = (share, m²) and one seed, the chord must instead join two wall ends and cut off
    the seed's side as a bay of at most that share of the region and that area."""
    import cv2

    ends, heads = free_ends(*ends_heads, mask)
    chords = _pair_chords(ends, heads, res)
    if bay is None:  # a bay's mouth is between two wall ends, never a wall end and a side
        chords += _ray_chords(mask, ends, heads, res)
    chords.sort(key=lambda c: c[0])
    cols = mask.shape[1]
    seed_rc = [divmod(s, cols) for s in seeds]
    tried = 0
    for length, p, q in chords:
        if tried >= _MAX_CANDIDATES:
            break
        line = np.zeros(mask.shape, dtype=np.uint8)
        cv2.line(line, _px(p), _px(q), 1, 1, cv2.LINE_8, 4)
        on = line.astype(bool)
        if not _through_floor(on, mask, p, q):
            continue
        tried += 1
        n, lab = cv2.connectedComponents((mask & ~on).astype(np.uint8), connectivity=4)
        owners = {int(lab[r, c]) for r, c in seed_rc if lab[r, c] > 0}
        sizes = np.bincount(lab.ravel(), minlength=n)
        if bay is not None:
            if len(owners) != 1 or not _is_bay(int(sizes[min(owners)]), int(sizes[1:].sum()), res, bay):
                continue
        elif len(owners) < 2:
            continue
        side = min(owners, key=lambda k: sizes[k])
        part_a = lab == side
        if min(int(sizes[side]), int(mask.sum() - sizes[side])) * res * res < min_part_m2:
            continue
        mid = ((p[0] + q[0]) / 2, (p[1] + q[1]) / 2)
        return part_a, length * res, mid
    return None


def _is_bay(cells: int, total: int, res: float, bay: tuple[float, float]) -> bool:
    """Whether a part of ``cells`` out of ``total`` is small enough to be a bay off the rest."""
    share, max_m2 = bay
    return cells <= share * total and cells * res * res <= max_m2


def _px(p: tuple[float, float]) -> tuple[int, int]:
    """A (row, col) cell coordinate as a cv2 fixed-point pixel (x = col, y = row, 4 bits)."""
    return (round((p[1] - 0.5) * 16), round((p[0] - 0.5) * 16))


def _through_floor(on: np.ndarray, mask: np.ndarray, p: tuple[float, float], q: tuple[float, float]) -> bool:
    """Whether the chord runs over the region's floor all the way (its end cells aside)."""
    rr, cc = np.nonzero(on)
    near_end = (np.hypot(rr + 0.5 - p[0], cc + 0.5 - p[1]) < 1.6) | (
        np.hypot(rr + 0.5 - q[0], cc + 0.5 - q[1]) < 1.6
    )
    inner = ~near_end
    return bool(inner.any() and mask[rr[inner], cc[inner]].all())


def _pair_chords(
    ends: np.ndarray, heads: np.ndarray, res: float
) -> list[tuple[float, tuple[float, float], tuple[float, float]]]:
    """Chords between two free ends whose walls run at each other."""
    from scipy.spatial import cKDTree

    if len(ends) < 2:
        return []
    pairs = cKDTree(ends).query_pairs(MOUTH_MAX_M / res, output_type="ndarray")
    if not len(pairs):
        return []
    i, j = pairs[:, 0], pairs[:, 1]
    gap = ends[j] - ends[i]
    width = np.hypot(gap[:, 0], gap[:, 1])
    u = gap / np.maximum(width, 1e-9)[:, None]
    cos = math.cos(math.radians(MOUTH_ALIGN_DEG))
    ok = (
        (width * res >= MOUTH_MIN_M)
        & ((heads[i] * u).sum(axis=1) >= cos)
        & ((heads[j] * -u).sum(axis=1) >= cos)
    )
    return [(float(width[k]), tuple(ends[i[k]]), tuple(ends[j[k]])) for k in np.flatnonzero(ok)]  # type: ignore[misc]


def _ray_chords(
    mask: np.ndarray, ends: np.ndarray, heads: np.ndarray, res: float
) -> list[tuple[float, tuple[float, float], tuple[float, float]]]:
    """Chords from a free end on along its wall's line to the first cell off the region's floor."""
    if not len(ends):
        return []
    rows, cols = mask.shape
    steps = np.arange(1.5, MOUTH_MAX_M / res + 1.0, 0.5)
    pts = ends[:, None, :] + steps[None, :, None] * heads[:, None, :]  # (ends, steps, 2)
    cell = np.floor(pts).astype(int)
    inside = (cell[..., 0] >= 0) & (cell[..., 0] < rows) & (cell[..., 1] >= 0) & (cell[..., 1] < cols)
    floor = np.zeros(inside.shape, dtype=bool)
    floor[inside] = mask[cell[inside][:, 0], cell[inside][:, 1]]
    out = []
    for k in range(len(ends)):
        off = np.flatnonzero(~floor[k])
        if not len(off) or not inside[k, off[0]]:
            continue  # the ray runs on over the floor beyond reach, or leaves the window
        length = float(steps[off[0]])
        if length * res < MOUTH_MIN_M:
            continue
        hit = ends[k] + length * heads[k]
        out.append((length, (float(ends[k][0]), float(ends[k][1])), (float(hit[0]), float(hit[1]))))
    return out


def nearest_label_parts(mask: np.ndarray, seeds: list[int]) -> np.ndarray:
    """Per window cell, the index of the seed nearest on foot (8-connected, diagonal √2), -1 off
    the floor or out of reach."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    rows, cols = mask.shape
    index = np.full(mask.shape, -1, dtype=np.int64)
    flat = np.flatnonzero(mask.ravel())
    index.ravel()[flat] = np.arange(len(flat))
    src: list[np.ndarray] = []
    dst: list[np.ndarray] = []
    wts: list[np.ndarray] = []
    for dr, dc, w in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2))):
        a = index[max(0, -dr) : rows - max(0, dr), max(0, -dc) : cols - max(0, dc)]
        b = index[max(0, dr) : rows + min(0, dr), max(0, dc) : cols + min(0, dc)]
        ok = (a >= 0) & (b >= 0)
        src.append(a[ok])
        dst.append(b[ok])
        wts.append(np.full(int(ok.sum()), w))
    s, d, wt = np.concatenate(src), np.concatenate(dst), np.concatenate(wts)
    graph = coo_matrix((wt, (s, d)), shape=(len(flat), len(flat))).tocsr()
    starts = [int(index.ravel()[sd]) for sd in seeds]
    _, _, sources = dijkstra(graph, directed=False, indices=starts, min_only=True, return_predecessors=True)
    lut = np.full(len(flat) + 1, -1, dtype=np.int64)
    lut[starts] = np.arange(len(starts))
    owner = np.full(mask.size, -1, dtype=np.int64)
    owner[flat] = lut[np.where(sources >= 0, sources, len(flat))]
    return owner.reshape(mask.shape)
