"""The Idle / Navi-aid state machine of the paper's Fig. 9, and the wording it speaks.

Idle: the user is told where they are and picks a destination (keypad digits select from a
numbered list, Enter confirms; a voice "take me to ..." goes at once). Navi-aid: a route is in
force; guidance, obstacle alerts and re-planning run until arrival, "stop", "cancel" or Escape.
This module decides *what to say and which mode to be in*; the pipeline supplies the stages.
"""

from __future__ import annotations

import functools
import tomllib
from dataclasses import dataclass
from typing import Any, Literal

from isana.resources import VOICES_DIR
from isana.types import Announcement, Priority

__all__ = [
    "DESTINATIONS_PER_PAGE",
    "Mode",
    "NavigatorSettings",
    "phrase",
    "say",
]

Mode = Literal["idle", "navi"]

#: keypad digits 1..9 select; 0 turns the page
DESTINATIONS_PER_PAGE = 9

_VOICES = VOICES_DIR


@dataclass(frozen=True, slots=True)
class NavigatorSettings:
    """How the state machine behaves (all times in seconds of engine time)."""

    language: str = "en"
    #: no pose for this long in Navi-aid mode raises "localization lost"
    localization_lost_s: float = 2.0
    #: battery fraction under which "battery low" is said (once per drop)
    low_battery_fraction: float = 0.15
    #: an obstacle closer than this, ahead, is a critical "stop"
    critical_range_m: float = 1.0
    #: an obstacle closer than this, within ±45° of ahead, is a warning
    warning_range_m: float = 2.5
    #: a warning about the same obstacle side is not repeated within this time
    alert_repeat_s: float = 4.0
    #: standing obstacles stay in the navigation graph this long after they were last seen
    obstacle_memory_s: float = 60.0
    #: a track slower than this counts as standing (m/s)
    static_speed_mps: float = 0.3
    #: at most this many remembered obstacles (the oldest are forgotten first)
    obstacle_memory_cap: int = 200


@functools.cache
def _phrases(language: str) -> dict[str, Any]:
    path = _VOICES / language / "system.toml"
    with path.open("rb") as fh:
        return tomllib.load(fh)


def phrase(key: str, language: str = "en", **values: object) -> str:
    """The template ``section.name`` of ``voices/<language>/system.toml`` filled with values."""
    section, _, name = key.partition(".")
    template = _phrases(language)[section][name]
    if not isinstance(template, str):
        raise TypeError(f"phrase {key!r} is not a sentence")
    return template.format(**values)


def phrase_list(key: str, language: str = "en") -> list[str]:
    """A list-valued entry of the wording file (e.g. verbosity names)."""
    section, _, name = key.partition(".")
    value = _phrases(language)[section][name]
    return [str(v) for v in value]


def say(text: str, priority: Priority, stamp_ns: int, key: str | None = None,
        ttl_s: float | None = None) -> Announcement:
    """An announcement (a one-line constructor keeps the call sites readable)."""
    return Announcement(text=text, priority=priority, key=key, ttl_s=ttl_s, stamp_ns=stamp_ns)
