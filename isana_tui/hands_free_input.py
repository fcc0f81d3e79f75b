"""Hands-free listening for the app and plain mode: ``l`` turns it on and off.

The microphone stays open; "isana, <command>" is a command at any time, and everything said
without the wake word is conversation, ignored without a word (:mod:`isana.hmi.asr.wake`).
While a destination waits for its answer, a bare "yes" or "no" is enough, as the question
says ("Room 105. Say yes or press Enter."). Utterances are decoded on a worker thread; what the
session must hear is handed back through ``deliver`` (the app's ``call_from_thread``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = ["HandsFreeInput", "act_on_wake"]


class HandsFreeInput:
    """One hands-free listener over the session's recognizer (:class:`VoiceInput`)."""

    def __init__(self, voice_input: Any, stream_factory: Any = None) -> None:
        self.voice_input = voice_input
        self.stream_factory = stream_factory
        self._listener: Any = None

    @property
    def on(self) -> bool:
        """True while listening."""
        return self._listener is not None

    def start(
        self,
        session: Any,
        backend: str | None,
        deliver: Callable[[Any], None],
        *,
        vosk_model: str | None = None,
        min_confidence: float | None = None,
        on_error: Callable[[Any], None] | None = None,
    ) -> None:
        """Open the recognizer and the microphone; every utterance's result goes to ``deliver``.

        Raises what ``open_recognizer`` and the microphone raise (BackendUnavailable, IsanaError).
        """
        from isana.hmi.asr.hands_free import HandsFree
        from isana.hmi.asr.wake import WakeFilter, WakeResult, grammar_of, starts_with_wake

        def listen(samples: Any, rate_hz: int) -> WakeResult:
            recognizer = self.voice_input.for_session(
                session, backend, vosk_model=vosk_model, min_confidence=min_confidence
            )
            grammar = grammar_of(recognizer)
            if session.state.pending is not None:
                # "Say yes or press Enter": a bare yes / no answers; other talk stays unanswered
                r = recognizer.recognize_pcm(samples, rate_hz)
                return WakeResult(r, r.intent is not None or starts_with_wake(r.heard, grammar))
            return WakeFilter(recognizer, grammar).listen(samples, rate_hz)

        # open the recognizer now, on the caller's thread, so a missing backend is said at once
        self.voice_input.for_session(session, backend, vosk_model=vosk_model, min_confidence=min_confidence)
        listener = HandsFree(listen, deliver, stream_factory=self.stream_factory, on_error=on_error)
        listener.start()
        self._listener = listener

    def stop(self) -> None:
        """Close the microphone (what is being said is still decoded and delivered)."""
        listener, self._listener = self._listener, None
        if listener is not None:
            listener.stop()


def act_on_wake(session: Any, result: Any) -> bool:
    """Runs a hands-free result: nothing for speech without the wake word, else as push to talk."""
    from isana_tui.voice_input import act_on

    if not result.woke:
        return False
    return act_on(session, result.recognition)
