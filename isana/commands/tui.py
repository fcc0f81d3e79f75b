"""``isana tui``: the Textual app (trainer, field console, review) or the plain line mode."""

from __future__ import annotations

import argparse
import os
import sys

__all__ = ["register", "run", "wants_plain"]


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
    p.add_argument("--plain", action="store_true", help="plain line mode, no Textual")
    p.add_argument("--no-speech", action="store_true",
                   help="do not speak (for screen-reader users whose reader already speaks)")
    p.add_argument("--speech", metavar="NAME", default=None,
                   help="speech backend: espeak, speechd, pyttsx3, text or silent")
    p.add_argument("--asr", metavar="NAME", default=None, help="recognizer: pocketsphinx or vosk")
    p.add_argument("--vosk-model", metavar="DIR", default=None, help="Vosk model folder")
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


def run(args: argparse.Namespace) -> int:
    """Open the app or the plain console."""
    if wants_plain(args):
        from isana_tui.plain import run_plain

        return run_plain(args)
    from isana_tui.app import run_app

    return run_app(args)
