"""The speech backend protocol every backend implements."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

__all__ = ["SpeechBackend"]


@runtime_checkable
class SpeechBackend(Protocol):
    """A voice: start an utterance, cut it, ask whether it is still heard, release it.

    ``say`` never blocks for the length of the utterance; ``stop`` returns once the sound is
    cut. ``say``/``is_speaking`` raise :class:`isana.errors.SpeechError` when the audio path
    fails (the :class:`~isana.hmi.tts.fallback.FallbackSpeech` wrapper then switches to the
    transcript). ``name`` is the key of :data:`isana.hmi.tts.BACKENDS`.
    """

    name: str

    def say(self, text: str) -> None:
        """Start speaking ``text`` (the caller stops the previous utterance first)."""

    def stop(self) -> None:
        """Cut the utterance in progress now; harmless when silent."""

    def is_speaking(self) -> bool:
        """Whether the last utterance is still being heard."""

    def close(self) -> None:
        """Stop and release processes, sockets and files; the backend is unusable after."""
