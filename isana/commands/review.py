"""``isana review LOG...``: walking errors, travel time and what happened, per session or per trainee."""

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
            "the table. With --trainee, shows that trainee's progress across the sessions given."
        ),
    )
    p.add_argument("logs", nargs="+", metavar="LOG.jsonl", help="session logs written by isana")
    out = p.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true",
                     help="print JSON (an object for one log, a list for several)")
    out.add_argument("--table", action="store_true",
                     help="print a plain-text table, one row per log, an average row and what "
                          "each column means")
    p.add_argument("--timeline", action="store_true",
                   help="print every event and utterance in time order with positions "
                        "(with --json: add a \"timeline\" list to each session)")
    p.add_argument("--csv", metavar="OUT.csv", help="write a CSV: a header and one row per log")
    p.add_argument("--plot", metavar="OUT.png",
                   help="draw each session over its map into a PNG (with --trainee: the progress "
                        "over the sessions' dates)")
    p.add_argument("--plot-size", metavar="WxH", help="image size in pixels (default 900x700 per session)")
    p.add_argument("--map", metavar="MAP.json", help="map to draw (default: the one named in each log)")
    p.add_argument("--error-s", type=float, default=3.0, metavar="S",
                   help="shortest off-course stretch counted as a walking error (default 3)")
    p.add_argument("--off-course-m", type=float, default=1.0, metavar="M",
                   help="distance from the route that counts as off course (default 1.0)")
    p.add_argument("--redact", action="store_true",
                   help="nothing in the output names a place, a person or a wall-clock time "
                        "(pseudonyms, relative times, positions on a 5 m grid; for sharing)")
    p.add_argument("--compare", choices=("trainee", "route"),
                   help="compare sessions of one trainee over time, or trainees on one route")
    p.add_argument("--trainee", metavar="NAME",
                   help="one trainee's progress across sessions: errors, travel time, time off "
                        "course and requests for help, by date")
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


def find_map(map_name: str, log_path: Path) -> Path | None:
    """The map a header names: absolute as is; relative against the log's folder and each folder
    above it (a log in ``proj/logs/`` naming ``maps/b.json`` as typed in ``proj/``), then the cwd."""
    candidate = Path(map_name)
    if candidate.is_absolute():
        return candidate if candidate.is_file() else None
    folder = log_path.resolve().parent
    options = [folder / candidate, *(parent / candidate for parent in folder.parents), candidate]
    for option in options:
        if option.is_file():
            return option
    return None


def _load_one(path: Path) -> Any:
    from isana.errors import IsanaError

    try:
        from isana.io.mapfile import load_map

        return load_map(path)
    except ImportError:
        print(f"isana: warning: {path}: map files cannot be read in this build; plotting the "
              "trajectory alone", file=sys.stderr)
    except (IsanaError, OSError) as err:
        print(f"isana: warning: {path}: cannot load the map ({err}); plotting the trajectory "
              "alone", file=sys.stderr)
    return None


def _load_maps(logs: list[str], headers: list[dict[str, Any]], override: str | None) -> dict[str, Any]:
    """Each log's map (by log path), or None with a warning when it cannot be found or read."""
    cache: dict[Path, Any] = {}
    maps: dict[str, Any] = {}
    for log, header in zip(logs, headers):
        name = override or header.get("map")
        path = find_map(str(name), Path(log)) if name else None
        if path is None:
            what = f"map {name!r} named in the log was not found" if name else "the log names no map"
            print(f"isana: warning: {log}: {what}; plotting the trajectory alone (give --map)",
                  file=sys.stderr)
            maps[log] = None
            continue
        if path not in cache:
            cache[path] = _load_one(path)
        maps[log] = cache[path]
    return maps


def _check_args(args: argparse.Namespace) -> tuple[int, int] | None:
    if not (math.isfinite(args.error_s) and args.error_s >= 0):
        raise UsageError(f"--error-s {args.error_s}: expected a non-negative number of seconds")
    if not (math.isfinite(args.off_course_m) and args.off_course_m > 0):
        raise UsageError(f"--off-course-m {args.off_course_m}: expected a positive distance in metres")
    if args.trainee is not None and not args.trainee.strip():
        raise UsageError("--trainee: give the trainee's name as written in the logs")
    if args.trainee is not None and args.compare:
        raise UsageError("--trainee and --compare: choose one (--trainee shows one trainee's progress)")
    if args.map:
        existing_file(args.map, "map file")
    return _parse_size(args.plot_size) if args.plot_size else None


def _read(args: argparse.Namespace) -> tuple[list[Any], list[Any], Any]:
    """(session logs, reviews in the same order, redactor or None); warnings for damaged logs."""
    from isana import review as rv
    from isana.io.log import read_log

    slogs = [read_log(existing_file(path, "session log")) for path in args.logs]
    redactor = rv.Redactor(s.header for s in slogs) if args.redact else None
    reviews = [rv.review_log(s, error_s=args.error_s, off_course_m=args.off_course_m, redactor=redactor)
               for s in slogs]
    for s, r in zip(slogs, reviews):
        if r.truncated:
            print(f"isana: warning: {s.path}: the last line was cut off (a crash?); reviewed what was "
                  "written", file=sys.stderr)
        if r.skipped_lines:
            print(f"isana: warning: {s.path}: skipped {r.skipped_lines} unreadable line(s)", file=sys.stderr)
    return slogs, reviews, redactor


def _write_csv(path: str, reviews: list[Any]) -> None:
    from isana import review as rv
    from isana.io.safe_files import write_private_text

    try:
        write_private_text(path, rv.format_csv(reviews))
    except OSError as err:
        raise UsageError(f"{path}: cannot write the CSV ({err.strerror})") from None
    print(f"isana: wrote {path}", file=sys.stderr)


def _write_plot(args: argparse.Namespace, slogs: list[Any], reviews: list[Any], progress: Any,
                size: tuple[int, int] | None) -> None:
    from isana.review.plot import plot_progress, plot_reviews

    try:
        if progress is not None:
            plot_progress(progress, args.plot, size_px=size)
        else:
            logs = [str(s.path) for s in slogs]
            if args.redact:  # the map would name the building and its rooms
                maps: dict[str, Any] = {}
            else:
                maps = _load_maps(logs, [s.header for s in slogs], args.map)
            plot_reviews(reviews, args.plot, maps={r.log: maps.get(log) for r, log in zip(reviews, logs)},
                         size_px=size)
    except OSError as err:
        raise UsageError(f"{args.plot}: cannot write the plot ({err.strerror})") from None
    print(f"isana: wrote {args.plot}", file=sys.stderr)


def _progress(args: argparse.Namespace, reviews: list[Any], redactor: Any) -> Any:
    from isana import review as rv

    wanted = redactor.person(args.trainee) if redactor is not None else args.trainee
    try:
        return rv.trainee_progress(reviews, wanted)
    except ValueError as err:
        raise UsageError(f"--trainee {args.trainee!r}: {err}") from None


def run(args: argparse.Namespace) -> int:
    """Review every log and print or write what was asked."""
    from isana import review as rv

    size = _check_args(args)
    slogs, reviews, redactor = _read(args)
    progress = _progress(args, reviews, redactor) if args.trainee is not None else None
    shown = list(progress.sessions) if progress is not None else reviews
    if args.csv:
        _write_csv(args.csv, shown)
    if args.plot:
        _write_plot(args, slogs, shown, progress, size)
    if progress is not None:
        if args.json:
            print_json(progress.as_json())
        elif args.table or not (args.timeline or args.csv or args.plot):
            print(rv.format_progress(progress))
        if args.timeline and not args.json:
            print("\n\n".join(rv.format_timeline(r) for r in shown))
        return 0
    if args.compare:
        comparison = rv.compare_reviews(reviews, by=args.compare)
        if args.json:
            print_json(comparison.as_json())
        else:
            print(rv.format_comparison(comparison))
        return 0
    if args.json:
        docs = [r.as_json(timeline=args.timeline) for r in reviews]
        print_json(docs[0] if len(docs) == 1 else docs)
        return 0
    if args.table or not (args.timeline or args.csv or args.plot):
        print(rv.format_table(reviews))
    if args.timeline:
        if args.table:
            print()
        print("\n\n".join(rv.format_timeline(r) for r in reviews))
    return 0
