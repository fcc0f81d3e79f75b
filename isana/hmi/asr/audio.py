"""Audio in for the recognizers: WAV files of any common rate, resampled to 16 kHz mono int16."""

from __future__ import annotations

import math
import struct
import wave
from pathlib import Path

import numpy as np

from isana.errors import InputFileError

__all__ = ["DECODER_RATE_HZ", "read_wav", "to_pcm16"]

#: The rate both bundled acoustic models expect.
DECODER_RATE_HZ = 16_000


def read_wav(path: str | Path) -> tuple[np.ndarray, int]:
    """(float32 samples in [-1, 1], mono, rate in Hz) of a WAV file.

    Reads 8/16/24/32-bit integer PCM and 32/64-bit float WAV, any channel count (averaged).

    Raises:
        InputFileError: the file is missing, not a WAV file, or holds no samples.
    """
    p = Path(path)
    if not p.is_file():
        raise InputFileError(f"{p}: no such audio file; expected a WAV recording")
    try:
        from scipy.io import wavfile

        rate_hz, data = wavfile.read(p, mmap=False)
    except (ValueError, OSError, EOFError, struct.error) as err:  # struct.error: cut-off header
        samples = _read_with_wave_module(p)
        if samples is None:
            raise InputFileError(
                f"{p}: not a readable WAV file ({_one_line(err)}); "
                "expected PCM or float WAV (convert with: sox IN.ext -r 16000 -c 1 OUT.wav)"
            ) from None
        data, rate_hz = samples
    return _to_float_mono(np.asarray(data), p), int(rate_hz)


def _read_with_wave_module(path: Path) -> tuple[np.ndarray, int] | None:
    """Fallback for WAV headers scipy refuses (e.g. espeak-ng's streamed length 0xFFFFFFFF)."""
    try:
        with wave.open(str(path), "rb") as w:
            width = w.getsampwidth()
            channels = w.getnchannels()
            rate_hz = w.getframerate()
            raw = w.readframes(w.getnframes())
    except (wave.Error, EOFError, OSError):
        return None
    dtype = {1: np.uint8, 2: np.int16, 4: np.int32}.get(width)
    if dtype is None:
        return None
    usable = len(raw) - len(raw) % (width * channels)
    data = np.frombuffer(raw[:usable], dtype=dtype).reshape(-1, channels)
    return data, rate_hz


def _to_float_mono(data: np.ndarray, path: Path) -> np.ndarray:
    if data.size == 0:
        raise InputFileError(f"{path}: the WAV file holds no samples")
    if data.dtype == np.uint8:
        x = (data.astype(np.float32) - 128.0) / 128.0
    elif np.issubdtype(data.dtype, np.integer):
        x = data.astype(np.float32) / float(np.iinfo(data.dtype).max + 1)
    else:
        x = data.astype(np.float32)
    if x.ndim == 2:
        x = x.mean(axis=1)
    if not np.all(np.isfinite(x)):
        raise InputFileError(f"{path}: the WAV file holds non-finite samples")
    return np.ascontiguousarray(x, dtype=np.float32)


def to_pcm16(samples: np.ndarray, rate_hz: int, target_hz: int = DECODER_RATE_HZ) -> np.ndarray:
    """Mono int16 at ``target_hz``: resampled (polyphase), float input in [-1, 1] or int16.

    Raises:
        ValueError: the rate is not positive or the samples are not one- or two-dimensional.
    """
    if rate_hz <= 0:
        raise ValueError(f"sample rate must be positive, got {rate_hz} Hz")
    x = np.asarray(samples)
    if x.ndim == 2:
        x = x.mean(axis=1) if x.shape[1] <= 8 else x.mean(axis=0)
    if x.ndim != 1:
        raise ValueError(f"expected mono or multi-channel samples, got shape {x.shape}")
    if np.issubdtype(x.dtype, np.integer):
        x = x.astype(np.float32) / float(np.iinfo(x.dtype).max + 1)
    else:
        x = x.astype(np.float32)
    if rate_hz != target_hz and x.size:
        from scipy.signal import resample_poly

        g = math.gcd(int(rate_hz), int(target_hz))
        x = resample_poly(x, target_hz // g, int(rate_hz) // g).astype(np.float32)
    return np.clip(np.round(x * 32768.0), -32768, 32767).astype(np.int16)


def _one_line(err: BaseException) -> str:
    return " ".join(str(err).split()) or type(err).__name__
