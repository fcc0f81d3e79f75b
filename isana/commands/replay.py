"""``isana replay``: a recorded bag through the whole engine, deterministic when headless."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator

    from isana.runner import RunResult
    from isana.session import Session
    from isana.types import Frame

__all__ = ["register", "replay", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``isana replay``."""
    p = sub.add_parser(
        "replay", help="replay a ROS1 .bag, ROS 2 folder or .mcap through the engine",
        description="Replay recorded depth and pose through detection, tracking, planning and "
                    "guidance. Topics are found by message type when not given; which were "
                    "chosen is said on stderr. Headless at --speed max the log is deterministic.")
    p.add_argument("bag", metavar="BAG", help="a ROS1 .bag, a ROS 2 bag folder or an .mcap file")
    p.add_argument("--map", metavar="MAP.json", default=None, help="the building's map")
    p.add_argument("--align", metavar="CONTROL.csv", default=None,
                   help="control points aligning the bag's odometry to the map")
    p.add_argument("--to", dest="to_place", metavar="PLACE", default=None,
                   help="navigate to this place from the first pose (needs --map)")
    p.add_argument("--depth-topic", metavar="T", default=None)
    p.add_argument("--pose-topic", metavar="T", default=None)
    p.add_argument("--pose-frames", metavar="PARENT,CHILD", default=None,
                   help="read the pose from the /tf chain between these frames")
    p.add_argument("--speed", default="max", metavar="max|1|N",
                   help="max (default) or a factor of real time")
    p.add_argument("--headless", action="store_true",
                   help="no app (the only replay mode of this command; the app's field console "
                        "is 'isana tui --source BAG')")
    p.add_argument("--log", metavar="OUT.jsonl", required=True, help="session log to write")
    p.add_argument("--trainee", metavar="NAME", default=None,
                   help="the trainee's name, written in the log's header for the review")
    p.add_argument("--quiet", action="store_true", help="do not print what is said")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Replay the bag."""
    import sys

    result = replay(args)
    print(f"isana replay: {result.frames} frames, {result.duration_s:.1f} s of bag time"
          + (", arrived" if result.arrived else ""), file=sys.stderr)
    return 0


def replay(args: argparse.Namespace, *, watchdog_s: float = 1.0) -> RunResult:
    """Replay the bag the flags name; bag time drives everything."""
    import sys

    from isana.commands.sim import checked_trainee, echo_line, pacer
    from isana.errors import SensorLost
    from isana.records import SourceStatsRecord
    from isana.session import SessionSpec, build_session, parse_speed

    factor = parse_speed(args.speed)
    spec = SessionSpec(source="bag", map_path=args.map, source_path=args.bag,
                       to_place=args.to_place, log_path=args.log,
                       trainee=checked_trainee(getattr(args, "trainee", None)),
                       align_path=args.align, depth_topic=args.depth_topic,
                       pose_topic=args.pose_topic, pose_frames=args.pose_frames,
                       header=(("speed", args.speed or "max"),))
    session = build_session(spec)
    try:
        if args.align is not None and session.alignment is not None:
            for warning in session.alignment.warnings:
                print(f"isana replay: {args.align}: {warning}", file=sys.stderr)
        print(f"isana replay: {session.source.describe()}", file=sys.stderr)
        if not args.quiet:
            session.speech.on_spoken = echo_line
        stream = _Paced(session, args.to_place, pacer(factor))
        from isana.io.sources.watchdog import FrameWatchdog

        # Paced replays stand in for a live camera: a source that goes quiet is "sensor lost"
        # within a second. At --speed max the frames come from a file as fast as it reads;
        # the watchdog's hand-over between threads would cost a tenth of the replay time.
        watched = FrameWatchdog(stream, timeout_s=watchdog_s, name=session.source.describe()) \
            if factor is not None else None
        try:
            result = session.run(watched if watched is not None else stream, max_s=None,
                                 stop_on_arrival=False)
        except SensorLost:
            _write_stats(session, SourceStatsRecord)
            raise
        finally:
            if watched is not None:
                watched.close()
        stream.progress.done()
        _write_stats(session, SourceStatsRecord)
        skipped = session.source.stats.frames_skipped
        if skipped:
            print(f"isana replay: skipped {skipped} frames ({session.source.stats.as_dict()})",
                  file=sys.stderr)
        return result
    finally:
        session.close()


def _write_stats(session: Session, record: type) -> None:
    runner = session.runner
    if session.log is not None:
        session.log.write_record(record(session.source.stats.as_dict(),
                                        t=runner.t_of(runner.state.stamp_ns)))


class _Progress:
    """A one-line progress report on stderr, only when stderr is a terminal."""

    def __init__(self, total: int | None) -> None:
        import sys

        self.total = total
        self.enabled = sys.stderr.isatty()
        self.last = -1.0

    def update(self, n: int, t_s: float) -> None:
        import sys
        import time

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
        import sys

        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


class _Paced:
    """The bag's frames in order (non-monotonic stamps skipped), paced, with the scripted
    destination sent at the first pose."""

    def __init__(self, session: Session, to_place: str | None, pace: Callable[[float], None]) -> None:
        self.session = session
        self.to_place = to_place
        self.pace = pace
        self.progress = _Progress(getattr(session.source, "expected_frames", None))

    def __iter__(self) -> Iterator[Frame]:
        from isana.runner import TimedCommand
        from isana.types import Action, Command

        runner, source = self.session.runner, self.session.source
        navigate_sent = self.to_place is None
        n = 0
        for frame in self.session.frames():
            if frame.stamp_ns < runner.state.stamp_ns:
                source.stats.skip("non-monotonic stamp", f"{frame.stamp_ns}")
                continue
            if not navigate_sent and frame.pose is not None:
                navigate_sent = True
                runner.pending.insert(0, TimedCommand(runner.t_of(frame.stamp_ns), Command(
                    Action.NAVIGATE, source="script", destination=self.to_place)))
            n += 1
            t = runner.t_of(frame.stamp_ns)
            self.pace(t)
            self.progress.update(n, t)
            yield frame
