"""While a destination waits for "yes" / "no", only those answers are heard (issue 20)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from isana.hmi import asr
from isana.hmi.asr.answers import YES_NO, AnswerFilter, answers_only
from isana.hmi.asr.base import Recognition, RecognizerBase
from isana.intent import Intent
from tests.hmi.test_asr import speak

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")


class Scripted(RecognizerBase):
    """Answers each utterance with the next of ``results``; counts closes."""

    def __init__(self, *results: Recognition) -> None:
        self.results = list(results)
        self.closed = 0

    def recognize_pcm(self, samples: np.ndarray, rate_hz: int) -> Recognition:
        return self.results.pop(0)

    def close(self) -> None:
        self.closed += 1


def test_other_actions_are_rejected_and_kept_as_heard() -> None:
    inner = Scripted(
        Recognition("reset", Intent("reset"), 0.9, heard="reset"),
        Recognition(
            "go to the lift", Intent("navigate", "Elevator"), 0.8, heard="go to the lift", confirm_first=True
        ),
        Recognition("yes", Intent("confirm"), 0.99, heard="yes"),
        Recognition("no", Intent("cancel"), 0.7, heard="no"),
        Recognition("", None, 0.1, heard="mumble"),
    )
    view = answers_only(inner)
    assert isinstance(view, AnswerFilter)
    got = [view.recognize_pcm(np.zeros(10, np.int16), 16000) for _ in range(5)]
    assert [g.intent for g in got] == [None, None, Intent("confirm"), Intent("cancel"), None]
    assert got[0].heard == "reset" and got[0].text == "" and got[0].rejected
    assert not got[1].confirm_first and got[1].heard == "go to the lift"
    view.close()
    assert inner.closed == 0  # the view leaves its recognizer open


def test_a_backend_that_can_narrow_its_search_does_so() -> None:
    class Narrowing(Scripted):
        def restricted(self, actions):
            self.asked = tuple(actions)
            return Scripted()

    inner = Narrowing()
    view = answers_only(inner, YES_NO)
    assert inner.asked == ("confirm", "cancel") and isinstance(view, Scripted)


@pytest.mark.parametrize("actions", [[], ["yes"], ["confirm", "maybe"]])
def test_unknown_answers_are_refused(actions) -> None:
    with pytest.raises(ValueError, match="unknown or no actions"):
        answers_only(Scripted(), actions)


@needs_espeak
def test_real_speech_yes_and_no_are_heard_and_nothing_else_is_acted_on() -> None:
    """Real espeak-ng speech, real PocketSphinx with the demo destinations: a question, a
    destination and a state change said while the answer is awaited are rejected."""
    pytest.importorskip("pocketsphinx")
    from tests.voice.evalset import demo_destinations

    with asr.open_recognizer("pocketsphinx", demo_destinations()) as rec:
        view = answers_only(rec)
        acted_on = 0
        answers = []
        for voice in ("en-us", "en-gb"):
            answers += [
                (view.recognize_pcm(*speak(word, 150, voice)).intent, Intent(action))
                for word, action in (("yes", "confirm"), ("no", "cancel"))
            ]
            for other in ("where am i", "reset", "take me to the lobby", "stop", "help"):
                audio = speak(other, 150, voice)
                acted_on += rec.recognize_pcm(*audio).intent is not None
                assert view.recognize_pcm(*audio).rejected, (voice, other)
        assert acted_on >= 5  # the whole grammar would have acted on them
        assert sum(got == want for got, want in answers) >= 3, answers
        assert all(got in (None, want) for got, want in answers), answers  # never the other answer
