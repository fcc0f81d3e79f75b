"""Signal clean-up before PocketSphinx decodes: hum high-pass, steady-noise subtraction, room tone.

All work on 16 kHz mono int16 (the decoder's input) and return the same.

- :func:`highpass`: mains hum and fan rumble carry no speech but dominate the cepstral mean.
- :func:`suppress_stationary_noise`: spectral subtraction of a steady noise (off by default).
- :func:`speaker_span`: where the speaker holding the push-to-talk key talks when other voices
  fill the rest of the recording (babble): the stretch of most energy above a bar between the
  recording's floor and its loudest speech, so babble in the lead-in and tail is not decoded.
- :func:`pad_with_room_tone`: quiet before and after the speech, *shaped like the recording's own
  quietest part*. The decoder needs silence around a command (speech clipped by an early
  push-to-talk release must still start and end in silence), but a flat (white) pad in a room with
  low-frequency noise (HVAC, traffic) is a hiss the noise itself does not have: the step from the
  pad into the room's noise sounded like a fricative, and the decoder heard "find ..." before
  nearly every command (tuning set, HVAC at 5 dB: 3 of 31 right hypotheses with the white pad,
  26 with the shaped one).
"""

from __future__ import annotations

import numpy as np

__all__ = ["highpass", "pad_with_room_tone", "speaker_span", "suppress_stationary_noise"]

RATE_HZ = 16_000
#: Frames the quiet part of a recording is measured on (32 ms, half overlapping).
_WIN, _HOP = 512, 256
#: The room tone's level: the 10th percentile of the frames' deviation, kept within these bounds
#: (digital silence gets a faint hiss; a loud floor is not copied at full strength).
_TONE_MIN, _TONE_MAX = 3.0, 300.0


#: Speaker span (:func:`speaker_span`): energy smoothed over this many 10 ms frames (150 ms: a
#: syllable; other voices' short bursts average out); the bar at this share of the way from the
#: floor (10th percentile) to the loudest speech (99th); used only when the smoothed loudest
#: speech is less than SPAN_FLOOR_DB above the floor (a quiet room keeps the peak-relative rule).
SPAN_SMOOTH_FRAMES = 15
SPAN_BAR_SHARE = 0.4
SPAN_FLOOR_DB = 30.0
#: ... and only when the level outside that stretch moves (its median at least this far above its
#: 10th percentile: other voices come and go); steady noise (fans, hiss, pink: 0.5-1.3 dB) keeps
#: the peak-relative rule, which cut soft word ends less there (tuning set, pink 10 and 5 dB).
SPAN_MIN_SPREAD_DB = 2.0
#: Kept either side of the stretch (the peak-relative rule keeps 0.2 s, which in babble is 0.2 s
#: of other voices).
SPAN_MARGIN_S = 0.1


def speaker_span(
    energy_db: np.ndarray,
    *,
    smooth_frames: int = SPAN_SMOOTH_FRAMES,
    bar_share: float = SPAN_BAR_SHARE,
    floor_db: float = SPAN_FLOOR_DB,
    min_spread_db: float = SPAN_MIN_SPREAD_DB,
) -> tuple[int, int] | None:
    """(first, last) 10 ms frame of the speaker's stretch, or None when the floor is far below.

    In a recording whose floor is near the speech (other voices, loud noise), first-to-last frame
    above a bar keeps every burst of the other voices that reaches it, before and after the
    command: with babble at 10 dB the whole recording was decoded and other voices became words
    ("pardon" -> "go to information desk"). Here the frame energies are smoothed over
    ``smooth_frames``, the bar set ``bar_share`` of the way from the floor (10th percentile) to
    the loudest speech (99th), and the span is the contiguous stretch with the largest sum of
    (smoothed energy - bar): the command, with the pauses between its words (short dips below the
    bar cost less than its words bring), but not a burst of babble beyond a longer gap. Levels are
    the recording's own. None (the peak-relative rule of
    :func:`isana.hmi.asr.audio.trim_to_loudest_speaker` decides) when the smoothed loudest speech
    is ``floor_db`` or more above the floor (a quiet room), or when the level outside the stretch
    is steady (its median less than ``min_spread_db`` above its 10th percentile: fans, hiss).
    """
    from scipy.ndimage import uniform_filter1d

    if energy_db.size == 0:
        return None
    power = 10.0 ** (energy_db.astype(np.float64) / 10.0)
    smooth = 10.0 * np.log10(uniform_filter1d(power, max(int(smooth_frames), 1)) + 1e-9)
    peak, floor = np.percentile(smooth, [99, 10])
    if peak - floor >= floor_db:
        return None
    gain = smooth - (floor + bar_share * (peak - floor))
    # the largest-sum contiguous stretch (Kadane)
    best, best_a, best_b, run, run_a = -np.inf, 0, 0, 0.0, 0
    for i, v in enumerate(gain.tolist()):
        if run <= 0.0:
            run, run_a = v, i
        else:
            run += v
        if run > best:
            best, best_a, best_b = run, run_a, i
    edge = int(SPAN_MARGIN_S * 100)
    outside = np.r_[smooth[: max(best_a - edge, 0)], smooth[best_b + edge + 1 :]]
    if outside.size < 2 * edge or float(np.subtract(*np.percentile(outside, [50, 10]))) < min_spread_db:
        return None
    return best_a, best_b


def highpass(pcm: np.ndarray, cutoff_hz: float) -> np.ndarray:
    """Mains hum and fan rumble removed below ``cutoff_hz`` (4th-order Butterworth, zero phase)."""
    from scipy.signal import butter, sosfiltfilt

    if pcm.size < 64:
        return pcm
    sos = butter(4, cutoff_hz, btype="highpass", fs=RATE_HZ, output="sos")
    y = sosfiltfilt(sos, pcm.astype(np.float64))
    return np.clip(np.round(y), -32768, 32767).astype(np.int16)


def suppress_stationary_noise(pcm: np.ndarray, strength: float, floor: float = 0.1) -> np.ndarray:
    """Spectral subtraction of a steady noise (hum, fans, hiss) estimated by minimum statistics.

    The noise power of each frequency is its 20th percentile over the utterance's 32 ms frames
    (speech comes and goes, steady noise stays); ``strength`` times it is subtracted from each
    frame's power, never below ``floor`` of the frame's own power (less musical noise).
    """
    from scipy.signal import istft, stft

    if pcm.size < 2048:
        return pcm
    x = pcm.astype(np.float64)
    _f, _t, spec = stft(x, fs=RATE_HZ, nperseg=512, noverlap=384)
    power = np.abs(spec) ** 2
    noise = np.percentile(power, 20, axis=1, keepdims=True)
    gain = np.sqrt(np.maximum(1.0 - strength * noise / np.maximum(power, 1e-12), floor**2))
    _t2, y = istft(spec * gain, fs=RATE_HZ, nperseg=512, noverlap=384)
    y = y[: x.size]
    if y.size < x.size:
        y = np.pad(y, (0, x.size - y.size))
    return np.clip(np.round(y), -32768, 32767).astype(np.int16)


def quiet_spectrum(pcm: np.ndarray) -> tuple[float, np.ndarray | None]:
    """(level, magnitude spectrum) of the recording's quietest 10 % of 32 ms frames.

    The level is their deviation (int16 units) within the room-tone bounds; the spectrum is None
    when the recording is too short to measure or digitally silent there.
    """
    x = pcm.astype(np.float64)
    if x.size < 2 * _WIN:
        return _TONE_MIN, None
    n = (x.size - _WIN) // _HOP + 1
    frames = x[np.arange(_WIN)[None, :] + _HOP * np.arange(n)[:, None]]
    std = frames.std(axis=1)
    cut = float(np.percentile(std, 10))
    level = min(max(cut, _TONE_MIN), _TONE_MAX)
    quiet = frames[std <= cut] * np.hanning(_WIN)
    mag = np.sqrt(np.mean(np.abs(np.fft.rfft(quiet, axis=1)) ** 2, axis=0))
    return level, (mag if float(mag.max()) > 0 else None)


def pad_with_room_tone(pcm: np.ndarray, pad_s: float, seed: int = 0, *, white: bool = False) -> np.ndarray:
    """``pad_s`` seconds of room tone before and after, with the recording's quiet part's spectrum.

    Noise of the level and spectral shape of :func:`quiet_spectrum` (white when there is no quiet
    part to copy), from a fixed seed so decoding stays reproducible. ``white=True``: the pad
    shipped until 2026-12-25 (flat noise at the 10th percentile of the 10 ms frames' deviation).
    """
    n_pad = int(pad_s * RATE_HZ)
    if n_pad == 0:
        return pcm
    if white:
        return _white_pad(pcm, n_pad, seed)
    level, mag = quiet_spectrum(pcm)
    rng = np.random.default_rng(seed)
    freqs = np.fft.rfftfreq(n_pad, 1.0 / RATE_HZ)
    shape = (
        np.interp(freqs, np.fft.rfftfreq(_WIN, 1.0 / RATE_HZ), mag) + 1e-3 * float(mag.max())
        if mag is not None
        else np.ones(freqs.size)
    )

    def tone() -> np.ndarray:
        spec = (rng.normal(size=freqs.size) + 1j * rng.normal(size=freqs.size)) * shape
        y = np.fft.irfft(spec, n_pad)
        return y / (y.std() + 1e-12) * level

    padded = np.concatenate([tone(), pcm.astype(np.float64), tone()])
    return np.clip(np.round(padded), -32768, 32767).astype(np.int16)


def _white_pad(pcm: np.ndarray, n_pad: int, seed: int) -> np.ndarray:
    x = pcm.astype(np.float32)
    if x.size >= 160:
        frames = x[: x.size // 160 * 160].reshape(-1, 160)
        floor = float(np.percentile(frames.std(axis=1), 10))
    else:
        floor = 0.0
    level = min(max(floor, _TONE_MIN), _TONE_MAX)
    rng = np.random.default_rng(seed)
    padded = np.concatenate([rng.normal(0.0, level, n_pad), x, rng.normal(0.0, level, n_pad)])
    return np.clip(np.round(padded), -32768, 32767).astype(np.int16)
