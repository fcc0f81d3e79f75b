"""The field console on a live source: frames as they come, read on a thread."""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable
from typing import Any

from isana.errors import IsanaError
from isana.session import SessionSpec
from isana_tui.session import FieldSession, SessionOptions, TranscriptLine, _Session

__all__ = ["LiveSession"]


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


        self._adopt(options, SessionSpec(source="live", map_path=options.map_path, source_path=spec,
                                         log_path=options.log_path, trainee=options.trainee,
                                         header=(("mode", "live"),)),
                    backend=backend, on_line=on_line, clock=clock)
        self.source = self.built.source
        self.alignment = self.built.alignment
        self._queue: queue.Queue[Any] = queue.Queue(maxsize=30)
        self._stop_reading = threading.Event()
        self._reader = threading.Thread(target=self._read, name="isana-live-reader", daemon=True)
        self._reader.start()
        try:
            first = self._queue.get(timeout=first_frame_s)
        except queue.Empty:
            self._stop_reading.set()
            self.built.close()
            raise IsanaError(f"{spec}: no frame within {first_frame_s:g} s; check that the camera "
                             "or stream is running") from None
        if isinstance(first, BaseException):
            self.built.close()
            raise first
        self.runner.begin(first.stamp_ns)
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
