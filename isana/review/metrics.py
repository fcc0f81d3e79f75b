"""Table-1 metrics of one session: walking errors against the route in force, travel, what happened.

The paper (section 7.4.2, Table 1) counts *walking errors* — travel off course for more than
3 s — and travel time per subject. A walking error is one continuous stretch of more than
``error_s`` seconds during which the walker is farther than ``off_course_m`` from the route
*in force at that moment*: a re-plan replaces the route, so walking the new route is not an
error. A stretch starts at the first off-course pose and ends at the first pose back on
course, at arrival, when the route is cancelled, or at the last pose of the log (a log cut off
by a crash still reviews).

Pure (events in, values out) except :func:`review_log` reading a path through
:func:`isana.io.log.read_log`.
"""

from __future__ import annotations

import bisect
import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, cast

from isana.review.model import (
    DEFAULT_ENCOUNTER_M,
    DEFAULT_ERROR_S,
    DEFAULT_OFF_COURSE_M,
    DEFAULT_REPEAT_GAP_S,
    END_STATES,
    OffCourseStretch,
    SessionReview,
    TimelineEntry,
)
from isana.review.parse import (
    AlertEvent,
    ArrivedEvent,
    CommandEvent,
    Event,
    PoseEvent,
    RouteEvent,
    SaidEvent,
    TracksEvent,
    Unreadable,
    Waypoint,
    num,
    parse_event,
)
from isana.review.redact import Redactor, coarsen
from isana.review.timeline import collapse_repeats, describe, session_text

__all__ = ["distance_to_route_m", "review_log", "review_records"]

#: commands that end the route in force (navigation stopped by the user)
_ROUTE_ENDING_ACTIONS = frozenset({"cancel", "reset"})
#: stamps are floats: a stretch of "exactly" the limit (e.g. 0.3 + 3.0 - 0.3) is not an error
_STAMP_EPS_S = 1e-6
#: the trainer's walking keys: counted as commands, but not listed one by one in the timeline
_WALK_ACTIONS = frozenset({"step_forward", "step_back", "turn_left", "turn_right", "turn_left_90",
                           "turn_right_90"})
_CUT_OFF_ENDS = frozenset({"interrupted", "replaced"})
#: distinct reasons for skipped records kept in a review
_MAX_REASONS = 5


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


def _obstacle_positions(event: TracksEvent, pose: tuple[float, float, float] | None
                        ) -> list[tuple[Any, float, float, float]]:
    """(id, distance to the walker, map x, map y) of each confirmed track (none before a pose)."""
    if pose is None:
        return []
    return [(tr.track_id, math.hypot(tr.x_m - pose[0], tr.y_m - pose[1]), tr.x_m, tr.y_m)
            for tr in event.tracks]


class _Walk:
    """The running state of one review: the route in force, the open stretch, the counts."""

    def __init__(self, header: Mapping[str, Any], error_s: float, off_course_m: float,
                 encounter_m: float) -> None:
        self.error_s, self.off_course_m, self.encounter_m = error_s, off_course_m, encounter_m
        self.pose: tuple[float, float, float] | None = None  # x, y, yaw
        self.level = int(num(header.get("level"), 0))
        self.route: tuple[Waypoint, ...] | None = None
        self.route_reason = "start"
        self.first_route_t: float | None = None
        self.arrived_t: float | None = None
        self.distance = 0.0
        self.stretches: list[OffCourseStretch] = []
        self.open_start: tuple[float, float, float, int] | None = None  # t, x, y, level
        self.open_max = 0.0
        self.open_reason = "start"
        self.replans = self.reroutes = self.cut_off = 0
        self.unreadable: list[str] = []
        self.alerts: Counter[str] = Counter()
        self.ends: Counter[str] = Counter()
        self.priorities: Counter[str] = Counter()
        self.by_source: Counter[str] = Counter()
        self.by_action: Counter[str] = Counter()
        self.encountered: set[Any] = set()
        self.closest: float | None = None
        self.timeline: list[TimelineEntry] = [
            TimelineEntry(0.0, "session", session_text(header),
                          detail={"redacted_text": "Session started"})]
        self.trajectory: list[tuple[float, float, float, int, bool]] = []
        self.pose_times: list[float] = []
        self.routes: list[tuple[float, str, tuple[tuple[float, float, int], ...]]] = []
        self.obstacles: list[tuple[float, float, float, int]] = []
        self.last_t = 0.0

    def where(self) -> tuple[float | None, float | None, int | None]:
        """The walker's last position (None before the first pose)."""
        return (self.pose[0], self.pose[1], self.level) if self.pose is not None else (None, None, None)

    def close_stretch(self, t_end: float) -> None:
        """End the open off-course stretch (if any) at ``t_end``."""
        if self.open_start is None:
            return
        t0, x0, y0, lvl0 = self.open_start
        is_error = (t_end - t0) > self.error_s + _STAMP_EPS_S
        self.stretches.append(OffCourseStretch(t0, t_end, self.open_max, x0, y0, lvl0, is_error,
                                               self.open_reason))
        ex, ey, elvl = self.where()
        text = f"Back on course after {t_end - t0:.1f} s"
        if is_error:
            text += f" off course (walking error, up to {self.open_max:.1f} m away)"
        self.timeline.append(TimelineEntry(t_end, "back_on_course", text, ex, ey, elvl, is_error))
        self.open_start, self.open_max = None, 0.0

    def on_pose(self, e: PoseEvent) -> None:
        """Distance walked, and off course or back on it against the route in force."""
        if e.level is not None:
            self.level = e.level
        if self.pose is not None:
            self.distance += math.hypot(e.x_m - self.pose[0], e.y_m - self.pose[1])
        self.pose = (e.x_m, e.y_m, e.yaw_rad)
        off = False
        if self.route is not None and self.arrived_t is None:
            d = distance_to_route_m(e.x_m, e.y_m, self.level, self.route)
            off = d is not None and d > self.off_course_m
            if off and d is not None:
                if self.open_start is None:
                    self.open_start, self.open_max = (e.t_s, e.x_m, e.y_m, self.level), d
                    self.open_reason = self.route_reason
                    text = f"Off course, {d:.1f} m from the route"
                    self.timeline.append(TimelineEntry(e.t_s, "off_course", text, e.x_m, e.y_m, self.level))
                self.open_max = max(self.open_max, d)
            else:
                self.close_stretch(e.t_s)
        self.trajectory.append((e.t_s, e.x_m, e.y_m, self.level, off))
        self.pose_times.append(e.t_s)

    def on_tracks(self, e: TracksEvent) -> None:
        """Closest approach, obstacle positions and first encounters."""
        for tid, dist, mx, my in _obstacle_positions(e, self.pose):
            if self.closest is None or dist < self.closest:
                self.closest = dist
            self.obstacles.append((e.t_s, mx, my, self.level))
            if dist <= self.encounter_m and tid not in self.encountered:
                self.encountered.add(tid)
                ex, ey, elvl = self.where()
                self.timeline.append(TimelineEntry(
                    e.t_s, "obstacle", f"Obstacle {tid} within {dist:.1f} m", ex, ey, elvl,
                    detail={"track_id": tid, "distance_m": dist}))

    def on_route(self, e: RouteEvent) -> None:
        """A new route in force (counted by reason), or navigation ended (no waypoints)."""
        if e.reason == "replan":
            self.replans += 1
        elif e.reason == "reroute":
            self.reroutes += 1
        if not e.waypoints:
            self.close_stretch(e.t_s)
            self.route = None
            return
        self.route, self.route_reason = e.waypoints, e.reason
        if self.first_route_t is None:
            self.first_route_t = e.t_s
        self.routes.append((e.t_s, e.reason, tuple((wx, wy, self.level if wl is None else wl)
                                                   for wx, wy, wl in e.waypoints)))
        self.arrived_t = None  # a new trip after an arrival

    def on_said(self, e: SaidEvent) -> None:
        """Utterances by end and priority; guidance cut off."""
        self.ends[e.end] += 1
        self.priorities[e.priority] += 1
        if e.priority == "guidance" and e.end in _CUT_OFF_ENDS:
            self.cut_off += 1

    def said_where(self, e: SaidEvent) -> tuple[float, float | None, float | None, int | None]:
        """When and where an utterance was said (it is logged when it ends)."""
        ex, ey, elvl = self.where()
        if e.x_m is not None and e.y_m is not None:
            ex, ey = e.x_m, e.y_m
        if e.said_t_s is None:
            return e.t_s, ex, ey, elvl
        at = bisect.bisect_right(self.pose_times, e.said_t_s) - 1
        if at >= 0:
            _, ex, ey, elvl, _ = self.trajectory[at]
        return e.said_t_s, ex, ey, elvl

    def on_command(self, e: CommandEvent) -> None:
        """Commands by source and action; cancel and reset end the route in force."""
        self.by_source[e.source] += 1
        self.by_action[e.action] += 1
        if e.action in _ROUTE_ENDING_ACTIONS and self.route is not None:
            self.close_stretch(e.t_s)
            self.route = None

    def add(self, event: Event) -> None:
        """Take one event in time order."""
        self.last_t = max(self.last_t, event.t_s)
        if isinstance(event, Unreadable):
            self.unreadable.append(event.reason)  # never read as a zero (a jump to the origin)
            return
        if isinstance(event, PoseEvent):
            self.on_pose(event)
            return
        if isinstance(event, TracksEvent):
            self.on_tracks(event)
            return
        described = describe(event)
        if described is None:
            return
        kind, text, detail = described
        ex, ey, elvl = self.where()
        entry_t = event.t_s
        if isinstance(event, SaidEvent):
            entry_t, ex, ey, elvl = self.said_where(event)
            self.on_said(event)
        elif isinstance(event, RouteEvent):
            self.on_route(event)
        elif isinstance(event, AlertEvent):
            self.alerts[event.kind] += 1
        elif isinstance(event, CommandEvent):
            self.on_command(event)
            if event.action in _WALK_ACTIONS:
                return
        elif isinstance(event, ArrivedEvent):
            self.close_stretch(event.t_s)
            if self.arrived_t is None:
                self.arrived_t = event.t_s
        self.timeline.append(TimelineEntry(entry_t, kind, text, ex, ey, elvl, detail=detail))

    def finished_timeline(self, repeat_gap_s: float) -> tuple[TimelineEntry, ...]:
        """The timeline in time order, walking errors marked where they began, bursts folded."""
        timeline = sorted(self.timeline, key=lambda e: e.t_s)
        error_starts = {s.t_start_s for s in self.stretches if s.is_error}
        timeline = [TimelineEntry(e.t_s, "walking_error",
                                  e.text.replace("Off course", "Walking error: off course"),
                                  e.x_m, e.y_m, e.level, True, e.detail)
                    if e.kind == "off_course" and e.t_s in error_starts else e for e in timeline]
        return tuple(collapse_repeats(timeline, repeat_gap_s))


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
    redactor: Redactor | None = None,
) -> SessionReview:
    """Review parsed log records (header apart); see the module docstring for the definitions.

    In the timeline, an alert repeated within ``repeat_gap_s`` of its previous occurrence is
    folded into one entry ("Alert: route_blocked, 28 times in 1.0 s"); the counts are exact.
    With a ``redactor``, names, text and clock are taken out of the header and the events
    before review, and the result's positions are coarsened (:mod:`isana.review.redact`).
    """
    events = [e for e in (parse_event(r) for r in records if isinstance(r, Mapping)) if e is not None]
    events.sort(key=lambda e: e.t_s)
    if redactor is not None:
        log, header = redactor.next_log(), redactor.header(header)
        events = [redactor.event(e) for e in events]
    walk = _Walk(header, error_s, off_course_m, encounter_m)
    for event in events:
        walk.add(event)
    walk.close_stretch(walk.trajectory[-1][0] if walk.trajectory else walk.last_t)
    walked = 0.0
    if walk.first_route_t is not None:
        end_t = walk.arrived_t if walk.arrived_t is not None else walk.last_t
        walked = max(0.0, end_t - walk.first_route_t)
    ends = walk.ends
    review = SessionReview(
        log=log,
        header=dict(header),
        travel_time_s=walked if walk.arrived_t is not None else None,
        time_walked_s=walked,
        distance_m=walk.distance,
        stretches=tuple(walk.stretches),
        replans=walk.replans,
        reroutes=walk.reroutes,
        alerts=dict(sorted(walk.alerts.items())),
        utterances={k: ends[k] for k in (*END_STATES, *sorted(set(ends) - set(END_STATES))) if ends[k]},
        utterances_by_priority=dict(sorted(walk.priorities.items())),
        guidance_cut_off=walk.cut_off,
        commands_by_source=dict(sorted(walk.by_source.items())),
        commands_by_action=dict(sorted(walk.by_action.items())),
        obstacle_encounters=len(walk.encountered),
        closest_obstacle_m=walk.closest,
        arrived=walk.arrived_t is not None,
        truncated=truncated,
        skipped_lines=skipped_lines + len(walk.unreadable),
        skipped_reasons=tuple(dict.fromkeys(walk.unreadable))[:_MAX_REASONS],
        duration_s=walk.last_t,
        timeline=walk.finished_timeline(repeat_gap_s),
        trajectory=tuple(walk.trajectory),
        routes=tuple(walk.routes),
        obstacles=tuple(walk.obstacles),
        error_s=error_s,
        off_course_m=off_course_m,
    )
    return coarsen(review) if redactor is not None else review


def review_log(
    path_or_records: str | Path | Any,
    *,
    error_s: float = DEFAULT_ERROR_S,
    off_course_m: float = DEFAULT_OFF_COURSE_M,
    encounter_m: float = DEFAULT_ENCOUNTER_M,
    redactor: Redactor | None = None,
) -> SessionReview:
    """Review a session log: a path, an :class:`isana.io.log.SessionLog`, or a list of records.

    A list may start with the header record (``type == "session"``). A path is read with
    :func:`isana.io.log.read_log` (tolerant of a truncated last line; raises ``LogError``).
    With a ``redactor`` the log is stripped of names, text and clock before review and the
    positions of the result are coarsened (see :mod:`isana.review.redact`).
    """
    if not (error_s >= 0 and math.isfinite(error_s)):
        raise ValueError(f"error_s must be a non-negative number of seconds, not {error_s!r}")
    if not (off_course_m > 0 and math.isfinite(off_course_m)):
        raise ValueError(f"off_course_m must be a positive distance in metres, not {off_course_m!r}")
    if isinstance(path_or_records, (str, Path)):
        from isana.io.log import read_log

        path_or_records = read_log(path_or_records)
    log, truncated, skipped = "", False, 0
    if hasattr(path_or_records, "header") and hasattr(path_or_records, "records"):
        slog = path_or_records
        header: Mapping[str, Any] = slog.header
        records: list[Mapping[str, Any]] = list(slog.records)
        log = str(getattr(slog, "path", ""))
        truncated = bool(getattr(slog, "truncated", False))
        skipped = int(getattr(slog, "skipped_lines", 0))
    else:
        records = list(cast("Iterable[Mapping[str, Any]]", path_or_records))
        header = {}
        if records and isinstance(records[0], Mapping) and records[0].get("type") == "session":
            header, records = records[0], records[1:]
    return review_records(header, records, log=log, error_s=error_s, off_course_m=off_course_m,
                          encounter_m=encounter_m, truncated=truncated, skipped_lines=skipped,
                          redactor=redactor)
