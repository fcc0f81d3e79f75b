"""``isana review LOG...``: walking errors, travel time and what happened, per session."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from isana.commands._common import existing_file, print_json
from isana.errors import UsageError

NAME = "review"


def register(sub: Any) -> None:
    """Add the ``review`` subcommand."""
    p = sub.add_parser(
        NAME,
        help="review session logs: walking errors, travel time, timeline, plots",
        description=(
            "Review session logs for orientation and mobility instruction. A walking error is one "
            "continuous stretch of more than --error-s seconds farther than --off-course-m from "
            "the route in force (a re-plan is not an error). Without an output option, prints "
            "the table."
        ),
    )
    p.add_argument("logs", nargs="+", metavar="LOG.jsonl", help="session logs written by isana")
    out = p.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true",
                     help="print JSON (an object for one log, a list for several)")
    out.add_argument("--table", action="store_true",
                     help="print a plain-text table, one row per log and an average row")
    p.add_argument("--timeline", action="store_true",
                   help="print every event and utterance in time order with positions "
                        "(with --json: add a \"timeline\" list to each session)")
    p.add_argument("--csv", metavar="OUT.csv", help="write a CSV: a header and one row per log")
    p.add_argument("--plot", metavar="OUT.png", help="draw each session over its map into a PNG")
    p.add_argument("--plot-size", metavar="WxH", help="image size in pixels (default 900x700 per session)")
    p.add_argument("--map", metavar="MAP.json", help="map to draw (default: the one named in each log)")
    p.add_argument("--error-s", type=float, default=3.0, metavar="S",
                   help="shortest off-course stretch counted as a walking error (default 3)")
    p.add_argument("--off-course-m", type=float, default=1.0, metavar="M",
                   help="distance from the route that counts as off course (default 1.0)")
    p.add_argument("--redact", action="store_true",
                   help="leave out positions, map and source paths (for sharing)")
    p.add_argument("--compare", choices=("trainee", "route"),
                   help="compare sessions of one trainee over time, or trainees on one route")
    p.set_defaults(func=run)


def _parse_size(text: str) -> tuple[int, int]:
    parts = text.lower().replace(",", "x").split("x")
    try:
        w, h = (int(v) for v in parts)
    except ValueError:
        raise UsageError(f"--plot-size {text!r}: expected WIDTHxHEIGHT in pixels, e.g. 1200x900") from None
    if not (100 <= w <= 10000 and 100 <= h <= 10000):
        raise UsageError(f"--plot-size {text!r}: width and height must be 100 to 10000 pixels")
    return (w, h)


def _find_map(map_name: str, log_path: Path) -> Path | None:
    candidate = Path(map_name)
    options = [candidate] if candidate.is_absolute() else [log_path.parent / candidate, candidate]
    for option in options:
        if option.is_file():
            return option
    return None


def _load_maps(reviews: list[Any], override: str | None) -> dict[str, Any]:
    """Each review's map (by log), or None with a warning when it cannot be found or read."""
    from isana.errors import IsanaError

    cache: dict[Path, Any] = {}
    maps: dict[str, Any] = {}
    for r in reviews:
        name = override or r.header.get("map")
        path = _find_map(str(name), Path(r.log)) if name else None
        if path is None:
            what = f"map {name!r} named in the log was not found" if name else "the log names no map"
            print(f"isana: warning: {r.log}: {what}; plotting the trajectory alone (give --map)",
                  file=sys.stderr)
            maps[r.log] = None
            continue
        if path not in cache:
            try:
                from isana.io.mapfile import load_map

                cache[path] = load_map(path)
            except ImportError:
                print(f"isana: warning: {path}: map files cannot be read in this build; plotting the "
                      "trajectory alone", file=sys.stderr)
                cache[path] = None
            except (IsanaError, OSError) as err:
                print(f"isana: warning: {path}: cannot load the map ({err}); plotting the trajectory "
                      "alone", file=sys.stderr)
                cache[path] = None
        maps[r.log] = cache[path]
    return maps


def run(args: argparse.Namespace) -> int:
    """Review every log and print or write what was asked."""
    from isana import review as rv

    if not (math.isfinite(args.error_s) and args.error_s >= 0):
        raise UsageError(f"--error-s {args.error_s}: expected a non-negative number of seconds")
    if not (math.isfinite(args.off_course_m) and args.off_course_m > 0):
        raise UsageError(f"--off-course-m {args.off_course_m}: expected a positive distance in metres")
    size = _parse_size(args.plot_size) if args.plot_size else None
    if args.map:
        existing_file(args.map, "map file")
    reviews = [rv.review_log(existing_file(path, "session log"), error_s=args.error_s,
                             off_course_m=args.off_course_m) for path in args.logs]
    for r in reviews:
        if r.truncated:
            print(f"isana: warning: {r.log}: the last line was cut off (a crash?); reviewed what was "
                  "written", file=sys.stderr)
        if r.skipped_lines:
            print(f"isana: warning: {r.log}: skipped {r.skipped_lines} unreadable line(s)", file=sys.stderr)
    if args.csv:
        try:
            Path(args.csv).write_text(rv.format_csv(reviews, redact=args.redact), encoding="utf-8")
        except OSError as err:
            raise UsageError(f"{args.csv}: cannot write the CSV ({err.strerror})") from None
        print(f"isana: wrote {args.csv}", file=sys.stderr)
    if args.plot:
        from isana.review.plot import plot_reviews

        maps = _load_maps(reviews, args.map)
        try:
            plot_reviews(reviews, args.plot, maps=maps, size_px=size)
        except OSError as err:
            raise UsageError(f"{args.plot}: cannot write the plot ({err.strerror})") from None
        print(f"isana: wrote {args.plot}", file=sys.stderr)
    if args.compare:
        comparison = rv.compare_reviews(reviews, by=args.compare)
        if args.json:
            print_json(comparison.as_json(redact=args.redact))
        else:
            print(rv.format_comparison(comparison))
        return 0
    if args.json:
        docs = [r.as_json(redact=args.redact, timeline=args.timeline) for r in reviews]
        print_json(docs[0] if len(docs) == 1 else docs)
        return 0
    if args.table or not (args.timeline or args.csv or args.plot):
        print(rv.format_table(reviews))
    if args.timeline:
        if args.table:
            print()
        print("\n\n".join(rv.format_timeline(r, redact=args.redact) for r in reviews))
    return 0
