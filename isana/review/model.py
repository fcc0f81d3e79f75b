"""What a review produces: off-course stretches, timeline entries and the session's review.

Frozen values only; :mod:`isana.review.metrics` builds them from a log and the report, compare,
progress and plot modules read them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import PurePath
from typing import Any

from isana.review.parse import parse_header

__all__ = [
    "DEFAULT_ENCOUNTER_M",
    "DEFAULT_ERROR_S",
    "DEFAULT_OFF_COURSE_M",
    "DEFAULT_REPEAT_GAP_S",
    "END_STATES",
    "GRID_M",
    "HELP_ACTIONS",
    "OffCourseStretch",
    "SessionReview",
    "TimelineEntry",
    "grid_cell",
]

DEFAULT_ERROR_S = 3.0
DEFAULT_OFF_COURSE_M = 1.0
#: an obstacle closer than this to the walker counts as an encounter
DEFAULT_ENCOUNTER_M = 2.0
#: alerts of one kind closer together than this are one timeline entry
DEFAULT_REPEAT_GAP_S = 1.0
#: utterance end states, in the order they are reported
END_STATES = ("finished", "interrupted", "replaced", "expired", "dropped")
#: commands by which the trainee asks for help or information (the "Help" column)
HELP_ACTIONS = frozenset({"help", "repeat", "where_am_i", "whats_around", "how_far"})
_POSITION_KEYS = frozenset({"x_m", "y_m", "z_m", "waypoints", "level"})
#: the coarse grid (metres) of redacted outputs: positions are given as cells of this size
GRID_M = 5.0


def grid_cell(x_m: float, y_m: float) -> tuple[int, int]:
    """The :data:`GRID_M` grid cell (column, row) a position is in."""
    return (math.floor(x_m / GRID_M), math.floor(y_m / GRID_M))


@dataclass(frozen=True, slots=True)
class OffCourseStretch:
    """One continuous stretch off the route in force; ``is_error`` when longer than the limit."""

    t_start_s: float
    t_end_s: float
    max_distance_m: float
    x_m: float
    y_m: float
    level: int
    is_error: bool
    route_reason: str = "start"

    @property
    def duration_s(self) -> float:
        """How long the walker stayed off course."""
        return self.t_end_s - self.t_start_s

    def as_dict(self, *, redact: bool = False) -> dict[str, Any]:
        """JSON form; ``redact`` drops the position."""
        out: dict[str, Any] = {
            "t_start_s": self.t_start_s,
            "t_end_s": self.t_end_s,
            "duration_s": self.duration_s,
            "max_distance_m": self.max_distance_m,
            "is_error": self.is_error,
            "route_reason": self.route_reason,
        }
        if redact:
            out["cell"] = [*grid_cell(self.x_m, self.y_m), self.level]
        else:
            out.update(x_m=self.x_m, y_m=self.y_m, level=self.level)
        return out


@dataclass(frozen=True, slots=True)
class TimelineEntry:
    """One event or utterance of a session, in time order, with where the walker was."""

    t_s: float
    kind: str
    text: str
    x_m: float | None = None
    y_m: float | None = None
    level: int | None = None
    is_error: bool = False
    detail: Mapping[str, Any] = field(default_factory=dict)

    def as_dict(self, *, redact: bool = False) -> dict[str, Any]:
        """JSON form; ``redact`` drops the position."""
        out: dict[str, Any] = {"t": self.t_s, "kind": self.kind, "text": self.shown_text(redact=redact),
                               "is_error": self.is_error}
        if not redact:
            out.update(x_m=self.x_m, y_m=self.y_m, level=self.level)
        elif self.x_m is not None and self.y_m is not None:
            out["cell"] = [*grid_cell(self.x_m, self.y_m), self.level]
        out.update({k: v for k, v in self.detail.items()
                    if k != "redacted_text" and not (redact and k in _POSITION_KEYS)})
        return out

    def shown_text(self, *, redact: bool = False) -> str:
        """The entry's words; redacted, without map or source names."""
        if redact:
            return str(self.detail.get("redacted_text", self.text))
        return self.text


@dataclass(frozen=True, slots=True, eq=False)
class SessionReview:
    """The review of one session log: Table-1 metrics, the timeline and what a plot needs."""

    log: str
    header: Mapping[str, Any]
    travel_time_s: float | None
    """From the first route to arrival; None when the walker never arrived (see ``time_walked_s``)."""
    time_walked_s: float
    """From the first route to arrival, or to the last record when the walker never arrived."""
    distance_m: float
    stretches: tuple[OffCourseStretch, ...]
    replans: int
    reroutes: int
    alerts: Mapping[str, int]
    utterances: Mapping[str, int]
    utterances_by_priority: Mapping[str, int]
    guidance_cut_off: int
    commands_by_source: Mapping[str, int]
    commands_by_action: Mapping[str, int]
    obstacle_encounters: int
    closest_obstacle_m: float | None
    arrived: bool
    truncated: bool
    skipped_lines: int
    duration_s: float
    timeline: tuple[TimelineEntry, ...]
    trajectory: tuple[tuple[float, float, float, int, bool], ...]
    """(t, x, y, level, off_course) per pose."""
    routes: tuple[tuple[float, str, tuple[tuple[float, float, int], ...]], ...]
    """(t, reason, waypoints) for every route put in force."""
    obstacles: tuple[tuple[float, float, float, int], ...]
    """(t, x, y, level) of confirmed obstacles in the map frame."""
    error_s: float = DEFAULT_ERROR_S
    off_course_m: float = DEFAULT_OFF_COURSE_M
    skipped_reasons: tuple[str, ...] = ()
    """Why records were skipped (distinct, the first few): the field the schema refused."""
    redacted: bool = False
    """Reviewed through :class:`isana.review.redact.Redactor`: pseudonyms, cells, no clock."""

    @property
    def name(self) -> str:
        """The log file's name without its extension (the table's row label)."""
        return PurePath(self.log).stem or self.log

    @property
    def walking_errors(self) -> int:
        """Stretches off course for longer than ``error_s``."""
        return sum(1 for s in self.stretches if s.is_error)

    @property
    def time_off_course_s(self) -> float:
        """Total time off the route in force (every stretch, short ones included)."""
        return sum((s.duration_s for s in self.stretches), 0.0)

    @property
    def help_requests(self) -> int:
        """Commands asking for help or information (:data:`HELP_ACTIONS`), keys and voice alike."""
        return sum(n for action, n in self.commands_by_action.items() if action in HELP_ACTIONS)

    @property
    def started_at(self) -> str | None:
        """The header's wall-clock start (ISO 8601), None when absent or redacted."""
        return parse_header(self.header).started_at

    @property
    def started_after_s(self) -> float | None:
        """Seconds after the earliest session of a redacted review (relative time only)."""
        value = self.header.get("started_after_s")
        return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None

    @property
    def date(self) -> str:
        """The day walked (``YYYY-MM-DD``); redacted, ``day N`` counted from the first session."""
        start = self.started_at
        if start:
            return start[:10] if len(start) >= 10 and start[4:5] == "-" else start
        after = self.started_after_s
        return f"day {int(after // 86400) + 1}" if after is not None else "unknown date"

    @property
    def order_key(self) -> tuple[str, float, str]:
        """Sorts sessions in the order they were walked (wall clock, or relative when redacted)."""
        return (self.started_at or "", self.started_after_s or 0.0, self.log)

    @property
    def result(self) -> str:
        """``arrived`` or ``did not arrive``, with ``(log cut off)`` after a crash."""
        out = "arrived" if self.arrived else "did not arrive"
        return f"{out} (log cut off)" if self.truncated else out

    @property
    def trainee(self) -> str:
        """Who walked: the header's ``trainee`` (or ``user``), else ``"unknown"``."""
        return parse_header(self.header).trainee or "unknown"

    @property
    def route_name(self) -> str:
        """What was walked, for comparisons: ``"Lobby to 601"`` from the header or the log."""
        info = parse_header(self.header)
        start, goal = info.start_place, info.goal_place
        if goal is None:
            for entry in self.timeline:
                dest = entry.detail.get("destination")
                if dest:
                    goal = dest
                    break
        if start and goal:
            return f"{start} to {goal}"
        if goal:
            return f"to {goal}"
        return "unknown route"

    def as_json(self, *, redact: bool = False, timeline: bool = False) -> dict[str, Any]:
        """CONTRACT.md's keys (``log`` … ``arrived``) then the extras; ``redact`` strips positions.

        A review made with a redactor (``redacted``) is always written redacted.
        """
        redact = redact or self.redacted
        out: dict[str, Any] = {
            "log": PurePath(self.log).name if redact else self.log,
            "travel_time_s": self.travel_time_s,
            "distance_m": self.distance_m,
            "walking_errors": self.walking_errors,
            "replans": self.replans,
            "alerts": dict(self.alerts),
            "utterances": dict(self.utterances),
            "arrived": self.arrived,
            "time_walked_s": self.time_walked_s,
            "help_requests": self.help_requests,
            "reroutes": self.reroutes,
            "time_off_course_s": self.time_off_course_s,
            "off_course": [s.as_dict(redact=redact) for s in self.stretches],
            "guidance_cut_off": self.guidance_cut_off,
            "utterances_by_priority": dict(self.utterances_by_priority),
            "commands": {"by_source": dict(self.commands_by_source),
                         "by_action": dict(self.commands_by_action)},
            "obstacles": {"encounters": self.obstacle_encounters,
                          "closest_m": self.closest_obstacle_m},
            "truncated": self.truncated,
            "skipped_lines": self.skipped_lines,
            "skipped_reasons": list(self.skipped_reasons),
            "duration_s": self.duration_s,
            "trainee": self.trainee,
            "route": self.route_name,
            "map": None if redact else parse_header(self.header).map_path,
            "source": None if redact else parse_header(self.header).source,
            "started_at": None if redact else self.started_at,
            "started_after_s": self.started_after_s,
            "settings": {"error_s": self.error_s, "off_course_m": self.off_course_m},
        }
        if timeline:
            out["timeline"] = [e.as_dict(redact=redact) for e in self.timeline]
        return out
