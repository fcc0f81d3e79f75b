"""Plots of reviewed sessions over the map (matplotlib, Agg backend: no display needed).

One panel per session (a grid for several): the map's walls, the routes in force (first route
solid, re-plans dashed), the walked trajectory coloured where off course (orange) and during
walking errors (red), obstacles, and markers for alerts and utterances.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from isana.review.model import SessionReview

if TYPE_CHECKING:
    from isana.mapping.model import LevelMap, SemanticMap

__all__ = ["default_size_px", "levels_walked", "panels", "plot_reviews"]

PANEL_PX = (900, 700)
_CUT_OFF = ("interrupted", "replaced")


def default_size_px(n_panels: int) -> tuple[int, int]:
    """The image size for ``n_panels`` panels laid out in a near-square grid."""
    cols, rows = _grid(n_panels)
    return (PANEL_PX[0] * cols, PANEL_PX[1] * rows)


def _grid(n: int) -> tuple[int, int]:
    cols = max(1, math.ceil(math.sqrt(n)))
    rows = max(1, math.ceil(n / cols))
    return cols, rows


def levels_walked(review: SessionReview) -> list[int | None]:
    """The levels the walker was on, in the order first visited (``[None]`` without poses)."""
    seen: list[int | None] = []
    for p in review.trajectory:
        if p[3] not in seen:
            seen.append(p[3])
    return seen or [None]


def panels(reviews: Sequence[SessionReview]) -> list[tuple[SessionReview, int | None]]:
    """One panel per session and level walked: a trip through the elevator gets two."""
    return [(r, level) for r in reviews for level in levels_walked(r)]


def _draw_level(ax: Any, lvl: LevelMap, smap: SemanticMap | None = None) -> None:
    import numpy as np

    rows, cols = lvl.shape
    extent = (lvl.origin_x_m, lvl.origin_x_m + cols * lvl.resolution_m,
              lvl.origin_y_m, lvl.origin_y_m + rows * lvl.resolution_m)
    image = np.zeros((rows, cols), dtype=float)
    image[np.asarray(lvl.furniture, dtype=bool)] = 0.35
    image[np.asarray(lvl.walls, dtype=bool)] = 1.0
    ax.imshow(image, origin="lower", extent=extent, cmap="Greys", vmin=0.0, vmax=1.2,
              interpolation="nearest", zorder=0)
    for door in lvl.doors:
        ax.plot(door.x_m, door.y_m, marker="s", markersize=3, color="tab:brown", zorder=1)
    for region in lvl.regions:
        if region.label:
            x, y = region.anchor
            ax.text(x, y, region.label, fontsize=6, color="dimgray", ha="center", va="center", zorder=1)
    if smap is not None:
        for poi in smap.pois:
            if poi.level == lvl.level:
                ax.plot(poi.x_m, poi.y_m, marker="P", markersize=6, color="teal", zorder=1)
        for conn in smap.connectors:
            if lvl.level in conn.levels:
                ax.plot(conn.x_m, conn.y_m, marker="s", markersize=7, markerfacecolor="none",
                        color="teal", zorder=1)


def _draw_session(ax: Any, review: SessionReview, smap: SemanticMap | None, level: int | None) -> None:
    from matplotlib.collections import LineCollection

    if smap is not None and smap.levels:
        try:
            lvl = smap.level(level) if level is not None else smap.levels[0]
        except KeyError:
            lvl = smap.levels[0]
        _draw_level(ax, lvl, smap)
    for i, (_t, reason, waypoints) in enumerate(review.routes):
        pts = [(x, y) for x, y, wl in waypoints if level is None or wl == level]
        if len(pts) < 2:
            continue
        xs, ys = zip(*pts)
        ax.plot(xs, ys, color="tab:green", linewidth=2.5 if i == 0 else 1.5,
                linestyle="-" if reason == "start" else "--", alpha=0.8, zorder=2,
                label="route" if i == 0 else (f"{reason}" if i == 1 else None))
    traj = [p for p in review.trajectory if level is None or p[3] == level]
    errors = [(s.t_start_s, s.t_end_s) for s in review.stretches if s.is_error]
    if len(traj) >= 2:
        segments, colours = [], []
        for a, b in itertools.pairwise(traj):
            segments.append([(a[1], a[2]), (b[1], b[2])])
            in_error = any(t0 <= a[0] < t1 for t0, t1 in errors)
            colours.append("red" if in_error else ("orange" if a[4] else "tab:blue"))
        ax.add_collection(LineCollection(segments, colors=colours, linewidths=2.0, zorder=3))
        ax.plot([], [], color="tab:blue", label="walked")
        ax.plot([], [], color="orange", label="off course")
        ax.plot([], [], color="red", label="walking error")
        ax.plot(traj[0][1], traj[0][2], marker="o", color="black", markersize=6, zorder=5, label="start")
        ax.plot(traj[-1][1], traj[-1][2], marker="*", color="black", markersize=10, zorder=5, label="end")
    seen = [o for o in review.obstacles if level is None or o[3] == level]
    if seen:
        ox = [o[1] for o in seen]
        oy = [o[2] for o in seen]
        ax.scatter(ox, oy, marker="x", s=10, color="dimgray", alpha=0.5, zorder=2, label="obstacles")
    def here(e: Any) -> bool:
        return e.x_m is not None and (level is None or e.level is None or e.level == level)

    alerts = [e for e in review.timeline if e.kind == "alert" and here(e)]
    if alerts:
        ax.scatter([e.x_m for e in alerts], [e.y_m for e in alerts], marker="^", s=40, color="crimson",
                   edgecolors="black", zorder=6, label="alerts")
    said = [e for e in review.timeline if e.kind == "announce" and here(e)]
    if said:
        cut = [e for e in said if e.detail.get("end") in _CUT_OFF]
        full = [e for e in said if e.detail.get("end") not in _CUT_OFF]
        if full:
            ax.scatter([e.x_m for e in full], [e.y_m for e in full], marker=".", s=30, color="purple",
                       zorder=6, label="utterances")
        if cut:
            ax.scatter([e.x_m for e in cut], [e.y_m for e in cut], marker="D", s=20,
                       facecolors="none", edgecolors="purple", zorder=6, label="cut off")
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    status = "arrived" if review.arrived else "did not arrive"
    n_err = review.walking_errors
    on_level = f" (level {level})" if level is not None and len(levels_walked(review)) > 1 else ""
    ax.set_title(f"{review.name}{on_level}: {n_err} walking error{'' if n_err == 1 else 's'}, "
                 f"{review.travel_time_s:.0f} s, {review.distance_m:.0f} m, {status}", fontsize=9)
    if ax.get_legend_handles_labels()[0]:  # a one-pose log has nothing to label
        ax.legend(loc="best", fontsize=7, framealpha=0.8)


def plot_reviews(
    reviews: Sequence[SessionReview],
    out_path: str | Path,
    *,
    maps: Mapping[str, SemanticMap | None] | None = None,
    size_px: tuple[int, int] | None = None,
    dpi: int = 100,
) -> Path:
    """Write a PNG of exactly ``size_px`` (default: 900×700 per panel) and return its path.

    One panel per session and level walked (see :func:`panels`), in a near-square grid.
    ``maps`` maps a review's ``log`` to its loaded map (None or absent: trajectories alone).
    """
    import matplotlib

    matplotlib.use("Agg", force=True)
    from matplotlib.figure import Figure

    if not reviews:
        raise ValueError("no sessions to plot")
    shown = panels(reviews)
    width, height = size_px or default_size_px(len(shown))
    cols, rows = _grid(len(shown))
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    axes = fig.subplots(rows, cols, squeeze=False)
    for i, ax in enumerate(axes.flat):
        if i < len(shown):
            review, level = shown[i]
            _draw_session(ax, review, (maps or {}).get(review.log), level)
        else:
            ax.set_axis_off()
    fig.tight_layout()
    out = Path(out_path)
    fig.savefig(out, dpi=dpi, format="png")
    return out
