"""``isana track``: obstacle tracks (TSM-KF) from JSON lines of detections in a fixed world frame."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

from isana.commands._common import dump_json, read_jsonl
from isana.errors import InputFileError

if TYPE_CHECKING:
    from isana.tracking.tracker import TrackerSettings

NAME = "track"

_EPILOG = """\
input, one JSON object a line (a fixed world frame, t in seconds, increasing):
  {"t": 0.4, "detections": [{"x_m": 1.0, "z_m": 2.0, "width_m": 0.5, "length_m": 0.4}]}
output with --json, one line per input line, every live track after that line's update:
  {"t": 0.4, "tracks": [{"id": 1, "confirmed": false, "x_m": 1.0, "z_m": 2.0,
   "vx_mps": 0.0, "vz_mps": 0.0, "width_m": 0.5, "length_m": 0.4}]}
A track is confirmed after --confirm-hits detections; it coasts through missed frames and is
deleted after --max-misses of them (--max-misses-tentative before it is confirmed).
"""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``isana track`` to the command line."""
    p = sub.add_parser(
        NAME,
        help="track obstacles across frames of detections (Kalman filter, JSON lines)",
        description=(
            "Track obstacles across frames: an 8-state Kalman filter per obstacle (position, "
            "velocity, size, size rate; the paper's TSM-KF) with gated optimal association. "
            "Reads JSON lines of detections, writes the live tracks after each line."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("detections", metavar="DETECTIONS.jsonl",
                   help="detections file ('-' reads standard input)")
    p.add_argument("--json", action="store_true", help="print JSON lines on stdout (and nothing else)")
    p.add_argument("--confirm-hits", type=int, default=None, metavar="N",
                   help="detections before a track is confirmed (default 3)")
    p.add_argument("--max-misses", type=int, default=None, metavar="N",
                   help="missed frames a confirmed track coasts through before deletion (default 4)")
    p.add_argument("--max-misses-tentative", type=int, default=None, metavar="N",
                   help="missed frames a tentative track survives (default 2)")
    p.add_argument("--gate-distance-m", type=float, default=None, metavar="M",
                   help="never associate a detection farther than this from a track (default 1.5)")
    p.add_argument("--position-noise-m", type=float, default=None, metavar="M",
                   help="standard deviation of the detections' position error (default 0.15)")
    p.add_argument("--acceleration-mps2", type=float, default=None, metavar="A",
                   help="process noise: how hard obstacles accelerate, m/s² (default 0.4)")
    p.add_argument("--max-tracks", type=int, default=None, metavar="N",
                   help="hard cap on live tracks (default 100)")
    p.add_argument("--confirmed-only", action="store_true", help="print confirmed tracks only")
    p.add_argument("--horizon-s", type=float, default=None, metavar="S",
                   help="also print each track's predicted position and 95%% ellipse S seconds ahead")
    p.set_defaults(func=run)


def _stdin_jsonl() -> Iterator[tuple[int, dict[str, Any]]]:
    for lineno, line in enumerate(sys.stdin, 1):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as err:
            raise InputFileError(
                f"<stdin>:{lineno}: not valid JSON ({err.msg}); expected one JSON object per line"
            ) from None
        if not isinstance(obj, dict):
            raise InputFileError(f"<stdin>:{lineno}: expected a JSON object, found {type(obj).__name__}")
        yield lineno, obj


#: larger magnitudes (seconds or metres) are not a walk: they overflow the filter's arithmetic
MAX_ABS_VALUE = 1.0e9


def _number(value: Any, where: str, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputFileError(f"{where}: {key}={value!r} is not a finite number; write a number")
    if abs(value) > MAX_ABS_VALUE:
        raise InputFileError(f"{where}: {key}={value!r} is out of range (more than {MAX_ABS_VALUE:g}); "
                             "check the units (seconds, metres)")
    return float(value)


def parse_line(obj: dict[str, Any], where: str) -> tuple[float, list[tuple[float, float, float, float]]]:
    """``(t, [(x_m, z_m, width_m, length_m), ...])`` of one input line; InputFileError names the line."""
    if "t" not in obj:
        raise InputFileError(f'{where}: missing "t" (seconds); each line needs "t" and "detections"')
    t = _number(obj["t"], where, "t")
    raw = obj.get("detections")
    if not isinstance(raw, list):
        found = "missing" if raw is None else f"a {type(raw).__name__}"
        raise InputFileError(f'{where}: "detections" is {found}; expected a list (possibly empty)')
    detections = []
    for i, det in enumerate(raw):
        if not isinstance(det, dict):
            raise InputFileError(
                f'{where}: detection {i} is not an object; expected {{"x_m": F, "z_m": F, ...}}'
            )
        for key in ("x_m", "z_m"):
            if key not in det:
                raise InputFileError(f'{where}: detection {i} has no "{key}"; each needs x_m and z_m')
        x = _number(det["x_m"], where, f"detection {i} x_m")
        z = _number(det["z_m"], where, f"detection {i} z_m")
        w = _number(det.get("width_m", 0.0), where, f"detection {i} width_m")
        ln = _number(det.get("length_m", 0.0), where, f"detection {i} length_m")
        if w < 0 or ln < 0:
            raise InputFileError(f"{where}: detection {i} has a negative width_m or length_m; sizes are >= 0")
        detections.append((x, z, w, ln))
    return t, detections


#: command-line flag -> (settings object, field) it sets
_FLAGS = {
    "position_noise_m": ("kalman", "position_m"),
    "acceleration_mps2": ("kalman", "acceleration_mps2"),
    "confirm_hits": ("tracker", "confirm_hits"),
    "max_misses": ("tracker", "max_misses_confirmed"),
    "max_misses_tentative": ("tracker", "max_misses_tentative"),
    "gate_distance_m": ("tracker", "gate_distance_m"),
    "max_tracks": ("tracker", "max_tracks"),
}


def _settings(args: argparse.Namespace) -> TrackerSettings:
    """TrackerSettings from the flags; a bad value is reported under its flag's name."""
    from isana.errors import UsageError
    from isana.tracking.kalman import KalmanSettings
    from isana.tracking.tracker import TrackerSettings

    changes: dict[str, dict[str, Any]] = {"kalman": {}, "tracker": {}}
    for flag, (group, name) in _FLAGS.items():
        value = getattr(args, flag)
        if value is not None:
            changes[group][name] = value
    try:
        kalman = KalmanSettings(**changes["kalman"])
        return TrackerSettings(kalman=kalman, **changes["tracker"])
    except UsageError as err:
        text = str(err)
        for flag, (_, name) in _FLAGS.items():
            if f".{name}=" in text:
                value = getattr(args, flag)
                reason = text.split(": ", 1)[-1]
                raise UsageError(f"--{flag.replace('_', '-')} {value}: {reason}") from None
        raise


def _plain_line(t: float, tracks: list[dict[str, Any]]) -> str:
    confirmed = sum(1 for tr in tracks if tr["confirmed"])
    parts = [f"t={t:.3f} s: {len(tracks)} track{'s' if len(tracks) != 1 else ''}, {confirmed} confirmed"]
    for tr in tracks:
        speed = math.hypot(tr["vx_mps"], tr["vz_mps"])
        state = "confirmed" if tr["confirmed"] else "tentative"
        parts.append(f"#{tr['id']} {state} at ({tr['x_m']:.2f}, {tr['z_m']:.2f}) m, {speed:.2f} m/s")
    return "; ".join(parts)


def run(args: argparse.Namespace) -> int:
    """Read the detections, track, print one line per input line."""
    from isana.tracking.tracker import Tracker
    from isana.types import ns_from_s

    if args.horizon_s is not None and not (math.isfinite(args.horizon_s) and args.horizon_s >= 0):
        from isana.errors import UsageError

        raise UsageError(f"--horizon-s {args.horizon_s!r}: must be a number of seconds >= 0")
    tracker = Tracker(_settings(args))
    source = "<stdin>" if args.detections == "-" else args.detections
    lines = _stdin_jsonl() if args.detections == "-" else read_jsonl(args.detections, "detections file")
    previous_t: float | None = None
    out = sys.stdout
    for lineno, obj in lines:
        where = f"{source}:{lineno}"
        t, detections = parse_line(obj, where)
        if previous_t is not None and t < previous_t:
            raise InputFileError(
                f"{where}: t={t!r} is earlier than the previous line's t={previous_t!r}; "
                "lines must be in time order"
            )
        previous_t = t
        tracks = tracker.update(detections, ns_from_s(t))
        predicted = {}
        if args.horizon_s is not None:
            predicted = {p.track_id: p for p in tracker.predict(args.horizon_s)}
        rows = []
        for tr in tracks:
            if args.confirmed_only and not tr.confirmed:
                continue
            row: dict[str, Any] = {
                "id": tr.track_id, "confirmed": tr.confirmed, "x_m": tr.x_m, "z_m": tr.y_m,
                "vx_mps": tr.vx_mps, "vz_mps": tr.vy_mps, "width_m": tr.width_m, "length_m": tr.length_m,
            }
            if tr.track_id in predicted:
                p = predicted[tr.track_id]
                ell = p.ellipse(0.95)
                row["predicted"] = {
                    "horizon_s": p.horizon_s, "x_m": p.x_m, "z_m": p.y_m,
                    "semi_major_m": ell.semi_major_m, "semi_minor_m": ell.semi_minor_m,
                    "angle_rad": ell.angle_rad,
                }
            rows.append(row)
        if args.json:
            out.write(dump_json({"t": t, "tracks": rows}) + "\n")
        else:
            out.write(_plain_line(t, rows) + "\n")
    out.flush()
    return 0
