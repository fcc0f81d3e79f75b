"""Pictures of a detection for instructors and the app: the two TSMs as colour images.

Top view: forward is up, the wearer at the bottom centre, grey = points above the floor,
white = cells of reported obstacles, boxes outlined (orange = head level), green wedges = free
VFH directions, a circle at the detection range. Front view: height up, x right, grey = points,
white = obstacle cells, the head band (1.0–2.0 m) between two lines. Pure: arrays in, arrays
out (BGR ``uint8``); writing files is the caller's business.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from isana.perception.detector import Detection

__all__ = [
    "render_front_view",
    "render_top_view",
]

_GREY = (90, 90, 90)
_WHITE = (255, 255, 255)
_BOX = (255, 160, 0)
_HEAD = (0, 140, 255)
_FREE = (60, 200, 60)
_TEXT = (200, 200, 200)


def _base(counts: np.ndarray, occupied: np.ndarray, px: int) -> np.ndarray:
    img = np.zeros((*counts.shape, 3), np.uint8)
    img[counts > 0] = _GREY
    img[occupied] = _WHITE
    img = np.repeat(np.repeat(img, px, axis=0), px, axis=1)
    return np.ascontiguousarray(img[::-1])  # row 0 (nearest / lowest) at the bottom


def render_top_view(detection: Detection, px_per_cell: int = 5) -> np.ndarray:
    """The horizontal TSM with obstacle boxes and free directions, as a BGR image."""
    tsm = detection.horizontal
    img = _base(tsm.counts, tsm.occupied, px_per_cell)
    rows = tsm.shape[0]
    scale = px_per_cell / tsm.cell_m

    def to_px(x_m: float, z_m: float) -> tuple[int, int]:
        return (round((x_m - tsm.x0_m) * scale), round((rows * tsm.cell_m - (z_m - tsm.row0_m)) * scale))

    user = to_px(0.0, 0.0)
    hist = detection.histogram
    for centre, free in zip(hist.centres_deg.tolist(), hist.free.tolist()):
        if not free:
            continue
        pts = [user]
        for bearing in (centre - hist.sector_deg / 2, centre + hist.sector_deg / 2):
            b = math.radians(bearing)
            pts.append(to_px(hist.range_m * math.sin(b), hist.range_m * math.cos(b)))
        overlay = img.copy()
        cv2.fillConvexPoly(overlay, np.array(pts, np.int32), _FREE)
        img = cv2.addWeighted(overlay, 0.35, img, 0.65, 0.0)
    max_r = (rows * tsm.cell_m + tsm.row0_m)
    cv2.ellipse(img, user, (round(max_r * scale), round(max_r * scale)), 0, 180, 360, _TEXT, 1)
    for o in detection.obstacles:
        p0 = to_px(o.x_m - o.width_m / 2, o.z_m + o.length_m / 2)
        p1 = to_px(o.x_m + o.width_m / 2, o.z_m - o.length_m / 2)
        cv2.rectangle(img, p0, p1, _HEAD if o.head_level else _BOX, 2)
    cv2.circle(img, user, max(3, px_per_cell), _FREE, -1)
    cv2.putText(img, f"top view  {len(detection.obstacles)} obstacles", (6, 16), cv2.FONT_HERSHEY_SIMPLEX,
                0.45, _TEXT, 1, cv2.LINE_AA)
    return img


def render_front_view(detection: Detection, px_per_cell: int = 5, head_low_m: float = 1.0,
                      head_high_m: float = 2.0) -> np.ndarray:
    """The vertical TSM with the head band marked, as a BGR image."""
    tsm = detection.vertical
    img = _base(tsm.counts, tsm.occupied, px_per_cell)
    rows = tsm.shape[0]
    scale = px_per_cell / tsm.cell_m
    for height in (head_low_m, head_high_m):
        y = round((rows * tsm.cell_m - (height - tsm.row0_m)) * scale)
        cv2.line(img, (0, y), (img.shape[1] - 1, y), _HEAD, 1)
    for o in detection.obstacles:
        p0 = (round((o.x_m - o.width_m / 2 - tsm.x0_m) * scale),
              round((rows * tsm.cell_m - (o.top_m - tsm.row0_m)) * scale))
        p1 = (round((o.x_m + o.width_m / 2 - tsm.x0_m) * scale),
              round((rows * tsm.cell_m - (max(o.bottom_m, tsm.row0_m) - tsm.row0_m)) * scale))
        cv2.rectangle(img, p0, p1, _HEAD if o.head_level else _BOX, 1)
    centre_x = round(-tsm.x0_m * scale)
    cv2.line(img, (centre_x, 0), (centre_x, img.shape[0] - 1), _TEXT, 1)
    cv2.putText(img, "front view (head band 1-2 m)", (6, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.4, _TEXT, 1,
                cv2.LINE_AA)
    return img
