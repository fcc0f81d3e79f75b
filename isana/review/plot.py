"""Plots of reviewed sessions over the map (matplotlib, Agg backend: no display needed).

One panel per session (a grid for several): the map's walls, the routes in force (first route
solid, re-plans dashed), the walked trajectory coloured where off course (orange) and during
walking errors (red), obstacles, and markers for alerts and utterances, every marker in the
legend. :func:`plot_progress` draws one trainee's figures over the sessions' dates. Images are
written private (0600, atomically) since they show where someone walked.
"""

from __future__ import annotations

import io
import itertools
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from isana.review.model import GRID_M, SessionReview

if TYPE_CHECKING:
    from isana.mapping.model import LevelMap, SemanticMap
    from isana.review.progress import Progress

__all__ = ["default_size_px", "levels_walked", "panels", "plot_progress", "plot_reviews", "progress_figure",
           "reviews_figure"]

PANEL_PX = (900, 700)
PROGRESS_PX = (1200, 900)
#: room labels in points: readable at the default panel size
LABEL_PT = 9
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
    if lvl.doors:
        ax.scatter([d.x_m for d in lvl.doors], [d.y_m for d in lvl.doors], marker="s", s=12,
                   color="tab:brown", zorder=1, label="doors")
    for region in lvl.regions:
        if region.label:
            x, y = region.anchor
            ax.text(x, y, region.label, fontsize=LABEL_PT, color="black", ha="center", va="center",
                    zorder=4, bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "alpha": 0.7,
                                    "edgecolor": "none"})
    if smap is not None:
        pois = [p for p in smap.pois if p.level == lvl.level]
        if pois:
            ax.scatter([p.x_m for p in pois], [p.y_m for p in pois], marker="P", s=40, color="teal",
                       zorder=1, label="points of interest")
        conns = [c for c in smap.connectors if lvl.level in c.levels]
        if conns:
            ax.scatter([c.x_m for c in conns], [c.y_m for c in conns], marker="s", s=60,
                       facecolors="none", edgecolors="teal", zorder=1, label="elevators and stairs")


def _draw_markers(ax: Any, review: SessionReview, level: int | None) -> None:
    """Alerts and utterances (hollow diamonds for guidance cut off) where they happened."""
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
                       zorder=6, label="utterances (finished)")
        if cut:
            ax.scatter([e.x_m for e in cut], [e.y_m for e in cut], marker="D", s=20,
                       facecolors="none", edgecolors="purple", zorder=6, label="cut off (not finished)")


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
                label="route" if i == 0 else ("new route (re-plan or re-route)" if i == 1 else None))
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
    _draw_markers(ax, review, level)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    status = "arrived" if review.arrived else "did not arrive"
    n_err = review.walking_errors
    on_level = f" (level {level})" if level is not None and len(levels_walked(review)) > 1 else ""
    time = f"{review.travel_time_s:.0f} s, " if review.travel_time_s is not None else ""
    grid = f"\npositions on a {GRID_M:g} m grid (redacted)" if review.redacted else ""
    ax.set_title(f"{review.name}{on_level}: {n_err} walking error{'' if n_err == 1 else 's'}, "
                 f"{time}{review.distance_m:.0f} m, {status}{grid}", fontsize=10)
    if ax.get_legend_handles_labels()[0]:  # a one-pose log has nothing to label
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.85,
                  borderaxespad=0.0)


def _figure(size_px: tuple[int, int], dpi: int) -> Any:
    import matplotlib

    matplotlib.use("Agg", force=True)
    from matplotlib.figure import Figure

    return Figure(figsize=(size_px[0] / dpi, size_px[1] / dpi), dpi=dpi)


def reviews_figure(reviews: Sequence[SessionReview], *, maps: Mapping[str, SemanticMap | None] | None = None,
                   size_px: tuple[int, int] | None = None, dpi: int = 100) -> Any:
    """The matplotlib figure of :func:`plot_reviews` (one panel per session and level walked)."""
    if not reviews:
        raise ValueError("no sessions to plot")
    shown = panels(reviews)
    cols, rows = _grid(len(shown))
    fig = _figure(size_px or default_size_px(len(shown)), dpi)
    axes = fig.subplots(rows, cols, squeeze=False)
    for i, ax in enumerate(axes.flat):
        if i < len(shown):
            review, level = shown[i]
            _draw_session(ax, review, (maps or {}).get(review.log), level)
        else:
            ax.set_axis_off()
    fig.tight_layout()
    return fig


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
    return _save_private(reviews_figure(reviews, maps=maps, size_px=size_px, dpi=dpi), out_path, dpi)


def _save_private(fig: Any, out_path: str | Path, dpi: int) -> Path:
    """Render to PNG and write it 0600 through a temp file (an existing file is replaced)."""
    from isana.io.safe_files import write_private_bytes

    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, format="png")
    out = Path(out_path)
    write_private_bytes(out, buf.getvalue())
    return out


_PROGRESS_PANELS = (
    ("walking_errors", "Walking errors", "errors"),
    ("travel_time_s", "Travel time (arrivals only)", "seconds"),
    ("time_off_course_s", "Time off course", "seconds"),
    ("help_requests", "Requests for help", "requests"),
)


def _progress_value(s: SessionReview, key: str) -> float | None:
    value = getattr(s, key)
    return None if value is None else float(value)


def _draw_progress_panel(ax: Any, sessions: Sequence[SessionReview], key: str, title: str, unit: str) -> None:
    xs = list(range(len(sessions)))
    arrived = [(x, _progress_value(s, key)) for x, s in zip(xs, sessions) if s.arrived]
    missed = [(x, _progress_value(s, key)) for x, s in zip(xs, sessions) if not s.arrived]
    shown = [(x, v) for x, v in arrived if v is not None]
    if shown:
        ax.plot([x for x, _ in shown], [v for _, v in shown], marker="o", markersize=8,
                color="tab:blue", linewidth=2, label="arrived")
    if key == "travel_time_s":
        if missed:  # no travel time: marked on the axis, never drawn as a time
            ax.scatter([x for x, _ in missed], [0.0] * len(missed), marker="x", s=90, color="red",
                       zorder=5, label="did not arrive (no travel time)")
    elif missed:
        ax.scatter([x for x, _ in missed], [v for _, v in missed], marker="x", s=90, color="red",
                   zorder=5, label="did not arrive")
    ax.set_title(title, fontsize=12)
    ax.set_ylabel(unit, fontsize=10)
    ax.set_xticks(xs)
    ax.set_xticklabels([f"{s.date}\n{s.name}" for s in sessions], fontsize=8, rotation=20, ha="right")
    ax.set_xlim(-0.5, len(sessions) - 0.5)
    values = [v for s in sessions if (v := _progress_value(s, key)) is not None]
    ax.set_ylim(0, max([1.0, *values]) * 1.15)
    if unit in ("errors", "requests"):  # counts: whole numbers on the axis
        from matplotlib.ticker import MaxNLocator

        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=9, framealpha=0.85)


def progress_figure(progress: Progress, *, size_px: tuple[int, int] | None = None, dpi: int = 100) -> Any:
    """The matplotlib figure of :func:`plot_progress`: four panels over the sessions' dates."""
    fig = _figure(size_px or PROGRESS_PX, dpi)
    axes = fig.subplots(2, 2, squeeze=False)
    for ax, (key, title, unit) in zip(axes.flat, _PROGRESS_PANELS):
        _draw_progress_panel(ax, progress.sessions, key, title, unit)
    n = len(progress.sessions)
    fig.suptitle(f"Progress of {progress.trainee}: {n} session{'' if n == 1 else 's'}, "
                 f"{progress.arrived} arrived", fontsize=14)
    fig.tight_layout()
    return fig


def plot_progress(progress: Progress, out_path: str | Path, *, size_px: tuple[int, int] | None = None,
                  dpi: int = 100) -> Path:
    """One trainee's walking errors, travel time, time off course and help requests over the
    sessions' dates (four panels), written as a PNG of exactly ``size_px`` (default 1200×900)."""
    return _save_private(progress_figure(progress, size_px=size_px, dpi=dpi), out_path, dpi)
