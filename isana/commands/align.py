"""``isana align CONTROL.csv``: fit the odometry-to-map transform from control points."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path
from typing import Any

from isana.commands._common import existing_file, print_json
from isana.errors import AlignmentError, MapError

NAME = "align"


def register(sub: Any) -> None:
    """Add the ``align`` subcommand."""
    p = sub.add_parser(
        NAME,
        help="fit the odometry-to-map transform from control points",
        description=(
            "Fit map = R(theta) · src + t to control points (CSV header x_src,y_src,x_map,y_map; "
            "source = the odometry / area-description frame) by least squares with the SVD "
            "solution, and report the residual of every point. Warnings go to stderr."
        ),
    )
    p.add_argument("control", metavar="CONTROL.csv", help="control points: x_src,y_src,x_map,y_map")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument("--save", metavar="MAP.json",
                   help='store the alignment in this map file under the key "alignment"')
    p.add_argument("--scale", action="store_true",
                   help="also fit a scale factor (for sources whose scale drifts)")
    p.add_argument("--outlier-m", type=float, metavar="M",
                   help="flag points whose residual exceeds M metres (default: a robust rule)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Fit, report, and optionally save into a map file."""
    from isana.io.control_points import read_control_points
    from isana.localization.align import align_control_points

    path = existing_file(args.control, "control-point file")
    points = read_control_points(path)
    map_data = _load_map_json(Path(args.save)) if args.save else None
    try:
        alignment = align_control_points(points, allow_scale=args.scale, outlier_m=args.outlier_m,
                                         floor_span_m=_floor_span_m(map_data) if map_data else None)
    except AlignmentError as err:
        raise AlignmentError(f"{path}: {err}") from None
    for warning in alignment.warnings:
        print(f"isana: warning: {path}: {warning}", file=sys.stderr)
    if args.save:
        save_alignment(Path(args.save), alignment.as_dict(), source=str(path), data=map_data)
        print(f"isana: saved the alignment in {args.save}", file=sys.stderr)
    if args.json:
        print_json(alignment.as_dict(), digits=12)
        return 0
    print(f"{alignment.n} control points from {path}")
    print(f"rotation  {math.degrees(alignment.theta_rad):.3f} degrees ({alignment.theta_rad:.6f} rad)")
    print(f"translation  x {alignment.tx_m:.3f} m, y {alignment.ty_m:.3f} m")
    if args.scale:
        print(f"scale  {alignment.scale:.6f}")
    print(f"RMS residual  {alignment.rms_m:.3f} m")
    for i, (pt, res) in enumerate(zip(points, alignment.residuals_m), 1):
        mark = "  outlier" if (i - 1) in alignment.outliers else ""
        label = f" {pt.label}" if pt.label else ""
        print(f"point {i}{label}: residual {res:.3f} m{mark}")
    return 0


def _indent_of(text: str) -> int | None:
    """The indentation the file was written with (None: compact), so a save keeps its style."""
    match = re.search(r"\n( +)\S", text[:4096])
    return len(match.group(1)) if match else None


def _load_map_json(map_path: Path) -> tuple[dict[str, Any], str]:
    """The map file's JSON object and its text; MapError when it is missing or not a map."""
    if not map_path.is_file():
        raise MapError(f"{map_path}: no such map file; build one with 'isana map build' first")
    try:
        text = map_path.read_text(encoding="utf-8")
        data = json.loads(text)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise MapError(f"{map_path}: not a readable map JSON ({err}); expected a file written by "
                       "'isana map build'") from None
    if not isinstance(data, dict):
        raise MapError(f"{map_path}: expected a JSON object at the top level of a map file")
    return data, text


def _floor_span_m(map_data: tuple[dict[str, Any], str]) -> float | None:
    """The larger side of the largest level's grid, metres (None when the file does not say)."""
    spans = []
    for level in map_data[0].get("levels") or ():
        try:
            rows, cols = level["shape"]
            spans.append(max(rows, cols) * float(level["resolution_m"]))
        except (KeyError, TypeError, ValueError):
            continue
    return max(spans) if spans else None


def save_alignment(map_path: Path, record: dict[str, Any], source: str,
                   data: tuple[dict[str, Any], str] | None = None) -> None:
    """Set the map JSON's top-level ``"alignment"`` and write the file back atomically."""
    from isana.commands._common import to_jsonable

    obj, text = data if data is not None else _load_map_json(map_path)
    saved = dict(record)
    saved["source"] = source
    obj["alignment"] = to_jsonable(saved, digits=12)
    indent = _indent_of(text)
    from isana.io.safe_files import atomic_write

    try:  # a tempfile-named temp in the map's folder (never a predictable MAP.json.tmp) + os.replace
        with atomic_write(map_path, private=False, error=MapError) as fh:
            json.dump(obj, fh, indent=indent, separators=None if indent else (",", ":"))
            fh.write("\n")
    except OSError as err:
        raise MapError(f"{map_path}: cannot write the map file ({err.strerror})") from None
