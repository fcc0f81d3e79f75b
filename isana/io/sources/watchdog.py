"""A watchdog around any frame source: a source that goes quiet raises "sensor lost" in time.

A camera unplugged mid-walk, a stalled network stream or a bag on a disk that hangs would
otherwise block the run loop forever and the traveller would hear nothing. :class:`FrameWatchdog`
reads the wrapped iterator on a helper thread and hands frames over through a small queue;
when no frame arrives for ``timeout_s`` of wall-clock time it raises
:class:`isana.errors.SensorLost` naming the source, how long it waited and what to check::

    for frame in FrameWatchdog(source, timeout_s=1.0):   # or watch_frames(source)
        runner.step_frame(frame)

The order of frames is unchanged (so a headless replay stays deterministic), errors the source
raises are re-raised in the caller's thread, and the end of the source ends the iteration.
Only the wait *for the source* counts: a slow consumer never trips the watchdog.
"""

from __future__ import annotations

import contextlib
import queue
import threading
import time
from collections.abc import Iterable, Iterator
from typing import Any

from isana.errors import SensorLost
from isana.types import Frame

__all__ = ["DEFAULT_FIRST_TIMEOUT_S", "DEFAULT_TIMEOUT_S", "FrameWatchdog", "watch_frames"]

#: longest silence between two frames before the sensor counts as lost (the issue asks: < 1 s)
DEFAULT_TIMEOUT_S = 1.0
#: a camera may take a few seconds to start streaming; the first frame gets this long
DEFAULT_FIRST_TIMEOUT_S = 5.0
#: frames read ahead of the consumer (bounded, so a fast source cannot fill memory)
_QUEUE_FRAMES = 4

_END = object()


class _Raised:
    """An exception raised by the source, carried to the consumer's thread."""

    __slots__ = ("error",)

    def __init__(self, error: BaseException) -> None:
        self.error = error


class FrameWatchdog:
    """Iterate ``frames`` with a wall-clock limit on the wait for each next frame.

    ``frames`` is any iterable of frames (a FrameSource, a generator). ``timeout_s`` bounds the
    wait between frames, ``first_timeout_s`` the wait for the first one (default: the larger of
    ``timeout_s`` and :data:`DEFAULT_FIRST_TIMEOUT_S`). ``name`` is used in the message; by
    default the source's ``describe()``.
    """

    def __init__(self, frames: Iterable[Frame], *, timeout_s: float = DEFAULT_TIMEOUT_S,
                 first_timeout_s: float | None = None, name: str | None = None) -> None:
        if not timeout_s > 0:
            raise ValueError(f"timeout_s must be positive, got {timeout_s!r}")
        self.source = frames
        self.timeout_s = float(timeout_s)
        self.first_timeout_s = float(first_timeout_s if first_timeout_s is not None
                                     else max(timeout_s, DEFAULT_FIRST_TIMEOUT_S))
        self.name = name or _describe(frames)
        #: frames handed to the consumer so far
        self.frames_delivered = 0
        #: the longest wait for a frame seen so far, seconds (after the first)
        self.longest_wait_s = 0.0
        self._queue: queue.Queue[Any] = queue.Queue(maxsize=_QUEUE_FRAMES)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._finished = False

    # -- producer (helper thread) ------------------------------------------------------------
    def _pump(self) -> None:
        item: Any = _END
        try:
            for frame in self.source:
                if not self._put(frame):
                    return
        except BaseException as err:  # noqa: BLE001 - carried to the consumer and re-raised there
            item = _Raised(err)
        self._put(item)

    def _put(self, item: Any) -> bool:
        """Queue ``item`` unless the consumer has gone; False when it has."""
        while not self._stop.is_set():
            try:
                self._queue.put(item, timeout=0.05)
                return True
            except queue.Full:
                continue
        return False

    # -- consumer ----------------------------------------------------------------------------
    def __iter__(self) -> Iterator[Frame]:
        return self

    def __next__(self) -> Frame:
        if self._finished:
            raise StopIteration
        if self._thread is None:
            self._thread = threading.Thread(target=self._pump, name="isana-frame-watchdog", daemon=True)
            self._thread.start()
        limit_s = self.timeout_s if self.frames_delivered else self.first_timeout_s
        t0 = time.monotonic()
        try:
            item = self._queue.get(timeout=limit_s)
        except queue.Empty:
            self._finished = True
            self._stop.set()
            which = "the next frame" if self.frames_delivered else "the first frame"
            raise SensorLost(
                f"sensor lost: {self.name} delivered no frame for {limit_s:.1f} s (waiting for "
                f"{which} after {self.frames_delivered} frames); check the camera cable, the "
                "device or the recording, then start the session again") from None
        waited_s = time.monotonic() - t0
        if self.frames_delivered:
            self.longest_wait_s = max(self.longest_wait_s, waited_s)
        if item is _END:
            self._finished = True
            raise StopIteration
        if isinstance(item, _Raised):
            self._finished = True
            raise item.error
        self.frames_delivered += 1
        return item

    def close(self) -> None:
        """Stop reading ahead and close the wrapped source when it can be closed (idempotent)."""
        self._finished = True
        self._stop.set()
        close = getattr(self.source, "close", None)
        if callable(close):
            # a generator still stuck inside the silent source on the reader thread cannot be
            # closed from here (ValueError); the daemon thread ends with it when it wakes
            with contextlib.suppress(ValueError):
                close()

    def __enter__(self) -> FrameWatchdog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def watch_frames(frames: Iterable[Frame], timeout_s: float = DEFAULT_TIMEOUT_S,
                 first_timeout_s: float | None = None) -> FrameWatchdog:
    """``frames`` guarded by a :class:`FrameWatchdog` (the one-line form for run loops)."""
    return FrameWatchdog(frames, timeout_s=timeout_s, first_timeout_s=first_timeout_s)


def _describe(frames: object) -> str:
    describe = getattr(frames, "describe", None)
    if callable(describe):
        try:
            return str(describe())
        except Exception:  # noqa: BLE001 - a name for a message must never fail
            pass
    return type(frames).__name__
