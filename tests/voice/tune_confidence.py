"""Refit PocketSphinx's calibrated confidence and thresholds on the tuning set (never the held-out).

    python -m tests.voice.tune_confidence [--family espeak|flite|all] [SAVE.pkl | --load SAVE.pkl]

Decodes ``tuning_set.toml`` (every condition; every synthesizer family unless ``--family`` says
one, each family from the set's seed as on its own) with the shipped front end, fits a logistic
regression of "the hypothesis is the command said" on the decode's scores (the features of
:func:`isana.hmi.asr.pocketsphinx_backend.calibrated_confidence`), then grid-searches the
thresholds (questions, state-changing margin of at least 0.05: a misheard "cancel" costs more than
a misheard question, navigation) for the best mean accuracy over the
clean / 20 / 10 / 5 dB conditions with >= 90 % of the out-of-grammar speech rejected and >= 75 %
of it clean. Prints the constants to paste into ``pocketsphinx_backend.py`` and a leave-one-voice-out
check of the fit.
"""

from __future__ import annotations

import itertools
from collections import defaultdict

import numpy as np

from isana.hmi.asr.calibration import CALIBRATION_CLIP, calibration_features
from isana.hmi.asr.decision import STATE_CHANGING
from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer
from isana.hmi.asr.wake import command_word_count
from isana.intent import parse_intent
from tests.voice.evalset import RATE, TUNING, demo_destinations, family_of, load_families, render


def features(f: tuple[float, ...], n_words: int) -> list[float]:
    return list(calibration_features(f, n_words))


def collect(family: str = "all") -> list[dict]:
    names = demo_destinations()
    rec = PocketSphinxRecognizer(names)
    rows = []
    for s in load_families(TUNING, family):
        rng = np.random.default_rng(s.seed)
        for noise, snr in s.conditions():
            for item in (*s.commands, *s.out_of_grammar):
                r = rec.recognize_pcm(render(item, noise, snr, rng), RATE)
                intent = parse_intent(r.heard, names) if r.heard else None
                x = features(rec.last_features, command_word_count(r.heard, rec.grammar)) if r.heard else None
                rows.append(
                    {"snr": snr, "voice": item.voice, "expected": item.expected, "intent": intent, "x": x}
                )
    rec.close()
    return rows


def fit(rows: list[dict], l2: float = 1e-2, steps: int = 3000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    usable = [r for r in rows if r["x"] is not None and r["intent"] is not None]
    x = np.array([r["x"] for r in usable])
    y = np.array([float(r["expected"] is not None and r["intent"] == r["expected"]) for r in usable])
    mu, sd = x.mean(axis=0), x.std(axis=0) + 1e-9
    z = np.c_[(x - mu) / sd, np.ones(len(x))]
    w = np.zeros(z.shape[1])
    for _ in range(steps):
        p = 1 / (1 + np.exp(-z @ w))
        w -= 0.5 * (z.T @ (p - y) / len(y) + l2 * np.r_[w[:-1], 0])
    return mu, sd, w


def predict(model, x) -> float:
    """As the recognizer computes it: standardized, clipped to +-CALIBRATION_CLIP deviations."""
    mu, sd, w = model
    z = np.clip((np.asarray(x) - mu) / sd, -CALIBRATION_CLIP, CALIBRATION_CLIP)
    return float(1 / (1 + np.exp(-(np.r_[z, 1] @ w))))


def tally(rows, accept) -> dict[str, tuple[float, float]]:
    t: dict[str, list[int]] = defaultdict(lambda: [0, 0, 0, 0])
    for r in rows:
        key = "clean" if r["snr"] is None else f"{r['snr']:g} dB"
        ok = r["intent"] is not None and accept(r)
        if r["expected"] is None:
            t[key][2] += 1
            t[key][3] += not ok
        else:
            t[key][0] += 1
            t[key][1] += ok and r["intent"] == r["expected"]
    out = {k: (v[1] / max(v[0], 1), v[3] / max(v[2], 1)) for k, v in t.items()}
    tot = [sum(v[i] for v in t.values()) for i in range(4)]
    out["all"] = (tot[1] / tot[0], tot[3] / tot[2])
    return out


def accepter(tq: float, ts: float, tn: float, key: str = "p"):
    """Accept a decode at the questions / state-changing margin / navigation thresholds."""

    def accept(r) -> bool:
        a = r["intent"].action
        return r[key] >= (tn if a == "navigate" else tq + ts if a in STATE_CHANGING else tq)

    return accept


def grid(rows, key: str = "p"):
    best = []
    for tq, ts, tn in itertools.product(
        np.arange(0.3, 0.81, 0.05), np.arange(0.05, 0.21, 0.05), np.arange(0.3, 0.81, 0.05)
    ):
        o = tally(rows, accepter(tq, ts, tn, key))
        if o["all"][1] >= 0.9 and o["clean"][1] >= 0.75:
            best.append((float(np.mean([o[k][0] for k in o if k != "all"])), tq, ts, tn, o))
    return sorted(best, key=lambda b: -b[0])


def main(argv: list[str] | None = None) -> None:
    import argparse
    import pickle

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--family", choices=["espeak", "flite", "all"], default="all", help="synthesizer")
    parser.add_argument("--load", metavar="PKL", help="refit on features saved by an earlier run")
    parser.add_argument(
        "save", nargs="?", metavar="PKL", help="keep the decoded features for further analysis"
    )
    args = parser.parse_args(argv)
    if args.load:
        with open(args.load, "rb") as f:
            rows = pickle.load(f)
    else:
        rows = collect(args.family)
    if args.save:
        with open(args.save, "wb") as f:
            pickle.dump(rows, f)
    print(f"{len(rows)} decodes, voices: {', '.join(sorted({r['voice'] for r in rows}))}")
    model = fit(rows)
    for r in rows:
        r["p"] = predict(model, r["x"]) if r["x"] is not None and r["intent"] is not None else 0.0
    mu, sd, w = model
    print("CALIBRATION_MEAN =", tuple(round(float(v), 4) for v in mu))
    print("CALIBRATION_SCALE =", tuple(round(float(v), 4) for v in sd))
    print("CALIBRATION_WEIGHTS =", tuple(round(float(v), 4) for v in w[:-1]))
    print("CALIBRATION_BIAS =", round(float(w[-1]), 4))
    best = grid(rows)
    for score, tq, ts, tn, o in best[:5]:
        print(
            f"{score:.3f} questions {tq:.2f} state +{ts:.2f} navigate {tn:.2f}: "
            + "  ".join(f"{k} {a:.0%}/{b:.0%}" for k, (a, b) in o.items())
        )
    for fam in sorted({family_of(r["voice"]) for r in rows}) if best else ():  # the best, per family
        o = tally([r for r in rows if family_of(r["voice"]) == fam], accepter(*best[0][1:4]))
        print(f"  {fam}: " + "  ".join(f"{k} {a:.0%}/{b:.0%}" for k, (a, b) in o.items()))
    wrong = [
        r["p"]
        for r in rows
        if r["intent"] is not None and r["intent"].action == "navigate" and r["intent"] != r["expected"]
    ]
    print(f"highest confidence of a wrong navigation: {max(wrong, default=0):.3f}")
    for v in sorted({r["voice"] for r in rows}):  # leave one voice out: does the fit generalize?
        m = fit([r for r in rows if r["voice"] != v])
        for r in rows:
            if r["voice"] == v:
                r["cv"] = predict(m, r["x"]) if r["x"] is not None and r["intent"] is not None else 0.0
    for score, tq, ts, tn, o in grid(rows, "cv")[:2]:
        print(
            f"leave-one-voice-out {score:.3f} {tq:.2f} +{ts:.2f} {tn:.2f}: "
            + "  ".join(f"{k} {a:.0%}/{b:.0%}" for k, (a, b) in o.items())
        )


if __name__ == "__main__":
    main()
