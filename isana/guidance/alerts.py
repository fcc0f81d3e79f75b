"""The alerts stage: obstacles ahead, position lost or found, camera lost, battery low.

Each alert is a log record (``alert``) and an announcement; obstacle alerts of one kind are
not repeated within ``alert_repeat_s`` (the stage remembers when each kind was last said), and
not at all for the same obstacle while the user comes no nearer to it (until ``alert_hold_s``):
a trainee who stopped as told needs the way around it, and a "Stop." said again every few
seconds would cut that instruction each time it is said (the words-only walk to room 607 stood
before a chair for minutes hearing only "Stop.").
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
#: an obstacle within this distance (metres, on the map) of the one last said is the same one
SAME_OBSTACLE_M = 0.5
#: the same obstacle is said again only once the user came this much nearer (metres)
NEARER_M = 0.3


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
        #: per kind: where (on the map) and how near the obstacle last said was
        self._last_seen: dict[str, tuple[float | None, float | None, float]] = {}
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
            if not self._worth_saying(kind, obs, near_edge_m, stamp_ns):
                return []
            self._last_ns[kind] = stamp_ns
            self._last_seen[kind] = (obs.map_x_m, obs.map_y_m, near_edge_m)
            what = words.phrase("alerts.head_level" if obs.head_level else "alerts.obstacle")
            text = words.phrase(f"alerts.{kind}", what=what, distance=words.distance(near_edge_m),
                                where=words.where(obs.bearing_rad))
            return [Event(stamp_ns, AlertRecord("head_level" if obs.head_level else kind,
                                                range_m=near_edge_m)),
                    spoken(say(text, priority, stamp_ns, key="obstacle", ttl_s=2.0))]
        return []

    def _worth_saying(self, kind: str, obs: Obstacle, near_edge_m: float, stamp_ns: int) -> bool:
        """Not within ``alert_repeat_s`` of the last of its kind; the same obstacle again only
        when the user came :data:`NEARER_M` nearer or ``alert_hold_s`` passed."""
        nav = self.settings
        last = self._last_ns.get(kind)
        if last is None:
            return True
        since_s = s_from_ns(stamp_ns - last)
        if since_s < nav.alert_repeat_s:
            return False
        if since_s >= nav.alert_hold_s:
            return True
        x, y, was_m = self._last_seen.get(kind, (None, None, math.inf))
        if x is None or y is None or obs.map_x_m is None or obs.map_y_m is None:
            same = True  # no map position: judged by the distance alone
        else:
            same = math.hypot(obs.map_x_m - x, obs.map_y_m - y) <= SAME_OBSTACLE_M
        return not same or near_edge_m <= was_m - NEARER_M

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
