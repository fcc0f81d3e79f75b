"""``isana record recover BAG``: make a recording that was cut off replayable, in place."""

from __future__ import annotations

import argparse

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``isana record`` and its ``recover`` action."""
    p = sub.add_parser(
        "record", help="look after recordings (recover one that was cut off)",
        description="Recordings made with --record survive a crash: what was written before the "
                    "cut can be made replayable again with 'isana record recover BAG'.")
    actions = p.add_subparsers(dest="record_command", metavar="ACTION", parser_class=type(p))
    p.set_defaults(func=_missing_action(p))
    r = actions.add_parser(
        "recover", help="make a cut-off recording replayable, keeping everything written",
        description="Rebuild the index of a ROS1 .bag, finish an .mcap (from its X.mcap.partial "
                    "folder) or rebuild a ROS 2 folder's metadata.yaml, in place. Exit 0 also "
                    "when there was nothing to do.")
    r.add_argument("bag", metavar="BAG", help="the path the recording was made to")
    r.add_argument("--json", action="store_true", help="print what was done as JSON")
    r.set_defaults(func=run)


def _missing_action(parser: argparse.ArgumentParser) -> object:
    def run_missing(args: argparse.Namespace) -> int:
        parser.error("choose an action: recover")
        return 2

    return run_missing


def run(args: argparse.Namespace) -> int:
    """Recover the bag and say what was done."""
    import sys

    from isana.commands._common import print_json
    from isana.io.bags.recover import recover_bag

    result = recover_bag(args.bag)
    if args.json:
        print_json({"bag": str(result.path), "recovered": result.recovered,
                    "messages": result.messages, "topics": result.topics,
                    "duration_s": result.duration_s})
    print(f"isana record recover: {result.describe()}", file=sys.stderr if args.json else sys.stdout)
    return 0
