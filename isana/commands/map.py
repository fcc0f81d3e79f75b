"""``isana map``: build semantic maps from DXF floor plans, inspect, render and edit them."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from isana.commands._common import existing_file, parse_float_list, parse_int_list, print_json
from isana.errors import UsageError

NAME = "map"


def register(sub: Any) -> None:
    """Add ``isana map`` and its subcommands."""
    p = sub.add_parser(
        NAME,
        help="build, inspect, render and edit semantic maps",
        description="Build a semantic map from DXF floor plans, show what it holds, draw it, "
        "and edit its points of interest and floor connectors.",
    )
    msub = p.add_subparsers(dest="map_command", metavar="ACTION", parser_class=type(p))
    p.set_defaults(func=run, map_func=_missing_action(p.prog))

    _register_build(msub)

    i = msub.add_parser(
        "info", help="what a map holds", description="Rooms, hallways, doors, POIs, connectors, issues."
    )
    i.add_argument("map", metavar="MAP.json")
    i.add_argument("--json", action="store_true", help="one JSON object (CONTRACT.md)")
    i.set_defaults(map_func=_run_info)

    w = msub.add_parser(
        "where",
        help="which region holds a point",
        description="The region (room, hallway, unknown area), wall, furniture or outside at a point.",
    )
    w.add_argument("map", metavar="MAP.json")
    w.add_argument("--at", required=True, metavar="X,Y", help="map coordinates in metres")
    w.add_argument("--level", type=int, help="level (default: the level whose drawing holds the point)")
    w.add_argument(
        "--drawing",
        action="store_true",
        help="X,Y are the source drawing's own coordinates times its unit (before floors were aligned)",
    )
    w.add_argument("--json", action="store_true", help="one JSON object (CONTRACT.md)")
    w.set_defaults(map_func=_run_where)

    r = msub.add_parser(
        "render", help="draw a map to PNG", description="Draw the map's layers to a PNG image."
    )
    r.add_argument("map", metavar="MAP.json")
    r.add_argument("-o", "--output", required=True, metavar="OUT.png")
    r.add_argument("--level", type=int, help="draw only this level (default: every level side by side)")
    r.add_argument("--dpi", type=int, default=110, help="image resolution (default 110)")
    r.set_defaults(map_func=_run_render)

    _register_edits(msub, type(p))


def _register_edits(msub: Any, parser_class: Any) -> None:
    """``isana map poi add|remove`` and ``isana map connect``."""
    poi = msub.add_parser(
        "poi", help="add or remove points of interest", description="Add or remove named points of interest."
    )
    psub = poi.add_subparsers(dest="poi_command", metavar="add|remove", parser_class=parser_class)
    poi.set_defaults(map_func=_missing_action(poi.prog))
    pa = psub.add_parser("add", help="add a point of interest", description="Add a named point of interest.")
    pa.add_argument("map", metavar="MAP.json")
    pa.add_argument("--name", required=True)
    pa.add_argument("--at", required=True, metavar="X,Y", help="map coordinates in metres")
    pa.add_argument("--level", type=int, help="level (needed when the map has several)")
    pa.add_argument("--kind", default="poi", help="a free-form kind, e.g. fountain, exit (default poi)")
    pa.set_defaults(map_func=_run_poi_add)
    pr = psub.add_parser(
        "remove", help="remove a point of interest", description="Remove a point of interest."
    )
    pr.add_argument("map", metavar="MAP.json")
    pr.add_argument("--name", required=True)
    pr.set_defaults(map_func=_run_poi_remove)

    c = msub.add_parser(
        "connect",
        help="add an elevator or stairs between levels",
        description="Join levels with an elevator or stairs at one map position.",
    )
    c.add_argument("map", metavar="MAP.json")
    c.add_argument("--kind", required=True, choices=["elevator", "stairs"])
    c.add_argument("--name", required=True)
    c.add_argument("--at", metavar="X,Y", help="map coordinates in metres (required unless --remove)")
    c.add_argument("--levels", help="levels it joins, e.g. 1,6 (required unless --remove)")
    c.add_argument("--remove", action="store_true", help="remove the named connector instead")
    c.set_defaults(map_func=_run_connect)


def _register_build(msub: Any) -> None:
    """``isana map build`` and its options."""
    b = msub.add_parser(
        "build",
        help="build a map from one DXF per level",
        description="Build one map from DXF floor plans (one file per level).",
    )
    b.add_argument("plans", nargs="+", metavar="PLAN.dxf", help="DXF floor plans, one per level")
    b.add_argument("--levels", help="level numbers, one per plan, e.g. 1,6 (default 1,2,...)")
    b.add_argument(
        "--units",
        choices=["m", "cm", "mm", "in", "ft"],
        help="drawing unit (default: the unit the geometry shows, $INSUNITS as a hint)",
    )
    b.add_argument(
        "--layers",
        action="append",
        help="layer rules CATEGORY=LAYER[|LAYER...] (categories wall, door, label, furniture, "
        "stairs, elevator, ignore; globs allowed); repeatable",
    )
    b.add_argument("--resolution-m", type=float, default=0.1, help="grid cell size in metres (default 0.1)")
    b.add_argument("--door-min", type=int, default=10, help="doors that make a region a hallway (default 10)")
    b.add_argument("--name", default="", help="the building's name")
    b.add_argument("--recover", action="store_true", help="read the DXF files with ezdxf's recover mode")
    b.add_argument("--no-cache", action="store_true", help="build afresh, do not read or write the cache")
    b.add_argument(
        "--no-auto-connect",
        action="store_true",
        help="do not join stairs and elevator symbols found on several levels",
    )
    b.add_argument("-o", "--output", required=True, metavar="MAP.json", help="the map file to write")
    b.add_argument("--json", action="store_true", help="print the map's summary (as map info --json)")
    b.set_defaults(map_func=_run_build)


def _missing_action(prog: str) -> Any:
    def missing(args: argparse.Namespace) -> int:
        raise UsageError(f"{prog}: choose an action (see '{prog} --help')")

    return missing


def run(args: argparse.Namespace) -> int:
    """Run the chosen ``isana map`` action."""
    return int(args.map_func(args))


# build ---------------------------------------------------------------------------------------


def _run_build(args: argparse.Namespace) -> int:
    from pathlib import Path

    from isana.io import map_cache
    from isana.io.floorplan import parse_layer_rules, read_floorplan
    from isana.io.mapfile import save_map
    from isana.mapping.build import build_semantic_map

    paths = [Path(existing_file(p, "DXF floor plan")) for p in args.plans]
    levels = parse_int_list(args.levels, "--levels") if args.levels else list(range(1, len(paths) + 1))
    if len(levels) != len(paths):
        raise UsageError(
            f"--levels {args.levels}: {len(levels)} level numbers for {len(paths)} plans; give one per file"
        )
    rules = parse_layer_rules(args.layers)
    settings = {
        "levels": levels,
        "units": args.units,
        "layers": [list(r) for r in rules],
        "resolution_m": args.resolution_m,
        "door_min": args.door_min,
        "auto_connect": not args.no_auto_connect,
        "name": args.name,
        "recover": bool(args.recover),
    }
    key = None if args.no_cache else map_cache.cache_key(paths, settings)
    smap = map_cache.load_cached(key) if key else None
    cached = smap is not None
    if smap is None:
        plans = [
            read_floorplan(
                p,
                units=args.units,
                layers=rules,
                recover=args.recover,
                strict_extent=True,
                progress=_progress,
            )
            for p in paths
        ]
        smap = build_semantic_map(
            plans,
            levels,
            resolution_m=args.resolution_m,
            door_min=args.door_min,
            name=args.name,
            auto_connect=not args.no_auto_connect,
        )
        if key:
            map_cache.store_cached(key, smap)
    save_map(smap, args.output)
    for line in unit_lines(smap):
        print(line, file=sys.stderr)
    if args.json:
        print_json(map_summary(smap))
    else:
        for lvl in smap.levels:
            print(
                f"level {lvl.level}: {len(lvl.rooms)} rooms, {len(lvl.hallways)} hallways, "
                f"{len(lvl.unknown_areas)} unknown areas, {len(lvl.doors)} doors"
            )
        issues = len(smap.issues)
        print(
            f"wrote {args.output}"
            + (" (from the cache)" if cached else "")
            + (f"; {issues} issues (see map info)" if issues else "")
        )
    return 0


def _progress(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


# info ----------------------------------------------------------------------------------------


def map_summary(smap: Any) -> dict[str, Any]:
    """The ``map info --json`` object of CONTRACT.md."""
    levels = []
    for lvl in smap.levels:
        levels.append(
            {
                "level": lvl.level,
                "rooms": [
                    {
                        "label": r.label,
                        "area_m2": round(r.area_m2, 2),
                        "doors": len(r.door_ids),
                        "centroid": [round(r.centroid_x_m, 2), round(r.centroid_y_m, 2)],
                    }
                    for r in lvl.rooms
                ],
                "hallways": [
                    {"label": r.label, "area_m2": round(r.area_m2, 2), "doors": len(r.door_ids)}
                    for r in lvl.hallways
                ],
                "unknown_areas": len(lvl.unknown_areas),
                "doors": len(lvl.doors),
                "pois": [
                    {"name": p.name, "x_m": p.x_m, "y_m": p.y_m, "level": p.level, "kind": p.kind}
                    for p in smap.pois
                    if p.level == lvl.level
                ],
                "issues": [
                    {"code": i.code, "message": i.message}
                    for i in smap.issues
                    if i.level is None or i.level == lvl.level
                ],
            }
        )
    return {
        "levels": levels,
        "connectors": [
            {"name": c.name, "kind": c.kind, "x_m": c.x_m, "y_m": c.y_m, "levels": list(c.levels)}
            for c in smap.connectors
        ],
        "sources": map_sources(smap),
    }


def map_sources(smap: Any) -> list[dict[str, Any]]:
    """Each source drawing's file, unit, metres per unit and why that unit (plus its offset and
    how it was matched when floors had to be moved to align them)."""
    out = []
    for src in smap.meta.get("sources", []) or []:
        if not isinstance(src, dict):
            continue
        entry: dict[str, Any] = {
            "file": src.get("file"),
            "unit": src.get("units"),
            "unit_to_m": src.get("metres_per_unit"),
            "unit_reason": src.get("unit_reason") or "recorded by an older build (no reason kept)",
        }
        if "level" in src:
            entry["level"] = src["level"]
        for key in ("offset_m", "rotation_deg", "mirrored", "aligned_by"):
            if key in src:
                entry[key] = src[key]
        out.append(entry)
    return out


def unit_lines(smap: Any) -> list[str]:
    """One line per source: the unit used and why."""
    return [f"{s['file']}: unit {s['unit']}: {s['unit_reason']}" for s in map_sources(smap)]


def _run_info(args: argparse.Namespace) -> int:
    from isana.io.mapfile import load_map

    smap = load_map(args.map)
    summary = map_summary(smap)
    if args.json:
        print_json(summary)
        return 0
    out = sys.stdout
    if smap.name:
        out.write(f"{smap.name}\n")
    for lv in summary["levels"]:
        out.write(
            f"Level {lv['level']}: {len(lv['rooms'])} rooms, {len(lv['hallways'])} hallways, "
            f"{lv['unknown_areas']} unknown areas, {lv['doors']} doors\n"
        )
        for h in lv["hallways"]:
            out.write(f"  hallway {h['label'] or '(unnamed)'}: {h['area_m2']:.1f} m², {h['doors']} doors\n")
        for r in lv["rooms"]:
            out.write(f"  room {r['label']}: {r['area_m2']:.1f} m², {r['doors']} doors\n")
        for p in lv["pois"]:
            out.write(f"  point of interest {p['name']} at {p['x_m']:g}, {p['y_m']:g}\n")
        for i in lv["issues"]:
            out.write(f"  issue {i['code']}: {i['message']}\n")
    for c in summary["connectors"]:
        levels = ", ".join(str(v) for v in c["levels"])
        out.write(f"{c['kind']} {c['name']} at {c['x_m']:g}, {c['y_m']:g} joins levels {levels}\n")
    for src in summary["sources"]:
        if "aligned_by" in src:
            dx, dy = src.get("offset_m") or (0.0, 0.0)
            out.write(f"{src['file']}: moved by {dx:g}, {dy:g} m to align floors ({src['aligned_by']})\n")
    for line in unit_lines(smap):
        print(line, file=sys.stderr)
    return 0


# where ---------------------------------------------------------------------------------------


def _run_where(args: argparse.Namespace) -> int:
    from isana.io.mapfile import load_map
    from isana.mapping.where import locate

    x, y = _point(args.at)
    w = locate(load_map(args.map), x, y, args.level, drawing=args.drawing)
    if args.json:
        print_json(w.to_json())
        return 0
    what = {"room": "room", "hallway": "hallway", "unknown": "unknown area"}.get(w.kind, w.kind)
    if w.region is None:
        print(f"level {w.level}: {what}")
    else:
        name = w.label or "(unnamed)"
        print(f"level {w.level}: {what} {name} (region {w.region}, {w.area_m2:g} m²)")
    return 0


# render --------------------------------------------------------------------------------------


def _run_render(args: argparse.Namespace) -> int:
    from isana.io.mapfile import load_map
    from isana.mapping.render import render_map_png

    smap = load_map(args.map)
    data = render_map_png(smap, level=args.level, dpi=args.dpi)
    try:
        with open(args.output, "wb") as fh:
            fh.write(data)
    except OSError as err:
        raise UsageError(f"{args.output}: cannot write the image ({err.strerror or err})") from None
    print(f"wrote {args.output}")
    return 0


# edits ---------------------------------------------------------------------------------------


def _point(text: str) -> tuple[float, float]:
    x, y = parse_float_list(text, 2, "--at")
    return x, y


def _run_poi_add(args: argparse.Namespace) -> int:
    from isana.io.mapfile import load_map, save_map
    from isana.mapping.editor import add_poi

    x, y = _point(args.at)
    smap = add_poi(load_map(args.map), args.name, x, y, args.level, kind=args.kind)
    save_map(smap, args.map)
    poi = smap.pois[-1]
    print(f"added point of interest {poi.name} at {poi.x_m:g}, {poi.y_m:g} on level {poi.level}")
    return 0


def _run_poi_remove(args: argparse.Namespace) -> int:
    from isana.io.mapfile import load_map, save_map
    from isana.mapping.editor import remove_poi

    smap = remove_poi(load_map(args.map), args.name)
    save_map(smap, args.map)
    print(f"removed point of interest {args.name}")
    return 0


def _run_connect(args: argparse.Namespace) -> int:
    from isana.io.mapfile import load_map, save_map
    from isana.mapping.editor import add_connector, remove_connector

    smap = load_map(args.map)
    if args.remove:
        smap = remove_connector(smap, args.name)
        save_map(smap, args.map)
        print(f"removed {args.kind} {args.name}")
        return 0
    if not args.at or not args.levels:
        raise UsageError("isana map connect: --at X,Y and --levels L1,L2 are required to add a connector")
    x, y = _point(args.at)
    levels = parse_int_list(args.levels, "--levels")
    smap = add_connector(smap, args.kind, args.name, x, y, levels)
    save_map(smap, args.map)
    c = smap.connectors[-1]
    print(f"added {c.kind} {c.name} at {c.x_m:g}, {c.y_m:g} joining levels {', '.join(map(str, c.levels))}")
    return 0
