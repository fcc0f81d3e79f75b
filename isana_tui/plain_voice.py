"""Voice input for the plain console: ``v`` is push to talk, ``l`` hands-free listening, ``hear
FILE.wav`` a recorded command.

The same path as the app's ``v`` (:mod:`isana_tui.voice_input`): one recognizer kept between
utterances, a destination it may have misheard said back ("Room 105. Say yes or press Enter."),
and while that waits only *yes* / *no* are heard. ``hear`` decodes a WAV file as if it had just
been said: for a command recorded elsewhere, and for replaying real speech through the plain
console in CI.
"""

from __future__ import annotations

import argparse
import threading
from collections.abc import Callable
from typing import Any

from isana.errors import BackendUnavailable, IsanaError
from isana_tui.hands_free_input import HandsFreeInput, act_on_wake
from isana_tui.voice_input import VoiceInput, act_on

__all__ = ["PlainVoice"]


class PlainVoice:
    """Push to talk and recorded commands for one plain-console session."""

    def __init__(
        self, session: Any, line: Callable[[str], None], args: argparse.Namespace, stream_factory: Any = None
    ) -> None:
        self.session = session
        self.line = line
        self.asr_name: str | None = getattr(args, "asr", None)
        self.vosk_model: str | None = getattr(args, "vosk_model", None)
        self.min_confidence: float | None = getattr(args, "min_confidence", None)
        self.voice_input = VoiceInput()
        self._stream_factory = stream_factory
        self._talk: Any = None
        #: hands-free results arrive on a worker thread: the console holds this while it handles
        #: a line, and so does the delivery, so the session is never changed from two threads
        self.lock = threading.RLock()
        self.hands_free = HandsFreeInput(self.voice_input, stream_factory)

    def _recognizer(self) -> Any:
        return self.voice_input.for_session(
            self.session, self.asr_name, vosk_model=self.vosk_model, min_confidence=self.min_confidence
        )

    def toggle_hands_free(self) -> None:
        """``l``: hands-free listening on or off ("isana, <command>" at any time)."""
        if self.hands_free.on:
            self.hands_free.stop()
            self.line("Hands-free listening off.")
            return
        if self._talk is not None:
            self.line("Push to talk is recording: type v to finish it first.")
            return
        try:
            self.hands_free.start(
                self.session, self.asr_name, self._heard_hands_free, vosk_model=self.vosk_model,
                min_confidence=self.min_confidence,
                on_error=lambda err: self.line(f"Voice input failed: {err}"),
            )
        except (BackendUnavailable, IsanaError, ImportError) as err:
            self.line(f"Hands-free listening is unavailable: {err}. Type the command instead.")
            return
        self.line("Hands-free listening on. Say ISANA, then a command. Type l to stop.")

    def _heard_hands_free(self, result: Any) -> None:
        with self.lock:
            if act_on_wake(self.session, result):
                self.session.advance()

    def toggle(self) -> None:
        """``v``: the first starts listening, the second recognises what was said."""
        if self.hands_free.on:
            self.line("Hands-free listening is on: say ISANA, then a command, or type l to turn it off.")
            return
        if self._talk is None:
            try:
                from isana.hmi.asr.microphone import PushToTalk

                talk = PushToTalk(self._recognizer(), stream_factory=self._stream_factory)
                talk.start()
            except (BackendUnavailable, IsanaError, ImportError) as err:
                self.line(f"Voice input is unavailable: {err}. Type the command instead.")
                return
            self._talk = talk
            self.line("Listening. Type v again when you have spoken.")
            return
        talk, self._talk = self._talk, None
        self.line("Recognising.")
        try:
            result = talk.stop()
        except IsanaError as err:
            self.line(f"Voice input failed: {err}")
            return
        self._heard(result)

    def hear(self, path: str) -> None:
        """``hear FILE.wav``: the recorded command, as if it had just been said."""
        if not path:
            self.line("hear: give a WAV file, e.g. hear command.wav")
            return
        try:
            result = self._recognizer().recognize_file(path)
        except (BackendUnavailable, IsanaError, ImportError) as err:
            self.line(f"Could not hear {path}: {err}")
            return
        self._heard(result)

    def _heard(self, result: Any) -> None:
        if result.note:
            self.line(result.note)
        act_on(self.session, result)

    def close(self) -> None:
        """Stops a microphone still recording and closes the recognizer."""
        if self._talk is not None:
            self._talk.cancel()
            self._talk = None
        self.hands_free.stop()
        self.voice_input.close()
