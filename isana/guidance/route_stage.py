"""The route-following stage of Navi-aid mode: start a route, re-plan it, guide along it.

Owns the :class:`~isana.guidance.route_guide.RouteGuide` in force and the memory of the spoken
cane cue; asks the :class:`~isana.planning.replanner.Replanner` for routes (around what blocks
now and the obstacles the tracking stage remembers) and says what changed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from isana.guidance.alerts import spoken
from isana.guidance.wording import Wording, say
from isana.records import AlertRecord, ArrivedRecord, Event, RouteRecord
from isana.state import EngineState
from isana.tracking.stage import Disc, blocking_discs
from isana.types import HapticCue, Priority, Route, s_from_ns

if TYPE_CHECKING:
    from isana.guidance.cane import HapticSettings
    from isana.guidance.route_guide import GuideSettings, RouteGuide
    from isana.mapping.model import SemanticMap
    from isana.mapping.places import PlaceRef
    from isana.planning.replanner import Reason, Replanner
    from isana.tracking.stage import TrackStage

__all__ = ["CUE_REPEAT_S", "RouteSettings", "RouteStage"]

#: a spoken heading cue is not changed more often than this (seconds), except "straight ahead"
CUE_REPEAT_S = 1.5


@dataclass(frozen=True, slots=True)
class RouteSettings:
    """What the route stage needs of the engine's settings."""

    guide: GuideSettings | None = None
    haptic: HapticSettings | None = None
    speak_cue: bool = False


class RouteStage:
    """Navi-aid: the route in force, its guide, re-plans and the cane cue."""

    def __init__(self, smap: SemanticMap | None, replanner: Replanner, tracks: TrackStage,
                 settings: RouteSettings | None = None) -> None:
        self.smap = smap
        self.replanner = replanner
        self.tracks = tracks
        self.settings = settings or RouteSettings()
        self.guide: RouteGuide | None = None
        #: how the destination is said ("room 601"), for the guides of later re-plans
        self.destination_name: str | None = None
        self._last_cue_text: str | None = None
        self._last_cue_ns: int | None = None

    def start(self, state: EngineState, place: PlaceRef, spoken_name: str, words: Wording,
              events: list[Event]) -> EngineState:
        """Plan to ``place`` and start guiding: "Going to room 601." and the route's first words."""
        state = replace(state, destination=place, selection=None, pending=None, arrived=False)
        self.destination_name = spoken_name
        route = self._route_to(state, "start", (), words, events)
        if route is None:
            return replace(state, destination=None)
        events.append(spoken(say(words.phrase("navi.start", name=spoken_name), Priority.GUIDANCE,
                                 state.stamp_ns, key="mode")))
        state = replace(state, mode="navi", route=route)
        self._start_guide(state, route, spoken_name, events, describe=True)
        return state

    def cancel(self) -> None:
        """Drop the route (back to Idle)."""
        self.guide = None

    def replan(self, state: EngineState, words: Wording, events: list[Event]) -> EngineState:
        """Re-plan around obstacles on the way, or re-route when the user is off the route."""
        if state.mode != "navi" or state.route is None or state.pose is None or state.arrived:
            return state
        guide = self.guide
        step = self.replanner.assess(state.route, state.pose, state.tracks, state.stamp_ns,
                                     next_index=guide.next_index if guide is not None else None)
        if step.newly_blocked:
            events.append(Event(state.stamp_ns, AlertRecord("route_blocked")))
        if step.decision not in ("replan", "reroute"):
            return state
        blocked = blocking_discs(state.obstacles, state.pose, step.blocking)
        remembered = self.tracks.remembered(state.pose.level)
        reason: Reason = "replan" if step.decision == "replan" else "reroute"
        route = None
        if remembered:  # first around what blocks now *and* what stood in the way before
            route = self._route_to(state, reason, blocked + remembered, words, events, quiet=True)
        if route is None:
            route = self._route_to(state, reason, blocked, words, events)
        if route is None:
            return state
        key = "navi.replanned" if reason == "replan" else "navi.rerouted"
        events.append(spoken(say(words.phrase(key), Priority.WARNING, state.stamp_ns, key="route")))
        state = replace(state, route=route, replans=state.replans + 1)
        self._start_guide(state, route, self.destination_name, events, describe=False)
        return state

    def step(self, state: EngineState, events: list[Event]) -> EngineState:
        """Guide along the route: instructions, the haptic cue, arrival."""
        guide = self.guide
        if state.mode != "navi" or guide is None or state.pose is None:
            return replace(state, haptic=None)
        for ann in guide.update(state.pose):
            events.append(spoken(replace(ann, stamp_ns=state.stamp_ns)))
        from isana.guidance.cane import HapticSettings, haptic_cue

        cue = haptic_cue(guide.heading_error_rad(state.pose), self.settings.haptic or HapticSettings())
        if self.settings.speak_cue:
            self._speak_cue(state.stamp_ns, cue, events)
        state = replace(state, haptic=cue)
        if guide.arrived:
            dest = state.destination.name if state.destination else None
            events.append(Event(state.stamp_ns, ArrivedRecord(dest)))
            state = replace(state, mode="idle", arrived=True, haptic=None)
            self.guide = None
        return state

    def _route_to(self, state: EngineState, reason: Reason, extra_blocked: Sequence[Disc],
                  words: Wording, events: list[Event], *, quiet: bool = False) -> Route | None:
        from isana.errors import PlanningError

        assert state.pose is not None and state.destination is not None
        dest = state.destination
        try:
            route = self.replanner.plan(state.pose, dest, reason=reason, extra_blocked=extra_blocked)
        except PlanningError as err:
            if not quiet:
                events.append(spoken(say(words.phrase("navi.no_route", name=dest.name, reason=str(err)),
                                         Priority.WARNING, state.stamp_ns)))
            return None
        events.append(Event(state.stamp_ns, RouteRecord(
            route.waypoints, route.length_m, reason, route.turns, dest.name)))
        return route

    def _start_guide(self, state: EngineState, route: Route, name: str | None, events: list[Event],
                     *, describe: bool) -> None:
        from isana.guidance.route_guide import GuideSettings, RouteGuide

        self.guide = RouteGuide(route, self.settings.guide or GuideSettings(), smap=self.smap,
                                destination=name)
        if route.reason == "start":
            self.replanner.started()
        if describe and state.pose is not None:
            for ann in self.guide.describe(state.pose):
                events.append(spoken(replace(ann, stamp_ns=state.stamp_ns)))

    def _speak_cue(self, stamp_ns: int, cue: HapticCue, events: list[Event]) -> None:
        """The motors in words ("turn left, a little more"), only when the cue changes."""
        from isana.guidance.cane import cue_phrase

        text = cue_phrase(cue)
        if text == self._last_cue_text:
            return
        last = self._last_cue_ns
        if last is not None and s_from_ns(stamp_ns - last) < CUE_REPEAT_S and cue.side != "none":
            return
        self._last_cue_text = text
        self._last_cue_ns = stamp_ns
        events.append(spoken(say(text[:1].upper() + text[1:] + ".", Priority.GUIDANCE, stamp_ns,
                                 key="cue", ttl_s=1.0)))
