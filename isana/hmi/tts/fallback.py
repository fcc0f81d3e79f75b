"""Keep talking when audio fails mid-session: switch to the transcript and say so."""

from __future__ import annotations

import contextlib
from collections.abc import Callable

from isana.errors import SpeechError
from isana.hmi.tts.base import SpeechBackend

__all__ = ["FallbackSpeech"]


class FallbackSpeech:
    """A backend that hands over to ``fallback`` (the transcript) when ``primary`` fails.

    The first :class:`~isana.errors.SpeechError` from ``primary`` closes it, calls
    ``on_fallback(message)`` once (the app shows and logs that line), repeats the failed
    utterance on ``fallback`` so nothing is lost, and from then on everything goes there.
    Guidance never stops because audio failed.
    """

    def __init__(self, primary: SpeechBackend, fallback: SpeechBackend,
                 on_fallback: Callable[[str], None] | None = None) -> None:
        self.primary = primary
        self.fallback = fallback
        self.on_fallback = on_fallback
        self.failure: str | None = None
        self._last_text = ""

    @property
    def name(self) -> str:
        """The backend in use now."""
        return self.active.name

    @property
    def active(self) -> SpeechBackend:
        """``fallback`` after a failure, else ``primary``."""
        return self.fallback if self.failure is not None else self.primary

    def duration_s(self, text: str) -> float | None:
        """The active backend's duration model, if it has one."""
        duration = getattr(self.active, "duration_s", None)
        return duration(text) if callable(duration) else None

    def _switch(self, err: SpeechError, replay: bool) -> None:
        self.failure = str(err)
        with contextlib.suppress(SpeechError, OSError):
            self.primary.close()
        message = f"Speech output failed ({err}); continuing with the text transcript."
        if self.on_fallback is not None:
            self.on_fallback(message)
        if replay and self._last_text:
            self.fallback.say(self._last_text)

    def apply_profile(self, profile: object) -> None:
        """Pass voice settings to both backends (those that take them)."""
        for backend in (self.primary, self.fallback):
            apply = getattr(backend, "apply_profile", None)
            if callable(apply):
                try:
                    apply(profile)
                except SpeechError as err:
                    if backend is self.primary and self.failure is None:
                        self._switch(err, replay=False)

    def set_priority(self, priority: object) -> None:
        """Forward a native priority to the active backend when it takes one (speech-dispatcher)."""
        setter = getattr(self.active, "set_priority", None)
        if callable(setter):
            try:
                setter(priority)
            except SpeechError as err:
                if self.failure is None:
                    self._switch(err, replay=False)

    def say(self, text: str) -> None:
        """Say ``text`` on the active backend; on failure, on the fallback."""
        self._last_text = text
        if self.failure is None:
            try:
                self.primary.say(text)
                return
            except SpeechError as err:
                self._switch(err, replay=False)
        self.fallback.say(text)

    def stop(self) -> None:
        """Stop the active backend."""
        if self.failure is None:
            try:
                self.primary.stop()
                return
            except SpeechError as err:
                self._switch(err, replay=False)
        self.fallback.stop()

    def is_speaking(self) -> bool:
        """Ask the active backend; a failure while speaking switches and repeats the line."""
        if self.failure is None:
            try:
                return self.primary.is_speaking()
            except SpeechError as err:
                self._switch(err, replay=True)
        return self.fallback.is_speaking()

    def close(self) -> None:
        """Close both."""
        if self.failure is None:
            with contextlib.suppress(SpeechError):
                self.primary.close()
        self.fallback.close()
