"""The building's outline and sloppy wall ends on the map grid.

Exterior gaps up to OUTLINE_GAP_M (undrawn windows, open fronts) are sealed so rooms with an
open outer wall stay rooms; gaps narrower than GAP_CLOSE_M between wall ends are bridged.
Each repair is a map issue at its place.
"""

from __future__ import annotations

import numpy as np

from isana.mapping.model import MapIssue
from isana.mapping.plan import PlanShape
from isana.mapping.raster import GridFrame, dilate
from isana.mapping.regions import label_regions

__all__ = ["GAP_CLOSE_M", "OUTLINE_GAP_M", "bridge_wall_ends", "close_gaps", "seal_outline"]

OUTLINE_GAP_M = 2.5  # exterior gaps up to this wide are part of the outline (undrawn windows)
GAP_CLOSE_M = 0.5  # gaps between walls narrower than this are drawing slips, not openings


def seal_outline(
    barrier: np.ndarray, walls: np.ndarray, frame: GridFrame, level: int
) -> tuple[np.ndarray, list[MapIssue]]:
    """The building's outline across exterior gaps up to OUTLINE_GAP_M (undrawn windows, open fronts).

    The outside is what a disc OUTLINE_GAP_M across, rolled in from the grid's border, can
    reach: it cannot pass a narrower gap between walls (a morphological closing would not do:
    it never bridges a gap between two thin wall lines). The free cells just beyond its reach
    bound regions (they do not block walking), so a room with an open outer wall is still a
    room. Each stretch of that outline that no wall supports is reported as ``open_outline``.
    """
    import cv2
    from scipy import ndimage

    g = max(1, round(OUTLINE_GAP_M / 2 / frame.resolution_m))
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * g + 1, 2 * g + 1))
    pad = 2 * g + 2  # free margin so the disc can roll all round the drawing
    padded = np.pad(barrier.astype(np.uint8), pad)
    fits = ~cv2.dilate(padded, k).astype(bool)  # where the disc's centre may go
    comps, _ = label_regions(fits)
    core = (comps == comps[0, 0]).astype(np.uint8)
    reach = cv2.dilate(core, k).astype(bool)[pad:-pad, pad:-pad]
    seal = ~reach & dilate(reach, 1) & ~barrier  # 4-connected: it closes every gap it spans
    report = seal & ~dilate(walls, 1)  # where no wall stands beside it
    if not report.any():
        return seal, []
    pieces, count = ndimage.label(report, structure=np.ones((3, 3), dtype=bool))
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


def close_gaps(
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


def bridge_wall_ends(
    walls: np.ndarray, doors: np.ndarray, frame: GridFrame, level: int, shapes: list[PlanShape]
) -> tuple[np.ndarray, list[MapIssue]]:
    """Join wall ends that stop less than GAP_CLOSE_M short of another wall's end, never at a door.

    The closing in :func:`close_gaps` bridges a gap between a wall's end and the side of another,
    but never one between two thin lines in line with each other; this draws those.
    """
    from scipy.spatial import cKDTree

    from isana.mapping.raster import draw_segments

    ends = [
        p for s in shapes if len(s.points_m) >= 2 and not s.closed for p in (s.points_m[0], s.points_m[-1])
    ]
    if len(ends) < 2:
        return walls, []
    pts = np.array(ends)
    pairs = cKDTree(pts).query_pairs(GAP_CLOSE_M, output_type="ndarray")
    if not len(pairs):
        return walls, []
    gap = np.hypot(*(pts[pairs[:, 0]] - pts[pairs[:, 1]]).T)
    pairs = pairs[gap > 1.5 * frame.resolution_m]  # ends that already touch need nothing
    near_door = dilate(doors, max(1, round(GAP_CLOSE_M / 2 / frame.resolution_m)) + 1)
    grid = frame.empty()
    segs = []
    for i, j in pairs:
        a, b = pts[i], pts[j]
        r, c = frame.cell_of(float((a[0] + b[0]) / 2), float((a[1] + b[1]) / 2))
        if 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1] and (near_door[r, c] or walls[r, c]):
            continue  # at a door, or something is drawn there already
        segs.append(((float(a[0]), float(a[1])), (float(b[0]), float(b[1]))))
    if not segs:
        return walls, []
    draw_segments(grid, frame, segs)
    added = grid.astype(bool) & ~walls & ~near_door
    issues = [
        MapIssue(
            "open_wall",
            f"closed a gap of about {float(np.hypot(b[0] - a[0], b[1] - a[1])):.1f} m between wall ends",
            level,
            round((a[0] + b[0]) / 2, 2),
            round((a[1] + b[1]) / 2, 2),
        )
        for a, b in segs[:200]
    ]
    return walls | added, issues
