"""A simulated walk by the words-only follower, with the figures issue 17 asks for: arrival,
stretches blocked without a word, the first direction's delay, and instructions started after
the walker passed their point."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = ["WordsWalk", "run_words_walk"]

_FIRST_ACTION = ("o'clock", "straight ahead", "arrived")


@dataclass(slots=True)
class WordsWalk:
    """How one words-only walk went (seconds of simulated time)."""

    destination: str
    arrived: bool = False
    duration_s: float = 0.0
    bumps: int = 0
    longest_blocked_silence_s: float = 0.0
    """The longest time the walker spent bumping into walls with no utterance starting."""
    first_direction_s: float | None = None
    late_utterances: list[str] = field(default_factory=list)
    heard: list[tuple[float, str]] = field(default_factory=list)


class _Harness:
    """A built simulated session (``isana.session.build_session``) walked by the follower."""

    def __init__(self, spec: Any) -> None:
        from isana.session import build_session
        from isana.sim.follower import WordsFollower

        self.session = build_session(spec)
        assert self.session.walker is not None  # a simulated session has one
        self.runner, self.walker, self.sink = self.session.runner, self.session.walker, self.session.speech
        self.sink.on_spoken = self._spoken
        self.follower = WordsFollower(self.walker)
        self.report = WordsWalk(str(spec.to_place))
        self.points: dict[tuple[str, float], tuple[int, Any]] = {}
        self.track: list[tuple[float, float, float, int]] = []
        self._offer = self.sink.offer
        self.sink.offer = self._offer_noting_point  # type: ignore[method-assign]
        self.last_word_t = 0.0
        self.echo: Callable[[str, Any], None] | None = None

    def blocked_step(self, stamp_ns: int) -> None:
        """A step the walls stopped: the engine hears ``Action.BLOCKED_STEP`` (as from the
        runner's trainer keys) and says it at once."""
        from isana.types import Action, Command

        what = "obstacle" if self.walker.last_obstacle is not None else "wall"
        self.runner.submit([Command(Action.BLOCKED_STEP, source="key", stamp_ns=stamp_ns, text=what)],
                           stamp_ns)

    def _offer_noting_point(self, ann: Any, now_s: float, *, start: bool = True) -> None:
        guide = self.runner.engine.guide
        if guide is not None and ann.key == "approach" and guide.next_waypoint is not None:
            self.points[(ann.text, round(now_s, 6))] = (guide.next_index, guide.next_waypoint)
        self._offer(ann, now_s, start=start)

    def _spoken(self, text: str, rec: Any) -> None:
        if self.echo is not None:
            self.echo(text, rec)
        self.last_word_t = max(self.last_word_t, rec.start_t)
        # the route starts at 0 s; a start within reach of the goal has no direction to give:
        # "You have arrived" is then its first (and only) action
        if self.report.first_direction_s is None and any(w in text for w in _FIRST_ACTION):
            self.report.first_direction_s = rec.start_t
        if rec.end == "finished":
            self.report.heard.append((rec.end_t, text))
            self.follower.hear(text)
        point = self.points.get((text, round(rec.queued_t, 6)))
        if point is not None and rec.start_t is not None and self._passed(point[1], rec.queued_t,
                                                                          rec.start_t):
            self.report.late_utterances.append(text)

    def _passed(self, wp: Any, from_t: float, to_t: float) -> bool:
        """Whether the walker came within 0.3 m of the point between the offer and the start."""
        return any(from_t <= tt <= to_t and lvl == wp.level and math.hypot(x - wp.x_m, y - wp.y_m) < 0.3
                   for tt, x, y, lvl in self.track)


def run_words_walk(from_place: str, to_place: str, *, map_path: str | None = None,
                   max_s: float = 300.0, depth_size: tuple[int, int] = (80, 60),
                   log_path: str | None = None, scene_path: str | None = None,
                   echo: Callable[[str, Any], None] | None = None,
                   keys: Sequence[Any] = ()) -> WordsWalk:
    """Walk from one place to another by the words alone; the figures of the walk.

    ``echo`` receives every utterance that started (as ``isana sim`` prints them); ``keys``
    (:class:`~isana.runner.TimedCommand`) are questions the trainee asks on the way ("w",
    "f", "a" at set times), answered through the same queue."""
    from isana.session import SessionSpec

    spec = SessionSpec(source="sim", map_path=map_path, from_place=from_place, to_place=to_place,
                       log_path=log_path, depth_size=depth_size, scene_path=scene_path,
                       header=(("walker", "words"),), keys=tuple(keys))
    h = _Harness(spec)
    h.echo = echo
    smap = h.session.smap
    rep, runner, walker = h.report, h.runner, h.walker
    last_ns: int | None = None
    blocked_since: float | None = None
    before: Any = None
    try:
        for frame in h.session.frames():
            runner.step_frame(frame)
            t = runner.t_of(frame.stamp_ns)
            dt = 0.0 if last_ns is None else (frame.stamp_ns - last_ns) / 1e9
            last_ns = frame.stamp_ns
            h.track.append((t, walker.x_m, walker.y_m, walker.level))
            bumps, was_speaking = h.follower.bumps, h.session.queue.speaking
            for key in h.follower.act(dt):
                if key in ("pageup", "pagedown"):
                    _ride(runner, smap, walker, up=key == "pageup")
            if h.follower.bumps > bumps:
                h.blocked_step(frame.stamp_ns)
            speaking = h.session.queue.speaking
            if h.follower.bumps > bumps and blocked_since is None:
                blocked_since, before = t, was_speaking  # blocked: it ends at the next word
            elif blocked_since is not None and speaking is not None and speaking is not before:
                blocked_since = None
            if blocked_since is not None:
                rep.longest_blocked_silence_s = max(rep.longest_blocked_silence_s, t - blocked_since)
            if runner.state.arrived and h.follower.arrived:
                rep.arrived = True
                break
            if t >= max_s:
                break
        rep.duration_s = runner.t_of(last_ns or 0)
    finally:
        h.session.close()
    rep.bumps = h.follower.bumps
    return rep


def _ride(runner: Any, smap: Any, walker: Any, *, up: bool) -> bool:
    """``pageup``/``pagedown``: ride the connector the walker stands at one way."""
    for conn in smap.connectors:
        if walker.level not in conn.levels:
            continue
        others = sorted(lvl for lvl in conn.levels if (lvl > walker.level if up else lvl < walker.level))
        if not others:
            continue
        target = others[0] if up else others[-1]
        if runner.ride_connector(target):
            return True
    return False
