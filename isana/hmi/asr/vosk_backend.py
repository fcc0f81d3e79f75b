"""Vosk (Kaldi) with the command grammar passed as a phrase list to ``KaldiRecognizer``.

Used when a Vosk model folder is configured (``--vosk-model DIR`` or ``ISANA_VOSK_MODEL``). The
phrase list ends with ``"[unk]"`` so speech outside the grammar comes back as unknown and is
rejected; word confidences below ``min_confidence`` reject the utterance too.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from isana.errors import BackendUnavailable
from isana.hmi.asr.audio import DECODER_RATE_HZ, to_pcm16
from isana.hmi.asr.base import Recognition, RecognizerBase
from isana.hmi.asr.decision import AcceptPolicy
from isana.hmi.asr.jsgf import vosk_phrases
from isana.intent import Grammar, load_grammar, parse_intent
from isana.intent.confusion import Confusability, destination_confusability

__all__ = ["MODEL_HINT", "VoskRecognizer", "check_model_folder", "recognition_from_vosk_result"]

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


def recognition_from_vosk_result(
    result: dict,
    destinations: Sequence[str],
    grammar: Grammar | None = None,
    min_confidence: float = DEFAULT_MIN_CONFIDENCE,
    duration_s: float = 0.0,
    *,
    policy: AcceptPolicy | None = None,
    confusability: Confusability | None = None,
) -> Recognition:
    """A Vosk result (``{"text": ..., "result": [{"word", "conf"}, ...]}``) as a Recognition.

    The confidence is the least confident word's; "[unk]" anywhere, a text that is not a
    command, or a confidence below the policy's threshold for its action rejects the utterance.
    """
    policy = policy or AcceptPolicy(min_confidence, DEFAULT_STATE_MARGIN, DEFAULT_SURE_ABOVE)
    heard = " ".join(str(result.get("text", "")).split())
    words = result.get("result") or []
    confs = [float(w.get("conf", 0.0)) for w in words if isinstance(w, dict)]
    confidence = min(confs) if confs else (1.0 if heard else 0.0)
    if not heard or "[unk]" in heard.split():
        return Recognition("", None, 0.0, heard=heard, duration_s=duration_s)
    intent = parse_intent(heard, destinations, grammar)
    if not policy.accepts(intent, confidence):
        return Recognition("", None, confidence, heard=heard, duration_s=duration_s)
    confusable = confusability or destination_confusability(destinations, grammar)
    confirm = policy.confirm_first(intent, confidence, confusable)
    return Recognition(heard, intent, confidence, heard=heard, duration_s=duration_s,
                       confirm_first=confirm)


class VoskRecognizer(RecognizerBase):
    """Grammar-constrained recognition with a Vosk model folder."""

    name = "vosk"

    def __init__(
        self,
        destinations: Sequence[str],
        model_path: str | Path,
        grammar: Grammar | None = None,
        *,
        min_confidence: float = DEFAULT_MIN_CONFIDENCE,
        state_margin: float = DEFAULT_STATE_MARGIN,
        sure_above: float = DEFAULT_SURE_ABOVE,
    ) -> None:
        try:
            import vosk
        except ImportError:
            raise BackendUnavailable(
                "vosk is not installed: pip install 'vosk>=0.3.45'; or use --backend pocketsphinx"
            ) from None
        folder = check_model_folder(model_path)
        self.grammar = grammar or load_grammar()
        self.destinations = tuple(destinations)
        self.min_confidence = float(min_confidence)
        self.policy = AcceptPolicy(self.min_confidence, float(state_margin), float(sure_above))
        self.confusability = destination_confusability(self.destinations, self.grammar)
        vosk.SetLogLevel(-1)
        try:
            self._model = vosk.Model(str(folder))
        except Exception as err:  # noqa: BLE001 - vosk raises a bare Exception("Failed to create a model")
            raise BackendUnavailable(
                f"{folder}: Vosk could not load this model ({err}); {MODEL_HINT}"
            ) from None
        self._vosk = vosk
        # Words the model lacks would be dropped from its grammar with a warning: leave those
        # phrases out, and "[unk]" too when the model has no such word.
        self.phrases = vosk_phrases(self.grammar, self.destinations, unknown=self._knows("[unk]"),
                                    known=self._knows)
        if not self.phrases:
            raise BackendUnavailable(
                f"{folder}: this Vosk model knows none of the words of {self.grammar.path} "
                "(a model of another language?); pass the grammar of the model's language"
            )

    def _knows(self, word: str) -> bool:
        find = getattr(self._model, "vosk_model_find_word", None)
        return True if find is None else find(word) >= 0

    def recognize_pcm(self, samples: np.ndarray, rate_hz: int) -> Recognition:
        """Recognize one utterance; "[unk]" or low word confidence rejects it."""
        pcm = to_pcm16(samples, rate_hz, DECODER_RATE_HZ)
        duration_s = len(pcm) / DECODER_RATE_HZ
        phrases = json.dumps(self.phrases, ensure_ascii=False)  # Vosk reads \uXXXX escapes as words
        rec = self._vosk.KaldiRecognizer(self._model, DECODER_RATE_HZ, phrases)
        rec.SetWords(True)
        raw = pcm.tobytes()
        step = _CHUNK_SAMPLES * 2
        for i in range(0, len(raw), step):
            rec.AcceptWaveform(raw[i : i + step])
        return recognition_from_vosk_result(
            json.loads(rec.FinalResult()), self.destinations, self.grammar, self.min_confidence, duration_s,
            policy=self.policy, confusability=self.confusability,
        )

    def close(self) -> None:
        """Drop the model."""
        self._model = None
