"""The review screen in plain lines: the sessions (trainee, date, route, result), the Table-1 rows
with what each column means, then every session's timeline."""

from __future__ import annotations

import argparse
import sys

from isana.errors import IsanaError, LogError

__all__ = ["run_plain_review"]


def run_plain_review(args: argparse.Namespace) -> int:
    """``isana tui --plain --review LOG...``: the same report as ``isana review``, one fact a line."""
    from isana.io.log import default_log_dir
    from isana.review import format_table, format_timeline, review_log, summarize

    logs = list(args.review or [])
    if not logs:
        folder = default_log_dir()
        logs = sorted(str(p) for p in folder.glob("*.jsonl")) if folder.is_dir() else []
    if not logs:
        print("No session logs found. Logs are written to the logs folder (ISANA_LOG_DIR).")
        return 0
    reviews = []
    for path in logs:
        try:
            reviews.append(review_log(path))
        except (LogError, ValueError) as err:
            raise IsanaError(f"{path}: cannot review this log ({err})") from None
    out = sys.stdout
    out.write(format_table(reviews).rstrip("\n") + "\n")
    out.write(f"\nSessions ({len(reviews)}):\n")
    for review in reviews:
        out.write(f"{review.name}: {summarize(review).line()}\n")
    for review in reviews:
        out.write(f"\nTimeline of {review.name}:\n")
        out.write(format_timeline(review).rstrip("\n") + "\n")
    out.flush()
    return 0
