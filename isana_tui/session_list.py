"""One line per session log for the review screen: trainee, date, route and result."""

from __future__ import annotations

import os

__all__ = ["describe_log"]


def describe_log(path: str) -> str:
    """``"Dana, 2026-12-18 14:02, Lobby to 601, arrived in 48.2 s (trainer_x.jsonl)"``."""
    from isana.errors import IsanaError
    from isana.review import review_log

    name = os.path.basename(path)
    try:
        r = review_log(path)
    except (IsanaError, OSError, ValueError) as err:
        return f"{name}: cannot be read ({err})"
    header = r.header
    trainee = header.get("trainee") or "trainee unknown"
    started = str(header.get("started_at") or "")
    date = started[:16].replace("T", " ") if len(started) >= 16 else "date unknown"
    start = header.get("from") or "start unknown"
    goal = header.get("to") or next((route[1] for route in r.routes if route[1]), None)
    route = f"{start} to {goal}" if goal else f"from {start}, no destination"
    result = f"arrived in {r.travel_time_s:.1f} s" if r.arrived else \
        f"did not arrive ({r.duration_s:.1f} s)"
    return f"{trainee}, {date}, {route}, {result}, {r.walking_errors} walking errors ({name})"
