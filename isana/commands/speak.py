"""``isana speak``: run a speech script through the priority queue and a backend.

Script lines ``{"t":F,"text":S,"priority":S,"key":S?,"ttl_s":F?}`` (t = seconds after start);
one JSON line out per script line, in script order, saying when it was queued, spoken and how
it ended. The ``silent`` backend runs on a simulated clock (0.4 s + 60/170 s per word) and
returns at once; the others play the script in real time.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from typing import Any

from isana.commands._common import print_json, read_jsonl
from isana.errors import InputFileError, UsageError

NAME = "speak"
BACKEND_NAMES = ("silent", "text", "espeak", "speechd", "pyttsx3")
_POLL_S = 0.01
#: a script's times (t, ttl_s) beyond this are no speech script (LIMITS.speech_time_max_s)
_MAX_T_S = 24 * 3600.0


@dataclass(frozen=True, slots=True)
class ScriptLine:
    """One validated script line."""

    index: int
    t_s: float
    text: str
    priority: str
    key: str | None
    ttl_s: float | None


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``isana speak`` to the command line."""
    p = sub.add_parser(
        NAME,
        help="speak a script of announcements through the priority queue",
        description=(
            "Run a JSON-lines speech script through the priority speech queue and a speech "
            "backend; print how each line ended (finished, interrupted, replaced, expired, dropped). "
            "The silent backend simulates 0.4 s + 60/170 s per word and returns at once."
        ),
    )
    p.add_argument("--script", required=True, metavar="SCRIPT.jsonl",
                   help='lines {"t":F,"text":S,"priority":S,"key":S?,"ttl_s":F?}')
    p.add_argument("--backend", default="silent", choices=BACKEND_NAMES,
                   help="speech backend (default: silent)")
    p.add_argument("--json", action="store_true", help="print JSON lines on stdout and nothing else")
    p.add_argument("--verbosity", type=int, choices=(0, 1, 2), default=None,
                   help="filter by verbosity (0 terse, 1 normal, 2 chatty); default: no filter")
    p.add_argument("--rate-limit", action="append", default=[], metavar="KEY=SECONDS",
                   help="least seconds between two messages of a key (glob patterns allowed); repeatable")
    p.add_argument("--profile", default=None, metavar="NAME|FILE.toml",
                   help="voice profile from voices/profiles (rate, volume, voice); default: default")
    p.add_argument("--clock", choices=("auto", "sim", "wall"), default="auto",
                   help="sim: simulated clock; wall: play the script in real time "
                        "(default: sim for silent and text, wall otherwise)")
    p.set_defaults(func=run)


def parse_rate_limits(items: list[str]) -> dict[str, float]:
    """``["distance:*=5", "place=10"]`` -> ``{"distance:*": 5.0, "place": 10.0}``."""
    limits: dict[str, float] = {}
    for item in items:
        key, sep, value = item.rpartition("=")
        try:
            seconds = float(value)
        except ValueError:
            seconds = math.nan
        if not sep or not key or not math.isfinite(seconds) or seconds < 0:
            raise UsageError(f"--rate-limit {item!r}: expected KEY=SECONDS with seconds >= 0")
        limits[key] = seconds
    return limits


def read_script(path: str) -> list[ScriptLine]:
    """Validated script lines; InputFileError names the file, line and field."""
    from isana.types import Priority

    lines: list[ScriptLine] = []
    for lineno, obj in read_jsonl(path, "speech script"):
        where = f"{path}:{lineno}"
        t = obj.get("t")
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0 <= t <= _MAX_T_S:
            raise InputFileError(f"{where}: 't' must be seconds >= 0 and at most {_MAX_T_S:g} "
                                 f"(a day), found {str(t)[:40]}")
        text = obj.get("text")
        if not isinstance(text, str) or not text.strip():
            raise InputFileError(f"{where}: 'text' must be a non-empty string, found {text!r}")
        priority = obj.get("priority")
        if not isinstance(priority, str):
            raise InputFileError(
                f"{where}: 'priority' must be one of critical, warning, guidance, location, info; "
                f"found {priority!r}"
            )
        try:
            Priority.parse(priority)
        except ValueError as err:
            raise InputFileError(f"{where}: {err}") from None
        key = obj.get("key")
        if key is not None and not isinstance(key, str):
            raise InputFileError(f"{where}: 'key' must be a string, found {key!r}")
        ttl = obj.get("ttl_s")
        if ttl is not None and (isinstance(ttl, bool) or not isinstance(ttl, (int, float))
                                or not 0 <= ttl <= _MAX_T_S):
            raise InputFileError(f"{where}: 'ttl_s' must be seconds >= 0 and at most {_MAX_T_S:g}, "
                                 f"found {str(ttl)[:40]}")
        lines.append(ScriptLine(len(lines), float(t), text, priority, key,
                                None if ttl is None else float(ttl)))
    return lines


def run(args: argparse.Namespace) -> int:
    """Run the script; print one record per script line in script order."""
    from isana.guidance.speech_queue import QueueSettings, SpeechQueue
    from isana.hmi.tts import FallbackSpeech, TextSpeech, load_profile, open_backend
    from isana.types import Announcement, Priority

    script = read_script(args.script)
    settings = QueueSettings(verbosity=args.verbosity, rate_limits_s=parse_rate_limits(args.rate_limit))
    profile = load_profile(args.profile)
    transcript = sys.stderr if args.json else sys.stdout
    if args.backend == "text":
        backend: Any = TextSpeech(profile, stream=transcript)
    else:
        backend = open_backend(args.backend, profile)
        if args.backend != "silent":
            backend = FallbackSpeech(
                backend, TextSpeech(profile, stream=sys.stderr),
                on_fallback=lambda message: print(f"isana: {message}", file=sys.stderr),
            )
    # text lines take no time to "say", so the simulated clock gives the same records at once
    # (a script line at t=1e5 must not keep the command waiting for a day)
    clock = args.clock if args.clock != "auto" else (
        "sim" if args.backend in ("silent", "text") else "wall")
    if clock == "sim" and args.backend not in ("silent", "text"):
        raise UsageError(f"--clock sim needs the silent or text backend, not {args.backend}")

    queue = SpeechQueue(backend, settings)
    seq_of_line: dict[int, int] = {}
    records: dict[int, Any] = {}
    order = sorted(script, key=lambda line: (line.t_s, line.index))
    start = time.monotonic()
    try:
        if clock == "sim":
            for line in order:
                for rec in queue.advance(line.t_s):
                    records[rec.seq] = rec
                ann = Announcement(line.text, Priority.parse(line.priority), line.key, line.ttl_s)
                seq_of_line[line.index] = queue.offer(ann, line.t_s)
            last_t = order[-1].t_s if order else 0.0
            for rec in queue.drain(last_t):
                records[rec.seq] = rec
        else:
            for line in order:
                while (now := time.monotonic() - start) < line.t_s:
                    for rec in queue.advance(now):
                        records[rec.seq] = rec
                    time.sleep(min(_POLL_S, max(0.0, line.t_s - now)))
                ann = Announcement(line.text, Priority.parse(line.priority), line.key, line.ttl_s)
                seq_of_line[line.index] = queue.offer(ann, time.monotonic() - start)
            while not queue.idle:
                time.sleep(_POLL_S)
                for rec in queue.advance(time.monotonic() - start):
                    records[rec.seq] = rec
            for rec in queue.advance(time.monotonic() - start):
                records[rec.seq] = rec
    except KeyboardInterrupt:
        stop_s = time.monotonic() - start if clock == "wall" else (order[-1].t_s if order else 0.0)
        for rec in queue.flush(stop_s):
            records[rec.seq] = rec
        raise
    finally:
        backend.close()

    for line in script:
        rec = records[seq_of_line[line.index]]
        out = rec.as_json()
        if args.json:
            print_json(out)
        else:
            start_t = "-" if rec.start_t is None else f"{rec.start_t:7.3f}"
            end_t = "-" if rec.end_t is None else f"{rec.end_t:7.3f}"
            why = f" ({rec.reason})" if rec.reason and rec.end != "finished" else ""
            print(f"{rec.queued_t:7.3f} {start_t:>7} {end_t:>7}  {rec.end:<11} {rec.priority.label:<8} "
                  f"{rec.text}{why}")
    return 0
