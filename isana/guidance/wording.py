"""One wording module: phrases, distances, directions and clock hours from the user's settings.

Every sentence the engine speaks is built here or from templates loaded here: the wording files
``voices/<language>/system.toml`` (the navigator's sentences) and ``guidance.toml`` (route words,
units, directions) are read through one loader, :func:`load_wording`. :class:`Wording` binds a
language, units (steps, feet, metres; a step length) and a direction style (clock "at 2 o'clock"
or left/right "on your right"), so alerts, answers and guidance agree. Nothing here touches the
clock, devices or the terminal; the files are static resources read once per language.
"""

from __future__ import annotations

import functools
import math
import tomllib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from isana.errors import UsageError
from isana.geometry import bearing_to_clock
from isana.resources import VOICES_DIR
from isana.types import Announcement, Priority

if TYPE_CHECKING:
    from isana.types import Obstacle

__all__ = [
    "FEET_PER_M",
    "DirectionStyle",
    "Phrasebook",
    "Units",
    "Wording",
    "clock_hour",
    "leftright_band",
    "load_phrasebook",
    "load_wording",
    "phrase",
    "phrase_list",
    "say",
    "where_band",
]

FEET_PER_M = 1.0 / 0.3048
Units = Literal["steps", "feet", "metres"]
DirectionStyle = Literal["clock", "leftright"]

#: the one clock-direction function: a bearing (positive = right of ahead) as an hour 1..12
clock_hour = bearing_to_clock


@functools.cache
def load_wording(language: str, name: str) -> dict[str, Any]:
    """The wording file ``voices/<language>/<name>.toml`` (read once; the one phrase loader)."""
    path = VOICES_DIR / language / f"{name}.toml"
    if not path.is_file():
        have = sorted(p.name for p in VOICES_DIR.iterdir() if (p / f"{name}.toml").is_file()) \
            if VOICES_DIR.is_dir() else []
        raise UsageError(f"{path}: no {name} wording for language {language!r}; "
                         f"available: {', '.join(have) or 'none'}")
    with path.open("rb") as fh:
        return tomllib.load(fh)


def _entry(language: str, name: str, key: str) -> Any:
    section, _, item = key.partition(".")
    try:
        return load_wording(language, name)[section][item]
    except KeyError:
        raise KeyError(f"voices/{language}/{name}.toml has no '{key}'") from None


def phrase(key: str, language: str = "en", **values: object) -> str:
    """The template ``section.name`` of ``voices/<language>/system.toml`` filled with values."""
    template = _entry(language, "system", key)
    if not isinstance(template, str):
        raise TypeError(f"phrase {key!r} is not a sentence")
    return template.format(**values)


def phrase_list(key: str, language: str = "en") -> list[str]:
    """A list-valued entry of ``system.toml`` (e.g. the verbosity names)."""
    return [str(v) for v in _entry(language, "system", key)]


def say(text: str, priority: Priority, stamp_ns: int, key: str | None = None,
        ttl_s: float | None = None) -> Announcement:
    """An announcement (a one-line constructor keeps the call sites readable)."""
    return Announcement(text=text, priority=priority, key=key, ttl_s=ttl_s, stamp_ns=stamp_ns)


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


def where_band(bearing_rad: float) -> str:
    """The left/right wording key for where a thing is (positive = right): wider bands than a
    turn's, since "slightly right" says how far to turn, "on your right" where something stands."""
    deg = math.degrees(math.atan2(math.sin(bearing_rad), math.cos(bearing_rad)))
    a = abs(deg)
    side = "right" if deg > 0 else "left"
    if a < 15.0:
        return "ahead"
    if a < 120.0:
        return side
    if a < 165.0:
        return f"sharp_{side}"
    return "around"


def spoken_count(distance_m: float, units: Units, step_m: float = 0.7) -> float:
    """How many steps, feet (whole, rounded to 5 from 20 up, at least 1) or metres a distance is."""
    if units == "metres":
        return round(distance_m, 1) if distance_m < 10 else float(round(distance_m))
    n = distance_m * FEET_PER_M if units == "feet" else distance_m / step_m
    count = max(1, round(n))
    return 5 * round(n / 5) if count >= 20 else count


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

    def distance(self, distance_m: float, units: Units, step_m: float = 0.7) -> str:
        """A distance as spoken: whole steps or feet, rounded to 5 from 20 up; metres to 0.1."""
        count = spoken_count(distance_m, units, step_m)
        one, many = {"feet": ("units.foot_one", "units.feet"),
                     "metres": ("units.metre_one", "units.metres")}.get(
                         units, ("units.step_one", "units.steps"))
        return self.text(one) if count == 1 else self.text(many, n=f"{count:g}")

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

    def direction(self, bearing_rad: float, style: DirectionStyle) -> str:
        """Where a bearing (positive = right of ahead) points: "3 o'clock" or "slightly right"."""
        if style == "clock":
            hour = clock_hour(bearing_rad)
            return self.text("clock.ahead") if hour == 12 else self.text("clock.hour", hour=hour)
        return self.text(f"leftright.{leftright_band(bearing_rad)}")

    def where(self, bearing_rad: float, style: DirectionStyle) -> str:
        """Where a thing is, after its name: "at 3 o'clock", "on your right", "straight ahead"."""
        if style == "clock":
            hour = clock_hour(bearing_rad)
            return self.text("where.ahead") if hour == 12 else self.text("where.clock", hour=hour)
        return self.text(f"where.{where_band(bearing_rad)}")

    def turn(self, bearing_rad: float, style: DirectionStyle, *, soon: bool = False) -> str:
        """The turn toward a bearing: "Turn to 3 o'clock" / "turn slightly right"."""
        key = "soon" if soon else "turn"
        if style == "clock":
            return self.text(f"clock.{key}", hour=clock_hour(bearing_rad))
        return self.text(f"leftright.{key}", direction=self.text(f"leftright.{leftright_band(bearing_rad)}"))


def load_phrasebook(language: str = "en") -> Phrasebook:
    """The phrasebook of ``voices/<language>/guidance.toml`` (read once per language)."""
    return Phrasebook(language, load_wording(language, "guidance"))


@dataclass(frozen=True, slots=True)
class Wording:
    """The user's wording settings bound to the phrase files: every spoken distance and direction."""

    language: str = "en"
    units: Units = "steps"
    step_m: float = 0.7
    direction_style: DirectionStyle = "clock"

    def __post_init__(self) -> None:
        if self.units not in ("steps", "feet", "metres"):
            raise ValueError(f"units {self.units!r}: expected 'steps', 'feet' or 'metres'")
        if self.direction_style not in ("clock", "leftright"):
            raise ValueError(f"direction style {self.direction_style!r}: expected 'clock' or 'leftright'")
        if not self.step_m > 0:
            raise ValueError(f"step length {self.step_m} m: must be positive")

    @classmethod
    def of(cls, settings: object) -> Wording:
        """The wording of any settings object with ``language``, ``units``, ``step_m`` and
        ``direction_style`` (e.g. :class:`isana.guidance.route_guide.GuideSettings`)."""
        base = cls()
        return cls(language=getattr(settings, "language", base.language),
                   units=getattr(settings, "units", base.units),
                   step_m=getattr(settings, "step_m", base.step_m),
                   direction_style=getattr(settings, "direction_style", base.direction_style))

    @property
    def book(self) -> Phrasebook:
        """The guidance phrasebook of this language."""
        return load_phrasebook(self.language)

    def phrase(self, key: str, **values: object) -> str:
        """A sentence of ``system.toml`` in this language."""
        return phrase(key, self.language, **values)

    def phrase_list(self, key: str) -> list[str]:
        """A list of ``system.toml`` in this language."""
        return phrase_list(key, self.language)

    def distance(self, distance_m: float) -> str:
        """A distance in the user's units: "4 steps", "12 feet", "2.5 metres"."""
        return self.book.distance(distance_m, self.units, self.step_m)

    def direction(self, bearing_rad: float) -> str:
        """A bearing (positive = right) as "2 o'clock" or "slightly right"."""
        return self.book.direction(bearing_rad, self.direction_style)

    def where(self, bearing_rad: float) -> str:
        """A bearing as a place phrase: "at 2 o'clock" or "on your right"."""
        return self.book.where(bearing_rad, self.direction_style)

    def obstacle(self, obs: Obstacle, distance_m: float) -> str:
        """One obstacle in words: "Head-level obstacle at 12 o'clock, 4 steps."."""
        what = self.phrase("alerts.head_level" if obs.head_level else "alerts.obstacle")
        return self.phrase("alerts.obstacle_warning", what=what, where=self.where(obs.bearing_rad),
                           distance=self.distance(distance_m))
