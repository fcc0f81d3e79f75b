"""PocketSphinx with a JSGF command grammar and its bundled US English model (the default).

Decoder settings and why (measured with ``benchmarks/bench_asr.py``, see docs/VOICE.md):

- ``bestpath=False``: the lattice best path often ends short of the grammar's final state
  ("how far is" for "how far is it"); the Viterbi path of the FSG search does not.
- batch cepstral mean normalization (``cmn=batch``, the whole utterance in one call): each
  utterance is normalized by its own mean, so it decodes the same whatever came before, and the
  first utterance of a process is not decoded against the model's generic prior (the stock live
  estimate makes a cold first command fail and carries one recording's channel into the next).
- the JSGF is factored (prefix tree, ``<destination>`` referenced once), which keeps the search
  graph small: the flat list of a map's forms decoded many times slower than real time.
- no politeness fillers in the decoding grammar (typed text still accepts "please"): optional
  words let out-of-grammar speech hide in them ("repeat please please").
- quiet room tone is added before and after the samples, so speech clipped at the edges
  (push-to-talk released early) still starts and ends in silence.
- confidence, in [0, 1] = worst word × covered × path² × exp(slope · (SNR − 40 dB)), where
  *worst word* is the lowest per-second acoustic score of a word relative to the best senone of
  each frame (near 1 when the word explains the audio as well as any sound would), *covered* the
  share of loud frames the words take rather than silence or noise fillers (out-of-grammar
  speech forced onto a short command leaves much of itself to "silence"), *path* the whole
  path's per-second score; the SNR term (peak minus floor frame energy) has slope 0 since the
  tuning-set grid search. Below the action's threshold (:class:`~isana.hmi.asr.decision.AcceptPolicy`:
  higher for state-changing commands) the answer is a rejection.
- a 250 Hz high-pass first (hum, fan rumble); no speech above the floor (< 8 dB) is no command.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

from isana.errors import BackendUnavailable
from isana.hmi.asr.audio import DECODER_RATE_HZ, to_pcm16
from isana.hmi.asr.base import Recognition, RecognizerBase
from isana.hmi.asr.decision import AcceptPolicy
from isana.hmi.asr.jsgf import grammar_words, render_jsgf
from isana.hmi.asr.pronounce import ARPABET, espeak_pronunciations
from isana.intent import Grammar, load_grammar, parse_intent
from isana.intent.confusion import destination_confusability

__all__ = [
    "DEFAULT_MIN_CONFIDENCE",
    "DEFAULT_STATE_MARGIN",
    "DEFAULT_SURE_ABOVE",
    "PocketSphinxRecognizer",
    "highpass",
    "suppress_stationary_noise",
]

#: Utterances whose confidence is below this are rejected (tuned on tests/voice/tuning_set.toml).
DEFAULT_MIN_CONFIDENCE = 0.328
#: Extra confidence cancel / stop / reset / confirm / rides need (tuned on the tuning set).
DEFAULT_STATE_MARGIN = 0.02
#: A destination heard with at least this confidence (and no close neighbour) needs no confirmation.
DEFAULT_SURE_ABOVE = 0.6
#: Hum and rumble cut-off (tuning set, HVAC at 10 dB: 5 -> 11 of 31 right, babble 3 -> 5, clean
#: 27 -> 27). Steady-noise subtraction is an option, off: with it HVAC went to 14 but clean fell to
#: 26, and quiet clean speech ("where am i") came out as other commands.
DEFAULT_HIGHPASS_HZ = 250.0
DEFAULT_DENOISE = 0.0
#: Peak-to-floor frame energy below which there is no speech to recognize (silence, hiss).
MIN_SPEECH_DB = 8.0

#: Confidence = worst word × covered × path² × exp(slope · (SNR − 40 dB)), slope 0 (the speech-
#: presence check does the SNR term's old job); see the docstring.
#: Powers, slope and thresholds: a grid search on tests/voice/tuning_set.toml (best mean accuracy
#: over clean / 20 / 10 dB with >= 90 % of its out-of-grammar sentences rejected).
CONFIDENCE_COVER_POWER = 1.0
CONFIDENCE_PATH_POWER = 2.0
CONFIDENCE_SNR_SLOPE = 0.0
CONFIDENCE_SNR_REF_DB = 40.0

#: Decoder configuration beyond the bundled model's defaults (see the module docstring).
DECODER_SETTINGS: dict[str, object] = {
    "bestpath": False,
    "beam": 1e-60,
    "wbeam": 1e-40,
    "pbeam": 1e-60,
}

#: Cepstral mean per utterance: "utterance" (estimated from it in a first pass), "reset" (the
#: model's initial estimate, adapted live), "live" (carried over from earlier utterances: stock).
CMN_MODES = ("utterance", "batch", "reset", "live")

_SEARCH = "isana_commands"
#: Words of the phone loop that absorbs out-of-grammar speech (never part of a command).
GARBAGE_PREFIX = "zz_"
_CHUNK_SAMPLES = 2048
_CMN_FRAMES = 800
_CMN_MAX_REPEATS = 6
_FRAMES_PER_S = 100
_MIN_WORD_FRAMES = 15


class PocketSphinxRecognizer(RecognizerBase):
    """Grammar-constrained recognition with PocketSphinx's bundled en-us model.

    Words the dictionary lacks get the grammar file's pronunciations ("isana"), else espeak-ng's
    letter-to-sound rules; a destination form with a word neither knows is left out and listed
    in :attr:`unsayable_words`.
    """

    name = "pocketsphinx"

    def __init__(
        self,
        destinations: Sequence[str],
        grammar: Grammar | None = None,
        *,
        min_confidence: float = DEFAULT_MIN_CONFIDENCE,
        state_margin: float = DEFAULT_STATE_MARGIN,
        sure_above: float = DEFAULT_SURE_ABOVE,
        fillers: bool = False,
        settings: dict[str, object] | None = None,
        cmn: str = "batch",
        pad_s: float = 0.3,
        garbage_weight: float | None = None,
        highpass_hz: float = DEFAULT_HIGHPASS_HZ,
        denoise: float = DEFAULT_DENOISE,
    ) -> None:
        try:
            import pocketsphinx
        except ImportError:
            raise BackendUnavailable(
                "pocketsphinx is not installed: pip install 'pocketsphinx>=5'; or use --backend vosk"
            ) from None
        self.grammar = grammar or load_grammar()
        self.destinations = tuple(destinations)
        self.min_confidence = float(min_confidence)
        self.policy = AcceptPolicy(self.min_confidence, float(state_margin), float(sure_above))
        if cmn not in CMN_MODES:
            raise ValueError(f"cmn must be one of {CMN_MODES}, got {cmn!r}")
        self.cmn = cmn
        self.pad_s = float(pad_s)
        self.highpass_hz = float(highpass_hz)
        self.denoise = float(denoise)
        extra = {"cmn": "batch"} if cmn == "batch" else {}
        config = pocketsphinx.Config(
            lm=None, logfn=os.devnull, **{**DECODER_SETTINGS, **extra, **(settings or {})}
        )
        try:
            self._decoder = pocketsphinx.Decoder(config)
        except (RuntimeError, ValueError) as err:
            raise BackendUnavailable(
                f"pocketsphinx could not load its bundled model ({err}); reinstall pocketsphinx"
            ) from None
        self.added_words: dict[str, str] = {}
        self.unsayable_words = self._add_missing_words(grammar_words(self.grammar, self.destinations))
        garbage: list[str] = []
        if garbage_weight:
            for phone in sorted(ARPABET):
                word = f"{GARBAGE_PREFIX}{phone.lower()}"
                self._decoder.add_word(word, phone)
                garbage.append(word)
        self.jsgf = render_jsgf(
            self.grammar, self.destinations, known=self._knows, fillers=fillers,
            garbage=garbage, garbage_weight=garbage_weight or 0.0,
        )
        try:
            self._decoder.add_jsgf_string(_SEARCH, self.jsgf)
        except (RuntimeError, ValueError) as err:
            raise BackendUnavailable(f"pocketsphinx refused the command grammar ({err})") from None
        self._decoder.activate_search(_SEARCH)
        self._initial_cmn = self._decoder.get_cmn()
        self.confusability = destination_confusability(
            self.destinations, self.grammar, phones=self._decoder.lookup_word
        )

    def _knows(self, word: str) -> bool:
        return self._decoder.lookup_word(word) is not None

    def _add_missing_words(self, words: set[str]) -> tuple[str, ...]:
        missing = sorted(w for w in words if not self._knows(w))
        for word in missing:
            for i, phones in enumerate(self.grammar.pronunciations.get(word, ())):
                self._decoder.add_word(word if i == 0 else f"{word}({i + 1})", phones)
                self.added_words.setdefault(word, phones)
        still = [w for w in missing if not self._knows(w)]
        for word, phones in espeak_pronunciations(still).items():
            self._decoder.add_word(word, phones)
            self.added_words[word] = phones
        return tuple(w for w in missing if not self._knows(w))

    def recognize_pcm(self, samples: np.ndarray, rate_hz: int) -> Recognition:
        """Recognize one utterance; rejected (intent None, text "") below ``min_confidence``."""
        pcm = to_pcm16(samples, rate_hz, DECODER_RATE_HZ)
        duration_s = len(pcm) / DECODER_RATE_HZ
        if self.highpass_hz > 0:
            pcm = highpass(pcm, self.highpass_hz)
        if self.denoise > 0:
            pcm = suppress_stationary_noise(pcm, self.denoise)
        own = _frame_energy_db(pcm)
        if own.size == 0 or float(np.subtract(*np.percentile(own, [99, 10]))) < MIN_SPEECH_DB:
            # nothing above the floor (silence, steady hiss): no command, and no decoding either
            return Recognition("", None, 0.0, duration_s=duration_s)
        pcm = self._pad(pcm)
        self._energy_db = _frame_energy_db(pcm)
        heard, confidence = self._decode(pcm.tobytes())
        intent = parse_intent(heard, self.destinations, self.grammar) if heard else None
        if not self.policy.accepts(intent, confidence):
            return Recognition("", None, confidence, heard=heard, duration_s=duration_s)
        confirm = self.policy.confirm_first(intent, confidence, self.confusability)
        return Recognition(heard, intent, confidence, heard=heard, duration_s=duration_s,
                           confirm_first=confirm)

    def _pad(self, pcm: np.ndarray) -> np.ndarray:
        """Quiet room tone before and after, at about the level of the recording's quietest part."""
        n_pad = int(self.pad_s * DECODER_RATE_HZ)
        if n_pad == 0:
            return pcm
        x = pcm.astype(np.float32)
        if x.size >= 160:
            frames = x[: x.size // 160 * 160].reshape(-1, 160)
            floor = float(np.percentile(frames.std(axis=1), 10))
        else:
            floor = 0.0
        level = min(max(floor, 3.0), 300.0)
        rng = np.random.default_rng(0)  # the same tone every time: decoding stays reproducible
        padded = np.concatenate([rng.normal(0.0, level, n_pad), x, rng.normal(0.0, level, n_pad)])
        return np.clip(np.round(padded), -32768, 32767).astype(np.int16)

    def _decode(self, raw: bytes) -> tuple[str, float]:
        d = self._decoder
        if self.cmn == "utterance":
            # Estimate from this utterance alone: start from the model's prior and feed the audio
            # often enough (about 8 s) that the running estimate forgets the prior.
            d.set_cmn(self._initial_cmn)
            repeats = max(1, min(_CMN_MAX_REPEATS, math.ceil(_CMN_FRAMES * 320 / max(len(raw), 1))))
            d.start_utt()
            d.process_raw(raw * repeats, no_search=True, full_utt=True)
            d.end_utt()
            d.set_cmn(d.get_cmn())
        elif self.cmn == "batch":
            # The front end keeps state between utterances even in batch mode: start afresh so
            # the result depends on this utterance alone.
            d.reinit_feat()
        elif self.cmn == "reset":
            d.set_cmn(self._initial_cmn)
        d.start_utt()
        if self.cmn == "batch":
            d.process_raw(raw, full_utt=True)
        else:
            step = _CHUNK_SAMPLES * 2
            for i in range(0, len(raw), step):
                d.process_raw(raw[i : i + step])
        d.end_utt()
        hyp = d.hyp()
        if hyp is None or not hyp.hypstr.strip():
            return "", 0.0
        if GARBAGE_PREFIX in hyp.hypstr:
            return "", 0.0
        n_frames = max(d.n_frames(), 1)
        score = float(hyp.score)
        path_per_s = math.exp(math.log(score) * _FRAMES_PER_S / n_frames) if score > 0 else 0.0
        log_speech = 0.0
        speech_frames = 0
        worst = 1.0
        energy = self._energy_db
        if energy.size:
            # Loud = well above the room tone and within 40 dB of the peaks (digital silence
            # between synthetic words would otherwise put the floor at zero).
            floor_db, peak_db = np.percentile(energy, [10, 99])
            loud = energy > max(floor_db + 15.0, peak_db - 40.0)
        else:
            loud = energy.astype(bool)
        absorbed = 0
        for seg in d.seg() or ():
            word = seg.word
            if seg.start_frame < 0:
                continue
            if word.startswith(("<", "(", "[", "+")):
                a, b = seg.start_frame, min(seg.end_frame + 1, loud.size)
                absorbed += int(loud[a:b].sum()) if a < b else 0
                continue
            frames = seg.end_frame - seg.start_frame + 1
            if frames <= 0 or seg.ascore <= 0:
                continue
            log_speech += math.log(seg.ascore)
            speech_frames += frames
            # per second, but a word counts as at least _MIN_WORD_FRAMES long, so short words
            # ("it", "to") are not punished for having few frames to average over
            worst = min(worst, math.exp(math.log(seg.ascore) * _FRAMES_PER_S / max(frames, _MIN_WORD_FRAMES)))
        words_per_s = math.exp(log_speech * _FRAMES_PER_S / speech_frames) if speech_frames else 0.0
        covered = 1.0 - absorbed / max(int(loud.sum()), 1)
        #: (path score per second, word acoustic score per second, worst word, speech covered by words)
        snr_db = float(np.subtract(*np.percentile(energy, [99, 10]))) if energy.size else 0.0
        #: diagnostics: (path score/s, word score/s, worst word, speech covered, SNR dB)
        self.last_features = (path_per_s, words_per_s, worst, covered, snr_db)
        confidence = (
            worst
            * covered**CONFIDENCE_COVER_POWER
            * path_per_s**CONFIDENCE_PATH_POWER
            * math.exp(CONFIDENCE_SNR_SLOPE * (snr_db - CONFIDENCE_SNR_REF_DB))
        )
        return " ".join(hyp.hypstr.split()), min(max(confidence, 0.0), 1.0)

    def close(self) -> None:
        """Release the decoder."""
        self._decoder = None  # type: ignore[assignment]


def highpass(pcm: np.ndarray, cutoff_hz: float) -> np.ndarray:
    """Mains hum and fan rumble removed below ``cutoff_hz`` (4th-order Butterworth, zero phase)."""
    from scipy.signal import butter, sosfiltfilt

    if pcm.size < 64:
        return pcm
    sos = butter(4, cutoff_hz, btype="highpass", fs=DECODER_RATE_HZ, output="sos")
    y = sosfiltfilt(sos, pcm.astype(np.float64))
    return np.clip(np.round(y), -32768, 32767).astype(np.int16)


def suppress_stationary_noise(pcm: np.ndarray, strength: float, floor: float = 0.1) -> np.ndarray:
    """Spectral subtraction of a steady noise (hum, fans, hiss) estimated by minimum statistics.

    The noise power of each frequency is its 20th percentile over the utterance's 32 ms frames
    (speech comes and goes, steady noise stays); ``strength`` times it is subtracted from each
    frame's power, never below ``floor`` of the frame's own power (less musical noise).
    """
    from scipy.signal import istft, stft

    if pcm.size < 2048:
        return pcm
    x = pcm.astype(np.float64)
    _f, _t, spec = stft(x, fs=DECODER_RATE_HZ, nperseg=512, noverlap=384)
    power = np.abs(spec) ** 2
    noise = np.percentile(power, 20, axis=1, keepdims=True)
    gain = np.sqrt(np.maximum(1.0 - strength * noise / np.maximum(power, 1e-12), floor**2))
    _t2, y = istft(spec * gain, fs=DECODER_RATE_HZ, nperseg=512, noverlap=384)
    y = y[: x.size]
    if y.size < x.size:
        y = np.pad(y, (0, x.size - y.size))
    return np.clip(np.round(y), -32768, 32767).astype(np.int16)


def _frame_energy_db(pcm: np.ndarray) -> np.ndarray:
    """Log energy of each 10 ms decoder frame (25.6 ms windows, as the front end uses)."""
    x = pcm.astype(np.float32)
    hop, win = 160, 410
    n = max((len(x) - win) // hop + 1, 0)
    if n == 0:
        return np.zeros(0, dtype=np.float32)
    idx = np.arange(win)[None, :] + hop * np.arange(n)[:, None]
    power = np.mean(x[idx] ** 2, axis=1)
    return (10.0 * np.log10(power + 1.0)).astype(np.float32)
