"""Building and running sessions for ``isana demo``, ``isana sim`` and ``isana replay``.

Imported lazily by those commands (it pulls in numpy and the engine).
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from isana.errors import InputFileError, UsageError
from isana.io.log import SessionLogWriter
from isana.mapping.model import SemanticMap
from isana.pipeline import Engine, EngineSettings
from isana.runner import RunResult, SessionRunner, SpeechSink, TimedCommand
from isana.types import Command, Frame

__all__ = [
    "DEMO_MAP",
    "DEMO_SCENE",
    "load_keys",
    "load_map_or_demo",
    "open_log",
    "open_speech",
    "parse_speed",
    "run_sim_session",
]

REPO = Path(__file__).resolve().parents[2]
DEMO_MAP = REPO / "maps" / "demo" / "building.json"
DEMO_SCENE = REPO / "maps" / "demo" / "scene.json"


def load_map_or_demo(path: str | Path | None) -> tuple[SemanticMap, Path]:
    """The map at ``path`` or the embedded demo building."""
    from isana.io.mapfile import load_map

    p = Path(path) if path else DEMO_MAP
    if not p.exists():
        if path is None:
            raise UsageError(f"{p}: the demo building is missing; rebuild it with "
                             "'python maps/demo/make_demo.py'")
        raise UsageError(f"{p}: no such map file; build one with 'isana map build PLAN.dxf -o MAP.json'")
    return load_map(p), p


def parse_speed(text: str | None) -> float | None:
    """``max`` -> None (as fast as possible), else a positive factor of real time."""
    if text is None or text == "max":
        return None
    try:
        factor = float(text)
    except ValueError:
        raise UsageError(f"--speed {text!r}: expected max, 1 or a positive number") from None
    if not (math.isfinite(factor) and factor > 0):
        raise UsageError(f"--speed {text!r}: must be a positive number or max")
    return factor


def load_keys(path: str | Path) -> list[TimedCommand]:
    """A KEYS.jsonl file: lines ``{"t": seconds, "key": name}`` -> timed key commands."""
    from isana.commands._common import read_jsonl
    from isana.guidance.cane import command_for_key

    out: list[TimedCommand] = []
    last_t = -math.inf
    for lineno, obj in read_jsonl(path, "key file"):
        t = obj.get("t")
        key = obj.get("key")
        if not isinstance(t, (int, float)) or isinstance(t, bool) or not math.isfinite(t) or t < 0:
            raise InputFileError(f"{path}:{lineno}: 't' must be a non-negative number of seconds")
        if not isinstance(key, str) or not key:
            raise InputFileError(f"{path}:{lineno}: 'key' must be a key name such as \"up\" or \"w\"")
        if t < last_t:
            raise InputFileError(f"{path}:{lineno}: times must not go backwards ({t} after {last_t})")
        last_t = t
        cmd = command_for_key(key)
        if cmd is None:
            raise InputFileError(f"{path}:{lineno}: unknown key {key!r}; see 'isana tui' help (h) "
                                 "for key names")
        out.append(TimedCommand(float(t), cmd))
    return out


def open_speech(name: str | None, *, on_spoken: Callable[[str, Any], None] | None = None,
                verbosity: int = 1) -> tuple[SpeechSink, Any]:
    """A speech sink on the named backend (``silent`` for headless runs)."""
    from isana.guidance.speech_queue import QueueSettings, SpeechQueue
    from isana.hmi.tts import open_backend

    backend = open_backend(name or "silent")
    queue = SpeechQueue(backend, QueueSettings(verbosity=verbosity))
    return SpeechSink(queue, on_spoken=on_spoken), backend


def open_log(path: str | Path | None, header: dict[str, Any]) -> SessionLogWriter | None:
    """The session log writer, or None without a path."""
    if path is None:
        return None
    return SessionLogWriter(path, header)


def _pace(factor: float | None) -> Callable[[float], None]:
    """A function that sleeps so that session time ``t`` runs at ``factor`` × real time."""
    if factor is None:
        return lambda t: None
    t0 = time.monotonic()

    def wait(t: float) -> None:
        delay = t / factor - (time.monotonic() - t0)
        if delay > 0:
            time.sleep(delay)

    return wait


def _echo(text: str, rec: Any) -> None:
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def run_sim_session(*, map_path: str | Path | None, from_place: str, to_place: str | None,
                    scene_path: str | Path | None, keys_path: str | Path | None,
                    log_path: str | Path | None, speed: str | None, echo: bool,
                    source_name: str = "sim", record_path: str | Path | None = None,
                    max_s: float = 900.0, speech: str | None = None) -> RunResult:
    """A simulated walk: the walker follows the guidance (or the keys) from one place to another."""
    from isana.io.sources.simulator import SimulatorSource
    from isana.mapping.places import resolve_place
    from isana.sim.scene import Scene, load_scene
    from isana.sim.settings import SimSettings
    from isana.sim.walker import Walker

    smap, mpath = load_map_or_demo(map_path)
    start = resolve_place(smap, from_place)
    goal = resolve_place(smap, to_place) if to_place else None
    if scene_path is not None:
        scene = load_scene(scene_path)
    elif map_path is None and DEMO_SCENE.exists():
        scene = load_scene(DEMO_SCENE)
    else:
        scene = Scene(())
    keys = load_keys(keys_path) if keys_path else []
    settings = SimSettings()
    walker = Walker(smap.level(start.level), start.x_m, start.y_m, 0.0,
                    step_m=settings.step_m, turn_deg=settings.turn_deg,
                    speed_mps=settings.walk_speed_mps, radius_m=settings.walker_radius_m)
    source = SimulatorSource(smap, scene, walker, settings)
    header = {"map": str(mpath), "source": source_name, "from": start.name,
              "to": goal.name if goal else None, "speed": speed or "max",
              "keys": str(keys_path) if keys_path else None,
              "scene": str(scene_path) if scene_path else (str(DEMO_SCENE) if map_path is None
                                                           and DEMO_SCENE.exists() else None)}
    speech_sink, backend = open_speech(speech, on_spoken=_echo if echo else None)
    log = open_log(log_path, header)
    engine = Engine(smap, EngineSettings())
    commands: list[TimedCommand] = []
    if goal is not None:
        commands.append(TimedCommand(0.0, Command("navigate", source="script", destination=goal.name)))
    commands.extend(keys)
    runner = SessionRunner(engine, speech=speech_sink, log=log, walker=walker,
                           follow_route=not keys, commands=commands,
                           connectors=smap)
    pace = _pace(parse_speed(speed))
    recorder = None
    if record_path is not None:
        from isana.io.bags import BagRecorder

        recorder = BagRecorder(record_path)
        recorder.__enter__()

    def frames() -> Iterator[Frame]:
        while True:
            frame = source.next_frame()
            if recorder is not None:
                recorder.write(frame)
            pace(runner.t_of(frame.stamp_ns))
            yield frame

    try:
        result = runner.run(frames(), max_s=max_s, stop_on_arrival=True, linger_s=0.0)
    finally:
        if recorder is not None:
            recorder.__exit__(None, None, None)
        backend.close()
    if log is not None:
        log.close()
    return result


def with_stamp(cmds: Sequence[Command], stamp_ns: int) -> list[Command]:
    """Commands restamped to ``stamp_ns``."""
    return [replace(c, stamp_ns=stamp_ns) for c in cmds]


def write_json_line(obj: Any) -> None:
    """One JSON line on stdout."""
    sys.stdout.write(json.dumps(obj) + "\n")
