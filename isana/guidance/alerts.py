"""The alerts stage: obstacles ahead, position lost or found, camera lost, battery low.

Each alert is a log record (``alert``) and an announcement; obstacle alerts of one kind are
not repeated within ``alert_repeat_s`` (the stage remembers when each kind was last said).
Words come from :class:`~isana.guidance.wording.Wording`, so units and the direction style
(clock or left/right) hold here as everywhere.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

from isana.guidance.wording import Wording, say
from isana.records import AlertRecord, Event, Say
from isana.types import Announcement, Obstacle, Priority, s_from_ns

if TYPE_CHECKING:
    from isana.guidance.navigator import NavigatorSettings

__all__ = ["LOCATION_TTL_S", "Alerts", "spoken"]

#: a location announcement not started within this many seconds is no longer worth saying
LOCATION_TTL_S = 4.0
#: an obstacle this far (metres) either side of its footprint still counts as "ahead"
AHEAD_MARGIN_M = 0.4


def spoken(ann: Announcement) -> Event:
    """The event that says ``ann``; a place callout not started within 4 s is dropped (a
    stale "you are in ..." is wrong)."""
    if ann.priority == Priority.LOCATION and ann.ttl_s is None:
        ann = replace(ann, ttl_s=LOCATION_TTL_S)
    return Event(ann.stamp_ns, Say(ann))


class Alerts:
    """Safety and system alerts with their repeat limits."""

    def __init__(self, settings: NavigatorSettings) -> None:
        self.settings = settings
        self._last_ns: dict[str, int] = {}
        self.battery_warned = False

    def obstacles(self, obstacles: Sequence[Obstacle], stamp_ns: int, words: Wording) -> list[Event]:
        """The nearest obstacle that is ahead and close: "Stop. Obstacle 2 steps ahead." (critical)
        or "Obstacle on your right, 3 steps." (warning); nothing when it was just said."""
        nav = self.settings
        for obs in sorted(obstacles, key=lambda o: o.range_m):
            near_edge_m = max(0.0, obs.z_m - obs.length_m / 2)
            ahead = abs(obs.x_m) <= obs.width_m / 2 + AHEAD_MARGIN_M
            if ahead and near_edge_m < nav.critical_range_m:
                kind, priority = "obstacle_critical", Priority.CRITICAL
            elif abs(math.degrees(obs.bearing_rad)) <= 45 and near_edge_m < nav.warning_range_m:
                kind, priority = "obstacle_warning", Priority.WARNING
            else:
                continue
            last = self._last_ns.get(kind)
            if last is not None and s_from_ns(stamp_ns - last) < nav.alert_repeat_s:
                return []
            self._last_ns[kind] = stamp_ns
            what = words.phrase("alerts.head_level" if obs.head_level else "alerts.obstacle")
            text = words.phrase(f"alerts.{kind}", what=what, distance=words.distance(near_edge_m),
                                where=words.where(obs.bearing_rad))
            return [Event(stamp_ns, AlertRecord("head_level" if obs.head_level else kind,
                                                range_m=near_edge_m)),
                    spoken(say(text, priority, stamp_ns, key="obstacle", ttl_s=2.0))]
        return []

    def localization_lost(self, stamp_ns: int, words: Wording) -> list[Event]:
        """No pose for a while during navigation: stand still."""
        return [Event(stamp_ns, AlertRecord("localization_lost")),
                spoken(say(words.phrase("alerts.localization_lost"), Priority.CRITICAL, stamp_ns,
                           key="localization"))]

    def localization_back(self, stamp_ns: int, words: Wording) -> list[Event]:
        """The position came back after a loss."""
        return [spoken(say(words.phrase("alerts.localization_back"), Priority.WARNING, stamp_ns,
                           key="localization"))]

    def sensor_lost(self, stamp_ns: int, words: Wording) -> list[Event]:
        """The source stopped delivering frames."""
        return [Event(stamp_ns, AlertRecord("sensor_lost")),
                spoken(say(words.phrase("alerts.sensor_lost"), Priority.CRITICAL, stamp_ns,
                           key="sensor"))]

    def battery(self, fraction: float, stamp_ns: int, words: Wording) -> list[Event]:
        """"Battery low" once per drop under the threshold (again after it rose 5 points)."""
        low = self.settings.low_battery_fraction
        if fraction < low and not self.battery_warned:
            self.battery_warned = True
            return [Event(stamp_ns, AlertRecord("low_battery", battery_fraction=fraction)),
                    spoken(say(words.phrase("alerts.low_battery", percent=round(fraction * 100)),
                               Priority.WARNING, stamp_ns, key="battery"))]
        if fraction >= low + 0.05:
            self.battery_warned = False
        return []
