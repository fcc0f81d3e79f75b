"""An interactive trainer session: simulator + engine + speech + log, advanced by wall time.

Shared by the Textual app and the plain line mode. Simulated time follows a clock (monotonic
wall time by default, injectable for tests); key presses and typed or spoken phrases become
commands at the current time. Everything said goes through the speech queue and reaches
``on_line`` when it starts, which the app's transcript and the plain console print.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from isana.commands._session import DEMO_SCENE, load_map_or_demo
from isana.errors import IsanaError
from isana.io.log import SessionLogWriter
from isana.mapping.model import SemanticMap
from isana.mapping.places import PlaceRef, resolve_place
from isana.pipeline import Engine, EngineSettings, EngineState
from isana.runner import WALK_ACTIONS, SessionRunner, SpeechSink
from isana.types import Announcement, Command, Priority

__all__ = ["DEFAULT_START", "FieldSession", "LiveSession", "SessionOptions", "TrainerSession",
           "TranscriptLine", "TranscriptVoice"]

DEFAULT_START = "Lobby"
#: trainer keys that ride the elevator or stairs the trainee stands at: +1 up a floor, -1 down
RIDE_KEYS = {"pageup": +1, "pagedown": -1}
#: at most this much simulated time is caught up in one advance (a stalled UI does not stall speech)
MAX_CATCH_UP_S = 1.0


@dataclass(frozen=True, slots=True)
class TranscriptLine:
    """One line of the transcript: what was said (or shown) and when."""

    t_s: float
    text: str
    priority: str


@dataclass(frozen=True, slots=True)
class SessionOptions:
    """What the user chose on the command line."""

    map_path: str | None = None
    from_place: str | None = None
    to_place: str | None = None
    scene_path: str | None = None
    speech: str | None = None
    log_path: str | None = None
    no_log: bool = False


class TranscriptVoice:
    """A voice that speaks nothing and takes no time: for users whose screen reader reads the
    transcript (``--no-speech``) and as the fallback when audio fails. Lines are never held back
    behind phantom durations."""

    name = "transcript"

    def __init__(self) -> None:
        self.said: list[str] = []

    def duration_s(self, text: str) -> float:
        """A transcript line is complete at once."""
        return 0.0

    def say(self, text: str) -> None:
        """Remember the line (the transcript itself is kept by the session)."""
        self.said.append(text)
        del self.said[:-100]

    def stop(self) -> None:
        """Nothing to cut."""

    def is_speaking(self) -> bool:
        """Never speaking."""
        return False

    def close(self) -> None:
        """Nothing to release."""


class _Session:
    """What the trainer and the field console share: engine, speech, log, transcript, input.

    Subclasses provide ``_frame()`` (one frame through the runner) and ``advance()``.
    """

    mode_name = "session"

    def _setup(self, options: SessionOptions, smap: SemanticMap | None, map_path: Path | None,
               *, backend: Any, on_line: Callable[[TranscriptLine], None] | None,
               clock: Callable[[], float], header: dict[str, Any], walker: Any = None,
               start_ns: int = 0) -> None:
        from isana.guidance.speech_queue import QueueSettings, SpeechQueue

        self._lock = threading.RLock()
        self.options = options
        self.on_line = on_line
        self.clock = clock
        self.smap = smap
        self.map_path = map_path
        self.backend = backend
        self.queue = SpeechQueue(backend, QueueSettings())
        self.transcript: list[TranscriptLine] = []
        self.speech = SpeechSink(self.queue, on_spoken=self._on_spoken, voice=backend)
        self._seen_starts: list[tuple[str, str]] = []
        self.log: SessionLogWriter | None = None
        if not options.no_log:
            from isana.io.log import default_log_path

            path = options.log_path or default_log_path(self.mode_name)
            self.log = SessionLogWriter(path, header)
        self.engine = Engine(smap, EngineSettings())
        self.runner = SessionRunner(self.engine, speech=self.speech, log=self.log, walker=walker,
                                    follow_route=False, connectors=smap, start_ns=start_ns)
        self._t0 = clock()
        self._last_speaking: Announcement | None = None
        self._log_lost_said = False

    # -- time ---------------------------------------------------------------------------
    def now_s(self) -> float:
        """Seconds since the session started, by the session's clock."""
        return self.clock() - self._t0

    def _frame(self) -> bool:
        raise NotImplementedError

    def _sim_t(self) -> float:
        return self.runner.t_of(self.state.stamp_ns)

    def _signature(self) -> tuple[object, ...]:
        s = self.state
        pose = (round(s.pose.x_m, 1), round(s.pose.y_m, 1), round(s.pose.yaw_rad, 2),
                s.pose.level) if s.pose else None
        haptic = (s.haptic.side, round(s.haptic.intensity, 1)) if s.haptic else None
        return (s.mode, pose, s.selection, s.page, s.destination, len(s.obstacles), haptic,
                len(self.transcript), s.arrived)

    def _after_speech(self) -> None:
        err = self.runner.log_error
        if err is not None and not self._log_lost_said:
            self._log_lost_said = True  # once; guidance goes on without the record
            self.notice(f"The session log stopped: {err}. Guidance goes on, but this session is "
                        "no longer recorded.", Priority.WARNING)
        speaking = self.queue.speaking
        if speaking is not None and speaking is not self._last_speaking:
            self._seen_starts.append((speaking.text, speaking.priority.label))
            self._add_line(speaking.text, speaking.priority)
        self._last_speaking = speaking

    def _on_spoken(self, text: str, rec: Any) -> None:
        """An utterance ended after being spoken: add it unless it was seen starting."""
        key = (text, rec.priority.label)
        if key in self._seen_starts:
            self._seen_starts.remove(key)
            return
        self._add_line(text, rec.priority)

    def _add_line(self, text: str, priority: Priority | str) -> None:
        label = priority.label if isinstance(priority, Priority) else str(priority)
        line = TranscriptLine(round(self._sim_t(), 2), text, label)
        self.transcript.append(line)
        if self.on_line is not None:
            self.on_line(line)

    # -- input --------------------------------------------------------------------------
    @property
    def state(self) -> EngineState:
        """The engine's latest snapshot."""
        return self.runner.state

    def _stamp_ns(self) -> int:
        return self.state.stamp_ns

    def press(self, key: str) -> bool:
        """A key of the SmartCane emulation; False when the key means nothing here."""
        from isana.guidance.cane import command_for_key

        with self._lock:
            cmd = command_for_key(key, self._stamp_ns())
            if cmd is None:
                return False
            self.submit(cmd)
            return True

    def say_phrase(self, text: str, *, source: str = "text") -> bool:
        """A typed or recognised phrase; False (and "I did not understand") when rejected."""
        from isana.intent import parse_intent

        with self._lock:
            names = [p.name for p in self.engine.destinations]
            intent = parse_intent(text, names)
            if intent is None:
                self.notice("I did not understand. Say help for the commands.")
                return False
            self.submit(Command(intent.action, source=source,  # type: ignore[arg-type]
                                stamp_ns=self._stamp_ns(), destination=intent.destination,
                                text=text))
            return True

    def submit(self, cmd: Command) -> None:
        """Run one command now."""
        with self._lock:
            self.runner.submit([cmd], self._stamp_ns())
            self._after_speech()

    def notice(self, text: str, priority: Priority = Priority.INFO) -> None:
        """Say something from the app itself (errors, confirmations) through the one path."""
        with self._lock:
            ann = Announcement(text, priority, stamp_ns=self._stamp_ns())
            self.speech.offer(ann, self._sim_t())
            self._after_speech()

    def mark_place(self, name: str) -> str:
        """Add a point of interest named ``name`` where the user stands, saved to the map."""
        from isana.io.mapfile import save_map
        from isana.mapping.editor import add_poi

        with self._lock:
            pose = self.state.pose
            if pose is None:
                raise IsanaError("position unknown; cannot mark a place yet")
            if self.smap is None:
                raise IsanaError("no map is loaded; open one with --map to mark places")
            self.smap = add_poi(self.smap, name, pose.x_m, pose.y_m, pose.level)
            if self.options.map_path is not None and self.map_path is not None:
                save_map(self.smap, self.map_path)
                where = str(self.map_path)
            else:
                where = "this session (the demo building is not changed on disk)"
            self.engine.replace_map(self.smap)
            self.notice(f"Marked {name} here. Saved to {where}.")
            return where

    def record_control_point(self, place_text: str, csv_path: str | Path) -> str:
        """Append a control point: the map point of ``place_text`` against the current odometry.

        For a sighted helper aligning a new building (the paper's section 4.3): stand at a
        place the map knows ("room 601's door"), press the key, name the place.
        """
        from isana.io.control_points import record_control_point

        with self._lock:
            pose = self.raw_pose()
            if pose is None:
                raise IsanaError("no odometry pose yet; wait for the source to deliver one")
            if self.smap is None:
                raise IsanaError("no map is loaded; open one with --map to record control points")
            record_control_point(csv_path, pose, self.smap, place_text)
            self.notice(f"Control point recorded at {place_text}, in {csv_path}.")
            return str(csv_path)

    def raw_pose(self) -> Any:
        """The pose as the source gives it (before any alignment)."""
        return self.state.pose

    def close(self) -> None:
        """End the session: speak what is left, close the log and the voice."""
        with self._lock:
            self.speech.flush(self._sim_t())
            if self.log is not None:
                self.log.close()
            close = getattr(self.backend, "close", None)
            if close is not None:
                close()


class TrainerSession(_Session):
    """The trainee in a simulated building; thread-safe entry points hold one lock."""

    mode_name = "trainer"
    is_field = False

    def __init__(self, options: SessionOptions, *, backend: Any,
                 on_line: Callable[[TranscriptLine], None] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        from isana.io.sources.scene_file import load_scene
        from isana.io.sources.simulator import SimulatorSource
        from isana.sim.scene import Scene
        from isana.sim.settings import SimSettings
        from isana.sim.walker import Walker

        smap, map_path = load_map_or_demo(options.map_path)
        self.start: PlaceRef = resolve_place(smap, options.from_place or _default_start(smap))
        if options.scene_path:
            scene = load_scene(options.scene_path)
        elif options.map_path is None and DEMO_SCENE.exists():
            scene = load_scene(DEMO_SCENE)
        else:
            scene = Scene(())
        self.sim_settings = SimSettings()
        self.walker = Walker(smap.level(self.start.level), self.start.x_m, self.start.y_m, 0.0,
                             step_m=self.sim_settings.step_m, turn_deg=self.sim_settings.turn_deg,
                             speed_mps=self.sim_settings.walk_speed_mps,
                             radius_m=self.sim_settings.walker_radius_m)
        self.source = SimulatorSource(smap, scene, self.walker, self.sim_settings)
        header = {"map": str(map_path), "source": "sim", "from": self.start.name, "mode": "trainer"}
        self._setup(options, smap, map_path, backend=backend, on_line=on_line, clock=clock,
                    header=header, walker=self.walker)
        with self._lock:
            self._frame()  # the first frame: the pose is known at once, so `w` works
            if options.to_place:
                self.submit(Command("navigate", source="script", destination=options.to_place))

    def _frame(self) -> bool:
        frame = self.source.next_frame()
        self.runner.step_frame(frame)
        self._after_speech()
        return True

    def advance(self) -> bool:
        """Bring simulated time up to the clock; True when something a screen shows changed."""
        with self._lock:
            before = self._signature()
            target = self.now_s()
            caught = 0.0
            period = self.sim_settings.pose_period_s
            while self._sim_t() + period <= target and caught < MAX_CATCH_UP_S:
                self._frame()
                caught += period
            self.speech.advance(max(self._sim_t(), target))
            self._after_speech()
            return self._signature() != before

    def press(self, key: str) -> bool:
        """A key of the SmartCane emulation or the trainer; False when the key means nothing."""
        with self._lock:
            if key in RIDE_KEYS:
                return self._ride(RIDE_KEYS[key])
            return super().press(key)

    def submit(self, cmd: Command) -> None:
        """Run one command now; walking keys move the walker and take one frame at once."""
        with self._lock:
            super().submit(cmd)
            if cmd.action in WALK_ACTIONS:
                self._frame()

    def _ride(self, direction: int) -> bool:
        assert self.smap is not None
        levels = sorted(self.smap.level_numbers)
        here = self.walker.level
        idx = levels.index(here) + direction
        if not 0 <= idx < len(levels):
            self.notice("There is no floor that way.")
            return False
        if not self.runner.ride_connector(levels[idx]):
            self.notice("No elevator or stairs here. Walk to one first.")
            return False
        self._frame()
        self.notice(f"You are on level {levels[idx]}.")
        return True


class FieldSession(_Session):
    """The field console: a recorded bag (or a live source) through the same engine and screens.

    Replays follow the clock at ``speed`` × real time; ``pause``, ``step`` and ``set_speed``
    are the replay controls. Keys that walk do nothing here (the camera moves by itself).
    """

    mode_name = "field"
    is_field = True

    def __init__(self, options: SessionOptions, source_path: str, *, backend: Any,
                 on_line: Callable[[TranscriptLine], None] | None = None,
                 clock: Callable[[], float] = time.monotonic, speed: float = 1.0) -> None:
        from isana.io.bags import open_bag_source

        smap, map_path = _optional_map(options)
        self.source = open_bag_source(source_path)
        self.alignment = _saved_alignment(smap)
        self._frames = iter(self.source)
        first = next(self._frames, None)
        if first is None:
            raise IsanaError(f"{source_path}: the bag gave no usable frames")
        header = {"map": str(map_path) if map_path else None, "source": f"bag:{source_path}",
                  "mode": "field", "source_description": self.source.describe()}
        self._setup(options, smap, map_path, backend=backend, on_line=on_line, clock=clock,
                    header=header, start_ns=first.stamp_ns)
        self.speed = speed
        self.paused = False
        self.finished = False
        self._bag_t = 0.0  # bag seconds played
        self._last_clock = clock()
        self._raw_pose: Any = None
        self._pending: Any = first
        with self._lock:
            self._frame()
            if options.to_place:
                self.submit(Command("navigate", source="script", destination=options.to_place))

    def _next(self) -> Any:
        if self._pending is not None:
            frame, self._pending = self._pending, None
            return frame
        return next(self._frames, None)

    def _frame(self) -> bool:
        from isana.types import Frame

        frame = self._next()
        if frame is None:
            self._no_frame()
            return False
        if frame.pose is not None:
            self._raw_pose = frame.pose
            if self.alignment is not None:
                frame = Frame(frame.stamp_ns, frame.depth, self.alignment.apply_pose(frame.pose),
                              frame.battery_fraction)
        self.runner.step_frame(frame)
        self._after_speech()
        return True

    def _no_frame(self) -> None:
        """The recording is over: say so once."""
        if not self.finished:
            self.finished = True
            self.notice("End of the recording.")

    def raw_pose(self) -> Any:
        """The odometry pose as recorded (control points pair it with a map point)."""
        return self._raw_pose

    def advance(self) -> bool:
        """Play the bag up to the clock × speed (nothing while paused)."""
        with self._lock:
            before = self._signature()
            now = self.clock()
            elapsed, self._last_clock = now - self._last_clock, now
            if not self.paused and not self.finished:
                self._bag_t += min(elapsed, MAX_CATCH_UP_S) * self.speed
                while not self.finished and self._sim_t() < self._bag_t:
                    if not self._frame():
                        break
            self.speech.advance(self._sim_t())
            self._after_speech()
            return self._signature() != before

    def pause(self) -> bool:
        """Pause or resume; returns whether it is now paused."""
        with self._lock:
            self.paused = not self.paused
            self.notice("Paused." if self.paused else f"Playing at {self.speed:g} times.")
            return self.paused

    def step(self) -> None:
        """One frame forward (pauses first)."""
        with self._lock:
            self.paused = True
            if self._frame():
                self._bag_t = self._sim_t()

    def close(self) -> None:
        """End the session and close the bag."""
        try:
            super().close()
        finally:
            self.source.close()

    def set_speed(self, factor: float) -> None:
        """Replay speed as a factor of real time (0.25 to 16)."""
        with self._lock:
            self.speed = min(16.0, max(0.25, factor))
            self.notice(f"Speed {self.speed:g} times.")


class LiveSession(FieldSession):
    """The field console on a live source (camera, growing MCAP, bridge): frames as they come.

    A daemon thread reads the source into a small queue so the app never blocks on the
    camera; no frame for ``lost_after_s`` seconds says "Camera lost" once (and "Camera back"
    when frames return). Pause, step and speed do not apply to a live stream.
    """

    mode_name = "live"

    def __init__(self, options: SessionOptions, spec: str, *, backend: Any,
                 on_line: Callable[[TranscriptLine], None] | None = None,
                 clock: Callable[[], float] = time.monotonic, lost_after_s: float = 1.0,
                 first_frame_s: float = 10.0) -> None:
        import queue

        from isana.io.sources.live import open_live_source

        smap, map_path = _optional_map(options)
        self.source = open_live_source(spec)  # BackendUnavailable says what to install
        self.alignment = _saved_alignment(smap)
        self._queue: queue.Queue[Any] = queue.Queue(maxsize=30)
        self._stop_reading = threading.Event()
        self._reader = threading.Thread(target=self._read, name="isana-live-reader", daemon=True)
        self._reader.start()
        try:
            first = self._queue.get(timeout=first_frame_s)
        except queue.Empty:
            self._stop_reading.set()
            self.source.close()
            raise IsanaError(f"{spec}: no frame within {first_frame_s:g} s; check that the camera "
                             "or stream is running") from None
        if isinstance(first, BaseException):
            raise first
        header = {"map": str(map_path) if map_path else None, "source": spec, "mode": "live",
                  "source_description": self.source.describe()}
        self._setup(options, smap, map_path, backend=backend, on_line=on_line, clock=clock,
                    header=header, start_ns=first.stamp_ns)
        self.speed = 1.0
        self.paused = False
        self.finished = False
        self._raw_pose = None
        self._pending = first
        self._frames = iter(())
        self.lost_after_s = lost_after_s
        self._last_frame_clock = clock()
        self._lost = False
        with self._lock:
            self._frame()

    def _read(self) -> None:
        import queue

        try:
            for frame in self.source:
                while not self._stop_reading.is_set():
                    try:
                        self._queue.put(frame, timeout=0.2)
                        break
                    except queue.Full:  # the app is behind: drop the oldest, keep the newest
                        with contextlib.suppress(queue.Empty):
                            self._queue.get_nowait()
                if self._stop_reading.is_set():
                    return
        except (IsanaError, OSError, ValueError, RuntimeError) as err:
            self._queue.put(err)  # handed to the app's thread and said aloud, never lost

    def _next(self) -> Any:
        import queue

        if self._pending is not None:
            frame, self._pending = self._pending, None
            return frame
        try:
            item = self._queue.get_nowait()
        except queue.Empty:
            return None
        if isinstance(item, BaseException):
            self.finished = True
            self.notice(f"The live source stopped: {item}")
            return None
        return item

    def advance(self) -> bool:
        """Take every frame that arrived; say "Camera lost" after a second without one."""
        with self._lock:
            before = self._signature()
            got = False
            while self._frame_if_any():
                got = True
            now = self.clock()
            if got:
                self._last_frame_clock = now
                if self._lost:
                    self._lost = False
                    self.notice("Camera back.")
            elif not self._lost and now - self._last_frame_clock > self.lost_after_s:
                self._lost = True
                self.runner.state, events = self.engine.sensor_lost(self.state, self.state.stamp_ns)
                self.runner.handle(events)
            self.speech.advance(self._sim_t())
            self._after_speech()
            return self._signature() != before

    def _frame_if_any(self) -> bool:
        frame_before = self.state.frames
        self._frame()
        return self.state.frames != frame_before

    def _no_frame(self) -> None:
        """Nothing new from the stream yet: silence is judged by :meth:`advance`."""

    def pause(self) -> bool:
        """A live stream cannot be paused."""
        self.notice("A live stream cannot be paused.")
        return False

    def step(self) -> None:
        """A live stream cannot be stepped."""
        self.notice("A live stream cannot be stepped.")

    def set_speed(self, factor: float) -> None:
        """A live stream plays in real time."""
        self.notice("A live stream plays in real time.")

    def close(self) -> None:
        """Stop reading and close the source."""
        self._stop_reading.set()
        _Session.close(self)
        self.source.close()


def _optional_map(options: SessionOptions) -> tuple[SemanticMap | None, Path | None]:
    """The map the field console was given (it also runs without one: poses and obstacles)."""
    if options.map_path is None:
        return None, None
    return load_map_or_demo(options.map_path)


def _saved_alignment(smap: SemanticMap | None) -> Any:
    from isana.commands._session import _alignment_from_meta

    return _alignment_from_meta(smap) if smap is not None else None


def _default_start(smap: SemanticMap) -> str:
    from isana.mapping.places import destinations

    names = [p.name for p in destinations(smap)]
    for name in names:
        if name.lower() == DEFAULT_START.lower():
            return name
    if not names:
        raise IsanaError("the map has no named places to start from; give --from x,y")
    return names[0]
