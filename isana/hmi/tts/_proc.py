"""Child processes that never touch the terminal, and probes for an audio output.

Every child gets ``/dev/null`` or a private pipe/file for its standard streams and its own
process group (session), so killing the group cuts the synthesizer *and* the player it feeds.
"""

from __future__ import annotations

import contextlib
import glob
import os
import shutil
import signal
import subprocess
import tempfile
from collections.abc import Sequence
from typing import IO

__all__ = [
    "alsa_playback_devices",
    "kill_group",
    "no_audio_message",
    "private_log",
    "probe_audio_output",
    "pulse_available",
    "read_log",
    "spawn_quiet",
]


def pulse_available(timeout_s: float = 2.0) -> bool:
    """Whether a PulseAudio (or PipeWire-pulse) server answers ``pactl info`` in time."""
    pactl = shutil.which("pactl")
    if pactl is None:
        return False
    try:
        done = subprocess.run(
            [pactl, "info"], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, timeout=timeout_s, check=False, start_new_session=True,
        )
    except (subprocess.TimeoutExpired, OSError):
        return False
    return done.returncode == 0


def alsa_playback_devices() -> list[str]:
    """ALSA playback device nodes (``/dev/snd/pcmC*D*p``) present on this machine."""
    return sorted(glob.glob("/dev/snd/pcmC*D*p"))


def probe_audio_output() -> str | None:
    """``"pulse"`` when a PulseAudio server answers, ``"alsa"`` when a playback device exists."""
    if pulse_available():
        return "pulse"
    if alsa_playback_devices():
        return "alsa"
    return None


def no_audio_message(what: str) -> str:
    """The one-line explanation given when there is nowhere to play sound."""
    return (
        f"{what}: no audio output (no PulseAudio server answers 'pactl info' and there is no ALSA "
        "playback device in /dev/snd); start PulseAudio ('pulseaudio -D') or use the 'text' speech backend"
    )


def spawn_quiet(argv: Sequence[str], *, stdin: int | IO[bytes] | None = subprocess.DEVNULL,
                stdout: int | IO[bytes] | None = subprocess.DEVNULL,
                stderr: IO[bytes] | int | None = None, process_group: int | None = None,
                env: dict[str, str] | None = None) -> subprocess.Popen[bytes]:
    """Start ``argv`` with its streams away from the terminal, in a new or given process group."""
    if stderr is None:
        stderr = subprocess.DEVNULL
    if process_group is None:
        return subprocess.Popen(list(argv), stdin=stdin, stdout=stdout, stderr=stderr, close_fds=True,
                                env=env, start_new_session=True)
    return subprocess.Popen(list(argv), stdin=stdin, stdout=stdout, stderr=stderr, close_fds=True,
                            env=env, process_group=process_group)


def kill_group(proc: subprocess.Popen[bytes] | None, timeout_s: float = 1.0) -> None:
    """Kill ``proc``'s whole process group at once (SIGKILL) and reap ``proc``."""
    if proc is None:
        return
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
        with contextlib.suppress(ProcessLookupError):
            proc.kill()
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=timeout_s)


def private_log() -> IO[bytes]:
    """An anonymous temporary file to catch a child's stderr (read back on failure)."""
    return tempfile.TemporaryFile(prefix="isana-tts-")


def read_log(fh: IO[bytes] | None, limit: int = 400) -> str:
    """The first ``limit`` characters written to ``fh``, one line."""
    if fh is None:
        return ""
    try:
        fh.flush()
        fh.seek(0)
        text = fh.read(4096).decode("utf-8", "replace")
    except (OSError, ValueError):
        return ""
    return " ".join(text.split())[:limit]
