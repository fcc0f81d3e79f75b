"""The recognizer role: audio in, one :class:`Recognition` (text, intent or rejection) out."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from isana.hmi.asr.audio import LOWEST_VOICE_F0_HZ, median_f0_hz, read_wav
from isana.intent import Intent

__all__ = ["Recognition", "Recognizer", "RecognizerBase"]


@dataclass(frozen=True, slots=True)
class Recognition:
    """What a recognizer made of one utterance.

    ``text`` is the understood command ("" when rejected), ``intent`` its meaning or ``None``
    (the app answers "I did not understand"), ``confidence`` in [0, 1]. ``heard`` keeps the
    decoder's best hypothesis even when it was rejected, for logs and tuning. ``confirm_first``:
    the destination could be a mishearing, so the app asks "Room 409. Say yes or press Enter."
    before the route starts.
    """

    text: str
    intent: Intent | None
    confidence: float
    heard: str = ""
    duration_s: float = 0.0
    confirm_first: bool = False
    #: why the audio itself was refused ("" normally), for a warning line
    note: str = ""

    @property
    def rejected(self) -> bool:
        """True when the utterance was not understood as a command."""
        return self.intent is None


@runtime_checkable
class Recognizer(Protocol):
    """A speech recognizer bound to one grammar and one map's destinations."""

    name: str

    def recognize_pcm(self, samples: np.ndarray, rate_hz: int) -> Recognition:
        """Recognize one utterance of mono samples (float in [-1, 1] or int16) at ``rate_hz``."""
        ...

    def recognize_file(self, path: str | Path) -> Recognition:
        """Recognize one WAV file (any common rate; resampled)."""
        ...

    def close(self) -> None:
        """Release the decoder."""
        ...


class RecognizerBase:
    """Shared behaviour: WAV files through :meth:`recognize_pcm`, context management."""

    name = "base"

    def recognize_pcm(self, samples: np.ndarray, rate_hz: int) -> Recognition:  # pragma: no cover
        raise NotImplementedError

    def recognize_file(self, path: str | Path) -> Recognition:
        """Recognize one WAV file.

        Raises:
            InputFileError: the file is missing or not a readable WAV file.
        """
        samples, rate_hz = read_wav(path)
        f0 = median_f0_hz(samples, rate_hz)
        if f0 is not None and f0 < LOWEST_VOICE_F0_HZ:
            # no voice is that low: the header's rate is wrong, and nothing heard can be trusted
            note = (f"{path}: the voice is at {f0:.0f} Hz, lower than any speaker's, so the header's "
                    f"{rate_hz} Hz is likely wrong; rejected (fix the header: sox -r RATE IN.wav OUT.wav)")
            return Recognition("", None, 0.0, duration_s=len(samples) / rate_hz, note=note)
        return self.recognize_pcm(samples, rate_hz)

    def close(self) -> None:
        """Nothing to release by default."""

    def __enter__(self) -> RecognizerBase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
