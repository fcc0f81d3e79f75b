"""``isana asr --hands-free``: a long recording cut into utterances; only wake-word commands count."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import wave

import numpy as np
import pytest

pytestmark = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")


def _recording(path, phrases) -> None:
    from tests.voice.evalset import synthesize

    rng = np.random.default_rng(12)
    parts = [rng.normal(0, 30, 24_000)]
    for text, voice in phrases:
        parts += [synthesize(text, voice, 150), rng.normal(0, 30, 20_000)]
    pcm = np.clip(np.concatenate(parts), -32768, 32767).astype(np.int16)
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(16_000)
        w.writeframes(pcm.tobytes())


def _asr(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "isana", "asr", *args], check=False, capture_output=True,
                          text=True, timeout=120)


def test_hands_free_lines_give_each_utterance_its_time_and_whether_it_woke(tmp_path) -> None:
    pytest.importorskip("pocketsphinx")
    wav = tmp_path / "stream.wav"
    _recording(wav, [("the coffee machine is broken again", "en-gb"), ("isana where am i", "en-us"),
                     ("take me to the lobby", "en-us")])
    done = _asr("--hands-free", "--json", str(wav))
    assert done.returncode == 0, done.stderr
    lines = [json.loads(line) for line in done.stdout.splitlines()]
    assert len(lines) == 3, lines
    assert [line["woke"] for line in lines] == [False, True, False]
    assert lines[1]["intent"] == {"action": "where_am_i"}
    assert lines[0]["intent"] is None and lines[2]["intent"] is None  # "take me to the lobby": no wake
    assert 1.3 <= lines[0]["start_s"] < lines[0]["end_s"] <= lines[1]["start_s"] < lines[1]["end_s"]
    assert set(lines[0]) == {"file", "start_s", "end_s", "woke", "text", "intent", "confirm_first"}


def test_a_recording_of_room_tone_only_says_so_on_stderr(tmp_path) -> None:
    wav = tmp_path / "quiet.wav"
    _recording(wav, [])
    done = _asr("--hands-free", str(wav))
    assert done.returncode == 0 and done.stdout == ""
    assert "no speech found above the recording's noise floor" in done.stderr
