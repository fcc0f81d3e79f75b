"""The Idle / Navi-aid state machine of the paper's Fig. 9: what each command does.

Idle: the user is told where they are and picks a destination (keypad digits select from a
numbered list, Enter confirms; a voice "take me to ..." goes at once, or, when the recognizer
was unsure (``Command.confirm_first``), is said back — "Room 409. Say yes or press Enter." — and
waits for confirm or cancel). Navi-aid: a route is in force (the route stage guides, re-plans
and alerts) until arrival, "stop", "cancel" or Escape. Commands are dispatched through a table
from :class:`~isana.types.Action` to handler; actions the engine only logs (the trainer's walking
keys, push-to-talk, ...) have no entry.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from isana.guidance.alerts import spoken
from isana.guidance.wording import Wording, say
from isana.records import ChangeVolume, Event, Repeat, SetVerbosity
from isana.state import EngineState, Mode
from isana.types import Action, Command, Priority

if TYPE_CHECKING:
    from isana.guidance.route_stage import RouteStage
    from isana.localization.localizer import Localizer
    from isana.mapping.model import SemanticMap
    from isana.mapping.places import PlaceRef

__all__ = [
    "DESTINATIONS_PER_PAGE",
    "Mode",
    "Navigator",
    "NavigatorSettings",
    "spoken_name",
]

#: keypad digits 1..9 select; 0 turns the page
DESTINATIONS_PER_PAGE = 9

Handler = Callable[["Navigator", EngineState, Command, Wording, list[Event]], EngineState]


@dataclass(frozen=True, slots=True)
class NavigatorSettings:
    """How the state machine and its alerts behave (all times in seconds of engine time)."""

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
    #: the same obstacle, the user no nearer to it, is said again only after this time
    alert_hold_s: float = 20.0
    #: standing obstacles stay in the navigation graph this long after they were last seen
    obstacle_memory_s: float = 60.0
    #: a track slower than this counts as standing (m/s)
    static_speed_mps: float = 0.3
    #: at most this many remembered obstacles (the oldest are forgotten first)
    obstacle_memory_cap: int = 200


def spoken_name(place: PlaceRef) -> str:
    """How a place is said: "room 601" for a numbered room, else its own name."""
    return f"room {place.name}" if place.kind == "room" and place.name[:1].isdigit() else place.name


def _info(events: list[Event], text: str, stamp_ns: int, key: str | None = None) -> None:
    events.append(spoken(say(text, Priority.INFO, stamp_ns, key=key)))


class Navigator:
    """Idle / Navi-aid: selection, paging, destinations said back, and every command's answer."""

    def __init__(self, smap: SemanticMap | None, localizer: Localizer, route: RouteStage) -> None:
        self.localizer = localizer
        self.route = route
        self.smap: SemanticMap | None = None
        self.destinations: list[PlaceRef] = []
        #: the verbosity the last +/- asked for (the engine's settings follow it)
        self.verbosity = 1
        #: the front end's own key list (the app's key table), said for help instead of the
        #: short summary of the wording, so help is said once and whole
        self.help_keys: str | None = None
        self._blocked_ns = -(10**18)
        if smap is not None:
            self.replace_map(smap)

    def replace_map(self, smap: SemanticMap) -> None:
        """Use an edited map: destinations are listed again."""
        from isana.mapping.places import destinations

        self.smap = smap
        self.destinations = destinations(smap)

    # -- the keypad's numbered list -----------------------------------------------------------
    def destination_page(self, page: int) -> list[tuple[int, PlaceRef]]:
        """The keypad's numbered destinations on one page: [(digit, place), ...]."""
        start = page * DESTINATIONS_PER_PAGE
        chunk = self.destinations[start:start + DESTINATIONS_PER_PAGE]
        return [(i + 1, p) for i, p in enumerate(chunk)]

    @property
    def pages(self) -> int:
        """How many keypad pages the destination list fills."""
        return max(1, math.ceil(len(self.destinations) / DESTINATIONS_PER_PAGE))

    # -- commands ---------------------------------------------------------------------------
    def handle(self, state: EngineState, cmd: Command, words: Wording,
               events: list[Event]) -> EngineState:
        """Answer one command (the caller has logged it)."""
        handler = _HANDLERS.get(cmd.action)
        return state if handler is None else handler(self, state, cmd, words, events)

    def _where_am_i(self, state: EngineState, cmd: Command, words: Wording,
                    events: list[Event]) -> EngineState:
        places = self.localizer.places
        if state.pose is None:
            text = words.phrase("idle.no_pose")
        elif places is None:
            text = words.phrase("idle.no_map", x=round(state.pose.x_m, 1), y=round(state.pose.y_m, 1))
        else:
            text = places.describe(state.pose)
        _info(events, text, state.stamp_ns, "where")
        return state

    def _whats_around(self, state: EngineState, cmd: Command, words: Wording,
                      events: list[Event]) -> EngineState:
        parts: list[str] = []
        places = self.localizer.places
        if state.pose is not None and places is not None:
            parts.append(places.around(state.pose, 5.0))
        if state.obstacles:
            nearest = min(state.obstacles, key=lambda o: o.range_m)
            parts.append(words.obstacle(nearest, nearest.range_m))
        else:
            parts.append(words.phrase("alerts.nothing_around"))
        _info(events, " ".join(p for p in parts if p), state.stamp_ns, "around")
        return state

    def _select(self, state: EngineState, cmd: Command, words: Wording,
                events: list[Event]) -> EngineState:
        digit = cmd.value
        if digit is None:
            return state
        if digit == 0:
            state = replace(state, page=(state.page + 1) % self.pages, selection=None, pending=None)
            self._announce_page(state, words, events)
            return state
        page = dict(self.destination_page(state.page))
        place = page.get(digit)
        if place is None:
            _info(events, words.phrase("idle.no_candidate", number=digit, count=len(page)),
                  state.stamp_ns, "select")
            return state
        _info(events, words.phrase("idle.candidate", number=digit, name=spoken_name(place)),
              state.stamp_ns, "select")
        return replace(state, selection=digit, pending=None)

    def _confirm(self, state: EngineState, cmd: Command, words: Wording,
                 events: list[Event]) -> EngineState:
        if cmd.action == Action.NAVIGATE and cmd.destination is not None:
            return self._navigate_to_name(state, cmd, words, events)
        if state.pending is not None:
            return self._navigate(state, state.pending, words, events)
        if state.selection is None:
            if state.mode == "idle":
                _info(events, words.phrase("idle.nothing_selected"), state.stamp_ns)
            return state
        place = dict(self.destination_page(state.page)).get(state.selection)
        return state if place is None else self._navigate(state, place, words, events)

    def _cancel(self, state: EngineState, cmd: Command, words: Wording,
                events: list[Event]) -> EngineState:
        if state.pending is not None:
            _info(events, words.phrase("idle.confirm_dropped"), state.stamp_ns, "select")
            return replace(state, pending=None)
        if state.mode == "navi":
            self.route.cancel()
            events.append(spoken(say(words.phrase("navi.cancelled"), Priority.GUIDANCE,
                                     state.stamp_ns, key="mode")))
            return replace(state, mode="idle", route=None, destination=None, selection=None,
                           haptic=None)
        if state.selection is not None:
            _info(events, words.phrase("idle.selection_cleared"), state.stamp_ns)
        return replace(state, selection=None)

    def _how_far(self, state: EngineState, cmd: Command, words: Wording,
                 events: list[Event]) -> EngineState:
        guide = self.route.guide
        if guide is not None and state.pose is not None:
            text = guide.how_far_text(state.pose)
        else:
            text = words.phrase("navi.no_destination")
        _info(events, text, state.stamp_ns, "how_far")
        return state

    def _repeat(self, state: EngineState, cmd: Command, words: Wording,
                events: list[Event]) -> EngineState:
        guide = self.route.guide
        if guide is not None:
            events.append(spoken(replace(say(guide.repeat_text(), Priority.GUIDANCE, state.stamp_ns,
                                             key="guidance"), requested=True)))
        else:
            events.append(Event(state.stamp_ns, Repeat()))
        return state

    def _blocked_step(self, state: EngineState, cmd: Command, words: Wording,
                      events: list[Event]) -> EngineState:
        """The walker refused a step: said at once with the way on (guide), or just the word."""
        guide, pose = self.route.guide, state.pose
        obstacle = cmd.text == "obstacle"
        if guide is not None and pose is not None:
            ann = guide.blocked(replace(pose, stamp_ns=state.stamp_ns), obstacle=obstacle)
            if ann is not None:
                events.append(spoken(ann))
        elif state.stamp_ns - self._blocked_ns >= 1_000_000_000:  # at most once a second
            self._blocked_ns = state.stamp_ns
            text = words.book.text("blocked.obstacle" if obstacle else "blocked.wall")
            events.append(spoken(replace(say(text, Priority.GUIDANCE, state.stamp_ns, key="blocked",
                                             ttl_s=1.0), kind="confirm", requested=True)))
        return state

    def _confirm_rotation(self, state: EngineState, cmd: Command, words: Wording,
                          events: list[Event]) -> EngineState:
        if state.pose is None:
            return state
        _info(events, words.phrase("navi.heading_set"), state.stamp_ns)
        return replace(state, heading_ref_rad=state.pose.yaw_rad)

    def _volume(self, state: EngineState, cmd: Command, words: Wording,
                events: list[Event]) -> EngineState:
        louder = cmd.action == Action.LOUDER
        events.append(Event(state.stamp_ns, ChangeVolume(+1 if louder else -1)))
        _info(events, words.phrase("settings.louder" if louder else "settings.quieter"),
              state.stamp_ns, "settings")
        return state

    def _verbosity(self, state: EngineState, cmd: Command, words: Wording,
                   events: list[Event]) -> EngineState:
        names = words.phrase_list("settings.verbosity_names")
        level = self.verbosity + (1 if cmd.action == Action.VERBOSITY_UP else -1)
        self.verbosity = min(max(level, 0), len(names) - 1)
        events.append(Event(state.stamp_ns, SetVerbosity(self.verbosity)))
        _info(events, words.phrase("settings.verbosity", level=self.verbosity,
                                   name=names[self.verbosity]), state.stamp_ns, "settings")
        return state

    def _help(self, state: EngineState, cmd: Command, words: Wording,
              events: list[Event]) -> EngineState:
        _info(events, self.help_keys or words.phrase("help.keys"), state.stamp_ns, "help")
        _info(events, words.phrase("help.voice"), state.stamp_ns, "help_voice")
        return state

    def _list_destinations(self, state: EngineState, cmd: Command, words: Wording,
                           events: list[Event]) -> EngineState:
        self._announce_page(state, words, events)
        return state

    # -- helpers ----------------------------------------------------------------------------
    def _announce_page(self, state: EngineState, words: Wording, events: list[Event]) -> None:
        items = ", ".join(f"{n} {spoken_name(p)}" for n, p in self.destination_page(state.page))
        text = words.phrase("idle.destination_list", items=items)
        if self.pages > 1:
            text += " " + words.phrase("idle.more_destinations", page=state.page + 1, pages=self.pages)
        _info(events, text, state.stamp_ns, "list")

    def _navigate_to_name(self, state: EngineState, cmd: Command, words: Wording,
                          events: list[Event]) -> EngineState:
        from isana.errors import PlanningError
        from isana.mapping.places import resolve_place

        assert cmd.destination is not None
        if self.smap is None:
            _info(events, words.phrase("navi.no_map"), state.stamp_ns)
            return state
        try:
            place = resolve_place(self.smap, cmd.destination,
                                  level=state.pose.level if state.pose else None)
        except PlanningError as err:
            _info(events, str(err), state.stamp_ns)
            return state
        if cmd.confirm_first:
            name = spoken_name(place)
            _info(events, words.phrase("idle.confirm_destination", name=name[:1].upper() + name[1:]),
                  state.stamp_ns, "select")
            return replace(state, pending=place, selection=None)
        return self._navigate(state, place, words, events)

    def _navigate(self, state: EngineState, place: PlaceRef, words: Wording,
                  events: list[Event]) -> EngineState:
        if state.pose is None:
            _info(events, words.phrase("idle.no_pose"), state.stamp_ns)
            return state
        return self.route.start(state, place, spoken_name(place), words, events)


_HANDLERS: dict[Action, Handler] = {
    Action.WHERE_AM_I: Navigator._where_am_i,
    Action.WHATS_AROUND: Navigator._whats_around,
    Action.SELECT: Navigator._select,
    Action.CONFIRM: Navigator._confirm,
    Action.NAVIGATE: Navigator._confirm,
    Action.RESET: Navigator._cancel,
    Action.CANCEL: Navigator._cancel,
    Action.STOP: Navigator._cancel,
    Action.HOW_FAR: Navigator._how_far,
    Action.REPEAT: Navigator._repeat,
    Action.CONFIRM_ROTATION: Navigator._confirm_rotation,
    Action.BLOCKED_STEP: Navigator._blocked_step,
    Action.LOUDER: Navigator._volume,
    Action.QUIETER: Navigator._volume,
    Action.VERBOSITY_UP: Navigator._verbosity,
    Action.VERBOSITY_DOWN: Navigator._verbosity,
    Action.HELP: Navigator._help,
    Action.LIST_DESTINATIONS: Navigator._list_destinations,
}
