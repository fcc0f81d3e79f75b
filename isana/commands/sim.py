"""``isana sim``: a simulated walk on a map, guided or driven by recorded keys."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator

    from isana.runner import RunResult, TimedCommand
    from isana.types import Frame

__all__ = ["checked_trainee", "echo_line", "load_keys", "pacer", "register", "run", "walk"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``isana sim``."""
    p = sub.add_parser(
        "sim", help="simulate a walk (depth rendered from the map, scripted obstacles)",
        description="Walk a simulated trainee from one place to another. Without --keys the "
                    "walker follows the guidance at 1.0 m/s; with --keys it does what the key "
                    "file says (lines {\"t\": seconds, \"key\": name}). The camera gives 640x480 "
                    "depth at 5 Hz and pose at 30 Hz.")
    p.add_argument("--map", metavar="MAP.json", default=None, help="a built map (default: demo)")
    p.add_argument("--from", dest="from_place", required=True, metavar="PLACE",
                   help="start: a room, POI or connector name, or x,y[,level]")
    p.add_argument("--to", dest="to_place", required=True, metavar="PLACE", help="destination")
    p.add_argument("--keys", metavar="KEYS.jsonl", default=None, help="recorded key presses")
    p.add_argument("--obstacles", metavar="SCENE.json", default=None, help="scripted obstacles")
    p.add_argument("--record", metavar="OUT.bag", default=None,
                   help="record depth, camera info and pose (.bag ROS1, .mcap, or a ROS 2 folder)")
    p.add_argument("--record-depth", choices=("raw", "png"), default="raw",
                   help="record depth as raw 16UC1 images (default) or PNG compressedDepth")
    p.add_argument("--record-compression", choices=("none", "lz4", "bz2", "zstd"), default="none",
                   help="compress the recorded bag (lz4/bz2 for .bag, zstd for ROS 2)")
    p.add_argument("--depth-size", default="640x480", metavar="WxH",
                   help="simulated depth image size (default 640x480; intrinsics scale with it)")
    p.add_argument("--speed", default="max", metavar="max|1|N",
                   help="max (default headless) or a factor of real time")
    p.add_argument("--headless", action="store_true", help="no app; print what is said")
    p.add_argument("--log", metavar="OUT.jsonl", default=None, help="session log")
    p.add_argument("--trainee", metavar="NAME", default=None,
                   help="the trainee's name, written in the log's header for the review")
    p.add_argument("--max-s", type=float, default=900.0, metavar="S",
                   help="stop after this much simulated time (default 900 s)")
    p.add_argument("--quiet", action="store_true", help="do not print what is said")
    p.add_argument("--walker", choices=("route", "words"), default="route",
                   help="route: the walker follows the route itself (default); words: a simulated "
                        "trainee who hears only the spoken words and walks as they say (headless)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the simulated walk."""
    if not args.headless:
        from isana.commands import tui

        ns = argparse.Namespace(
            map=args.map, source="sim", from_place=args.from_place, to_place=args.to_place,
            obstacles=args.obstacles, plain=False, no_speech=False, speech=None, asr=None,
            vosk_model=None, log=args.log, no_log=args.log is None, review=None, speed=1.0,
            trainee=args.trainee)
        return tui.run(ns)
    import sys

    from isana.errors import UsageError

    if not (args.max_s > 0):
        raise UsageError(f"--max-s {args.max_s}: must be a positive number of seconds")
    try:
        width, height = (int(v) for v in args.depth_size.lower().split("x"))
    except ValueError:
        raise UsageError(f"--depth-size {args.depth_size!r}: expected WIDTHxHEIGHT, e.g. 640x480") from None
    if getattr(args, "walker", "route") == "words":
        return _words_walk(args, (width, height))
    result = walk(args, source_name="sim", depth_size=(width, height))
    print(f"isana sim: {result.stopped_because} after {result.duration_s:.1f} s of simulated time, "
          f"{result.frames} frames", file=sys.stderr)
    if args.log:
        print(_timing_line(args.log), file=sys.stderr)
    return 0


def walk(args: argparse.Namespace, *, source_name: str,
         depth_size: tuple[int, int] = (640, 480)) -> RunResult:
    """A headless simulated walk from the parsed flags (shared by ``isana sim`` and ``isana demo``)."""
    from isana.session import SessionSpec, build_session, parse_speed

    keys = tuple(load_keys(args.keys)) if getattr(args, "keys", None) else ()
    pace = pacer(parse_speed(args.speed))  # bad flags are refused before the log is created
    spec = SessionSpec(
        source="sim", map_path=args.map, from_place=args.from_place, to_place=args.to_place,
        keys=keys, scene_path=args.obstacles, log_path=args.log,
        trainee=checked_trainee(getattr(args, "trainee", None)), follow_route=not keys,
        source_name=source_name,
        depth_size=depth_size,
        header=(("speed", args.speed or "max"), ("keys", str(args.keys) if keys else None)))
    session = build_session(spec)
    if not getattr(args, "quiet", False):
        session.speech.on_spoken = echo_line
    recorder = None
    record_path = getattr(args, "record", None)
    try:
        if record_path is not None:
            from isana.io.bags import BagRecorder

            recorder = BagRecorder(record_path, depth_format=args.record_depth,
                                   compression=args.record_compression)
            recorder.__enter__()

        def frames() -> Iterator[Frame]:
            for frame in session.frames():
                if recorder is not None:
                    recorder.write(frame)
                pace(session.runner.t_of(frame.stamp_ns))
                yield frame

        return session.run(frames(), max_s=getattr(args, "max_s", 900.0))
    finally:
        try:
            if recorder is not None:
                recorder.__exit__(None, None, None)
        finally:
            session.close()  # also when the run stopped on an error: what was logged stays readable


def _timing_line(log_path: str) -> str:
    """The speech-timing figures of the walk's log (docs/SPEECH.md, timing policy)."""
    import json

    from isana.sim.metrics import timing_figures

    with open(log_path, encoding="utf-8") as fh:
        figures = timing_figures(json.loads(line) for line in fh if line.strip())
    first = ", ".join("never" if v is None else f"{v:.1f} s" for v in figures.first_direction_s)
    answers = ", ".join(f"{a} {'never' if v is None else f'{v:.1f} s'}"
                        for a, _, v in figures.answer_s)
    return (f"isana sim: first direction after {first or 'no route'}; "
            f"{len(figures.late)} reminders after their point"
            + (f"; answers: {answers}" if answers else ""))


def _words_walk(args: argparse.Namespace, depth_size: tuple[int, int]) -> int:
    """``--walker words``: the words-only follower walks; its figures on stderr."""
    import sys

    from isana.errors import UsageError
    from isana.sim.words_walk import run_words_walk

    if args.keys:
        raise UsageError("--walker words walks by the words alone; leave out --keys")
    walk = run_words_walk(args.from_place, args.to_place, map_path=args.map, max_s=args.max_s,
                          depth_size=depth_size, log_path=args.log, scene_path=args.obstacles,
                          echo=None if args.quiet else echo_line)
    first = "never" if walk.first_direction_s is None else f"{walk.first_direction_s:.1f} s"
    print(f"isana sim: {'arrived' if walk.arrived else 'did not arrive'} after {walk.duration_s:.1f} s "
          f"of simulated time (words-only walker): first direction at {first}, "
          f"{len(walk.late_utterances)} utterances after their point, longest blocked without a "
          f"word {walk.longest_blocked_silence_s:.1f} s, {walk.bumps} blocked steps", file=sys.stderr)
    return 0


def checked_trainee(name: str | None) -> str | None:
    """``--trainee``: 1 to ``MAX_TRAINEE_CHARS`` printable characters (as the app checks it)."""
    from isana.commands.tui import MAX_TRAINEE_CHARS
    from isana.errors import UsageError

    if name is None:
        return None
    clean = name.strip()
    if not clean or len(clean) > MAX_TRAINEE_CHARS or not clean.isprintable():
        raise UsageError(f"--trainee {name!r}: give a name of 1 to {MAX_TRAINEE_CHARS} "
                         "printable characters")
    return clean


def load_keys(path: str | Path) -> list[TimedCommand]:
    """A KEYS.jsonl file: lines ``{"t": seconds, "key": name}`` -> timed key commands."""
    from isana.commands._common import read_jsonl
    from isana.errors import InputFileError
    from isana.guidance.cane import command_for_key
    from isana.runner import TimedCommand

    out: list[TimedCommand] = []
    last_t = -math.inf
    for lineno, obj in read_jsonl(path, "key file"):
        t = obj.get("t")
        key = obj.get("key")
        if not isinstance(t, (int, float)) or isinstance(t, bool) or not math.isfinite(t) or t < 0:
            raise InputFileError(f"{path}:{lineno}: 't' must be a non-negative number of seconds")
        if not isinstance(key, str) or not key:
            raise InputFileError(f"{path}:{lineno}: 'key' must be a key name such as \"up\" or \"w\"")
        if t < last_t:
            raise InputFileError(f"{path}:{lineno}: times must not go backwards ({t} after {last_t})")
        last_t = t
        cmd = command_for_key(key)
        if cmd is None:
            raise InputFileError(f"{path}:{lineno}: unknown key {key!r}; see 'isana tui' help (h) "
                                 "for key names")
        out.append(TimedCommand(float(t), cmd))
    return out


def pacer(factor: float | None) -> Callable[[float], None]:
    """A function that sleeps so that session time ``t`` runs at ``factor`` × real time."""
    import time

    if factor is None:
        return lambda t: None
    t0 = time.monotonic()

    def wait(t: float) -> None:
        delay = t / factor - (time.monotonic() - t0)
        if delay > 0:
            time.sleep(delay)

    return wait


def echo_line(text: str, rec: Any) -> None:
    """Print what was said as a plain line (the headless console)."""
    import sys

    sys.stdout.write(text + "\n")
    sys.stdout.flush()
