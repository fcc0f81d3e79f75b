"""A recognizer that hears only the answers to a question (yes / no while a destination waits).

While "Room 409. Say yes or press Enter." waits, anything but *yes* or *no* is a mishearing
or another conversation: a guessed "navigate to the lift" would replace the destination, a
guessed "reset" would drop the session. A backend that can narrow its own search offers
``restricted(actions)`` (Vosk: a phrase list of the answers only, which also makes them far
easier to hear, docs/VOICE.md); for any other backend the utterance is decoded with the whole
grammar and every other action is rejected, never acted on.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

import numpy as np

from isana.hmi.asr.base import Recognition, Recognizer, RecognizerBase
from isana.intent import ACTIONS

__all__ = ["YES_NO", "AnswerFilter", "answers_only"]

#: The answers to "Say yes or press Enter": yes (confirm) and no (cancel).
YES_NO: tuple[str, ...] = ("confirm", "cancel")


class AnswerFilter(RecognizerBase):
    """Decodes with ``inner`` and rejects every action but ``actions`` (kept in ``heard``)."""

    name = "answers"

    def __init__(self, inner: Recognizer, actions: Iterable[str]) -> None:
        self.inner = inner
        self.actions = frozenset(actions)

    def recognize_pcm(self, samples: np.ndarray, rate_hz: int) -> Recognition:
        result = self.inner.recognize_pcm(samples, rate_hz)
        if result.intent is None or result.intent.action in self.actions:
            return result
        heard = result.heard or result.text
        return replace(result, text="", intent=None, confirm_first=False, heard=heard)

    def close(self) -> None:
        """Leaves ``inner`` open: it belongs to whoever opened it."""


def answers_only(recognizer: Recognizer, actions: Iterable[str] = YES_NO) -> Recognizer:
    """A view of ``recognizer`` that hears only ``actions``; closing it leaves ``recognizer`` open.

    Raises:
        ValueError: ``actions`` is empty or names an action the grammar does not have.
    """
    wanted = tuple(dict.fromkeys(actions))
    unknown = sorted(set(wanted) - set(ACTIONS))
    if unknown or not wanted:
        raise ValueError(f"answers_only(): unknown or no actions {unknown}; choose from {list(ACTIONS)}")
    own = getattr(recognizer, "restricted", None)
    if callable(own):
        narrowed: Recognizer = own(wanted)
        return narrowed
    return AnswerFilter(recognizer, wanted)
