"""The Review screen: the sessions (trainee, date, route, result), then one session's figures and
its timeline, walked with n, p and e."""

from __future__ import annotations

import os
from typing import Any, ClassVar

from textual.binding import BindingType

from isana.errors import IsanaError
from isana_tui.screens.base import FactScreen, bindings_for

__all__ = ["ReviewScreen"]


class ReviewScreen(FactScreen):
    """Sessions, their metrics, and a timeline navigable by keys (n, p, e)."""

    BINDINGS: ClassVar[list[BindingType]] = bindings_for("review")

    def __init__(self, logs: list[str]) -> None:
        super().__init__()
        self.logs = logs
        self.review: Any = None
        self.cursor: Any = None
        self._timeline_start = 0

    def build_lines(self) -> list[str]:
        if self.review is None:
            return self._list_lines()
        r = self.review
        trainee = r.header.get("trainee") or "unknown"
        lines = [f"Review screen, session {r.name}. n next event, p previous, e next walking "
                 "error, Escape back.",
                 f"Trainee: {trainee}",
                 f"Arrived: {'yes' if r.arrived else 'no'}",
                 (f"Travel time: {r.travel_time_s:.1f} s; distance walked {r.distance_m:.1f} m"
                  if r.arrived else f"Did not arrive; session length {r.duration_s:.1f} s, "
                                    f"distance walked {r.distance_m:.1f} m"),
                 f"Walking errors: {r.walking_errors}; time off course {r.time_off_course_s:.1f} s",
                 f"Re-plans: {r.replans}; re-routes: {r.reroutes}",
                 "Alerts: " + (", ".join(f"{k} {v}" for k, v in sorted(r.alerts.items()))
                               or "none"),
                 "Utterances: " + (", ".join(f"{k} {v}" for k, v in sorted(r.utterances.items()))
                                   or "none"),
                 f"Timeline: {len(r.timeline)} events"]
        self._timeline_start = len(lines)
        lines += [f"{e.t_s:7.1f} s {e.kind}{' (error)' if e.is_error else ''}: {e.text}"
                  for e in r.timeline]
        return lines

    def _list_lines(self) -> list[str]:
        if not self.logs:
            return ["Review screen. No session logs found. Logs are written to the logs folder "
                    "(ISANA_LOG_DIR). Escape goes back."]
        from isana_tui.session_list import describe_log

        lines = [f"Review screen. {len(self.logs)} sessions; choose one with Up and Down, "
                 "Enter opens."]
        lines += [describe_log(p) for p in self.logs]
        return lines

    def initial_cursor(self) -> int:
        return 1

    def _timeline_line(self) -> int:
        index = self.cursor.index if self.cursor is not None else 0
        return self._timeline_start + max(0, index)

    def action_open(self) -> None:
        from isana.review import TimelineCursor, review_log

        if self.review is not None or not self.logs:
            return
        index = self.facts.cursor_line - 1
        if not 0 <= index < len(self.logs):
            return
        try:
            self.review = review_log(self.logs[index])
        except (IsanaError, ValueError) as err:
            self.isana.say_error(f"Cannot open the session {os.path.basename(self.logs[index])}: "
                                 f"{err}")
            return
        self.cursor = TimelineCursor(self.review.timeline)
        self.rebuild(cursor_line=1)

    def _show_event(self, entry: Any) -> None:
        """Move the marked line to the event at once and say it."""
        self.rebuild(cursor_line=self._timeline_line())
        self.isana.session.notice(f"{entry.t_s:.1f} seconds, {entry.kind}: {entry.text}")

    def _sync(self) -> bool:
        """Put the timeline cursor on the marked line (Up/Down may have moved it); False when
        the marked line is above the timeline."""
        index = self.facts.cursor_line - self._timeline_start
        if self.cursor is None or index < 0 or not self.cursor.entries:
            return False
        self.cursor.index = min(index, len(self.cursor.entries) - 1)
        return True

    def action_step(self, delta: int) -> None:
        if self.cursor is None:
            return
        before = self.cursor.index
        if not self._sync():
            entry = self.cursor.current if delta > 0 else None  # n from above: the first event
            before = -1
        else:
            before = self.cursor.index
            entry = self.cursor.next() if delta > 0 else self.cursor.previous()
        if entry is None or self.cursor.index == before:
            self.isana.session.notice("No more events that way.")
            return
        self._show_event(entry)

    def action_next_error(self) -> None:
        if self.cursor is None:
            return
        entries = self.cursor.entries
        if not self._sync() and entries and entries[0].kind == "walking_error":
            self.cursor.index = 0
            entry = entries[0]
        else:
            entry = self.cursor.next_error()
        if entry is None:
            self.isana.session.notice("No more walking errors.")
            return
        self._show_event(entry)

    def action_back(self) -> None:
        if self.review is not None:
            self.review = None
            self.cursor = None
            self.rebuild(cursor_line=1)
            return
        super().action_back()
