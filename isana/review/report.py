"""Outputs for reports: the Table-1 style plain-text table and the CSV (with its reader).

Plain text with spaces only, no escape codes: it reads well in a screen reader and pastes into
any report.
"""

from __future__ import annotations

import csv
import io
import statistics
from collections.abc import Sequence
from typing import Any

from isana.review.model import SessionReview

__all__ = ["format_csv", "format_table", "parse_csv"]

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
