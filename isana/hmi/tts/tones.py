"""Play the haptic cue's stereo tone (rendered by :func:`isana.guidance.cane.render_cue_tone`)."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
import wave
from pathlib import Path
from typing import TYPE_CHECKING

from isana.errors import BackendUnavailable, SpeechError
from isana.hmi.tts._proc import kill_group, no_audio_message, probe_audio_output, spawn_quiet

if TYPE_CHECKING:
    import numpy as np

__all__ = ["TonePlayer", "write_wav"]


def write_wav(path: str | Path, samples: np.ndarray, sample_rate_hz: int) -> Path:
    """Write float samples in [-1, 1], shape (n,) or (n, channels), as 16-bit PCM WAV."""
    import numpy as np

    data = np.asarray(samples, dtype=np.float64)
    if data.ndim == 1:
        data = data[:, None]
    if data.ndim != 2 or data.shape[1] not in (1, 2):
        raise ValueError(f"expected samples of shape (n,) or (n, 2), got {data.shape}")
    pcm = (np.clip(data, -1.0, 1.0) * 32767.0).round().astype("<i2")
    out = Path(path)
    with wave.open(str(out), "wb") as wav:
        wav.setnchannels(data.shape[1])
        wav.setsampwidth(2)
        wav.setframerate(int(sample_rate_hz))
        wav.writeframes(pcm.tobytes())
    return out


class TonePlayer:
    """Plays cue tones one at a time through paplay/aplay in its own process group."""

    def __init__(self, output: str | None = None) -> None:
        self.output = output or probe_audio_output()
        if self.output is None:
            raise BackendUnavailable(no_audio_message("cue tones"))
        exe = shutil.which("paplay" if self.output == "pulse" else "aplay")
        if exe is None:
            raise BackendUnavailable("cue tones: paplay/aplay not found: 'apt install pulseaudio-utils'")
        self._argv = [exe] + (["-q"] if exe.rsplit("/", 1)[-1] == "aplay" else [])
        self._dir = Path(tempfile.mkdtemp(prefix="isana-tone-"))
        self._proc: subprocess.Popen[bytes] | None = None
        self._n = 0

    def play(self, samples: np.ndarray, sample_rate_hz: int) -> None:
        """Cut the tone in progress and start this one."""
        self.stop()
        self._n += 1
        path = write_wav(self._dir / f"cue{self._n % 2}.wav", samples, sample_rate_hz)
        try:
            self._proc = spawn_quiet([*self._argv, str(path)])
        except OSError as err:
            raise SpeechError(f"cue tone could not be played ({err})") from err

    def is_playing(self) -> bool:
        """Whether a tone is still playing."""
        return self._proc is not None and self._proc.poll() is None

    def stop(self) -> None:
        """Cut the tone in progress."""
        kill_group(self._proc)
        self._proc = None

    def close(self) -> None:
        """Stop and remove the temporary files."""
        self.stop()
        for path in self._dir.glob("*.wav"):
            path.unlink()
        self._dir.rmdir()
