"""``isana detect``: obstacles and free directions from depth images (CONTRACT.md).

One JSON line per input frame, in order, all in one process (the ray tables are built once).
A bad frame (colour, 8-bit, empty, truncated, wrong size for the intrinsics) gets one line on
stderr and, with ``--json``, a ``{"frame":PATH,"error":MSG}`` line; the others are still
processed and the exit status is 2. A frame that is valid but blank (all zero) gets a warning
and an empty result.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from isana.commands._common import print_json
from isana.errors import IsanaError, UsageError

__all__ = ["register", "run"]

NAME = "detect"
_MIN_FOCAL_PX = 10.0  # a 170° lens on a 224-pixel image
_MAX_FOCAL_PX = 20000.0  # a 10° lens on a 3500-pixel image
_MAX_SIDE_PX = 16384


def register(sub: Any) -> None:
    """Add the ``detect`` subcommand."""
    p = sub.add_parser(
        NAME,
        help="obstacles and free directions from depth images",
        description=(
            "Detect obstacles in depth images (16-bit PNG millimetres, 32-bit float metres): "
            "de-skew by the camera's tilt and roll, voxelise, project to top and front "
            "occupancy maps, label connected components, and list free walking directions. "
            "Coordinates: x_m to the right, z_m forward, heights above the floor."
        ),
    )
    p.add_argument("frames", nargs="+", metavar="DEPTH", help="depth image files (PNG, TIFF, EXR, .npy)")
    p.add_argument("--fx", type=float, required=True, help="focal length x, pixels")
    p.add_argument("--fy", type=float, required=True, help="focal length y, pixels")
    p.add_argument("--cx", type=float, required=True, help="principal point x, pixels")
    p.add_argument("--cy", type=float, required=True, help="principal point y, pixels")
    p.add_argument("--depth-scale", type=float, default=None, metavar="M",
                   help="metres per unit of 16-bit depth (default 0.001 = millimetres); checked: "
                   "disparity or bit-rotated values are converted with a note, a range no depth "
                   "camera sees is refused (--depth-format mm trusts millimetres); float images "
                   "are metres")
    p.add_argument("--depth-format", choices=("tum", "7scenes", "nyu-raw", "sunrgbd", "mm", "m"),
                   default=None, help="how the dataset stores depth: tum (5000 per metre), 7scenes "
                   "(mm, 65535 = none), nyu-raw (Kinect disparity), sunrgbd (mm rotated by 3 bits), mm, m")
    p.add_argument("--camera-height-m", type=float, default=1.2, metavar="M",
                   help="prior camera height above the floor (default 1.2); the floor seen in the "
                   "depth corrects it")
    p.add_argument("--tilt-down-deg", type=float, default=0.0, metavar="DEG",
                   help="prior: camera pitched toward the floor by this much (default 0)")
    p.add_argument("--roll-deg", type=float, default=0.0, metavar="DEG",
                   help="prior: camera turned clockwise about its axis, as the wearer sees it (default 0)")
    p.add_argument("--max-range-m", type=float, default=5.0, metavar="M",
                   help="ignore obstacles farther than this (default 5)")
    p.add_argument("--voxel-m", type=float, default=0.1, metavar="M",
                   help="voxel and map cell size (default 0.1)")
    p.add_argument("--min-points-per-voxel", type=int, default=None, metavar="N",
                   help="voxels with fewer points are noise (default 4)")
    p.add_argument("--no-floor-refine", action="store_true",
                   help="trust the height, tilt and roll as given; do not look for the floor")
    p.add_argument("--save-maps", metavar="DIR",
                   help="write each frame's top and front views as DIR/<name>.top.png, .front.png")
    p.add_argument("--json", action="store_true", help="print JSON lines on stdout")
    p.set_defaults(func=run)


def _settings_from(args: argparse.Namespace) -> Any:
    from isana.perception.detector import DetectionSettings

    for name, value in (("--fx", args.fx), ("--fy", args.fy)):
        if not (math.isfinite(value) and _MIN_FOCAL_PX <= value <= _MAX_FOCAL_PX):
            raise UsageError(f"isana detect: {name} {value:g} is not a focal length; a depth camera's "
                             f"lies between {_MIN_FOCAL_PX:g} and {_MAX_FOCAL_PX:g} pixels")
    if not 0.5 <= args.fx / args.fy <= 2.0:
        raise UsageError(f"isana detect: --fx {args.fx:g} and --fy {args.fy:g} differ more than twofold; "
                         "pixels of a depth camera are about square: check the intrinsics")
    scale = args.depth_scale
    if scale is not None and not (math.isfinite(scale) and 1e-6 <= scale <= 10):
        raise UsageError(f"isana detect: --depth-scale {args.depth_scale:g} must be metres per unit "
                         "between 1e-06 and 10 (0.001 = millimetres, 0.0002 = TUM)")
    if args.depth_scale is not None and args.depth_format is not None:
        raise UsageError("isana detect: give --depth-format or --depth-scale, not both")
    for name, value in (("--camera-height-m", args.camera_height_m), ("--max-range-m", args.max_range_m),
                        ("--voxel-m", args.voxel_m)):
        if not (math.isfinite(value) and value > 0):
            raise UsageError(f"isana detect: {name} {value:g} must be a positive number")
    for name, value in (("--cx", args.cx), ("--cy", args.cy)):
        if not (math.isfinite(value) and 0 <= value <= _MAX_SIDE_PX):
            raise UsageError(f"isana detect: {name} {value:g} must be a pixel position between 0 and "
                             f"{_MAX_SIDE_PX}")
    for name, value in (("--tilt-down-deg", args.tilt_down_deg), ("--roll-deg", args.roll_deg)):
        if not (math.isfinite(value) and -90.0 < value < 90.0):
            raise UsageError(f"isana detect: {name} {value:g} must lie between -90 and 90 degrees")
    extra: dict[str, Any] = {}
    if args.min_points_per_voxel is not None:
        extra["min_points_per_voxel"] = args.min_points_per_voxel
    return DetectionSettings(
        camera_height_m=args.camera_height_m,
        max_range_m=args.max_range_m,
        min_range_m=min(0.2, args.max_range_m / 2),
        voxel_m=args.voxel_m,
        refine_floor=not args.no_floor_refine,
        estimate_floor=not args.no_floor_refine,
        **extra,
    )


def _describe(detection: Any) -> str:
    """One plain-language line about a detection (for screen readers)."""
    from isana.geometry import bearing_to_clock

    parts = []
    for o in detection.obstacles:
        where = f"{o.range_m:.1f} m at {bearing_to_clock(o.bearing_rad)} o'clock, {o.width_m:.1f} m wide"
        if o.head_level:
            parts.append(f"{where}, head level {o.bottom_m:.1f} to {o.top_m:.1f} m")
        else:
            parts.append(f"{where}, {'floor' if o.bottom_m == 0 else f'{o.bottom_m:.1f} m'} "
                         f"to {o.top_m:.1f} m high")
    count = len(detection.obstacles)
    head = f"{count} obstacle{'s' if count != 1 else ''}"
    valleys = detection.histogram.free_valleys_deg()
    if valleys:
        free = "Free " + ", ".join(f"{lo:+.0f} to {hi:+.0f} degrees" for lo, hi in valleys)
    else:
        free = "No free direction"
    return f"{head}{': ' + '; '.join(parts) if parts else ''}. {free}."


def _map_paths(folder: Path, frame: str, used: set[str]) -> tuple[Path, Path]:
    stem = Path(frame).name
    for suffix in (".png", ".npy", ".tif", ".tiff", ".exr", ".pgm"):
        if stem.lower().endswith(suffix):
            stem = stem[: -len(suffix)]
            break
    name, n = stem, 2
    while name in used:
        name, n = f"{stem}-{n}", n + 1
    used.add(name)
    return folder / f"{name}.top.png", folder / f"{name}.front.png"


def run(args: argparse.Namespace) -> int:
    """Detect obstacles in every frame; 0 when all frames were usable, else 2."""
    import cv2

    from isana.errors import DepthError
    from isana.io.depth_png import intrinsics_for_image, iter_depth_images
    from isana.perception.depth_format import interpret_depth
    from isana.perception.detector import ObstacleDetector
    from isana.perception.render import render_front_view, render_top_view

    settings = _settings_from(args)
    detector = ObstacleDetector(settings)
    maps_dir = None
    if args.save_maps:
        maps_dir = Path(args.save_maps)
        try:
            maps_dir.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise UsageError(f"{maps_dir}: cannot create the maps folder ({err.strerror or err})") from None
    used_names: set[str] = set()
    bad = 0
    for frame_path, depth in iter_depth_images(args.frames):
        frame = str(frame_path)
        try:
            if isinstance(depth, DepthError):
                raise depth
            intrinsics = intrinsics_for_image(frame, depth, fx=args.fx, fy=args.fy, cx=args.cx, cy=args.cy)
            seen = interpret_depth(depth, source=frame, fmt=args.depth_format, scale_m=args.depth_scale)
            if seen.note:
                print(f"isana: note: {seen.note}", file=sys.stderr)
            detection = detector.detect(
                seen.depth, intrinsics, depth_scale_m=seen.scale_m,
                roll_rad=math.radians(args.roll_deg), pitch_rad=math.radians(args.tilt_down_deg),
                stamp_ns=0)
        except IsanaError as err:
            bad += 1
            message = " ".join(str(err).split())
            print(f"isana: {message}", file=sys.stderr)
            if args.json:
                print_json({"frame": frame, "error": message})
            continue
        if detection.blank:
            print(f"isana: warning: {frame}: no valid depth (every pixel is 0 or invalid); "
                  "nothing detected, no direction known to be free", file=sys.stderr)
        if maps_dir is not None:
            top_path, front_path = _map_paths(maps_dir, frame, used_names)
            views = ((top_path, render_top_view(detection)), (front_path, render_front_view(detection)))
            for path, image in views:
                if not cv2.imwrite(str(path), image):
                    raise UsageError(f"{path}: could not write the map image; check the folder")
        if args.json:
            print_json(detection.as_json(frame))
        else:
            print(f"{frame}: {_describe(detection)}", flush=True)
    return 2 if bad else 0
