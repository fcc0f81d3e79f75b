"""SpeechService: the queue on wall time, ticked by a thread, fed from other threads."""

from __future__ import annotations

import threading
import time

from isana.hmi.tts import SilentSpeech, SpeechService, VoiceProfile
from isana.types import Announcement, Priority


class FakeClock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_the_service_runs_the_queue_on_its_clock_and_reports_every_end() -> None:
    clock = FakeClock()
    records = []
    service = SpeechService(SilentSpeech(), clock=clock, on_record=records.append, start=False)
    service.offer(Announcement("walk ten steps to the door", Priority.GUIDANCE))
    clock.t += 0.5
    service.offer(Announcement("stop", Priority.CRITICAL))
    clock.t += 5.0
    service.tick()
    assert [(r.text, r.end) for r in records] == [("walk ten steps to the door", "interrupted"),
                                                   ("stop", "finished")]
    assert records[0].end_t == 0.5
    assert service.repeat_last_guidance() is not None
    assert [r.end for r in service.close()] == ["interrupted"]


def test_the_ticking_thread_ends_utterances_while_other_threads_offer() -> None:
    records = []
    done = threading.Event()

    def on_record(rec) -> None:
        records.append(rec)
        if len(records) == 20:
            done.set()

    service = SpeechService(SilentSpeech(VoiceProfile(rate_wpm=600), lead_s=0.0), on_record=on_record,
                           tick_s=0.005)

    def producer(base: int) -> None:
        for i in range(10):
            service.offer(Announcement(f"m{base + i}", Priority.INFO))

    threads = [threading.Thread(target=producer, args=(b,)) for b in (0, 100)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert done.wait(timeout=30.0), f"only {len(records)} of 20 utterances ended"
    assert sorted(r.seq for r in records) == list(range(20))
    assert all(r.end == "finished" for r in records)
    service.close()


def test_a_failing_record_sink_does_not_stop_speech() -> None:
    def broken(rec) -> None:
        raise RuntimeError("disk full")

    clock = FakeClock()
    service = SpeechService(SilentSpeech(), clock=clock, on_record=broken, start=False)
    service.offer(Announcement("hello", Priority.INFO))
    clock.t += 5
    assert len(service.tick()) == 1
    assert service.errors == ["RuntimeError: disk full"]
    service.offer(Announcement("still talking", Priority.INFO))
    time.sleep(0)
    service.close()
