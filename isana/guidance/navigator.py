"""The Idle / Navi-aid state machine of the paper's Fig. 9, and the wording it speaks.

Idle: the user is told where they are and picks a destination (keypad digits select from a
numbered list, Enter confirms; a voice "take me to ..." goes at once). Navi-aid: a route is in
force; guidance, obstacle alerts and re-planning run until arrival, "stop", "cancel" or Escape.
This module decides *what to say and which mode to be in*; the pipeline supplies the stages.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from isana.guidance.wording import phrase, phrase_list, say

__all__ = [
    "DESTINATIONS_PER_PAGE",
    "Mode",
    "NavigatorSettings",
    "phrase",
    "phrase_list",
    "say",
]

Mode = Literal["idle", "navi"]

#: keypad digits 1..9 select; 0 turns the page
DESTINATIONS_PER_PAGE = 9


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
