"""The one pipeline: ``Engine.step(state, frame, commands) -> (state, events)``.

A thin orchestrator calling the stages in order on every frame: localize
(:class:`~isana.localization.localizer.Localizer`) → commands
(:class:`~isana.guidance.navigator.Navigator`) → perceive
(:class:`~isana.perception.perceiver.Perceiver`) → track
(:class:`~isana.tracking.stage.TrackStage`) → obstacle alerts
(:class:`~isana.guidance.alerts.Alerts`) → re-plan and guide
(:class:`~isana.guidance.route_stage.RouteStage` with the
:class:`~isana.planning.replanner.Replanner`) → system alerts.

The engine touches no clock, file or device: time is the frame's ``stamp_ns``. The stages own
their memory; the returned :class:`~isana.state.EngineState` is a frozen snapshot for screens,
tests and the next step. Events (:mod:`isana.records`) carry the session-log records and the
requests to the sinks (say, repeat, verbosity, volume).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from isana.geometry import heading_error_rad
from isana.guidance.alerts import Alerts, spoken
from isana.guidance.navigator import Navigator, NavigatorSettings, spoken_name
from isana.guidance.route_stage import RouteSettings, RouteStage
from isana.guidance.wording import Wording
from isana.localization.localizer import Localizer
from isana.perception.perceiver import Perceiver
from isana.planning.replanner import Replanner
from isana.records import CommandRecord, Event, PoseRecord, SetVerbosity, TracksRecord
from isana.state import EngineState
from isana.tracking.stage import MemorySettings, TrackStage
from isana.types import Command, Frame, Obstacle, Pose

if TYPE_CHECKING:
    from isana.guidance.cane import HapticSettings
    from isana.guidance.route_guide import GuideSettings, RouteGuide
    from isana.localization.place import PlaceSettings, PlaceTracker
    from isana.mapping.model import SemanticMap
    from isana.mapping.places import PlaceRef
    from isana.perception.detector import DetectionSettings
    from isana.planning.planner import PlannerSettings, RoutePlanner
    from isana.tracking.tracker import TrackerSettings

__all__ = ["Engine", "EngineSettings", "EngineState"]


@dataclass(frozen=True, slots=True)
class EngineSettings:
    """Settings of every stage; ``None`` means the stage's own defaults."""

    navigator: NavigatorSettings = field(default_factory=NavigatorSettings)
    detection: DetectionSettings | None = None
    tracker: TrackerSettings | None = None
    planner: PlannerSettings | None = None
    guide: GuideSettings | None = None
    place: PlaceSettings | None = None
    haptic: HapticSettings | None = None
    #: run obstacle detection on depth frames (off for pose-only replays)
    perceive: bool = True
    #: verbosity 0 terse, 1 normal, 2 chatty (the speech sink applies it too)
    verbosity: int = 1
    #: depth seen within this distance of a mapped wall or furniture is that structure
    static_margin_m: float = 0.3
    #: the place (room, hallway, passing doors) is looked up at least this often
    place_period_s: float = 0.2
    #: speak the cane's heading cue ("turn left, a little more") as well as showing it
    speak_cue: bool = False


class Engine:
    """Runs the stages on one building; deterministic for the same frames and commands."""

    def __init__(self, smap: SemanticMap | None, settings: EngineSettings | None = None) -> None:
        s = settings or EngineSettings()
        nav = s.navigator
        self.smap = smap
        self.localizer = Localizer(smap, s.place, place_period_s=s.place_period_s,
                                   lost_after_s=nav.localization_lost_s)
        self.perceiver = Perceiver(smap, s.detection, static_margin_m=s.static_margin_m)
        self.tracking = TrackStage(s.tracker, MemorySettings(
            nav.obstacle_memory_s, nav.static_speed_mps, nav.obstacle_memory_cap))
        self.replanner = Replanner(smap, s.planner)
        self.route_stage = RouteStage(smap, self.replanner, self.tracking)
        self.navigator = Navigator(smap, self.localizer, self.route_stage)
        self.alerts = Alerts(nav)
        self._settings = s
        self.settings = s

    @classmethod
    def pose_only(cls, settings: EngineSettings | None = None) -> Engine:
        """An engine without a map: poses, obstacles and tracks, no places or routes."""
        return cls(None, settings)

    # -- settings and map ---------------------------------------------------------------------
    @property
    def settings(self) -> EngineSettings:
        """The settings in force; assigning new ones reaches every stage (units, cue, ...)."""
        return self._settings

    @settings.setter
    def settings(self, value: EngineSettings) -> None:
        self._settings = value
        self.navigator.verbosity = value.verbosity
        self.route_stage.settings = RouteSettings(value.guide, value.haptic, value.speak_cue)
        if self.localizer.places is not None:  # "where am I" in the user's units and directions
            self.localizer.places.wording = self.wording

    @property
    def language(self) -> str:
        """The language of the engine's sentences."""
        return self._settings.navigator.language

    @property
    def wording(self) -> Wording:
        """Distances and directions in the user's current settings (units, clock or left/right)."""
        guide = self._settings.guide
        return Wording(language=self.language) if guide is None else Wording.of(guide)

    def replace_map(self, smap: SemanticMap) -> None:
        """Use an edited map (new POIs, connectors): places and destinations are rebuilt."""
        self.smap = smap
        self.localizer.replace_map(smap)
        if self.localizer.places is not None:
            self.localizer.places.wording = self.wording
        self.perceiver.replace_map(smap)
        self.replanner.replace_map(smap)
        self.route_stage.smap = smap
        self.navigator.replace_map(smap)

    # -- what screens and the runner read -------------------------------------------------------
    @property
    def places(self) -> PlaceTracker | None:
        """The place tracker (None without a map)."""
        return self.localizer.places

    @property
    def destinations(self) -> list[PlaceRef]:
        """The map's destinations in keypad order."""
        return self.navigator.destinations

    @property
    def planner(self) -> RoutePlanner | None:
        """The route planner (created on the first route: its kernels take a while to load)."""
        return self.replanner.planner

    @property
    def guide(self) -> RouteGuide | None:
        """The route guide in force (None in Idle)."""
        return self.route_stage.guide

    @property
    def pages(self) -> int:
        """How many keypad pages the destination list fills."""
        return self.navigator.pages

    def destination_page(self, page: int) -> list[tuple[int, PlaceRef]]:
        """The keypad's numbered destinations on one page: [(digit, place), ...]."""
        return self.navigator.destination_page(page)

    spoken_name = staticmethod(spoken_name)

    def obstacle_text(self, obs: Obstacle, distance_m: float) -> str:
        """One obstacle in words: "Obstacle at 1 o'clock, 4 steps." / "Obstacle on your right, ..."."""
        return self.wording.obstacle(obs, distance_m)

    def distance_words(self, distance_m: float) -> str:
        """A distance in the user's units (steps, feet or metres)."""
        return self.wording.distance(distance_m)

    def heading_error(self, state: EngineState) -> float | None:
        """Heading error toward the next waypoint (radians, + = turn left), if navigating."""
        guide = self.guide
        nxt = guide.next_waypoint if guide is not None else None
        if nxt is None or state.pose is None:
            return None
        return heading_error_rad(state.pose, nxt.x_m, nxt.y_m)

    # -- the step -----------------------------------------------------------------------------
    def initial_state(self, pose: Pose | None = None, stamp_ns: int = 0) -> EngineState:
        """The state before the first frame: Idle, optionally at a known pose."""
        self.localizer.start(pose, stamp_ns)
        return EngineState(stamp_ns=stamp_ns, pose=pose,
                           last_pose_ns=stamp_ns if pose is not None else None)

    def step(self, state: EngineState, frame: Frame | None,
             commands: Sequence[Command] = ()) -> tuple[EngineState, list[Event]]:
        """Advance the engine by one frame (or by commands alone when ``frame`` is None)."""
        events: list[Event] = []
        now_ns = max([frame.stamp_ns if frame is not None else state.stamp_ns]
                     + [c.stamp_ns for c in commands])
        state = replace(state, stamp_ns=now_ns)
        words = self.wording
        if frame is not None and frame.pose is not None:
            state = self._localize(state, frame.pose, frame.stamp_ns, words, events)
        for cmd in commands:
            events.append(Event(now_ns, CommandRecord(cmd.source, cmd.action, cmd.key,
                                                      cmd.destination, cmd.value)))
            state = self.navigator.handle(state, cmd, words, events)
        self._follow_requests(events)
        if frame is not None:
            state = replace(state, frames=state.frames + 1)
            state = self._perceive(state, frame, words, events)
            state = self.route_stage.replan(state, words, events)
            state = self.route_stage.step(state, events)
            state = self._system_alerts(state, frame, words, events)
        return state, events

    def _localize(self, state: EngineState, pose: Pose, stamp_ns: int, words: Wording,
                  events: list[Event]) -> EngineState:
        located = self.localizer.locate(pose, stamp_ns)
        p = located.pose
        events.append(Event(stamp_ns, PoseRecord(p.x_m, p.y_m, p.yaw_rad, p.level)))
        events.extend(spoken(a) for a in located.callouts)
        if located.back:
            events.extend(self.alerts.localization_back(stamp_ns, words))
        return replace(state, pose=p, last_pose_ns=stamp_ns, localization_lost=False)

    def _perceive(self, state: EngineState, frame: Frame, words: Wording,
                  events: list[Event]) -> EngineState:
        if frame.depth is None or not self._settings.perceive or state.pose is None:
            return state
        seen = self.perceiver.perceive(frame.depth, state.pose, frame.stamp_ns)
        tracks = self.tracking.update(seen.obstacles, state.pose, frame.stamp_ns)
        events.append(Event(frame.stamp_ns, TracksRecord(seen.obstacles, tracks)))
        events.extend(self.alerts.obstacles(seen.obstacles, state.stamp_ns, words))
        return replace(state, obstacles=seen.obstacles, tracks=tracks,
                       depth_frames=state.depth_frames + 1,
                       free_directions_deg=seen.free_directions_deg)

    def _system_alerts(self, state: EngineState, frame: Frame, words: Wording,
                       events: list[Event]) -> EngineState:
        if self.localizer.check_lost(frame.stamp_ns, navigating=state.mode == "navi"):
            events.extend(self.alerts.localization_lost(frame.stamp_ns, words))
            state = replace(state, localization_lost=True)
        if frame.battery_fraction is not None:
            events.extend(self.alerts.battery(frame.battery_fraction, frame.stamp_ns, words))
            state = replace(state, battery_warned=self.alerts.battery_warned)
        return state

    def _follow_requests(self, events: Sequence[Event]) -> None:
        """The engine's settings follow the verbosity its commands asked the speech sink for."""
        for ev in events:
            if isinstance(ev.body, SetVerbosity):
                self._settings = replace(self._settings, verbosity=ev.body.level)

    def sensor_lost(self, state: EngineState, stamp_ns: int) -> tuple[EngineState, list[Event]]:
        """The source stopped delivering frames: alert at once (called by the runner)."""
        events = self.alerts.sensor_lost(stamp_ns, self.wording)
        return replace(state, stamp_ns=max(state.stamp_ns, stamp_ns)), events

