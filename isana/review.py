"""Session review for orientation and mobility instructors: metrics and a timeline from a log.

The paper (section 7.4.2, Table 1) counts *walking errors* — travel off course for more than
3 s — and travel time per subject. :func:`review_log` computes those for any session log, plus
what an instructor needs to see what happened: distance walked, time off course, re-plans and
re-routes, alerts by kind, utterances by end state (how many guidance messages were cut off),
commands by source and action, obstacle encounters and the closest approach, and arrival.

A walking error is one continuous stretch of more than ``error_s`` seconds during which the
walker is farther than ``off_course_m`` from the route *in force at that moment*: a re-plan
replaces the route, so walking the new route is not an error. A stretch starts at the first
off-course pose and ends at the first pose back on course, at arrival, when the route is
cancelled, or at the last pose of the log (a log cut off by a crash still reviews).

Everything here is pure (records in, values out) except :func:`review_log` reading a path
through :func:`isana.io.log.read_log`.
"""

from __future__ import annotations

import bisect
import csv
import io
import math
import statistics
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path, PurePath
from typing import Any, cast

__all__ = [
    "DEFAULT_ENCOUNTER_M",
    "DEFAULT_ERROR_S",
    "DEFAULT_OFF_COURSE_M",
    "DEFAULT_REPEAT_GAP_S",
    "Comparison",
    "OffCourseStretch",
    "SessionReview",
    "TimelineCursor",
    "TimelineEntry",
    "compare_reviews",
    "distance_to_route_m",
    "format_comparison",
    "format_csv",
    "format_table",
    "format_timeline",
    "parse_csv",
    "review_log",
    "review_records",
]

DEFAULT_ERROR_S = 3.0
DEFAULT_OFF_COURSE_M = 1.0
#: an obstacle closer than this to the walker counts as an encounter
DEFAULT_ENCOUNTER_M = 2.0
#: alerts of one kind closer together than this are one timeline entry
DEFAULT_REPEAT_GAP_S = 1.0
#: commands that end the route in force (navigation stopped by the user)
_ROUTE_ENDING_ACTIONS = frozenset({"cancel", "reset"})
#: stamps are floats: a stretch of "exactly" the limit (e.g. 0.3 + 3.0 - 0.3) is not an error
_STAMP_EPS_S = 1e-6
#: the trainer's walking keys: counted as commands, but not listed one by one in the timeline
_WALK_ACTIONS = frozenset({"step_forward", "step_back", "turn_left", "turn_right", "turn_left_90",
                           "turn_right_90"})
#: utterance end states, in the order they are reported
END_STATES = ("finished", "interrupted", "replaced", "expired", "dropped")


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
        if not redact:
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
        out.update({k: v for k, v in self.detail.items()
                    if k != "redacted_text" and not (redact and k in _POSITION_KEYS)})
        return out

    def shown_text(self, *, redact: bool = False) -> str:
        """The entry's words; redacted, without map or source names."""
        if redact:
            return str(self.detail.get("redacted_text", self.text))
        return self.text


_POSITION_KEYS = frozenset({"x_m", "y_m", "z_m", "waypoints", "level"})


@dataclass(frozen=True, slots=True, eq=False)
class SessionReview:
    """The review of one session log: Table-1 metrics, the timeline and what a plot needs."""

    log: str
    header: Mapping[str, Any]
    travel_time_s: float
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
    def trainee(self) -> str:
        """Who walked: the header's ``trainee`` (or ``user``), else ``"unknown"``."""
        for key in ("trainee", "user", "subject"):
            value = self.header.get(key)
            if value:
                return str(value)
        return "unknown"

    @property
    def route_name(self) -> str:
        """What was walked, for comparisons: ``"Lobby to 601"`` from the header or the log."""
        start = self.header.get("from")
        goal = self.header.get("to") or self.header.get("destination")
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
        """CONTRACT.md's keys (``log`` … ``arrived``) then the extras; ``redact`` strips positions."""
        out: dict[str, Any] = {
            "log": PurePath(self.log).name if redact else self.log,
            "travel_time_s": self.travel_time_s,
            "distance_m": self.distance_m,
            "walking_errors": self.walking_errors,
            "replans": self.replans,
            "alerts": dict(self.alerts),
            "utterances": dict(self.utterances),
            "arrived": self.arrived,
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
            "duration_s": self.duration_s,
            "trainee": self.trainee,
            "route": self.route_name,
            "map": None if redact else _header_text(self.header.get("map")),
            "source": None if redact else _header_text(self.header.get("source")),
            "started_at": _header_text(self.header.get("started_at")),
            "settings": {"error_s": self.error_s, "off_course_m": self.off_course_m},
        }
        if timeline:
            out["timeline"] = [e.as_dict(redact=redact) for e in self.timeline]
        return out


# --------------------------------------------------------------------------- geometry

def _point_segment_m(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    # the same as isana.planning.replan.segment_distance_m, kept here because importing
    # isana.planning loads numba (about 1.2 s), too much for `isana review`
    (px, py), (ax, ay), (bx, by) = p, a, b
    dx, dy = bx - ax, by - ay
    seg2 = dx * dx + dy * dy
    if seg2 == 0.0:
        return math.hypot(px - ax, py - ay)
    u = max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / seg2))
    return math.hypot(px - (ax + u * dx), py - (ay + u * dy))


def distance_to_route_m(x_m: float, y_m: float, level: int,
                        waypoints: Sequence[tuple[float, float, int | None]]) -> float | None:
    """Distance from a point to the route's polyline on that level; None if the route skips it.

    Segments joining two levels (an elevator or stairs) are not walked on either floor, so only
    segments with both ends on ``level`` count (a waypoint without a level is on every level).
    """
    def on_level(wp: tuple[float, float, int | None]) -> bool:
        return wp[2] is None or wp[2] == level

    best: float | None = None
    for i, wp in enumerate(waypoints):
        if not on_level(wp):
            continue
        d = math.hypot(x_m - wp[0], y_m - wp[1])
        if i + 1 < len(waypoints) and on_level(waypoints[i + 1]):
            nxt = waypoints[i + 1]
            d = _point_segment_m((x_m, y_m), (wp[0], wp[1]), (nxt[0], nxt[1]))
        best = d if best is None else min(best, d)
    return best


# --------------------------------------------------------------------------- review

#: a logged pose farther than this from the map origin (metres) is skipped as unreadable
MAX_COORD_M = 1.0e6


def _num(value: Any, default: float = 0.0) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError, OverflowError):  # OverflowError: a 400-digit integer
        return default
    return out if math.isfinite(out) else default


def _is_number(value: Any) -> bool:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer too large for a float
        return False


def _header_text(value: Any) -> str | None:
    """A header field as text for the outputs (a damaged header may hold any JSON value)."""
    return None if value is None else value if isinstance(value, str) else str(value)


def _list_of(record: Mapping[str, Any], key: str) -> list[Any]:
    """``record[key]`` when it is a list, else nothing (a damaged record holds any JSON value)."""
    value = record.get(key)
    return value if isinstance(value, list) else []


def _is_position(value: Any) -> bool:
    """A finite map coordinate within :data:`MAX_COORD_M` (a pose outside it is unreadable)."""
    return _is_number(value) and abs(float(value)) <= MAX_COORD_M


def _waypoints_of(record: Mapping[str, Any]) -> tuple[tuple[float, float, int | None], ...]:
    out = []
    for wp in _list_of(record, "waypoints"):
        if isinstance(wp, Mapping) and "x_m" in wp and "y_m" in wp:
            level = wp.get("level")
            out.append((_num(wp["x_m"]), _num(wp["y_m"]), int(level) if _is_number(level) else None))
        elif isinstance(wp, (list, tuple)) and len(wp) >= 2:
            out.append((_num(wp[0]), _num(wp[1]), int(wp[2]) if len(wp) > 2 and _is_number(wp[2]) else None))
    return tuple(out)


def _obstacle_positions(record: Mapping[str, Any], pose: tuple[float, float, float] | None
                        ) -> list[tuple[Any, float, float | None, float | None]]:
    """(id, distance to the walker, map x, map y) of each confirmed track of a ``tracks`` record.

    Tracks in the map frame carry ``x_m``/``y_m``; tracks in the user frame carry ``x_m``/``z_m``
    (right / forward of the walker), whose distance is measured directly.
    """
    out: list[tuple[Any, float, float | None, float | None]] = []
    for i, tr in enumerate(_list_of(record, "tracks")):
        if not isinstance(tr, Mapping) or not tr.get("confirmed", True):
            continue
        tid = tr.get("id", i)
        if not isinstance(tid, (int, str)):  # a damaged id (a list, a dict) cannot be counted
            tid = i
        if "y_m" in tr and "x_m" in tr:
            x, y = _num(tr["x_m"]), _num(tr["y_m"])
            if pose is None:
                continue
            out.append((tid, math.hypot(x - pose[0], y - pose[1]), x, y))
        elif "z_m" in tr and "x_m" in tr:
            rx, fz = _num(tr["x_m"]), _num(tr["z_m"])
            mx = my = None
            if pose is not None:  # right = (sin yaw, -cos yaw), forward = (cos yaw, sin yaw)
                c, s = math.cos(pose[2]), math.sin(pose[2])
                mx, my = pose[0] + fz * c + rx * s, pose[1] + fz * s - rx * c
            out.append((tid, math.hypot(rx, fz), mx, my))
    return out


def _describe(record: Mapping[str, Any]) -> tuple[str, str, dict[str, Any]] | None:
    """(kind, text, detail) for a timeline entry, or None for records not shown (poses)."""
    rtype = str(record.get("type"))
    if rtype in ("pose", "tracks", "session"):
        return None
    if rtype == "route":
        reason = str(record.get("reason", "start"))
        n = len(_list_of(record, "waypoints"))
        length = _num(record.get("length_m"))
        dest = record.get("destination")
        to = f" to {dest}" if dest else ""
        words = {"start": "Route", "replan": "Re-planned route", "reroute": "Re-routed"}
        text = f"{words.get(reason, 'Route (' + reason + ')')}{to}: {length:.1f} m, {n} waypoints"
        detail: dict[str, Any] = {"reason": reason, "length_m": length}
        if dest:
            detail["destination"] = _header_text(dest)  # as text: a damaged log may hold anything
        return ("route", text, detail)
    if rtype == "announce":
        priority = str(record.get("priority", "info"))
        end = str(record.get("end", "unknown"))
        return ("announce", f"Said ({priority}, {end}): {record.get('text', '')}",
                {"priority": priority, "end": end})
    if rtype == "alert":
        kind = str(record.get("kind", "unknown"))
        message = record.get("text") or record.get("message")
        return ("alert", f"Alert: {kind}" + (f": {message}" if message else ""), {"alert": kind})
    if rtype == "command":
        source = str(record.get("source", "unknown"))
        action = str(record.get("action", "unknown"))
        dest = record.get("destination")
        text = f"Command ({source}): {action}" + (f" {dest}" if dest else "")
        detail = {"source": source, "action": action}
        if dest:
            detail["destination"] = _header_text(dest)  # as text: a damaged log may hold anything
        return ("command", text, detail)
    if rtype == "arrived":
        dest = record.get("destination") or record.get("place")
        return ("arrived", "Arrived" + (f" at {dest}" if dest else ""), {})
    extra = record.get("text") or record.get("message") or record.get("name") or ""
    return (rtype, f"{rtype.capitalize()}" + (f": {extra}" if extra else ""), {})


def review_records(
    header: Mapping[str, Any],
    records: Iterable[Mapping[str, Any]],
    *,
    log: str = "",
    error_s: float = DEFAULT_ERROR_S,
    off_course_m: float = DEFAULT_OFF_COURSE_M,
    encounter_m: float = DEFAULT_ENCOUNTER_M,
    truncated: bool = False,
    skipped_lines: int = 0,
    repeat_gap_s: float = DEFAULT_REPEAT_GAP_S,
) -> SessionReview:
    """Review parsed log records (header apart); see the module docstring for the definitions.

    In the timeline, an alert repeated within ``repeat_gap_s`` of its previous occurrence is
    folded into one entry ("Alert: route_blocked, 28 times in 1.0 s"); the counts are exact.
    """
    recs = sorted((r for r in records if isinstance(r, Mapping) and r.get("type") != "session"),
                  key=lambda r: _num(r.get("t")))
    pose: tuple[float, float, float] | None = None  # x, y, yaw
    level = int(_num(header.get("level"), 0))
    route: tuple[tuple[float, float, int | None], ...] | None = None
    route_reason = "start"
    first_route_t: float | None = None
    arrived_t: float | None = None
    distance = 0.0
    last_xy: tuple[float, float] | None = None
    stretches: list[OffCourseStretch] = []
    open_start: tuple[float, float, float, int] | None = None  # t, x, y, level
    open_max = 0.0
    open_reason = "start"
    replans = reroutes = 0
    alerts: Counter[str] = Counter()
    ends: Counter[str] = Counter()
    priorities: Counter[str] = Counter()
    cut_off = 0
    by_source: Counter[str] = Counter()
    by_action: Counter[str] = Counter()
    encountered: set[Any] = set()
    closest: float | None = None
    timeline: list[TimelineEntry] = [
        TimelineEntry(0.0, "session", _session_text(header),
                      detail={"redacted_text": _session_text({"started_at": header.get("started_at")})})]
    trajectory: list[tuple[float, float, float, int, bool]] = []
    pose_times: list[float] = []
    routes: list[tuple[float, str, tuple[tuple[float, float, int], ...]]] = []
    obstacles: list[tuple[float, float, float, int]] = []
    last_t = 0.0

    def where() -> tuple[float | None, float | None, int | None]:
        return (pose[0], pose[1], level) if pose is not None else (None, None, None)

    def close_stretch(t_end: float) -> None:
        nonlocal open_start, open_max
        if open_start is None:
            return
        t0, x0, y0, lvl0 = open_start
        is_error = (t_end - t0) > error_s + _STAMP_EPS_S
        stretches.append(OffCourseStretch(t0, t_end, open_max, x0, y0, lvl0, is_error, open_reason))
        ex, ey, elvl = where()
        if is_error:
            timeline.append(TimelineEntry(
                t_end, "back_on_course",
                f"Back on course after {t_end - t0:.1f} s off course (walking error, "
                f"up to {open_max:.1f} m away)", ex, ey, elvl, True))
        else:
            timeline.append(TimelineEntry(
                t_end, "back_on_course", f"Back on course after {t_end - t0:.1f} s", ex, ey, elvl))
        open_start, open_max = None, 0.0

    for rec in recs:
        t = _num(rec.get("t"))
        last_t = max(last_t, t)
        rtype = rec.get("type")
        if rtype == "pose":
            if not (_is_position(rec.get("x_m")) and _is_position(rec.get("y_m"))):
                skipped_lines += 1  # NaN, text or absurd: not a jump to the origin
                continue
            x, y = float(rec["x_m"]), float(rec["y_m"])
            level = int(_num(rec.get("level"), level))
            pose = (x, y, _num(rec.get("yaw_rad")))
            if last_xy is not None:
                distance += math.hypot(x - last_xy[0], y - last_xy[1])
            last_xy = (x, y)
            off = False
            if route is not None and arrived_t is None:
                d = distance_to_route_m(x, y, level, route)
                off = d is not None and d > off_course_m
                if off and d is not None:
                    if open_start is None:
                        open_start, open_max, open_reason = (t, x, y, level), d, route_reason
                        timeline.append(TimelineEntry(
                            t, "off_course", f"Off course, {d:.1f} m from the route", x, y, level))
                    open_max = max(open_max, d)
                else:
                    close_stretch(t)
            trajectory.append((t, x, y, level, off))
            pose_times.append(t)
            continue
        if rtype == "tracks":
            for tid, dist, mx, my in _obstacle_positions(rec, pose):
                if closest is None or dist < closest:
                    closest = dist
                if mx is not None and my is not None:
                    obstacles.append((t, mx, my, level))
                if dist <= encounter_m and tid not in encountered:
                    encountered.add(tid)
                    ex, ey, elvl = where()
                    timeline.append(TimelineEntry(
                        t, "obstacle", f"Obstacle {tid} within {dist:.1f} m", ex, ey, elvl,
                        detail={"track_id": tid, "distance_m": dist}))
            continue
        described = _describe(rec)
        if described is None:
            continue
        kind, text, detail = described
        ex, ey, elvl = where()
        entry_t = t
        if rtype == "announce":
            if _is_number(rec.get("x_m")) and _is_number(rec.get("y_m")):
                ex, ey = float(rec["x_m"]), float(rec["y_m"])
            # an utterance is logged when it ends; the timeline shows when (and where) it was said
            for key in ("start_t", "queued_t"):
                if _is_number(rec.get(key)) and float(rec[key]) <= t:
                    entry_t = float(rec[key])
                    at = bisect.bisect_right(pose_times, entry_t) - 1
                    if at >= 0:
                        _, ex, ey, elvl, _ = trajectory[at]
                    break
        if rtype == "route":
            waypoints = _waypoints_of(rec)
            reason = str(rec.get("reason", "start"))
            if reason == "replan":
                replans += 1
            elif reason == "reroute":
                reroutes += 1
            if waypoints:
                route, route_reason = waypoints, reason
                if first_route_t is None:
                    first_route_t = t
                routes.append((t, reason, tuple((wx, wy, level if wl is None else wl)
                                                for wx, wy, wl in waypoints)))
                if arrived_t is not None:  # a new trip after an arrival
                    arrived_t = None
            else:
                close_stretch(t)
                route = None
        elif rtype == "alert":
            alerts[str(rec.get("kind", "unknown"))] += 1
        elif rtype == "announce":
            end = str(rec.get("end", "unknown"))
            priority = str(rec.get("priority", "info"))
            ends[end] += 1
            priorities[priority] += 1
            if priority == "guidance" and end in ("interrupted", "replaced"):
                cut_off += 1
        elif rtype == "command":
            by_source[str(rec.get("source", "unknown"))] += 1
            action = str(rec.get("action", "unknown"))
            by_action[action] += 1
            if action in _ROUTE_ENDING_ACTIONS and route is not None:
                close_stretch(t)
                route = None
            if action in _WALK_ACTIONS:
                continue
        elif rtype == "arrived":
            close_stretch(t)
            if arrived_t is None:
                arrived_t = t
        timeline.append(TimelineEntry(entry_t, kind, text, ex, ey, elvl, detail=detail))
    close_stretch(trajectory[-1][0] if trajectory else last_t)
    if first_route_t is None:
        travel = 0.0
    else:
        travel = (arrived_t if arrived_t is not None else last_t) - first_route_t
    timeline.sort(key=lambda e: e.t_s)
    # mark the start of each walking error so "jump to next error" lands where it began
    error_starts = {s.t_start_s for s in stretches if s.is_error}
    timeline = [TimelineEntry(e.t_s, "walking_error",
                              e.text.replace("Off course", "Walking error: off course"),
                              e.x_m, e.y_m, e.level, True, e.detail)
                if e.kind == "off_course" and e.t_s in error_starts else e for e in timeline]
    timeline = _collapse_repeats(timeline, repeat_gap_s)
    return SessionReview(
        log=log,
        header=dict(header),
        travel_time_s=max(0.0, travel),
        distance_m=distance,
        stretches=tuple(stretches),
        replans=replans,
        reroutes=reroutes,
        alerts=dict(sorted(alerts.items())),
        utterances={k: ends[k] for k in (*END_STATES, *sorted(set(ends) - set(END_STATES))) if ends[k]},
        utterances_by_priority=dict(sorted(priorities.items())),
        guidance_cut_off=cut_off,
        commands_by_source=dict(sorted(by_source.items())),
        commands_by_action=dict(sorted(by_action.items())),
        obstacle_encounters=len(encountered),
        closest_obstacle_m=closest,
        arrived=arrived_t is not None,
        truncated=truncated,
        skipped_lines=skipped_lines,
        duration_s=last_t,
        timeline=tuple(timeline),
        trajectory=tuple(trajectory),
        routes=tuple(routes),
        obstacles=tuple(obstacles),
        error_s=error_s,
        off_course_m=off_course_m,
    )


def _collapse_repeats(entries: list[TimelineEntry], gap_s: float) -> list[TimelineEntry]:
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


def _session_text(header: Mapping[str, Any]) -> str:
    parts = ["Session started"]
    if header.get("started_at"):
        parts.append(f"at {header['started_at']}")
    if header.get("map"):
        parts.append(f"on map {PurePath(str(header['map'])).name}")
    if header.get("source"):
        parts.append(f"from source {header['source']}")
    return " ".join(parts)


def review_log(
    path_or_records: str | Path | Any,
    *,
    error_s: float = DEFAULT_ERROR_S,
    off_course_m: float = DEFAULT_OFF_COURSE_M,
    encounter_m: float = DEFAULT_ENCOUNTER_M,
) -> SessionReview:
    """Review a session log: a path, an :class:`isana.io.log.SessionLog`, or a list of records.

    A list may start with the header record (``type == "session"``). A path is read with
    :func:`isana.io.log.read_log` (tolerant of a truncated last line; raises ``LogError``).
    """
    if not (error_s >= 0 and math.isfinite(error_s)):
        raise ValueError(f"error_s must be a non-negative number of seconds, not {error_s!r}")
    if not (off_course_m > 0 and math.isfinite(off_course_m)):
        raise ValueError(f"off_course_m must be a positive distance in metres, not {off_course_m!r}")
    if isinstance(path_or_records, (str, Path)):
        from isana.io.log import read_log

        path_or_records = read_log(path_or_records)
    if hasattr(path_or_records, "header") and hasattr(path_or_records, "records"):
        slog = path_or_records
        return review_records(slog.header, slog.records, log=str(getattr(slog, "path", "")),
                              error_s=error_s, off_course_m=off_course_m, encounter_m=encounter_m,
                              truncated=bool(getattr(slog, "truncated", False)),
                              skipped_lines=int(getattr(slog, "skipped_lines", 0)))
    records = list(cast("Iterable[Mapping[str, Any]]", path_or_records))
    header: Mapping[str, Any] = {}
    if records and isinstance(records[0], Mapping) and records[0].get("type") == "session":
        header, records = records[0], records[1:]
    return review_records(header, records, error_s=error_s, off_course_m=off_course_m,
                          encounter_m=encounter_m)


# --------------------------------------------------------------------------- timeline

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


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def format_timeline(review: SessionReview, *, redact: bool = False) -> str:
    """The timeline as plain lines: ``  12.3 s  at 4.0, 2.5 (level 1)  text``."""
    lines = [f"{review.name}: {_plural(len(review.timeline), 'event')}, "
             f"{_plural(review.walking_errors, 'walking error')}"]
    for e in review.timeline:
        where = ""
        if not redact and e.x_m is not None and e.y_m is not None:
            where = f"  at {e.x_m:.1f}, {e.y_m:.1f}" + (f" (level {e.level})" if e.level is not None else "")
        mark = "  [error]" if e.is_error else ""
        lines.append(f"{e.t_s:8.1f} s{where}  {e.shown_text(redact=redact)}{mark}")
    return "\n".join(lines)


# --------------------------------------------------------------------------- table and CSV

_TABLE_COLUMNS: tuple[tuple[str, str], ...] = (
    ("Errors", "walking_errors"),
    ("Time(s)", "travel_time_s"),
    ("Distance(m)", "distance_m"),
    ("Off course(s)", "time_off_course_s"),
    ("Replans", "replans"),
    ("Reroutes", "reroutes"),
    ("Alerts", "alerts_total"),
    ("Cut off", "guidance_cut_off"),
    ("Arrived", "arrived"),
)


def _row_values(review: SessionReview) -> dict[str, Any]:
    return {
        "walking_errors": review.walking_errors,
        "travel_time_s": review.travel_time_s,
        "distance_m": review.distance_m,
        "time_off_course_s": review.time_off_course_s,
        "replans": review.replans,
        "reroutes": review.reroutes,
        "alerts_total": sum(review.alerts.values()),
        "guidance_cut_off": review.guidance_cut_off,
        "arrived": review.arrived,
    }


def _cell(value: Any, key: str) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if key in ("walking_errors", "replans", "reroutes", "alerts_total", "guidance_cut_off"):
        return f"{value:.1f}"  # an average of counts, as in the paper's Avg. column
    return f"{value:.1f}"


def format_table(reviews: Sequence[SessionReview]) -> str:
    """Table 1 style: one row per session (its log name), criteria as columns, then an average.

    Plain text with spaces only: no escape codes, no box drawing, so it reads well in a screen
    reader and pastes into any report.
    """
    header = ["Session", *(title for title, _ in _TABLE_COLUMNS)]
    rows = []
    for r in reviews:
        values = _row_values(r)
        rows.append([r.name, *(_cell(values[k], k) for _, k in _TABLE_COLUMNS)])
    if reviews:
        avg: list[str] = ["Average"]
        for _, key in _TABLE_COLUMNS:
            vals = [_row_values(r)[key] for r in reviews]
            if key == "arrived":
                avg.append(f"{sum(bool(v) for v in vals)}/{len(vals)}")
            else:
                avg.append(f"{statistics.fmean(float(v) for v in vals):.1f}")
        rows.append(avg)
    widths = [max(len(row[i]) for row in [header, *rows]) for i in range(len(header))]

    def fmt(row: list[str]) -> str:
        first = row[0].ljust(widths[0])
        rest = [cell.rjust(w) for cell, w in zip(row[1:], widths[1:])]
        return "  ".join([first, *rest]).rstrip()

    return "\n".join(fmt(row) for row in [header, *rows])


_CSV_FIXED = ("log", "travel_time_s", "distance_m", "walking_errors", "replans", "reroutes",
              "time_off_course_s", "guidance_cut_off", "obstacle_encounters", "closest_obstacle_m",
              "arrived", "truncated", "trainee", "route", "started_at")
_CSV_INTS = frozenset({"walking_errors", "replans", "reroutes", "guidance_cut_off",
                       "obstacle_encounters"})
_CSV_BOOLS = frozenset({"arrived", "truncated"})
_CSV_FLOATS = frozenset({"travel_time_s", "distance_m", "time_off_course_s", "closest_obstacle_m"})


def format_csv(reviews: Sequence[SessionReview], *, redact: bool = False) -> str:
    """A header and one row per log (no average row); alerts and utterances as ``alerts.KIND``.

    Floats are written in full (``repr``) so :func:`parse_csv` gives the same numbers back.
    """
    alert_kinds = sorted({k for r in reviews for k in r.alerts})
    end_kinds = sorted({k for r in reviews for k in r.utterances})
    columns = [*_CSV_FIXED, *(f"alerts.{k}" for k in alert_kinds), *(f"utterances.{k}" for k in end_kinds)]
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for r in reviews:
        j = r.as_json(redact=redact)
        values = {
            **{k: j.get(k) for k in _CSV_FIXED},
            "obstacle_encounters": r.obstacle_encounters,
            "closest_obstacle_m": r.closest_obstacle_m,
        }
        row = []
        for col in columns:
            if col.startswith("alerts."):
                value: Any = r.alerts.get(col[7:], 0)
            elif col.startswith("utterances."):
                value = r.utterances.get(col[11:], 0)
            else:
                value = values.get(col)
            if value is None:
                row.append("")
            elif isinstance(value, bool):
                row.append("true" if value else "false")
            elif isinstance(value, float):
                row.append(repr(value))
            else:
                row.append(str(value))
        writer.writerow(row)
    return buf.getvalue()


def parse_csv(text: str) -> list[dict[str, Any]]:
    """Rows of :func:`format_csv` back as dicts with ``alerts``/``utterances`` rebuilt."""
    rows = []
    for raw in csv.DictReader(io.StringIO(text)):
        row: dict[str, Any] = {"alerts": {}, "utterances": {}}
        for key, cell in raw.items():
            if key.startswith("alerts."):
                if int(cell):
                    row["alerts"][key[7:]] = int(cell)
            elif key.startswith("utterances."):
                if int(cell):
                    row["utterances"][key[11:]] = int(cell)
            elif cell == "":
                row[key] = None
            elif key in _CSV_INTS:
                row[key] = int(cell)
            elif key in _CSV_BOOLS:
                row[key] = cell == "true"
            elif key in _CSV_FLOATS:
                row[key] = float(cell)
            else:
                row[key] = cell
        rows.append(row)
    return rows


# --------------------------------------------------------------------------- comparisons

@dataclass(frozen=True, slots=True)
class Comparison:
    """Sessions grouped by trainee (progress over time) or by route (trainees side by side)."""

    by: str
    groups: Mapping[str, tuple[SessionReview, ...]]

    def as_json(self, *, redact: bool = False) -> dict[str, Any]:
        """Per group: the sessions in order and the change from the first to the last."""
        out: dict[str, Any] = {"by": self.by, "groups": []}
        for key, sessions in self.groups.items():
            first, last = sessions[0], sessions[-1]
            out["groups"].append({
                self.by: key,
                "sessions": [
                    {"log": PurePath(s.log).name if redact else s.log,
                     "started_at": _header_text(s.header.get("started_at")),
                     "trainee": s.trainee, "route": s.route_name, "walking_errors": s.walking_errors,
                     "travel_time_s": s.travel_time_s, "arrived": s.arrived}
                    for s in sessions],
                "mean_walking_errors": statistics.fmean(s.walking_errors for s in sessions),
                "mean_travel_time_s": statistics.fmean(s.travel_time_s for s in sessions),
                "change_walking_errors": last.walking_errors - first.walking_errors,
                "change_travel_time_s": last.travel_time_s - first.travel_time_s,
            })
        return out


def compare_reviews(reviews: Sequence[SessionReview], by: str = "trainee") -> Comparison:
    """Group sessions by ``"trainee"`` (ordered by start time) or by ``"route"``."""
    if by not in ("trainee", "route"):
        raise ValueError(f"compare by {by!r}: expected 'trainee' or 'route'")
    groups: dict[str, list[SessionReview]] = {}
    for r in reviews:
        groups.setdefault(r.trainee if by == "trainee" else r.route_name, []).append(r)
    ordered = {k: tuple(sorted(v, key=lambda s: (str(s.header.get("started_at") or ""), s.log)))
               for k, v in sorted(groups.items())}
    return Comparison(by, ordered)


def format_comparison(comparison: Comparison) -> str:
    """Plain text: for each group, its sessions in order with errors and time, then the change."""
    lines: list[str] = []
    other = "route" if comparison.by == "trainee" else "trainee"
    for key, sessions in comparison.groups.items():
        lines.append(f"{comparison.by.capitalize()} {key}: {_plural(len(sessions), 'session')}")
        for s in sessions:
            when = s.header.get("started_at") or "unknown time"
            label = s.route_name if other == "route" else s.trainee
            lines.append(f"  {s.name}  {when}  {label}: {_plural(s.walking_errors, 'error')}, "
                         f"{s.travel_time_s:.1f} s, {'arrived' if s.arrived else 'did not arrive'}")
        if len(sessions) > 1:
            d_err = sessions[-1].walking_errors - sessions[0].walking_errors
            d_t = sessions[-1].travel_time_s - sessions[0].travel_time_s
            lines.append(f"  first to last: errors {d_err:+d}, time {d_t:+.1f} s")
    return "\n".join(lines)
