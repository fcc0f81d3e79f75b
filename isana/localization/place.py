"""Semantic localization: a map-frame pose → the place the user is in, in words (paper §4.3).

:class:`PlaceTracker` turns a stream of poses into location events for the speech queue
("You are in the Lobby", "passing room 605"), raised only on change. A boundary between two
regions does not make the answer flicker: the place changes only once the user is
``enter_depth_m`` inside the new region (or a small room's half depth), or has stayed in it for
``confirm_s``; door cells and walls between regions keep the previous place.

It also answers "where am I" (:meth:`PlaceTracker.describe`, always beginning "You are") and
"what is around" (:meth:`PlaceTracker.around`: doors, points of interest and connectors with
distance and clock direction).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from isana.errors import PlanningError
from isana.geometry import bearing_to_clock, map_to_user
from isana.mapping.model import Door, LevelMap, Region, SemanticMap
from isana.mapping.places import resolve_place
from isana.types import Announcement, Pose, Priority

__all__ = [
    "MapPoint",
    "PlaceSettings",
    "PlaceTracker",
    "format_distance",
    "locate_spoken_place",
    "region_name",
]

DistanceUnit = Literal["steps", "feet", "meters"]
_FOOT_M = 0.3048
_NS_PER_S = 1_000_000_000


@dataclass(frozen=True, slots=True)
class PlaceSettings:
    """How eagerly places change and how places are spoken."""

    enter_depth_m: float = 0.5
    """Distance inside a new region (from its boundary) before the place changes."""
    confirm_s: float = 1.5
    """...or time spent continuously in the new region (for narrow rooms and slow walkers)."""
    pass_m: float = 1.5
    """Announce "passing room 605" when the user passes this close to its door (or a POI)."""
    rearm_m: float = 3.0
    """A door or POI is announced again only after the user has been this far from it."""
    passed_m: float = 0.2
    """The user has passed a door once they are this much farther than their closest approach."""
    near_m: float = 3.0
    """describe(): doors and POIs within this distance are "near"."""
    at_door_m: float = 1.0
    """describe(): outside every region but this close to a door, the user is "at the door"."""
    around_m: float = 5.0
    """around(): the default radius."""
    around_max_items: int = 3
    """around(): the nearest this many are said (about 2.5 s each); asking again says the next."""
    around_more_s: float = 30.0
    """around() asked again within this time, less than ``around_same_m`` from where it was
    asked, goes on with what was not said yet (0: always from the nearest)."""
    around_same_m: float = 1.0
    distance_unit: DistanceUnit = "steps"
    step_m: float = 0.7
    ttl_s: float = 4.0
    """Location events expire if the speech queue cannot start them within this time."""


@dataclass(frozen=True, slots=True)
class MapPoint:
    """A named map point (a door, POI or connector) for control points and lookups."""

    name: str
    x_m: float
    y_m: float
    level: int
    kind: str


def region_name(region: Region | None) -> str:
    """How a region is spoken: "room 601", "the Lobby", "the hallway", "an unmapped area"."""
    if region is None:
        return "an unmapped area"
    label = (region.label or "").strip()
    if region.kind == "room" and label:
        if label.lower().startswith("room "):
            return "room " + label[5:].strip()
        if any(ch.isdigit() for ch in label):
            # "601" -> "room 601"; a numbered name ("Elevator 1", "Stair 2") takes no article
            return f"room {label}" if " " not in label else label
        return f"the {label}"
    if region.kind == "hallway":
        return f"the {label}" if label else "the hallway"
    if label:
        return f"the {label}"
    return "an unmapped area"


def format_distance(distance_m: float, unit: DistanceUnit = "steps", step_m: float = 0.7) -> str:
    """A spoken distance: "3 steps", "10 feet", "2.5 meters" (never zero steps).

    Steps and feet are whole numbers, rounded to 5 from 20 up, as the guidance phrasebook
    (:meth:`isana.guidance.phrases.Phrasebook.distance`) words them.
    """
    if unit in ("steps", "feet"):
        raw = distance_m / (step_m if unit == "steps" else _FOOT_M)
        n = max(1, round(raw))
        if n >= 20:
            n = 5 * round(raw / 5)
        if unit == "steps":
            return f"{n} step" if n == 1 else f"{n} steps"
        return f"{n} foot" if n == 1 else f"{n} feet"
    value = round(distance_m, 1) if distance_m < 10 else round(distance_m)
    return f"{value:g} meter" if value == 1 else f"{value:g} meters"


@dataclass(slots=True)
class _LevelIndex:
    """Per-level lookups computed once: depth inside regions and door names."""

    lvl: LevelMap
    depth_m: np.ndarray
    max_depth_m: dict[int, float]


def _build_index(lvl: LevelMap) -> _LevelIndex:
    import cv2  # exact Euclidean distances (DIST_MASK_PRECISE), already loaded by perception

    ids = np.asarray(lvl.region_ids)
    boundary = np.zeros(ids.shape, dtype=bool)
    boundary[0, :] = boundary[-1, :] = True
    boundary[:, 0] = boundary[:, -1] = True
    boundary[1:, :] |= ids[1:, :] != ids[:-1, :]
    boundary[:-1, :] |= ids[:-1, :] != ids[1:, :]
    boundary[:, 1:] |= ids[:, 1:] != ids[:, :-1]
    boundary[:, :-1] |= ids[:, :-1] != ids[:, 1:]
    inside = (~boundary).astype(np.uint8)
    depth = cv2.distanceTransform(inside, cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float64)
    depth = depth * lvl.resolution_m + 0.5 * lvl.resolution_m
    max_depth: dict[int, float] = {}
    if lvl.regions:
        n = len(lvl.regions)
        maxima = np.zeros(n, dtype=np.float64)
        inside_regions = (ids >= 0) & (ids < n)
        np.maximum.at(maxima, ids[inside_regions], depth[inside_regions])
        max_depth = {i: float(m) for i, m in enumerate(maxima)}
    return _LevelIndex(lvl, depth, max_depth)


@dataclass(slots=True)
class _Mark:
    """Passing state of one door or POI."""

    armed: bool = True
    closest_m: float = math.inf


@dataclass(slots=True)
class _State:
    place: tuple[int, int] | None = None  # (level, region id)
    level: int | None = None
    started: bool = False
    pending: tuple[int, int] | None = None
    pending_since_ns: int = 0
    marks: dict[tuple[int, str, int], _Mark] = field(default_factory=dict)
    #: the last "what is around": (stamp_ns, level, x_m, y_m, names said since the first page)
    around: tuple[int, int, float, float, frozenset[str]] | None = None


class PlaceTracker:
    """Where the user is on the semantic map, with hysteresis, and what to say about it."""

    def __init__(self, smap: SemanticMap, settings: PlaceSettings | None = None, *,
                 distance_words: Callable[[float], str] | None = None) -> None:
        """``distance_words`` words a distance in metres (e.g. the guidance phrasebook's, so
        answers and guidance agree); by default :func:`format_distance` with the settings."""
        self.smap = smap
        self.settings = settings or PlaceSettings()
        self._distance_words = distance_words
        #: the user's wording (an ``isana.guidance.wording.Wording``): when set, every distance
        #: and direction of "where am I" and the callouts follows its units and clock/left-right
        self.wording: Any = None
        self._index: dict[int, _LevelIndex] = {}
        self._state = _State()

    # ------------------------------------------------------------------ lookups
    def _level(self, number: int) -> _LevelIndex | None:
        if number not in self._index:
            try:
                lvl = self.smap.level(number)
            except KeyError:
                return None
            self._index[number] = _build_index(lvl)
        return self._index[number]

    def region_at(self, pose: Pose) -> Region | None:
        """The region under the pose right now, without hysteresis."""
        idx = self._level(pose.level)
        return idx.lvl.region_at(pose.x_m, pose.y_m) if idx is not None else None

    @property
    def place(self) -> Region | None:
        """The current place after hysteresis (None before the first pose or off the map)."""
        key = self._state.place
        if key is None:
            return None
        idx = self._level(key[0])
        return idx.lvl.regions[key[1]] if idx is not None else None

    def reset(self) -> None:
        """Forget the current place (e.g. after a jump in the pose source)."""
        self._state = _State()

    def door_name(self, door: Door, lvl: LevelMap, inside: Region | None = None) -> str:
        """"the door of room 101", or from inside that room "the door to the hallway"."""
        joined = [lvl.regions[i] for i in door.region_ids if 0 <= i < len(lvl.regions)]
        rooms = [r for r in joined
                 if r.kind == "room" and (inside is None or r.region_id != inside.region_id)]
        if rooms:
            return f"the door of {region_name(rooms[0])}"
        others = [r for r in joined if inside is None or r.region_id != inside.region_id]
        if others:
            return f"the door to {region_name(others[0])}"
        return "an outside door"

    # ------------------------------------------------------------------ events
    def update(self, pose: Pose) -> list[Announcement]:
        """Feed one map-frame pose; returns the location events to speak (often none)."""
        s = self.settings
        st = self._state
        out: list[Announcement] = []
        idx = self._level(pose.level)
        if idx is None:
            if st.level != pose.level:
                st.level, st.place, st.pending = pose.level, None, None
                out.append(self._say(f"You are on level {pose.level}, which is not on the map", pose))
            return out
        level_changed = st.started and st.level != pose.level
        region = idx.lvl.region_at(pose.x_m, pose.y_m)
        key = (pose.level, region.region_id) if region is not None else None
        switched = False
        fresh = False
        previous = st.place
        if not st.started or level_changed:
            st.started = True
            st.level = pose.level
            st.place, st.pending, switched = key, None, True
            st.marks.clear()
            fresh = True
        elif key is not None and st.place is None:
            st.place, st.pending, switched = key, None, True
        elif key is not None and key != st.place:
            row, col = idx.lvl.cell_of(pose.x_m, pose.y_m)
            depth = float(idx.depth_m[row, col])
            need = min(s.enter_depth_m, 0.5 * idx.max_depth_m.get(key[1], s.enter_depth_m))
            if st.pending != key:
                st.pending, st.pending_since_ns = key, pose.stamp_ns
            dwell_s = (pose.stamp_ns - st.pending_since_ns) / _NS_PER_S
            if depth >= need or dwell_s >= s.confirm_s:
                st.place, st.pending, switched = key, None, True
        elif key == st.place:
            st.pending = None
        if switched:
            if previous is not None and previous != st.place:
                self._disarm_doors_of(previous, pose, idx)
            where = self.place
            if where is not None or level_changed:
                text = f"You are in {region_name(where)}"
                if level_changed:
                    text += f", on level {pose.level}"
                out.append(self._say(text, pose))
        out.extend(self._passing(pose, idx, region, fresh=fresh))
        return out

    def _disarm_doors_of(self, left: tuple[int, int], pose: Pose, idx: _LevelIndex) -> None:
        """The door just walked through is not "passed": silence the doors of the region left."""
        for door in idx.lvl.doors:
            if left[0] == pose.level and left[1] in door.region_ids \
                    and math.hypot(door.x_m - pose.x_m, door.y_m - pose.y_m) <= self.settings.rearm_m:
                self._state.marks.setdefault((pose.level, "door", door.door_id), _Mark()).armed = False

    def _say(self, text: str, pose: Pose, key: str = "place") -> Announcement:
        return Announcement(text, Priority.LOCATION, key=key, ttl_s=self.settings.ttl_s,
                            stamp_ns=pose.stamp_ns)

    def _passing(self, pose: Pose, idx: _LevelIndex, here: Region | None, *, fresh: bool = False
                 ) -> list[Announcement]:
        """"passing room 605" / "passing the elevator", once per approach, after the closest point.

        ``fresh`` (first pose on a level): what is already close is where the user starts, not
        something passed, so it is not announced until the user has left it and come back.
        """
        s = self.settings
        out: list[Announcement] = []
        current = self.place
        candidates: list[tuple[tuple[int, str, int], float, float, str, int | None]] = []
        for door in idx.lvl.doors:
            joined = [idx.lvl.regions[i] for i in door.region_ids if 0 <= i < len(idx.lvl.regions)]
            rooms = [r for r in joined if r.kind == "room"
                     and (current is None or r.region_id != current.region_id)]
            if rooms:
                candidates.append(((pose.level, "door", door.door_id), door.x_m, door.y_m,
                                   region_name(rooms[0]), rooms[0].region_id))
        for i, poi in enumerate(self.smap.pois):
            if poi.level == pose.level:
                candidates.append(((pose.level, "poi", i), poi.x_m, poi.y_m, f"the {poi.name}", None))
        for i, conn in enumerate(self.smap.connectors):
            if pose.level in conn.levels:
                candidates.append(((pose.level, "connector", i), conn.x_m, conn.y_m,
                                   f"the {conn.name}", None))
        for mark_key, x, y, name, room_id in candidates:
            d = math.hypot(x - pose.x_m, y - pose.y_m)
            mark = self._state.marks.setdefault(mark_key, _Mark())
            if d > s.rearm_m:
                mark.armed, mark.closest_m = True, math.inf
                continue
            if fresh and d <= s.pass_m:
                mark.armed = False
            if not mark.armed:
                continue
            if d <= s.pass_m:
                mark.closest_m = min(mark.closest_m, d)
            if mark.closest_m == math.inf or d < mark.closest_m + s.passed_m:
                continue
            mark.armed = False
            entering = room_id is not None and here is not None and here.region_id == room_id
            if not entering:
                out.append(self._say(f"passing {name}", pose, key=f"passing:{mark_key[1]}:{mark_key[2]}"))
        return out

    # ------------------------------------------------------------------ answers
    def _nearby(self, pose: Pose, radius_m: float, inside: Region | None, *, doors_only: bool = False
                ) -> list[tuple[float, str, float, float]]:
        """(distance, spoken name, x, y) of doors, POIs and connectors within the radius."""
        idx = self._level(pose.level)
        items: list[tuple[float, str, float, float]] = []
        if idx is not None:
            for door in idx.lvl.doors:
                d = math.hypot(door.x_m - pose.x_m, door.y_m - pose.y_m)
                if d <= radius_m:
                    items.append((d, self.door_name(door, idx.lvl, inside), door.x_m, door.y_m))
        if doors_only:
            items.sort(key=lambda it: (it[0], it[1]))
            return items
        for poi in self.smap.pois:
            d = math.hypot(poi.x_m - pose.x_m, poi.y_m - pose.y_m)
            if poi.level == pose.level and d <= radius_m:
                items.append((d, f"the {poi.name}", poi.x_m, poi.y_m))
        for conn in self.smap.connectors:
            d = math.hypot(conn.x_m - pose.x_m, conn.y_m - pose.y_m)
            if pose.level in conn.levels and d <= radius_m:
                items.append((d, f"the {conn.name}", conn.x_m, conn.y_m))
        items.sort(key=lambda it: (it[0], it[1]))
        return items

    def _words(self, distance_m: float) -> str:
        if self.wording is not None:
            return str(self.wording.distance(distance_m))
        if self._distance_words is not None:
            return self._distance_words(distance_m)
        return format_distance(distance_m, self.settings.distance_unit, self.settings.step_m)

    def _direction(self, pose: Pose, x: float, y: float, d: float) -> str:
        right, forward = map_to_user(pose, x, y)
        dist = self._words(d)
        if d < 0.3:
            return "right here"
        if self.wording is not None:
            return f"{dist} {self.wording.where(math.atan2(right, forward))}"
        return f"{dist} at {bearing_to_clock(math.atan2(right, forward))} o'clock"

    def describe(self, pose: Pose) -> str:
        """The "where am I" answer; always begins "You are".

        e.g. "You are in the Lobby, on level 1, near the door of room 101, 3 steps at 2 o'clock."
        """
        s = self.settings
        idx = self._level(pose.level)
        if idx is None:
            return f"You are on level {pose.level}, which is not on this map."
        region = idx.lvl.region_at(pose.x_m, pose.y_m)
        if region is None:
            doors = self._nearby(pose, s.at_door_m, None, doors_only=True)
            if doors:
                return f"You are at {doors[0][1]}, on level {pose.level}."
            tracked = self.place
            if tracked is None or self._state.level != pose.level:
                return f"You are outside the mapped area, on level {pose.level}."
            region = tracked
        text = f"You are in {region_name(region)}, on level {pose.level}"
        near = self._nearby(pose, s.near_m, region)
        if near:
            d, name, x, y = near[0]
            text += f", near {name}, {self._direction(pose, x, y, d)}"
        return text + "."

    def around(self, pose: Pose, radius_m: float | None = None) -> str:
        """The "what is around" answer: the nearest doors, POIs and connectors, nearest first.

        A few at a time (``around_max_items``), so the answer does not hold up guidance for
        long; asked again soon at about the same spot, it goes on with the ones not said yet."""
        s = self.settings
        radius = s.around_m if radius_m is None else radius_m
        reach = self._words(radius)
        region = self.region_at(pose) or self.place
        items = self._nearby(pose, radius, region)
        if not items:
            self._state.around = None
            return f"Nothing mapped within {reach}."
        said = self._said_around(pose)
        rest = [it for it in items if it[1] not in said] or items
        if len(rest) == len(items):
            said = frozenset()
        shown = rest[: max(1, s.around_max_items)]
        said = said | {name for _, name, _, _ in shown}
        more = sum(1 for it in items if it[1] not in said)
        self._state.around = (pose.stamp_ns, pose.level, pose.x_m, pose.y_m, said) if more else None
        parts = [f"{name}, {self._direction(pose, x, y, d)}" for d, name, x, y in shown]
        head = f"Within {reach}: " if len(rest) == len(items) else f"Also within {reach}: "
        tail = f"; {more} more, ask again for {'it' if more == 1 else 'them'}" if more > 0 else ""
        return head + "; ".join(parts) + tail + "."

    def _said_around(self, pose: Pose) -> frozenset[str]:
        """Names the last "what is around" said, if it was asked recently close by."""
        last, s = self._state.around, self.settings
        if last is None:
            return frozenset()
        stamp_ns, level, x, y, said = last
        recent = 0 <= pose.stamp_ns - stamp_ns <= s.around_more_s * _NS_PER_S
        if level != pose.level or not recent or math.hypot(pose.x_m - x, pose.y_m - y) > s.around_same_m:
            return frozenset()
        return said


_DOOR_OF = re.compile(r"^(?:the\s+)?(?:door\s+(?:of|to)\s+(?P<a>.+)|(?P<b>.+?)(?:'s|s')?\s+door)$",
                      re.IGNORECASE)
_AT = re.compile(r"^(?:i\s+am|i'm|im)\s+(?:at|in|by|next\s+to)\s+", re.IGNORECASE)


def locate_spoken_place(smap: SemanticMap, text: str, *, level: int | None = None) -> MapPoint:
    """The map point a helper names when recording a control point.

    Accepts "I am at room 601's door", "door of room 601", "601 door", a room, POI or connector
    name, or ``x,y[,level]``. A door is the door of the named region (its first door).
    Raises :class:`PlanningError` for unknown names (with suggestions).
    """
    phrase = _AT.sub("", text.strip()).rstrip(".!").strip()
    match = _DOOR_OF.match(phrase)
    if match:
        target = (match.group("a") or match.group("b") or "").strip()
        ref = resolve_place(smap, target, level=level)
        lvl = smap.level(ref.level)
        region = lvl.region_at(ref.x_m, ref.y_m)
        if region is None or not region.door_ids:
            raise PlanningError(f"{target!r} has no door on the map; stand at a labelled place or "
                                "give x,y")
        door = next((d for d in lvl.doors if d.door_id == region.door_ids[0]), None)
        if door is None:
            raise PlanningError(f"{target!r}: its door {region.door_ids[0]} is missing from the map")
        return MapPoint(f"door of {ref.name}", door.x_m, door.y_m, lvl.level, "door")
    ref = resolve_place(smap, phrase, level=level)
    return MapPoint(ref.name, ref.x_m, ref.y_m, ref.level, ref.kind)
