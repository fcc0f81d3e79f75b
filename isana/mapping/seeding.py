"""Which region each label names: its cell's component, or the nearest within LABEL_SNAP_M when
it is drawn on a wall line; none when it lies outside every enclosed region or on a walled space
too narrow to walk in (a duct, a riser, a shaft: at most WALKABLE_WIDTH_M across and
NARROW_SPACE_MAX_M2 in area, enclosed by the walls as drawn). Such a label is a note, never the
second name of the room beside it (the roomsize office's "Riser" snapped into G01-02)."""

from __future__ import annotations

import numpy as np

from isana.mapping.model import MapIssue
from isana.mapping.plan import PlanText
from isana.mapping.raster import GridFrame

__all__ = ["LABEL_SNAP_M", "NARROW_SPACE_MAX_M2", "WALKABLE_WIDTH_M", "seed_labels"]

LABEL_SNAP_M = 0.6  # a label drawn on a wall line moves to the nearest free cell within this
WALKABLE_WIDTH_M = 0.6  # a walled space narrower than this is no room (a duct, a riser, a shaft)
NARROW_SPACE_MAX_M2 = 4.0  # ... and no larger than a cupboard


def seed_labels(  # noqa: PLR0917 - one stage's inputs
    labels: list[PlanText],
    comps: np.ndarray,
    bad: np.ndarray,
    frame: GridFrame,
    level: int,
    issues: list[MapIssue],
    walls_drawn: np.ndarray,
) -> dict[int, list[PlanText]]:
    """Which component each label lies in (snapped off a wall line); labels outside are reported,
    and so are labels on a walled space too narrow to walk in (a duct, a shaft): those name no
    region (not the room beside them either)."""
    out: dict[int, list[PlanText]] = {}
    narrow = _NarrowSpaces(walls_drawn, frame)
    for t in labels:
        r, c = frame.cell_of(t.x_m, t.y_m)
        inside = 0 <= r < frame.rows and 0 <= c < frame.cols
        width = None
        if inside and (comps[r, c] == 0 or bad[comps[r, c]]):
            width = narrow.width_at(r, c)
        if width is not None:
            issues.append(
                MapIssue(
                    "narrow_space_label",
                    f"label {t.text!r} names a walled space {width:.2f} m across at most, too narrow "
                    "to walk in (a duct or shaft): kept as a note, not as a room or a name of the room "
                    "beside it",
                    level,
                    round(t.x_m, 2),
                    round(t.y_m, 2),
                )
            )
            continue
        cid = _component_at(comps, frame, t.x_m, t.y_m, bad)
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
        out.setdefault(cid, []).append(t)
    return out


class _NarrowSpaces:
    """Spaces enclosed by the drawn walls (before slips are closed) narrower than a person:
    at most WALKABLE_WIDTH_M across (the widest circle inside) and NARROW_SPACE_MAX_M2 in area."""

    def __init__(self, walls_drawn: np.ndarray, frame: GridFrame) -> None:
        self._walls = walls_drawn
        self._res = frame.resolution_m
        self._labels: np.ndarray | None = None
        self._stats: np.ndarray | None = None

    def width_at(self, r: int, c: int) -> float | None:
        """The width (m) of the narrow enclosed space holding cell (r, c), else None."""
        import cv2

        if self._walls[r, c]:
            return None
        if self._labels is None:
            free = (~self._walls).astype(np.uint8)
            _, self._labels, self._stats, _ = cv2.connectedComponentsWithStats(free, connectivity=4)
        assert self._stats is not None
        k = int(self._labels[r, c])
        x, y, w, h, area = (int(v) for v in self._stats[k])
        rows, cols = self._walls.shape
        if x == 0 or y == 0 or x + w >= cols or y + h >= rows or area * self._res**2 > NARROW_SPACE_MAX_M2:
            return None
        window = np.pad(self._labels[y : y + h, x : x + w] == k, 1).astype(np.uint8)
        across = 2.0 * float(cv2.distanceTransform(window, cv2.DIST_L2, 5).max()) * self._res
        return across if across < WALKABLE_WIDTH_M else None


def _component_at(comps: np.ndarray, frame: GridFrame, x: float, y: float, bad: np.ndarray) -> int | None:
    r, c = frame.cell_of(x, y)
    rows, cols = comps.shape
    reach = max(1, round(LABEL_SNAP_M / frame.resolution_m))
    r0, r1 = max(r - reach, 0), min(r + reach + 1, rows)
    c0, c1 = max(c - reach, 0), min(c + reach + 1, cols)
    if r0 >= r1 or c0 >= c1:
        return None
    if 0 <= r < rows and 0 <= c < cols:
        cid = int(comps[r, c])
        if cid > 0:
            return None if bad[cid] else cid
    window = comps[r0:r1, c0:c1]
    best: tuple[float, int] | None = None
    for rr, cc in zip(*np.nonzero(window > 0), strict=True):
        cid = int(window[rr, cc])
        if bad[cid]:
            continue
        d = (rr + r0 - r) ** 2 + (cc + c0 - c) ** 2
        if best is None or d < best[0]:
            best = (d, cid)
    return None if best is None else best[1]
