"""Waypoint guidance along a planned route: the description at the start, one instruction per
waypoint, a few approach reminders at set distances, floor changes and arrival (section 6.1).

Messages are event triggered (a waypoint reached, a threshold crossed, a floor changed), never
a running commentary. Distances are spoken in steps or feet and directions as clock positions
or left/right, per the user's settings; the words come from ``voices/<language>/guidance.toml``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Literal

from isana.geometry import heading_error_rad as _heading_error
from isana.guidance.pace import Pace as _Pace
from isana.guidance.pace import Stillness as _Stillness
from isana.guidance.phrases import Phrasebook, clock_hour, load_phrasebook
from isana.guidance.route_parts import (
    Part,
    place_words,
    placeholder,
    split,
    way,
)
from isana.guidance.route_talk import (
    blocked_announcement,
    describe_route,
    how_far_text,
    instructions_for,
    leg_instruction,
    near_door,
    reminders,
    reorient,
)
from isana.guidance.speak_time import SpeakTime
from isana.guidance.speech_queue import estimate_duration_s
from isana.mapping.model import Connector, SemanticMap
from isana.types import Announcement, Pose, Priority, Route, Waypoint

__all__ = [
    "GuideSettings",
    "RouteGuide",
    "instructions_for",
]

_STRAIGHT_RAD = math.radians(15.0)


@dataclass(frozen=True, slots=True)
class GuideSettings:
    """How guidance is worded and when it is spoken (distances in metres)."""

    units: Literal["steps", "feet"] = "steps"
    step_m: float = 0.7
    """The user's step length (DESIGN.md: 0.7 m by default)."""
    direction_style: Literal["clock", "leftright"] = "clock"
    announce_distances_m: tuple[float, ...] = (6.0, 2.0)
    """Approach reminders ("In 3 steps, turn right") when the next waypoint is this near; a
    reminder is skipped on a leg shorter than 1.5 times its distance."""
    waypoint_reach_m: float = 1.0
    """A waypoint counts as reached within this distance."""
    language: str = "en"
    approach_ttl_s: float = 3.0
    """An approach reminder not yet spoken after this long is stale (at most; sooner when the
    walker would reach the point before it could be said whole)."""
    walk_speed_mps: float = 1.0
    """The walking pace assumed until the user's own pace is measured (lead distances)."""
    words_per_minute: float = 170.0
    """The voice's rate, for how long an utterance takes (lead distances)."""
    stuck_s: float = 3.0
    """A user who has not moved for this long while guided hears a re-orientation."""

    def __post_init__(self) -> None:
        if self.units not in ("steps", "feet"):
            raise ValueError(f"units {self.units!r}: expected 'steps' or 'feet'")
        if self.direction_style not in ("clock", "leftright"):
            raise ValueError(f"direction style {self.direction_style!r}: expected 'clock' or 'leftright'")
        if not self.step_m > 0:
            raise ValueError(f"step length {self.step_m} m: must be positive")


class RouteGuide:
    """Guides the user along one route. Create a new guide for every new route.

    ``smap`` (optional) names the start place ("You are in the lobby") and the connectors
    ridden between floors; ``destination`` overrides ``route.destination`` in the wording.
    """

    def __init__(self, route: Route, settings: GuideSettings | None = None, *,
                 smap: SemanticMap | None = None, destination: str | None = None) -> None:
        if not route.waypoints:
            raise ValueError("a route needs at least one waypoint")
        self.route = route
        self.settings = settings or GuideSettings()
        self.smap = smap
        self.words: Phrasebook = load_phrasebook(self.settings.language)
        self.destination = destination or route.destination
        self._parts = split(route, smap)
        self._next = 1 if len(route.waypoints) > 1 else 0
        self._reminded: set[float] = set()
        self._riding: Connector | None = None
        self._ride_to: int | None = None
        self.arrived = False
        self._last_text = ""
        self._wrong_level: int | None = None
        self._pace = _Pace(self.settings.walk_speed_mps)
        self._still = _Stillness()
        self._planner: Any = None
        self._blocked_ns = -(10**18)
        self._blocked_at: Pose | None = None
        #: how each heading-relative message not yet spoken is worded again when it starts
        self.speak_time = SpeakTime()

    # ----------------------------------------------------------------- state
    @property
    def next_waypoint(self) -> Waypoint | None:
        """The waypoint the user is heading for (None once arrived)."""
        if self.arrived:
            return None
        return self.route.waypoints[self._next]

    @property
    def riding_to(self) -> int | None:
        """The level the user is taking an elevator or stairs to (None when walking)."""
        return self._ride_to if self._riding is not None else None

    @property
    def next_index(self) -> int:
        """Index of :attr:`next_waypoint` in ``route.waypoints``."""
        return self._next

    def heading_error_rad(self, pose: Pose) -> float:
        """Signed turn (positive = left) from the user's heading to the next waypoint; 0 when
        arrived, riding between floors or on another level (for the haptic cue)."""
        wp = self.next_waypoint
        if wp is None or self._riding is not None or wp.level != pose.level:
            return 0.0
        if pose.distance_to(wp.x_m, wp.y_m) < 1e-6:
            return 0.0
        return _heading_error(pose, wp.x_m, wp.y_m)

    def repeat_text(self) -> str:
        """The last guidance said (for "repeat"), else the route description."""
        if self._last_text:
            return self._last_text
        return " ".join(a.text for a in self.describe())

    def how_far_text(self, pose: Pose) -> str:
        """How far the destination and the next waypoint are, as one spoken line."""
        return self.speak_time.note(how_far_text(self, pose), pose, lambda p: how_far_text(self, p))

    def render_now(self, text: str, pose: Pose | None) -> str | None:
        """The words of a message of this guide as they are true at ``pose`` (when it starts
        to be spoken); ``None``: no longer true, drop it."""
        return self.speak_time.render(text, pose)

    def remaining_m(self, pose: Pose) -> float:
        """Walking distance left: to the next waypoint, then along the route (rides count 0)."""
        wps = self.route.waypoints
        if self.arrived:
            return 0.0
        wp = wps[self._next]
        total = pose.distance_to(wp.x_m, wp.y_m) if wp.level == pose.level and self._riding is None else 0.0
        for i in range(self._next + 1, len(wps)):
            a, b = wps[i - 1], wps[i]
            if a.level == b.level:
                total += math.hypot(b.x_m - a.x_m, b.y_m - a.y_m)
        return total

    # ---------------------------------------------------------- description
    def describe(self, pose: Pose | None = None) -> list[Announcement]:
        """What to say when the route starts: the overview, then the first instruction."""
        return describe_route(self, pose)

    # -------------------------------------------------------------- updates
    def update(self, pose: Pose) -> list[Announcement]:
        """Announcements triggered by the user's new pose (usually none)."""
        if self.arrived:
            return []
        w, s = self.words, self.settings
        wps = self.route.waypoints
        stamp = pose.stamp_ns
        out: list[Announcement] = []
        if self._riding is not None:
            if pose.level != self._ride_to:
                return out
            # off the elevator or stairs: the next leg starts at the connector on this floor
            self._riding, self._ride_to = None, None
            here = self._next
            self._reminded.clear()
            if here == len(wps) - 1:
                out.append(self._arrive(stamp))
                return out
            self._next = here + 1
            text = w.text("step.on_floor", floor=w.floor(pose.level))
            out.append(self._say(self._noted_leg(here, pose, text + " "), stamp))
            self._still.reset(pose, self._length_s(out[-1].text))
            return out
        self._pace.update(pose)
        if self._still.stuck(pose, self.settings.stuck_s):
            out.append(self._reorient(pose))
            self._still.reset(pose, self._length_s(out[-1].text), keep_wait=True)
        for _ in range(len(wps)):  # several waypoints may be reached at once
            wp = wps[self._next]
            if wp.level != pose.level:
                if self._wrong_level != pose.level:  # said once per floor, not every frame
                    self._wrong_level = pose.level
                    out.append(self._say(w.text("step.wrong_floor", here=w.floor(pose.level),
                                                floor=w.floor(wp.level)), stamp))
                return out
            self._wrong_level = None
            d = pose.distance_to(wp.x_m, wp.y_m)
            if not (d <= s.waypoint_reach_m or self._overshot(pose, d)):
                break
            if self._next == len(wps) - 1:
                out.append(self._arrive(stamp))
                return out
            after = wps[self._next + 1]
            if after.level != wp.level:  # at a connector: ride it
                conn = self._connector_after(self._next)
                self._riding, self._ride_to = conn or placeholder(wp, after), after.level
                self._next += 1
                out.append(self._say(w.text("step.at_connector", connector=self._connector_words(conn),
                                            way=way(w, wp.level, after.level),
                                            floor=w.floor(after.level)), stamp, key="connector",
                                     supersedes=("approach", "guidance")))
                self._still.reset(pose, self._length_s(out[-1].text))
                return out
            self._next += 1
            self._reminded.clear()
            out = [a for a in out if a.key != "guidance"]
            out.append(self._say(self._noted_leg(self._next - 1, pose), stamp))
            self._still.reset(pose, self._length_s(out[-1].text))
        out.extend(self._reminders(pose))
        return out

    def blocked(self, pose: Pose, *, obstacle: bool = False) -> Announcement | None:
        """A step the walls stopped: a short word and the way on ("Wall. Door at 2 o'clock, 3"""
        return blocked_announcement(self, pose, obstacle=obstacle)

    def _near_door(self, level: int, x_m: float, y_m: float) -> bool:
        return near_door(self, level, x_m, y_m)

    def obstacle_alert(self, x_m: float, y_m: float, radius_m: float, pose: Pose, *,
                       kind: Literal["on_route", "beside", "predicted"] = "on_route") -> Announcement:
        """A warning about an obstacle disc relative to the route, worded with the user's settings."""
        w, s = self.words, self.settings
        bearing = -_heading_error(pose, x_m, y_m)
        d = max(0.0, pose.distance_to(x_m, y_m) - radius_m)
        dist = w.distance(d, s.units, s.step_m)
        if s.direction_style == "clock":
            hour = 12 if math.hypot(x_m - pose.x_m, y_m - pose.y_m) < 1e-6 else clock_hour(bearing)
            text = w.text(f"obstacles.{kind}", hour=hour, distance=dist)
        else:
            text = w.text(f"obstacles.{kind}_leftright",
                          direction=w.direction(bearing, "leftright"), distance=dist)
        return Announcement(text, Priority.WARNING, key=f"obstacle_{kind}", ttl_s=2.0, stamp_ns=pose.stamp_ns)

    def instructions(self) -> tuple[str, ...]:
        """The whole route as a list of instructions, turns from the route's own geometry."""
        return instructions_for(self)

    def route_with_instructions(self) -> Route:
        """The route with ``instructions`` filled in (the planner leaves them empty)."""
        return replace(self.route, instructions=self.instructions())

    # -------------------------------------------------------------- helpers
    def _say(self, text: str, stamp_ns: int, key: str = "guidance",
             supersedes: tuple[str, ...] = ("approach",)) -> Announcement:
        """The next action; ``key`` lets the speech queue replace a stale one of its kind
        (the overview and the connector have their own keys so nothing later replaces them) and
        ``supersedes`` names the queued reminders it makes stale."""
        self._last_text = text
        return Announcement(text, Priority.GUIDANCE, key=key, stamp_ns=stamp_ns, kind="action",
                            supersedes=supersedes)

    def _arrive(self, stamp_ns: int) -> Announcement:
        self.arrived = True
        text = self.words.text("step.arrived", destination=self._dest_name()) if self.destination \
            else self.words.text("step.arrived_unnamed")
        return self._say(text, stamp_ns, key="arrived", supersedes=("approach", "guidance", "overview"))

    def _way_point(self, pose: Pose, wp: Waypoint) -> tuple[float, float]:
        """The waypoint, or the point to walk to first when walls stand between."""
        if self.smap is None:
            return wp.x_m, wp.y_m
        from isana.guidance.way_out import way_point
        from isana.planning.planner import RoutePlanner

        if self._planner is None:
            self._planner = RoutePlanner(self.smap)
        return way_point(self._planner, pose.level, (pose.x_m, pose.y_m), (wp.x_m, wp.y_m),
                         pose.yaw_rad) \
            or (wp.x_m, wp.y_m)

    def _length_s(self, text: str) -> float:
        return estimate_duration_s(text, self.settings.words_per_minute)

    def _reorient(self, pose: Pose) -> Announcement:
        return reorient(self, pose)

    def _dest_name(self) -> str:
        if self.destination:
            return place_words(self.words, self.destination)
        return self.words.text("route.destination_default")

    def _waypoint_count(self, part: Part) -> str:
        return self.words.count(max(1, len(part.indices) - 1), "route.waypoint_one", "route.waypoints")

    def _connector_words(self, conn: Connector | None) -> str:
        if conn is None:
            return self.words.text("connectors.generic")
        return self.words.connector(conn.kind, conn.name)

    def _connector_after(self, index: int) -> Connector | None:
        for p in self._parts:
            if p.indices and p.indices[-1] == index:
                return p.connector
        return None

    def _place_at(self, wp: Waypoint) -> str | None:
        if self.smap is None:
            return None
        try:
            lvl = self.smap.level(wp.level)
        except KeyError:
            return None
        region = lvl.region_at(wp.x_m, wp.y_m)
        if region is None or not region.label:
            return None
        return place_words(self.words, region.label)

    def _leg_instruction(self, index: int, pose: Pose | None, *, first: bool = False) -> str:
        return leg_instruction(self, index, pose, first=first)

    def _noted_leg(self, index: int, pose: Pose, prefix: str = "", *, first: bool = False) -> str:
        """The leg's instruction, worded again from where the user is when it is spoken (or
        dropped once the user is past that leg)."""
        def again(p: Pose) -> str | None:
            if self.arrived or self._riding is not None or self._next != index + 1:
                return None
            return prefix + self._leg_instruction(index, p, first=first)

        return self.speak_time.note(prefix + self._leg_instruction(index, pose, first=first), pose, again)

    def _overshot(self, pose: Pose, d: float) -> bool:
        """Past the waypoint along the current leg without coming within reach of it."""
        wps = self.route.waypoints
        if self._next == 0 or d > 2.0 * self.settings.waypoint_reach_m:
            return False
        a, b = wps[self._next - 1], wps[self._next]
        if a.level != b.level:
            return False
        dx, dy = b.x_m - a.x_m, b.y_m - a.y_m
        den = dx * dx + dy * dy
        if den < 1e-12:
            return True
        return ((pose.x_m - a.x_m) * dx + (pose.y_m - a.y_m) * dy) / den >= 1.0

    def _reminders(self, pose: Pose) -> list[Announcement]:
        return reminders(self, pose)
