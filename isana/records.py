"""The session-log schema as frozen dataclasses, and the engine's requests to its sinks.

Every log line is ``{"t": F, "type": S, ...}`` (``../shared/CONTRACT.md``, Session log records);
each record type below writes exactly those keys with :meth:`to_json` and reads them back with
``from_json``, which raises :class:`~isana.errors.LogError` naming the missing or mistyped field
(a renamed field fails a test instead of becoming a silent zero). :func:`parse_record`
dispatches on ``type``; types this version does not know come back as :class:`OtherRecord`.

The engine emits :class:`Event` values: a record (or a sink request) and the engine-time stamp
it happened at; the runner turns the stamp into the session's seconds ``t``
(:meth:`LogRecord.at`) before writing.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar, Literal, TypeVar

from isana.errors import LogError
from isana.record_fields import (
    field_value,
    integer,
    item_object,
    items,
    number,
    omit_none,
    opt_integer,
    opt_number,
    opt_string,
    stamp,
    string,
)
from isana.types import Announcement, Obstacle, Track, Waypoint

__all__ = [
    "SCHEMA",
    "AlertRecord",
    "AnnounceRecord",
    "ArrivedRecord",
    "ChangeVolume",
    "CommandRecord",
    "Event",
    "LogRecord",
    "OtherRecord",
    "PlaceRecord",
    "PoseRecord",
    "Repeat",
    "RouteRecord",
    "Say",
    "SessionHeader",
    "SetVerbosity",
    "SinkRequest",
    "SourceStatsRecord",
    "TracksRecord",
    "parse_record",
]

SCHEMA = 1
_R = TypeVar("_R", bound="LogRecord")


# -- the records ------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class LogRecord:
    """A line of the session log; ``t`` is seconds since the session's first stamp."""

    TYPE: ClassVar[str] = ""

    def at(self: _R, t: float) -> _R:
        """The same record at session time ``t``."""
        return replace(self, t=t)  # type: ignore[call-arg]

    def body(self) -> dict[str, Any]:
        """The record's own fields, in the order they are written."""
        raise NotImplementedError(type(self).__name__)

    def to_json(self) -> dict[str, Any]:
        """The log line's object: ``t``, ``type``, then the fields."""
        return {"t": getattr(self, "t", 0.0), "type": self.TYPE, **self.body()}


@dataclass(frozen=True, slots=True)
class SessionHeader(LogRecord):
    """The first line: schema, map (an absolute path, or None without a map), source, optional
    trainee, when it started; ``fields`` holds the session's other settings (from, to, speed, ...)."""

    TYPE: ClassVar[str] = "session"
    map: str | None
    source: str
    fields: Mapping[str, Any] = field(default_factory=dict)
    trainee: str | None = None
    started_at: str | None = None
    schema: int = SCHEMA
    t: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """The header object (``type`` and ``schema`` first, as readers expect)."""
        out: dict[str, Any] = {"type": self.TYPE, "schema": self.schema, "t": self.t,
                               "map": self.map, "source": self.source}
        out.update(self.fields)
        if self.trainee is not None:
            out["trainee"] = self.trainee
        if self.started_at is not None:
            out["started_at"] = self.started_at
        return out

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> SessionHeader:
        """Read a header line; other keys are kept in ``fields``."""
        rtype = cls.TYPE
        schema = integer(d, rtype, "schema")
        known = {"type", "schema", "t", "map", "source", "trainee", "started_at"}
        return cls(map=opt_string(d, rtype, "map"), source=string(d, rtype, "source"),
                   fields={k: v for k, v in d.items() if k not in known},
                   trainee=opt_string(d, rtype, "trainee"),
                   started_at=opt_string(d, rtype, "started_at"), schema=schema,
                   t=float(opt_number(d, rtype, "t") or 0.0))


@dataclass(frozen=True, slots=True)
class PoseRecord(LogRecord):
    """Where the user was (map frame)."""

    TYPE: ClassVar[str] = "pose"
    x_m: float
    y_m: float
    yaw_rad: float
    level: int
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """x, y, yaw, level."""
        return {"x_m": self.x_m, "y_m": self.y_m, "yaw_rad": self.yaw_rad, "level": self.level}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> PoseRecord:
        """Read a pose line."""
        r = cls.TYPE
        return cls(number(d, r, "x_m"), number(d, r, "y_m"), number(d, r, "yaw_rad"), integer(d, r, "level"),
                   stamp(d, r))


@dataclass(frozen=True, slots=True)
class RouteRecord(LogRecord):
    """A route came into force (at the start, after a re-plan or a re-route)."""

    TYPE: ClassVar[str] = "route"
    waypoints: tuple[Waypoint, ...]
    length_m: float
    reason: Literal["start", "replan", "reroute"]
    turns: int
    destination: str | None
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """Waypoints, length, reason, turns, destination."""
        return {"waypoints": [{"x_m": w.x_m, "y_m": w.y_m, "level": w.level} for w in self.waypoints],
                "length_m": self.length_m, "reason": self.reason, "turns": self.turns,
                "destination": self.destination}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> RouteRecord:
        """Read a route line."""
        r = cls.TYPE
        wps = []
        for item in items(d, r, "waypoints"):
            w = item_object(item, r, "waypoints")
            wps.append(Waypoint(number(w, r, "x_m"), number(w, r, "y_m"), integer(w, r, "level")))
        reason = string(d, r, "reason")
        if reason not in ("start", "replan", "reroute"):
            raise LogError(f"route record: field 'reason' must be start, replan or reroute, got {reason!r}")
        turns = opt_integer(d, r, "turns")
        return cls(tuple(wps), number(d, r, "length_m"), reason,  # type: ignore[arg-type]
                   turns if turns is not None else 0, opt_string(d, r, "destination"), stamp(d, r))


def _obstacle_json(o: Obstacle) -> dict[str, Any]:
    return {"x_m": o.x_m, "z_m": o.z_m, "width_m": o.width_m, "length_m": o.length_m,
            "bottom_m": o.bottom_m, "top_m": o.top_m, "head_level": o.head_level,
            "map_x_m": o.map_x_m, "map_y_m": o.map_y_m}


def _track_json(t: Track) -> dict[str, Any]:
    return {"id": t.track_id, "confirmed": t.confirmed, "x_m": t.x_m, "y_m": t.y_m,
            "vx_mps": t.vx_mps, "vy_mps": t.vy_mps, "width_m": t.width_m, "length_m": t.length_m}


@dataclass(frozen=True, slots=True)
class TracksRecord(LogRecord):
    """A depth frame's obstacles (user frame, with map points) and the live tracks (map frame)."""

    TYPE: ClassVar[str] = "tracks"
    obstacles: tuple[Obstacle, ...]
    tracks: tuple[Track, ...]
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """Obstacles, then tracks."""
        return {"obstacles": [_obstacle_json(o) for o in self.obstacles],
                "tracks": [_track_json(t) for t in self.tracks]}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> TracksRecord:
        """Read a tracks line."""
        r = cls.TYPE
        obstacles = []
        for item in items(d, r, "obstacles") if "obstacles" in d else []:
            o = item_object(item, r, "obstacles")
            obstacles.append(Obstacle(
                number(o, r, "x_m"), number(o, r, "z_m"), number(o, r, "width_m"), number(o, r, "length_m"),
                number(o, r, "bottom_m"), number(o, r, "top_m"),
                bool(field_value(o, r, "head_level", (bool,), "true or false")),
                map_x_m=opt_number(o, r, "map_x_m"), map_y_m=opt_number(o, r, "map_y_m")))
        tracks = []
        for item in items(d, r, "tracks"):
            k = item_object(item, r, "tracks")
            confirmed = bool(field_value(k, r, "confirmed", (bool,), "true or false"))
            tracks.append(Track(integer(k, r, "id"), confirmed, number(k, r, "x_m"), number(k, r, "y_m"),
                                number(k, r, "vx_mps"), number(k, r, "vy_mps"), number(k, r, "width_m"),
                                number(k, r, "length_m")))
        return cls(tuple(obstacles), tuple(tracks), stamp(d, r))


@dataclass(frozen=True, slots=True)
class AlertRecord(LogRecord):
    """An alert: obstacles, route blocked, localization or sensor lost, battery low."""

    TYPE: ClassVar[str] = "alert"
    kind: str
    range_m: float | None = None
    battery_fraction: float | None = None
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """The kind, and the range or battery level when they apply."""
        return {"kind": self.kind, **omit_none(range_m=self.range_m,
                                                battery_fraction=self.battery_fraction)}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> AlertRecord:
        """Read an alert line."""
        r = cls.TYPE
        return cls(string(d, r, "kind"), opt_number(d, r, "range_m"), opt_number(d, r, "battery_fraction"),
                   stamp(d, r))


@dataclass(frozen=True, slots=True)
class CommandRecord(LogRecord):
    """A command the engine handled (a key, a voice intent, a scripted destination)."""

    TYPE: ClassVar[str] = "command"
    source: str
    action: str
    key: str | None = None
    destination: str | None = None
    value: int | None = None
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """Source and action, then key, destination, value when given."""
        return {"source": self.source, "action": str(self.action),
                **omit_none(key=self.key, destination=self.destination, value=self.value)}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> CommandRecord:
        """Read a command line."""
        r = cls.TYPE
        return cls(string(d, r, "source"), string(d, r, "action"), opt_string(d, r, "key"),
                   opt_string(d, r, "destination"), opt_integer(d, r, "value"), stamp(d, r))


@dataclass(frozen=True, slots=True)
class AnnounceRecord(LogRecord):
    """An utterance that ended (spoken, cut, dropped, ...), written when it ended."""

    TYPE: ClassVar[str] = "announce"
    text: str
    priority: str
    end: str
    key: str | None
    queued_t: float
    start_t: float | None
    end_t: float | None
    x_m: float | None
    y_m: float | None
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """Text, priority, how it ended, timings and where the user was."""
        return {"text": self.text, "priority": self.priority, "end": self.end, "key": self.key,
                "queued_t": self.queued_t, "start_t": self.start_t, "end_t": self.end_t,
                "x_m": self.x_m, "y_m": self.y_m}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> AnnounceRecord:
        """Read an announce line."""
        r = cls.TYPE
        return cls(string(d, r, "text"), string(d, r, "priority"), string(d, r, "end"),
                   opt_string(d, r, "key"),
                   number(d, r, "queued_t"), opt_number(d, r, "start_t"), opt_number(d, r, "end_t"),
                   opt_number(d, r, "x_m"), opt_number(d, r, "y_m"), stamp(d, r))


@dataclass(frozen=True, slots=True)
class ArrivedRecord(LogRecord):
    """The user arrived at the destination."""

    TYPE: ClassVar[str] = "arrived"
    destination: str | None
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """The destination's name."""
        return {"destination": self.destination}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> ArrivedRecord:
        """Read an arrived line."""
        return cls(opt_string(d, cls.TYPE, "destination"), stamp(d, cls.TYPE))


@dataclass(frozen=True, slots=True)
class PlaceRecord(LogRecord):
    """The place (room, hallway) the user is in changed."""

    TYPE: ClassVar[str] = "place"
    name: str
    level: int
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """Place name and level."""
        return {"name": self.name, "level": self.level}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> PlaceRecord:
        """Read a place line."""
        r = cls.TYPE
        return cls(string(d, r, "name"), integer(d, r, "level"), stamp(d, r))


@dataclass(frozen=True, slots=True)
class SetVerbosity(LogRecord):
    """Verbosity changed (0 terse, 1 normal, 2 chatty): a request to the speech queue, logged."""

    TYPE: ClassVar[str] = "verbosity"
    level: int
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """The new level."""
        return {"level": self.level}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> SetVerbosity:
        """Read a verbosity line."""
        return cls(integer(d, cls.TYPE, "level"), stamp(d, cls.TYPE))


@dataclass(frozen=True, slots=True)
class ChangeVolume(LogRecord):
    """"Louder" (+1) or "quieter" (-1): a request to the voice, logged."""

    TYPE: ClassVar[str] = "volume"
    change: int
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """+1 or -1."""
        return {"change": self.change}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> ChangeVolume:
        """Read a volume line."""
        return cls(integer(d, cls.TYPE, "change"), stamp(d, cls.TYPE))


@dataclass(frozen=True, slots=True)
class SourceStatsRecord(LogRecord):
    """What the source delivered and skipped (written at the end of a replay)."""

    TYPE: ClassVar[str] = "source_stats"
    stats: Mapping[str, Any]
    t: float = 0.0

    def body(self) -> dict[str, Any]:
        """The counters as the source reports them."""
        return dict(self.stats)

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> SourceStatsRecord:
        """Read a source_stats line."""
        return cls({k: v for k, v in d.items() if k not in ("t", "type")}, stamp(d, cls.TYPE))


@dataclass(frozen=True, slots=True)
class OtherRecord(LogRecord):
    """A record type this version does not know (the contract allows more): kept as is."""

    TYPE: ClassVar[str] = ""
    type: str
    data: Mapping[str, Any]
    t: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """The line as it was read."""
        return {"t": self.t, "type": self.type, **self.data}


_TYPES: dict[str, Any] = {c.TYPE: c for c in (
    SessionHeader, PoseRecord, RouteRecord, TracksRecord, AlertRecord, CommandRecord,
    AnnounceRecord, ArrivedRecord, PlaceRecord, SetVerbosity, ChangeVolume, SourceStatsRecord)}


def parse_record(d: Mapping[str, Any]) -> LogRecord:
    """The typed record of a log line's object (dispatch on ``type``)."""
    rtype = d.get("type")
    if not isinstance(rtype, str):
        raise LogError(f"log record: field 'type' must be a string, got {rtype!r}")
    cls = _TYPES.get(rtype)
    if cls is None:
        return OtherRecord(rtype, {k: v for k, v in d.items() if k not in ("t", "type")},
                           stamp(d, rtype))
    record: LogRecord = cls.from_json(d)
    return record


# -- requests to the sinks --------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Say:
    """Speak an announcement (through the speech queue, which may drop or delay it)."""

    announcement: Announcement


@dataclass(frozen=True, slots=True)
class Repeat:
    """Say again the last guidance the queue spoke."""


SinkRequest = Say | Repeat | SetVerbosity | ChangeVolume
Body = (SinkRequest | PoseRecord | RouteRecord | TracksRecord | AlertRecord | CommandRecord
        | ArrivedRecord | PlaceRecord)


@dataclass(frozen=True, slots=True)
class Event:
    """What the engine emits: a record or a sink request at engine time ``stamp_ns``."""

    stamp_ns: int
    body: Body

    @property
    def kind(self) -> str:
        """The record type (``pose``, ``alert``, ...) or ``say`` / ``repeat`` for requests."""
        if isinstance(self.body, Say):
            return "say"
        if isinstance(self.body, Repeat):
            return "repeat"
        return self.body.TYPE

