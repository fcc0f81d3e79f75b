"""One trainee's progress across sessions, and the one-line summary of each log (the app's list).

An instructor tracks, session after session: walking errors, travel time, time off course and
requests for help. A session that did not arrive has no travel time: it is listed with its
result and counted apart, never averaged as a time.
"""

from __future__ import annotations

import statistics
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path, PurePath
from typing import Any

from isana.review.compare import arrival_times
from isana.review.model import DEFAULT_ERROR_S, DEFAULT_OFF_COURSE_M, SessionReview
from isana.review.timeline import plural

__all__ = [
    "PROGRESS_COLUMNS",
    "Progress",
    "SessionSummary",
    "format_progress",
    "is_trainee",
    "session_summaries",
    "summarize",
    "trainee_progress",
]

#: (title, explanation) of each progress column; the footer and docs/REVIEW.md say the same
PROGRESS_COLUMNS: tuple[tuple[str, str], ...] = (
    ("Session", "the log file's name without its extension"),
    ("Date", "the day the session was walked, from the log header (redacted: day 1 is the first "
             "session's day)"),
    ("Route", "where from and where to"),
    ("Result", "arrived, or did not arrive (such sessions have no travel time)"),
    ("Errors", "walking errors: more than {err} s farther than {off} m from the route in force"),
    ("Time(s)", "travel time from the first route to arrival; '-' when the walker did not arrive"),
    ("Off course(s)", "time farther than {off} m from the route, short stretches included"),
    ("Help", "requests for help or information: help, repeat, where am I, what is around, how far"),
)


def is_trainee(review: SessionReview, name: str) -> bool:
    """Whether the session was walked by ``name`` (case and surrounding spaces ignored)."""
    return review.trainee.strip().casefold() == name.strip().casefold()


@dataclass(frozen=True, slots=True)
class SessionSummary:
    """One log in a list: who, when, which route and how it ended (the app's review screen)."""

    log: str
    name: str
    trainee: str
    date: str
    route: str
    result: str
    walking_errors: int | None = None
    travel_time_s: float | None = None

    def line(self) -> str:
        """``Ana, 2026-12-12, Lobby to 101: arrived, 1 walking error, 30.6 s``."""
        figures = ""
        if self.walking_errors is not None:
            figures = f", {plural(self.walking_errors, 'walking error')}"
        if self.travel_time_s is not None:
            figures += f", {self.travel_time_s:.1f} s"
        return f"{self.trainee}, {self.date}, {self.route}: {self.result}{figures}"


def summarize(review: SessionReview) -> SessionSummary:
    """The summary of a reviewed session."""
    return SessionSummary(review.log, review.name, review.trainee, review.date, review.route_name,
                          review.result, review.walking_errors, review.travel_time_s)


def session_summaries(logs: Iterable[str | Path], *, error_s: float = DEFAULT_ERROR_S,
                      off_course_m: float = DEFAULT_OFF_COURSE_M) -> list[SessionSummary]:
    """Trainee, date, route and result of each log, in the order given.

    A log that cannot be read is listed all the same, its result saying why, so a list of a
    folder never fails on one bad file.
    """
    from isana.review.metrics import review_log

    out = []
    for path in logs:
        try:
            out.append(summarize(review_log(path, error_s=error_s, off_course_m=off_course_m)))
        except ValueError as err:  # LogError is a ValueError
            out.append(SessionSummary(str(path), PurePath(path).stem, "unknown", "unknown date",
                                      "unknown route", f"cannot be read ({err})"))
    return out


@dataclass(frozen=True, slots=True)
class Progress:
    """One trainee's sessions in the order they were walked."""

    trainee: str
    sessions: tuple[SessionReview, ...]

    @property
    def arrived(self) -> int:
        """How many sessions arrived."""
        return sum(s.arrived for s in self.sessions)

    def as_json(self) -> dict[str, Any]:
        """Per session the four figures instructors track; means (times over arrivals only)."""
        times = arrival_times(self.sessions)
        rows = [{"log": s.log, "date": s.date, "route": s.route_name, "result": s.result,
                 "arrived": s.arrived, "walking_errors": s.walking_errors, "travel_time_s": s.travel_time_s,
                 "time_off_course_s": s.time_off_course_s, "help_requests": s.help_requests}
                for s in self.sessions]
        return {
            "trainee": self.trainee,
            "sessions": rows,
            "arrived": self.arrived,
            "did_not_arrive": len(self.sessions) - self.arrived,
            "mean_walking_errors": statistics.fmean(s.walking_errors for s in self.sessions),
            "mean_travel_time_s": statistics.fmean(times) if times else None,
            "mean_time_off_course_s": statistics.fmean(s.time_off_course_s for s in self.sessions),
            "mean_help_requests": statistics.fmean(s.help_requests for s in self.sessions),
        }


def trainee_progress(reviews: Sequence[SessionReview], trainee: str) -> Progress:
    """The sessions of ``trainee``, ordered by start time; ValueError naming who is in the logs."""
    mine = [r for r in reviews if is_trainee(r, trainee)]
    if not mine:
        known = sorted({r.trainee for r in reviews})
        raise ValueError(f"no session of trainee {trainee!r} among these logs; trainees found: "
                         + ", ".join(known))
    ordered = tuple(sorted(mine, key=lambda s: s.order_key))
    return Progress(mine[0].trainee, ordered)


def _progress_row(s: SessionReview) -> list[str]:
    time = "-" if s.travel_time_s is None else f"{s.travel_time_s:.1f}"
    return [s.name, s.date, s.route_name, s.result, str(s.walking_errors), time,
            f"{s.time_off_course_s:.1f}", str(s.help_requests)]


def _change_line(progress: Progress) -> str:
    first, last = progress.sessions[0], progress.sessions[-1]
    parts = [f"errors {last.walking_errors - first.walking_errors:+d}",
             f"off course {last.time_off_course_s - first.time_off_course_s:+.1f} s",
             f"help {last.help_requests - first.help_requests:+d}"]
    times = arrival_times(progress.sessions)
    if len(times) > 1:
        parts.insert(1, f"time {times[-1] - times[0]:+.1f} s (arrivals only)")
    return "First to last: " + ", ".join(parts)


def format_progress(progress: Progress, *, footer: bool = True) -> str:
    """Plain text: a heading, one row per session in date order, the change, and a footer."""
    n = len(progress.sessions)
    missing = n - progress.arrived
    lines = [f"Progress of {progress.trainee}: {plural(n, 'session')}, {progress.arrived} arrived, "
             f"{missing} did not arrive"]
    header = [title for title, _ in PROGRESS_COLUMNS]
    rows = [_progress_row(s) for s in progress.sessions]
    widths = [max(len(row[i]) for row in [header, *rows]) for i in range(len(header))]
    for row in [header, *rows]:
        left = [c.ljust(w) for c, w in zip(row[:4], widths[:4])]
        right = [c.rjust(w) for c, w in zip(row[4:], widths[4:])]
        lines.append("  ".join([*left, *right]).rstrip())
    if n > 1:
        lines.append(_change_line(progress))
    if footer:
        err = f"{progress.sessions[0].error_s:g}"
        off = f"{progress.sessions[0].off_course_m:g}"
        lines.append("")
        lines += [f"{title}: {text.format(err=err, off=off)}." for title, text in PROGRESS_COLUMNS]
    return "\n".join(lines)
