"""A microphone stream that plays real espeak-ng speech, for push-to-talk tests without a sound card."""

from __future__ import annotations

import shutil
import subprocess
import wave
from pathlib import Path

import numpy as np
import pytest


def spoken(tmp_path: Path, phrase: str, rate_wpm: int = 150) -> tuple[np.ndarray, int]:
    """espeak-ng's default voice saying ``phrase``, with half a second of silence each side."""
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed")
    wav = tmp_path / "phrase.wav"
    subprocess.run(
        ["espeak-ng", "-w", str(wav), "-s", str(rate_wpm), phrase], check=True, capture_output=True
    )
    with wave.open(str(wav)) as fh:
        rate = fh.getframerate()
        speech = np.frombuffer(fh.readframes(fh.getnframes()), dtype=np.int16)
    quiet = np.zeros(rate // 2, dtype=np.int16)
    return np.concatenate([quiet, speech, quiet]), rate


def stream_factory(recordings: list[np.ndarray], rate_hz: int):
    """A ``PushToTalk`` stream factory: each recording starts hands the next one (the last
    one again once they run out) to the callback at once."""
    from isana.hmi.asr.audio import to_pcm16

    class FakeStream:
        def __init__(self, decoder_rate_hz, callback):
            self.rate_hz, self.callback = decoder_rate_hz, callback

        def start(self):
            audio = recordings.pop(0) if len(recordings) > 1 else recordings[0]
            pcm = to_pcm16(audio.astype(np.float32) / 32768.0, rate_hz, self.rate_hz)
            self.callback(pcm.reshape(-1, 1), len(pcm), None, None)

        def stop(self):
            pass

        def close(self):
            pass

    return FakeStream
