"""PocketSphinx's calibrated confidence: a logistic model of the decode's scores, and its thresholds.

P(the hypothesis is the command that was said) from six scores of one decode — ln *worst word*,
ln *path*/s, ln *word score*/s, *covered*, SNR/40 dB and ln(number of words) (defined in
:mod:`isana.hmi.asr.pocketsphinx_backend`) — each standardized and clipped to ±2 deviations.
Weights and thresholds are fitted on ``tests/voice/tuning_set.toml`` only
(``python -m tests.voice.tune_confidence``, which prints a :class:`Calibration` to paste here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "CALIBRATION_CLIP",
    "FLOOR_AWARE_2026_12_25",
    "MAIN_2026_12_25",
    "SHIPPED",
    "SPAN_2026_12_25",
    "Calibration",
    "calibration_features",
]

#: Each standardized feature is clipped to this many deviations: beyond the range it was fitted
#: on (a studio-quiet recording's 75 dB SNR, where the tuning set's cleanest is about 45 dB) a
#: straight line says nothing, and must not make a guess sure.
CALIBRATION_CLIP = 2.0


@dataclass(frozen=True, slots=True)
class Calibration:
    """A fitted logistic model and the thresholds chosen on its outputs."""

    mean: tuple[float, ...]
    scale: tuple[float, ...]
    weights: tuple[float, ...]
    bias: float
    #: questions need this; state-changing commands this plus ``state_margin``
    min_confidence: float
    state_margin: float
    #: a navigation's threshold (it is asked back anyway below ``sure_above``)
    navigate: float
    #: a destination heard this surely (and not confusable) starts without confirmation
    sure_above: float

    def confidence(self, features: tuple[float, ...], n_words: int) -> float:
        """P(the hypothesis is the command said) from the decode's scores."""
        x = calibration_features(features, n_words)
        z = self.bias + sum(
            w * min(max((v - m) / s, -CALIBRATION_CLIP), CALIBRATION_CLIP)
            for w, v, m, s in zip(self.weights, x, self.mean, self.scale)
        )
        return 1.0 / (1.0 + math.exp(-max(min(z, 50.0), -50.0)))


def calibration_features(features: tuple[float, ...], n_words: int) -> tuple[float, ...]:
    """The calibrated confidence's inputs from the decode's scores (the tuning script fits on these)."""
    path, words, worst, covered, snr_db = features
    return (
        math.log(max(worst, 1e-6)),
        math.log(max(path, 1e-6)),
        math.log(max(words, 1e-6)),
        covered,
        snr_db / 40.0,
        math.log(max(n_words, 1)),
    )


#: As shipped on main at cef70bd (white room-tone pad), kept so the benchmark can measure it:
#: thresholds 0.45 / +0.10 / 0.50 (grid search, >= 90 % of the tuning set's other speech rejected
#: and >= 75 % of it clean), sure above 0.97 (the highest wrong navigation of the tuning set: 0.93).
MAIN_2026_12_25 = Calibration(
    mean=(-0.5881, -0.35, -0.4601, 0.8746, 0.8678, 1.1303),
    scale=(0.167, 0.1167, 0.1264, 0.1794, 0.2389, 0.6066),
    weights=(0.9339, 0.278, 1.0175, 0.6415, 0.6411, -1.1007),
    bias=-0.348,
    min_confidence=0.45,
    state_margin=0.10,
    navigate=0.50,
    sure_above=0.97,
)

#: Shipped from b876258 until the speaker span (kept so the benchmark can measure it): refitted on
#: the espeak-ng decodes with the shaped room-tone pad and the floor-aware end pointing: best mean
#: accuracy 0.742 over clean / 20 / 10 / 5 dB (84 / 80 / 72 / 61 %) at 91 % of the other speech
#: rejected (86 % clean); thresholds 0.50 / +0.05 / 0.45 (+0.10 scored 0.734); the highest wrong
#: navigation scored 0.80, so 0.97 stays the bar for "sure". Leave-one-voice-out: 0.714.
FLOOR_AWARE_2026_12_25 = Calibration(
    mean=(-0.57, -0.3379, -0.4569, 0.8749, 0.8599, 1.0718),
    scale=(0.1661, 0.111, 0.1327, 0.1794, 0.2292, 0.6222),
    weights=(0.8892, 0.0372, 1.3112, 0.759, 0.3092, -1.2156),
    bias=0.3966,
    min_confidence=0.50,
    state_margin=0.05,
    navigate=0.45,
    sure_above=0.97,
)

#: Shipped from 5fed5be until the wake word left the length score (kept so the benchmark can
#: measure it): refitted (``python -m tests.voice.tune_confidence --family all``) on the decodes of
#: every family of the tuning set (espeak-ng and flite, 1170) with the speaker span in babble
#: (:func:`isana.hmi.asr.frontend.speaker_span`): best mean accuracy 0.773 over clean / 20 / 10 /
#: 5 dB (92 / 88 / 71 / 58 %) at 90 % of the other speech rejected (82 % clean); the same script on
#: the front end before the span: 0.751. Thresholds 0.45 / +0.05 / 0.50; the highest wrong
#: navigation scored 0.86, so 0.97 stays the bar for "sure". Leave-one-voice-out: 0.758 (0.740).
SPAN_2026_12_25 = Calibration(
    mean=(-0.5281, -0.317, -0.4293, 0.8964, 0.7913, 1.0092),
    scale=(0.1923, 0.1128, 0.15, 0.1616, 0.2326, 0.6263),
    weights=(0.7952, 0.2267, 1.3938, 0.8813, 0.401, -0.9284),
    bias=0.5988,
    min_confidence=0.45,
    state_margin=0.05,
    navigate=0.50,
    sure_above=0.97,
)


#: Shipped: refitted (``python -m tests.voice.tune_confidence --family all``, 1170 decodes of both
#: families) with the length score counting the command's words only (a leading wake word left
#: out, :func:`isana.hmi.asr.wake.command_word_count`: "hey isana how far is it" had scored as a
#: six-word guess). Best mean accuracy 0.764 over clean / 20 / 10 / 5 dB (92 / 88 / 71 / 56 %) at
#: 90 % of the other speech rejected (79 % clean), thresholds 0.45 / +0.10 / 0.50 (+0.05: 0.762);
#: leave-one-voice-out 0.756. **No destination starts unasked** (``sure_above`` 1.01, beyond any
#: confidence): the tuning set's highest wrong navigation scored 0.865, but flite's awb saying
#: "take me to paris" was heard as "take me to stairs" at 0.98-0.99 (a name outside the map that
#: sounds like one on it: no score of the whole utterance, and no closeness between the map's
#: own names, can tell), so every destination heard by PocketSphinx is said back first.
SHIPPED = Calibration(
    mean=(-0.5281, -0.317, -0.4293, 0.8964, 0.7913, 0.9889),
    scale=(0.1923, 0.1128, 0.15, 0.1616, 0.2326, 0.6216),
    weights=(0.8314, 0.2422, 1.3801, 0.871, 0.4031, -0.886),
    bias=0.5978,
    min_confidence=0.45,
    state_margin=0.10,
    navigate=0.50,
    sure_above=1.01,
)
