"""Bad recordings for ``isana asr``: exit 2 and one line naming the file; odd formats are converted."""

from __future__ import annotations

import json
import shutil
import struct
import time
import wave
from pathlib import Path

import numpy as np
import pytest

from isana.errors import InputFileError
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


# ------------------------------------------------------------------ issue 22: limits before work


def _header(rate: int, channels: int = 1, bits: int = 16, data_bytes: int = 32000, fmt: int = 1) -> bytes:
    block = channels * bits // 8
    fmt_chunk = struct.pack("<HHIIHH", fmt, channels, rate, (rate * block) % 2**32, block % 2**16, bits)
    body = b"WAVE" + b"fmt " + struct.pack("<I", 16) + fmt_chunk + b"data" + struct.pack("<I", data_bytes)
    return b"RIFF" + struct.pack("<I", min(len(body) + data_bytes, 2**32 - 1)) + body


LIMIT_CASES = {
    "1 Hz declared": (_header(1) + b"\1\0" * 16000, "says 1 Hz"),
    "3 Hz declared": (_header(3) + b"\1\0" * 16000, "says 3 Hz"),
    "4 GHz declared": (_header(4_000_000_000 // 8) + b"\1\0" * 16000, "Hz allowed"),
    "65535 channels": (_header(16000, channels=65535, data_bytes=131070) + b"\1" * 131070, "65535 channels"),
    "0 channels": (_header(16000, channels=0) + b"\1\0" * 16000, "0 channels"),
    "12-bit samples": (_header(16000, bits=12) + b"\1\0" * 16000, "12-bit samples is not supported"),
    "a-law": (_header(8000, bits=8, fmt=6) + b"\1" * 16000, "WAV format 6"),
    "no fmt chunk": (b"RIFF" + struct.pack("<I", 36) + b"WAVEdata" + struct.pack("<I", 4) + b"\0" * 4,
                     "no fmt chunk"),
}


@pytest.mark.parametrize("case", LIMIT_CASES, ids=list(LIMIT_CASES))
def test_header_limits_are_checked_before_any_work(case: str, tmp_path: Path) -> None:
    from isana.hmi.asr.audio import read_wav

    raw, match = LIMIT_CASES[case]
    p = tmp_path / "command.wav"
    p.write_bytes(raw)
    t0 = time.process_time()
    with pytest.raises(InputFileError, match=match) as err:
        read_wav(p)
    assert time.process_time() - t0 < 0.5
    assert str(p) in str(err.value) and "\n" not in str(err.value)


def test_a_long_or_big_recording_is_refused_before_it_is_read(tmp_path: Path) -> None:
    from isana.hmi.asr.audio import read_wav
    from isana.hmi.asr.wavfile import WAV_LIMITS

    long = tmp_path / "long.wav"
    long.write_bytes(_header(8000, data_bytes=8000 * 2 * 61) + b"\0" * (8000 * 2 * 61))
    with pytest.raises(InputFileError, match="61 s of audio is too long"):
        read_wav(long)
    big = tmp_path / "big.wav"
    with open(big, "wb") as f:
        f.write(_header(16000))
        f.truncate(WAV_LIMITS.file_bytes_max + 1)  # sparse: no disk used
    with pytest.raises(InputFileError, match="too big for one voice command"):
        read_wav(big)


def test_a_streamed_header_reads_to_the_end_of_the_file(tmp_path: Path) -> None:
    """espeak-ng's --stdout writes data size 0xFFFFFFFF: the samples that are there are read."""
    from isana.hmi.asr.audio import read_wav

    p = tmp_path / "streamed.wav"
    p.write_bytes(_header(22050, data_bytes=0xFFFFFFFF)[:-4] + struct.pack("<I", 0xFFFFFFFF)
                  + np.full(2205, 1000, dtype="<i2").tobytes())
    x, rate = read_wav(p)
    assert rate == 22050 and x.size == 2205 and x[0] == pytest.approx(1000 / 32768)


def test_150_mutated_recordings_give_samples_or_one_clear_error(tmp_path: Path) -> None:
    """Byte flips, truncations and header field overwrites: never another exception type."""
    from isana.hmi.asr.audio import read_wav

    rng = np.random.default_rng(22)
    good = _header(16000) + (np.sin(np.arange(16000) / 5.0) * 8000).astype("<i2").tobytes()
    outcomes = {"ok": 0, "refused": 0}
    for k in range(150):
        raw = bytearray(good)
        kind = k % 3
        if kind == 0:
            for i in rng.integers(0, 44, 3):
                raw[i] = int(rng.integers(0, 256))
        elif kind == 1:
            raw = raw[: int(rng.integers(0, 60))]
        else:
            at = int(rng.choice([4, 16, 20, 22, 24, 28, 32, 34, 40]))
            raw[at : at + 4] = struct.pack("<I", int(rng.integers(0, 2**32)))
        p = tmp_path / f"m{k}.wav"
        p.write_bytes(bytes(raw))
        try:
            x, rate = read_wav(p)
        except InputFileError as err:
            assert "\n" not in str(err) and str(p) in str(err)
            outcomes["refused"] += 1
        else:
            assert x.dtype == np.float32 and np.all(np.abs(x) <= 1.0) and 8000 <= rate <= 192000
            outcomes["ok"] += 1
    assert outcomes["refused"] > 50 and outcomes["ok"] > 10


def test_mutated_recordings_through_the_cli_exit_2_in_one_line(tmp_path: Path, demo_map: Path) -> None:
    raw = _header(2) + b"\1\0" * 16000
    p = tmp_path / "two_hz.wav"
    p.write_bytes(raw)
    assert_bad_input(run_cli("asr", p, "--map", demo_map, "--json"), p.name, match="says 2 Hz")


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")
def test_16_khz_speech_in_a_header_saying_8_khz_is_no_confident_command(tmp_path: Path,
                                                                         demo_map: Path) -> None:
    from tests.voice.evalset import synthesize

    speech = synthesize("go to the lobby", "en-us", 150).astype("<i2")
    pad = np.zeros(8000, dtype="<i2")
    data = np.concatenate([pad, speech, pad]).tobytes()
    lie = tmp_path / "lie.wav"
    lie.write_bytes(_header(8000, data_bytes=len(data)) + data)
    result = run_cli("asr", lie, "--map", demo_map, "--json")
    assert result.code == 0, result.stderr
    assert json.loads(result.stdout)["intent"] is None
    assert len(result.stderr_lines) == 1 and "header's 8000 Hz is likely wrong" in result.stderr_lines[0]
