"""One session builder: map, scene, walker, source, alignment, speech, log, engine and runner.

``build_session(spec, *, voice=None, log=None)`` is used by ``isana demo``, ``isana sim`` and
``isana replay``, by the app and the plain mode (``isana_tui/session.py`` paces wall-clock
time around it) and by the tests, which inject a voice or a log instead of monkeypatching.
Nothing here reads a clock; ``open_*`` calls touch files and devices only while building.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from isana.errors import IsanaError, UsageError
from isana.pipeline import Engine, EngineSettings
from isana.records import SessionHeader
from isana.resources import DEMO_DIR
from isana.runner import RunResult, SessionRunner, SpeechSink, TimedCommand
from isana.types import Action, Command, Frame

if TYPE_CHECKING:
    from isana.guidance.speech_queue import SpeechQueue
    from isana.io.log import SessionLogWriter
    from isana.localization.align import Alignment
    from isana.mapping.model import SemanticMap
    from isana.mapping.places import PlaceRef
    from isana.sim.settings import SimSettings
    from isana.sim.walker import Walker

__all__ = [
    "DEFAULT_START",
    "KEYS_LINGER_S",
    "DEMO_MAP",
    "DEMO_SCENE",
    "Session",
    "SessionSpec",
    "build_session",
    "open_log",
    "open_speech",
    "run_walk",
    "load_map_or_demo",
    "parse_speed",
    "saved_alignment",
    "sim_settings_for",
]

#: a keyed walk runs this long after its last key unless it arrives first
KEYS_LINGER_S = 20.0
DEMO_MAP = DEMO_DIR / "building.json"
DEMO_SCENE = DEMO_DIR / "scene.json"
#: where a simulated session starts without --from (else the first destination)
DEFAULT_START = "Lobby"
SourceKind = Literal["sim", "bag", "live"]


@dataclass(frozen=True, slots=True)
class SessionSpec:
    """What a session is made of, as the user chose it (command line, app, test)."""

    source: SourceKind = "sim"
    #: a built map, or None: the demo building for a simulation, no map for a bag or live source
    map_path: str | Path | None = None
    #: the bag (``bag``) or the live source spec (``live``)
    source_path: str | None = None
    from_place: str | None = None
    to_place: str | None = None
    keys: tuple[TimedCommand, ...] = ()
    scene_path: str | Path | None = None
    #: speech backend name (``silent`` when None and no voice is injected)
    speech: str | None = None
    log_path: str | Path | None = None
    trainee: str | None = None
    settings: EngineSettings = field(default_factory=EngineSettings)
    #: the simulated walker follows the route itself (headless ``sim`` without keys)
    follow_route: bool = False
    #: extra header fields (``speed``, ``mode``, ``keys``, ...), written after the standard ones
    header: tuple[tuple[str, object], ...] = ()
    #: the header's ``source`` for a simulation (``sim`` or ``demo``)
    source_name: str = "sim"
    align_path: str | Path | None = None
    depth_topic: str | None = None
    pose_topic: str | None = None
    pose_frames: str | None = None
    depth_size: tuple[int, int] = (640, 480)


@dataclass(eq=False)
class Session:
    """A built session: everything a run loop or an app needs, and one ``close``."""

    spec: SessionSpec
    smap: SemanticMap | None
    map_path: Path | None
    engine: Engine
    runner: SessionRunner
    queue: SpeechQueue
    speech: SpeechSink
    voice: Any
    log: SessionLogWriter | None
    header: SessionHeader
    source: Any
    walker: Walker | None = None
    start: PlaceRef | None = None
    alignment: Alignment | None = None
    sim_settings: SimSettings | None = None
    first_frame: Frame | None = None
    recorded: Iterator[Frame] | None = None

    def set_voice(self, voice: Any) -> Any:
        """Speak through ``voice`` from now on (the queue and the volume keys use it); returns
        the old voice for the caller to close."""
        old = self.queue.set_voice(voice)
        self.speech.voice = voice
        self.voice = voice
        return old

    def frames(self) -> Iterator[Frame]:
        """The source's frames in order (a bag's first frame first; alignment applied)."""
        if self.spec.source == "sim":
            while True:
                yield self.source.next_frame()
        if self.first_frame is not None:
            yield self.aligned(self.first_frame)
        for raw in self.recorded if self.recorded is not None else self.source:
            yield self.aligned(raw)

    def aligned(self, frame: Frame) -> Frame:
        """The frame with the saved or given alignment applied to its pose."""
        if self.alignment is None or frame.pose is None:
            return frame
        return Frame(frame.stamp_ns, frame.depth, self.alignment.apply_pose(frame.pose),
                     frame.battery_fraction)

    def run(self, frames: Iterable[Frame] | None = None, *, max_s: float | None = 900.0,
            stop_on_arrival: bool = True) -> RunResult:
        """Run the session's frames (or ``frames``) through the runner until arrival, the end
        of the input or ``max_s`` of session time; a keyed walk stops ``KEYS_LINGER_S`` after
        its last key. The caller closes the session."""
        if self.spec.keys and max_s is not None:
            max_s = min(max_s, self.spec.keys[-1].t_s + KEYS_LINGER_S)
        return self.runner.run(frames if frames is not None else self.frames(), max_s=max_s,
                               stop_on_arrival=stop_on_arrival)

    def close(self) -> None:
        """Speak what is left, then close the log, the voice and the source (each once)."""
        try:
            self.speech.flush(self.runner.t_of(self.runner.state.stamp_ns))
        finally:
            try:
                if self.log is not None:
                    self.log.close()
            finally:
                for thing in (self.voice, self.source if self.spec.source != "sim" else None):
                    close = getattr(thing, "close", None)
                    if close is not None:
                        close()


def run_walk(spec: SessionSpec, *, voice: Any = None, log: SessionLogWriter | None = None,
             max_s: float = 900.0) -> RunResult:
    """Build a session, run it headless at full speed, close it (tests and tools)."""
    session = build_session(spec, voice=voice, log=log)
    try:
        return session.run(max_s=max_s)
    finally:
        session.close()


def open_speech(name: str | None = None, *, verbosity: int = 1,
                voice: Any = None) -> tuple[SpeechSink, Any]:
    """A speech sink (queue and runner adapter) on ``voice`` or on the backend called ``name``
    (``silent`` by default), and that backend."""
    from isana.guidance.speech_queue import QueueSettings, SpeechQueue

    if voice is None:
        from isana.hmi.tts import open_backend

        voice = open_backend(name or "silent")
    return SpeechSink(SpeechQueue(voice, QueueSettings(verbosity=verbosity)), voice=voice), voice


def open_log(path: str | Path, header: SessionHeader | dict[str, Any]) -> SessionLogWriter:
    """The session log writer for ``path`` (0600, flushed line by line)."""
    from isana.io.log import SessionLogWriter

    return SessionLogWriter(path, header)


def load_map_or_demo(path: str | Path | None) -> tuple[SemanticMap, Path]:
    """The map at ``path`` or the embedded demo building, with its absolute path."""
    from isana.io.mapfile import load_map

    p = Path(path) if path else DEMO_MAP
    if not p.exists():
        if path is None:
            raise UsageError(f"{p}: the demo building is missing; reinstall isana")
        raise UsageError(f"{p}: no such map file; build one with 'isana map build PLAN.dxf -o MAP.json'")
    return load_map(p), p.absolute()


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


def sim_settings_for(depth_size: tuple[int, int]) -> SimSettings:
    """Simulator settings with the depth image scaled to ``depth_size`` (same field of view)."""
    from dataclasses import replace

    from isana.sim.settings import SimSettings

    base = SimSettings()
    width, height = depth_size
    if (width, height) == (base.width_px, base.height_px):
        return base
    if not (8 <= width <= 4096 and 8 <= height <= 4096):
        raise UsageError(f"depth size {width}x{height}: each side must be 8 to 4096 pixels")
    sx, sy = width / base.width_px, height / base.height_px
    return replace(base, width_px=width, height_px=height, fx=base.fx * sx, fy=base.fy * sy,
                   cx=(base.cx + 0.5) * sx - 0.5, cy=(base.cy + 0.5) * sy - 0.5)


def saved_alignment(smap: SemanticMap | None) -> Alignment | None:
    """The alignment saved in a map file (``isana align --save``), or None."""
    from isana.localization.align import Alignment

    data = smap.meta.get("alignment") if smap is not None and isinstance(smap.meta, dict) else None
    if not isinstance(data, dict):
        return None
    try:
        return Alignment.from_dict(data)
    except (TypeError, ValueError) as err:  # AlignmentError is a ValueError
        raise UsageError(f"the map's saved alignment is malformed ({err}); redo it with "
                         "'isana align CONTROL.csv --save MAP.json'") from None


def _default_start(smap: SemanticMap) -> str:
    from isana.mapping.places import destinations

    names = [p.name for p in destinations(smap)]
    for name in names:
        if name.lower() == DEFAULT_START.lower():
            return name
    if not names:
        raise IsanaError("the map has no named places to start from; give --from x,y")
    return names[0]


def build_session(spec: SessionSpec, *, voice: Any = None,
                  log: SessionLogWriter | None = None) -> Session:
    """Build everything ``spec`` names. ``voice``: a speech backend to use instead of opening
    ``spec.speech``; ``log``: a session log writer to use instead of opening ``spec.log_path``."""
    if spec.source == "sim":
        parts = _sim_parts(spec)
    elif spec.source in ("bag", "live"):
        parts = _recorded_parts(spec)
    else:
        raise UsageError(f"source {spec.source!r}: expected sim, bag or live")
    return _assemble(spec, parts, voice=voice, log=log)


@dataclass
class _Parts:
    smap: SemanticMap | None
    map_path: Path | None
    source: Any
    source_header: str
    fields: dict[str, object]
    walker: Walker | None = None
    start: PlaceRef | None = None
    alignment: Alignment | None = None
    sim_settings: SimSettings | None = None
    first_frame: Frame | None = None
    recorded: Iterator[Frame] | None = None
    commands: list[TimedCommand] = field(default_factory=list)


def _sim_parts(spec: SessionSpec) -> _Parts:
    from isana.io.sources.scene_file import load_scene
    from isana.io.sources.simulator import SimulatorSource
    from isana.mapping.places import resolve_place
    from isana.sim.scene import Scene
    from isana.sim.walker import Walker

    smap, mpath = load_map_or_demo(spec.map_path)
    start = resolve_place(smap, spec.from_place or _default_start(smap))
    goal = resolve_place(smap, spec.to_place) if spec.to_place else None
    scene_path = spec.scene_path or (DEMO_SCENE if spec.map_path is None and DEMO_SCENE.exists()
                                     else None)
    scene = load_scene(scene_path) if scene_path is not None else Scene(())
    settings = sim_settings_for(spec.depth_size)
    walker = Walker(smap.level(start.level), start.x_m, start.y_m, 0.0, step_m=settings.step_m,
                    turn_deg=settings.turn_deg, speed_mps=settings.walk_speed_mps,
                    radius_m=settings.walker_radius_m)
    commands = [TimedCommand(0.0, Command(Action.NAVIGATE, source="script", destination=goal.name))
                ] if goal is not None else []
    fields: dict[str, object] = {"from": start.name}
    if spec.follow_route or spec.keys:  # the headless walk's header (CONTRACT: sim)
        fields.update({"to": goal.name if goal else None,
                       "scene": str(scene_path) if scene_path is not None else None})
    return _Parts(smap, mpath, SimulatorSource(smap, scene, walker, settings), spec.source_name,
                  fields, walker=walker, start=start, sim_settings=settings,
                  commands=commands + list(spec.keys))


def _recorded_parts(spec: SessionSpec) -> _Parts:
    smap, mpath = load_map_or_demo(spec.map_path) if spec.map_path is not None else (None, None)
    if spec.to_place is not None and smap is None:
        raise UsageError("--to needs --map: a destination is a place on a map")
    alignment = saved_alignment(smap)
    if spec.align_path is not None:
        from isana.io.control_points import alignment_from_csv

        alignment = alignment_from_csv(spec.align_path)
    if spec.source_path is None:
        raise UsageError(f"a {spec.source} session needs a source")
    if spec.source == "live":
        from isana.io.sources.live import open_live_source

        source = open_live_source(spec.source_path)  # BackendUnavailable says what to install
        return _Parts(smap, mpath, source, spec.source_path,
                      {"source_description": source.describe()}, alignment=alignment)
    from isana.io.bags import open_bag_source

    source = open_bag_source(spec.source_path, depth_topic=spec.depth_topic,
                             pose_topic=spec.pose_topic, pose_frames=spec.pose_frames)
    recorded = iter(source)
    try:
        first = next(recorded, None)
        if first is None:
            raise UsageError(f"{spec.source_path}: the bag gave no usable frames "
                             f"({source.stats.as_dict()})")
    except BaseException:
        source.close()
        raise
    fields: dict[str, object] = {"align": str(spec.align_path) if spec.align_path else None,
                                 "to": spec.to_place, "source_description": source.describe()}
    return _Parts(smap, mpath, source, f"bag:{spec.source_path}", fields, alignment=alignment,
                  first_frame=first, recorded=recorded)


def _assemble(spec: SessionSpec, parts: _Parts, *, voice: Any,
              log: SessionLogWriter | None) -> Session:
    header = SessionHeader(map=str(parts.map_path) if parts.map_path else None,
                           source=parts.source_header, trainee=spec.trainee,
                           fields={**parts.fields, **dict(spec.header)})
    opened_voice = voice is None
    sink, voice = open_speech(spec.speech, verbosity=spec.settings.verbosity, voice=voice)
    queue = sink.queue
    try:
        if log is None and spec.log_path is not None:
            log = open_log(spec.log_path, header)
    except BaseException:
        if opened_voice:
            voice.close()
        raise
    engine = Engine(parts.smap, spec.settings)
    start_ns = parts.first_frame.stamp_ns if parts.first_frame is not None else 0
    runner = SessionRunner(engine, speech=sink, log=log, start_ns=start_ns, walker=parts.walker,
                           follow_route=spec.follow_route, commands=parts.commands,
                           connectors=parts.smap)
    return Session(spec, parts.smap, parts.map_path, engine, runner, queue, sink, voice, log, header,
                   parts.source, walker=parts.walker, start=parts.start, alignment=parts.alignment,
                   sim_settings=parts.sim_settings, first_frame=parts.first_frame,
                   recorded=parts.recorded)
