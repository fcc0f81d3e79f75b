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

__all__ = ["CSV_DECIMALS", "TABLE_COLUMNS", "csv_number", "format_csv", "format_table", "parse_csv",
           "table_footer"]

#: (title, key, explanation) of each table column, in order; the footer and docs/REVIEW.md say the same
TABLE_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("Errors", "walking_errors",
     "walking errors: stretches farther than {off} m from the route in force for more than {err} s"),
    ("Time(s)", "travel_time_s",
     "travel time from the first route to arrival; '-' when the walker did not arrive"),
    ("Distance(m)", "distance_m", "distance walked: the sum of the steps between poses"),
    ("Off course(s)", "time_off_course_s",
     "time off course: every stretch farther than {off} m from the route, short ones included"),
    ("Replans", "replans", "routes re-planned around an obstacle"),
    ("Reroutes", "reroutes", "routes re-planned because the walker left the route"),
    ("Alerts", "alerts_total", "alerts of every kind (obstacles, off route, route blocked ...)"),
    ("Cut off", "guidance_cut_off",
     "guidance messages cut off before they were finished (interrupted or replaced by a newer one)"),
    ("Help", "help_requests", "requests for help or information: help, repeat, where am I, what is "
                              "around, how far"),
    ("Arrived", "arrived", "whether the walker reached the destination"),
)
_COUNT_KEYS = frozenset({"walking_errors", "replans", "reroutes", "alerts_total", "guidance_cut_off",
                         "help_requests"})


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
        "help_requests": review.help_requests,
        "arrived": review.arrived,
    }


def _cell(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    return f"{value:.1f}"


def _average(key: str, reviews: Sequence[SessionReview]) -> str:
    """The Average row's cell: travel time over arrivals only, arrivals as ``2/3``."""
    vals = [_row_values(r)[key] for r in reviews]
    if key == "arrived":
        return f"{sum(bool(v) for v in vals)}/{len(vals)}"
    numbers = [float(v) for v in vals if v is not None]
    return f"{statistics.fmean(numbers):.1f}" if numbers else "-"


def table_footer(reviews: Sequence[SessionReview]) -> list[str]:
    """What every column means, and how the Average row treats sessions that did not arrive."""
    err = f"{reviews[0].error_s:g}" if reviews else "3"
    off = f"{reviews[0].off_course_m:g}" if reviews else "1"
    lines = [f"{title}: {text.format(err=err, off=off)}." for title, _, text in TABLE_COLUMNS]
    n_arrived = sum(r.arrived for r in reviews)
    missing = len(reviews) - n_arrived
    note = (f"Average: the mean over all {len(reviews)} sessions; Time(s) over the {n_arrived} that "
            f"arrived only ({missing} did not arrive: counted apart, under Arrived, never as a time)."
            if missing else f"Average: the mean over all {len(reviews)} sessions.")
    return [*lines, note]


def format_table(reviews: Sequence[SessionReview], *, footer: bool = True) -> str:
    """Table 1 style: one row per session (its log name), criteria as columns, then an average.

    Plain text with spaces only: no escape codes, no box drawing, so it reads well in a screen
    reader and pastes into any report. A session that did not arrive has no travel time ("-")
    and is left out of the average time. ``footer`` adds a blank line and one line per column.
    """
    header = ["Session", *(title for title, _, _ in TABLE_COLUMNS)]
    rows = []
    for r in reviews:
        values = _row_values(r)
        rows.append([r.name, *(_cell(values[k]) for _, k, _ in TABLE_COLUMNS)])
    if reviews:
        rows.append(["Average", *(_average(key, reviews) for _, key, _ in TABLE_COLUMNS)])
    widths = [max(len(row[i]) for row in [header, *rows]) for i in range(len(header))]

    def fmt(row: list[str]) -> str:
        first = row[0].ljust(widths[0])
        rest = [cell.rjust(w) for cell, w in zip(row[1:], widths[1:])]
        return "  ".join([first, *rest]).rstrip()

    lines = [fmt(row) for row in [header, *rows]]
    if footer and reviews:
        lines += ["", *table_footer(reviews)]
    return "\n".join(lines)


_CSV_FIXED = ("log", "travel_time_s", "distance_m", "walking_errors", "replans", "reroutes",
              "time_off_course_s", "guidance_cut_off", "help_requests", "obstacle_encounters",
              "closest_obstacle_m", "arrived", "time_walked_s", "truncated", "trainee", "route",
              "started_at")
_CSV_INTS = frozenset({"walking_errors", "replans", "reroutes", "guidance_cut_off", "help_requests",
                       "obstacle_encounters"})
_CSV_BOOLS = frozenset({"arrived", "truncated"})
_CSV_FLOATS = frozenset({"travel_time_s", "distance_m", "time_off_course_s", "closest_obstacle_m",
                         "time_walked_s"})
#: decimals kept in the CSV: centimetres and hundredths of a second (no 4.199999999999999)
CSV_DECIMALS = 2


def csv_number(value: float) -> str:
    """A float rounded to :data:`CSV_DECIMALS` in its shortest form (``4.2``, ``12.35``)."""
    rounded = round(value, CSV_DECIMALS)
    return repr(0.0 if rounded == 0 else rounded)


def format_csv(reviews: Sequence[SessionReview], *, redact: bool = False) -> str:
    """A header and one row per log (no average row); alerts and utterances as ``alerts.KIND``.

    Times and distances are rounded to :data:`CSV_DECIMALS` (:func:`csv_number`); a session that
    did not arrive has an empty ``travel_time_s`` (``time_walked_s`` says how long it ran).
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
            "help_requests": r.help_requests,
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
                row.append(csv_number(value))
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
