"""The ``espeak`` backend: ``espeak-ng`` renders, a player child in its own session plays.

``espeak-ng -w`` renders an utterance to a WAV file in a few milliseconds; ``paplay`` (PulseAudio)
or ``aplay`` (ALSA) plays it in its own process group with its streams away from the terminal,
and ``stop`` kills that group with SIGKILL, which cuts the sound within one audio buffer. The
utterance counts as heard for its WAV duration plus ``tail_s``: a player's exit is no measure,
since players (and ``espeak-ng``'s own audio output) linger up to two seconds draining a
PulseAudio null sink (PITFALLS.md). Without either player, ``espeak-ng`` plays by itself.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
import time
import wave
from pathlib import Path
from typing import IO

from isana.errors import BackendUnavailable, SpeechError
from isana.hmi.tts._proc import (
    kill_group,
    no_audio_message,
    private_log,
    probe_audio_output,
    read_log,
    spawn_quiet,
)
from isana.hmi.tts.profile import VoiceProfile

__all__ = ["EspeakSpeech", "player_argv", "wav_duration_s"]

#: words espeak-ng writes to stderr when it has no usable sound device (it still exits 0).
_AUDIO_FAILURE_MARKS = ("ALSA lib", "cannot open", "Connection refused", "audio device", "pa_simple")
_RENDER_TIMEOUT_S = 10.0


def wav_duration_s(path: str | Path) -> float:
    """Length of a WAV file, seconds."""
    with wave.open(str(path), "rb") as wav:
        return wav.getnframes() / float(wav.getframerate())


def player_argv(output: str, sink: str | None = None) -> list[str] | None:
    """The command that plays a WAV file on ``output`` ("pulse" or "alsa"), or None if missing."""
    if output == "pulse":
        exe = shutil.which("paplay")
        if exe is None:
            return None
        argv = [exe, "--client-name=isana", "--stream-name=isana-speech"]
        return [*argv, f"--device={sink}"] if sink else argv
    exe = shutil.which("aplay")
    return [exe, "-q"] if exe else None


class EspeakSpeech:
    """Speak through ``espeak-ng``; one player process group per utterance."""

    name = "espeak"

    def __init__(self, profile: VoiceProfile | None = None, output: str | None = None,
                 sink: str | None = None, tail_s: float = 0.25) -> None:
        self.profile = profile or VoiceProfile()
        exe = shutil.which("espeak-ng") or shutil.which("espeak")
        if exe is None:
            raise BackendUnavailable(
                "espeak-ng is not installed: 'apt install espeak-ng', or use the 'text' speech backend"
            )
        self._espeak: str = exe
        self.output = output or probe_audio_output()
        if self.output is None:
            raise BackendUnavailable(no_audio_message("espeak-ng"))
        self.sink = sink
        self.tail_s = tail_s
        self._player = player_argv(self.output, sink)
        self._dir = Path(tempfile.mkdtemp(prefix="isana-espeak-"))
        self._proc: subprocess.Popen[bytes] | None = None
        self._log: IO[bytes] | None = None
        self._started_s = 0.0
        self._duration_s: float | None = None
        self._stopped = False
        self._text = ""
        self._n = 0
        self.closed = False

    def apply_profile(self, profile: VoiceProfile) -> None:
        """Use ``profile`` (rate, volume, voice) from the next utterance on."""
        self.profile = profile

    def voice_args(self) -> list[str]:
        """espeak-ng flags for the profile: voice, words per minute, amplitude, pitch."""
        p = self.profile
        return ["-v", p.voice, "-s", str(round(p.rate_wpm)), "-a", str(round(p.volume * 200)),
                "-p", str(round(p.pitch * 99))]

    @property
    def pid(self) -> int | None:
        """Process group id of the utterance in progress (for tests and the benchmark)."""
        return self._proc.pid if self._proc is not None else None

    @property
    def duration_hint_s(self) -> float | None:
        """Audio length of the utterance in progress, when known."""
        return self._duration_s

    def render(self, text: str, path: Path) -> float:
        """Render ``text`` to a WAV file with the profile's voice; returns its duration."""
        log = private_log()
        try:
            done = subprocess.run(
                [self._espeak, *self.voice_args(), "-w", str(path), "--stdin"],
                input=text.encode("utf-8"), stdout=subprocess.DEVNULL, stderr=log,
                timeout=_RENDER_TIMEOUT_S, check=False, start_new_session=True,
            )
            if done.returncode != 0 or not path.is_file():
                raise SpeechError(f"espeak-ng could not render {text[:40]!r}: exit status "
                                  f"{done.returncode} {read_log(log)}".strip())
        except subprocess.TimeoutExpired:
            raise SpeechError(f"espeak-ng took over {_RENDER_TIMEOUT_S:g} s to render {text[:40]!r}") \
                from None
        except OSError as err:
            raise SpeechError(f"espeak-ng could not be started ({err})") from err
        finally:
            log.close()
        return wav_duration_s(path)

    def say(self, text: str) -> None:
        """Start ``text``; returns once the player has started (after a few ms of rendering)."""
        if self.closed:
            raise SpeechError("espeak-ng speech was closed")
        self.stop()
        self._stopped = False
        self._text = text
        self._log = private_log()
        try:
            if self._player is None:  # espeak-ng plays by itself; its exit marks the end
                self._duration_s = None
                self._proc = spawn_quiet([self._espeak, *self.voice_args(), "--stdin"],
                                         stdin=subprocess.PIPE, stderr=self._log)
                assert self._proc.stdin is not None
                self._proc.stdin.write(text.encode("utf-8") + b"\n")
                self._proc.stdin.close()
            else:
                self._n += 1
                path = self._dir / f"u{self._n % 2}.wav"
                self._duration_s = self.render(text, path)
                self._proc = spawn_quiet([*self._player, str(path)], stderr=self._log)
        except OSError as err:
            self.stop()
            raise SpeechError(f"espeak-ng speech could not be started ({err})") from err
        except SpeechError:
            self.stop()  # the render failed: release the child's stderr file now, not at exit
            raise
        self._started_s = time.monotonic()

    def stop(self) -> None:
        """Kill the player's process group now."""
        if self._proc is not None:
            self._stopped = True
            kill_group(self._proc)
        self._release()

    def is_speaking(self) -> bool:
        """Whether the utterance is still heard; raises SpeechError when the player failed."""
        proc = self._proc
        if proc is None:
            return False
        if proc.poll() is None:
            heard_s = time.monotonic() - self._started_s
            if self._duration_s is None or heard_s < self._duration_s + self.tail_s:
                return True
            kill_group(proc)  # the sound is over; the player is only draining the sink
            self._release()
            return False
        failure = self._failure(proc.returncode)
        self._release()
        if failure:
            raise SpeechError(f"espeak-ng speech could not play {self._text[:40]!r}: {failure}")
        return False

    def close(self) -> None:
        """Stop and remove the temporary files."""
        self.stop()
        if not self.closed:
            for path in self._dir.glob("*.wav"):
                path.unlink()
            self._dir.rmdir()
        self.closed = True

    def _failure(self, returncode: int | None) -> str:
        if self._stopped:
            return ""
        text = read_log(self._log)
        if returncode not in (0, None):
            return f"exit status {returncode}" + (f": {text}" if text else "")
        if any(mark in text for mark in _AUDIO_FAILURE_MARKS):
            return text
        return ""

    def _release(self) -> None:
        if self._proc is not None and self._proc.stdin is not None:
            self._proc.stdin.close()
        self._proc = None
        if self._log is not None:
            self._log.close()
            self._log = None
