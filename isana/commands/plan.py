"""``isana plan``: a route between two places of a map, or MovingAI benchmark lengths."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from isana.commands._common import existing_file, print_json
from isana.errors import InputFileError, PlanningError, UsageError

NAME = "plan"


def register(sub: Any) -> None:
    """Add the ``plan`` subcommand."""
    p = sub.add_parser(
        NAME,
        help="plan a route between two places, or run MovingAI benchmark scenarios",
        description=(
            "Plan a route on MAP.json from --from to --to (a room, point of interest or connector "
            "name, or x,y[,level] in map metres; a room stands for its label's point). Or, with "
            "--grid FILE.map --scen FILE.scen, print the optimal length of every MovingAI "
            "scenario (8-connected, diagonal cost √2, no corner cutting) as JSON lines."
        ),
    )
    p.add_argument("map", nargs="?", metavar="MAP.json", help="semantic map file (isana map build)")
    p.add_argument("--from", dest="from_", metavar="PLACE", help="start place")
    p.add_argument("--to", metavar="PLACE", help="destination place")
    p.add_argument("--grid", metavar="FILE.map", help="MovingAI .map file")
    p.add_argument("--scen", metavar="FILE.scen", help="MovingAI .scen file (with --grid)")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.add_argument("--safety-radius-m", type=float, default=0.3,
                   help="clearance kept from walls and furniture (default 0.3 m)")
    p.add_argument("--avoid-stairs", action="store_true", help="use elevators only between floors")
    p.add_argument("--units", choices=("steps", "feet"), default="steps",
                   help="distance units of the instructions (default steps)")
    p.add_argument("--step-m", type=float, default=0.7, help="step length for --units steps (default 0.7 m)")
    p.add_argument("--directions", choices=("clock", "leftright"), default="clock",
                   help="directions as clock positions or left/right (default clock)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``isana plan``."""
    if args.grid or args.scen:
        if not (args.grid and args.scen):
            raise UsageError("isana plan: --grid and --scen go together (a MovingAI .map and its .scen)")
        if args.map or args.from_ or args.to:
            raise UsageError("isana plan: give either MAP.json --from --to, or --grid --scen, not both")
        return _run_benchmark(args)
    if not args.map:
        raise UsageError("isana plan: missing MAP.json (or use --grid FILE.map --scen FILE.scen)")
    if not args.from_ or not args.to:
        raise UsageError("isana plan: --from PLACE and --to PLACE are both required with MAP.json")
    return _run_route(args)


def _run_benchmark(args: argparse.Namespace) -> int:
    from isana.planning.astar import GridSearch
    from isana.planning.movingai import parse_map, parse_scen

    grid_path = existing_file(args.grid, "MovingAI .map file")
    scen_path = existing_file(args.scen, "MovingAI .scen file")
    from isana.io.limits import LIMITS
    from isana.io.safe_files import read_regular_bytes, read_regular_text

    limit = LIMITS.text_file_bytes_max
    grid = parse_map(read_regular_bytes(grid_path, "MovingAI .map file", max_bytes=limit)
                     .decode("latin-1"), str(grid_path))
    scenarios = parse_scen(read_regular_text(scen_path, "MovingAI .scen file", max_bytes=limit),
                           str(scen_path))
    rows, cols = grid.shape
    for k, sc in enumerate(scenarios):
        if sc.map_shape is not None and sc.map_shape != grid.shape:
            raise InputFileError(f"{scen_path}: scenario {k} is for a {sc.map_shape[1]}×"
                                 f"{sc.map_shape[0]} map but {grid_path.name} is {cols}×{rows}; "
                                 "is this the map's own .scen file?")
        for what, (r, c) in (("start", sc.start), ("goal", sc.goal)):
            if not (0 <= r < rows and 0 <= c < cols):
                raise InputFileError(f"{scen_path}: scenario {k} {what} (x={c}, y={r}) lies outside "
                                     f"the {cols}×{rows} map {grid_path.name}")
    search = GridSearch(grid)  # jump point search: exact, no preprocessing (docs/PLANNING.md)
    out = sys.stdout
    for k, sc in enumerate(scenarios):
        length = search.length(sc.start, sc.goal)
        text = repr(round(length, 8)) if length != float("inf") else "-1"
        out.write(f'{{"index":{k},"length":{text}}}\n')
    out.flush()
    return 0


def _run_route(args: argparse.Namespace) -> int:
    from isana.guidance.route_guide import GuideSettings, RouteGuide
    from isana.io.mapfile import load_map
    from isana.mapping.places import resolve_place
    from isana.planning.planner import PlannerSettings, RoutePlanner
    from isana.types import Waypoint

    if not args.safety_radius_m >= 0:
        raise UsageError(f"--safety-radius-m {args.safety_radius_m}: must be zero or more")
    if not args.step_m > 0:
        raise UsageError(f"--step-m {args.step_m}: must be positive")
    map_path = existing_file(args.map, "map file")
    smap = load_map(map_path)
    src = resolve_place(smap, args.from_)
    dst = resolve_place(smap, args.to)
    planner = RoutePlanner(smap, PlannerSettings(safety_radius_m=args.safety_radius_m,
                                                 avoid_stairs=args.avoid_stairs))
    try:
        route = planner.plan(Waypoint(src.x_m, src.y_m, src.level), Waypoint(dst.x_m, dst.y_m, dst.level),
                             destination=dst.name)
    except PlanningError as err:
        raise PlanningError(f"{map_path}: from {src.name!r} to {dst.name!r}: {err}") from None
    guide = RouteGuide(route, GuideSettings(units=args.units, step_m=args.step_m,
                                            direction_style=args.directions), smap=smap)
    instructions = list(guide.instructions())
    if args.json:
        print_json({
            "length_m": route.length_m,
            "waypoints": [{"x_m": w.x_m, "y_m": w.y_m, "level": w.level} for w in route.waypoints],
            "turns": route.turns,
            "levels": list(route.levels),
            "instructions": instructions,
            "from": src.name,
            "to": dst.name,
        })
        return 0
    print(f"Route from {src.name} to {dst.name}: {route.length_m:.1f} m, {route.turns} turns, "
          f"levels {', '.join(map(str, route.levels))}")
    for i, text in enumerate(instructions, 1):
        print(f"{i}. {text}")
    return 0
