"""An interactive trainer session: simulator + engine + speech + log, advanced by wall time.

Shared by the Textual app and the plain line mode. Simulated time follows a clock (monotonic
wall time by default, injectable for tests); key presses and typed or spoken phrases become
commands at the current time. Everything said goes through the speech queue and reaches
``on_line`` when it starts, which the app's transcript and the plain console print.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from isana.errors import IsanaError
from isana.mapping.places import PlaceRef
from isana.pipeline import EngineState
from isana.session import DEFAULT_START, Session, SessionSpec, build_session
from isana.types import WALK_ACTIONS, Action, Announcement, Command, Priority

__all__ = ["DEFAULT_START", "FieldSession", "SessionOptions", "TrainerSession",
           "TranscriptLine", "TranscriptVoice"]

#: trainer keys that ride the elevator or stairs the trainee stands at: +1 up a floor, -1 down
RIDE_KEYS = {"pageup": +1, "pagedown": -1}
RIDE_ACTIONS = {Action.RIDE_UP: +1, Action.RIDE_DOWN: -1}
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
    trainee: str | None = None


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

    def _adopt(self, options: SessionOptions, spec: SessionSpec, *, backend: Any,
               on_line: Callable[[TranscriptLine], None] | None,
               clock: Callable[[], float]) -> None:
        """Build the session (one builder for the CLI, the app and the tests) and keep its parts."""
        self._lock = threading.RLock()
        self.options = options
        self.on_line = on_line
        self.clock = clock
        if not options.no_log and spec.log_path is None:
            from dataclasses import replace

            from isana.io.log import default_log_path

            spec = replace(spec, log_path=default_log_path(self.mode_name))
        self.built: Session = build_session(spec, voice=backend)
        built = self.built
        self.smap = built.smap
        self.map_path = built.map_path
        self.queue = built.queue
        self.speech = built.speech
        self.speech.on_spoken = self._on_spoken
        self.log = built.log
        self.engine = built.engine
        self.runner = built.runner
        self.transcript: list[TranscriptLine] = []
        self._seen_starts: list[tuple[str, str]] = []
        self._t0 = clock()
        self._last_speaking: Announcement | None = None
        self._log_lost_said = False

    @property
    def backend(self) -> Any:
        """The voice the queue speaks through."""
        return self.built.voice

    @backend.setter
    def backend(self, voice: Any) -> None:
        self.set_voice(voice)

    def set_voice(self, voice: Any) -> Any:
        """Switch the speech backend for real (Settings ▸ Speech): the queue and the volume
        keys use ``voice`` from now on; returns the old voice for the caller to close."""
        with self._lock:
            return self.built.set_voice(voice)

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
            self.built.close()


class TrainerSession(_Session):
    """The trainee in a simulated building; thread-safe entry points hold one lock."""

    mode_name = "trainer"
    is_field = False

    def __init__(self, options: SessionOptions, *, backend: Any,
                 on_line: Callable[[TranscriptLine], None] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        spec = SessionSpec(source="sim", map_path=options.map_path, from_place=options.from_place,
                           scene_path=options.scene_path, log_path=options.log_path,
                           trainee=options.trainee, header=(("mode", "trainer"),))
        self._adopt(options, spec, backend=backend, on_line=on_line, clock=clock)
        assert self.built.start is not None and self.built.walker is not None
        assert self.built.sim_settings is not None
        self.start: PlaceRef = self.built.start
        self.walker = self.built.walker
        self.sim_settings = self.built.sim_settings
        self.source = self.built.source
        with self._lock:
            self._frame()  # the first frame: the pose is known at once, so `w` works
            if options.to_place:
                self.submit(Command(Action.NAVIGATE, source="script", destination=options.to_place))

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
        """Run one command now; walking keys move the walker and take one frame at once; a
        spoken ride ("go upstairs") rides the connector as Page Up / Page Down do."""
        with self._lock:
            if cmd.action in RIDE_ACTIONS:
                self._ride(RIDE_ACTIONS[cmd.action])
                return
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
        spec = SessionSpec(source="bag", map_path=options.map_path, source_path=source_path,
                           log_path=options.log_path, trainee=options.trainee,
                           header=(("mode", "field"),))
        self._adopt(options, spec, backend=backend, on_line=on_line, clock=clock)
        self.source = self.built.source
        self.alignment = self.built.alignment
        assert self.built.recorded is not None
        self._frames = self.built.recorded
        first = self.built.first_frame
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
                self.submit(Command(Action.NAVIGATE, source="script", destination=options.to_place))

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

    def set_speed(self, factor: float) -> None:
        """Replay speed as a factor of real time (0.25 to 16)."""
        with self._lock:
            self.speed = min(16.0, max(0.25, factor))
            self.notice(f"Speed {self.speed:g} times.")


def __getattr__(name: str) -> Any:
    """``LiveSession`` lives in :mod:`isana_tui.live_session` (imported on first use)."""
    if name == "LiveSession":
        from isana_tui.live_session import LiveSession

        return LiveSession
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
