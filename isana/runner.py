"""The deterministic run loop: a source feeds the engine, events go to the sinks.

Sinks: the speech queue (with its backend), the session log and an optional console callback
that receives each spoken line. Time is the frames' ``stamp_ns``; a headless run at maximum
speed therefore gives the same log every time (apart from the header's wall-clock fields).

For the simulator the loop also closes the loop *through the world*: after each step the
walker is steered by due key presses or, without keys, by following the route in force.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, assert_never

from isana.errors import IsanaError, LogWriteError
from isana.pipeline import Engine, EngineState
from isana.records import (
    AlertRecord,
    AnnounceRecord,
    ArrivedRecord,
    ChangeVolume,
    CommandRecord,
    Event,
    LogRecord,
    PlaceRecord,
    PoseRecord,
    Repeat,
    RouteRecord,
    Say,
    SetVerbosity,
    TracksRecord,
)
from isana.types import NS_PER_S, WALK_ACTIONS, Action, Announcement, Command, Frame, Route, s_from_ns

#: how close (metres) the walker must be to a connector to ride it
CONNECTOR_REACH_M = 1.5
#: the guided walker moves on to the next route vertex this close to the current one
VERTEX_REACH_M = 0.25

__all__ = ["WALK_ACTIONS", "RunResult", "SessionRunner", "SpeechSink", "TimedCommand"]



@dataclass(frozen=True, slots=True)
class TimedCommand:
    """A command due at ``t_s`` seconds after the session start."""

    t_s: float
    command: Command


@dataclass(slots=True)
class RunResult:
    """How a run ended."""

    arrived: bool
    frames: int
    duration_s: float
    utterances: int
    stopped_because: str
    counts: dict[str, int] = field(default_factory=dict)


class SpeechSink:
    """Adapter from announcements to :class:`isana.guidance.speech_queue.SpeechQueue`.

    ``on_record`` receives every ended utterance (for the log), ``on_spoken`` the text of every
    utterance that started (for the console / transcript).
    """

    def __init__(self, queue: Any, *, on_record: Callable[[Any], None] | None = None,
                 on_spoken: Callable[[str, Any], None] | None = None, voice: Any = None) -> None:
        self.queue = queue
        #: the backend the queue speaks through (its profile carries the volume)
        self.voice = voice
        self.on_record = on_record
        self.on_spoken = on_spoken
        self.ended = 0
        self.now_s = 0.0

    def _clock(self, now_s: float) -> float:
        """The queue's clock never goes back (an interactive app may run speech on wall time
        slightly ahead of the simulated world)."""
        self.now_s = max(self.now_s, now_s)
        return self.now_s

    def offer(self, ann: Announcement, now_s: float, *, start: bool = True) -> None:
        """Queue an announcement at ``now_s``. ``start=False``: more of the same step follow;
        the next :meth:`advance` starts the best of them, so a real voice is never handed one
        only to be cut by the next of the same instant."""
        now_s = self._clock(now_s)
        self.queue.offer(ann, now_s, start=start)
        if start:
            self._drain(now_s)
        else:
            for rec in self.queue.take_records():
                self._emit(rec)

    def advance(self, now_s: float) -> None:
        """Let the queue run up to ``now_s``."""
        self._drain(self._clock(now_s))

    def repeat(self, now_s: float) -> None:
        """Re-speak the last guidance."""
        now_s = self._clock(now_s)
        self.queue.repeat_last_guidance(now_s)
        self._drain(now_s)

    def set_verbosity(self, level: int) -> int:
        """The queue's verbosity (what unsolicited talk is said at all); returns the level set."""
        return int(self.queue.set_verbosity(level))

    def change_volume(self, change: int) -> float | None:
        """"Louder" (+1) / "quieter" (-1): the voice's profile a step louder or quieter, from
        the next utterance on; returns the new volume (None when the voice has no volume)."""
        from isana.hmi.tts.profile import VoiceProfile

        apply = getattr(self.voice, "apply_profile", None)
        if apply is None:
            return None
        profile = getattr(self.voice, "profile", None)
        if not isinstance(profile, VoiceProfile):
            profile = VoiceProfile()
        profile = profile.louder() if change > 0 else profile.quieter()
        apply(profile)
        return profile.volume

    def flush(self, now_s: float) -> float:
        """Speak what is left (a simulated voice finishes it, a real one is cut off at once);
        returns the time the last utterance ended."""
        now_s = self._clock(now_s)
        end_s = now_s
        try:
            records = self.queue.drain(now_s)
        except RuntimeError:  # a real voice: durations unknown, end what is left now
            records = []
        records += self.queue.flush(max([now_s] + [r.end_t for r in records if r.end_t is not None]))
        for rec in records:
            end_s = max(end_s, rec.end_t if rec.end_t is not None else now_s)
            self._emit(rec)
        self.now_s = max(self.now_s, end_s)  # the queue's clock is there now
        return end_s

    def _drain(self, now_s: float) -> None:
        for rec in self.queue.advance(now_s):
            self._emit(rec)

    def _emit(self, rec: Any) -> None:
        self.ended += 1
        if rec.start_t is not None and self.on_spoken is not None:
            self.on_spoken(rec.text, rec)
        if self.on_record is not None:
            self.on_record(rec)


class SessionRunner:
    """Feeds frames to the engine and events to the sinks; steers a simulator's walker."""

    def __init__(self, engine: Engine, *, speech: SpeechSink, log: Any = None,
                 start_ns: int = 0, walker: Any = None, follow_route: bool = False,
                 commands: Sequence[TimedCommand] = (), connectors: Any = None) -> None:
        self.engine = engine
        self.speech = speech
        self.log = log
        self.start_ns = start_ns
        self.walker = walker
        self.follow_route = follow_route
        #: the SemanticMap whose connectors carry the walker between levels
        self.building = connectors
        #: the first failed write of the session log (the log is dropped after it)
        self.log_error: LogWriteError | None = None
        self._walk_route: Any = None
        self._walk_points: list[tuple[float, float, int]] = []
        self._walk_index = 0
        self.pending = sorted(commands, key=lambda c: c.t_s)
        self.state: EngineState = engine.initial_state(stamp_ns=start_ns)
        self.counts: dict[str, int] = {}
        self._last_frame_ns = start_ns
        self._speech_records: list[Any] = []
        speech.on_record = self._on_utterance
        if hasattr(speech.queue, "render"):  # direction words worded when they are spoken
            speech.queue.render = self._render_now

    # -- time ---------------------------------------------------------------------------
    def begin(self, start_ns: int) -> None:
        """Start the session's clock at ``start_ns`` (a live source's first frame)."""
        self.start_ns = start_ns
        self._last_frame_ns = start_ns
        self.state = self.engine.initial_state(stamp_ns=start_ns)

    def t_of(self, stamp_ns: int) -> float:
        """Seconds since the session start for a stamp."""
        return s_from_ns(stamp_ns - self.start_ns)

    # -- event handling -----------------------------------------------------------------
    def handle(self, events: Iterable[Event]) -> None:
        """Send events to the log and the speech queue (and the voice, for volume).

        The announcements of one step are offered together and the best of them starts after
        the last (a real voice is never handed one only to be cut by the next)."""
        offered_t: float | None = None
        for ev in events:
            self.counts[ev.kind] = self.counts.get(ev.kind, 0) + 1
            t = self.t_of(ev.stamp_ns)
            body = ev.body
            match body:
                case Say(announcement=ann):
                    self.speech.offer(ann, t, start=False)
                    offered_t = t
                case Repeat():
                    self.speech.repeat(t)
                case SetVerbosity(level=level):
                    self.speech.set_verbosity(level)
                    self._log(body.at(t))
                case ChangeVolume(change=change):
                    self.speech.change_volume(change)
                    self._log(body.at(t))
                case (PoseRecord() | RouteRecord() | TracksRecord() | AlertRecord() | CommandRecord()
                      | ArrivedRecord() | PlaceRecord()):
                    self._log(body.at(t))
                case _:
                    assert_never(body)
        if offered_t is not None:
            self.speech.advance(offered_t)

    def _log(self, record: LogRecord) -> None:
        """Write a record; a failed write (disk full) drops the log and is kept in
        ``log_error`` so guidance goes on and the caller can tell the user."""
        if self.log is None:
            return
        try:
            self.log.write_record(record)
        except LogWriteError as err:
            self.log_error = err
            self.log = None

    def _render_now(self, ann: Announcement) -> str | None:
        """The words of a message as they are true when it starts (the guide words its
        heading-relative messages again from the pose then; ``None`` drops a stale one)."""
        guide = self.engine.guide
        if guide is None:
            return ann.text
        return guide.render_now(ann.text, self.state.pose)

    def _on_utterance(self, rec: Any) -> None:
        pose = self.state.pose
        self._log(AnnounceRecord(
            rec.text, _label(rec.priority), rec.end, rec.key, rec.queued_t, rec.start_t, rec.end_t,
            pose.x_m if pose else None, pose.y_m if pose else None,
            t=rec.end_t if rec.end_t is not None else rec.queued_t))

    # -- commands -----------------------------------------------------------------------
    def due_commands(self, stamp_ns: int) -> list[Command]:
        """Commands whose time has come, stamped at their own time."""
        t = self.t_of(stamp_ns)
        due: list[Command] = []
        while self.pending and self.pending[0].t_s <= t + 1e-9:
            tc = self.pending.pop(0)
            due.append(_restamp(tc.command, self.start_ns + round(tc.t_s * NS_PER_S)))
        return due

    def submit(self, commands: Sequence[Command], stamp_ns: int) -> None:
        """Run commands now (interactive use), without a frame."""
        engine_cmds = self._route_walk(commands)
        self.state, events = self.engine.step(self.state, None, engine_cmds)
        self.handle(events)
        self.speech.advance(self.t_of(max(stamp_ns, self.state.stamp_ns)))

    def _route_walk(self, commands: Sequence[Command]) -> list[Command]:
        """Apply walking keys to the walker; every command still goes to the engine (logged), and
        a step the walls refused follows its key as ``Action.BLOCKED_STEP`` (said at once)."""
        out: list[Command] = []
        for cmd in commands:
            out.append(cmd)
            if cmd.action in WALK_ACTIONS and self.walker is not None:
                done = self.walker.apply(cmd)
                if done is not None and done.bumped:
                    out.append(Command(Action.BLOCKED_STEP, source=cmd.source, stamp_ns=cmd.stamp_ns,
                                       text="obstacle" if done.obstacle else "wall"))
        return out

    # -- the loop -----------------------------------------------------------------------
    def step_frame(self, frame: Frame) -> None:
        """One frame through the engine, then speech and walker updates."""
        cmds = self._route_walk(self.due_commands(frame.stamp_ns))
        self.state, events = self.engine.step(self.state, frame, cmds)
        self.handle(events)
        self.speech.advance(self.t_of(frame.stamp_ns))
        dt_s = s_from_ns(frame.stamp_ns - self._last_frame_ns)
        self._last_frame_ns = frame.stamp_ns
        if self.walker is not None and self.follow_route:
            self._follow(dt_s)

    def _follow(self, dt_s: float) -> None:
        """Walk the route along the planner's grid path (clear of walls by the safety radius).

        The guide counts a waypoint as reached a metre early (right for speech); a walker that
        steered from there straight to the next waypoint would clip door jambs. The runner
        therefore follows the dense grid path between the route's vertices, point by point, and
        rides connectors when the guide says so.
        """
        guide = self.engine.guide
        route = self.state.route
        if guide is None or route is None or self.state.mode != "navi" or dt_s <= 0:
            return
        if route is not self._walk_route:
            self._walk_route = route
            self._walk_points = self._dense_points(route)
            self._walk_index = 0
        riding_to = getattr(guide, "riding_to", None)
        if riding_to is not None and riding_to != self.walker.level:
            self.ride_connector(riding_to)
            return
        pts = self._walk_points
        while self._walk_index < len(pts):
            x, y, level = pts[self._walk_index]
            if level != self.walker.level:
                before = self._walk_index
                prev_level = pts[before - 1][2] if before > 0 else None
                if prev_level == self.walker.level and riding_to is None:
                    self.ride_connector(level)  # standing at the connector
                    return
                self._walk_index += 1
                continue
            last = self._walk_index == len(pts) - 1
            if not last and math.hypot(x - self.walker.x_m, y - self.walker.y_m) <= VERTEX_REACH_M:
                self._walk_index += 1
                continue
            self.walker.follow(x, y, dt_s)
            return

    def _dense_points(self, route: Route) -> list[tuple[float, float, int]]:
        """The route as points every ~0.2 m along the planner's grid path (vertices if no planner)."""
        wps = route.waypoints
        planner = getattr(self.engine, "planner", None)
        out: list[tuple[float, float, int]] = []
        for i, b in enumerate(wps):
            if i == 0:
                continue
            a = wps[i - 1]
            if planner is None or a.level != b.level:
                out.append((b.x_m, b.y_m, b.level))
                continue
            try:
                grids = planner.grids(a.level)
                cells, _cost = grids.search.path(planner.snap(a.level, a.x_m, a.y_m),
                                                 planner.snap(a.level, b.x_m, b.y_m))
            except IsanaError:
                cells = None
            if cells is not None and len(cells) > 0:
                for row, col in cells[2::2]:
                    x, y = grids.level.centre_of(int(row), int(col))
                    out.append((x, y, a.level))
            out.append((b.x_m, b.y_m, b.level))
        return out

    def ride_connector(self, level: int) -> bool:
        """Take the elevator or stairs the walker stands at to ``level``; False when none is near."""
        if self.walker is None or self.building is None:
            return False
        for conn in self.building.connectors:
            if level not in conn.levels or self.walker.level not in conn.levels:
                continue
            if math.hypot(conn.x_m - self.walker.x_m, conn.y_m - self.walker.y_m) <= CONNECTOR_REACH_M:
                self.walker.place(self.walker.x_m, self.walker.y_m, self.walker.yaw_rad,
                                  self.building.level(level))
                return True
        return False

    def run(self, frames: Iterator[Frame] | Iterable[Frame], *, max_s: float | None = None,
            stop_on_arrival: bool = True, linger_s: float = 0.0) -> RunResult:
        """Run until the frames end, arrival (plus ``linger_s``) or ``max_s`` of session time."""
        from isana.errors import SensorLost

        because = "end of input"
        arrived_at: float | None = None
        n = 0
        lost: SensorLost | None = None
        try:
            for frame in frames:
                n += 1
                self.step_frame(frame)
                if self.log_error is not None:  # a headless run without its record is pointless
                    raise self.log_error
                t = self.t_of(frame.stamp_ns)
                if self.state.arrived and arrived_at is None:
                    arrived_at = t
                if stop_on_arrival and arrived_at is not None and t >= arrived_at + linger_s:
                    because = "arrived"
                    break
                if max_s is not None and t >= max_s:
                    because = "time limit"
                    break
        except SensorLost as err:  # say it, log it, then let the caller report it
            lost = err
            because = "sensor lost"
            self.state, events = self.engine.sensor_lost(self.state, self._last_frame_ns)
            self.handle(events)
        end_s = self.speech.flush(self.t_of(self._last_frame_ns))
        if lost is not None:
            raise lost
        return RunResult(arrived=self.state.arrived, frames=n, duration_s=end_s,
                         utterances=self.speech.ended, stopped_because=because,
                         counts=dict(self.counts))


def _label(priority: Any) -> str:
    return priority.label if hasattr(priority, "label") else str(priority)


def _restamp(cmd: Command, stamp_ns: int) -> Command:
    from dataclasses import replace

    return replace(cmd, stamp_ns=stamp_ns)
