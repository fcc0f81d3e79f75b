"""The cane tone: real WAVs with the buzz on the side to turn toward, played on a real sink."""

from __future__ import annotations

import wave

import numpy as np
import pytest

from isana.errors import BackendUnavailable
from isana.hmi.cue_tone import CueTone, open_cue_tone
from isana.types import HapticCue


def channels(path) -> np.ndarray:
    with wave.open(str(path)) as fh:
        assert fh.getnchannels() == 2
        return np.frombuffer(fh.readframes(fh.getnframes()), dtype=np.int16).reshape(-1, 2)


def test_a_left_cue_buzzes_the_left_channel_only_and_louder_when_farther_off(tmp_path):
    tone = CueTone(["true"], folder=tmp_path)
    assert tone.play(HapticCue("left", 0.3, 0.5))
    weak = channels(next(tmp_path.glob("cue-left-3.wav")))
    assert tone.play(HapticCue("left", 0.9, 1.5))
    strong = channels(next(tmp_path.glob("cue-left-9.wav")))
    assert np.abs(weak[:, 1]).max() == 0 and np.abs(weak[:, 0]).max() > 0
    assert np.abs(strong[:, 0]).max() > np.abs(weak[:, 0]).max()
    tone.close()


def test_an_unchanged_cue_is_not_played_again_and_on_heading_is_silent(tmp_path):
    tone = CueTone(["true"], folder=tmp_path)
    assert tone.play(HapticCue("right", 0.5, -0.8))
    assert not tone.play(HapticCue("right", 0.52, -0.82))
    assert not tone.play(HapticCue("none", 0.0, 0.0))
    assert tone.play(HapticCue("right", 0.5, -0.8))
    assert tone.played == 2
    tone.close()


def test_the_tone_reaches_a_real_null_sink_on_the_left_channel(null_sink):
    """paplay plays the buzz; parec on the sink's monitor hears it on the left channel only."""
    import subprocess
    import threading
    import time

    rec = subprocess.Popen(["parec", "-d", f"{null_sink}.monitor", "--raw", "--format=s16le",
                            "--rate=22050", "--channels=2", "--latency-msec=20"],
                           stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    chunks: list[bytes] = []

    def read() -> None:
        assert rec.stdout is not None
        while chunk := rec.stdout.read(4096):
            chunks.append(chunk)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        time.sleep(0.8)  # parec needs a moment before it hears anything
        try:
            tone = open_cue_tone()
        except BackendUnavailable as err:
            pytest.skip(f"no audio output here: {err}")
        assert tone.play(HapticCue("left", 0.9, 1.2))
        tone._proc.wait(timeout=10)  # the buzz has been played
        time.sleep(0.5)
        tone.close()
    finally:
        rec.kill()
        rec.wait()
        reader.join(timeout=2)
        assert rec.stdout is not None
        rec.stdout.close()
    data = b"".join(chunks)
    samples = np.frombuffer(data[: len(data) // 4 * 4], dtype=np.int16).reshape(-1, 2)
    assert len(samples) > 0, "parec heard nothing at all"
    assert np.abs(samples[:, 0]).max() > 1000, "nothing reached the sink's left channel"
    assert np.abs(samples[:, 1]).max() < np.abs(samples[:, 0]).max() / 10
