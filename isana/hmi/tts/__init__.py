"""Speech synthesis backends behind one small protocol, chosen by name.

::

    backend = open_backend("espeak", profile=load_profile("slow"))   # BackendUnavailable if not here
    backend.say("Turn left in 5 steps"); backend.is_speaking(); backend.stop(); backend.close()

``BACKENDS`` maps each name to its class (speech-dispatcher, espeak-ng, pyttsx3 in a child
process, text lines, silent). Every child process has its streams redirected and its own process
group, killed to interrupt. :func:`open_with_fallback` wraps a backend so that a failure
mid-session moves speech to the transcript and says so; :class:`SpeechService` runs the
priority queue on wall time on a background thread for interactive apps.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TextIO, cast

from isana.errors import BackendUnavailable
from isana.hmi.tts.base import SpeechBackend
from isana.hmi.tts.espeak import EspeakSpeech
from isana.hmi.tts.fallback import FallbackSpeech
from isana.hmi.tts.profile import VoiceProfile, available_profiles, load_profile
from isana.hmi.tts.pyttsx3_child import Pyttsx3Speech
from isana.hmi.tts.service import SpeechService
from isana.hmi.tts.silent import SilentSpeech
from isana.hmi.tts.speechd import SpeechdSpeech
from isana.hmi.tts.text import TextSpeech

__all__ = [
    "BACKENDS",
    "BackendUnavailable",
    "EspeakSpeech",
    "FallbackSpeech",
    "Pyttsx3Speech",
    "SilentSpeech",
    "SpeechBackend",
    "SpeechService",
    "SpeechdSpeech",
    "TextSpeech",
    "VoiceProfile",
    "available_profiles",
    "load_profile",
    "open_backend",
    "open_with_fallback",
]

#: backend name -> class; every class takes ``profile`` as its first argument.
BACKENDS: dict[str, type] = {
    "silent": SilentSpeech,
    "text": TextSpeech,
    "espeak": EspeakSpeech,
    "speechd": SpeechdSpeech,
    "pyttsx3": Pyttsx3Speech,
}


def open_backend(name: str, profile: VoiceProfile | str | None = None, **options: object) -> SpeechBackend:
    """The backend called ``name`` with ``profile`` (a VoiceProfile, a profile name, or default).

    Raises BackendUnavailable with what to install (or which backend to use instead) when the
    backend or an audio output is missing; nothing waits on an absent device.
    """
    try:
        cls = BACKENDS[name]
    except KeyError:
        names = ", ".join(BACKENDS)
        raise BackendUnavailable(f"unknown speech backend {name!r}; choose one of {names}") from None
    if not isinstance(profile, VoiceProfile):
        profile = load_profile(profile)
    return cls(profile, **options)


def open_with_fallback(name: str, profile: VoiceProfile | str | None = None, *,
                       transcript: TextIO | None = None,
                       on_fallback: Callable[[str], None] | None = None,
                       fallback: SpeechBackend | None = None) -> tuple[SpeechBackend, str | None]:
    """A backend that never stops guidance: ``(backend, why_fell_back)``.

    When ``name`` cannot be opened, the result is the fallback (text lines on ``transcript``, or
    ``fallback`` when given, e.g. a ``SilentSpeech`` feeding the app's transcript pane) and the
    reason; otherwise it is ``name`` wrapped in :class:`FallbackSpeech` so a failure later moves
    to the fallback and calls ``on_fallback``.
    """
    if not isinstance(profile, VoiceProfile):
        profile = load_profile(profile)
    spare = fallback if fallback is not None else TextSpeech(profile, stream=transcript)
    try:
        primary = open_backend(name, profile)
    except BackendUnavailable as err:
        return spare, str(err)
    if name in ("silent", "text"):
        return primary, None
    wrapped: SpeechBackend = cast("SpeechBackend", FallbackSpeech(primary, spare, on_fallback=on_fallback))
    return wrapped, None
