"""Edit a semantic map: points of interest and floor connectors (every edit validated).

Each function returns a new :class:`SemanticMap` and leaves its argument untouched; an edit
that would make the map wrong (a POI inside a wall, a connector on one level, a name used
twice) raises :class:`MapError` saying what is wrong and what to do instead.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable

from isana.errors import MapError
from isana.mapping.model import Connector, LevelMap, Poi, SemanticMap

__all__ = ["add_connector", "add_poi", "check_walkable_point", "remove_connector", "remove_poi"]

CONNECTOR_KINDS = ("elevator", "stairs")


def _norm(name: str) -> str:
    return " ".join(name.split()).casefold()


def _clean_name(name: str, what: str) -> str:
    clean = " ".join(str(name).split())
    if not clean:
        raise MapError(f"{what} name is empty; give it a name a user can say, e.g. 'Water fountain'")
    if len(clean) > 80:
        raise MapError(f"{what} name {clean[:20]!r}... is {len(clean)} characters long; keep it under 80")
    return clean


def _names_in_use(smap: SemanticMap) -> dict[str, str]:
    used: dict[str, str] = {}
    for lvl in smap.levels:
        for r in lvl.regions:
            if r.label:
                used.setdefault(_norm(r.label), f"{r.kind} {r.label!r} on level {lvl.level}")
    for p in smap.pois:
        used[_norm(p.name)] = f"point of interest {p.name!r} on level {p.level}"
    for c in smap.connectors:
        used[_norm(c.name)] = f"{c.kind} {c.name!r}"
    return used


def _level(smap: SemanticMap, level: int) -> LevelMap:
    try:
        return smap.level(level)
    except KeyError:
        have = ", ".join(str(n) for n in smap.level_numbers)
        raise MapError(
            f"level {level} is not in this map (levels: {have}); pass --level with one of them"
        ) from None


def check_walkable_point(lvl: LevelMap, x_m: float, y_m: float, what: str) -> None:
    """MapError unless (x, y) is a finite point on a free cell inside the building on ``lvl``."""
    if not (math.isfinite(x_m) and math.isfinite(y_m)):
        raise MapError(f"{what} at ({x_m}, {y_m}): coordinates must be finite numbers")
    row, col = lvl.cell_of(x_m, y_m)
    if not lvl.in_grid(row, col):
        rows, cols = lvl.shape
        x1 = lvl.origin_x_m + cols * lvl.resolution_m
        y1 = lvl.origin_y_m + rows * lvl.resolution_m
        raise MapError(
            f"{what} at ({x_m:g}, {y_m:g}) is off the map of level {lvl.level} "
            f"(x {lvl.origin_x_m:g}..{x1:g}, y {lvl.origin_y_m:g}..{y1:g} m)"
        )
    if lvl.walls[row, col]:
        raise MapError(
            f"{what} at ({x_m:g}, {y_m:g}) is inside a wall on level {lvl.level}; "
            "move it into a room or hallway"
        )
    if lvl.furniture[row, col]:
        raise MapError(
            f"{what} at ({x_m:g}, {y_m:g}) is on furniture on level {lvl.level}; "
            "put it where a person can stand"
        )
    if lvl.region_ids[row, col] < 0 and not lvl.doors_mask[row, col]:
        raise MapError(
            f"{what} at ({x_m:g}, {y_m:g}) is outside every room, hallway and area of level {lvl.level}"
        )


def add_poi(
    smap: SemanticMap, name: str, x_m: float, y_m: float, level: int | None = None, *, kind: str = "poi"
) -> SemanticMap:
    """The map with a new point of interest; ``level`` may be omitted on a one-level map."""
    clean = _clean_name(name, "point of interest")
    if level is None:
        if len(smap.levels) != 1:
            have = ", ".join(str(n) for n in smap.level_numbers)
            raise MapError(f"point of interest {clean!r}: this map has several levels ({have}); pass --level")
        level = smap.levels[0].level
    lvl = _level(smap, level)
    used = _names_in_use(smap)
    if _norm(clean) in used:
        raise MapError(
            f"point of interest {clean!r}: the name is already used by {used[_norm(clean)]}; choose another"
        )
    check_walkable_point(lvl, x_m, y_m, f"point of interest {clean!r}")
    poi = Poi(clean, round(float(x_m), 3), round(float(y_m), 3), int(level), kind or "poi")
    return dataclasses.replace(smap, pois=(*smap.pois, poi))


def remove_poi(smap: SemanticMap, name: str) -> SemanticMap:
    """The map without the named point of interest (matched without case)."""
    key = _norm(name)
    kept = tuple(p for p in smap.pois if _norm(p.name) != key)
    if len(kept) == len(smap.pois):
        have = ", ".join(repr(p.name) for p in smap.pois) or "none"
        raise MapError(f"no point of interest named {name!r} (points of interest: {have})")
    return dataclasses.replace(smap, pois=kept)


def add_connector(  # noqa: PLR0917 - the app calls it positionally, as documented
    smap: SemanticMap, kind: str, name: str, x_m: float, y_m: float, levels: Iterable[int]
) -> SemanticMap:
    """The map with a new elevator or stairs joining ``levels`` at (x, y) on each of them."""
    if kind not in CONNECTOR_KINDS:
        raise MapError(f"connector kind {kind!r}: expected one of {', '.join(CONNECTOR_KINDS)}")
    clean = _clean_name(name, kind)
    lv = sorted({int(v) for v in levels})
    if len(lv) < 2:
        raise MapError(
            f"{kind} {clean!r}: a connector joins at least two different levels (got {lv or 'none'})"
        )
    used = _names_in_use(smap)
    if _norm(clean) in {_norm(c.name) for c in smap.connectors} or (
        _norm(clean) in used and not used[_norm(clean)].startswith(("room", "hallway"))
    ):
        raise MapError(f"{kind} {clean!r}: the name is already used by {used[_norm(clean)]}; choose another")
    for number in lv:
        check_walkable_point(_level(smap, number), x_m, y_m, f"{kind} {clean!r}")
    conn = Connector(clean, kind, round(float(x_m), 3), round(float(y_m), 3), tuple(lv))  # type: ignore[arg-type]
    return dataclasses.replace(smap, connectors=(*smap.connectors, conn))


def remove_connector(smap: SemanticMap, name: str) -> SemanticMap:
    """The map without the named connector."""
    key = _norm(name)
    kept = tuple(c for c in smap.connectors if _norm(c.name) != key)
    if len(kept) == len(smap.connectors):
        have = ", ".join(repr(c.name) for c in smap.connectors) or "none"
        raise MapError(f"no connector named {name!r} (connectors: {have})")
    return dataclasses.replace(smap, connectors=kept)
