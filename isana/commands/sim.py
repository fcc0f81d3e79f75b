"""``isana sim``: a simulated walk on a map, guided or driven by recorded keys."""

from __future__ import annotations

import argparse

__all__ = ["register", "run"]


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
    p.add_argument("--max-s", type=float, default=900.0, metavar="S",
                   help="stop after this much simulated time (default 900 s)")
    p.add_argument("--quiet", action="store_true", help="do not print what is said")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the simulated walk."""
    if not args.headless:
        from isana.commands import tui

        ns = argparse.Namespace(
            map=args.map, source="sim", from_place=args.from_place, to_place=args.to_place,
            obstacles=args.obstacles, plain=False, no_speech=False, speech=None, asr=None,
            vosk_model=None, log=args.log, no_log=args.log is None, review=None, speed=1.0)
        return tui.run(ns)
    from isana.commands._session import run_sim_session
    from isana.errors import UsageError

    if not (args.max_s > 0):
        raise UsageError(f"--max-s {args.max_s}: must be a positive number of seconds")
    try:
        width, height = (int(v) for v in args.depth_size.lower().split("x"))
    except ValueError:
        raise UsageError(f"--depth-size {args.depth_size!r}: expected WIDTHxHEIGHT, e.g. 640x480") from None
    result = run_sim_session(
        map_path=args.map, from_place=args.from_place, to_place=args.to_place,
        scene_path=args.obstacles, keys_path=args.keys, log_path=args.log, speed=args.speed,
        echo=not args.quiet, source_name="sim", record_path=args.record, max_s=args.max_s,
        record_depth=args.record_depth, record_compression=args.record_compression,
        depth_size=(width, height))
    import sys

    print(f"isana sim: {result.stopped_because} after {result.duration_s:.1f} s of simulated time, "
          f"{result.frames} frames", file=sys.stderr)
    return 0
