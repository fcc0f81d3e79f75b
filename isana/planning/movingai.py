"""MovingAI grid benchmark formats (``.map`` and ``.scen``), parsed from text.

``.map``: a header (``type octile``, ``height H``, ``width W``, ``map``) then H rows of W
characters; ``.``, ``G`` and ``S`` are passable, everything else is blocked. ``.scen``:
``version 1`` then tab-separated ``bucket map width height sx sy gx gy optimal_length``,
x = column, y = row counted from the first map row.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from isana.errors import InputFileError

__all__ = ["PASSABLE", "Scenario", "parse_map", "parse_scen"]

PASSABLE = frozenset(".GS")


@dataclass(frozen=True, slots=True)
class Scenario:
    """One scenario line: start and goal cells (row, col) and the published optimum."""

    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float
    bucket: int = 0
    map_shape: tuple[int, int] | None = None  #: (height, width) the line says its map has


def _header(lines: list[str], name: str) -> tuple[int, int, int]:
    """(height, width, index of the 'map' line) from a .map header; InputFileError when bad."""
    from isana.io.limits import LIMITS

    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip().lower() != "map":
        parts = lines[i].split()
        if len(parts) >= 2:
            header[parts[0].lower()] = parts[1]
        elif parts:
            raise InputFileError(f"{name}:{i + 1}: no 'map' line before {lines[i][:40]!r}; expected "
                                 "a MovingAI .map file (type, height, width, map)")
        i += 1
        if i > 16:
            break
    if i >= len(lines) or lines[i].strip().lower() != "map":
        raise InputFileError(f"{name}: no 'map' line; expected a MovingAI .map file "
                             "(type, height, width, map)")
    kind = header.get("type", "").lower()
    if kind != "octile":
        raise InputFileError(f"{name}: map type {kind or 'missing'!r}; expected 'type octile' "
                             "(a MovingAI grid map)")
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise InputFileError(f"{name}: missing or bad 'height'/'width' header lines") from None
    side = LIMITS.grid_side_max
    if not (0 < height <= side and 0 < width <= side) or height * width > LIMITS.grid_cells_max:
        raise InputFileError(f"{name}: a {width}×{height} grid is out of range (each side 1 to "
                             f"{side:,}, at most {LIMITS.grid_cells_max:,} cells)")
    return height, width, i


def parse_map(text: str, name: str = "map") -> np.ndarray:
    """The passable grid (True = free) of a ``.map`` file's text; InputFileError when malformed."""
    lines = text.splitlines()
    height, width, i = _header(lines, name)
    rows = lines[i + 1:i + 1 + height]
    if len(rows) < height:
        raise InputFileError(f"{name}: expected {height} map rows, found {len(rows)}")
    extra = [r for r in lines[i + 1 + height:] if r.strip()]
    if extra:
        raise InputFileError(f"{name}:{i + 2 + height}: {len(extra)} more rows than the header's "
                             f"height {height}")
    grid = np.zeros((height, width), dtype=bool)
    table = np.zeros(256, dtype=bool)
    for ch in PASSABLE:
        table[ord(ch)] = True
    for r, row in enumerate(rows):
        raw = row.rstrip("\r").encode("latin-1", "replace")
        if len(raw) != width:
            raise InputFileError(f"{name}:{i + 2 + r}: map row has {len(raw)} cells, expected {width}")
        grid[r] = table[np.frombuffer(raw, dtype=np.uint8)]
    return grid


def parse_scen(text: str, name: str = "scen") -> list[Scenario]:
    """The scenarios of a ``.scen`` file's text, in order; InputFileError names a bad line."""
    out: list[Scenario] = []
    lines = text.splitlines()
    first = lines[0].split() if lines else []
    if len(first) != 2 or first[0].lower() != "version" or first[1] not in ("1", "1.0"):
        raise InputFileError(f"{name}:1: expected 'version 1' as the first line of a MovingAI "
                             f".scen file, found {(lines[0] if lines else '')[:40]!r}")
    for lineno, line in enumerate(lines[1:], 2):
        s = line.strip()
        if not s:
            continue
        parts = s.split("\t") if "\t" in s else s.split()
        if len(parts) < 9:
            raise InputFileError(
                f"{name}:{lineno}: expected 9 fields (bucket map width height sx sy gx gy optimal), "
                f"found {len(parts)}"
            )
        try:
            bucket = int(parts[0])
            map_w, map_h, sx, sy, gx, gy = (int(p) for p in parts[2:8])
            opt = float(parts[8])
        except ValueError:
            raise InputFileError(f"{name}:{lineno}: map size, start, goal and length must be "
                                 "numbers") from None
        out.append(Scenario((sy, sx), (gy, gx), opt, bucket, (map_h, map_w)))
    return out
