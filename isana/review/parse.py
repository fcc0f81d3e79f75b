"""The one place review reads session-log records: through :mod:`isana.records`, into events.

Every record is read with :func:`isana.records.parse_record`, the dataclasses that *are* the log
schema, so a renamed or mistyped field is refused there (the record becomes :class:`Unreadable`,
skipped, counted and its reason kept) instead of becoming a silent zero in the metrics. The
events below are what review needs of each record; the rest of :mod:`isana.review` never reads
a dict key. The header is free-form beyond its schema fields and is read leniently.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from isana.errors import LogError
from isana.records import (
    AlertRecord,
    AnnounceRecord,
    ArrivedRecord,
    CommandRecord,
    LogRecord,
    OtherRecord,
    PlaceRecord,
    PoseRecord,
    RouteRecord,
    SessionHeader,
    TracksRecord,
    parse_record,
)

__all__ = [
    "MAX_COORD_M",
    "AlertEvent",
    "ArrivedEvent",
    "CommandEvent",
    "Event",
    "LogHeader",
    "OtherEvent",
    "PoseEvent",
    "RouteEvent",
    "SaidEvent",
    "TrackSeen",
    "TracksEvent",
    "Unreadable",
    "Waypoint",
    "header_text",
    "is_number",
    "num",
    "parse_event",
    "parse_header",
]

#: a logged pose farther than this from the map origin (metres) is skipped as unreadable
MAX_COORD_M = 1.0e6

Waypoint = tuple[float, float, "int | None"]


def num(value: Any, default: float = 0.0) -> float:
    """A finite float from any JSON value, else ``default``."""
    try:
        out = float(value)
    except (TypeError, ValueError, OverflowError):  # OverflowError: a 400-digit integer
        return default
    return out if math.isfinite(out) else default


def is_number(value: Any) -> bool:
    """A finite JSON number (not a bool, not an integer too large for a float)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def header_text(value: Any) -> str | None:
    """A field as text for the outputs (a damaged log may hold any JSON value)."""
    return None if value is None else value if isinstance(value, str) else str(value)


def _text_or_none(value: Any) -> str | None:
    """A name field: text, or None when empty or absent."""
    if value is None or value in ("", []):
        return None
    return header_text(value)


@dataclass(frozen=True, slots=True)
class LogHeader:
    """The session header's fields review uses; ``raw`` keeps the whole header."""

    raw: Mapping[str, Any]
    map_path: str | None
    source: str | None
    started_at: str | None
    trainee: str | None
    start_place: str | None
    goal_place: str | None
    level: int


def parse_header(header: Mapping[str, Any]) -> LogHeader:
    """Read the header record: its schema fields through :class:`isana.records.SessionHeader`
    when it is well formed, else leniently (a damaged header still reviews)."""
    try:
        typed: SessionHeader | None = SessionHeader.from_json(header)
    except (LogError, OverflowError, TypeError, ValueError):
        typed = None
    trainee = typed.trainee if typed is not None else None
    for key in ("trainee", "user", "subject"):
        trainee = trainee or _text_or_none(header.get(key))
    return LogHeader(
        raw=dict(header),
        map_path=typed.map if typed is not None else _text_or_none(header.get("map")),
        source=typed.source if typed is not None else _text_or_none(header.get("source")),
        started_at=typed.started_at if typed is not None else _text_or_none(header.get("started_at")),
        trainee=trainee or None,
        start_place=_text_or_none(header.get("from")),
        goal_place=_text_or_none(header.get("to")) or _text_or_none(header.get("destination")),
        level=int(num(header.get("level"), 0)),
    )


@dataclass(frozen=True, slots=True)
class PoseEvent:
    """Where the walker was."""

    t_s: float
    x_m: float
    y_m: float
    yaw_rad: float
    level: int | None


@dataclass(frozen=True, slots=True)
class Unreadable:
    """A record the schema refuses (a missing or mistyped field, a position out of range):
    skipped and counted, never read as a zero; ``reason`` names the field."""

    t_s: float
    reason: str


@dataclass(frozen=True, slots=True)
class RouteEvent:
    """A route put in force (no waypoints: navigation ended)."""

    t_s: float
    reason: str
    waypoints: tuple[Waypoint, ...]
    length_m: float
    destination: str | None
    n_waypoints: int


@dataclass(frozen=True, slots=True)
class TrackSeen:
    """One confirmed obstacle track in the map frame."""

    track_id: int | str
    x_m: float
    y_m: float


@dataclass(frozen=True, slots=True)
class TracksEvent:
    """The confirmed obstacle tracks of one frame."""

    t_s: float
    tracks: tuple[TrackSeen, ...]


@dataclass(frozen=True, slots=True)
class SaidEvent:
    """An utterance, logged when it ended; ``said_t_s`` is when it started (or was queued)."""

    t_s: float
    text: str
    priority: str
    end: str
    x_m: float | None
    y_m: float | None
    said_t_s: float | None


@dataclass(frozen=True, slots=True)
class AlertEvent:
    """An alert of one kind."""

    t_s: float
    kind: str
    message: str | None


@dataclass(frozen=True, slots=True)
class CommandEvent:
    """A command from a key, the voice or a script."""

    t_s: float
    source: str
    action: str
    destination: str | None


@dataclass(frozen=True, slots=True)
class ArrivedEvent:
    """The walker arrived at the destination."""

    t_s: float
    destination: str | None


@dataclass(frozen=True, slots=True)
class OtherEvent:
    """Any other record type, shown in the timeline by its type and text."""

    t_s: float
    record_type: str
    text: str | None


Event = (PoseEvent | Unreadable | RouteEvent | TracksEvent | SaidEvent | AlertEvent | CommandEvent
         | ArrivedEvent | OtherEvent)


def _record_t(record: Mapping[str, Any]) -> float:
    return num(record.get("t"))


def _said_at(r: AnnounceRecord) -> float | None:
    """When an utterance was said: its start, else when it was queued (never after it ended)."""
    for value in (r.start_t, r.queued_t):
        if value is not None and math.isfinite(value) and value <= r.t:
            return value
    return None


def _event_of(rec: LogRecord) -> Event | None:
    """The review event of a typed record."""
    if isinstance(rec, PoseRecord):
        if abs(rec.x_m) > MAX_COORD_M or abs(rec.y_m) > MAX_COORD_M:
            return Unreadable(rec.t, f"pose record: position ({rec.x_m:g}, {rec.y_m:g}) m is out of range")
        return PoseEvent(rec.t, rec.x_m, rec.y_m, rec.yaw_rad, rec.level)
    if isinstance(rec, RouteRecord):
        wps = tuple((w.x_m, w.y_m, w.level) for w in rec.waypoints)
        return RouteEvent(rec.t, rec.reason, wps, rec.length_m, rec.destination or None, len(wps))
    if isinstance(rec, TracksRecord):
        seen = tuple(TrackSeen(k.track_id, k.x_m, k.y_m) for k in rec.tracks if k.confirmed)
        return TracksEvent(rec.t, seen)
    if isinstance(rec, AnnounceRecord):
        return SaidEvent(rec.t, rec.text, rec.priority, rec.end, rec.x_m, rec.y_m, _said_at(rec))
    if isinstance(rec, AlertRecord):
        return AlertEvent(rec.t, rec.kind, None)
    if isinstance(rec, CommandRecord):
        return CommandEvent(rec.t, rec.source, str(rec.action), rec.destination or None)
    if isinstance(rec, ArrivedRecord):
        return ArrivedEvent(rec.t, rec.destination or None)
    if isinstance(rec, PlaceRecord):
        return OtherEvent(rec.t, "place", rec.name)
    if isinstance(rec, OtherRecord):
        texts = (rec.data.get(k) for k in ("text", "message", "name"))
        text = next((v for v in texts if isinstance(v, str) and v), None)
        return OtherEvent(rec.t, rec.type, text)
    if isinstance(rec, SessionHeader):
        return None
    return OtherEvent(getattr(rec, "t", 0.0), rec.TYPE, None)  # verbosity, volume, source_stats


def parse_event(record: Mapping[str, Any]) -> Event | None:
    """The event of one log line's object; :class:`Unreadable` when the schema refuses it."""
    try:
        rec = parse_record(record)
    except (LogError, OverflowError, TypeError, ValueError) as err:  # OverflowError: a 400-digit number
        return Unreadable(_record_t(record), str(err))
    event = _event_of(rec)
    if event is not None and not math.isfinite(event.t_s):
        return Unreadable(0.0, f"{rec.TYPE} record: field 't' must be a finite number")
    return event
