"""The one pipeline: ``Engine.step(state, frame, commands) -> (state, events)``.

Stages run in order on every frame: localize (place) → perceive (obstacles, on depth frames) →
track (TSM-KF in the map frame) → plan (A*, re-plan when blocked or off route) → guide
(announcements, haptic cue). Commands (keys, voice) are handled first, at the frame's stamp.

The engine touches no clock, file or device: time is the frame's ``stamp_ns``. Stage objects
(tracker, place tracker, route guide) keep their own deterministic memory between steps; the
returned :class:`EngineState` is a frozen snapshot for screens and tests. Events carry the
session-log records (``pose``, ``route``, ``tracks``, ``alert``, ``command``, ``arrived``,
``place``) and the announcements to speak (kind ``say``, ``data["announcement"]``) plus a few
requests to the speech sink (``repeat``, ``volume``, ``verbosity``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from isana.geometry import heading_error_rad
from isana.guidance.navigator import DESTINATIONS_PER_PAGE, Mode, NavigatorSettings
from isana.guidance.wording import Wording, phrase, phrase_list, say
from isana.records import (
    AlertRecord,
    ArrivedRecord,
    ChangeVolume,
    CommandRecord,
    Event,
    PoseRecord,
    Repeat,
    RouteRecord,
    Say,
    SetVerbosity,
    TracksRecord,
)
from isana.types import (
    Announcement,
    Command,
    Frame,
    HapticCue,
    Obstacle,
    Pose,
    Priority,
    Route,
    Track,
    Waypoint,
    s_from_ns,
)

if TYPE_CHECKING:
    from isana.mapping.model import SemanticMap
    from isana.mapping.places import PlaceRef

__all__ = ["Engine", "EngineSettings", "EngineState"]

#: a location announcement not started within this many seconds is no longer worth saying
LOCATION_TTL_S = 4.0
#: moving this far (metres) since the last place lookup triggers a new one at once
PLACE_STEP_M = 0.25
#: a spoken heading cue is not changed more often than this (seconds), except "straight ahead"
CUE_REPEAT_S = 1.5
#: a track and an obstacle this close (metres, map frame) are the same thing
MATCH_M = 0.6


@dataclass(frozen=True, slots=True)
class EngineSettings:
    """Settings of every stage; ``None`` means the stage's own defaults."""

    navigator: NavigatorSettings = field(default_factory=NavigatorSettings)
    detection: Any = None
    tracker: Any = None
    planner: Any = None
    guide: Any = None
    place: Any = None
    haptic: Any = None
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


@dataclass(frozen=True, slots=True)
class EngineState:
    """What the engine knows after a step: a snapshot for screens, tests and the next step."""

    stamp_ns: int = 0
    mode: Mode = "idle"
    pose: Pose | None = None
    place_text: str | None = None
    destination: PlaceRef | None = None
    route: Route | None = None
    selection: int | None = None
    page: int = 0
    obstacles: tuple[Obstacle, ...] = ()
    tracks: tuple[Track, ...] = ()
    haptic: HapticCue | None = None
    arrived: bool = False
    heading_ref_rad: float | None = None
    last_pose_ns: int | None = None
    localization_lost: bool = False
    battery_warned: bool = False
    frames: int = 0
    depth_frames: int = 0
    replans: int = 0
    free_directions_deg: tuple[float, ...] = ()


class Engine:
    """Runs the stages on one building; deterministic for the same frames and commands."""

    def __init__(self, smap: SemanticMap | None, settings: EngineSettings | None = None) -> None:
        self.smap = smap
        self.settings = settings or EngineSettings()
        self.language = self.settings.navigator.language
        self.places: Any = None
        self._planner: Any = None
        self.destinations: list[PlaceRef] = []
        if smap is not None:
            from isana.localization.place import PlaceSettings, PlaceTracker
            from isana.mapping.places import destinations

            self.places = PlaceTracker(smap, self.settings.place or PlaceSettings())
            self.destinations = destinations(smap)
        self._detector: Any = None
        self._tracker: Any = None
        self._guide: Any = None
        self._policy: Any = None
        self._last_alert_ns: dict[str, int] = {}
        self._static_masks: dict[int, Any] = {}
        self._grid_centres: Any = None
        self._route_blocked = False
        self._last_place_pose: Pose | None = None
        self._last_cue_text: str | None = None
        #: (level, cell i, cell j) -> (x_m, y_m, radius_m, last seen stamp_ns)
        self._obstacle_memory: dict[tuple[int, int, int], tuple[float, float, float, int]] = {}

    @classmethod
    def pose_only(cls, settings: EngineSettings | None = None) -> Engine:
        """An engine without a map: poses, obstacles and tracks, no places or routes."""
        return cls(None, settings)

    # -- stage objects created on first use (perception pulls in OpenCV) ------------------
    def replace_map(self, smap: SemanticMap) -> None:
        """Use an edited map (new POIs, connectors): places and destinations are rebuilt."""
        from isana.localization.place import PlaceSettings, PlaceTracker
        from isana.mapping.places import destinations

        same_levels = self.smap is not None and self.smap.level_numbers == smap.level_numbers
        connectors_same = self.smap is not None and self.smap.connectors == smap.connectors
        self.smap = smap
        self.places = PlaceTracker(smap, self.settings.place or PlaceSettings())
        self.destinations = destinations(smap)
        if not (same_levels and connectors_same):
            self._planner = None

    @property
    def planner(self) -> Any:
        """The route planner (created on the first route: its kernels take a while to load)."""
        if self._planner is None and self.smap is not None:
            from isana.planning.planner import PlannerSettings, RoutePlanner

            self._planner = RoutePlanner(self.smap, self.settings.planner or PlannerSettings())
        return self._planner

    @property
    def detector(self) -> Any:
        """The obstacle detector (created on the first depth frame)."""
        if self._detector is None:
            from isana.perception.detector import DetectionSettings, ObstacleDetector

            self._detector = ObstacleDetector(self.settings.detection or DetectionSettings())
        return self._detector

    @property
    def tracker(self) -> Any:
        """The multi-obstacle tracker in the map frame."""
        if self._tracker is None:
            from isana.tracking.tracker import Tracker, TrackerSettings

            self._tracker = Tracker(self.settings.tracker or TrackerSettings())
        return self._tracker

    def initial_state(self, pose: Pose | None = None, stamp_ns: int = 0) -> EngineState:
        """The state before the first frame: Idle, optionally at a known pose."""
        return EngineState(stamp_ns=stamp_ns, pose=pose,
                           last_pose_ns=stamp_ns if pose is not None else None)

    def destination_page(self, page: int) -> list[tuple[int, PlaceRef]]:
        """The keypad's numbered destinations on one page: [(digit, place), ...]."""
        start = page * DESTINATIONS_PER_PAGE
        chunk = self.destinations[start:start + DESTINATIONS_PER_PAGE]
        return [(i + 1, p) for i, p in enumerate(chunk)]

    @property
    def pages(self) -> int:
        """How many keypad pages the destination list fills."""
        return max(1, math.ceil(len(self.destinations) / DESTINATIONS_PER_PAGE))

    # -- the step -----------------------------------------------------------------------
    def step(self, state: EngineState, frame: Frame | None,
             commands: Sequence[Command] = ()) -> tuple[EngineState, list[Event]]:
        """Advance the engine by one frame (or by commands alone when ``frame`` is None)."""
        events: list[Event] = []
        now_ns = frame.stamp_ns if frame is not None else state.stamp_ns
        for cmd in commands:
            now_ns = max(now_ns, cmd.stamp_ns)
        state = replace(state, stamp_ns=now_ns)
        if frame is not None:
            state = self._localize(state, frame, events)
        for cmd in commands:
            state = self._handle_command(state, cmd, events)
        if frame is not None:
            state = replace(state, frames=state.frames + 1)
            state = self._perceive_and_track(state, frame, events)
            state = self._plan(state, events)
            state = self._guide_step(state, events)
            state = self._system_alerts(state, frame, events)
        return state, events

    # -- localize -----------------------------------------------------------------------
    def _localize(self, state: EngineState, frame: Frame, events: list[Event]) -> EngineState:
        pose = frame.pose
        if pose is None:
            return state
        pose = replace(pose, stamp_ns=frame.stamp_ns)
        events.append(Event(frame.stamp_ns, PoseRecord(pose.x_m, pose.y_m, pose.yaw_rad, pose.level)))
        if self.places is not None and self._place_due(pose):
            for ann in self.places.update(pose):
                self._say(events, replace(ann, stamp_ns=frame.stamp_ns))
        if state.localization_lost:
            self._say(events, say(phrase("alerts.localization_back", self.language),
                                  Priority.WARNING, frame.stamp_ns, key="localization"))
        return replace(state, pose=pose, last_pose_ns=frame.stamp_ns, localization_lost=False)

    def _place_due(self, pose: Pose) -> bool:
        """Place lookup at most every ``place_period_s`` unless the user moved or changed floor.

        Poses come at 30 Hz; the place (with its hysteresis of about a second) needs far fewer.
        """
        last = self._last_place_pose
        due = (last is None or pose.level != last.level
               or s_from_ns(pose.stamp_ns - last.stamp_ns) >= self.settings.place_period_s
               or math.hypot(pose.x_m - last.x_m, pose.y_m - last.y_m) >= PLACE_STEP_M)
        if due:
            self._last_place_pose = pose
        return due

    # -- perceive and track -------------------------------------------------------------
    def _perceive_and_track(self, state: EngineState, frame: Frame,
                            events: list[Event]) -> EngineState:
        if frame.depth is None or not self.settings.perceive or state.pose is None:
            return state
        from isana.perception.detector import obstacles_in_map_frame

        depth = frame.depth
        pose = state.pose
        detection = self.detector.detect(
            depth.depth, depth.intrinsics, depth_scale_m=depth.depth_scale_m,
            roll_rad=pose.roll_rad, pitch_rad=pose.pitch_rad, stamp_ns=frame.stamp_ns,
            known_top=self._known_structure(pose))
        obstacles = obstacles_in_map_frame(detection.obstacles, pose)
        dets = [(o.map_x_m, o.map_y_m, o.width_m, o.length_m) for o in obstacles
                if o.map_x_m is not None and o.map_y_m is not None]
        tracks = tuple(self.tracker.update(dets, frame.stamp_ns))
        events.append(Event(frame.stamp_ns, TracksRecord(tuple(obstacles), tracks)))
        state = replace(state, obstacles=tuple(obstacles), tracks=tracks,
                        depth_frames=state.depth_frames + 1,
                        free_directions_deg=tuple(float(d) for d in detection.free_directions_deg))
        self._obstacle_alerts(state, events)
        self._remember_obstacles(state)
        return state

    def _known_structure(self, pose: Pose) -> Any:
        """The detector's top-view cells that fall on the map's walls or furniture (or outside).

        Walls and furniture are already in the map: the planner knows them and announcing them
        as obstacles would be noise. Only what the map does not hold becomes an obstacle.
        """
        if self.smap is None or pose.level not in self.smap.level_numbers:
            return None
        import numpy as np

        static = self._static_masks.get(pose.level)
        if static is None:
            static = _dilated_blocked(self.smap.level(pose.level), self.settings.static_margin_m)
            self._static_masks[pose.level] = static
        grid = self.detector.grid
        if self._grid_centres is None:
            xs, zs = np.meshgrid(grid.x_centres_m(), grid.z_centres_m())
            self._grid_centres = (xs, zs)
        xs, zs = self._grid_centres
        lvl = self.smap.level(pose.level)
        c, s_ = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        mx = pose.x_m + zs * c + xs * s_
        my = pose.y_m + zs * s_ - xs * c
        cols = np.floor((mx - lvl.origin_x_m) / lvl.resolution_m).astype(np.int64)
        rows = np.floor((my - lvl.origin_y_m) / lvl.resolution_m).astype(np.int64)
        n_rows, n_cols = static.shape
        inside = (rows >= 0) & (rows < n_rows) & (cols >= 0) & (cols < n_cols)
        known = np.ones(xs.shape, dtype=bool)
        known[inside] = static[rows[inside], cols[inside]]
        return known

    def _obstacle_alerts(self, state: EngineState, events: list[Event]) -> None:
        nav = self.settings.navigator
        now = state.stamp_ns
        for obs in sorted(state.obstacles, key=lambda o: o.range_m):
            near_edge_m = max(0.0, obs.z_m - obs.length_m / 2)
            ahead = abs(obs.x_m) <= obs.width_m / 2 + 0.4
            what = phrase("alerts.head_level" if obs.head_level else "alerts.obstacle", self.language)
            if ahead and near_edge_m < nav.critical_range_m:
                kind, priority = "obstacle_critical", Priority.CRITICAL
            elif abs(math.degrees(obs.bearing_rad)) <= 45 and near_edge_m < nav.warning_range_m:
                kind, priority = "obstacle_warning", Priority.WARNING
            else:
                continue
            last = self._last_alert_ns.get(kind)
            if last is not None and s_from_ns(now - last) < nav.alert_repeat_s:
                return
            self._last_alert_ns[kind] = now
            words = self.wording
            text = words.phrase(f"alerts.{kind}", what=what, distance=words.distance(near_edge_m),
                                where=words.where(obs.bearing_rad))
            events.append(Event(now, AlertRecord("head_level" if obs.head_level else kind,
                                                 range_m=near_edge_m)))
            self._say(events, say(text, priority, now, key="obstacle", ttl_s=2.0))
            return

    # -- plan ---------------------------------------------------------------------------
    def _plan(self, state: EngineState, events: list[Event]) -> EngineState:
        if state.mode != "navi" or state.route is None or state.pose is None or state.arrived:
            return state
        policy = self._replan_policy()
        confirmed = [t for t in state.tracks if t.confirmed]
        guide = self._guide
        decision = policy.assess(state.route, state.pose, confirmed, None, state.stamp_ns,
                                 next_index=guide.next_index if guide is not None else None)
        blocked_now = decision in ("alert", "replan") and policy.last is not None \
            and bool(policy.last.blocking)
        if blocked_now and not self._route_blocked:
            events.append(Event(state.stamp_ns, AlertRecord("route_blocked")))
        self._route_blocked = blocked_now
        if decision == "alert":
            return state
        if decision in ("replan", "reroute"):
            blocked = self._blocking_discs(state, policy.last.blocking if policy.last else ())
            remembered = self._remembered_obstacles(state)
            route = None
            if remembered:  # first around what blocks now *and* what stood in the way before
                route = self._route_to(state, reason=decision, extra_blocked=blocked + remembered,
                                       events=events, quiet=True)
            if route is None:
                route = self._route_to(state, reason=decision, extra_blocked=blocked, events=events)
            if route is None:
                return state
            key = "navi.replanned" if decision == "replan" else "navi.rerouted"
            self._say(events, say(phrase(key, self.language), Priority.WARNING, state.stamp_ns,
                                  key="route"))
            return self._start_guide(replace(state, route=route, replans=state.replans + 1),
                                     route, events, describe=False)
        return state

    def _replan_policy(self) -> Any:
        if self._policy is None:
            from isana.planning.replan import ReplanPolicy

            self._policy = ReplanPolicy(self.planner.settings)
        return self._policy

    def _remember_obstacles(self, state: EngineState) -> None:
        """Keep standing obstacles in the navigation graph after they leave the camera's view.

        The paper puts detected obstacles into the global grid for path planning (section 5.3);
        without memory a re-plan around one blocked corridor forgets the chair in the other and
        the route swings back and forth. Only obstacles that a confirmed, standing track explains
        are remembered (a person walking will be elsewhere); each is kept as the small discs that
        cover its footprint, so a thin sign on a wall does not close the corridor beside it.
        """
        if state.pose is None:
            return
        nav = self.settings.navigator
        standing = [t for t in state.tracks
                    if t.confirmed and math.hypot(t.vx_mps, t.vy_mps) <= nav.static_speed_mps]
        for obs in state.obstacles:
            if obs.map_x_m is None or obs.map_y_m is None:
                continue
            if not any(math.hypot(t.x_m - obs.map_x_m, t.y_m - obs.map_y_m) <= MATCH_M for t in standing):
                continue
            for x, y, r in covering_discs(obs, state.pose):
                key = (state.pose.level, round(x / 0.25), round(y / 0.25))
                self._obstacle_memory[key] = (x, y, r, state.stamp_ns)
        horizon_ns = round(nav.obstacle_memory_s * 1e9)
        for key in [k for k, v in self._obstacle_memory.items() if state.stamp_ns - v[3] > horizon_ns]:
            del self._obstacle_memory[key]
        while len(self._obstacle_memory) > nav.obstacle_memory_cap:
            oldest = min(self._obstacle_memory, key=lambda k: self._obstacle_memory[k][3])
            del self._obstacle_memory[oldest]

    def _blocking_discs(self, state: EngineState,
                        blocking: Sequence[tuple[float, float, float]]) -> list[tuple[float, float, float]]:
        """What blocks, as discs for the planner: an obstacle in view by the discs covering its
        footprint (not one disc around its diagonal), anything else (a predicted position) as is."""
        out: list[tuple[float, float, float]] = []
        for bx, by, br in blocking:
            seen = [o for o in state.obstacles if o.map_x_m is not None and o.map_y_m is not None
                    and math.hypot(o.map_x_m - bx, o.map_y_m - by) <= br + MATCH_M]
            if seen and state.pose is not None:
                for obs in seen:
                    out.extend(covering_discs(obs, state.pose))
            else:
                out.append((bx, by, br))
        return out

    def _remembered_obstacles(self, state: EngineState) -> list[tuple[float, float, float]]:
        """Standing obstacles seen recently on the user's level, as (x, y, radius) discs."""
        if state.pose is None:
            return []
        return [(x, y, r) for (level, _i, _j), (x, y, r, _t) in sorted(self._obstacle_memory.items())
                if level == state.pose.level]

    def _route_to(self, state: EngineState, *, reason: str,
                  extra_blocked: Sequence[tuple[float, float, float]] = (),
                  events: list[Event], quiet: bool = False) -> Route | None:
        from isana.errors import PlanningError

        assert state.pose is not None and state.destination is not None
        dest = state.destination
        try:
            route = self.planner.plan(
                Waypoint(state.pose.x_m, state.pose.y_m, state.pose.level),
                Waypoint(dest.x_m, dest.y_m, dest.level),
                reason=reason, destination=dest.name, extra_blocked=extra_blocked)
        except PlanningError as err:
            if not quiet:
                self._say(events, say(phrase("navi.no_route", self.language, name=dest.name,
                                             reason=str(err)), Priority.WARNING, state.stamp_ns))
            return None
        events.append(Event(state.stamp_ns, RouteRecord(
            route.waypoints, route.length_m, reason, route.turns, dest.name)))  # type: ignore[arg-type]
        return route

    def _start_guide(self, state: EngineState, route: Route, events: list[Event], *,
                     describe: bool) -> EngineState:
        from isana.guidance.route_guide import GuideSettings, RouteGuide

        self._guide = RouteGuide(route, self.settings.guide or GuideSettings(), smap=self.smap,
                                 destination=self.spoken_name(state.destination)
                                 if state.destination else None)
        if self._policy is not None and route.reason == "start":
            self._policy.reset()
        if describe:
            for ann in self._guide.describe(state.pose):
                self._say(events, replace(ann, stamp_ns=state.stamp_ns))
        return state

    # -- guide --------------------------------------------------------------------------
    def _guide_step(self, state: EngineState, events: list[Event]) -> EngineState:
        if state.mode != "navi" or self._guide is None or state.pose is None:
            return replace(state, haptic=None)
        for ann in self._guide.update(state.pose):
            self._say(events, replace(ann, stamp_ns=state.stamp_ns))
        cue = self._haptic(self._guide.heading_error_rad(state.pose))
        if self.settings.speak_cue:
            self._speak_cue(state, cue, events)
        state = replace(state, haptic=cue)
        if self._guide.arrived:
            dest = state.destination.name if state.destination else None
            events.append(Event(state.stamp_ns, ArrivedRecord(dest)))
            state = replace(state, mode="idle", arrived=True, haptic=None)
            self._guide = None
        return state

    def _speak_cue(self, state: EngineState, cue: HapticCue, events: list[Event]) -> None:
        """The motors in words ("turn left, a little more"), only when the cue changes."""
        from isana.guidance.cane import cue_phrase

        text = cue_phrase(cue)
        if text == self._last_cue_text:
            return
        last = self._last_alert_ns.get("cue")
        if last is not None and s_from_ns(state.stamp_ns - last) < CUE_REPEAT_S and cue.side != "none":
            return
        self._last_cue_text = text
        self._last_alert_ns["cue"] = state.stamp_ns
        self._say(events, say(text[:1].upper() + text[1:] + ".", Priority.GUIDANCE, state.stamp_ns,
                              key="cue", ttl_s=1.0))

    def _haptic(self, error_rad: float) -> HapticCue:
        from isana.guidance.cane import HapticSettings, haptic_cue

        return haptic_cue(error_rad, self.settings.haptic or HapticSettings())

    # -- system alerts ------------------------------------------------------------------
    def _system_alerts(self, state: EngineState, frame: Frame, events: list[Event]) -> EngineState:
        nav = self.settings.navigator
        if (state.mode == "navi" and not state.localization_lost and state.last_pose_ns is not None
                and s_from_ns(frame.stamp_ns - state.last_pose_ns) > nav.localization_lost_s):
            events.append(Event(frame.stamp_ns, AlertRecord("localization_lost")))
            self._say(events, say(phrase("alerts.localization_lost", self.language),
                                  Priority.CRITICAL, frame.stamp_ns, key="localization"))
            state = replace(state, localization_lost=True)
        battery = frame.battery_fraction
        if battery is not None:
            if battery < nav.low_battery_fraction and not state.battery_warned:
                events.append(Event(frame.stamp_ns, AlertRecord("low_battery",
                                                                battery_fraction=battery)))
                self._say(events, say(phrase("alerts.low_battery", self.language,
                                             percent=round(battery * 100)),
                                      Priority.WARNING, frame.stamp_ns, key="battery"))
                state = replace(state, battery_warned=True)
            elif battery >= nav.low_battery_fraction + 0.05:
                state = replace(state, battery_warned=False)
        return state

    def sensor_lost(self, state: EngineState, stamp_ns: int) -> tuple[EngineState, list[Event]]:
        """The source stopped delivering frames: alert at once (called by the runner)."""
        events = [Event(stamp_ns, AlertRecord("sensor_lost"))]
        self._say(events, say(phrase("alerts.sensor_lost", self.language), Priority.CRITICAL,
                              stamp_ns, key="sensor"))
        return replace(state, stamp_ns=max(state.stamp_ns, stamp_ns)), events

    # -- commands -----------------------------------------------------------------------
    def _handle_command(self, state: EngineState, cmd: Command, events: list[Event]) -> EngineState:
        now = state.stamp_ns
        events.append(Event(now, CommandRecord(cmd.source, cmd.action, cmd.key, cmd.destination,
                                               cmd.value)))
        lang = self.language
        action = cmd.action
        if action == "where_am_i":
            if state.pose is None:
                text = phrase("idle.no_pose", lang)
            elif self.places is None:
                text = phrase("idle.no_map", lang, x=round(state.pose.x_m, 1),
                              y=round(state.pose.y_m, 1))
            else:
                text = self.places.describe(state.pose)
            self._say(events, say(text, Priority.INFO, now, key="where"))
        elif action == "whats_around":
            self._say(events, say(self._around_text(state), Priority.INFO, now, key="around"))
        elif action == "select":
            return self._select(state, cmd.value, events)
        elif action in ("confirm", "navigate"):
            if action == "navigate" and cmd.destination is not None:
                return self._navigate_to_name(state, cmd.destination, events)
            if state.selection is None:
                if state.mode == "idle":
                    self._say(events, say(phrase("idle.nothing_selected", lang), Priority.INFO, now))
                return state
            page = self.destination_page(state.page)
            place = dict(page).get(state.selection)
            if place is None:
                return state
            return self._navigate(state, place, events)
        elif action in ("reset", "cancel", "stop"):
            if state.mode == "navi":
                self._guide = None
                self._say(events, say(phrase("navi.cancelled", lang), Priority.GUIDANCE, now,
                                      key="mode"))
                return replace(state, mode="idle", route=None, destination=None, selection=None,
                               haptic=None)
            if state.selection is not None:
                self._say(events, say(phrase("idle.selection_cleared", lang), Priority.INFO, now))
            return replace(state, selection=None)
        elif action == "how_far":
            if self._guide is not None and state.pose is not None:
                text = self._guide.how_far_text(state.pose)
            else:
                text = phrase("navi.no_destination", lang)
            self._say(events, say(text, Priority.INFO, now, key="how_far"))
        elif action == "repeat":
            if self._guide is not None:
                self._say(events, say(self._guide.repeat_text(), Priority.GUIDANCE, now,
                                      key="guidance"))
            else:
                events.append(Event(now, Repeat()))
        elif action == "confirm_rotation":
            if state.pose is not None:
                self._say(events, say(phrase("navi.heading_set", lang), Priority.INFO, now))
                return replace(state, heading_ref_rad=state.pose.yaw_rad)
        elif action in ("louder", "quieter"):
            events.append(Event(now, ChangeVolume(+1 if action == "louder" else -1)))
            self._say(events, say(phrase(f"settings.{action}", lang), Priority.INFO, now,
                                  key="settings"))
        elif action in ("verbosity_up", "verbosity_down"):
            names = phrase_list("settings.verbosity_names", lang)
            level = self.settings.verbosity + (1 if action == "verbosity_up" else -1)
            level = min(max(level, 0), len(names) - 1)
            self.settings = replace(self.settings, verbosity=level)
            events.append(Event(now, SetVerbosity(level)))
            self._say(events, say(phrase("settings.verbosity", lang, level=level, name=names[level]),
                                  Priority.INFO, now, key="settings"))
        elif action == "help":
            self._say(events, say(phrase("help.keys", lang), Priority.INFO, now, key="help"))
            self._say(events, say(phrase("help.voice", lang), Priority.INFO, now, key="help_voice"))
        elif action == "list_destinations":
            self._announce_page(state, events)
        return state

    def _select(self, state: EngineState, digit: int | None, events: list[Event]) -> EngineState:
        lang, now = self.language, state.stamp_ns
        if digit is None:
            return state
        if digit == 0:
            page = (state.page + 1) % self.pages
            state = replace(state, page=page, selection=None)
            self._announce_page(state, events)
            return state
        page = dict(self.destination_page(state.page))
        place = page.get(digit)
        if place is None:
            self._say(events, say(phrase("idle.no_candidate", lang, number=digit, count=len(page)),
                                  Priority.INFO, now, key="select"))
            return state
        self._say(events, say(phrase("idle.candidate", lang, number=digit, name=self.spoken_name(place)),
                              Priority.INFO, now, key="select"))
        return replace(state, selection=digit)

    def _announce_page(self, state: EngineState, events: list[Event]) -> None:
        items = ", ".join(f"{n} {self.spoken_name(p)}" for n, p in self.destination_page(state.page))
        text = phrase("idle.destination_list", self.language, items=items)
        if self.pages > 1:
            text += " " + phrase("idle.more_destinations", self.language, page=state.page + 1,
                                 pages=self.pages)
        self._say(events, say(text, Priority.INFO, state.stamp_ns, key="list"))

    def _navigate_to_name(self, state: EngineState, name: str, events: list[Event]) -> EngineState:
        from isana.errors import PlanningError
        from isana.mapping.places import resolve_place

        if self.smap is None:
            self._say(events, say(phrase("navi.no_map", self.language), Priority.INFO, state.stamp_ns))
            return state
        try:
            place = resolve_place(self.smap, name, level=state.pose.level if state.pose else None)
        except PlanningError as err:
            self._say(events, say(str(err), Priority.INFO, state.stamp_ns))
            return state
        return self._navigate(state, place, events)

    def _navigate(self, state: EngineState, place: PlaceRef, events: list[Event]) -> EngineState:
        lang, now = self.language, state.stamp_ns
        if state.pose is None:
            self._say(events, say(phrase("idle.no_pose", lang), Priority.INFO, now))
            return state
        state = replace(state, destination=place, selection=None, arrived=False)
        route = self._route_to(state, reason="start", events=events)
        if route is None:
            return replace(state, destination=None)
        self._say(events, say(phrase("navi.start", lang, name=self.spoken_name(place)), Priority.GUIDANCE,
                              now, key="mode"))
        state = replace(state, mode="navi", route=route)
        return self._start_guide(state, route, events, describe=True)

    # -- wording helpers ----------------------------------------------------------------
    def _around_text(self, state: EngineState) -> str:
        parts: list[str] = []
        if state.pose is not None and self.places is not None:
            parts.append(self.places.around(state.pose, 5.0))
        if state.obstacles:
            nearest = min(state.obstacles, key=lambda o: o.range_m)
            parts.append(self.obstacle_text(nearest, nearest.range_m))
        else:
            parts.append(phrase("alerts.nothing_around", self.language))
        return " ".join(p for p in parts if p)

    @property
    def wording(self) -> Wording:
        """Distances and directions in the user's current settings (units, clock or left/right)."""
        guide = self.settings.guide
        if guide is None:
            return Wording(language=self.language)
        return Wording.of(guide)

    def obstacle_text(self, obs: Obstacle, distance_m: float) -> str:
        """One obstacle in words: "Head-level obstacle at 1 o'clock, 4 steps." / "... on your right"."""
        return self.wording.obstacle(obs, distance_m)

    def distance_words(self, distance_m: float) -> str:
        """A distance in the user's units (steps, feet or metres)."""
        return self.wording.distance(distance_m)


    @staticmethod
    def spoken_name(place: PlaceRef) -> str:
        """How a place is said: "room 601" for a numbered room, else its own name."""
        return f"room {place.name}" if place.kind == "room" and place.name[:1].isdigit() else place.name

    @staticmethod
    def _say(events: list[Event], ann: Announcement) -> None:
        if ann.priority == Priority.LOCATION and ann.ttl_s is None:
            ann = replace(ann, ttl_s=LOCATION_TTL_S)  # a stale "you are in ..." is wrong
        events.append(Event(ann.stamp_ns, Say(ann)))

    # -- for screens ----------------------------------------------------------------------
    def heading_error(self, state: EngineState) -> float | None:
        """Heading error toward the next waypoint (radians, + = turn left), if navigating."""
        if self._guide is None or state.pose is None:
            return None
        nxt = self._guide.next_waypoint
        if nxt is None:
            return None
        return heading_error_rad(state.pose, nxt.x_m, nxt.y_m)

    @property
    def guide(self) -> Any:
        """The route guide in force (None in Idle)."""
        return self._guide


def covering_discs(obs: Obstacle, pose: Pose, min_radius_m: float = 0.15) -> list[tuple[float, float, float]]:
    """Discs (map frame) along the long axis of an obstacle's user-frame footprint that cover it."""
    from isana.geometry import user_to_map

    long_m, short_m = max(obs.width_m, obs.length_m), min(obs.width_m, obs.length_m)
    radius = max(min_radius_m, short_m / 2)
    n = max(1, math.ceil(long_m / (2 * radius)))
    along_x = obs.width_m >= obs.length_m
    discs = []
    for i in range(n):
        offset = -long_m / 2 + (i + 0.5) * long_m / n
        x_u, z_u = (obs.x_m + offset, obs.z_m) if along_x else (obs.x_m, obs.z_m + offset)
        mx, my = user_to_map(pose, x_u, z_u)
        # the disc must reach the corners of its slice of the box
        discs.append((mx, my, math.hypot(radius, long_m / (2 * n))))
    return discs


def _dilated_blocked(level: Any, margin_m: float) -> Any:
    """The level's walls and furniture grown by ``margin_m`` (bool grid)."""
    import cv2
    import numpy as np

    radius = max(0, math.ceil(margin_m / level.resolution_m))
    blocked = np.asarray(level.blocked, dtype=np.uint8)
    if radius == 0:
        return blocked.astype(bool)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    return cv2.dilate(blocked, kernel).astype(bool)
