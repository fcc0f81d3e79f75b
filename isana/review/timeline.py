"""The session timeline: entry texts for events, folded alert bursts, keyboard navigation, lines.

An utterance is logged when it ends; the timeline lists it when (and where) it was said. A burst
of one alert kind (each within ``gap_s`` of the last) is one entry with its count.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import PurePath
from typing import Any

from isana.review.model import SessionReview, TimelineEntry, grid_cell
from isana.review.parse import (
    AlertEvent,
    ArrivedEvent,
    CommandEvent,
    Event,
    OtherEvent,
    RouteEvent,
    SaidEvent,
)

__all__ = ["TimelineCursor", "collapse_repeats", "describe", "format_timeline", "plural",
           "session_text"]

_ROUTE_WORDS = {"start": "Route", "replan": "Re-planned route", "reroute": "Re-routed"}


def plural(n: int, word: str) -> str:
    """``1 error``, ``2 errors``."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def describe(event: Event) -> tuple[str, str, dict[str, Any]] | None:
    """(kind, text, detail) of a timeline entry, or None for events not listed (poses, tracks)."""
    if isinstance(event, RouteEvent):
        to = f" to {event.destination}" if event.destination else ""
        words = _ROUTE_WORDS.get(event.reason, f"Route ({event.reason})")
        detail: dict[str, Any] = {"reason": event.reason, "length_m": event.length_m}
        if event.destination:
            detail["destination"] = event.destination
        return ("route", f"{words}{to}: {event.length_m:.1f} m, {event.n_waypoints} waypoints", detail)
    if isinstance(event, SaidEvent):
        said = f": {event.text}" if event.text else ""
        return ("announce", f"Said ({event.priority}, {event.end}){said}",
                {"priority": event.priority, "end": event.end})
    if isinstance(event, AlertEvent):
        message = f": {event.message}" if event.message else ""
        return ("alert", f"Alert: {event.kind}{message}", {"alert": event.kind})
    if isinstance(event, CommandEvent):
        to = f" {event.destination}" if event.destination else ""
        detail = {"source": event.source, "action": event.action}
        if event.destination:
            detail["destination"] = event.destination
        return ("command", f"Command ({event.source}): {event.action}{to}", detail)
    if isinstance(event, ArrivedEvent):
        return ("arrived", "Arrived" + (f" at {event.destination}" if event.destination else ""), {})
    if isinstance(event, OtherEvent):
        extra = f": {event.text}" if event.text else ""
        return (event.record_type, f"{event.record_type.capitalize()}{extra}", {})
    return None


def session_text(header: Mapping[str, Any]) -> str:
    """The first timeline entry: when, on which map, from which source."""
    parts = ["Session started"]
    if header.get("started_at"):
        parts.append(f"at {header['started_at']}")
    if header.get("map"):
        parts.append(f"on map {PurePath(str(header['map'])).name}")
    if header.get("source"):
        parts.append(f"from source {header['source']}")
    return " ".join(parts)


def collapse_repeats(entries: list[TimelineEntry], gap_s: float) -> list[TimelineEntry]:
    """Fold runs of the same alert kind (each within ``gap_s`` of the last) into their first entry."""
    out: list[TimelineEntry] = []
    runs: dict[str, tuple[int, int, float]] = {}  # alert kind -> (index in out, count, last t)

    def finish(index: int, count: int, last_t: float) -> None:
        if count > 1:
            e = out[index]
            out[index] = TimelineEntry(
                e.t_s, e.kind, f"{e.text}, {count} times in {last_t - e.t_s:.1f} s", e.x_m, e.y_m,
                e.level, e.is_error, {**e.detail, "count": count, "until_t": last_t})

    for e in entries:
        kind = e.detail.get("alert") if e.kind == "alert" else None
        if kind is not None:
            if kind in runs and e.t_s - runs[kind][2] <= gap_s:
                index, count, _ = runs[kind]
                runs[kind] = (index, count + 1, e.t_s)
                continue
            if kind in runs:
                finish(*runs[kind])
            runs[kind] = (len(out), 1, e.t_s)
        out.append(e)
    for run in runs.values():
        finish(*run)
    return out


class TimelineCursor:
    """Keyboard navigation over a timeline: next / previous event, next / previous error, seek."""

    def __init__(self, entries: Sequence[TimelineEntry]) -> None:
        self.entries = tuple(entries)
        self.index = 0

    @property
    def current(self) -> TimelineEntry | None:
        """The entry under the cursor (None for an empty timeline)."""
        return self.entries[self.index] if self.entries else None

    def next(self) -> TimelineEntry | None:
        """Move to the next entry (stays on the last)."""
        if self.entries:
            self.index = min(self.index + 1, len(self.entries) - 1)
        return self.current

    def previous(self) -> TimelineEntry | None:
        """Move to the previous entry (stays on the first)."""
        if self.entries:
            self.index = max(self.index - 1, 0)
        return self.current

    def next_of(self, *kinds: str) -> TimelineEntry | None:
        """Jump to the next entry of one of ``kinds`` (e.g. ``"alert"``); None (cursor unmoved)
        if there is none."""
        for i in range(self.index + 1, len(self.entries)):
            if self.entries[i].kind in kinds:
                self.index = i
                return self.entries[i]
        return None

    def previous_of(self, *kinds: str) -> TimelineEntry | None:
        """Jump to the previous entry of one of ``kinds``; None (cursor unmoved) if there is none."""
        for i in range(self.index - 1, -1, -1):
            if self.entries[i].kind in kinds:
                self.index = i
                return self.entries[i]
        return None

    def next_error(self) -> TimelineEntry | None:
        """Jump to the start of the next walking error; None (cursor unmoved) if there is none."""
        return self.next_of("walking_error")

    def previous_error(self) -> TimelineEntry | None:
        """Jump to the start of the previous walking error; None (cursor unmoved) if there is none."""
        return self.previous_of("walking_error")

    def seek(self, t_s: float) -> TimelineEntry | None:
        """Move to the first entry at or after ``t_s`` (the last entry if none)."""
        for i, e in enumerate(self.entries):
            if e.t_s >= t_s:
                self.index = i
                return e
        if self.entries:
            self.index = len(self.entries) - 1
        return self.current


def format_timeline(review: SessionReview, *, redact: bool = False) -> str:
    """The timeline as plain lines: ``  12.3 s  at 4.0, 2.5 (level 1)  text``.

    Redacted, a position is its grid cell (``in cell 3,0``), never coordinates.
    """
    redact = redact or review.redacted
    lines = [f"{review.name}: {plural(len(review.timeline), 'event')}, "
             f"{plural(review.walking_errors, 'walking error')}"]
    for e in review.timeline:
        where = ""
        on_level = f" (level {e.level})" if e.level is not None else ""
        if e.x_m is not None and e.y_m is not None:
            if redact:
                cx, cy = grid_cell(e.x_m, e.y_m)
                where = f"  in cell {cx},{cy}{on_level}"
            else:
                where = f"  at {e.x_m:.1f}, {e.y_m:.1f}{on_level}"
        mark = "  [error]" if e.is_error else ""
        lines.append(f"{e.t_s:8.1f} s{where}  {e.shown_text(redact=redact)}{mark}")
    return "\n".join(lines)
