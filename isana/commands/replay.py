"""``isana replay``: a recorded bag through the whole engine, deterministic when headless."""

from __future__ import annotations

import argparse

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``isana replay``."""
    p = sub.add_parser(
        "replay", help="replay a ROS1 .bag, ROS 2 folder or .mcap through the engine",
        description="Replay recorded depth and pose through detection, tracking, planning and "
                    "guidance. Topics are found by message type when not given; which were "
                    "chosen is said on stderr. Headless at --speed max the log is deterministic.")
    p.add_argument("bag", metavar="BAG", help="a ROS1 .bag, a ROS 2 bag folder or an .mcap file")
    p.add_argument("--map", metavar="MAP.json", default=None, help="the building's map")
    p.add_argument("--align", metavar="CONTROL.csv", default=None,
                   help="control points aligning the bag's odometry to the map")
    p.add_argument("--to", dest="to_place", metavar="PLACE", default=None,
                   help="navigate to this place from the first pose (needs --map)")
    p.add_argument("--depth-topic", metavar="T", default=None)
    p.add_argument("--pose-topic", metavar="T", default=None)
    p.add_argument("--pose-frames", metavar="PARENT,CHILD", default=None,
                   help="read the pose from the /tf chain between these frames")
    p.add_argument("--speed", default="max", metavar="max|1|N",
                   help="max (default) or a factor of real time")
    p.add_argument("--headless", action="store_true",
                   help="no app (the only replay mode of this command; the app's field console "
                        "is 'isana tui --source BAG')")
    p.add_argument("--log", metavar="OUT.jsonl", required=True, help="session log to write")
    p.add_argument("--quiet", action="store_true", help="do not print what is said")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Replay the bag."""
    import sys

    from isana.commands._session import run_replay_session

    result = run_replay_session(
        bag_path=args.bag, map_path=args.map, align_path=args.align, to_place=args.to_place,
        depth_topic=args.depth_topic, pose_topic=args.pose_topic, pose_frames=args.pose_frames,
        speed=args.speed, log_path=args.log, echo=not args.quiet)
    print(f"isana replay: {result.frames} frames, {result.duration_s:.1f} s of bag time"
          + (", arrived" if result.arrived else ""), file=sys.stderr)
    return 0
