"""The cane's vibration motors as a stereo tone: the side to turn toward buzzes, louder the
farther off the heading is (the optional audio rendering of the haptic cue).

Each new cue is written to a small WAV in a private temporary folder and played by ``paplay``
(PulseAudio) or ``aplay`` (ALSA) in its own process group with its streams redirected; the
previous tone is cut first. Without an audio output :func:`open_cue_tone` raises
``BackendUnavailable`` at once; nothing waits on an absent device.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any

from isana.errors import BackendUnavailable
from isana.types import HapticCue

__all__ = ["CueTone", "open_cue_tone"]

SAMPLE_RATE_HZ = 22050


class CueTone:
    """Plays cues as short stereo buzzes; only a changed cue (side, intensity step) sounds."""

    def __init__(self, player: list[str], folder: Path | None = None) -> None:
        self.player = player
        self._dir = tempfile.TemporaryDirectory(prefix="isana-tone-") if folder is None else None
        self.folder = Path(self._dir.name) if self._dir is not None else Path(folder)  # type: ignore[arg-type]
        self._proc: subprocess.Popen[bytes] | None = None
        self._last: tuple[str, int] | None = None
        self.played = 0
        self.bumps = 0

    def play(self, cue: HapticCue | None) -> bool:
        """Sound ``cue`` unless it is the one sounding (intensity in tenths); True when played."""
        from isana.guidance.cane import render_cue_tone
        from isana.hmi.tts._proc import kill_group, spawn_quiet
        from isana.hmi.tts.tones import write_wav

        if cue is None or cue.side == "none":
            self._last = None
            return False
        key = (cue.side, round(cue.intensity * 10))
        if key == self._last:
            return False
        self._last = key
        kill_group(self._proc)
        path = self.folder / f"cue-{cue.side}-{key[1]}.wav"
        if not path.exists():
            write_wav(path, render_cue_tone(cue, sample_rate_hz=SAMPLE_RATE_HZ), SAMPLE_RATE_HZ)
        self._proc = spawn_quiet([*self.player, str(path)])
        self.played += 1
        return True

    def bump(self) -> bool:
        """The bump cue of a blocked step (both motors knock once); the heading cue that was
        sounding is cut and sounds again at its next change. True when played."""
        from isana.guidance.cane import render_bump_tone
        from isana.hmi.tts._proc import kill_group, spawn_quiet
        from isana.hmi.tts.tones import write_wav

        kill_group(self._proc)
        self._last = None
        path = self.folder / "bump.wav"
        if not path.exists():
            write_wav(path, render_bump_tone(sample_rate_hz=SAMPLE_RATE_HZ), SAMPLE_RATE_HZ)
        self._proc = spawn_quiet([*self.player, str(path)])
        self.bumps += 1
        return True

    def close(self) -> None:
        """Stop the tone and remove the temporary files."""
        from isana.hmi.tts._proc import kill_group

        kill_group(self._proc)
        self._proc = None
        if self._dir is not None:
            self._dir.cleanup()


def open_cue_tone(**kwargs: Any) -> CueTone:
    """A tone player on this machine's audio output, or BackendUnavailable saying why."""
    from isana.hmi.tts._proc import no_audio_message, probe_audio_output

    output = probe_audio_output()
    if output is None:
        raise BackendUnavailable(no_audio_message("cane tone"))
    exe = shutil.which("paplay" if output == "pulse" else "aplay")
    if exe is None:
        tool = "pulseaudio-utils (paplay)" if output == "pulse" else "alsa-utils (aplay)"
        raise BackendUnavailable(f"cane tone: {tool} is not installed; apt install it")
    return CueTone([exe] if output == "pulse" else [exe, "-q"], **kwargs)
