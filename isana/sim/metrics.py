"""Speech-timing figures of a session log (issue 17's done criteria): how soon each route's
first direction is heard, and how soon the user's own questions are answered.

Pure: takes the log's records as dicts (one per JSON line) and returns numbers.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["ANSWERED_BY", "TimingFigures", "timing_figures"]

#: the command actions whose answers are timed, and the announce keys that answer them
ANSWERED_BY: Mapping[str, str] = {"where_am_i": "where", "how_far": "how_far",
                                  "whats_around": "around", "help": "help"}

#: the words of a route's first action: a direction, or arrival when it starts at its goal
_DIRECTION = re.compile(r"\b(\d{1,2} o'clock|straight ahead|left|right|around|up|down|arrived)\b",
                        re.IGNORECASE)


@dataclass(frozen=True, slots=True)
class TimingFigures:
    """Seconds from each route to its first direction heard, and from each question to its
    answer's start (``None``: never heard)."""

    first_direction_s: tuple[float | None, ...]
    answer_s: tuple[tuple[str, float, float | None], ...]
    """(action, time of the key, seconds until the answer started)."""
    late: tuple[str, ...] = ()
    """Reminders about a point ("In 3 steps, turn ...") that started after the walker reached it."""
    superseded: tuple[tuple[str, float], ...] = ()
    """(action, time of the key) of questions whose answer never started because the trainee
    asked the next one first (the newest question is answered; not counted in ``answer_s``)."""

    @property
    def worst_first_direction_s(self) -> float | None:
        """The slowest first direction (``inf`` when one was never heard)."""
        if not self.first_direction_s:
            return None
        return max(float("inf") if v is None else v for v in self.first_direction_s)

    @property
    def worst_answer_s(self) -> float | None:
        """The slowest answer (``inf`` when one was never heard)."""
        if not self.answer_s:
            return None
        return max(float("inf") if v is None else v for _, _, v in self.answer_s)


def _started(records: list[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    said = [r for r in records if r.get("type") == "announce" and r.get("start_t") is not None]
    return sorted(said, key=lambda r: float(r["start_t"]))


def timing_figures(records: Iterable[Mapping[str, Any]]) -> TimingFigures:
    """The figures of one log's records (in file order)."""
    recs = list(records)
    said = _started(recs)
    firsts: list[float | None] = []
    for r in recs:
        if r.get("type") != "route" or r.get("reason", "start") != "start":
            continue
        t0 = float(r["t"])
        hit = next((float(a["start_t"]) - t0 for a in said if float(a["start_t"]) >= t0 - 1e-9
                    and a.get("priority") == "guidance" and _DIRECTION.search(str(a["text"]))), None)
        firsts.append(hit)
    answers: list[tuple[str, float, float | None]] = []
    superseded: list[tuple[str, float]] = []
    questions = [r for r in recs if r.get("type") == "command" and r.get("action") in ANSWERED_BY]
    for i, r in enumerate(questions):
        t0, key = float(r["t"]), ANSWERED_BY[str(r["action"])]
        t_next = float(questions[i + 1]["t"]) if i + 1 < len(questions) else math.inf
        hit = next((float(a["start_t"]) - t0 for a in said
                    if a.get("key") == key and t0 - 1e-9 <= float(a["queued_t"]) < t_next - 1e-9), None)
        if hit is None and t_next < math.inf and _replaced_unheard(recs, key, t0, t_next):
            superseded.append((str(r["action"]), t0))  # the next question came before it could start
            continue
        answers.append((str(r["action"]), t0, hit))
    return TimingFigures(tuple(firsts), tuple(answers), tuple(_late(recs, said)), tuple(superseded))


def _replaced_unheard(recs: list[Mapping[str, Any]], key: str, t0: float, t_next: float) -> bool:
    """Whether the answer offered for a question at ``t0`` ended unheard, replaced when the
    trainee's next question (at ``t_next``) was answered."""
    return any(r.get("type") == "announce" and r.get("key") == key and r.get("start_t") is None
               and r.get("end") == "replaced" and t0 - 1e-9 <= float(r["queued_t"]) < t_next
               for r in recs)


_IN_STEPS = re.compile(r"^In (\d+) steps?,", re.IGNORECASE)


def _late(recs: list[Mapping[str, Any]], said: list[Mapping[str, Any]],
          step_m: float = 0.7, reach_m: float = 1.0) -> list[str]:
    """Reminders whose point (the route vertex about N steps from the walker when it was
    offered) the walker reached (within the guide's 1 m) or left the floor of between the offer
    and the start."""
    poses = [r for r in recs if r.get("type") == "pose"]
    routes = [r for r in recs if r.get("type") == "route"]
    out: list[str] = []
    for a in said:
        m = _IN_STEPS.match(str(a["text"]))
        if m is None or a.get("priority") != "guidance":
            continue
        q, s0 = float(a["queued_t"]), float(a["start_t"])
        route = next((r for r in reversed(routes) if float(r["t"]) <= q + 1e-9), None)
        at_q = next((p for p in reversed(poses) if float(p["t"]) <= q + 1e-9), None)
        if route is None or at_q is None:
            continue
        wps = [w for w in route["waypoints"] if w["level"] == at_q["level"]]
        if not wps:
            continue
        said_m = int(m.group(1)) * step_m
        wp = min(wps, key=lambda w: abs(math.hypot(w["x_m"] - at_q["x_m"], w["y_m"] - at_q["y_m"]) - said_m))
        if any(q <= float(p["t"]) <= s0 and (p["level"] != wp["level"] or math.hypot(
                p["x_m"] - wp["x_m"], p["y_m"] - wp["y_m"]) < reach_m) for p in poses):
            out.append(str(a["text"]))
    return out
