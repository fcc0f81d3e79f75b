"""Draw a semantic map's layers as a PNG an instructor can read (returns bytes; writes nothing).

Rooms get soft distinct colours with their label, area and door count; hallways are blue,
unknown areas red-hatched; walls black, furniture grey, doors green bars; POIs are stars and
connectors squares (elevator) or triangles (stairs). Axes are in metres with a legend.
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from isana.errors import MapError
from isana.mapping.model import LevelMap, Region, SemanticMap

__all__ = ["FONT_CHAIN", "font_families", "render_level_rgb", "render_map_png"]

_ROOM_COLOURS = np.array(
    [
        (0.99, 0.85, 0.70),
        (0.80, 0.92, 0.77),
        (0.87, 0.80, 0.93),
        (1.00, 0.95, 0.68),
        (0.80, 0.89, 0.95),
        (0.98, 0.78, 0.85),
        (0.85, 0.93, 0.88),
        (0.93, 0.88, 0.78),
        (0.78, 0.85, 0.93),
        (0.95, 0.85, 0.95),
    ]
)
_HALLWAY = (0.62, 0.76, 0.93)
_UNKNOWN = (0.96, 0.70, 0.68)
_OUTSIDE = (1.0, 1.0, 1.0)


def render_level_rgb(lvl: LevelMap) -> np.ndarray:
    """The level's layers as an RGB float image (rows flipped so north is up)."""
    rows, cols = lvl.shape
    img = np.empty((rows, cols, 3), dtype=np.float32)
    img[:] = _OUTSIDE
    rid = np.asarray(lvl.region_ids)
    for r in lvl.regions:
        m = rid == r.region_id
        if r.kind == "room":
            img[m] = _ROOM_COLOURS[r.region_id % len(_ROOM_COLOURS)]
        elif r.kind == "hallway":
            img[m] = _HALLWAY
        else:
            img[m] = _UNKNOWN
    img[np.asarray(lvl.furniture)] = (0.55, 0.55, 0.55)
    img[np.asarray(lvl.doors_mask)] = (0.10, 0.65, 0.20)
    img[np.asarray(lvl.walls)] = (0.05, 0.05, 0.05)
    return img[::-1]


def _text_point(lvl: LevelMap, r: Region) -> tuple[float, float]:
    """Where to write a region's name: its anchor when that lies in it, else its cell nearest the
    centroid (a hallway loop's centroid lies in the core it runs around)."""
    x, y = r.anchor
    row, col = lvl.cell_of(x, y)
    if lvl.in_grid(row, col) and lvl.region_ids[row, col] == r.region_id:
        return x, y
    cells = np.argwhere(np.asarray(lvl.region_ids) == r.region_id)
    if len(cells) == 0:
        return x, y
    cr, cc = lvl.cell_of(r.centroid_x_m, r.centroid_y_m)
    k = int(np.argmin((cells[:, 0] - cr) ** 2 + (cells[:, 1] - cc) ** 2))
    return lvl.centre_of(int(cells[k, 0]), int(cells[k, 1]))


#: font families tried glyph by glyph: Latin, Greek and Cyrillic first, then CJK (fonts-wqy-zenhei,
#: installed by scripts/setup.sh; Noto CJK if present), then wide-coverage fallbacks
FONT_CHAIN = (
    "DejaVu Sans",
    "WenQuanYi Zen Hei",
    "Noto Sans CJK SC",
    "Noto Sans CJK JP",
    "Noto Sans",
    "Noto Sans Arabic",
    "Noto Sans Devanagari",
    "FreeSans",
    "Unifont",
)


def font_families() -> list[str]:
    """The installed families of FONT_CHAIN, in order (matplotlib falls back along the list).

    Matplotlib's font cache may predate a font package installed later (fonts-wqy-zenhei by
    scripts/setup.sh); system fonts it does not know are added to it once.
    """
    from matplotlib import font_manager

    fm = font_manager.fontManager
    have = {f.name for f in fm.ttflist}
    if not _FONTS_SCANNED and not set(FONT_CHAIN[:2]) <= have:
        _FONTS_SCANNED.append(True)
        known = {f.fname for f in fm.ttflist}
        for path in font_manager.findSystemFonts():
            if path not in known:
                try:
                    fm.addfont(path)
                except (OSError, RuntimeError, ValueError):  # an unreadable font file: skip it
                    continue
        have = {f.name for f in fm.ttflist}
    chain = [f for f in FONT_CHAIN if f in have]
    return chain or ["sans-serif"]


_FONTS_SCANNED: list[bool] = []


def render_map_png(smap: SemanticMap, level: int | None = None, dpi: int = 110) -> bytes:
    """PNG bytes of one level, or of every level side by side.

    Labels in any script are drawn through a font fallback chain (:data:`FONT_CHAIN`); a glyph
    no installed font has is drawn as a box rather than failing the render.
    """
    import logging
    import warnings

    import matplotlib

    fm_log = logging.getLogger("matplotlib.font_manager")
    old_level = fm_log.level
    fm_log.setLevel(logging.ERROR)  # "findfont: ... now using 500" is not the user's concern
    try:
        with matplotlib.rc_context({"font.family": font_families()}), warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=r"Glyph .* missing from", category=UserWarning)
            warnings.filterwarnings("ignore", message=r"Matplotlib currently does not", category=UserWarning)
            return _render(smap, level, dpi)
    finally:
        fm_log.setLevel(old_level)


def _render(smap: SemanticMap, level: int | None, dpi: int) -> bytes:
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if level is not None:
        try:
            levels = [smap.level(level)]
        except KeyError:
            have = ", ".join(str(n) for n in smap.level_numbers)
            raise MapError(f"level {level} is not in this map (levels: {have})") from None
    else:
        levels = list(smap.levels)
    if not 30 <= dpi <= 600:
        raise MapError(f"--dpi {dpi}: expected 30 to 600")
    n = len(levels)
    lw = levels[0]
    aspect = lw.shape[0] / max(lw.shape[1], 1)
    width_in = 9.0
    fig = Figure(figsize=(width_in * n, width_in * aspect + 1.6), dpi=dpi)
    for k, lvl in enumerate(levels):
        _draw_level(fig.add_subplot(1, n, k + 1), smap, lvl)
    handles = [
        Patch(color=_ROOM_COLOURS[0], label="room"),
        Patch(color=_HALLWAY, label="hallway"),
        Patch(color=_UNKNOWN, label="unknown area"),
        Patch(color=(0.05, 0.05, 0.05), label="wall"),
        Patch(color=(0.10, 0.65, 0.20), label="door"),
        Patch(color=(0.55, 0.55, 0.55), label="furniture"),
        Line2D(
            [],
            [],
            marker="*",
            color="#d4a000",
            linestyle="",
            markeredgecolor="black",
            label="point of interest",
        ),
        Line2D([], [], marker="s", color="#7b2cbf", linestyle="", markeredgecolor="black", label="elevator"),
        Line2D([], [], marker="^", color="#7b2cbf", linestyle="", markeredgecolor="black", label="stairs"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=9, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _draw_level(ax: Any, smap: SemanticMap, lvl: LevelMap) -> None:
    """One level's grid, region labels, POIs and connectors on one axes."""
    rows, cols = lvl.shape
    x0, y0 = lvl.origin_x_m, lvl.origin_y_m
    x1, y1 = x0 + cols * lvl.resolution_m, y0 + rows * lvl.resolution_m
    ax.imshow(render_level_rgb(lvl), extent=(x0, x1, y0, y1), interpolation="nearest")
    for r in lvl.regions:
        x, y = _text_point(lvl, r)
        if r.kind == "room":
            text = f"{r.label}\n{r.area_m2:.0f} m², {len(r.door_ids)} d"
            ax.text(x, y, text, ha="center", va="center", fontsize=6.5, color="#202020")
        elif r.kind == "hallway":
            name = r.label or "hallway"
            ax.text(
                x,
                y,
                f"{name}\n{len(r.door_ids)} doors",
                ha="center",
                va="center",
                fontsize=7,
                color="#0b2f6b",
                style="italic",
            )
        else:
            ax.text(x, y, "?", ha="center", va="center", fontsize=7, color="#8b1a1a")
    for p in smap.pois:
        if p.level == lvl.level:
            ax.plot(p.x_m, p.y_m, marker="*", markersize=11, color="#d4a000", markeredgecolor="black")
            ax.annotate(p.name, (p.x_m, p.y_m), xytext=(5, 5), textcoords="offset points", fontsize=7)
    for c in smap.connectors:
        if lvl.level in c.levels:
            mk = "s" if c.kind == "elevator" else "^"
            ax.plot(c.x_m, c.y_m, marker=mk, markersize=10, color="#7b2cbf", markeredgecolor="black")
            others = ",".join(str(v) for v in c.levels if v != lvl.level)
            ax.annotate(
                f"{c.name} (to {others})",
                (c.x_m, c.y_m),
                xytext=(6, -10),
                textcoords="offset points",
                fontsize=7,
                color="#4a148c",
            )
    title = f"Level {lvl.level}" + (f" — {smap.name}" if smap.name else "")
    ax.set_title(
        f"{title}\n{len(lvl.rooms)} rooms, {len(lvl.hallways)} hallways, "
        f"{len(lvl.unknown_areas)} unknown, "
        f"{len(lvl.doors)} doors",
        fontsize=10,
    )
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    ax.tick_params(labelsize=7)
