"""Interruption latency: from a higher-priority announcement to the current utterance being cut.

Real backends on a PulseAudio null sink (started here when no server answers, unloaded after).
Each trial speaks a long guidance sentence through :class:`~isana.guidance.speech_queue.SpeechQueue`,
waits until its stream plays on the sink, then offers a critical "Stop" at a random moment and
measures, from just before ``offer``:

* ``stop``: when the backend's ``stop()`` returned (the player's process group killed and
  reaped; for speech-dispatcher, its ``CANCELED`` event received);
* ``stream``: when PulseAudio reported the utterance's sink input removed (``pactl subscribe``),
  i.e. no more samples of it can reach the speakers (espeak and pyttsx3; speech-dispatcher keeps
  one stream open for all its speech, so only ``stop`` is measured there).

Baseline, side by side on the same backend and sink: a first-in-first-out voice without
preemption, where the critical message waits for the current utterance to end (the latency is
then the rest of that utterance). Prints median and worst per backend and the ratio.

    python benchmarks/bench_interrupt.py [--trials 50] [--baseline-trials 10]
                                         [--backends espeak,pyttsx3,speechd]
"""

from __future__ import annotations

import argparse
import os
import random
import re
import shutil
import statistics
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field

from isana.errors import BackendUnavailable
from isana.guidance.speech_queue import SpeechQueue
from isana.hmi.tts import open_backend
from isana.types import Announcement, Priority

SENTENCE = ("Walk forward along the hallway for about twenty steps, then turn left at the second door "
            "and keep the wall on your right.")
_EVENT = re.compile(r"Event '(new|remove)' on sink-input #(\d+)")


def pactl(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["pactl", *args], capture_output=True, text=True, timeout=10, check=False)


@dataclass
class SinkWatch:
    """Follows ``pactl subscribe``: when sink inputs of ours appear and disappear."""

    sink: str
    new_at: dict[int, float] = field(default_factory=dict)
    removed_at: dict[int, float] = field(default_factory=dict)
    cond: threading.Condition = field(default_factory=threading.Condition)

    def start(self) -> None:
        sinks = pactl("list", "short", "sinks").stdout.splitlines()
        self.sink_index = next(line.split()[0] for line in sinks if line.split()[1] == self.sink)
        self.proc = subprocess.Popen(["pactl", "subscribe"], stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True, bufsize=1)
        threading.Thread(target=self._read, daemon=True).start()
        time.sleep(0.3)

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            now = time.monotonic()
            m = _EVENT.search(line)
            if not m:
                continue
            ident = int(m.group(2))
            with self.cond:
                (self.new_at if m.group(1) == "new" else self.removed_at)[ident] = now
                self.cond.notify_all()

    def ours(self, ident: int) -> bool:
        for line in pactl("list", "short", "sink-inputs").stdout.splitlines():
            parts = line.split()
            if parts and int(parts[0]) == ident:
                return parts[1] == self.sink_index
        return False

    def wait_new(self, after_s: float, timeout_s: float = 8.0) -> int | None:
        deadline = time.monotonic() + timeout_s
        with self.cond:
            while time.monotonic() < deadline:
                fresh = [i for i, t in self.new_at.items() if t >= after_s and i not in self.removed_at]
                for ident in fresh:
                    if self.ours(ident):
                        return ident
                self.cond.wait(timeout=0.05)
        return None

    def wait_removed(self, ident: int, timeout_s: float = 15.0) -> float | None:
        with self.cond:
            self.cond.wait_for(lambda: ident in self.removed_at, timeout=timeout_s)
            return self.removed_at.get(ident)

    def close(self) -> None:
        self.proc.kill()
        self.proc.wait()


class TimedStop:
    """Wraps a backend and notes when each ``stop()`` returned."""

    def __init__(self, backend) -> None:
        self.backend = backend
        self.stopped_at: float | None = None

    def say(self, text: str) -> None:
        self.backend.say(text)

    def stop(self) -> None:
        self.backend.stop()
        self.stopped_at = time.monotonic()

    def is_speaking(self) -> bool:
        return self.backend.is_speaking()


def wait_until_playing(backend, name: str, watch: SinkWatch, t_say: float) -> int | None:
    """The sink input of the utterance just started (None for speech-dispatcher)."""
    if name == "speechd":
        time.sleep(0.3)
        return None
    return watch.wait_new(t_say)


def trial_preemptive(name: str, backend, watch: SinkWatch, rng: random.Random) -> tuple[float, float | None]:
    voice = TimedStop(backend)
    queue = SpeechQueue(voice)
    t_start = time.monotonic()
    queue.offer(Announcement(SENTENCE, Priority.GUIDANCE), 0.0)
    ident = wait_until_playing(backend, name, watch, t_start)
    time.sleep(rng.uniform(0.2, 0.8))
    t0 = time.monotonic()
    queue.offer(Announcement("Stop.", Priority.CRITICAL), t0 - t_start)
    stop_s = (voice.stopped_at or t0) - t0
    removed = watch.wait_removed(ident) if ident is not None else None
    queue.flush(time.monotonic() - t_start)
    time.sleep(0.3)
    return stop_s, (removed - t0) if removed is not None else None


def trial_fifo(name: str, backend, watch: SinkWatch, rng: random.Random) -> float:
    """Baseline: no preemption; the critical message waits for the utterance to end."""
    t_start = time.monotonic()
    backend.say(SENTENCE)
    ident = wait_until_playing(backend, name, watch, t_start)
    time.sleep(rng.uniform(0.2, 0.8))
    t0 = time.monotonic()
    while backend.is_speaking():
        time.sleep(0.005)
    ended = time.monotonic()
    if ident is not None:
        removed = watch.wait_removed(ident)
        ended = removed if removed is not None else ended
    backend.say("Stop.")
    while backend.is_speaking():
        time.sleep(0.01)
    return ended - t0


def ensure_null_sink() -> tuple[str, str, bool]:
    for exe in ("pulseaudio", "pactl", "paplay"):
        if shutil.which(exe) is None:
            sys.exit(f"bench_interrupt: {exe} is not installed (apt install pulseaudio pulseaudio-utils)")
    started = False
    if pactl("info").returncode != 0:
        subprocess.run(["pulseaudio", "-D", "--exit-idle-time=-1"], stdin=subprocess.DEVNULL,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=20, check=False)
        started = True
        for _ in range(100):
            if pactl("info").returncode == 0:
                break
            time.sleep(0.1)
    sink = f"isana_bench_{os.getpid()}"
    module = pactl("load-module", "module-null-sink", f"sink_name={sink}").stdout.strip()
    os.environ["PULSE_SINK"] = sink
    return sink, module, started


def ms(values: list[float]) -> str:
    median_ms, worst_ms = statistics.median(values) * 1000, max(values) * 1000
    return f"median {median_ms:7.1f} ms  worst {worst_ms:7.1f} ms  (n={len(values)})"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=50)
    parser.add_argument("--baseline-trials", type=int, default=10)
    parser.add_argument("--backends", default="espeak,pyttsx3,speechd")
    parser.add_argument("--seed", type=int, default=8)
    args = parser.parse_args()
    sink, module, started = ensure_null_sink()
    watch = SinkWatch(sink)
    watch.start()
    rng = random.Random(args.seed)
    print(f"null sink {sink}; {args.trials} trials per backend, baseline {args.baseline_trials}", flush=True)
    try:
        for name in args.backends.split(","):
            try:
                backend = open_backend(name)
            except BackendUnavailable as err:
                print(f"{name:8s} skipped: {err}", flush=True)
                continue
            if hasattr(backend, "wait_ready"):
                backend.wait_ready()
            try:
                stops, streams = [], []
                for _ in range(args.trials):
                    stop_s, stream_s = trial_preemptive(name, backend, watch, rng)
                    stops.append(stop_s)
                    if stream_s is not None:
                        streams.append(stream_s)
                fifo = [trial_fifo(name, backend, watch, rng) for _ in range(args.baseline_trials)]
            finally:
                backend.close()
            print(f"{name:8s} preemptive stop()    {ms(stops)}", flush=True)
            if streams:
                print(f"{name:8s} preemptive stream cut {ms(streams)}", flush=True)
            cut = streams or stops
            print(f"{name:8s} FIFO baseline        {ms(fifo)}", flush=True)
            ratio = statistics.median(fifo) / statistics.median(cut)
            print(f"{name:8s} ratio baseline/preemptive (medians) {ratio:7.1f}x"
                  f"   under 50 ms: {sum(v < 0.05 for v in cut)}/{len(cut)}")
    finally:
        watch.close()
        pactl("unload-module", module)
        if started:
            subprocess.run(["pulseaudio", "--kill"], timeout=10, check=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
