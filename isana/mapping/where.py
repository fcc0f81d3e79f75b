"""Which region holds a point (``isana map where``): instructors check a map against the plan.

A point is in a room, hallway or unknown area (with its label and area), on furniture inside
one, on a wall, or outside every region. Points may be given in the map frame or in a source
drawing's own coordinates (times its unit), before any move made to align floors.
"""

from __future__ import annotations

from dataclasses import dataclass

from isana.errors import MapError
from isana.mapping.model import LevelMap, SemanticMap

__all__ = ["Where", "locate", "source_offset", "source_transform"]


@dataclass(frozen=True, slots=True)
class Where:
    """What lies at one point of one level (the ``map where --json`` object)."""

    level: int
    kind: str  # room | hallway | unknown | wall | furniture | outside
    label: str | None
    area_m2: float | None
    region: int | None

    def to_json(self) -> dict[str, object]:
        """The contract's keys."""
        return {
            "level": self.level,
            "kind": self.kind,
            "label": self.label,
            "area_m2": self.area_m2,
            "region": self.region,
        }


def source_offset(smap: SemanticMap, level: int) -> tuple[float, float]:
    """How far a level's drawing was moved (metres) to align it with the other floors."""
    return source_transform(smap, level)[0]


def source_transform(smap: SemanticMap, level: int) -> tuple[tuple[float, float], float, bool]:
    """(offset_m, rotation_deg, mirrored) of a level's drawing: ``map = R · drawing + offset``."""
    sources = smap.meta.get("sources", [])
    for src in sources if isinstance(sources, list) else []:
        if isinstance(src, dict) and src.get("level") == level:
            off = src.get("offset_m") or (0.0, 0.0)
            try:
                offset = (float(off[0]), float(off[1]))
                turn = float(src.get("rotation_deg") or 0.0)
            except (TypeError, ValueError, IndexError):
                return (0.0, 0.0), 0.0, False
            return offset, turn, bool(src.get("mirrored", False))
    return (0.0, 0.0), 0.0, False


def _to_map(smap: SemanticMap, level: int, x: float, y: float) -> tuple[float, float]:
    """A point of a level's drawing (metres) in the map frame."""
    from isana.mapping.floor_match import Rigid

    (dx, dy), turn, mirrored = source_transform(smap, level)
    return Rigid(turn, dx, dy, mirrored).apply_xy(x, y)


def _at(lvl: LevelMap, x: float, y: float) -> Where:
    r, c = lvl.cell_of(x, y)
    if not lvl.in_grid(r, c):
        return Where(lvl.level, "outside", None, None, None)
    rid = int(lvl.region_ids[r, c])
    if rid >= 0:
        reg = lvl.regions[rid]
        kind = "furniture" if bool(lvl.furniture[r, c]) else reg.kind
        return Where(lvl.level, kind, reg.label, round(reg.area_m2, 2), rid)
    if bool(lvl.walls[r, c]) or (rid == -1 and _next_to_region(lvl, r, c)):
        return Where(lvl.level, "wall", None, None, None)
    return Where(lvl.level, "outside", None, None, None)


def _next_to_region(lvl: LevelMap, r: int, c: int) -> bool:
    """A barrier cell (a wall's line) with regions around it, not the open outside."""
    rows, cols = lvl.shape
    window = lvl.region_ids[max(r - 1, 0) : min(r + 2, rows), max(c - 1, 0) : min(c + 2, cols)]
    return bool((window >= 0).any())


def locate(
    smap: SemanticMap, x: float, y: float, level: int | None = None, *, drawing: bool = False
) -> Where:
    """What lies at (x, y): map metres, or with ``drawing`` the source drawing's own metres.

    Without ``level`` the level whose drawing holds the point is used (the first level whose
    regions hold it, else the only level). MapError on an unknown level.
    """
    numbers = [lv.level for lv in smap.levels]
    if level is not None and level not in numbers:
        raise MapError(f"--level {level}: the map has levels {', '.join(map(str, numbers))}")
    candidates = [lv for lv in smap.levels if level is None or lv.level == level]
    results = []
    for lvl in candidates:
        mx, my = _to_map(smap, lvl.level, x, y) if drawing else (x, y)
        results.append(_at(lvl, mx, my))
    for w in results:
        if w.region is not None:
            return w
    for w in results:
        if w.kind == "wall":
            return w
    return results[0]
