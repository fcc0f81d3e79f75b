"""The app's recognizer: opened at the first push to talk and kept while nothing it hears changes.

Opening one builds a decoder for the map's destinations (PocketSphinx: about 0.5 s of CPU; a
Vosk model: its whole folder), so it is not opened again at every press of ``v``; it is
reopened when the destinations, the backend or the confidence bar change, and closed when the
app ends. While a destination waits for its answer, the utterance goes to a view of it that
hears only *yes* and *no* (:func:`isana.hmi.asr.answers.answers_only`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the recognizer packages load at the first push to talk, not with the app
    from isana.hmi.asr.base import Recognizer

__all__ = ["VoiceInput", "act_on"]

#: (backend name, destinations, options) -> a new recognizer
Opener = Callable[[str | None, Sequence[str], dict[str, Any]], "Recognizer"]


def _open(name: str | None, names: Sequence[str], options: dict[str, Any]) -> Recognizer:
    from isana.hmi.asr import open_recognizer

    return open_recognizer(name, list(names), **options)


class VoiceInput:
    """One open recognizer (and its yes/no view) for the current map and settings."""

    def __init__(self, opener: Opener = _open) -> None:
        self._opener = opener
        self._key: tuple[Any, ...] | None = None
        self._full: Recognizer | None = None
        self._answers: Recognizer | None = None

    def recognizer(
        self,
        name: str | None,
        names: Sequence[str],
        *,
        vosk_model: str | None = None,
        min_confidence: float | None = None,
        awaiting_answer: bool = False,
    ) -> Recognizer:
        """The recognizer for the next utterance; ``awaiting_answer``: only yes / no are heard.

        Raises what ``open_recognizer`` raises (BackendUnavailable, UsageError, IsanaError).
        """
        key = (name, tuple(names), vosk_model, min_confidence)
        if self._full is None or key != self._key:
            self.close()
            options: dict[str, Any] = {"vosk_model": vosk_model}
            if min_confidence is not None:
                options["min_confidence"] = min_confidence
            self._full = self._opener(name, names, options)
            self._key = key
        if not awaiting_answer:
            return self._full
        if self._answers is None:
            from isana.hmi.asr.answers import YES_NO, answers_only

            self._answers = answers_only(self._full, YES_NO)
        return self._answers

    def for_session(
        self,
        session: Any,
        name: str | None,
        *,
        vosk_model: str | None = None,
        min_confidence: float | None = None,
    ) -> Recognizer:
        """The recognizer for the session's next utterance: its map's destinations, and only
        yes / no while a destination waits for its answer."""
        names = [p.name for p in session.engine.destinations]
        return self.recognizer(
            name,
            names,
            vosk_model=vosk_model,
            min_confidence=min_confidence,
            awaiting_answer=session.state.pending is not None,
        )

    def close(self) -> None:
        """Closes the recognizer (and its view); the next utterance opens a new one."""
        answers, full = self._answers, self._full
        self._answers = self._full = None
        self._key = None
        if answers is not None:
            answers.close()
        if full is not None:
            full.close()


def act_on(session: Any, result: Any) -> bool:
    """Says what was heard and runs it ("I did not understand." when rejected); True if run."""
    from isana.hmi.asr import voice_command

    cmd = voice_command(result) if result.text else None
    if cmd is None:
        session.notice("I did not understand.")
        return False
    session.notice(f"Heard: {result.text}.")
    session.submit(cmd)
    return True
