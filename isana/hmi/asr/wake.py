"""The wake word as a gate: in hands-free listening only "isana, <command>" is a command.

With push to talk the key says "this is for you", and the wake word is optional. Listening
hands-free, most of what the microphone hears is conversation, so a command must begin with the
wake word (*isana*, *hey isana*, *okay isana*): the recognizer is built on a grammar whose every
command starts with it (:func:`wake_grammar`), which makes other speech hard to force onto a
command, and :class:`WakeFilter` rejects a hypothesis that does not begin with it anyway. A
rejected utterance says whether the wake word was heard (:attr:`WakeResult.woke`): the app stays
silent about overheard conversation and answers "I did not understand" only to "isana, ...".
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from isana.hmi.asr.base import Recognition, Recognizer, RecognizerBase
from isana.intent.grammar import Grammar, load_grammar
from isana.intent.names import normalize_text

__all__ = ["WakeFilter", "WakeResult", "command_word_count", "grammar_of", "starts_with_wake", "wake_grammar"]


def wake_grammar(grammar: Grammar | None = None) -> Grammar:
    """``grammar`` (default: the English one) with the wake word required before every command.

    Raises:
        ValueError: the grammar has no wake word.
    """
    g = grammar or load_grammar()
    if not g.wake:
        raise ValueError(f"{g.path}: [wake] words is empty, so hands-free listening has no wake word")
    return replace(g, wake_required=True)


def grammar_of(recognizer: object) -> Grammar:
    """The grammar a recognizer (or the view it wraps, e.g. the yes/no filter) was built on."""
    for r in (recognizer, getattr(recognizer, "inner", None)):
        grammar = getattr(r, "grammar", None)
        if isinstance(grammar, Grammar):
            return grammar
    return load_grammar()


def starts_with_wake(text: str, grammar: Grammar) -> bool:
    """True when ``text`` begins with one of the grammar's wake words ("hey isana where am i")."""
    tokens = normalize_text(text)
    return any(w and tokens[: len(w)] == w for w in grammar.wake)


def command_word_count(text: str, grammar: Grammar) -> int:
    """Words of ``text`` after a leading wake word (at least 1): "hey isana how far is it" has 4.

    The calibrated confidence doubts long hypotheses (out-of-grammar speech forced onto the
    grammar mostly becomes a long one); the wake word is not part of the command it introduces.
    """
    tokens = normalize_text(text)
    for w in sorted(grammar.wake, key=len, reverse=True):
        if w and tokens[: len(w)] == w:
            return max(len(tokens) - len(w), 1)
    return max(len(tokens), 1)


@dataclass(frozen=True, slots=True)
class WakeResult:
    """A recognition and whether it began with the wake word."""

    recognition: Recognition
    woke: bool


class WakeFilter(RecognizerBase):
    """Decodes with ``inner`` and rejects what does not begin with the wake word.

    :meth:`listen` says whether the wake word was heard; :meth:`recognize_pcm` (the recognizer
    role) just rejects.
    """

    name = "wake"

    def __init__(self, inner: Recognizer, grammar: Grammar) -> None:
        self.inner = inner
        self.grammar = grammar

    def listen(self, samples: np.ndarray, rate_hz: int) -> WakeResult:
        """One utterance of the stream: the recognition, and whether it began with the wake word."""
        result = self.inner.recognize_pcm(samples, rate_hz)
        heard = result.heard or result.text
        woke = bool(heard) and starts_with_wake(heard, self.grammar)
        if woke or result.intent is None:
            return WakeResult(result, woke)
        return WakeResult(replace(result, text="", intent=None, confirm_first=False, heard=heard), False)

    def recognize_pcm(self, samples: np.ndarray, rate_hz: int) -> Recognition:
        return self.listen(samples, rate_hz).recognition

    def close(self) -> None:
        """Leaves ``inner`` open: it belongs to whoever opened it."""
