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


def parse_map(text: str, name: str = "map") -> np.ndarray:
    """The passable grid (True = free) of a ``.map`` file's text; InputFileError when malformed."""
    lines = text.splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip().lower() != "map":
        parts = lines[i].split()
        if len(parts) >= 2:
            header[parts[0].lower()] = parts[1]
        i += 1
    if i >= len(lines):
        raise InputFileError(f"{name}: no 'map' line; expected a MovingAI .map file "
                             "(type, height, width, map)")
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise InputFileError(f"{name}: missing or bad 'height'/'width' header lines") from None
    rows = lines[i + 1:i + 1 + height]
    if len(rows) < height:
        raise InputFileError(f"{name}: expected {height} map rows, found {len(rows)}")
    grid = np.zeros((height, width), dtype=bool)
    table = np.zeros(256, dtype=bool)
    for ch in PASSABLE:
        table[ord(ch)] = True
    for r, row in enumerate(rows):
        raw = row.rstrip("\r").encode("latin-1", "replace")
        if len(raw) < width:
            raise InputFileError(f"{name}:{i + 2 + r}: map row has {len(raw)} cells, expected {width}")
        grid[r] = table[np.frombuffer(raw[:width], dtype=np.uint8)]
    return grid


def parse_scen(text: str, name: str = "scen") -> list[Scenario]:
    """The scenarios of a ``.scen`` file's text, in order; InputFileError names a bad line."""
    out: list[Scenario] = []
    for lineno, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or (lineno == 1 and s.lower().startswith("version")):
            continue
        parts = s.split("\t") if "\t" in s else s.split()
        if len(parts) < 9:
            raise InputFileError(
                f"{name}:{lineno}: expected 9 fields (bucket map width height sx sy gx gy optimal), "
                f"found {len(parts)}"
            )
        try:
            bucket = int(parts[0])
            sx, sy, gx, gy = (int(p) for p in parts[4:8])
            opt = float(parts[8])
        except ValueError:
            raise InputFileError(f"{name}:{lineno}: start, goal and length must be numbers") from None
        out.append(Scenario((sy, sx), (gy, gx), opt, bucket))
    return out
