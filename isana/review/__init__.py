"""Session review for orientation and mobility instructors: metrics, timeline, reports, plots.

The package is split along its seams: :mod:`~isana.review.parse` (the one place log records are
read), :mod:`~isana.review.metrics` (walking errors and Table-1 figures),
:mod:`~isana.review.timeline`, :mod:`~isana.review.report` (table and CSV),
:mod:`~isana.review.compare`, :mod:`~isana.review.progress` (one trainee across sessions, and
:func:`session_summaries` for the app's list), :mod:`~isana.review.redact`, and
:mod:`~isana.review.plot` (matplotlib, imported on demand).
"""

from __future__ import annotations

from isana.review.compare import Comparison, compare_reviews, format_comparison
from isana.review.metrics import distance_to_route_m, review_log, review_records
from isana.review.model import (
    DEFAULT_ENCOUNTER_M,
    DEFAULT_ERROR_S,
    DEFAULT_OFF_COURSE_M,
    DEFAULT_REPEAT_GAP_S,
    END_STATES,
    GRID_M,
    HELP_ACTIONS,
    OffCourseStretch,
    SessionReview,
    TimelineEntry,
)
from isana.review.parse import MAX_COORD_M
from isana.review.progress import (
    Progress,
    SessionSummary,
    format_progress,
    session_summaries,
    summarize,
    trainee_progress,
)
from isana.review.redact import Redactor, coarsen
from isana.review.report import format_csv, format_table, parse_csv, table_footer
from isana.review.timeline import TimelineCursor, format_timeline

__all__ = [
    "DEFAULT_ENCOUNTER_M",
    "DEFAULT_ERROR_S",
    "DEFAULT_OFF_COURSE_M",
    "DEFAULT_REPEAT_GAP_S",
    "END_STATES",
    "GRID_M",
    "HELP_ACTIONS",
    "MAX_COORD_M",
    "Comparison",
    "OffCourseStretch",
    "Progress",
    "Redactor",
    "SessionReview",
    "SessionSummary",
    "TimelineCursor",
    "TimelineEntry",
    "coarsen",
    "compare_reviews",
    "distance_to_route_m",
    "format_comparison",
    "format_csv",
    "format_progress",
    "format_table",
    "format_timeline",
    "parse_csv",
    "review_log",
    "review_records",
    "session_summaries",
    "summarize",
    "table_footer",
    "trainee_progress",
]
