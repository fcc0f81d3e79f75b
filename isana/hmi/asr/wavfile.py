"""A WAV reader that checks the header against limits before it reads or allocates anything.

The RIFF chunks are walked by hand: the ``fmt`` chunk's format, channel count, sample rate and
sample width, and the ``data`` chunk's size, are checked against :data:`WAV_LIMITS` first, so a
32 KB file declaring 2 Hz (hours of "audio" to resample) or a million channels is refused in one
line before any work. Streamed headers (espeak-ng's data size 0xFFFFFFFF) read to the end of file.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from isana.errors import InputFileError

__all__ = ["WAV_LIMITS", "WavHeader", "WavLimits", "read_wav_file"]

_PCM, _FLOAT, _EXTENSIBLE = 1, 3, 0xFFFE
_CONVERT = "convert with: sox IN.ext -r 16000 -c 1 -b 16 OUT.wav"


@dataclass(frozen=True, slots=True)
class WavLimits:
    """What a voice-command recording may be (one utterance, any common format)."""

    file_bytes_max: int = 64 * 1024 * 1024
    rate_hz_min: int = 8_000
    rate_hz_max: int = 192_000
    channels_max: int = 8
    duration_s_max: float = 60.0


WAV_LIMITS = WavLimits()


@dataclass(frozen=True, slots=True)
class WavHeader:
    """The checked ``fmt`` chunk and where the samples are."""

    fmt: int
    channels: int
    rate_hz: int
    bits: int
    data_offset: int
    data_bytes: int

    @property
    def frames(self) -> int:
        return self.data_bytes // (self.channels * self.bits // 8)


def read_wav_file(path: Path, limits: WavLimits = WAV_LIMITS) -> tuple[np.ndarray, int]:
    """(float32 mono samples in [-1, 1], rate in Hz), or InputFileError naming what is wrong."""
    size = path.stat().st_size
    if size > limits.file_bytes_max:
        raise InputFileError(f"{path}: {size} bytes is too big for one voice command "
                             f"(at most {limits.file_bytes_max // 2**20} MB); cut it to one utterance")
    with open(path, "rb") as f:
        raw = f.read()
    header = parse_header(raw, path, limits)
    data = raw[header.data_offset : header.data_offset + header.data_bytes]
    return _samples(data, header, path), header.rate_hz


def parse_header(raw: bytes, path: Path, limits: WavLimits = WAV_LIMITS) -> WavHeader:
    """The checked header of a RIFF/WAVE file held in ``raw``."""
    if len(raw) < 12 or raw[:4] != b"RIFF" or raw[8:12] != b"WAVE":
        raise InputFileError(f"{path}: not a readable WAV file (no RIFF/WAVE header); "
                             f"expected PCM or float WAV ({_CONVERT})")
    fmt: tuple[int, int, int, int] | None = None
    pos = 12
    while pos + 8 <= len(raw):
        cid, csize = raw[pos : pos + 4], struct.unpack_from("<I", raw, pos + 4)[0]
        body = pos + 8
        if cid == b"fmt ":
            fmt = _parse_fmt(raw[body : body + csize], path)
        elif cid == b"data":
            if fmt is None:
                break
            available = len(raw) - body
            return _check(WavHeader(*fmt, body, min(csize, available) if csize else available),
                          path, limits)
        pos = body + csize + (csize & 1)
    missing = "fmt" if fmt is None else "data"
    raise InputFileError(f"{path}: not a readable WAV file (no {missing} chunk; cut off?); "
                         f"expected PCM or float WAV ({_CONVERT})")


def _parse_fmt(body: bytes, path: Path) -> tuple[int, int, int, int]:
    if len(body) < 16:
        raise InputFileError(f"{path}: not a readable WAV file (fmt chunk of {len(body)} bytes)")
    tag, channels, rate, _byte_rate, _align, bits = struct.unpack_from("<HHIIHH", body)
    if tag == _EXTENSIBLE and len(body) >= 26:
        tag = struct.unpack_from("<H", body, 24)[0]  # the sub-format GUID's first two bytes
    if (tag, bits) not in {(_PCM, 8), (_PCM, 16), (_PCM, 24), (_PCM, 32), (_FLOAT, 32), (_FLOAT, 64)}:
        raise InputFileError(f"{path}: WAV format {tag} with {bits}-bit samples is not supported; "
                             f"expected 8/16/24/32-bit PCM or 32/64-bit float ({_CONVERT})")
    return tag, channels, rate, bits


def _check(h: WavHeader, path: Path, limits: WavLimits) -> WavHeader:
    if not 1 <= h.channels <= limits.channels_max:
        raise InputFileError(f"{path}: the WAV header says {h.channels} channels (1 to "
                             f"{limits.channels_max} allowed); {_CONVERT}")
    if not limits.rate_hz_min <= h.rate_hz <= limits.rate_hz_max:
        raise InputFileError(f"{path}: the WAV header says {h.rate_hz} Hz ({limits.rate_hz_min} to "
                             f"{limits.rate_hz_max} Hz allowed); {_CONVERT}")
    duration_s = h.frames / h.rate_hz
    if duration_s > limits.duration_s_max:
        raise InputFileError(f"{path}: {duration_s:.0f} s of audio is too long for one voice command "
                             f"(at most {limits.duration_s_max:.0f} s); cut it to one utterance")
    if h.frames == 0:
        raise InputFileError(f"{path}: the WAV file holds no samples")
    return h


def _samples(data: bytes, h: WavHeader, path: Path) -> np.ndarray:
    width = h.bits // 8
    n = h.frames * h.channels
    data = data[: n * width]
    if h.fmt == _FLOAT:
        x = np.frombuffer(data, dtype="<f4" if width == 4 else "<f8").astype(np.float64)
        if not np.all(np.isfinite(x)):
            raise InputFileError(f"{path}: the WAV file holds non-finite samples")
        x = np.clip(x, -1.0, 1.0)
    elif width == 1:
        x = (np.frombuffer(data, dtype=np.uint8).astype(np.float64) - 128.0) / 128.0
    elif width == 3:
        b = np.frombuffer(data, dtype=np.uint8).reshape(-1, 3).astype(np.int32)
        v = b[:, 0] | (b[:, 1] << 8) | (b[:, 2] << 16)
        x = (np.where(v >= 1 << 23, v - (1 << 24), v)).astype(np.float64) / float(1 << 23)
    else:
        dtype = "<i2" if width == 2 else "<i4"
        x = np.frombuffer(data, dtype=dtype).astype(np.float64) / float(1 << (8 * width - 1))
    x = x.reshape(-1, h.channels).mean(axis=1)
    return np.ascontiguousarray(x, dtype=np.float32)
