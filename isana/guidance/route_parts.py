"""The pieces of a route the guide words: its parts per floor, the connector between them,
leg lengths and turn angles, and small wording helpers (pure functions)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from isana.guidance.phrases import Phrasebook
from isana.mapping.model import Connector, SemanticMap
from isana.types import Route, Waypoint

__all__ = ["Part", "capital", "find_connector", "leg_len", "place_words", "placeholder", "split",
           "turn_at", "way"]


@dataclass(frozen=True, slots=True)
class Part:
    """The waypoints of one level (indices into the route) and the connector ridden after it."""

    level: int
    indices: tuple[int, ...]
    connector: Connector | None
    length_m: float


def split(route: Route, smap: SemanticMap | None) -> tuple[Part, ...]:
    wps = route.waypoints
    parts: list[Part] = []
    start = 0
    for i in range(1, len(wps) + 1):
        if i == len(wps) or wps[i].level != wps[i - 1].level:
            idx = tuple(range(start, i))
            conn = None
            if i < len(wps):
                conn = find_connector(smap, wps[i - 1], wps[i])
            length = sum(leg_len(wps, j) for j in idx[:-1])
            parts.append(Part(wps[start].level, idx, conn, length))
            start = i
    return tuple(parts)


def find_connector(smap: SemanticMap | None, a: Waypoint, b: Waypoint) -> Connector | None:
    if smap is None:
        return None
    best, best_d = None, math.inf
    for c in smap.connectors:
        if a.level in c.levels and b.level in c.levels:
            d = math.hypot(c.x_m - a.x_m, c.y_m - a.y_m)
            if d < best_d:
                best, best_d = c, d
    return best if best_d < 3.0 else None


def placeholder(a: Waypoint, b: Waypoint) -> Connector:
    return Connector("", "elevator", a.x_m, a.y_m, (a.level, b.level))


def leg_len(wps: Sequence[Waypoint], i: int) -> float:
    if i < 0 or i + 1 >= len(wps):
        return 0.0
    a, b = wps[i], wps[i + 1]
    if a.level != b.level:
        return 0.0
    return math.hypot(b.x_m - a.x_m, b.y_m - a.y_m)


def turn_at(a: Waypoint, b: Waypoint, c: Waypoint) -> float:
    """Signed heading change at ``b`` (positive = left)."""
    h1 = math.atan2(b.y_m - a.y_m, b.x_m - a.x_m)
    h2 = math.atan2(c.y_m - b.y_m, c.x_m - b.x_m)
    return (h2 - h1 + math.pi) % (2 * math.pi) - math.pi


def place_words(words: Phrasebook, label: str) -> str:
    """A place label as spoken: bare numbers become "room 601", other labels stay as they are."""
    text = label.strip()
    if text.isdigit():
        return words.text("route.room_number", label=text)
    return text


def way(words: Phrasebook, from_level: int, to_level: int) -> str:
    return words.text("connectors.up" if to_level > from_level else "connectors.down")


def capital(text: str) -> str:
    return text[:1].upper() + text[1:]
