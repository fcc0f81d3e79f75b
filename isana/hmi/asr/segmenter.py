"""Cutting a continuous microphone stream into utterances (hands-free listening).

Push to talk hands the recognizer one utterance; listening hands-free means finding them in an
endless stream: a stretch of frames well above the room's noise floor starts one, a pause ends
it. The floor is the 10th percentile of the last seconds' frame energies (digital silence left
out: a muted or gated input says nothing about the room), so the rule follows
the room (quiet office, humming plant room, a street) instead of a fixed level; an utterance's
end also follows its own loudness, so babble that stays above the floor does not hold it open.
Pure arithmetic on sample counts: no clock, no device; the same stream gives the same cuts.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from isana.hmi.asr.audio import DECODER_RATE_HZ

__all__ = ["SegmenterSettings", "Utterance", "UtteranceSegmenter"]

_FRAME_S = 0.02
#: frames at or below this (samples within about one step of zero) are digital silence
_DIGITAL_SILENCE_DB = 3.0


@dataclass(frozen=True, slots=True)
class SegmenterSettings:
    """When speech starts and ends, relative to the room's floor and the utterance's own peak."""

    #: a frame this far above the floor is loud; loud frames start an utterance
    start_above_floor_db: float = 9.0
    #: this much loud time (within the pre-roll) before it counts as speech, not a click
    min_loud_s: float = 0.12
    #: quiet (below the end bar) this long ends an utterance
    end_pause_s: float = 0.45
    #: the end bar: this far above the floor, and no lower than this far below the peak (but
    #: never above the start bar)
    end_above_floor_db: float = 8.0
    end_below_peak_db: float = 25.0
    #: kept before the first loud frame (soft onsets, the recognizer's own end pointing)
    pre_roll_s: float = 0.3
    #: an utterance longer than this is cut (a command is short; conversation is not)
    max_utterance_s: float = 8.0
    #: how much of the past the floor is estimated from
    floor_window_s: float = 8.0


@dataclass(frozen=True, slots=True)
class Utterance:
    """One cut: its int16 samples and where they start in the stream (samples since the first)."""

    pcm: np.ndarray
    start_sample: int

    @property
    def end_sample(self) -> int:
        return self.start_sample + int(self.pcm.size)


class UtteranceSegmenter:
    """Feed int16 blocks with :meth:`push`; completed :class:`Utterance` objects come back."""

    def __init__(self, rate_hz: int = DECODER_RATE_HZ, settings: SegmenterSettings | None = None) -> None:
        self.rate_hz = int(rate_hz)
        self.settings = settings or SegmenterSettings()
        s = self.settings
        self._frame = max(round(_FRAME_S * self.rate_hz), 1)
        self._pending = np.zeros(0, dtype=np.int16)
        self._energies: deque[float] = deque(maxlen=max(int(s.floor_window_s / _FRAME_S), 10))
        self._pre: deque[np.ndarray] = deque(maxlen=max(int(s.pre_roll_s / _FRAME_S), 1))
        self._pre_loud: deque[bool] = deque(maxlen=self._pre.maxlen)
        self._utterance: list[np.ndarray] | None = None
        self._peak_db = 0.0
        self._quiet_frames = 0
        self._frames_seen = 0
        self._start_frame = 0

    @property
    def in_utterance(self) -> bool:
        """True while speech is being collected."""
        return self._utterance is not None

    def floor_db(self) -> float | None:
        """The room's noise floor (dB of mean square int16), or None before a second of audio."""
        if len(self._energies) < int(1.0 / _FRAME_S):
            return None
        return float(np.percentile(np.fromiter(self._energies, dtype=float), 10))

    def push(self, block: np.ndarray) -> list[Utterance]:
        """Add samples; returns the utterances completed by them (often none)."""
        x = np.asarray(block).reshape(-1)
        if x.dtype != np.int16:
            x = np.clip(np.round(x.astype(np.float64)), -32768, 32767).astype(np.int16)
        self._pending = np.concatenate([self._pending, x]) if self._pending.size else x.copy()
        done: list[Utterance] = []
        n = self._pending.size // self._frame
        for k in range(n):
            frame = self._pending[k * self._frame : (k + 1) * self._frame]
            out = self._step(frame)
            if out is not None:
                done.append(out)
        self._pending = self._pending[n * self._frame :]
        return done

    def flush(self) -> list[Utterance]:
        """The utterance still open at the end of the stream, if it had speech."""
        if self._utterance is None:
            return []
        return [self._finish()]

    def _step(self, frame: np.ndarray) -> Utterance | None:
        s = self.settings
        self._frames_seen += 1
        energy_db = float(10.0 * np.log10(np.mean(frame.astype(np.float64) ** 2) + 1.0))
        floor = self.floor_db()
        if energy_db > _DIGITAL_SILENCE_DB:  # a muted or gated input is not the room's floor
            self._energies.append(energy_db)
        if floor is None:
            return None
        if self._utterance is None:
            loud = energy_db > floor + s.start_above_floor_db
            self._pre.append(frame)
            self._pre_loud.append(loud)
            if loud and sum(self._pre_loud) * _FRAME_S >= s.min_loud_s:
                self._utterance = list(self._pre)
                self._start_frame = self._frames_seen - len(self._utterance)
                self._pre.clear()
                self._pre_loud.clear()
                self._peak_db = energy_db
                self._quiet_frames = 0
            return None
        self._utterance.append(frame)
        self._peak_db = max(self._peak_db, energy_db)
        # quiet: below the peak's bar, but never a bar above the one that starts speech (soft
        # word ends between the two would end one utterance and start the next)
        bar = min(
            max(floor + s.end_above_floor_db, self._peak_db - s.end_below_peak_db),
            floor + s.start_above_floor_db,
        )
        self._quiet_frames = self._quiet_frames + 1 if energy_db < bar else 0
        if self._quiet_frames * _FRAME_S >= s.end_pause_s:
            return self._finish()
        if len(self._utterance) * _FRAME_S >= s.max_utterance_s:
            return self._finish()
        return None

    def _finish(self) -> Utterance:
        parts, self._utterance = self._utterance or [], None
        self._quiet_frames = 0
        pcm = np.concatenate(parts) if parts else np.zeros(0, dtype=np.int16)
        return Utterance(pcm, self._start_frame * self._frame)
