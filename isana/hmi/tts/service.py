"""The speech queue on wall time for interactive apps: a background thread calls ``advance``.

::

    service = SpeechService(open_with_fallback("espeak")[0], on_record=log_and_show)
    service.offer(Announcement("Turn left", Priority.GUIDANCE))   # from any thread
    ...
    service.close()                                               # cuts, drops, closes the voice

``on_record`` runs on the service's thread for every ended utterance (in a Textual app, post a
message from it: ``post_message`` is thread-safe). All queue calls hold one lock.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from isana.guidance.speech_queue import QueueSettings, SpeechQueue, UtteranceRecord
from isana.hmi.tts.base import SpeechBackend
from isana.types import Announcement

__all__ = ["SpeechService"]


class SpeechService:
    """A :class:`SpeechQueue` in front of ``backend``, advanced every ``tick_s`` on its own thread.

    Times are seconds since the service started, by ``clock`` (monotonic by default).
    """

    def __init__(self, backend: SpeechBackend, settings: QueueSettings | None = None, *,
                 on_record: Callable[[UtteranceRecord], None] | None = None,
                 clock: Callable[[], float] = time.monotonic, tick_s: float = 0.02,
                 start: bool = True) -> None:
        self.backend = backend
        self.queue = SpeechQueue(backend, settings)
        self.on_record = on_record
        self.clock = clock
        self.tick_s = tick_s
        self._t0 = clock()
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.errors: list[str] = []
        if start:
            self.start()

    def now_s(self) -> float:
        """Seconds since the service started."""
        return self.clock() - self._t0

    def start(self) -> None:
        """Start the ticking thread (once)."""
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="isana-speech", daemon=True)
            self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(self.tick_s):
            self.tick()

    def tick(self) -> list[UtteranceRecord]:
        """Advance to now and hand ended utterances to ``on_record`` (the thread calls this)."""
        with self._lock:
            records = self.queue.advance(self.now_s())
        self._emit(records)
        return records

    def _emit(self, records: list[UtteranceRecord]) -> None:
        if self.on_record is None:
            return
        for rec in records:
            try:
                self.on_record(rec)
            except Exception as err:  # noqa: BLE001 - a sink's bug must not stop speech
                self.errors.append(f"{type(err).__name__}: {err}")

    def offer(self, announcement: Announcement, *, min_verbosity: int | None = None,
              requested: bool = False) -> int:
        """Offer now; returns the utterance's ``seq``."""
        with self._lock:
            return self.queue.offer(announcement, self.now_s(), min_verbosity=min_verbosity,
                                    requested=requested)

    def repeat_last_guidance(self) -> int | None:
        """Re-speak the last guidance; ``None`` when there is none yet."""
        with self._lock:
            return self.queue.repeat_last_guidance(self.now_s())

    def withdraw(self, key: str) -> int:
        """Drop queued messages with ``key``."""
        with self._lock:
            return self.queue.withdraw(key, self.now_s())

    def set_verbosity(self, level: int) -> int:
        """Set verbosity (clamped to 0..2); returns the level in force."""
        with self._lock:
            return self.queue.set_verbosity(level)

    def flush(self) -> list[UtteranceRecord]:
        """Cut what is spoken and drop what waits ("stop"); records go to ``on_record`` too."""
        with self._lock:
            records = self.queue.flush(self.now_s())
        self._emit(records)
        return records

    def close(self) -> list[UtteranceRecord]:
        """Stop the thread, flush, close the backend; returns the last records."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        records = self.flush()
        self.backend.close()
        return records
