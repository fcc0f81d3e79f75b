"""``isana import 7scenes|tum DIR -o OUT.bag``: depth frames plus poses into a bag."""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from isana.commands._common import print_json
from isana.errors import BagError, UsageError

NAME = "import"


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``import`` subcommand."""
    p = sub.add_parser(
        NAME,
        help="turn a depth dataset with poses (7-Scenes, TUM RGB-D) into a bag",
        description=(
            "Write the depth frames and camera poses of a 7-Scenes or TUM RGB-D folder into a bag "
            "(sensor_msgs/Image 16UC1 depth, sensor_msgs/CameraInfo, geometry_msgs/PoseStamped in "
            "frame 'world'). OUT.bag is a ROS1 bag, OUT.mcap a ROS 2 MCAP file, any other name a "
            "ROS 2 bag folder. Replay it with 'isana replay OUT.bag'."
        ),
    )
    p.add_argument("kind", choices=["7scenes", "tum"], help="dataset layout")
    p.add_argument("folder", metavar="DIR", help="the dataset folder")
    p.add_argument("-o", "--output", metavar="OUT.bag", required=True, help="the bag to write")
    p.add_argument("--force", action="store_true", help="replace OUT if it exists")
    p.add_argument(
        "--depth-format",
        choices=["raw", "png"],
        default="raw",
        help="raw 16UC1 images (default) or lossless PNG compressedDepth images, about 5× smaller",
    )
    p.add_argument(
        "--compression",
        choices=["none", "lz4", "bz2", "zstd"],
        default="none",
        help="compress the bag: lz4/bz2 chunks (.bag) or zstd messages (ROS 2 folder)",
    )
    p.add_argument("--json", action="store_true", help="print a JSON summary on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Read the dataset, write the bag, report what was written."""
    from isana.io.bags import BagRecorder, remove_recording
    from isana.io.sources.datasets import open_dataset

    out = Path(args.output)
    if out.exists() or out.is_symlink():
        if not args.force:
            raise UsageError(f"{out}: exists already; choose another name or pass --force")
        remove_recording(out)  # only a bag isana wrote (a folder with its marker), never a tree
    source = open_dataset(args.kind, args.folder)
    print(f"isana import: {source.describe()}", file=sys.stderr)
    recorder = BagRecorder(
        out, map_frame="world", depth_format=args.depth_format, compression=args.compression
    )
    try:
        with recorder:
            for frame in source:
                recorder.write(frame)
    except BaseException:
        with contextlib.suppress(OSError, BagError):
            remove_recording(out)
        raise
    stats = source.stats
    if recorder.depth_written == 0:
        remove_recording(out)  # a refused import leaves no empty bag
        raise UsageError(
            f"{args.folder}: no usable frame to import ({stats.frames_skipped} skipped); "
            f"reasons: {dict(stats.skipped)}"
        )
    kind = (
        "ROS1 bag" if out.suffix == ".bag" else ("ROS 2 MCAP file" if out.suffix == ".mcap" else "ROS 2 bag")
    )
    print(
        f"isana import: wrote {recorder.depth_written} depth frames and {recorder.poses_written} poses to "
        f"{out} ({kind}); {stats.frames_skipped} frames skipped",
        file=sys.stderr,
    )
    if args.json:
        print_json(
            {
                "output": str(out),
                "depth_frames": recorder.depth_written,
                "poses": recorder.poses_written,
                "skipped": dict(sorted(stats.skipped.items())),
            }
        )
    return 0
