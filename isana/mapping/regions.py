"""Region growing on the lattice graph of the grid (the paper's Algorithm 1).

Li et al., "Vision-based Mobile Indoor Assistive Navigation Aid for Blind People" (IEEE TMC
2019), section 4.2, grow each room from its label (and each door) with Prim's minimum spanning
tree over the 4-connected lattice graph of free cells. Every lattice edge has the same weight,
so the tree Prim's algorithm grows from a seed spans exactly the connected component holding
the seed: :func:`grow_region_prim` is that algorithm, kept as the reference, and
:func:`label_regions` computes all components at once by connected-component labelling
(O(V), the same partition; ``tests/mapping/test_regions.py`` checks they agree).
"""

from __future__ import annotations

import heapq

import cv2
import numpy as np

__all__ = ["grow_region_prim", "label_regions"]

_NEIGHBOURS_4 = ((1, 0), (-1, 0), (0, 1), (0, -1))


def label_regions(free: np.ndarray) -> tuple[np.ndarray, int]:
    """4-connected components of the free cells: (labels int32 with 0 = barrier, count incl. 0)."""
    count, labels = cv2.connectedComponents(free.astype(np.uint8), connectivity=4, ltype=cv2.CV_32S)
    return labels, int(count)


def grow_region_prim(free: np.ndarray, seed: tuple[int, int]) -> np.ndarray:
    """The region Prim's MST grows from ``seed`` over 4-connected free cells (bool mask).

    Edge weights are the lattice's (all 1), as in Algorithm 1; the priority queue holds
    (weight, insertion order, cell) so ties break in the order cells were reached.
    """
    rows, cols = free.shape
    visited = np.zeros(free.shape, dtype=bool)
    r0, c0 = seed
    if not (0 <= r0 < rows and 0 <= c0 < cols) or not free[r0, c0]:
        return visited
    order = 0
    queue: list[tuple[float, int, int, int]] = [(0.0, order, r0, c0)]
    key = np.full(free.shape, np.inf)
    key[r0, c0] = 0.0
    while queue:
        _, _, r, c = heapq.heappop(queue)
        if visited[r, c]:
            continue
        visited[r, c] = True
        for dr, dc in _NEIGHBOURS_4:
            nr, nc = r + dr, c + dc
            if 0 <= nr < rows and 0 <= nc < cols and free[nr, nc] and not visited[nr, nc]:
                weight = 1.0
                if weight < key[nr, nc]:
                    key[nr, nc] = weight
                    order += 1
                    heapq.heappush(queue, (weight, order, nr, nc))
    return visited
