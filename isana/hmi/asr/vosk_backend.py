"""Vosk (Kaldi) with the command grammar passed as a phrase list to ``KaldiRecognizer``.

Used when a Vosk model folder is configured (``--vosk-model DIR`` or ``ISANA_VOSK_MODEL``).

What Vosk does with a phrase list (``Recognizer::UpdateGrammarFst``): it estimates a *bigram*
from the phrases with a fixed back-off (every unseen word pair costs only ln 2 plus the word's
unigram share), so any sequence of the list's words can come out, not only the phrases. Repeating
the list or diluting the unigram does not make it strict (measured: no change). So:

- every grammar word is checked against the model's vocabulary when the recognizer opens (a
  word the model lacks is silently *dropped* from a phrase by Vosk, which then means something
  else): such phrases are left out with a one-line warning naming the words, and an action left
  with no phrase refuses the model;
- phrase counts are balanced per command (the bigram's counts are its prior: a map's many
  room-number forms made digits the cheapest words to insert anywhere);
- the model's unknown word ("[unk]", or "<UNK>" in models that spell it so) is in the list, so
  other speech can come out as unknown and is rejected;
- a question or a destination is *spotted* in the words heard: up to :data:`MAX_EDGE_WORDS`
  extra words at the edges (Vosk's word loop adds them on drawn-out syllables) are dropped, and
  their share of the heard time lowers the confidence; a state-changing command must be heard
  alone;
- the confidence is the least confident kept word's (Vosk's MBR ``conf``) times the share of the
  heard time the command covers; thresholds per action as :class:`AcceptPolicy` says.
"""

from __future__ import annotations

import copy
import json
import tomllib
import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from isana.errors import BackendUnavailable
from isana.hmi.asr.audio import DECODER_RATE_HZ, to_pcm16
from isana.hmi.asr.base import Recognition, RecognizerBase
from isana.hmi.asr.decision import STATE_CHANGING, AcceptPolicy
from isana.hmi.asr.jsgf import destination_sentences, vosk_phrases
from isana.intent import ACTIONS, Grammar, Intent, destination_forms, load_grammar, parse_intent
from isana.intent.confusion import Confusability, destination_confusability

__all__ = [
    "MODEL_HINT",
    "VoskRecognizer",
    "VoskVocabularyWarning",
    "check_model_folder",
    "recognition_from_vosk_result",
    "speech_span_s",
    "spot_command",
    "weighted_phrases",
]

#: How to get a model, quoted by every "no model" message.
MODEL_HINT = (
    "download a small English model such as vosk-model-small-en-us-0.15 from "
    "https://alphacephei.com/vosk/models, unpack it, and pass --vosk-model DIR or set "
    "ISANA_VOSK_MODEL=DIR; or use --backend pocketsphinx (bundled, no download)"
)

_CHUNK_SAMPLES = 4000


def check_model_folder(path: str | Path) -> Path:
    """The model folder, or BackendUnavailable saying what is wrong with it and how to fix it.

    A usable folder has the acoustic model (``am/final.mdl`` or ``final.mdl``) and a graph
    that can be rebuilt at run time for a grammar (``graph/HCLr.fst`` + ``graph/Gr.fst``, as the
    small models ship); a big model with a static ``HCLG.fst`` ignores grammars.
    """
    p = Path(path).expanduser()
    if not p.exists():
        raise BackendUnavailable(f"{p}: no such Vosk model folder; {MODEL_HINT}")
    if not p.is_dir():
        raise BackendUnavailable(
            f"{p}: is a file, not a Vosk model folder (unpack the .zip first); {MODEL_HINT}"
        )
    if not ((p / "am" / "final.mdl").is_file() or (p / "final.mdl").is_file()):
        raise BackendUnavailable(f"{p}: not a Vosk model folder (no am/final.mdl); {MODEL_HINT}")
    graph = p / "graph" if (p / "graph").is_dir() else p
    if not ((graph / "HCLr.fst").is_file() and (graph / "Gr.fst").is_file()):
        raise BackendUnavailable(
            f"{p}: this Vosk model cannot take a command grammar (no graph/HCLr.fst and graph/Gr.fst; "
            "big models have a fixed HCLG.fst); use a small model such as vosk-model-small-en-us-0.15"
        )
    return p


#: Word confidence below which an utterance is rejected; state-changing commands need more.
DEFAULT_MIN_CONFIDENCE = 0.5
DEFAULT_STATE_MARGIN = 0.2
#: Least word confidence for a destination to start without confirmation (if not confusable).
DEFAULT_SURE_ABOVE = 0.98

#: Most words dropped at the edges of what Vosk heard to find a command in it (3 beat 2 on the
#: Korean tuning set: 17 vs 15 of 100 right, the same 1 wrong and 40 of 40 other sentences rejected).
MAX_EDGE_WORDS = 3
#: How the model may spell its unknown word, in the order tried.
UNKNOWN_WORDS = ("[unk]", "<unk>", "<UNK>")
#: Copies of the phrases of one command (one action, or one destination) in the list Vosk gets.
PHRASES_PER_COMMAND = 12


def calibration(grammar: Grammar) -> dict[str, float]:
    """The ``[vosk]`` table of the grammar file: thresholds chosen for its language on its tuning set.

    Keys ``min_confidence``, ``state_margin``, ``sure_above``; missing keys (and grammar files
    without the table, such as the English one) keep the defaults of an unknown model.
    """
    try:
        table = tomllib.loads(Path(grammar.path).read_text(encoding="utf-8")).get("vosk", {})
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return {}
    keys = ("min_confidence", "state_margin", "sure_above")
    return {k: float(table[k]) for k in keys if isinstance(table.get(k), int | float)}


class VoskVocabularyWarning(UserWarning):
    """Grammar words the Vosk model does not know (their phrases are left out)."""


def weighted_phrases(
    phrases: Sequence[str],
    destinations: Sequence[str],
    grammar: Grammar,
    unknown: str | None,
    per_command: int = PHRASES_PER_COMMAND,
) -> list[str]:
    """The phrase list with each command's phrases repeated to the same total count.

    Vosk's bigram counts are its prior: a command with many phrasings (a room number said five
    ways, with and without 호) would otherwise make its words the cheapest to insert anywhere.
    Every command gets the count of the one with most phrasings (at least ``per_command``);
    ``unknown`` (the model's unknown word) gets one command's weight.
    """
    groups: dict[Intent | None, list[str]] = {}
    for phrase in phrases:
        groups.setdefault(parse_intent(phrase, destinations, grammar), []).append(phrase)
    target = max([per_command, *(len(g) for g in groups.values())])
    out: list[str] = []
    for group in groups.values():
        copies = max(1, round(target / len(group)))
        for phrase in group:
            out.extend([phrase] * copies)
    if unknown:
        out.extend([unknown] * target)
    return out


def spot_command(
    words: Sequence[str],
    destinations: Sequence[str],
    grammar: Grammar | None = None,
    max_edge: int = MAX_EDGE_WORDS,
) -> tuple[Intent, int, int] | None:
    """The command in ``words`` with the fewest words dropped at its edges, as (intent, i, j).

    ``words[i:j]`` parses as the command; at most ``max_edge`` words are dropped, fewest first,
    then leading before trailing ones. ``None`` when no such span is a command.
    """
    n = len(words)
    for dropped in range(min(max_edge, n - 1) + 1):
        for i in range(dropped + 1):
            j = n - (dropped - i)
            intent = parse_intent(" ".join(words[i:j]), destinations, grammar)
            if intent is not None:
                return intent, i, j
    return None


def speech_span_s(pcm: np.ndarray, rate_hz: int = DECODER_RATE_HZ) -> float:
    """Seconds from the first to the last loud 10 ms frame: within 30 dB of the loudest (99th
    percentile) and 12 dB above the floor (10th percentile), never less than 3 dB below the loudest.

    What a command's words must cover: a word loop can answer a long sentence with one short
    word ("네") whose own time says nothing about the rest.
    """
    hop = max(rate_hz // 100, 1)
    n = len(pcm) // hop
    if n == 0:
        return 0.0
    frames = pcm[: n * hop].astype(np.float64).reshape(n, hop)
    energy = 10.0 * np.log10(np.mean(frames**2, axis=1) + 1.0)
    loud, floor = np.percentile(energy, 99), np.percentile(energy, 10)
    loud_frames = np.flatnonzero(energy >= min(max(loud - 30.0, floor + 12.0), loud - 3.0))
    return float(loud_frames[-1] - loud_frames[0] + 1) * hop / rate_hz


def _word_times(words: list[dict]) -> list[float]:
    """Each word's duration in seconds (1 each when Vosk gave no times)."""
    out = []
    for w in words:
        try:
            out.append(max(float(w["end"]) - float(w["start"]), 0.0))
        except (KeyError, TypeError, ValueError):
            out.append(1.0)
    return out


def recognition_from_vosk_result(
    result: dict,
    destinations: Sequence[str],
    grammar: Grammar | None = None,
    min_confidence: float = DEFAULT_MIN_CONFIDENCE,
    duration_s: float = 0.0,
    *,
    policy: AcceptPolicy | None = None,
    confusability: Confusability | None = None,
    max_edge: int = MAX_EDGE_WORDS,
    speech_s: float = 0.0,
) -> Recognition:
    """A Vosk result (``{"text": ..., "result": [{"word", "conf", "start", "end"}, ...]}``).

    The unknown word anywhere rejects the utterance; otherwise the command is spotted
    (:func:`spot_command`) and its confidence is the least confident kept word's times the share
    of the heard time it covers (the words' time, or ``speech_s``, the loud part of the audio,
    when longer: :func:`speech_span_s`); below the policy's threshold for its action it is rejected. A
    command that changes state (:data:`STATE_CHANGING`) is never spotted: with extra words it is
    rejected (a guessed "네" would confirm a destination, a guessed "취소" drop the route).
    """
    policy = policy or AcceptPolicy(min_confidence, DEFAULT_STATE_MARGIN, DEFAULT_SURE_ABOVE)
    heard = " ".join(str(result.get("text", "")).split())
    tokens = heard.split()
    if not tokens or any(t in UNKNOWN_WORDS for t in tokens):
        return Recognition("", None, 0.0, heard=heard, duration_s=duration_s)
    words = [w for w in (result.get("result") or []) if isinstance(w, dict)]
    if [str(w.get("word", "")) for w in words] != tokens:
        words = [{"word": t, "conf": 1.0} for t in tokens]  # no word details: the text decides
    spotted = spot_command(tokens, destinations, grammar, max_edge)
    if spotted is None:
        return Recognition("", None, 0.0, heard=heard, duration_s=duration_s)
    intent, i, j = spotted
    times = _word_times(words)
    heard_s = max(sum(times), speech_s)
    covered = min(sum(times[i:j]) / heard_s, 1.0) if heard_s > 0 else (j - i) / len(tokens)
    confidence = min(float(w.get("conf", 0.0)) for w in words[i:j]) * covered
    guessed = (i, j) != (0, len(tokens))
    if not policy.accepts(intent, confidence) or (guessed and intent.action in STATE_CHANGING):
        return Recognition("", None, confidence, heard=heard, duration_s=duration_s)
    text = " ".join(tokens[i:j])
    confusable = confusability or destination_confusability(destinations, grammar)
    confirm = policy.confirm_first(intent, confidence, confusable)
    return Recognition(text, intent, confidence, heard=heard, duration_s=duration_s, confirm_first=confirm)


class VoskRecognizer(RecognizerBase):
    """Grammar-constrained recognition with a Vosk model folder."""

    name = "vosk"

    def __init__(
        self,
        destinations: Sequence[str],
        model_path: str | Path,
        grammar: Grammar | None = None,
        *,
        min_confidence: float | None = None,
        state_margin: float | None = None,
        sure_above: float | None = None,
    ) -> None:
        """Thresholds left ``None`` come from the grammar file's ``[vosk]`` table (:func:`calibration`)
        or the defaults."""
        try:
            import vosk
        except ImportError:
            raise BackendUnavailable(
                "vosk is not installed: pip install 'vosk>=0.3.45'; or use --backend pocketsphinx"
            ) from None
        folder = check_model_folder(model_path)
        self.grammar = grammar or load_grammar()
        self.destinations = tuple(destinations)
        tuned = calibration(self.grammar)
        self.min_confidence = _pick(min_confidence, tuned.get("min_confidence"), DEFAULT_MIN_CONFIDENCE)
        self.policy = AcceptPolicy(
            self.min_confidence,
            _pick(state_margin, tuned.get("state_margin"), DEFAULT_STATE_MARGIN),
            _pick(sure_above, tuned.get("sure_above"), DEFAULT_SURE_ABOVE),
        )
        self.confusability = destination_confusability(self.destinations, self.grammar)
        vosk.SetLogLevel(-1)
        try:
            self._model = vosk.Model(str(folder))
        except Exception as err:  # noqa: BLE001 - vosk raises a bare Exception("Failed to create a model")
            raise BackendUnavailable(
                f"{folder}: Vosk could not load this model ({err}); {MODEL_HINT}"
            ) from None
        self._vosk = vosk
        self.unknown_word = next((w for w in UNKNOWN_WORDS if self._knows(w)), None)
        self.missing_words = self._check_vocabulary(folder)
        # Phrases with a word the model lacks are left out (Vosk would drop the word and hear
        # another phrase); the unknown word is added by weighted_phrases.
        self.phrases = vosk_phrases(self.grammar, self.destinations, unknown=False, known=self._knows)
        self._grammar_json = json.dumps(
            weighted_phrases(self.phrases, self.destinations, self.grammar, self.unknown_word),
            ensure_ascii=False,  # Vosk reads \\uXXXX escapes as (unknown) words
        )

    def restricted(self, actions: Iterable[str]) -> VoskRecognizer:
        """A recognizer on the same model that hears only ``actions`` (others are rejected).

        For a question with few answers: while a destination waits for "네" / "아니요", the
        yes/no list leaves Vosk's word loop no other words to wander into (Korean tuning set:
        19 of 20 answers right instead of 7 of 20 with the whole grammar, 49 of 50 other
        utterances rejected). Closing it leaves this recognizer's model open.
        """
        wanted = set(actions)
        unknown = sorted(wanted - set(ACTIONS))
        if unknown or not wanted:
            raise ValueError(f"restricted(): unknown or no actions {unknown}; choose from {list(ACTIONS)}")
        view = copy.copy(self)
        view.phrases = [p for p in self.phrases if _action(p, self.destinations, self.grammar) in wanted]
        view._grammar_json = json.dumps(
            weighted_phrases(view.phrases, self.destinations, self.grammar, self.unknown_word),
            ensure_ascii=False,
        )
        return view

    def _knows(self, word: str) -> bool:
        find = getattr(self._model, "vosk_model_find_word", None)
        return True if find is None else find(word) >= 0

    def _check_vocabulary(self, folder: Path) -> list[str]:
        """The grammar's words the model lacks, warned about; refuses the model when a command
        is left unsayable. A destination with no sayable form is warned about by name."""
        fixed = self.grammar.vocabulary() | {w for seq in self.grammar.wake for w in seq}
        missing = sorted(w for w in fixed if not self._knows(w))
        unsayable = [
            a
            for a in ACTIONS
            if a != "navigate"
            and not any(all(self._knows(w) for w in seq) for seq in self.grammar.sentences(a))
        ]
        if len(unsayable) == len(ACTIONS) - 1:
            raise BackendUnavailable(
                f"{folder}: this Vosk model knows none of the words of {self.grammar.path} "
                "(a model of another language?); pass the grammar of the model's language"
            )
        if unsayable:
            raise BackendUnavailable(
                f"{self.grammar.path}: the Vosk model {folder} lacks the word(s) {_quoted(missing)}, "
                f"so {', '.join(unsayable)} cannot be said; spell those phrases with the model's words"
            )
        if missing:
            warnings.warn(
                f"{self.grammar.path}: the Vosk model {folder} lacks the word(s) {_quoted(missing)}; "
                "the phrases with them are left out",
                VoskVocabularyWarning,
                stacklevel=3,
            )
        silent = [d for d in self.destinations if not destination_sentences(self.grammar, [d], self._knows)]
        if silent:
            words = sorted(
                {
                    w
                    for d in silent
                    for f in destination_forms(d, self.grammar)
                    for w in f.split()
                    if not self._knows(w)
                }
            )
            warnings.warn(
                f"the Vosk model {folder} cannot say the destination(s) {_quoted(silent)} (it lacks "
                f"{_quoted(words)}); add their words as synonyms in {self.grammar.path}",
                VoskVocabularyWarning,
                stacklevel=3,
            )
        return missing

    def recognize_pcm(self, samples: np.ndarray, rate_hz: int) -> Recognition:
        """Recognize one utterance; the unknown word or a low confidence rejects it."""
        pcm = to_pcm16(samples, rate_hz, DECODER_RATE_HZ)
        duration_s = len(pcm) / DECODER_RATE_HZ
        rec = self._vosk.KaldiRecognizer(self._model, DECODER_RATE_HZ, self._grammar_json)
        rec.SetWords(True)
        raw = pcm.tobytes()
        step = _CHUNK_SAMPLES * 2
        for i in range(0, len(raw), step):
            rec.AcceptWaveform(raw[i : i + step])
        return recognition_from_vosk_result(
            json.loads(rec.FinalResult()),
            self.destinations,
            self.grammar,
            self.min_confidence,
            duration_s,
            policy=self.policy,
            confusability=self.confusability,
            speech_s=speech_span_s(pcm),
        )

    def close(self) -> None:
        """Drop the model."""
        self._model = None


def _action(phrase: str, destinations: Sequence[str], grammar: Grammar) -> str | None:
    intent = parse_intent(phrase, destinations, grammar)
    return None if intent is None else intent.action


def _pick(*values: float | None) -> float:
    """The first value given."""
    return float(next(v for v in values if v is not None))


def _quoted(words: Sequence[str], most: int = 6) -> str:
    """'a', 'b' and 3 more."""
    listed = ", ".join(repr(w) for w in words[:most])
    return listed + (f" and {len(words) - most} more" if len(words) > most else "")
