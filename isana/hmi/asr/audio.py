"""Audio in for the recognizers: WAV files of any common rate, resampled to 16 kHz mono int16."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from isana.errors import InputFileError
from isana.hmi.asr.wavfile import read_wav_file

__all__ = [
    "DECODER_RATE_HZ",
    "LOWEST_VOICE_F0_HZ",
    "frame_energy_db",
    "median_f0_hz",
    "read_wav",
    "to_pcm16",
    "trim_to_loudest_speaker",
]

#: A voice whose median pitch is below this is no human voice at the declared rate: the file's
#: header most likely states a rate lower than the recording's (16 kHz speech labelled 8 kHz
#: sounds an octave down, a man at about 50 Hz). Bass voices speak at 65 Hz and up.
LOWEST_VOICE_F0_HZ = 62.0

#: The rate both bundled acoustic models expect.
DECODER_RATE_HZ = 16_000


def read_wav(path: str | Path) -> tuple[np.ndarray, int]:
    """(float32 samples in [-1, 1], mono, rate in Hz) of a WAV file.

    Reads 8/16/24/32-bit integer PCM and 32/64-bit float WAV, up to 8 channels (averaged); the
    header is checked against :data:`~isana.hmi.asr.wavfile.WAV_LIMITS` (rate, channels,
    duration, size) before anything is read into memory or resampled.

    Raises:
        InputFileError: the file is missing, not a WAV file, outside the limits, or holds no samples.
    """
    p = Path(path)
    if not p.is_file():
        raise InputFileError(f"{p}: no such audio file; expected a WAV recording")
    try:
        return read_wav_file(p)
    except OSError as err:
        raise InputFileError(f"{p}: cannot read the WAV file ({_one_line(err)})") from None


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


def frame_energy_db(pcm: np.ndarray) -> np.ndarray:
    """Log energy of each 10 ms decoder frame (25.6 ms windows, as PocketSphinx's front end uses)."""
    x = pcm.astype(np.float32)
    hop, win = 160, 410
    n = max((len(x) - win) // hop + 1, 0)
    if n == 0:
        return np.zeros(0, dtype=np.float32)
    idx = np.arange(win)[None, :] + hop * np.arange(n)[:, None]
    power = np.mean(x[idx] ** 2, axis=1)
    return (10.0 * np.log10(power + 1.0)).astype(np.float32)


def trim_to_loudest_speaker(pcm: np.ndarray, within_db: float, margin_s: float = 0.2) -> np.ndarray:
    """The samples from the first to the last frame within ``within_db`` of the loudest speech.

    Energy end pointing for a speaker close to the microphone: room noise and other, farther
    voices before and after the command are cut (the decoder would otherwise turn them into
    words); ``margin_s`` is kept either side for soft word edges. The loud level is the 99th
    percentile of the 10 ms frame energies.
    """
    energy = frame_energy_db(pcm)
    if energy.size == 0:
        return pcm
    loud = np.flatnonzero(energy > float(np.percentile(energy, 99)) - within_db)
    keep = int(margin_s * 100)
    start = max(int(loud[0]) - keep, 0) * 160
    end = min((int(loud[-1]) + keep) * 160 + 410, pcm.size)
    return pcm[start:end]


def median_f0_hz(samples: np.ndarray, rate_hz: int) -> float | None:
    """The median pitch of the voiced, loudest 30 % of 80 ms frames; None when too little is voiced.

    Autocorrelation normalized by the overlap (so the true period is not beaten by its
    harmonics), searched between 40 and 400 Hz.
    """
    x = np.asarray(samples, dtype=np.float64)
    win, hop = int(0.08 * rate_hz), int(0.01 * rate_hz)
    lo, hi = int(rate_hz / 400), int(rate_hz / 40)
    if x.size < win or hi >= win or lo < 1:
        return None
    n = min((x.size - win) // hop + 1, 6000)
    frames = x[np.arange(win)[None, :] + hop * np.arange(n)[:, None]] * np.hanning(win)
    energy = (frames**2).mean(axis=1)
    loud = frames[energy > max(np.percentile(energy, 70), 1e-12)]
    if len(loud) < 5:
        return None
    loud = loud - loud.mean(axis=1, keepdims=True)
    ac = np.fft.irfft(np.abs(np.fft.rfft(loud, 2 * win, axis=1)) ** 2, axis=1)[:, :win]
    ac = ac / (win - np.arange(win))[None, :]
    ok = ac[:, 0] > 0
    ac = ac[ok] / ac[ok, :1]
    lags = lo + np.argmax(ac[:, lo:hi], axis=1)
    voiced = ac[np.arange(len(lags)), lags] > 0.5
    if voiced.sum() < 5:
        return None
    return float(np.median(rate_hz / lags[voiced]))


def _one_line(err: BaseException) -> str:
    return " ".join(str(err).split()) or type(err).__name__
