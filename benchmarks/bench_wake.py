"""Hands-free listening benchmark: the wake word in a continuous stream, clean and in noise.

Each condition is one long recording, as an open microphone hears it: the set's commands said
after the wake word ("isana, where am i", "hey isana, ..."), the same commands said without it,
and the set's other sentences, in random order with 1-2.5 s of room between them, all under
one continuous noise (babble, HVAC, street) at 20 / 10 / 5 dB SNR. The stream is cut by
:class:`isana.hmi.asr.segmenter.UtteranceSegmenter` and every cut decoded through a
:class:`isana.hmi.asr.wake.WakeFilter`, exactly as ``HandsFree`` does (without its threads).

Systems, in the same run on the same audio:

- ``optional``: as shipped: the push-to-talk recognizer (wake word optional in its grammar)
  behind the filter, so one recognizer serves both ways of talking;
- ``required``: a recognizer built on the grammar with the wake word required
  (:func:`isana.hmi.asr.wake.wake_grammar`) behind the same filter.

    python benchmarks/bench_wake.py [--set tuning|heldout] [--family espeak|flite|all] [--limit N]

Prints per system and condition: wake-word commands acted on right, commands acted on that were
said without the wake word, other sentences acted on (false activations), wrong actions, cuts
decoded and the real-time factor (decode CPU time / stream time; < 0.1 = faster than 10x real time).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer  # noqa: E402
from isana.hmi.asr.segmenter import SegmenterSettings, UtteranceSegmenter  # noqa: E402
from isana.hmi.asr.wake import WakeFilter, starts_with_wake, wake_grammar  # noqa: E402
from isana.intent import Intent, load_grammar  # noqa: E402
from tests.voice.evalset import HELDOUT, NOISES, RATE, TUNING, demo_destinations, load_set, pink, synthesize  # noqa: E402

_WAKES = ("isana", "hey isana", "okay isana")
_BLOCK = 1024


@dataclass(frozen=True)
class Said:
    """One utterance in the stream: where, what, and what it should do (None: nothing)."""

    start: int
    end: int
    text: str
    expected: Intent | None
    #: a command said without the wake word (it must not be acted on)
    bare: bool = False


@dataclass
class Tally:
    wake_right: int = 0
    wake_said: int = 0
    bare_acted: int = 0
    bare_said: int = 0
    other_acted: int = 0
    other_said: int = 0
    wrong: int = 0
    cuts: int = 0
    decode_s: float = 0.0
    audio_s: float = 0.0
    misses: list[str] = field(default_factory=list)


def build_stream(evalset, noise: str, snr_db: float | None, rng: np.random.Generator):
    """The condition's recording and what was said where."""
    # (text, what it should do, said without the wake word, the item whose voice says it)
    pieces: list[tuple[str, Intent | None, bool, Any]] = []
    for k, item in enumerate(evalset.commands):
        if starts_with_wake(item.text, load_grammar()):
            pieces.append((item.text, item.expected, False, item))
            continue
        pieces.append((f"{_WAKES[k % 3]} {item.text}", item.expected, False, item))
        pieces.append((item.text, None, True, item))
    pieces.extend((item.text, None, False, item) for item in evalset.out_of_grammar)
    audio = [synthesize(text, i.voice, i.rate_wpm, i.pitch) for text, _, _, i in pieces]
    order = rng.permutation(len(pieces))
    gaps = rng.uniform(1.0, 2.5, size=len(pieces) + 1)
    n = int(sum(a.size for a in audio) + gaps.sum() * RATE) + RATE
    tone_dbfs = float(np.median([p[3].room_tone_dbfs for p in pieces]))
    x = pink(n, rng) * 32768.0 * 10 ** (tone_dbfs / 20)
    said: list[Said] = []
    at = int(gaps[0] * RATE)
    speech_power: list[float] = []
    for j, k in enumerate(order):
        text, expected, bare, _ = pieces[k]
        speech = audio[k]
        x[at : at + speech.size] += speech
        said.append(Said(at, at + speech.size, text, expected, bare))
        speech_power.append(float(np.mean(speech**2)))
        at += speech.size + int(gaps[j + 1] * RATE)
    if snr_db is not None:
        power = float(np.mean(speech_power))
        x += NOISES[noise](n, rng) * np.sqrt(power / 10 ** (snr_db / 10))
    return np.clip(np.round(x), -32768, 32767).astype(np.int16), said


def run(
    listener: WakeFilter,
    pcm: np.ndarray,
    said: list[Said],
    tally: Tally,
    where: str,
    *,
    settings: SegmenterSettings | None = None,
) -> None:
    segmenter = UtteranceSegmenter(RATE, settings)
    acted_on: dict[int, Intent] = {}
    cuts = []
    for i in range(0, pcm.size, _BLOCK):
        cuts.extend(segmenter.push(pcm[i : i + _BLOCK]))
    cuts.extend(segmenter.flush())
    for cut in cuts:
        t0 = time.process_time()
        result = listener.listen(cut.pcm, RATE)
        tally.decode_s += time.process_time() - t0
        tally.cuts += 1
        intent = result.recognition.intent
        if not result.woke or intent is None:
            continue
        overlap = [k for k, s in enumerate(said) if s.start < cut.end_sample and cut.start_sample < s.end]
        if not overlap:
            tally.other_acted += 1
            tally.misses.append(f"[{where}] acted on noise: {result.recognition.heard!r}")
            continue
        k = max(
            overlap, key=lambda k: min(said[k].end, cut.end_sample) - max(said[k].start, cut.start_sample)
        )
        acted_on.setdefault(k, intent)
    tally.audio_s += pcm.size / RATE
    for k, s in enumerate(said):
        got = acted_on.get(k)
        if s.expected is not None:
            tally.wake_said += 1
            tally.wake_right += got == s.expected
            tally.wrong += got is not None and got != s.expected
            if got != s.expected:
                tally.misses.append(f"[{where}] {s.text!r} -> {got}")
        if s.expected is None:
            if s.bare:
                tally.bare_said += 1
                tally.bare_acted += got is not None
            else:
                tally.other_said += 1
                tally.other_acted += got is not None
            if got is not None:
                tally.misses.append(f"[{where}] acted on {s.text!r} (said without the wake word): {got}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--set", choices=("tuning", "heldout"), default="heldout")
    ap.add_argument("--family", choices=("espeak", "flite", "all"), default="espeak")
    ap.add_argument("--limit", type=int, default=None, help="first N commands and sentences only")
    ap.add_argument("--only", action="append", choices=("required", "optional"))
    ap.add_argument("--misses", action="store_true")
    ap.add_argument("--start-db", type=float, default=None, help="segmenter: start above the floor (dB)")
    ap.add_argument("--pause-s", type=float, default=None, help="segmenter: pause that ends an utterance")
    args = ap.parse_args()
    changes: dict[str, float] = {}
    if args.start_db is not None:
        changes["start_above_floor_db"] = args.start_db
    if args.pause_s is not None:
        changes["end_pause_s"] = args.pause_s
    settings = SegmenterSettings(**changes) if changes else None
    evalset = load_set(TUNING if args.set == "tuning" else HELDOUT, args.family)
    if args.limit:
        n = args.limit
        oog = evalset.out_of_grammar[:n]
        evalset = dataclasses.replace(evalset, commands=evalset.commands[:n], out_of_grammar=oog)
    names = demo_destinations()
    systems = {}
    for name in args.only or ("optional", "required"):
        grammar = wake_grammar() if name == "required" else load_grammar()
        systems[name] = WakeFilter(PocketSphinxRecognizer(names, grammar), load_grammar())
    print(
        f"set {evalset.name} ({args.family}): {len(evalset.commands)} commands with and without the "
        f"wake word, {len(evalset.out_of_grammar)} other sentences, in one stream per condition"
    )
    print(
        "\n| system | condition | wake commands right | said without wake, acted on | other speech acted on "
        "| wrong action | cuts | RTF |"
    )
    print("|---|---|---|---|---|---|---|---|")
    misses: list[str] = []
    for name, listener in systems.items():
        totals: dict[str, Tally] = {}
        for c, (noise, snr) in enumerate(evalset.conditions()):
            key = "clean" if snr is None else f"{snr:g} dB"
            pcm, said = build_stream(evalset, noise, snr, np.random.default_rng([evalset.seed, c]))
            tally = totals.setdefault(key, Tally())
            run(listener, pcm, said, tally, f"{name} {noise} {snr}", settings=settings)
        for key, t in totals.items():
            rtf = t.decode_s / max(t.audio_s, 1e-9)
            print(
                f"| {name} | {key} | {t.wake_right}/{t.wake_said} | {t.bare_acted}/{t.bare_said} | "
                f"{t.other_acted}/{t.other_said} | {t.wrong} | {t.cuts} | {rtf:.3f} |"
            )
            misses.extend(t.misses)
    if args.misses:
        print("\n".join(misses))


if __name__ == "__main__":
    main()
