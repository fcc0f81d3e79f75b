"""The ``silent`` backend: records what it is asked to say; durations from words per minute."""

from __future__ import annotations

from isana.guidance.speech_queue import estimate_duration_s
from isana.hmi.tts.profile import VoiceProfile

__all__ = ["SilentSpeech"]


class SilentSpeech:
    """A deterministic voice for tests, CI and ``--no-speech``.

    Each utterance lasts ``lead_s`` + 60/``rate_wpm`` s per whitespace-separated word
    (0.4 s + 60/170 s by default); the queue reads that through :meth:`duration_s` and runs
    it on the caller's clock. ``said`` and ``stops`` record every call.
    """

    name = "silent"

    def __init__(self, profile: VoiceProfile | None = None, lead_s: float = 0.4) -> None:
        self.profile = profile
        self.lead_s = lead_s
        self.said: list[str] = []
        self.stops = 0
        self.closed = False

    def apply_profile(self, profile: VoiceProfile) -> None:
        """Use ``profile`` (rate, volume, voice) from the next utterance on."""
        self.profile = profile

    @property
    def rate_wpm(self) -> float:
        """Words per minute of the timing model."""
        return self.profile.rate_wpm if self.profile is not None else 170.0

    def duration_s(self, text: str) -> float:
        """How long ``text`` takes on this voice, seconds."""
        return estimate_duration_s(text, self.rate_wpm, self.lead_s)

    def say(self, text: str) -> None:
        """Record ``text``."""
        self.said.append(text)

    def stop(self) -> None:
        """Record a stop."""
        self.stops += 1

    def is_speaking(self) -> bool:
        """Never blocks a poller: the silent voice has no clock, its timing is :meth:`duration_s`.

        (A queue that was polling a failed real voice moves on at once after falling back here.)
        """
        return False

    def close(self) -> None:
        """Nothing to release."""
        self.closed = True
