"""The ``pyttsx3`` backend: pyttsx3 in a child process group that is killed to interrupt.

pyttsx3's ``stop()`` does not stop the player it started on Linux and ``runAndWait()`` may
then never return (PITFALLS.md), so the engine lives in a worker process
(:mod:`isana.hmi.tts._pyttsx3_worker`) that renders each utterance to a WAV file and plays it.
``stop`` kills the worker's whole group (worker and player) and starts a fresh worker on a
background thread, so neither ``stop`` nor the next utterance waits for pyttsx3 to load.
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import shutil
import subprocess
import sys
import threading
import time

from isana.errors import BackendUnavailable, SpeechError
from isana.hmi.tts._proc import kill_group, no_audio_message, probe_audio_output, spawn_quiet
from isana.hmi.tts.profile import VoiceProfile

__all__ = ["Pyttsx3Speech"]

_READY_TIMEOUT_S = 10.0
#: an utterance is over this long after its WAV's duration (a player may linger draining the sink)
_TAIL_S = 0.25


class _Worker:
    """One worker process and the thread reading its reports."""

    def __init__(self, player: list[str]) -> None:
        self.proc = spawn_quiet([sys.executable, "-m", "isana.hmi.tts._pyttsx3_worker", str(_TAIL_S),
                                 *player],
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self.cond = threading.Condition()
        self.ready = False
        self.begun: set[int] = set()
        self.ended: set[int] = set()
        self.failures: dict[int, str] = {}
        self.dead = False
        self.thread = threading.Thread(target=self._read, name="isana-pyttsx3", daemon=True)
        self.thread.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for raw in self.proc.stdout:
            line = raw.decode("utf-8", "replace").strip()
            word, _, rest = line.partition(" ")
            with self.cond:
                if word == "ready":
                    self.ready = True
                elif word == "begin":
                    self.begun.add(int(rest.split()[0]))
                elif word == "end":
                    self.ended.add(int(rest))
                elif word == "fail":
                    ident, _, why = rest.partition(" ")
                    self.failures[int(ident)] = why
                    self.ended.add(int(ident))
                self.cond.notify_all()
        with self.cond:
            self.dead = True
            self.cond.notify_all()

    def send(self, request: dict[str, object]) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write((json.dumps(request) + "\n").encode("utf-8"))
        self.proc.stdin.flush()

    def kill(self) -> None:
        kill_group(self.proc)
        for stream in (self.proc.stdin, self.proc.stdout):
            if stream is not None:
                with contextlib.suppress(OSError):
                    stream.close()
        self.thread.join(timeout=1.0)


class Pyttsx3Speech:
    """Speak through pyttsx3 (its espeak driver on Linux), cut by killing its process group."""

    name = "pyttsx3"

    def __init__(self, profile: VoiceProfile | None = None, output: str | None = None) -> None:
        self.profile = profile or VoiceProfile()
        if importlib.util.find_spec("pyttsx3") is None:
            raise BackendUnavailable(
                "pyttsx3 is not installed: pip install pyttsx3, or use the 'espeak' speech backend"
            )
        self.output = output or probe_audio_output()
        if self.output is None:
            raise BackendUnavailable(no_audio_message("pyttsx3"))
        player = shutil.which("paplay") if self.output == "pulse" else shutil.which("aplay")
        if player is None:
            raise BackendUnavailable(
                f"pyttsx3: no player for {self.output} audio (paplay/aplay not found): "
                "'apt install pulseaudio-utils alsa-utils', or use the 'espeak' speech backend"
            )
        if player.rsplit("/", 1)[-1] == "aplay":
            self._player = [player, "-q"]
        else:
            self._player = [player, "--client-name=isana", "--stream-name=isana-speech"]
        self._worker: _Worker | None = _Worker(self._player)
        self._spawner: threading.Thread | None = None
        self._next_id = 0
        self._current: int | None = None
        self.closed = False

    def apply_profile(self, profile: VoiceProfile) -> None:
        """Use ``profile`` (rate, volume, voice) from the next utterance on."""
        self.profile = profile

    def wait_ready(self, timeout_s: float = _READY_TIMEOUT_S) -> None:
        """Block until the worker has loaded pyttsx3 (tests and benchmarks call this)."""
        worker = self._ensure_worker()
        with worker.cond:
            if not worker.cond.wait_for(lambda: worker.ready or worker.dead, timeout=timeout_s):
                raise SpeechError(f"pyttsx3 worker did not load within {timeout_s:g} s")
        if worker.dead:
            raise SpeechError("pyttsx3 worker exited while loading (is libespeak-ng1 installed?)")

    def began(self, timeout_s: float = 5.0) -> bool:
        """Wait until the utterance in progress has started playing; True if it has."""
        worker, ident = self._worker, self._current
        if worker is None or ident is None:
            return False
        with worker.cond:
            return worker.cond.wait_for(lambda: ident in worker.begun or ident in worker.ended,
                                        timeout=timeout_s) and ident in worker.begun

    def _ensure_worker(self) -> _Worker:
        spawner, self._spawner = self._spawner, None
        if spawner is not None:
            spawner.join()  # the fresh worker started by stop()
        if self._worker is None or self._worker.dead:
            self._worker = _Worker(self._player)
        return self._worker

    def _spawn_fresh(self) -> None:
        self._worker = _Worker(self._player)

    def say(self, text: str) -> None:
        """Send ``text`` to the worker; returns at once."""
        if self.closed:
            raise SpeechError("pyttsx3 speech was closed")
        if self._current is not None:
            self.stop()
        worker = self._ensure_worker()
        ident = self._next_id
        self._next_id += 1
        p = self.profile
        try:
            worker.send({"id": ident, "text": text, "rate_wpm": p.rate_wpm, "volume": p.volume,
                         "voice": p.voice})
        except OSError as err:
            raise SpeechError(f"pyttsx3 worker is gone ({err})") from err
        self._current = ident
        self._sent_at = time.monotonic()

    def stop(self) -> None:
        """Kill the worker's group (the sound stops) and start a fresh worker."""
        if self._current is None:
            return
        self._current = None
        if self._worker is not None:
            self._worker.kill()
            self._worker = None
        if not self.closed:  # start the next worker off the caller's path: stop returns at once
            self._spawner = threading.Thread(target=self._spawn_fresh, name="isana-pyttsx3-spawn",
                                             daemon=True)
            self._spawner.start()

    def is_speaking(self) -> bool:
        """Whether the last utterance has not ended; raises SpeechError if it failed."""
        ident, worker = self._current, self._worker
        if ident is None or worker is None:
            return False
        with worker.cond:
            if ident in worker.failures:
                self._current = None
                raise SpeechError(f"pyttsx3 could not speak: {worker.failures[ident]}")
            if ident in worker.ended:
                self._current = None
                return False
            if worker.dead:
                self._current = None
                raise SpeechError("pyttsx3 worker exited while speaking")
        return True

    def close(self) -> None:
        """Kill the worker; nothing is left running."""
        self.closed = True
        self._current = None
        if self._spawner is not None:
            self._spawner.join()
            self._spawner = None
        if self._worker is not None:
            self._worker.kill()
            self._worker = None
