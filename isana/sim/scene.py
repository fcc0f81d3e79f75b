"""Scripted obstacles of a simulated walk: people walking along paths, chairs, boxes, head-level signs.

Every obstacle is a box with a vertical axis: a footprint ``width_m`` across its heading and
``length_m`` along it, from ``bottom_m`` to ``top_m`` above the floor, in the map frame. The file
format (JSON) is documented in ``docs/SOURCES.md``; :func:`scene_from_dict` validates it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from isana.errors import InputFileError
from isana.types import NS_PER_S

__all__ = ["KIND_DEFAULTS", "Scene", "SceneBox", "ScriptedObstacle", "scene_from_dict"]

Mode = Literal["bounce", "loop", "once"]

#: kind -> (width_m, length_m, bottom_m, top_m)
KIND_DEFAULTS: dict[str, tuple[float, float, float, float]] = {
    "person": (0.5, 0.3, 0.0, 1.7),
    "chair": (0.5, 0.5, 0.0, 0.9),
    "box": (0.6, 0.6, 0.0, 0.6),
    "sign": (0.8, 0.1, 1.2, 1.9),
}
_MODES = ("bounce", "loop", "once")
_KEYS = {
    "kind",
    "name",
    "at",
    "path",
    "speed_mps",
    "mode",
    "start_s",
    "yaw_deg",
    "width_m",
    "length_m",
    "height_m",
    "bottom_m",
    "top_m",
    "level",
}


@dataclass(frozen=True, slots=True)
class SceneBox:
    """Where one obstacle is at one instant (map frame); the truth tests and reviews compare with."""

    kind: str
    name: str
    x_m: float
    y_m: float
    yaw_rad: float
    width_m: float
    length_m: float
    bottom_m: float
    top_m: float
    level: int = 0

    @property
    def head_level(self) -> bool:
        """Nothing of it below 1.0 m and some of it below 2.0 m (CONTRACT's definition)."""
        return self.bottom_m >= 1.0 and self.bottom_m < 2.0

    def corners(self) -> list[tuple[float, float]]:
        """The four footprint corners in the map frame."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        hl, hw = self.length_m / 2, self.width_m / 2
        return [
            (self.x_m + a * c - b * s, self.y_m + a * s + b * c)
            for a, b in ((hl, hw), (hl, -hw), (-hl, -hw), (-hl, hw))
        ]


@dataclass(frozen=True, slots=True)
class ScriptedObstacle:
    """An obstacle standing still (one point) or moving along a path at a speed."""

    kind: str
    name: str
    path: tuple[tuple[float, float], ...]
    width_m: float
    length_m: float
    bottom_m: float
    top_m: float
    level: int = 0
    speed_mps: float = 0.0
    mode: Mode = "bounce"
    start_s: float = 0.0
    yaw_rad: float | None = None

    @property
    def moving(self) -> bool:
        """Whether it walks along its path."""
        return len(self.path) > 1 and self.speed_mps > 0

    def _legs(self) -> list[tuple[tuple[float, float], tuple[float, float], float]]:
        points = list(self.path)
        if self.mode == "loop" and points[0] != points[-1]:
            points.append(points[0])
        legs = []
        for a, b in itertools.pairwise(points):
            d = math.hypot(b[0] - a[0], b[1] - a[1])
            if d > 0:
                legs.append((a, b, d))
        return legs

    def box_at(self, t_s: float) -> SceneBox:
        """Its box at ``t_s`` seconds after the session start."""
        legs = self._legs() if self.moving else []
        if not legs:
            x, y = self.path[0]
            return self._box(x, y, self.yaw_rad if self.yaw_rad is not None else 0.0)
        total = sum(d for _, _, d in legs)
        s = max(0.0, t_s - self.start_s) * self.speed_mps
        backwards = False
        if self.mode == "loop":
            s %= total
        elif self.mode == "bounce":
            s %= 2 * total
            if s > total:
                s, backwards = 2 * total - s, True
        else:
            s = min(s, total)
        leg = len(legs) - 1
        for i, (_, _, d) in enumerate(legs):
            if s <= d:
                leg = i
                break
            s -= d
        a, b, d = legs[leg]
        s = min(s, d)
        w = s / d
        x, y = a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w
        yaw = math.atan2(b[1] - a[1], b[0] - a[0]) + (math.pi if backwards else 0.0)
        if self.yaw_rad is not None:
            yaw = self.yaw_rad
        return self._box(x, y, yaw)

    def _box(self, x_m: float, y_m: float, yaw_rad: float) -> SceneBox:
        """This obstacle's box placed at a point and heading."""
        return SceneBox(self.kind, self.name, x_m, y_m, yaw_rad, self.width_m, self.length_m,
                        self.bottom_m, self.top_m, self.level)


@dataclass(frozen=True, slots=True)
class Scene:
    """The scripted obstacles of one simulated session."""

    obstacles: tuple[ScriptedObstacle, ...] = ()
    name: str = ""

    def obstacles_at(
        self, stamp_ns: int, level: int | None = None, start_ns: int = 0
    ) -> tuple[SceneBox, ...]:
        """Every obstacle's box at ``stamp_ns`` (optionally only those on ``level``)."""
        t_s = (stamp_ns - start_ns) / NS_PER_S
        return tuple(o.box_at(t_s) for o in self.obstacles if level is None or o.level == level)


def _number(
    value: Any, where: str, what: str, *, positive: bool = False, minimum: float | None = None
) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputFileError(f"{where}: {what} must be a number, found {value!r}")
    if positive and value <= 0:
        raise InputFileError(f"{where}: {what} must be positive, found {value!r}")
    if minimum is not None and value < minimum:
        raise InputFileError(f"{where}: {what} must be at least {minimum}, found {value!r}")
    return float(value)


def _point(value: Any, where: str, what: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise InputFileError(f"{where}: {what} must be [x, y] in map metres, found {value!r}")
    return (_number(value[0], where, f"{what} x"), _number(value[1], where, f"{what} y"))


def _obstacle(item: Any, where: str, index: int) -> ScriptedObstacle:
    if not isinstance(item, Mapping):
        raise InputFileError(
            f'{where}: expected an object like {{"kind": "chair", "at": [x, y]}}, found {type(item).__name__}'
        )
    unknown = sorted(set(item) - _KEYS)
    if unknown:
        raise InputFileError(
            f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; allowed: {', '.join(sorted(_KEYS))}"
        )
    kind = item.get("kind")
    if not isinstance(kind, str) or kind not in KIND_DEFAULTS:
        raise InputFileError(f"{where}: kind {kind!r} is not one of {', '.join(KIND_DEFAULTS)}")
    width, length, bottom, top = KIND_DEFAULTS[kind]
    name = item.get("name", f"{kind} {index + 1}")
    if not isinstance(name, str) or not name.strip():
        raise InputFileError(f"{where}: name must be a non-empty string, found {name!r}")
    if ("at" in item) == ("path" in item):
        raise InputFileError(
            f'{where}: give exactly one of "at": [x, y] (standing) or "path": [[x, y], ...] (walking)'
        )
    if "at" in item:
        path: tuple[tuple[float, float], ...] = (_point(item["at"], where, "at"),)
    else:
        raw = item["path"]
        if not isinstance(raw, list) or not raw:
            raise InputFileError(f"{where}: path must be a non-empty list of [x, y] points")
        path = tuple(_point(p, where, f"path[{i}]") for i, p in enumerate(raw))
    width = _number(item.get("width_m", width), where, "width_m", positive=True)
    length = _number(item.get("length_m", length), where, "length_m", positive=True)
    bottom = _number(item.get("bottom_m", bottom), where, "bottom_m", minimum=0.0)
    if "height_m" in item and "top_m" in item:
        raise InputFileError(f"{where}: give height_m or top_m, not both")
    if "height_m" in item:
        top = bottom + _number(item["height_m"], where, "height_m", positive=True)
    else:
        top = _number(item.get("top_m", top), where, "top_m", positive=True)
    if top <= bottom:
        raise InputFileError(f"{where}: top_m {top} must be above bottom_m {bottom}")
    speed_default = 1.0 if kind == "person" and len(path) > 1 else 0.0
    speed = _number(item.get("speed_mps", speed_default), where, "speed_mps", minimum=0.0)
    mode = item.get("mode", "bounce")
    if mode not in _MODES:
        raise InputFileError(f"{where}: mode {mode!r} is not one of {', '.join(_MODES)}")
    start_s = _number(item.get("start_s", 0.0), where, "start_s", minimum=0.0)
    level = item.get("level", 0)
    if isinstance(level, bool) or not isinstance(level, int):
        raise InputFileError(f"{where}: level must be a whole number, found {level!r}")
    yaw = None
    if "yaw_deg" in item:
        yaw = math.radians(_number(item["yaw_deg"], where, "yaw_deg"))
    return ScriptedObstacle(
        kind=kind,
        name=name.strip(),
        path=path,
        width_m=width,
        length_m=length,
        bottom_m=bottom,
        top_m=top,
        level=level,
        speed_mps=speed,
        mode=mode,
        start_s=start_s,
        yaw_rad=yaw,
    )


def scene_from_dict(data: Any, source: str = "scene") -> Scene:
    """A scene from its JSON object ``{"obstacles": [...]}``; InputFileError names the bad entry."""
    if isinstance(data, Sequence) and not isinstance(data, (str, bytes)):
        data = {"obstacles": list(data)}
    if not isinstance(data, Mapping):
        raise InputFileError(
            f'{source}: expected a JSON object with an "obstacles" list, found {type(data).__name__}'
        )
    unknown = sorted(set(data) - {"obstacles", "name", "schema"})
    if unknown:
        raise InputFileError(
            f"{source}: unknown key(s) {', '.join(map(repr, unknown))}; expected "
            '"obstacles" (and optionally "name", "schema")'
        )
    schema = data.get("schema", 1)
    if schema != 1:
        raise InputFileError(f"{source}: schema {schema!r} is not supported; this version reads schema 1")
    items = data.get("obstacles", [])
    if not isinstance(items, list):
        raise InputFileError(f'{source}: "obstacles" must be a list, found {type(items).__name__}')
    obstacles = tuple(_obstacle(item, f"{source}: obstacles[{i}]", i) for i, item in enumerate(items))
    name = data.get("name", "")
    if not isinstance(name, str):
        raise InputFileError(f"{source}: name must be a string")
    return Scene(obstacles=obstacles, name=name)
