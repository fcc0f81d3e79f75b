"""The app's recognizer is opened once, reopened when what it hears changes, closed at the end."""

from __future__ import annotations

import numpy as np

from isana.hmi.asr.answers import AnswerFilter
from isana.hmi.asr.base import Recognition, RecognizerBase
from isana.intent import Intent
from isana_tui.voice_input import VoiceInput


class Counting(RecognizerBase):
    def __init__(self, names) -> None:
        self.names = list(names)
        self.closed = False

    def recognize_pcm(self, samples: np.ndarray, rate_hz: int) -> Recognition:
        return Recognition("where am i", Intent("where_am_i"), 0.9, heard="where am i")

    def close(self) -> None:
        self.closed = True


def test_the_recognizer_is_kept_between_presses_and_reopened_on_change() -> None:
    opened: list[tuple] = []

    def opener(name, names, options):
        opened.append((name, tuple(names), dict(options)))
        return Counting(names)

    voice = VoiceInput(opener)
    first = voice.recognizer("pocketsphinx", ["Lobby", "101"])
    assert voice.recognizer("pocketsphinx", ["Lobby", "101"]) is first
    assert len(opened) == 1 and opened[0][2] == {"vosk_model": None}
    # a pending destination: the yes/no view of the same recognizer, nothing reopened
    answers = voice.recognizer("pocketsphinx", ["Lobby", "101"], awaiting_answer=True)
    assert isinstance(answers, AnswerFilter) and answers.inner is first
    assert answers.recognize_pcm(np.zeros(1, np.int16), 16000).rejected
    assert len(opened) == 1
    # another map, another bar: a new recognizer, the old one closed
    second = voice.recognizer("pocketsphinx", ["Lobby"], min_confidence=0.3)
    assert first.closed and second is not first
    assert opened[-1] == ("pocketsphinx", ("Lobby",), {"vosk_model": None, "min_confidence": 0.3})
    voice.close()
    assert second.closed
    assert voice.recognizer("pocketsphinx", ["Lobby"], min_confidence=0.3) is not second
