"""A free word loop decoded next to the command grammar: the score margin is the confidence.

A grammar decoder always answers with *some* command; how well it explains the audio says little
by itself (a new voice scores low on a right command, other speech scores well on a wrong one).
What does separate them is a competitor: the same audio decoded by a second, cheap decoder whose
search is a free loop of frequent English words (``voices/en/competitor_words.txt``) and the
grammar's own words. A command is explained about as well by the grammar as by the loop, or
better (the loop pays for every word it inserts); other speech is explained far better by the
loop. The per-frame score difference (grammar path minus loop path) is the margin;
:func:`margin_confidence` maps it to [0, 1].

The loop decoder uses narrow beams and a cap on active HMMs, so it costs about as much as the
grammar decode (see docs/VOICE.md for the figures).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable
from pathlib import Path

from isana.resources import VOICES_DIR

__all__ = ["COMPETITOR_WORDS_PATH", "LoopVerifier", "competitor_words", "margin_confidence"]

#: The frequent-word list the loop is made of (first words first).
COMPETITOR_WORDS_PATH = VOICES_DIR / "en" / "competitor_words.txt"

#: Loop decoder settings: narrow beams and few active HMMs keep it cheap.
LOOP_SETTINGS: dict[str, object] = {
    "bestpath": False,
    "beam": 1e-30,
    "wbeam": 1e-20,
    "pbeam": 1e-30,
    "maxhmmpf": 3000,
    "cmn": "batch",
}

_SEARCH = "isana_loop"
#: margins are per frame, in these units of the decoder's log score (a readable scale)
_MARGIN_UNIT = 1e-4


def competitor_words(path: str | Path = COMPETITOR_WORDS_PATH, limit: int | None = None) -> list[str]:
    """The words of ``path`` (one per line, ``#`` comments), the first ``limit`` of them."""
    words = []
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        word = line.split("#", 1)[0].strip()
        if word:
            words.append(word)
    return words[:limit] if limit is not None else words


def margin_confidence(margin: float, centre: float, scale: float) -> float:
    """A margin (grammar minus loop, per frame) as a confidence in [0, 1]: 0.5 at ``centre``."""
    z = (margin - centre) / scale
    return 1.0 / (1.0 + math.exp(-max(min(z, 50.0), -50.0)))


class LoopVerifier:
    """A second PocketSphinx decoder whose search is a free loop of words."""

    def __init__(
        self,
        words: Iterable[str],
        pronunciations: dict[str, str],
        settings: dict[str, object] | None = None,
    ) -> None:
        import pocketsphinx

        config = pocketsphinx.Config(lm=None, logfn=os.devnull, **{**LOOP_SETTINGS, **(settings or {})})
        self._decoder = pocketsphinx.Decoder(config)
        for word, phones in pronunciations.items():
            if self._decoder.lookup_word(word) is None:
                self._decoder.add_word(word, phones)
        known: Callable[[str], bool] = lambda w: self._decoder.lookup_word(w) is not None  # noqa: E731
        self.words = tuple(dict.fromkeys(w for w in words if known(w) and _plain(w)))
        if not self.words:
            raise ValueError("the competitor loop has no word the dictionary knows")
        jsgf = f"#JSGF V1.0;\ngrammar loop;\npublic <loop> = ({' | '.join(self.words)})+;\n"
        self._decoder.add_jsgf_string(_SEARCH, jsgf)
        self._decoder.activate_search(_SEARCH)

    def score_per_frame(self, raw: bytes) -> tuple[float | None, str]:
        """(the loop's best path score per frame in margin units, its words); None: no path."""
        d = self._decoder
        d.reinit_feat()
        d.start_utt()
        d.process_raw(raw, full_utt=True)
        d.end_utt()
        hyp = d.hyp()
        if hyp is None or hyp.score <= 0:
            return None, ""
        return math.log(hyp.score) / max(d.n_frames(), 1) / _MARGIN_UNIT, hyp.hypstr

    def close(self) -> None:
        """Release the decoder."""
        self._decoder = None  # type: ignore[assignment]


def path_score_per_frame(score: float, n_frames: int) -> float | None:
    """A decoder's path probability as a per-frame log score in margin units (None: no path)."""
    if score <= 0:
        return None
    return math.log(score) / max(n_frames, 1) / _MARGIN_UNIT


def _plain(word: str) -> bool:
    return all(c.isalnum() or c in "'.-" for c in word)
