"""Voice-command recognition benchmark: intent accuracy, rejection and speed of PocketSphinx.

Builds a test set by synthesizing commands of the grammar with espeak-ng (several voices and
variants, 140–190 words per minute, half a second of room tone before and after), clean and
mixed with noise at 10 dB SNR, plus out-of-grammar sentences; destinations come from the demo
building's map. Runs ISANA's tuned PocketSphinx recognizer and, side by side in the same
process, the baseline (stock PocketSphinx settings on the same JSGF grammar: one pass with the
live cepstral mean, lattice best path, no padding, no confidence rejection).

    python benchmarks/bench_asr.py [--map maps/demo/building.json] [--per-action 8] [--markdown]

Prints intent accuracy clean / 10 dB, out-of-grammar rejection, per-command failures, real-time
factors (decode CPU time / audio time: the machine is shared, so CPU time, not wall time) and
the ratio tuned / baseline.
"""

from __future__ import annotations

import argparse
import io
import random
import shutil
import statistics
import subprocess
import sys
import time
import wave
from collections import Counter, defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from isana.hmi.asr.audio import DECODER_RATE_HZ, to_pcm16  # noqa: E402
from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer  # noqa: E402
from isana.intent import ACTIONS, Intent, destination_forms, load_grammar  # noqa: E402

#: espeak-ng voices and variants of the test set (default formant voices and Klatt variants).
VOICES = ("en-us", "en-gb", "en-us+klatt", "en-gb+klatt3", "en-us+f3", "en-029", "en-us+klatt4",
          "en-gb-x-rp+m3")
RATES_WPM = (140, 155, 170, 190)
ROOM_TONE_S = 0.5
ROOM_TONE_DBFS = -55.0
NOISE_SNR_DB = 10.0

#: Everyday speech the grammar must not accept (near misses included).
OUT_OF_GRAMMAR = (
    "what is the weather like today",
    "play some music please",
    "call my sister",
    "turn off the lights",
    "what time is it",
    "i would like a cup of coffee",
    "the meeting starts at noon",
    "take me to the moon",
    "where is my phone",
    "read my messages",
    "how old are you",
    "set an alarm for seven",
    "open the door for me",
    "is it going to rain",
    "tell me a joke",
    "order a pizza",
    "the quick brown fox jumps over the lazy dog",
    "thank you very much",
    "good morning everyone",
    "can you hear me",
    "where can i buy a ticket",
    "my name is john",
    "send an email to my boss",
    "what did you have for lunch",
)


@dataclass(frozen=True)
class Utterance:
    text: str
    expected: Intent | None
    voice: str
    rate_wpm: int
    clean: np.ndarray  # int16 at 16 kHz, room tone included
    speech_span: tuple[int, int]


def map_destinations(map_path: Path) -> list[str]:
    """The map's destination names (unique, map order)."""
    from isana.io.mapfile import load_map
    from isana.mapping.places import destinations

    return list(dict.fromkeys(p.name for p in destinations(load_map(map_path))))


def synthesize(text: str, voice: str, rate_wpm: int) -> np.ndarray:
    """espeak-ng speech as int16 at 16 kHz."""
    out = subprocess.run(
        ["espeak-ng", "-v", voice, "-s", str(rate_wpm), "--stdout", text],
        capture_output=True, check=True,
    ).stdout
    with wave.open(io.BytesIO(out)) as w:
        rate = w.getframerate()
        raw = w.readframes(w.getnframes())
    x = np.frombuffer(raw[: len(raw) // 2 * 2], dtype=np.int16)
    return to_pcm16(x, rate, DECODER_RATE_HZ)


def pink_noise(n: int, rng: np.random.Generator) -> np.ndarray:
    """Unit-variance pink (1/f) noise: what ventilation and distant crowds sound like."""
    spectrum = rng.normal(size=n // 2 + 1) + 1j * rng.normal(size=n // 2 + 1)
    freqs = np.fft.rfftfreq(n, 1.0 / DECODER_RATE_HZ)
    spectrum /= np.sqrt(np.maximum(freqs, 20.0))
    x = np.fft.irfft(spectrum, n)
    return (x / (x.std() + 1e-12)).astype(np.float32)


def with_room_tone(speech: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, tuple[int, int]]:
    n_pad = int(ROOM_TONE_S * DECODER_RATE_HZ)
    level = 32768.0 * 10 ** (ROOM_TONE_DBFS / 20)
    tone = pink_noise(len(speech) + 2 * n_pad, rng) * level
    x = tone.copy()
    x[n_pad : n_pad + len(speech)] += speech.astype(np.float32)
    return np.clip(x, -32768, 32767).astype(np.int16), (n_pad, n_pad + len(speech))


def mix_noise(u: Utterance, snr_db: float, rng: np.random.Generator) -> np.ndarray:
    """The utterance with pink noise at ``snr_db`` relative to the speech part's power."""
    x = u.clean.astype(np.float32)
    a, b = u.speech_span
    speech_power = float(np.mean(x[a:b] ** 2))
    noise = pink_noise(len(x), rng) * np.sqrt(speech_power / 10 ** (snr_db / 10))
    return np.clip(x + noise, -32768, 32767).astype(np.int16)


def build_test_set(destinations: Sequence[str], per_action: int, seed: int) -> tuple[list, list]:
    """(commands, out-of-grammar) utterances, deterministic for a seed."""
    grammar = load_grammar()
    rng = random.Random(seed)
    nrng = np.random.default_rng(seed)
    wake = [" ".join(w) for w in grammar.wake]
    commands: list[Utterance] = []
    k = 0
    for action in ACTIONS:
        sentences = grammar.sentences(action)
        for i in range(per_action):
            seq = list(rng.choice(sentences))
            expected = Intent(action)
            if action == "navigate":
                name = destinations[(i * 7 + seed) % len(destinations)]
                form = rng.choice(destination_forms(name, grammar))
                seq = [w for s in seq for w in (form.split() if s == "<destination>" else [s])]
                expected = Intent("navigate", name)
            text = " ".join(seq)
            if rng.random() < 0.4:
                text = f"{rng.choice(wake)} {text}"
            voice = VOICES[k % len(VOICES)]
            rate = RATES_WPM[(k // len(VOICES)) % len(RATES_WPM)]
            k += 1
            clean, span = with_room_tone(synthesize(text, voice, rate), nrng)
            commands.append(Utterance(text, expected, voice, rate, clean, span))
    oog: list[Utterance] = []
    for j, text in enumerate(OUT_OF_GRAMMAR):
        voice = VOICES[j % len(VOICES)]
        rate = RATES_WPM[j % len(RATES_WPM)]
        clean, span = with_room_tone(synthesize(text, voice, rate), nrng)
        oog.append(Utterance(text, None, voice, rate, clean, span))
    return commands, oog


@dataclass
class Score:
    correct: int = 0
    total: int = 0
    rejected_oog: int = 0
    total_oog: int = 0
    decode_s: float = 0.0
    audio_s: float = 0.0

    @property
    def accuracy(self) -> float:
        return self.correct / max(self.total, 1)

    @property
    def rejection(self) -> float:
        return self.rejected_oog / max(self.total_oog, 1)

    @property
    def rtf(self) -> float:
        return self.decode_s / max(self.audio_s, 1e-9)


def evaluate(recognizer, commands, oog, noisy: bool, seed: int):
    """Score plus per-utterance rows (action, voice, rate, text, heard, ok)."""
    rng = np.random.default_rng(seed + (1 if noisy else 0))
    score = Score()
    rows = []
    times = []
    for u in [*commands, *oog]:
        pcm = mix_noise(u, NOISE_SNR_DB, rng) if noisy else u.clean
        t0 = time.process_time()
        rec = recognizer.recognize_pcm(pcm, DECODER_RATE_HZ)
        dt = time.process_time() - t0
        times.append(dt / (len(pcm) / DECODER_RATE_HZ))
        score.decode_s += dt
        score.audio_s += len(pcm) / DECODER_RATE_HZ
        if u.expected is None:
            score.total_oog += 1
            ok = rec.intent is None
            score.rejected_oog += ok
        else:
            score.total += 1
            ok = rec.intent == u.expected
            score.correct += ok
        rows.append((u.expected.action if u.expected else "(out of grammar)", u.voice, u.rate_wpm,
                     u.text, rec.heard, rec.confidence, rec.intent, ok))
    return score, rows, statistics.median(times)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--map", default=str(REPO / "maps" / "demo" / "building.json"))
    parser.add_argument("--per-action", type=int, default=8, help="utterances per command (default 8)")
    parser.add_argument("--seed", type=int, default=9)
    parser.add_argument("--no-baseline", action="store_true", help="skip the stock-settings baseline")
    parser.add_argument("--min-confidence", type=float, default=None)
    parser.add_argument("--cmn", default=None, help="cepstral mean mode of the tuned recognizer")
    parser.add_argument("--settings", default=None, help="extra decoder settings as JSON")
    args = parser.parse_args(argv)
    if shutil.which("espeak-ng") is None:
        print("bench_asr: espeak-ng is needed to synthesize the test set (apt install espeak-ng)")
        return 2
    destinations = map_destinations(Path(args.map))
    print(f"map {args.map}: {len(destinations)} destinations; grammar {load_grammar().path}")
    t0 = time.perf_counter()
    commands, oog = build_test_set(destinations, args.per_action, args.seed)
    audio_s = sum(len(u.clean) for u in [*commands, *oog]) / DECODER_RATE_HZ
    print(f"test set: {len(commands)} commands + {len(oog)} out-of-grammar, {audio_s:.0f} s of audio, "
          f"voices {', '.join(VOICES)}, rates {RATES_WPM} wpm "
          f"(synthesized in {time.perf_counter() - t0:.0f} s)")

    kwargs: dict = {} if args.min_confidence is None else {"min_confidence": args.min_confidence}
    if args.cmn:
        kwargs["cmn"] = args.cmn
    if args.settings:
        import json

        kwargs["settings"] = json.loads(args.settings)
    systems = {"isana": lambda: PocketSphinxRecognizer(destinations, **kwargs)}
    if not args.no_baseline:
        systems["baseline"] = lambda: PocketSphinxRecognizer(
            destinations, min_confidence=0.0, cmn="live", pad_s=0.0, fillers=False,
            settings={"bestpath": True, "beam": 1e-48, "wbeam": 7e-29, "pbeam": 1e-48},
        )
    results = {}
    for name, make in systems.items():
        print(f"decoding with {name} ...", file=sys.stderr, flush=True)
        rec = make()
        for noisy in (False, True):
            results[(name, noisy)] = evaluate(rec, commands, oog, noisy, args.seed)
        rec.close()

    print()
    print("| system | condition | intent accuracy | out-of-grammar rejected "
          "| median RTF (CPU) | overall RTF (CPU) |")
    print("|---|---|---|---|---|---|")
    for (name, noisy), (score, _rows, med) in results.items():
        print(f"| {name} | {'10 dB SNR' if noisy else 'clean'} | {score.correct}/{score.total} "
              f"= {score.accuracy:.1%} | {score.rejected_oog}/{score.total_oog} = {score.rejection:.1%} "
              f"| {med:.3f} | {score.rtf:.3f} |")
    if "baseline" in systems:
        for noisy in (False, True):
            a, _, ma = results[("isana", noisy)]
            b, _, mb = results[("baseline", noisy)]
            ratio = a.accuracy / max(b.accuracy, 1e-9)
            print(f"ratio isana/baseline ({'10 dB' if noisy else 'clean'}): accuracy {ratio:.2f}, "
                  f"median decode time {ma / mb:.2f}")

    print()
    print("Per command, ISANA (clean | 10 dB): correct/total")
    per: dict[str, list[Counter]] = defaultdict(lambda: [Counter(), Counter()])
    for noisy in (False, True):
        for row in results[("isana", noisy)][1]:
            per[row[0]][noisy]["total"] += 1
            per[row[0]][noisy]["ok"] += row[-1]
    print("| command | clean | 10 dB |")
    print("|---|---|---|")
    for action, (c, n) in per.items():
        print(f"| {action} | {c['ok']}/{c['total']} | {n['ok']}/{n['total']} |")
    voices: dict[str, list[Counter]] = defaultdict(lambda: [Counter(), Counter()])
    for noisy in (False, True):
        for row in results[("isana", noisy)][1]:
            if row[0] != "(out of grammar)":
                voices[row[1]][noisy]["total"] += 1
                voices[row[1]][noisy]["ok"] += row[-1]
    print()
    print("| voice | clean | 10 dB |")
    print("|---|---|---|")
    for voice, (c, n) in voices.items():
        print(f"| {voice} | {c['ok']}/{c['total']} | {n['ok']}/{n['total']} |")
    print()
    print("Failures (ISANA):")
    for noisy in (False, True):
        for action, voice, rate, text, heard, conf, intent, ok in results[("isana", noisy)][1]:
            if not ok:
                got = "rejected" if intent is None else intent.action
                if intent is not None and intent.destination:
                    got += f" → {intent.destination}"
                print(f"  [{'10dB' if noisy else 'clean'}] {action:16s} {voice:14s} {rate} wpm  "
                      f"said {text!r}  heard {heard!r} ({conf:.2f}) → {got}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
