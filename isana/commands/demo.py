"""``isana demo``: a scripted walk on the demo building, printing what is said."""

from __future__ import annotations

import argparse

__all__ = ["register", "run"]

DEMO_FROM = "Lobby"
DEMO_TO = "601"


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``isana demo``."""
    p = sub.add_parser(
        "demo", help="a scripted walk on the demo building (headless: prints what is said)",
        description="Walk the simulated trainee through the demo building from the lobby to a "
                    "room on another floor, following ISANA's guidance, and print every "
                    "utterance as a plain line. Exits 0 on arrival.")
    p.add_argument("--headless", action="store_true",
                   help="no app: print utterances as plain lines (the only demo mode for now "
                        "besides the app itself: without --headless the app opens)")
    p.add_argument("--log", metavar="OUT.jsonl", default=None, help="write the session log here")
    p.add_argument("--from", dest="from_place", default=DEMO_FROM, metavar="PLACE")
    p.add_argument("--to", dest="to_place", default=DEMO_TO, metavar="PLACE")
    p.add_argument("--obstacles", metavar="SCENE.json", default=None,
                   help="scripted obstacles (default: the demo scene)")
    p.add_argument("--speed", default="max", metavar="max|1|N",
                   help="simulated time speed (default: as fast as possible)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the demo walk."""
    if not args.headless:
        from isana.commands import tui

        ns = argparse.Namespace(
            map=None, source="sim", from_place=args.from_place, to_place=args.to_place,
            obstacles=args.obstacles, plain=False, no_speech=False, speech=None, asr=None,
            vosk_model=None, log=args.log, no_log=False, review=None, speed=1.0, trainee=None)
        return tui.run(ns)
    from isana.commands.sim import walk

    args.map, args.keys = None, None  # the demo building, guided (no key file)
    result = walk(args, source_name="demo")
    return 0 if result.arrived else 1
