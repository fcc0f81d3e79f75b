"""Route-guidance wording: templates from ``voices/<language>/guidance.toml`` and the small
word-building helpers (distances in steps or feet, clock or left/right directions, floors).

The templates are read once per language (a static resource shipped with the program, like a
constant); nothing here touches the clock, devices or the terminal.
"""

from __future__ import annotations

import functools
import math
import tomllib
from dataclasses import dataclass
from typing import Any, Literal

from isana.errors import UsageError
from isana.resources import VOICES_DIR

__all__ = [
    "FEET_PER_M",
    "Phrasebook",
    "clock_hour",
    "leftright_band",
    "load_phrasebook",
]

FEET_PER_M = 1.0 / 0.3048
_VOICES = VOICES_DIR


@dataclass(frozen=True, slots=True, eq=False)
class Phrasebook:
    """The guidance templates of one language, with helpers that word numbers and angles."""

    language: str
    templates: dict[str, dict[str, Any]]

    def text(self, key: str, **values: object) -> str:
        """The template ``section.name`` filled with ``values``."""
        section, _, name = key.partition(".")
        try:
            template = self.templates[section][name]
        except KeyError:
            raise KeyError(f"voices/{self.language}/guidance.toml has no '{key}'") from None
        return str(template).format(**values)

    def distance(self, distance_m: float, units: Literal["steps", "feet"], step_m: float = 0.7) -> str:
        """A distance as spoken: whole steps or feet, rounded to 5 from 20 up; at least 1."""
        if units == "feet":
            n = distance_m * FEET_PER_M
            one, many = "units.foot_one", "units.feet"
        else:
            n = distance_m / step_m
            one, many = "units.step_one", "units.steps"
        count = max(1, round(n))
        if count >= 20:
            count = 5 * round(n / 5)
        return self.text(one) if count == 1 else self.text(many, n=count)

    def count(self, n: int, one: str, many: str, none: str | None = None) -> str:
        """``"1 waypoint"`` / ``"3 waypoints"`` from the templates ``one``/``many``."""
        if n == 0 and none is not None:
            return self.text(none)
        return self.text(one) if n == 1 else self.text(many, n=n)

    def floor(self, level: int) -> str:
        """A level as spoken: "the sixth floor", "the ground floor", "basement level 1"."""
        floors = self.templates.get("floors", {})
        if level == 0:
            return self.text("floors.ground")
        if level < 0:
            return self.text("floors.basement", n=-level)
        ordinals = floors.get("ordinal", [])
        if level < len(ordinals):
            return self.text("floors.ordinal_floor", ordinal=ordinals[level])
        return self.text("floors.numbered", n=level)

    def connector(self, kind: str, name: str | None = None) -> str:
        """"the elevator"; "the north stairs" for a name that holds the kind; else "the elevator, B"."""
        base = self.text(f"connectors.{kind}") if kind in self.templates.get("connectors", {}) else kind
        clean = (name or "").strip()
        if not clean or clean.lower() in {kind, base.lower(), base.lower().removeprefix("the ")}:
            return base
        if kind in clean.lower():  # "North stairs" -> "the north stairs", "Elevator A" -> "the elevator A"
            words = clean.split()
            if words[0].lower() == kind or words[0].lower() in base.lower().split():
                words[0] = words[0].lower()
            else:
                words[0] = words[0][:1].lower() + words[0][1:] if words[0][1:].islower() else words[0]
            return self.text("connectors.the_named", name=" ".join(words))
        return self.text("connectors.named", kind=base, name=clean)

    def direction(self, bearing_rad: float, style: Literal["clock", "leftright"]) -> str:
        """Where a bearing (positive = right of ahead) points: "3 o'clock" or "slightly right"."""
        if style == "clock":
            hour = clock_hour(bearing_rad)
            return self.text("clock.ahead") if hour == 12 else self.text("clock.hour", hour=hour)
        return self.text(f"leftright.{leftright_band(bearing_rad)}")

    def turn(self, bearing_rad: float, style: Literal["clock", "leftright"], *, soon: bool = False) -> str:
        """The turn toward a bearing: "Turn to 3 o'clock" / "turn slightly right"."""
        key = "soon" if soon else "turn"
        if style == "clock":
            return self.text(f"clock.{key}", hour=clock_hour(bearing_rad))
        return self.text(f"leftright.{key}", direction=self.text(f"leftright.{leftright_band(bearing_rad)}"))


def clock_hour(bearing_rad: float) -> int:
    """A bearing (positive = right of ahead) as a clock hour 1..12 (12 = ahead)."""
    hour = round(math.degrees(bearing_rad) / 30.0) % 12
    return 12 if hour == 0 else hour


def leftright_band(bearing_rad: float) -> str:
    """The left/right wording key for a bearing (positive = right)."""
    deg = math.degrees(math.atan2(math.sin(bearing_rad), math.cos(bearing_rad)))
    a = abs(deg)
    side = "right" if deg > 0 else "left"
    if a < 15.0:
        return "ahead"
    if a < 50.0:
        return f"slight_{side}"
    if a < 120.0:
        return side
    if a < 165.0:
        return f"sharp_{side}"
    return "around"


@functools.cache
def load_phrasebook(language: str = "en") -> Phrasebook:
    """The phrasebook of ``voices/<language>/guidance.toml`` (read once per language)."""
    path = _VOICES / language / "guidance.toml"
    if not path.is_file():
        have = sorted(p.name for p in _VOICES.iterdir() if (p / "guidance.toml").is_file()) \
            if _VOICES.is_dir() else []
        raise UsageError(f"{path}: no guidance wording for language {language!r}; "
                         f"available: {', '.join(have) or 'none'}")
    with path.open("rb") as fh:
        return Phrasebook(language, tomllib.load(fh))
