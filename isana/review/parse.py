"""The one place review reads session-log records: JSON dicts in, small typed events out.

Everything else in :mod:`isana.review` works on these events, never on dict keys, so a change of
the log schema is met here (and fails the review tests) instead of becoming a silent default
somewhere in the metrics. A log damaged on disk may hold any JSON value in any field: a pose
without a usable position is returned as :class:`BadPose` (skipped and counted), other odd
fields are read as "unknown" or "none" so every output still works.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = [
    "MAX_COORD_M",
    "AlertEvent",
    "ArrivedEvent",
    "BadPose",
    "CommandEvent",
    "Event",
    "LogHeader",
    "OtherEvent",
    "PoseEvent",
    "RouteEvent",
    "SaidEvent",
    "TrackSeen",
    "TracksEvent",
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


def _int_or_none(value: Any) -> int | None:
    return int(value) if is_number(value) else None


def _list_of(record: Mapping[str, Any], key: str) -> list[Any]:
    value = record.get(key)
    return value if isinstance(value, list) else []


def _is_position(value: Any) -> bool:
    return is_number(value) and abs(float(value)) <= MAX_COORD_M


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
    """Read the header record (``{"type": "session", ...}``)."""
    trainee = None
    for key in ("trainee", "user", "subject"):
        trainee = _text_or_none(header.get(key))
        if trainee:
            break
    return LogHeader(
        raw=dict(header),
        map_path=_text_or_none(header.get("map")),
        source=_text_or_none(header.get("source")),
        started_at=_text_or_none(header.get("started_at")),
        trainee=trainee,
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
class BadPose:
    """A pose record without a usable position (NaN, text, absurd): skipped and counted."""

    t_s: float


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
    """One confirmed track: map frame (``y_m`` set) or user frame (``z_m`` forward)."""

    track_id: int | str
    x_m: float
    y_m: float | None
    z_m: float | None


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


Event = (PoseEvent | BadPose | RouteEvent | TracksEvent | SaidEvent | AlertEvent | CommandEvent
         | ArrivedEvent | OtherEvent)


def _waypoints(record: Mapping[str, Any]) -> tuple[Waypoint, ...]:
    out: list[Waypoint] = []
    for wp in _list_of(record, "waypoints"):
        if isinstance(wp, Mapping) and "x_m" in wp and "y_m" in wp:
            out.append((num(wp["x_m"]), num(wp["y_m"]), _int_or_none(wp.get("level"))))
        elif isinstance(wp, (list, tuple)) and len(wp) >= 2:
            out.append((num(wp[0]), num(wp[1]), _int_or_none(wp[2]) if len(wp) > 2 else None))
    return tuple(out)


def _tracks(record: Mapping[str, Any]) -> tuple[TrackSeen, ...]:
    out = []
    for i, tr in enumerate(_list_of(record, "tracks")):
        if not isinstance(tr, Mapping) or not tr.get("confirmed", True) or "x_m" not in tr:
            continue
        tid = tr.get("id", i)
        if isinstance(tid, bool) or not isinstance(tid, (int, str)):
            tid = i  # a damaged id (a list, a dict) cannot be counted
        if "y_m" in tr:
            out.append(TrackSeen(tid, num(tr["x_m"]), num(tr["y_m"]), None))
        elif "z_m" in tr:
            out.append(TrackSeen(tid, num(tr["x_m"]), None, num(tr["z_m"])))
    return tuple(out)


def _said_at(record: Mapping[str, Any], t: float) -> float | None:
    for key in ("start_t", "queued_t"):
        value = record.get(key)
        if is_number(value) and num(value) <= t:
            return num(value)
    return None


def _said(record: Mapping[str, Any], t: float) -> SaidEvent:
    x, y = record.get("x_m"), record.get("y_m")
    has_xy = is_number(x) and is_number(y)
    return SaidEvent(t, header_text(record.get("text")) or "", str(record.get("priority", "info")),
                     str(record.get("end", "unknown")), num(x) if has_xy else None,
                     num(y) if has_xy else None, _said_at(record, t))


def parse_event(record: Mapping[str, Any]) -> Event | None:
    """The typed event of one record; None for the header and records review ignores."""
    rtype = header_text(record.get("type")) or ""
    t = num(record.get("t"))
    if rtype == "session":
        return None
    if rtype == "pose":
        x, y = record.get("x_m"), record.get("y_m")
        if not (_is_position(x) and _is_position(y)):
            return BadPose(t)
        return PoseEvent(t, num(x), num(y), num(record.get("yaw_rad")), _int_or_none(record.get("level")))
    if rtype == "route":
        return RouteEvent(t, str(record.get("reason", "start")), _waypoints(record),
                          num(record.get("length_m")), _text_or_none(record.get("destination")),
                          len(_list_of(record, "waypoints")))
    if rtype == "tracks":
        return TracksEvent(t, _tracks(record))
    if rtype == "announce":
        return _said(record, t)
    if rtype == "alert":
        message = _text_or_none(record.get("text")) or _text_or_none(record.get("message"))
        return AlertEvent(t, str(record.get("kind", "unknown")), message)
    if rtype == "command":
        return CommandEvent(t, str(record.get("source", "unknown")), str(record.get("action", "unknown")),
                            _text_or_none(record.get("destination")))
    if rtype == "arrived":
        dest = _text_or_none(record.get("destination")) or _text_or_none(record.get("place"))
        return ArrivedEvent(t, dest)
    text = (_text_or_none(record.get("text")) or _text_or_none(record.get("message"))
            or _text_or_none(record.get("name")))
    return OtherEvent(t, rtype, text)
