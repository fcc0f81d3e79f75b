"""Session logs for the review tests, written with the typed records (isana.records) that are the
log schema, or made by a real ``isana sim --headless --log`` run."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from isana.records import (
    AlertRecord,
    AnnounceRecord,
    ArrivedRecord,
    CommandRecord,
    PoseRecord,
    RouteRecord,
    TracksRecord,
)
from isana.types import Track, Waypoint


def pose(t: float, x: float, y: float, level: int = 1, yaw: float = 0.0) -> dict[str, Any]:
    return PoseRecord(x, y, yaw, level, t).to_json()


def route(t: float, points: Sequence[Any], *, reason: str = "start", length_m: float = 0.0,
          destination: str | None = None) -> dict[str, Any]:
    """``points``: (x, y, level) tuples or {"x_m", "y_m", "level"} dicts."""
    wps = tuple(Waypoint(p["x_m"], p["y_m"], p.get("level", 0)) if isinstance(p, dict) else Waypoint(*p)
                for p in points)
    return RouteRecord(wps, length_m, reason, 0, destination, t).to_json()  # type: ignore[arg-type]


def said(t: float, text: str, *, priority: str = "guidance", end: str = "finished",
         x: float | None = None, y: float | None = None, queued_t: float | None = None,
         start_t: float | None = None) -> dict[str, Any]:
    return AnnounceRecord(text, priority, end, None, t if queued_t is None else queued_t, start_t, t,
                          x, y, t).to_json()


def alert(t: float, kind: str) -> dict[str, Any]:
    return AlertRecord(kind, None, None, t).to_json()


def command(t: float, action: str, *, source: str = "key", destination: str | None = None) -> dict[str, Any]:
    return CommandRecord(source, action, None, destination, None, t).to_json()


def arrived(t: float, destination: str | None = None) -> dict[str, Any]:
    return ArrivedRecord(destination, t).to_json()


def tracks(t: float, *items: tuple[int, float, float]) -> dict[str, Any]:
    """Confirmed map-frame tracks (id, x, y)."""
    return TracksRecord((), tuple(Track(i, True, x, y, 0.0, 0.0, 0.5, 0.5) for i, x, y in items), t).to_json()


def header(**fields: Any) -> dict[str, Any]:
    return {"type": "session", "schema": 1, "t": 0.0, "map": None, "source": "test", **fields}


def sim_log(path: Path, start: str, goal: str, *extra: str, cwd: Path | None = None) -> Path:
    """A real session log: ``isana sim --from START --to GOAL --headless --quiet --log PATH``."""
    proc = subprocess.run([sys.executable, "-m", "isana", "sim", "--from", start, "--to", goal,
                           "--headless", "--quiet", "--log", str(path), *extra],
                          capture_output=True, text=True, timeout=300, check=False, cwd=cwd)
    assert proc.returncode == 0, proc.stderr
    return path


def set_header(path: Path, **fields: Any) -> Path:
    """Change header fields of a real log (e.g. the trainee and the day it was walked)."""
    lines = path.read_text(encoding="utf-8").split("\n")
    head = json.loads(lines[0])
    head.update(fields)
    lines[0] = json.dumps(head)
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


def written_session(path: Path, head: dict[str, Any], records: Sequence[dict[str, Any]]) -> Path:
    """A log written by the real SessionLogWriter from typed records."""
    from isana.io.log import SessionLogWriter

    with SessionLogWriter(path, head) as log:
        for record in records:
            log.write_record(record)
    return path


def coached_walk(path: Path, *, goal: str = "101", strays: bool = True, **head: Any) -> Path:
    """A 20 m walk from the Lobby written with the records, arriving after 20 s; ``strays``: one
    5 s excursion 2 m off the route (a walking error) and two requests for help (help, where am I)."""
    line = [(0.0, 0.0, 1), (20.0, 0.0, 1)]
    records = [command(0.0, "navigate", source="voice", destination=goal),
               route(0.0, line, length_m=20.0, destination=goal)]
    for i in range(201):
        t = i / 10
        records.append(pose(t, t, 2.0 if strays and 5.0 <= t < 10.0 else 0.0))
        if strays and i == 60:
            records.append(command(t, "help"))
            records.append(said(t, "Say where to go, or press h for help.", priority="info"))
        if strays and i == 70:
            records.append(command(t, "where_am_i", source="voice"))
    records.append(arrived(20.0, goal))
    return written_session(path, header(**{"from": "Lobby", "to": goal, **head}), records)


def instructor_logs(folder: Path) -> dict[str, Path]:
    """Four sessions of trainee Ana Lopez on four dates and one of Bob: real sim walks Lobby to
    101 (ana-1) and the same stopped after 8 s before arriving (ana-3), both with ``--trainee``;
    walks written with the records to 601 (ana-2, on course) and to 101 (ana-4, one walking
    error, two help requests; bob-1 likewise). The day walked is set in each header."""
    folder.mkdir(parents=True, exist_ok=True)
    return {
        "ana-1": set_header(sim_log(folder / "ana-1.jsonl", "Lobby", "101", "--trainee", "Ana Lopez"),
                            started_at="2026-12-01T09:00:00+00:00"),
        "ana-2": coached_walk(folder / "ana-2.jsonl", goal="601", strays=False, trainee="Ana Lopez",
                              started_at="2026-12-08T09:30:00+00:00"),
        "ana-3": set_header(sim_log(folder / "ana-3.jsonl", "Lobby", "101", "--max-s", "8", "--trainee",
                                    "Ana Lopez"), started_at="2026-12-15T10:00:00+00:00"),
        "ana-4": coached_walk(folder / "ana-4.jsonl", trainee="Ana Lopez",
                              started_at="2026-12-22T10:00:00+00:00"),
        "bob-1": coached_walk(folder / "bob-1.jsonl", goal="102", trainee="Bob",
                              started_at="2026-12-02T09:00:00+00:00"),
    }
