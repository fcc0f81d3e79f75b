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
  (push-to-talk released early) still starts and ends in silence; it has the spectrum of the
  recording's own quietest part (:func:`isana.hmi.asr.frontend.pad_with_room_tone`): a white
  pad in low-frequency noise was heard as "find ..." (tuning set, HVAC 5 dB: 3 -> 26 of 31).
- energy end pointing: only the span within 20 dB of the loudest speech (the speaker at the
  microphone) is decoded, and in noise only frames 15 dB above the floor count (the bar between
  10 and 20 dB below the loudest); other voices and noise around the command would become words.
  With other people talking (the floor within 30 dB of the speech and moving), the span is the
  speaker's loudest stretch instead (:func:`isana.hmi.asr.frontend.speaker_span`): first-to-last
  loud frame kept every burst of babble that reached the bar.
- confidence, in [0, 1]: by default *calibrated*, a logistic model (fitted on the tuning set by
  ``tests/voice/tune_confidence.py``) of the decode's scores: *worst word* (the lowest per-second
  acoustic score of a word relative to the best senone of each frame), *path* and *word* scores
  per second, *covered* (the share of loud frames the words take rather than silence: other
  speech forced onto a short command leaves much of itself to "silence"), the SNR (peak minus
  floor frame energy) and the number of words. ``confidence="acoustic"`` is the earlier product
  worst word × covered × path²; ``confidence="margin"`` the score margin over a competing word
  loop (:mod:`isana.hmi.asr.verifier`, measured but too slow to ship). Below the action's
  threshold (:class:`~isana.hmi.asr.decision.AcceptPolicy`: higher for state-changing commands)
  the answer is a rejection.
- a 250 Hz high-pass first (hum, fan rumble); no speech above the floor (< 8 dB) is no command.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

from isana.errors import BackendUnavailable
from isana.hmi.asr.audio import DECODER_RATE_HZ, frame_energy_db, to_pcm16, trim_to_loudest_speaker
from isana.hmi.asr.base import Recognition, RecognizerBase
from isana.hmi.asr.calibration import SHIPPED, Calibration, calibration_features
from isana.hmi.asr.decision import AcceptPolicy
from isana.hmi.asr.frontend import SPAN_MARGIN_S, highpass, pad_with_room_tone, suppress_stationary_noise
from isana.hmi.asr.frontend import speaker_span as find_speaker_span
from isana.hmi.asr.jsgf import grammar_words, render_jsgf
from isana.hmi.asr.pronounce import ARPABET, espeak_pronunciations
from isana.hmi.asr.verifier import LoopVerifier, competitor_words, margin_confidence, path_score_per_frame
from isana.hmi.asr.wake import command_word_count
from isana.intent import Grammar, load_grammar, parse_intent
from isana.intent.confusion import destination_confusability

__all__ = [
    "DEFAULT_MIN_CONFIDENCE",
    "DEFAULT_STATE_MARGIN",
    "DEFAULT_SURE_ABOVE",
    "PocketSphinxRecognizer",
    "accept_policy",
    "calibrated_confidence",
    "calibration_features",
    "highpass",
    "suppress_stationary_noise",
]

#: The calibrated confidence's thresholds (questions; state-changing margin; a navigation's bar;
#: a destination sure enough to start unconfirmed), chosen with the fit on the tuning set
#: (tests/voice/tune_confidence.py): see isana.hmi.asr.calibration.SHIPPED.
DEFAULT_MIN_CONFIDENCE = SHIPPED.min_confidence
DEFAULT_STATE_MARGIN = SHIPPED.state_margin
DEFAULT_SURE_ABOVE = SHIPPED.sure_above
#: The session-start settings of the "acoustic" confidence (threshold, state margin, navigate
#: share, sure above), kept so the benchmark can measure the earlier system.
ACOUSTIC_POLICY = (0.328, 0.02, 0.5, 0.6)
#: Hum and rumble cut-off (tuning set, HVAC at 10 dB: 5 -> 11 of 31 right, babble 3 -> 5, clean
#: 27 -> 27). Steady-noise subtraction is an option, off: with it HVAC went to 14 but clean fell to
#: 26, and quiet clean speech ("where am i") came out as other commands.
DEFAULT_HIGHPASS_HZ = 250.0
DEFAULT_DENOISE = 0.0
#: Energy end pointing: only the span from the first to the last *loud* frame is decoded (the
#: speaker close to the microphone is the loudest); None decodes everything. Loud: within
#: DEFAULT_ENDPOINT_DB of the loudest speech, and at least ENDPOINT_ABOVE_FLOOR_DB above the
#: recording's floor, but never less than ENDPOINT_MIN_DB below the loudest (see endpoint_within_db).
#: Tuning set, right hypotheses of 403 commands: 304 at a fixed 20 dB, 315 with the floor rule
#: (babble at 10 dB SNR 12 -> 17 of 31, clean unchanged); a fixed 10 dB gave 319 but cut soft word
#: ends in quiet rooms ("what is around me" -> "what is around").
DEFAULT_ENDPOINT_DB: float | None = 20.0
ENDPOINT_ABOVE_FLOOR_DB = 15.0
ENDPOINT_MIN_DB = 10.0
#: How the confidence is made: "calibrated" (a logistic model of the decode's scores, fitted on the
#: tuning set), "acoustic" (worst word x covered x path^2, the earlier measure) or "margin"
#: (grammar vs. a competing word loop, isana.hmi.asr.verifier: measured, too slow to ship).
CONFIDENCE_MODES = ("calibrated", "acoustic", "margin")
DEFAULT_CONFIDENCE = "calibrated"
#: The room tone padded around an utterance: "shaped" like the recording's quietest part, or
#: "white" (flat; shipped until 2026-12-25, heard as "find ..." in low-frequency noise).
ROOM_TONES = ("shaped", "white")
#: Frequent words in the competing loop (plus the grammar's own words).
DEFAULT_LOOP_WORDS = 100
#: Margin (per frame, grammar minus loop) at which the confidence is 0.5, and its scale.
MARGIN_CENTRE = 0.0
MARGIN_SCALE = 4.0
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
        min_confidence: float | None = None,
        state_margin: float | None = None,
        sure_above: float | None = None,
        fillers: bool = False,
        settings: dict[str, object] | None = None,
        cmn: str = "batch",
        pad_s: float = 0.3,
        garbage_weight: float | None = None,
        highpass_hz: float = DEFAULT_HIGHPASS_HZ,
        denoise: float = DEFAULT_DENOISE,
        endpoint_db: float | None = DEFAULT_ENDPOINT_DB,
        confidence: str = DEFAULT_CONFIDENCE,
        loop_words: int = DEFAULT_LOOP_WORDS,
        calibration: Calibration = SHIPPED,
        room_tone: str = "shaped",
        endpoint_above_floor_db: float | None = ENDPOINT_ABOVE_FLOOR_DB,
        speaker_span: bool = True,
        wake_in_length: bool = False,
    ) -> None:
        try:
            import pocketsphinx
        except ImportError:
            raise BackendUnavailable(
                "pocketsphinx is not installed: pip install 'pocketsphinx>=5'; or use --backend vosk"
            ) from None
        self.grammar = grammar or load_grammar()
        self.destinations = tuple(destinations)
        self.calibration = calibration
        self.policy = accept_policy(confidence, min_confidence, state_margin, sure_above, calibration)
        self.min_confidence = self.policy.min_confidence
        self.cmn = _choice("cmn", cmn, CMN_MODES)
        self.confidence_mode = _choice("confidence", confidence, CONFIDENCE_MODES)
        self.room_tone = _choice("room_tone", room_tone, ROOM_TONES)
        self.endpoint_db, self.endpoint_above_floor_db = endpoint_db, endpoint_above_floor_db
        self.speaker_span = bool(speaker_span)
        self.wake_in_length = bool(wake_in_length)  # the length score counts a leading wake word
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
            self.grammar,
            self.destinations,
            known=self._knows,
            fillers=fillers,
            garbage=garbage,
            garbage_weight=garbage_weight or 0.0,
        )
        try:
            self._decoder.add_jsgf_string(_SEARCH, self.jsgf)
        except (RuntimeError, ValueError) as err:
            raise BackendUnavailable(f"pocketsphinx refused the command grammar ({err})") from None
        self._decoder.activate_search(_SEARCH)
        self._verifier = self._open_verifier(loop_words) if confidence == "margin" else None
        self._initial_cmn = self._decoder.get_cmn()
        self.confusability = destination_confusability(
            self.destinations, self.grammar, phones=self._decoder.lookup_word
        )

    def _open_verifier(self, n_words: int) -> LoopVerifier:
        words = [*competitor_words(limit=n_words), *sorted(grammar_words(self.grammar, self.destinations))]
        settings: dict[str, object] = {"cmn": "batch"} if self.cmn == "batch" else {"cmn": "live"}
        return LoopVerifier(words, self.added_words, settings)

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
        if self.endpoint_db is not None:
            pcm = self._end_point(pcm, own)
        pcm = pad_with_room_tone(pcm, self.pad_s, white=self.room_tone == "white")
        self._energy_db = _frame_energy_db(pcm)
        heard, confidence = self._decode(pcm.tobytes())
        if heard and self._verifier is not None:
            confidence = self._margin_confidence(pcm.tobytes())
        elif heard and self.confidence_mode == "calibrated":
            # the wake word is not part of the command: "hey isana how far is it" is 4 words long
            n_words = len(heard.split()) if self.wake_in_length else command_word_count(heard, self.grammar)
            confidence = self.calibration.confidence(self.last_features, n_words)
        intent = parse_intent(heard, self.destinations, self.grammar) if heard else None
        if not self.policy.accepts(intent, confidence):
            return Recognition("", None, confidence, heard=heard, duration_s=duration_s)
        confirm = self.policy.confirm_first(intent, confidence, self.confusability)
        return Recognition(
            heard, intent, confidence, heard=heard, duration_s=duration_s, confirm_first=confirm
        )

    def _end_point(self, pcm: np.ndarray, own: np.ndarray) -> np.ndarray:
        """The speaker's part of the recording (see the module docstring: energy end pointing)."""
        # the span is part of the floor-aware end pointing: a fixed bar (endpoint_above_floor_db
        # None, main at cef70bd as the benchmark's "start") decodes as it did
        floor_aware = self.endpoint_above_floor_db is not None
        span = find_speaker_span(own) if self.speaker_span and floor_aware else None
        if span is not None:
            keep = int(SPAN_MARGIN_S * _FRAMES_PER_S)
            return pcm[max(span[0] - keep, 0) * 160 : min((span[1] + keep) * 160 + 410, pcm.size)]
        within = float(self.endpoint_db or 0.0)
        if self.endpoint_above_floor_db is not None:
            within = endpoint_within_db(own, within, self.endpoint_above_floor_db)
        return trim_to_loudest_speaker(pcm, within)

    def _margin_confidence(self, raw: bytes) -> float:
        """The grammar's path score minus the competing loop's, per frame, as a confidence."""
        hyp = self._decoder.hyp()
        grammar = path_score_per_frame(hyp.score, self._decoder.n_frames()) if hyp is not None else None
        loop, self.last_loop_words = self._verifier.score_per_frame(raw) if self._verifier else (None, "")
        if grammar is None:
            return 0.0
        if loop is None:  # the loop found no path at all: nothing competes
            return 1.0
        self.last_margin = grammar - loop
        return margin_confidence(self.last_margin, MARGIN_CENTRE, MARGIN_SCALE)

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
        """Release the decoders."""
        self._decoder = None  # type: ignore[assignment]
        if self._verifier is not None:
            self._verifier.close()


def accept_policy(
    confidence: str,
    min_confidence: float | None,
    state_margin: float | None,
    sure_above: float | None,
    calibration: Calibration = SHIPPED,
) -> AcceptPolicy:
    """The thresholds of a confidence mode, each overridable (None: the mode's tuned value)."""
    c = calibration
    base = (
        (c.min_confidence, c.state_margin, c.navigate / c.min_confidence, c.sure_above)
        if confidence == "calibrated"
        else ACOUSTIC_POLICY
    )
    return AcceptPolicy(
        float(base[0] if min_confidence is None else min_confidence),
        float(base[1] if state_margin is None else state_margin),
        float(base[3] if sure_above is None else sure_above),
        navigate_share=base[2],
    )


def calibrated_confidence(
    features: tuple[float, ...], n_words: int, calibration: Calibration = SHIPPED
) -> float:
    """P(the hypothesis is the command said) from the decode's scores (:class:`Calibration`)."""
    return calibration.confidence(features, n_words)


def endpoint_within_db(
    energy_db: np.ndarray, widest_db: float, above_floor_db: float = ENDPOINT_ABOVE_FLOOR_DB
) -> float:
    """How far below the loudest speech (99th percentile frame) a frame still counts as speech.

    ``widest_db`` in a quiet room; in noise, a frame must also stand ``above_floor_db`` above the
    floor (10th percentile): nearer the floor it may as well be the noise (other voices), but at
    least ENDPOINT_MIN_DB is kept. Clean speech is cut as before (its floor is far below).
    """
    peak, floor = np.percentile(energy_db, [99, 10])
    room = float(peak - floor) - above_floor_db
    return max(min(widest_db, room), min(ENDPOINT_MIN_DB, widest_db))


def _choice(name: str, value: str, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")
    return value


def _frame_energy_db(pcm: np.ndarray) -> np.ndarray:
    """Log energy of each 10 ms decoder frame (see :func:`isana.hmi.asr.audio.frame_energy_db`)."""
    return frame_energy_db(pcm)
