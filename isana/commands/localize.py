"""``isana localize eval REF EST...``: absolute trajectory error against ground truth (paper Fig. 13)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from isana.commands._common import print_json
from isana.errors import UsageError

NAME = "localize"


def register(sub: Any) -> None:
    """Add the ``localize`` subcommand and its ``eval`` action."""
    p = sub.add_parser(
        NAME,
        help="localization tools: evaluate a trajectory against ground truth",
        description="Localization tools. 'eval' measures the absolute trajectory error of estimates.",
    )
    actions = p.add_subparsers(dest="localize_action", metavar="ACTION", parser_class=type(p))
    e = actions.add_parser(
        "eval",
        help="absolute trajectory error of estimates against a reference",
        description=(
            "Associate poses by nearest stamp (within --max-diff-s), align each estimate onto the "
            "reference in 3-D (Umeyama, as evo_ape -a; a similarity with --scale), optionally "
            "project onto a plane after the alignment, and report the error per pose and its statistics. "
            "Trajectories are bags (PATH#TOPIC picks a pose topic), CSV files with t,x,y[,z] "
            "columns, or TUM text files."
        ),
    )
    e.add_argument("reference", metavar="REF", help="ground truth: BAG#TOPIC, CSV or TUM file")
    e.add_argument("estimates", nargs="+", metavar="EST", help="estimates: BAG#TOPIC, CSV or TUM file")
    e.add_argument("--plane", choices=("xy", "xz", "yz"), default=None,
                   help="measure the error in this plane of the reference frame, after the 3-D "
                   "alignment (default: the 3-D error, as evo_ape)")
    e.add_argument("--max-diff-s", type=float, default=0.01, metavar="S",
                   help="largest stamp difference of an associated pair (default 0.01 s)")
    e.add_argument("--offset-s", type=float, default=0.0, metavar="S",
                   help="add this to the estimates' stamps before associating")
    e.add_argument("--no-align", action="store_true", help="compare in the estimate's own frame")
    e.add_argument("--scale", action="store_true", help="also fit a scale (monocular estimates)")
    e.add_argument("--align-first-s", type=float, metavar="S",
                   help="fit the alignment on the first S seconds only, to show drift")
    e.add_argument("--json", action="store_true", help="print one JSON object")
    e.add_argument("--csv", metavar="OUT.csv", help="write the error of every associated pose")
    e.add_argument("--plot", metavar="OUT.png", help="draw the trajectories and the error over time")
    e.set_defaults(func=run)
    p.set_defaults(func=_need_action)


def _need_action(args: argparse.Namespace) -> int:
    raise UsageError("localize: choose an action, e.g. 'isana localize eval REF EST' "
                     "(see 'isana localize --help')")


def run(args: argparse.Namespace) -> int:
    """Evaluate every estimate against the reference and report."""
    from isana.io.trajectory import read_trajectory
    from isana.localization.trajectory import evaluate_ape

    for flag, value in (("--max-diff-s", args.max_diff_s), ("--offset-s", args.offset_s)):
        if not math.isfinite(value) or (flag == "--max-diff-s" and value < 0):
            raise UsageError(f"{flag} {value}: expected a finite, non-negative number of seconds")
    if args.align_first_s is not None and not (math.isfinite(args.align_first_s) and args.align_first_s > 0):
        raise UsageError(f"--align-first-s {args.align_first_s}: expected a positive number of seconds")
    ref = read_trajectory(args.reference)
    results = []
    for source in args.estimates:
        est = read_trajectory(source)
        results.append(evaluate_ape(est, ref, plane=args.plane, align=not args.no_align, scale=args.scale,
                                    max_diff_s=args.max_diff_s, offset_s=args.offset_s,
                                    align_first_s=args.align_first_s))
        if results[-1].n < 0.5 * min(len(est), len(ref)):
            print(f"isana: warning: {source}: only {results[-1].n} of {min(len(est), len(ref))} poses "
                  f"associated within {args.max_diff_s:g} s", file=sys.stderr)
    if args.csv:
        _write_csv(Path(args.csv), results)
        print(f"isana: wrote {args.csv}", file=sys.stderr)
    if args.plot:
        _plot(Path(args.plot), results)
        print(f"isana: wrote {args.plot}", file=sys.stderr)
    doc = {"reference": args.reference, "plane": args.plane, "aligned": not args.no_align,
           "scale": args.scale, "estimates": [r.as_dict() for r in results]}
    if args.json:
        print_json(doc)
        return 0
    where = f"plane {args.plane} after 3-D alignment" if args.plane else "3-D"
    print(f"reference {args.reference} ({len(ref)} poses), error in {where}")
    print(f"{'estimate':<24} {'pairs':>6} {'rmse m':>8} {'mean m':>8} {'median m':>9} {'max m':>8} "
          f"{'final m':>8} {'loop m':>8}")
    for r in results:
        d = r.as_dict()
        print(f"{r.name:<24} {d['n']:>6} {d['rmse_m']:>8.3f} {d['mean_m']:>8.3f} {d['median_m']:>9.3f} "
              f"{d['max_m']:>8.3f} {d['final_m']:>8.3f} {d['closed_loop_m']:>8.3f}")
    return 0


def _write_csv(path: Path, results: list[Any]) -> None:
    import csv

    try:
        with path.open("w", encoding="utf-8", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            axes = _axis_names(results[0])
            w.writerow(["estimate", "t_s", *(f"{a}_ref_m" for a in axes), *(f"{a}_est_m" for a in axes),
                        "error_m"])
            for r in results:
                for t, ref, est, err in zip(r.stamps_s, r.ref_xy, r.est_xy, r.errors_m):
                    w.writerow([r.name, repr(float(t)), *(repr(float(v)) for v in ref),
                                *(repr(float(v)) for v in est), repr(float(err))])
    except OSError as err:
        raise UsageError(f"{path}: cannot write the CSV ({err.strerror})") from None


def _axis_names(result: Any) -> str:
    """The coordinate names of a result's positions: its plane's two, or x, y, z."""
    return str(result.plane) if result.plane else "xyz"


def _plot(path: Path, results: list[Any]) -> None:
    import matplotlib

    matplotlib.use("Agg", force=True)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 5), dpi=100)
    ax_xy, ax_t = fig.subplots(1, 2)
    ref_xy = results[0].ref_xy
    ax_xy.plot(ref_xy[:, 0], ref_xy[:, 1], color="black", linewidth=1.5,
               label=f"{results[0].reference} (reference)")
    for r in results:
        ax_xy.plot(r.est_xy[:, 0], r.est_xy[:, 1], linewidth=1.0, label=f"{r.name} (aligned)")
        ax_t.plot(r.stamps_s - r.stamps_s[0], r.errors_m, linewidth=1.0,
                  label=f"{r.name}: RMSE {r.rmse_m:.2f} m")
    ax_xy.set_aspect("equal", adjustable="datalim")
    axes = _axis_names(results[0])
    ax_xy.set_xlabel(f"{axes[0]} (m)")
    ax_xy.set_ylabel(f"{axes[1]} (m)")
    ax_xy.set_title(f"Trajectories ({axes[0]}{axes[1]} after alignment)")
    ax_xy.legend(fontsize=8)
    ax_t.set_xlabel("time (s)")
    ax_t.set_ylabel("position error (m)")
    ax_t.set_title("Absolute position error over time")
    ax_t.legend(fontsize=8)
    fig.tight_layout()
    try:
        fig.savefig(path, format="png")
    except OSError as err:
        raise UsageError(f"{path}: cannot write the plot ({err.strerror})") from None
