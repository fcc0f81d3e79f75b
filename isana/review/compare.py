"""Sessions side by side: by trainee (progress over time) or by route (trainees compared)."""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import PurePath
from typing import Any

from isana.review.model import SessionReview
from isana.review.parse import header_text
from isana.review.timeline import plural

__all__ = ["Comparison", "arrival_times", "compare_reviews", "format_comparison"]


def arrival_times(sessions: Sequence[SessionReview]) -> list[float]:
    """Travel times of the sessions that arrived (a non-arrival has no travel time to average)."""
    return [s.travel_time_s for s in sessions if s.travel_time_s is not None]


def _time_text(s: SessionReview) -> str:
    return f"{s.travel_time_s:.1f} s, arrived" if s.travel_time_s is not None else "did not arrive"


@dataclass(frozen=True, slots=True)
class Comparison:
    """Sessions grouped by trainee (progress over time) or by route (trainees side by side)."""

    by: str
    groups: Mapping[str, tuple[SessionReview, ...]]

    def as_json(self, *, redact: bool = False) -> dict[str, Any]:
        """Per group: the sessions in order and the change from the first to the last.

        Travel-time means and changes use the sessions that arrived only (None with too few).
        """
        out: dict[str, Any] = {"by": self.by, "groups": []}
        for key, sessions in self.groups.items():
            first, last = sessions[0], sessions[-1]
            times = arrival_times(sessions)
            out["groups"].append({
                self.by: key,
                "sessions": [
                    {"log": PurePath(s.log).name if redact else s.log,
                     "started_at": header_text(s.header.get("started_at")),
                     "trainee": s.trainee, "route": s.route_name, "walking_errors": s.walking_errors,
                     "travel_time_s": s.travel_time_s, "arrived": s.arrived}
                    for s in sessions],
                "arrived": sum(s.arrived for s in sessions),
                "did_not_arrive": sum(not s.arrived for s in sessions),
                "mean_walking_errors": statistics.fmean(s.walking_errors for s in sessions),
                "mean_travel_time_s": statistics.fmean(times) if times else None,
                "change_walking_errors": last.walking_errors - first.walking_errors,
                "change_travel_time_s": times[-1] - times[0] if len(times) > 1 else None,
            })
        return out


def compare_reviews(reviews: Sequence[SessionReview], by: str = "trainee") -> Comparison:
    """Group sessions by ``"trainee"`` (ordered by start time) or by ``"route"``."""
    if by not in ("trainee", "route"):
        raise ValueError(f"compare by {by!r}: expected 'trainee' or 'route'")
    groups: dict[str, list[SessionReview]] = {}
    for r in reviews:
        groups.setdefault(r.trainee if by == "trainee" else r.route_name, []).append(r)
    ordered = {k: tuple(sorted(v, key=lambda s: s.order_key))
               for k, v in sorted(groups.items())}
    return Comparison(by, ordered)


def format_comparison(comparison: Comparison) -> str:
    """Plain text: for each group, its sessions in order with errors and time, then the change."""
    lines: list[str] = []
    other = "route" if comparison.by == "trainee" else "trainee"
    for key, sessions in comparison.groups.items():
        lines.append(f"{comparison.by.capitalize()} {key}: {plural(len(sessions), 'session')}")
        for s in sessions:
            when = s.started_at or "unknown time"
            label = s.route_name if other == "route" else s.trainee
            lines.append(f"  {s.name}  {when}  {label}: {plural(s.walking_errors, 'error')}, {_time_text(s)}")
        if len(sessions) > 1:
            d_err = sessions[-1].walking_errors - sessions[0].walking_errors
            times = arrival_times(sessions)
            d_t = f", time {times[-1] - times[0]:+.1f} s (arrivals only)" if len(times) > 1 else ""
            lines.append(f"  first to last: errors {d_err:+d}{d_t}")
    return "\n".join(lines)
