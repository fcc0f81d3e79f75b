"""The wake word as a gate, and hands-free listening, with real espeak-ng speech and PocketSphinx."""

from __future__ import annotations

import shutil
import threading

import numpy as np
import pytest

from isana.errors import IsanaError, UsageError
from isana.hmi.asr.hands_free import HandsFree
from isana.hmi.asr.jsgf import render_jsgf, vosk_phrases
from isana.hmi.asr.wake import WakeFilter, WakeResult, starts_with_wake, wake_grammar
from isana.intent import Intent, load_grammar

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")
NAMES = ["Lobby", "601", "Restroom"]


def test_a_wake_grammar_requires_the_wake_word_in_jsgf_and_in_the_vosk_phrase_list() -> None:
    g = wake_grammar()
    assert g.wake_required and not load_grammar().wake_required
    public = next(line for line in render_jsgf(g, NAMES).splitlines() if line.startswith("public"))
    assert public.startswith("public <command> = <wake> ")
    lines = render_jsgf(load_grammar(), NAMES).splitlines()
    optional = next(line for line in lines if line.startswith("public"))
    assert "[<wake>]" in optional
    phrases = [p for p in vosk_phrases(g, NAMES) if p != "[unk]"]
    assert phrases and all(p.startswith("isana ") for p in phrases)


def test_starts_with_wake_knows_every_wake_word_and_nothing_else() -> None:
    g = load_grammar()
    for text in ("isana where am i", "Hey ISANA, where am I?", "okay isana stop"):
        assert starts_with_wake(text, g), text
    for text in ("where am i", "is that you", "hey where am i", ""):
        assert not starts_with_wake(text, g), text


def test_a_grammar_without_a_wake_word_cannot_listen_hands_free() -> None:
    from dataclasses import replace

    with pytest.raises(ValueError, match="no wake word"):
        wake_grammar(replace(load_grammar(), wake=()))


@pytest.fixture(scope="module")
def recognizer():
    pytest.importorskip("pocketsphinx")
    from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer

    rec = PocketSphinxRecognizer(NAMES)
    yield rec
    rec.close()


def _said(text: str, voice: str = "en-us", rate_wpm: int = 150) -> np.ndarray:
    from tests.voice.evalset import synthesize

    return synthesize(text, voice, rate_wpm).astype(np.int16)


def _room(seconds: float, rng: np.random.Generator) -> np.ndarray:
    return rng.normal(0.0, 30.0, int(seconds * 16_000))


@needs_espeak
def test_the_filter_acts_only_on_commands_said_after_the_wake_word(recognizer) -> None:
    listen = WakeFilter(recognizer, load_grammar()).listen
    rng = np.random.default_rng(7)
    woke = listen(np.r_[_room(0.3, rng), _said("isana where am i"), _room(0.3, rng)].astype(np.int16), 16_000)
    assert woke.woke and woke.recognition.intent == Intent("where_am_i"), woke
    bare = listen(np.r_[_room(0.3, rng), _said("where am i"), _room(0.3, rng)].astype(np.int16), 16_000)
    assert not bare.woke and bare.recognition.intent is None, bare
    assert bare.recognition.heard  # kept for the logs


class _Stream:
    """A microphone playing one recording in 64 ms blocks from its own thread."""

    def __init__(self, pcm: np.ndarray, rate_hz: int, callback) -> None:
        self.pcm, self.callback = pcm, callback
        self.thread = threading.Thread(target=self._play, daemon=True)
        self.stopped = threading.Event()

    def _play(self) -> None:
        for i in range(0, self.pcm.size, 1024):
            if self.stopped.is_set():
                return
            block = self.pcm[i : i + 1024]
            self.callback(block.reshape(-1, 1), block.size, None, None)

    def start(self) -> None:
        self.thread.start()

    def stop(self) -> None:
        self.thread.join(30)
        self.stopped.set()

    def close(self) -> None:
        pass


@needs_espeak
def test_hands_free_hears_the_wake_command_in_a_stream_of_talk(recognizer) -> None:
    """Conversation, then "isana how far is it", then more conversation: one command acted on."""
    rng = np.random.default_rng(8)
    pcm = np.r_[
        _room(1.5, rng), _said("the meeting starts at ten", "en-gb"), _room(1.2, rng),
        _said("isana how far is it"), _room(1.2, rng), _said("where am i"), _room(1.5, rng),
    ]
    stream = np.clip(pcm, -32768, 32767).astype(np.int16)
    results: list[WakeResult] = []
    hands_free = HandsFree(
        WakeFilter(recognizer, load_grammar()).listen, results.append,
        stream_factory=lambda rate, cb: _Stream(stream, rate, cb),
    )
    hands_free.start()
    assert hands_free.listening
    with pytest.raises(UsageError):
        hands_free.start()
    hands_free.stop(timeout_s=60)
    assert not hands_free.listening
    acted = [r.recognition.intent for r in results if r.woke and r.recognition.intent]
    assert acted == [Intent("how_far")], [(r.woke, r.recognition.heard) for r in results]
    assert len(results) >= 3  # every utterance was cut and decoded; the others were not for us


def test_a_decoding_error_is_reported_and_listening_goes_on() -> None:
    calls: list[int] = []

    def listen(samples, rate_hz):
        calls.append(samples.size)
        if len(calls) == 1:
            raise IsanaError("decoder broke")
        from isana.hmi.asr.base import Recognition

        return WakeResult(Recognition("", None, 0.0), False)

    rng = np.random.default_rng(9)
    burst = lambda: rng.normal(0, 3000, 12_000)  # noqa: E731
    pcm = np.clip(np.r_[_room(1.5, rng), burst(), _room(1.5, rng), burst(), _room(1.5, rng)], -32768, 32767)
    errors: list[IsanaError] = []
    results: list[WakeResult] = []
    hf = HandsFree(listen, results.append, on_error=errors.append,
                   stream_factory=lambda rate, cb: _Stream(pcm.astype(np.int16), rate, cb))
    hf.start()
    hf.stop(timeout_s=30)
    assert [str(e) for e in errors] == ["decoder broke"] and len(results) == 1
