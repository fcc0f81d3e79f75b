"""``review --redact``: nothing in the output names a place, a person or a wall-clock time.

Redaction happens in two steps so the figures stay exact:

1. Before review, :meth:`Redactor.header` and :meth:`Redactor.event` rewrite a log's header and
   its typed events: trainee names and place names become stable pseudonyms ("trainee A",
   "place B"; the same name gets the same pseudonym across every log of one review), spoken
   text, messages, file paths and every other header field are dropped, and the wall-clock
   start becomes ``started_after_s``, seconds after the earliest session given. The log's own
   name (often a date) becomes ``session-N``.
2. :func:`coarsen` snaps every position of the reviewed session to a :data:`GRID_M` grid
   (cell centres), for the plot; the JSON and the timeline then give cells, never coordinates.
"""

from __future__ import annotations

import datetime as _dt
import math
import string
from collections.abc import Iterable, Mapping
from dataclasses import replace
from typing import Any

from isana.review.model import GRID_M, SessionReview, TimelineEntry
from isana.review.parse import (
    AlertEvent,
    ArrivedEvent,
    CommandEvent,
    Event,
    OtherEvent,
    RouteEvent,
    SaidEvent,
    Unreadable,
)

__all__ = ["GRID_M", "Redactor", "coarsen"]
_HEADER_KEEP = ("type", "schema", "t", "level")


def _letters(n: int) -> str:
    """0 → A, 25 → Z, 26 → AA: the pseudonym suffix."""
    out = ""
    n += 1
    while n:
        n, rem = divmod(n - 1, 26)
        out = string.ascii_uppercase[rem] + out
    return out


def _wall_clock(value: Any) -> _dt.datetime | None:
    if not isinstance(value, str):
        return None
    try:
        stamp = _dt.datetime.fromisoformat(value)
    except ValueError:
        return None
    return stamp if stamp.tzinfo is not None else stamp.replace(tzinfo=_dt.UTC)


class Redactor:
    """Pseudonyms for the people and places of one review, and the earliest start."""

    def __init__(self, headers: Iterable[Mapping[str, Any]] = ()) -> None:
        self._people: dict[str, str] = {}
        self._places: dict[str, str] = {}
        self._sessions = 0
        starts = [s for s in (_wall_clock(h.get("started_at")) for h in headers) if s is not None]
        self._origin = min(starts) if starts else None

    @staticmethod
    def _key(name: Any) -> str:
        return " ".join(str(name).split()).casefold()

    def person(self, name: Any) -> str:
        """``trainee A``, ``trainee B``, ... in the order first met (case and spaces ignored)."""
        key = self._key(name)
        if key not in self._people:
            self._people[key] = f"trainee {_letters(len(self._people))}"
        return self._people[key]

    def place(self, name: Any) -> str:
        """``place A``, ``place B``, ... in the order first met (case and spaces ignored)."""
        key = self._key(name)
        if key not in self._places:
            self._places[key] = f"place {_letters(len(self._places))}"
        return self._places[key]

    def header(self, header: Mapping[str, Any]) -> dict[str, Any]:
        """The header without names, paths or wall-clock time."""
        out = {k: header[k] for k in _HEADER_KEEP if k in header}
        for key in ("trainee", "user", "subject"):
            if header.get(key):
                out["trainee"] = self.person(header[key])
                break
        for key in ("from", "to", "destination"):
            if header.get(key):
                out[key] = self.place(header[key])
        start = _wall_clock(header.get("started_at"))
        if start is not None and self._origin is not None:
            out["started_after_s"] = round((start - self._origin).total_seconds(), 0)
        return out

    def _place_or_none(self, name: str | None) -> str | None:
        return self.place(name) if name else None

    def event(self, event: Event) -> Event:
        """The event without spoken text or messages; place names as pseudonyms."""
        if isinstance(event, SaidEvent):
            return replace(event, text="")
        if isinstance(event, AlertEvent):
            return replace(event, message=None)
        if isinstance(event, (RouteEvent, CommandEvent, ArrivedEvent)):
            return replace(event, destination=self._place_or_none(event.destination))
        if isinstance(event, OtherEvent):
            return replace(event, text=self.place(event.text) if event.record_type == "place" and event.text
                           else None)
        if isinstance(event, Unreadable):
            return replace(event, reason="unreadable record")  # the reason may quote the record
        return event

    def next_log(self) -> str:
        """The pseudonym of the next log: ``session-1``, ``session-2``, ..."""
        self._sessions += 1
        return f"session-{self._sessions}"


def _snap(value: float) -> float:
    return (math.floor(value / GRID_M) + 0.5) * GRID_M


def _entry(e: TimelineEntry) -> TimelineEntry:
    if e.x_m is None or e.y_m is None:
        return e
    return replace(e, x_m=_snap(e.x_m), y_m=_snap(e.y_m))


def coarsen(review: SessionReview) -> SessionReview:
    """The same review with every position snapped to the centre of its :data:`GRID_M` cell."""
    return replace(
        review,
        timeline=tuple(_entry(e) for e in review.timeline),
        stretches=tuple(replace(s, x_m=_snap(s.x_m), y_m=_snap(s.y_m)) for s in review.stretches),
        trajectory=tuple((t, _snap(x), _snap(y), lvl, off) for t, x, y, lvl, off in review.trajectory),
        routes=tuple((t, reason, tuple((_snap(x), _snap(y), lvl) for x, y, lvl in wps))
                     for t, reason, wps in review.routes),
        obstacles=tuple((t, _snap(x), _snap(y), lvl) for t, x, y, lvl in review.obstacles),
        skipped_reasons=(),
        redacted=True,
    )
