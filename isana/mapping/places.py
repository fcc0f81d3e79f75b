"""Named places of a map (rooms, labelled hallways, POIs, connectors) and resolving user text.

A room stands for its label's point, else its centroid (CONTRACT.md). Names are matched without
case, surrounding articles or a leading "room" ("Room 601", "the elevator"), and unknown names
raise :class:`PlanningError` listing the closest names.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass
from typing import Literal

from isana.errors import PlanningError
from isana.mapping.model import SemanticMap

__all__ = ["PlaceRef", "destinations", "normalize_place_name", "resolve_place"]

PlaceKind = Literal["room", "hallway", "poi", "elevator", "stairs", "point"]

_COORD_RE = re.compile(r"^\s*(-?\d+(?:\.\d+)?)\s*,\s*(-?\d+(?:\.\d+)?)\s*(?:,\s*(-?\d+)\s*)?$")
_PREFIX_RE = re.compile(r"^(?:the|a|an|room|rm\.?|to)\s+", re.IGNORECASE)


@dataclass(frozen=True, slots=True)
class PlaceRef:
    """A place a user can name, with the map point that stands for it."""

    name: str
    x_m: float
    y_m: float
    level: int
    kind: PlaceKind


def normalize_place_name(text: str) -> str:
    """Lower case, single spaces, no leading article or "room": ``"The Room 601"`` -> ``"601"``."""
    s = " ".join(text.strip().lower().split())
    previous = None
    while previous != s:
        previous = s
        s = _PREFIX_RE.sub("", s)
    return s


def _connector_rooms(smap: SemanticMap) -> set[tuple[int, int]]:
    """(level, region id) of the rooms an elevator or stairs stands in (its shaft or stairwell)."""
    out: set[tuple[int, int]] = set()
    for conn in smap.connectors:
        for lvl in smap.levels:
            if lvl.level in conn.levels:
                region = lvl.region_at(conn.x_m, conn.y_m)
                if region is not None and region.kind == "room":
                    out.add((lvl.level, region.region_id))
    return out


def destinations(smap: SemanticMap, *, every_name: bool = False) -> list[PlaceRef]:
    """Every named place, level by level: rooms, labelled hallways, POIs, then connectors.

    A connector is listed once, at its lowest level; the rooms it stands in ("Elevator 1", the
    stairwell) are that connector, so they are left out, unless ``every_name`` (for resolving
    what a user types, where every label on the plan is a name).
    """
    places: list[PlaceRef] = []
    shafts = set() if every_name else _connector_rooms(smap)
    for lvl in smap.levels:
        for region in lvl.regions:
            if (lvl.level, region.region_id) in shafts:
                continue
            if region.kind in ("room", "hallway") and region.label:
                x, y = region.anchor
                places.append(PlaceRef(region.label, x, y, lvl.level, region.kind))
    for poi in smap.pois:
        places.append(PlaceRef(poi.name, poi.x_m, poi.y_m, poi.level, "poi"))
    for conn in smap.connectors:
        levels = sorted(conn.levels) or list(smap.level_numbers[:1])
        places.append(PlaceRef(conn.name, conn.x_m, conn.y_m, levels[0], conn.kind))
    return places


def resolve_place(smap: SemanticMap, text: str, *, level: int | None = None) -> PlaceRef:
    """The place a user's text names: a place name or ``x,y[,level]`` in map metres.

    ``level`` chooses among same-named places on several levels (and the level of a bare
    ``x,y``); without it the first match in :func:`destinations` order wins.
    """
    match = _COORD_RE.match(text)
    if match:
        x, y = float(match.group(1)), float(match.group(2))
        if match.group(3) is not None:
            lvl = int(match.group(3))
        elif level is not None:
            lvl = level
        elif smap.levels:
            lvl = smap.levels[0].level
        else:
            raise PlanningError(f"place {text!r}: the map has no levels")
        if lvl not in smap.level_numbers:
            raise PlanningError(
                f"place {text!r}: level {lvl} is not in the map "
                f"(levels: {', '.join(map(str, smap.level_numbers))})"
            )
        if not (math.isfinite(x) and math.isfinite(y)):
            raise PlanningError(f"place {text!r}: coordinates must be finite")
        return PlaceRef(f"{x:g},{y:g}", x, y, lvl, "point")
    wanted = normalize_place_name(text)
    if not wanted:
        raise PlanningError(
            "empty place name; give a room, point of interest or connector name, or x,y[,level]"
        )
    places = destinations(smap, every_name=True)
    hits = [p for p in places if normalize_place_name(p.name) == wanted]
    if hits:
        if level is not None:
            same_level = [p for p in hits if p.level == level]
            if same_level:
                return same_level[0]
            for p in hits:  # a connector serves every level it joins
                conn = next((c for c in smap.connectors if c.name == p.name), None)
                if conn is not None and level in conn.levels:
                    return PlaceRef(p.name, p.x_m, p.y_m, level, p.kind)
        return hits[0]
    names = sorted({p.name for p in places})
    close = difflib.get_close_matches(wanted, [normalize_place_name(n) for n in names], n=3, cutoff=0.5)
    by_norm = {normalize_place_name(n): n for n in names}
    if close:
        hint = "did you mean " + ", ".join(repr(by_norm[c]) for c in close) + "?"
    elif names:
        shown = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
        hint = f"known places: {shown}"
    else:
        hint = "the map has no named places; add one with 'isana map poi add'"
    raise PlanningError(f"unknown place {text!r}; {hint}")
