"""``isana tui``: the Textual app (trainer, field console, review) or the plain line mode.

Every argument is checked here, before any screen opens, exactly as a headless command checks
its own: a bad one is one line on stderr and exit 2 (an :class:`IsanaError`), whether or not
stdout is a terminal.
"""

from __future__ import annotations

import argparse
import math
import os
import sys

__all__ = ["check_arguments", "register", "run", "wants_plain"]

RECOGNIZERS = ("pocketsphinx", "vosk")
MAX_TRAINEE_CHARS = 80


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``isana tui``."""
    p = sub.add_parser(
        "tui", help="the app: trainer on the demo building (default), field console, review",
        description="Open the ISANA app. Plain mode (--plain, ACCESSIBLE=1, TERM=dumb, or stdout "
                    "not a terminal) reads one key name or phrase a line and writes plain lines.")
    p.add_argument("--map", metavar="MAP.json", help="a built map (default: the demo building)")
    p.add_argument("--source", default="sim", metavar="sim|BAG|live",
                   help="sim (trainer), a bag to replay (field console), or live")
    p.add_argument("--from", dest="from_place", metavar="PLACE",
                   help="where the trainee starts (default: the lobby)")
    p.add_argument("--to", dest="to_place", metavar="PLACE", help="preselect a destination")
    p.add_argument("--obstacles", metavar="SCENE.json", help="scripted obstacles for the trainer")
    p.add_argument("--trainee", metavar="NAME", default=None,
                   help="the trainee's name, written into the session log's header")
    p.add_argument("--plain", action="store_true", help="plain line mode, no Textual")
    p.add_argument("--no-speech", action="store_true",
                   help="do not speak (for screen-reader users whose reader already speaks)")
    p.add_argument("--no-mouse", action="store_true",
                   help="do not turn on the terminal's mouse tracking")
    p.add_argument("--speech", metavar="NAME", default=None,
                   help="speech backend: espeak, speechd, pyttsx3, text or silent")
    p.add_argument("--asr", metavar="NAME", default=None, help="recognizer: pocketsphinx or vosk")
    p.add_argument("--vosk-model", metavar="DIR", default=None, help="Vosk model folder")
    p.add_argument("--min-confidence", type=float, default=None, metavar="C",
                   help="voice commands below this confidence are rejected (0..1; the recognizer's "
                        "default when omitted; a heard destination is still asked back)")
    p.add_argument("--log", metavar="OUT.jsonl", default=None,
                   help="session log (default: a new file in logs/ or $ISANA_LOG_DIR)")
    p.add_argument("--no-log", action="store_true", help="write no session log")
    p.add_argument("--speed", type=float, default=1.0, metavar="N",
                   help="field console: replay speed as a factor of real time (default 1)")
    p.add_argument("--review", nargs="*", metavar="LOG", default=None,
                   help="open the review screen on these session logs")
    p.set_defaults(func=run)


def wants_plain(args: argparse.Namespace) -> bool:
    """Plain mode: asked for, ACCESSIBLE=1, TERM=dumb, or stdout is not a terminal."""
    return bool(
        args.plain
        or os.environ.get("ACCESSIBLE", "") not in ("", "0")
        or os.environ.get("TERM", "") == "dumb"
        or not sys.stdout.isatty()
    )


def _check_names(args: argparse.Namespace) -> None:
    """Speech backend, recognizer, speed and trainee: known values only."""
    from isana.errors import UsageError
    from isana.hmi.tts import BACKENDS

    if args.speech is not None and args.speech not in BACKENDS:
        raise UsageError(f"--speech {args.speech}: unknown speech backend; choose one of "
                         f"{', '.join(BACKENDS)}")
    if args.asr is not None and args.asr not in RECOGNIZERS:
        raise UsageError(f"--asr {args.asr}: unknown recognizer; choose one of "
                         f"{', '.join(RECOGNIZERS)}")
    confidence = getattr(args, "min_confidence", None)
    if confidence is not None and not (math.isfinite(confidence) and 0.0 <= confidence <= 1.0):
        raise UsageError(f"--min-confidence {confidence:g}: expected a number from 0 to 1")
    speed = getattr(args, "speed", 1.0)
    if speed is not None and not (math.isfinite(speed) and 0.25 <= speed <= 16):
        raise UsageError(f"--speed {speed:g}: give a factor of real time from 0.25 to 16")
    trainee = getattr(args, "trainee", None)
    if trainee is not None:
        name = trainee.strip()
        if not name or len(name) > MAX_TRAINEE_CHARS or not name.isprintable():
            raise UsageError(f"--trainee {trainee!r}: give a name of 1 to {MAX_TRAINEE_CHARS} "
                             "printable characters")
        args.trainee = name


def _check_source(args: argparse.Namespace) -> None:
    """``--source``: sim, a well-formed live spec, or a bag path that exists."""
    from pathlib import Path

    from isana.errors import UsageError

    source = args.source
    if source in ("sim", None):
        return
    if source.startswith("live"):
        from isana.io.sources.live import parse_live_spec

        parse_live_spec(source)
        return
    if not Path(source).exists():
        raise UsageError(f"--source {source}: no such bag; --source takes sim, live or a bag "
                         "path (.bag, .mcap or a ROS 2 bag folder)")


def _check_places(args: argparse.Namespace) -> None:
    """``--map``, ``--from``, ``--to`` and ``--obstacles`` load and name real places."""
    from isana.errors import UsageError

    trainer = args.source in ("sim", None)
    if args.obstacles is not None:
        if not trainer:
            raise UsageError("--obstacles: scripted obstacles are for the trainer (--source sim); "
                             "a recording has its own")
        from isana.io.sources.scene_file import load_scene

        load_scene(args.obstacles)
    if args.map is None and not trainer:
        if args.to_place is not None:
            raise UsageError("--to needs a map for the field console: add --map MAP.json")
        if args.from_place is not None:
            raise UsageError("--from is for the trainer; a recording starts where it was made")
        return
    from isana.mapping.places import resolve_place
    from isana.session import load_map_or_demo

    smap, _path = load_map_or_demo(args.map)
    start = None
    if args.from_place is not None:
        if not trainer:
            raise UsageError("--from is for the trainer; a recording starts where it was made")
        start = resolve_place(smap, args.from_place)
    if args.to_place is not None:
        resolve_place(smap, args.to_place, level=start.level if start else None)


def check_arguments(args: argparse.Namespace, *, app: bool) -> None:
    """Refuse bad arguments before any screen opens (IsanaError: one line, exit 2)."""
    _check_names(args)
    if getattr(args, "review", None) is not None:
        return
    _check_source(args)
    _check_places(args)
    if app:
        from isana_tui.preferences import load_preferences

        load_preferences()


def run(args: argparse.Namespace) -> int:
    """Open the app or the plain console."""
    plain = wants_plain(args)
    check_arguments(args, app=not plain)
    if plain:
        from isana_tui.plain import run_plain

        return run_plain(args)
    from isana_tui.app import run_app

    return run_app(args)
