"""Bad recordings for ``isana asr``: exit 2 and one line naming the file; odd formats are converted."""

from __future__ import annotations

import json
import wave
from pathlib import Path

import pytest

from tests.hardening._cli import assert_bad_input, run_cli
from tests.hardening.conftest import JUNK


def _wav(p: Path, *, rate: int = 16000, channels: int = 1, width: int = 2, frames: int = 8000) -> Path:
    with wave.open(str(p), "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(width)
        w.setframerate(rate)
        w.writeframes(b"\0" * (frames * channels * width))
    return p


CASES = {
    "empty file": (lambda p, good: p.write_bytes(b""), "not a readable WAV"),
    "binary junk": (lambda p, good: p.write_bytes(JUNK), "not a readable WAV"),
    "only 'RIFF'": (lambda p, good: p.write_bytes(b"RIFF"), "not a readable WAV"),
    "header cut off": (lambda p, good: p.write_bytes(good.read_bytes()[:30]), "not a readable WAV"),
    "an MP3 renamed .wav": (lambda p, good: p.write_bytes(b"ID3\x04\x00\x00\x00\x00\x00\x00" + JUNK),
                            "not a readable WAV"),
    "no samples": (lambda p, good: _wav(p, frames=0), "holds no samples"),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_bad_recording_is_refused_in_one_line(case: str, tmp_path: Path, good_wav: Path,
                                                demo_map: Path) -> None:
    make, match = CASES[case]
    p = tmp_path / "command.wav"
    make(p, good_wav)
    assert_bad_input(run_cli("asr", p, "--map", demo_map, "--json"), p.name, match=match)


@pytest.mark.parametrize("fmt", [
    {"width": 1}, {"channels": 2}, {"rate": 44100}, {"rate": 8000},
], ids=["8-bit", "stereo", "44.1 kHz", "8 kHz"])
def test_an_unusual_but_valid_recording_is_converted_and_rejected_as_silence(
        fmt: dict[str, int], tmp_path: Path, demo_map: Path) -> None:
    p = _wav(tmp_path / "quiet.wav", **fmt)
    result = run_cli("asr", p, "--map", demo_map, "--json")
    assert result.code == 0, result.stderr
    assert json.loads(result.stdout)["intent"] is None  # silence is no command


def test_a_missing_recording_is_named(tmp_path: Path, demo_map: Path) -> None:
    assert_bad_input(run_cli("asr", tmp_path / "gone.wav", "--map", demo_map, "--json"), "gone.wav")


def test_a_bad_recording_without_a_map_is_still_one_line(tmp_path: Path) -> None:
    p = tmp_path / "command.wav"
    p.write_bytes(JUNK)
    assert_bad_input(run_cli("asr", p, "--json"), p.name, match="not a readable WAV")


def test_without_a_map_the_demo_building_is_used_and_nothing_is_said_on_stderr(
        tmp_path: Path, good_wav: Path) -> None:
    result = run_cli("asr", good_wav, "--json")
    assert result.code == 0
    assert result.stderr_lines == []
