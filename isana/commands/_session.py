"""Building and running sessions for ``isana demo``, ``isana sim`` and ``isana replay``.

Imported lazily by those commands (it pulls in numpy and the engine).
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from isana.errors import InputFileError, SensorLost, UsageError
from isana.io.log import SessionLogWriter
from isana.mapping.model import SemanticMap
from isana.pipeline import Engine, EngineSettings
from isana.resources import DEMO_DIR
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

#: a keyed walk runs this long after its last key unless it arrives first
KEYS_LINGER_S = 20.0
DEMO_MAP = DEMO_DIR / "building.json"
DEMO_SCENE = DEMO_DIR / "scene.json"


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


def sim_settings_for(depth_size: tuple[int, int]) -> Any:
    """Simulator settings with the depth image scaled to ``depth_size`` (same field of view)."""
    from dataclasses import replace as dc_replace

    from isana.sim.settings import SimSettings

    base = SimSettings()
    width, height = depth_size
    if (width, height) == (base.width_px, base.height_px):
        return base
    if not (8 <= width <= 4096 and 8 <= height <= 4096):
        raise UsageError(f"depth size {width}x{height}: each side must be 8 to 4096 pixels")
    sx, sy = width / base.width_px, height / base.height_px
    return dc_replace(base, width_px=width, height_px=height, fx=base.fx * sx, fy=base.fy * sy,
                      cx=(base.cx + 0.5) * sx - 0.5, cy=(base.cy + 0.5) * sy - 0.5)


def open_speech(name: str | None, *, on_spoken: Callable[[str, Any], None] | None = None,
                verbosity: int = 1) -> tuple[SpeechSink, Any]:
    """A speech sink on the named backend (``silent`` for headless runs)."""
    from isana.guidance.speech_queue import QueueSettings, SpeechQueue
    from isana.hmi.tts import open_backend

    backend = open_backend(name or "silent")
    queue = SpeechQueue(backend, QueueSettings(verbosity=verbosity))
    return SpeechSink(queue, on_spoken=on_spoken, voice=backend), backend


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
                    max_s: float = 900.0, speech: str | None = None,
                    record_depth: str = "raw", record_compression: str = "none",
                    depth_size: tuple[int, int] = (640, 480)) -> RunResult:
    """A simulated walk: the walker follows the guidance (or the keys) from one place to another."""
    from isana.io.sources.scene_file import load_scene
    from isana.io.sources.simulator import SimulatorSource
    from isana.mapping.places import resolve_place
    from isana.sim.scene import Scene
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
    settings = sim_settings_for(depth_size)
    walker = Walker(smap.level(start.level), start.x_m, start.y_m, 0.0,
                    step_m=settings.step_m, turn_deg=settings.turn_deg,
                    speed_mps=settings.walk_speed_mps, radius_m=settings.walker_radius_m)
    source = SimulatorSource(smap, scene, walker, settings)
    header = {"map": str(mpath), "source": source_name, "from": start.name,
              "to": goal.name if goal else None, "speed": speed or "max",
              "keys": str(keys_path) if keys_path else None,
              "scene": str(scene_path) if scene_path else (str(DEMO_SCENE) if map_path is None
                                                           and DEMO_SCENE.exists() else None)}
    pace = _pace(parse_speed(speed))  # bad flags are refused before the log is created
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
    if keys:
        max_s = min(max_s, keys[-1].t_s + KEYS_LINGER_S)
    recorder = None
    if record_path is not None:
        from isana.io.bags import BagRecorder

        recorder = BagRecorder(record_path, depth_format=record_depth, compression=record_compression)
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
            log.close()  # also when the run stopped on an error: what was logged stays readable
    return result


def _alignment_from_meta(smap: SemanticMap) -> Any:
    """The alignment saved in a map file (``isana align --save``), or None."""
    from isana.localization.align import Alignment

    data = smap.meta.get("alignment") if isinstance(smap.meta, dict) else None
    if not isinstance(data, dict):
        return None
    try:
        return Alignment.from_dict(data)
    except (TypeError, ValueError) as err:  # AlignmentError is a ValueError
        raise UsageError(f"the map's saved alignment is malformed ({err}); redo it with "
                         "'isana align CONTROL.csv --save MAP.json'") from None


class _Progress:
    """A one-line progress report on stderr, only when stderr is a terminal."""

    def __init__(self, total: int | None) -> None:
        self.total = total
        self.enabled = sys.stderr.isatty()
        self.last = -1.0

    def update(self, n: int, t_s: float) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self.last < 0.5:
            return
        self.last = now
        share = f" {100 * n / self.total:5.1f}%" if self.total else ""
        sys.stderr.write(f"\rreplay: {n} frames, {t_s:7.1f} s of bag time{share}")
        sys.stderr.flush()

    def done(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


def run_replay_session(*, bag_path: str | Path, map_path: str | Path | None,
                       align_path: str | Path | None, to_place: str | None,
                       depth_topic: str | None, pose_topic: str | None,
                       pose_frames: str | None, speed: str | None, log_path: str | Path | None,
                       echo: bool, watchdog_s: float = 1.0) -> RunResult:
    """Replay a bag through the engine; bag time drives everything."""
    from isana.io.bags import open_bag_source

    smap: SemanticMap | None = None
    mpath: Path | None = None
    if map_path is not None:
        smap, mpath = load_map_or_demo(map_path)
    alignment = None
    if align_path is not None:
        from isana.io.control_points import alignment_from_csv

        alignment = alignment_from_csv(align_path)
        for warning in alignment.warnings:
            print(f"isana replay: {align_path}: {warning}", file=sys.stderr)
    elif smap is not None:
        alignment = _alignment_from_meta(smap)
    if to_place is not None and smap is None:
        raise UsageError("--to needs --map: a destination is a place on a map")
    factor = parse_speed(speed)
    source = open_bag_source(bag_path, depth_topic=depth_topic, pose_topic=pose_topic,
                             pose_frames=pose_frames)
    print(f"isana replay: {source.describe()}", file=sys.stderr)
    frames = iter(source)
    try:
        first = next(frames, None)
        if first is None:
            raise UsageError(f"{bag_path}: the bag gave no usable frames "
                             f"({source.stats.as_dict()})")
        start_ns = first.stamp_ns
        header = {"map": str(mpath) if mpath else None, "source": f"bag:{bag_path}",
                  "align": str(align_path) if align_path else None, "to": to_place,
                  "speed": speed or "max", "source_description": source.describe()}
        speech_sink, backend = open_speech("silent", on_spoken=_echo if echo else None)
        log = open_log(log_path, header)
        settings = EngineSettings(perceive=True)
        engine = Engine(smap, settings) if smap is not None else Engine.pose_only(settings)
        runner = SessionRunner(engine, speech=speech_sink, log=log, start_ns=start_ns)
        pace = _pace(factor)
        progress = _Progress(getattr(source, "expected_frames", None))
        navigate_sent = to_place is None

        def aligned(stream: Iterator[Frame]) -> Iterator[Frame]:
            nonlocal navigate_sent
            n = 0
            for raw in stream:
                if raw.stamp_ns < runner.state.stamp_ns:
                    source.stats.skip("non-monotonic stamp", f"{raw.stamp_ns}")
                    continue
                frame = raw
                if alignment is not None and raw.pose is not None:
                    frame = Frame(raw.stamp_ns, raw.depth, alignment.apply_pose(raw.pose),
                                  raw.battery_fraction)
                if not navigate_sent and frame.pose is not None:
                    navigate_sent = True
                    runner.pending.insert(0, TimedCommand(
                        runner.t_of(frame.stamp_ns),
                        Command("navigate", source="script", destination=to_place)))
                n += 1
                pace(runner.t_of(frame.stamp_ns))
                progress.update(n, runner.t_of(frame.stamp_ns))
                yield frame

        def chain() -> Iterator[Frame]:
            yield first
            yield from frames

        from isana.io.sources.watchdog import FrameWatchdog

        # Paced replays stand in for a live camera: a source that goes quiet is "sensor lost"
        # within a second. At --speed max the frames come from a file as fast as it reads;
        # the watchdog's hand-over between threads would cost a tenth of the replay time.
        stream = aligned(chain())
        watched = FrameWatchdog(stream, timeout_s=watchdog_s, name=source.describe()) \
            if factor is not None else None
        try:
            result = runner.run(watched if watched is not None else stream, stop_on_arrival=False)
        except SensorLost:
            if log is not None:
                log.write("source_stats", runner.t_of(runner.state.stamp_ns),
                          **source.stats.as_dict())
                log.close()
            raise
        finally:
            if watched is not None:
                watched.close()
        progress.done()
        stats = source.stats.as_dict()
        if log is not None:
            log.write("source_stats", runner.t_of(runner.state.stamp_ns), **stats)
            log.close()
        backend.close()
        skipped = source.stats.frames_skipped
        if skipped:
            print(f"isana replay: skipped {skipped} frames ({stats})", file=sys.stderr)
        return result
    finally:
        source.close()
