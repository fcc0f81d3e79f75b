"""Voice evaluation sets: TOML lists of phrases → synthetic speech in room tone and noise, scored.

``tuning_set.toml`` is where thresholds are chosen; ``heldout_set.toml`` is only ever measured.
Speech is synthesized at test time by two synthesizer families: **espeak** (espeak-ng formant
voices; the set's top-level ``voices`` / ``rates_wpm`` / ``pitches``) and **flite** (the set's
``[flite]`` table: flite's voices, made from recordings of people; an item's voice is then
``"flite:<name>"``). Room tone and the noises (babble, HVAC hum, street, pink) are generated from
the set's fixed seed, so a run is reproducible; the babble bed is always espeak-ng voices.
"""

from __future__ import annotations

import io
import re
import subprocess
import tempfile
import time
import tomllib
import wave
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from isana.hmi.asr.audio import DECODER_RATE_HZ, to_pcm16
from isana.intent import Intent

HERE = Path(__file__).parent
TUNING = HERE / "tuning_set.toml"
HELDOUT = HERE / "heldout_set.toml"
RATE = DECODER_RATE_HZ
#: Synthesizer families a set can hold; "all" in :func:`load_set` means every one of them.
FAMILIES = ("espeak", "flite")
#: flite's nominal speaking rate at duration_stretch 1 (words per minute).
FLITE_WPM = 150.0

#: Long sentences several voices say at once to make babble (none is a command).
_BABBLE_TEXT = (
    "the committee will meet again next week to discuss the budget and the schedule",
    "she told me the shop on the corner sells the best bread in the whole town",
    "after the rain stopped we walked along the river and watched the boats go by",
    "most of the students had already left when the lecture finally began",
)
_BABBLE_VOICES = ("en-us", "en-gb", "en-us+f2", "en-gb-x-rp")


def demo_destinations() -> list[str]:
    """The demo building's destination names (the app's default building), in map order."""
    from isana.io.mapfile import load_map
    from isana.mapping.places import destinations
    from isana.resources import DEMO_DIR

    return list(dict.fromkeys(p.name for p in destinations(load_map(DEMO_DIR / "building.json"))))


@dataclass(frozen=True)
class Item:
    """One utterance: its text, what it means (None: out of grammar) and how it is spoken.

    ``voice`` names the synthesizer too: an espeak-ng voice ("en-gb") or "flite:<voice>".
    ``pitch`` is espeak-ng's pitch (0-99) or, for flite, a factor on the voice's own pitch.
    """

    text: str
    expected: Intent | None
    voice: str
    rate_wpm: int
    pitch: float
    room_tone_dbfs: float

    @property
    def family(self) -> str:
        return family_of(self.voice)


@dataclass(frozen=True)
class EvalSet:
    name: str
    seed: int
    commands: tuple[Item, ...]
    out_of_grammar: tuple[Item, ...]
    noises: tuple[str, ...]
    snrs_db: tuple[float, ...]
    #: "espeak", "flite" or "all"
    family: str = "espeak"

    def conditions(self) -> list[tuple[str, float | None]]:
        """("clean", None) then every (noise, SNR) pair."""
        return [("clean", None), *((n, s) for s in self.snrs_db for n in self.noises)]


def family_of(voice: str) -> str:
    """The synthesizer family of an item's voice: "flite" for "flite:<name>", else "espeak"."""
    return voice.split(":", 1)[0] if ":" in voice else "espeak"


def _family_items(data: dict, family: str) -> tuple[tuple[Item, ...], tuple[Item, ...]]:
    """The set's commands and sentences as spoken by one family, voices/rates/pitches cycled."""
    spec = data if family == "espeak" else data[family]
    prefix = "" if family == "espeak" else f"{family}:"
    voices = [prefix + v for v in spec["voices"]]
    rates, pitches = spec["rates_wpm"], spec["pitches"]
    tones = spec.get("room_tone_dbfs", data["room_tone_dbfs"])

    def item(k: int, text: str, expected: Intent | None) -> Item:
        return Item(
            text,
            expected,
            voices[k % len(voices)],
            rates[(k // len(voices)) % len(rates)],
            pitches[k % len(pitches)],
            float(tones[k % len(tones)]),
        )

    commands = tuple(
        item(k, c["text"], Intent(c["action"], c.get("destination"))) for k, c in enumerate(data["commands"])
    )
    oog = tuple(item(k + 3, text, None) for k, text in enumerate(data["out_of_grammar"]))
    return commands, oog


def load_set(path: Path = HELDOUT, family: str = "espeak") -> EvalSet:
    """The set spoken by one synthesizer family, or by every one ("all": espeak's items first).

    Raises:
        ValueError: an unknown family, or one the set has no table for.
    """
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    wanted = FAMILIES if family == "all" else (family,)
    for f in wanted:
        if f not in FAMILIES or (f != "espeak" and f not in data):
            raise ValueError(
                f"{path.name}: no synthesizer family {f!r} (families: {', '.join(FAMILIES)}, all)"
            )
    parts = [_family_items(data, f) for f in wanted]
    return EvalSet(
        path.stem,
        int(data["seed"]),
        tuple(i for commands, _ in parts for i in commands),
        tuple(i for _, oog in parts for i in oog),
        tuple(data["noises"]),
        tuple(float(s) for s in data["snrs_db"]),
        family,
    )


def load_families(path: Path = HELDOUT, family: str = "espeak") -> list[EvalSet]:
    """One set per family ("all": each family on its own), so each is decoded with the set's
    seed from the start and a family's figures do not depend on which others run with it."""
    return [load_set(path, f) for f in (FAMILIES if family == "all" else (family,))]


@lru_cache(maxsize=512)
def synthesize(text: str, voice: str, rate_wpm: int, pitch: float = 50) -> np.ndarray:
    """Speech as float32 at 16 kHz (int16 scale), by espeak-ng or, for "flite:<voice>", flite."""
    if family_of(voice) == "flite":
        return _flite(text, voice.split(":", 1)[1], rate_wpm, pitch)
    raw = subprocess.run(
        ["espeak-ng", "-v", voice, "-s", str(rate_wpm), "-p", f"{pitch:g}", "--stdout", text],
        capture_output=True,
        check=True,
        timeout=60,
    ).stdout
    return _wav_to_16k(io.BytesIO(raw))


def _flite(text: str, voice: str, rate_wpm: int, pitch: float) -> np.ndarray:
    """flite's speech: rate as duration_stretch = 150 / wpm, pitch as f0_shift (a factor on the
    voice's own pitch; flite 2.2's rms ignores it). Its 16 or 8 kHz output goes via a temp file.

    Raises:
        ValueError: flite has no such voice (flite itself would speak with its default voice).
    """
    if voice not in flite_voices():
        raise ValueError(f"flite has no voice {voice!r} (flite -lv: {', '.join(flite_voices())})")
    with tempfile.NamedTemporaryFile(suffix=".wav") as out:
        subprocess.run(
            [
                "flite",
                "-voice",
                voice,
                "--setf",
                f"duration_stretch={FLITE_WPM / rate_wpm:.4f}",
                "--setf",
                f"f0_shift={pitch:g}",
                "-t",
                text,
                "-o",
                out.name,
            ],
            capture_output=True,
            check=True,
            timeout=60,
        )
        return _wav_to_16k(out.name)


@lru_cache(maxsize=1)
def flite_voices() -> tuple[str, ...]:
    """The voices ``flite -lv`` lists."""
    out = subprocess.run(["flite", "-lv"], capture_output=True, text=True, check=True, timeout=30).stdout
    return tuple(out.split(":", 1)[-1].split())


def _wav_to_16k(source) -> np.ndarray:
    with wave.open(source) as w:
        rate = w.getframerate()
        frames = w.readframes(w.getnframes())
    x = np.frombuffer(frames[: len(frames) // 2 * 2], dtype=np.int16)
    return to_pcm16(x, rate, RATE).astype(np.float32)


def _unit(x: np.ndarray) -> np.ndarray:
    return (x / (x.std() + 1e-12)).astype(np.float32)


def pink(n: int, rng: np.random.Generator) -> np.ndarray:
    spec = rng.normal(size=n // 2 + 1) + 1j * rng.normal(size=n // 2 + 1)
    spec /= np.sqrt(np.maximum(np.fft.rfftfreq(n, 1.0 / RATE), 20.0))
    return _unit(np.fft.irfft(spec, n))


def hvac(n: int, rng: np.random.Generator) -> np.ndarray:
    """Mains hum and its harmonics over a fan's low, broad rumble."""
    t = np.arange(n) / RATE
    mains = rng.choice([50.0, 60.0])
    hum = sum(np.sin(2 * np.pi * mains * k * t + rng.uniform(0, 6.3)) / k for k in (1, 2, 3, 4, 6))
    spec = rng.normal(size=n // 2 + 1) + 1j * rng.normal(size=n // 2 + 1)
    f = np.fft.rfftfreq(n, 1.0 / RATE)
    spec *= 1.0 / (1.0 + (f / 300.0) ** 2)
    return _unit(0.6 * _unit(hum) + _unit(np.fft.irfft(spec, n)))


def street(n: int, rng: np.random.Generator) -> np.ndarray:
    """Traffic rumble swelling as cars pass, with a horn now and then."""
    spec = rng.normal(size=n // 2 + 1) + 1j * rng.normal(size=n // 2 + 1)
    spec /= np.maximum(np.fft.rfftfreq(n, 1.0 / RATE), 20.0)
    rumble = _unit(np.fft.irfft(spec, n))
    t = np.arange(n) / RATE
    swell = 0.6 + 0.4 * np.sin(2 * np.pi * t / rng.uniform(2.0, 5.0) + rng.uniform(0, 6.3))
    x = rumble * swell
    start = int(rng.uniform(0, max(n - RATE // 3, 1)))
    tt = np.arange(min(RATE // 3, n - start)) / RATE
    x[start : start + tt.size] += 1.5 * (np.sign(np.sin(2 * np.pi * 420 * tt)) + np.sin(2 * np.pi * 520 * tt))
    return _unit(x)


@lru_cache(maxsize=1)
def _babble_bed() -> np.ndarray:
    voices = [synthesize(t, v, 165) for t, v in zip(_BABBLE_TEXT, _BABBLE_VOICES)]
    n = max(v.size for v in voices)
    bed = np.zeros(n * 2, dtype=np.float32)
    for k, v in enumerate(voices):
        for rep in range(2):
            off = (k * n // 4 + rep * n) % (2 * n - v.size)
            bed[off : off + v.size] += _unit(v)
    return _unit(bed)


def babble(n: int, rng: np.random.Generator) -> np.ndarray:
    bed = _babble_bed()
    start = int(rng.integers(0, bed.size))
    return _unit(np.resize(np.roll(bed, -start), n))


_WAKE = re.compile(r"^((hey|okay|ok) )?isana\b")

NOISES = {"pink": pink, "hvac": hvac, "street": street, "babble": babble}


def render(item: Item, noise: str, snr_db: float | None, rng: np.random.Generator) -> np.ndarray:
    """The utterance in half a second of room tone each side, mixed with ``noise`` at ``snr_db``."""
    speech = synthesize(item.text, item.voice, item.rate_wpm, item.pitch)
    pad = RATE // 2
    n = speech.size + 2 * pad
    x = pink(n, rng) * 32768.0 * 10 ** (item.room_tone_dbfs / 20)
    x[pad : pad + speech.size] += speech
    if snr_db is not None:
        power = float(np.mean(speech**2))
        x += NOISES[noise](n, rng) * np.sqrt(power / 10 ** (snr_db / 10))
    return np.clip(np.round(x), -32768, 32767).astype(np.int16)


@dataclass
class Tally:
    """Counts for one condition."""

    right: int = 0
    commands: int = 0
    rejected_oog: int = 0
    oog: int = 0
    wrong_destination_unconfirmed: int = 0
    #: commands said with the wake word ("isana ...", "hey isana ..."): right / said
    wake_right: int = 0
    wake_commands: int = 0
    decode_s: float = 0.0
    audio_s: float = 0.0
    failures: list[str] = field(default_factory=list)
    #: commands [right, said] per noise and SNR ("babble 10 dB", "clean")
    by_noise: dict[str, list[int]] = field(default_factory=dict)

    @property
    def accuracy(self) -> float:
        return self.right / max(self.commands, 1)

    @property
    def rejection(self) -> float:
        return self.rejected_oog / max(self.oog, 1)

    @property
    def rtf(self) -> float:
        return self.decode_s / max(self.audio_s, 1e-9)


def evaluate(recognizer, evalset: EvalSet, conditions=None, limit: int | None = None) -> dict[str, Tally]:
    """Tallies keyed "clean", "20 dB", "10 dB", "5 dB" (noise types pooled) and "all"."""
    tallies: dict[str, Tally] = {}
    rng = np.random.default_rng(evalset.seed)
    items = [*evalset.commands[:limit], *evalset.out_of_grammar[:limit]]
    for noise, snr in conditions or evalset.conditions():
        key = "clean" if snr is None else f"{snr:g} dB"
        tally = tallies.setdefault(key, Tally())
        for item in items:
            pcm = render(item, noise, snr, rng)
            t0 = time.process_time()
            rec = recognizer.recognize_pcm(pcm, RATE)
            tally.decode_s += time.process_time() - t0
            tally.audio_s += pcm.size / RATE
            score(tally, item, rec, noise if snr is None else f"{noise} {snr:g} dB")
    total = Tally()
    for t in tallies.values():
        for name in (
            "right",
            "commands",
            "rejected_oog",
            "oog",
            "wrong_destination_unconfirmed",
            "wake_right",
            "wake_commands",
        ):
            setattr(total, name, getattr(total, name) + getattr(t, name))
        total.decode_s += t.decode_s
        total.audio_s += t.audio_s
        total.failures.extend(t.failures)
        total.by_noise.update(t.by_noise)
    tallies["all"] = total
    return tallies


def score(tally: Tally, item: Item, rec, where: str) -> None:
    got = rec.intent
    unconfirmed = (
        got is not None and got.action == "navigate" and not rec.confirm_first and got != item.expected
    )
    tally.wrong_destination_unconfirmed += unconfirmed
    if item.expected is None:
        tally.oog += 1
        tally.rejected_oog += got is None
        ok = got is None
    else:
        tally.commands += 1
        ok = got == item.expected
        tally.right += ok
        counts = tally.by_noise.setdefault(where, [0, 0])
        counts[0] += ok
        counts[1] += 1
        if _WAKE.match(item.text):
            tally.wake_commands += 1
            tally.wake_right += ok
    if not ok:
        tally.failures.append(
            f"[{where}] {item.voice} {item.rate_wpm}wpm p{item.pitch}: {item.text!r} "
            f"heard {rec.heard!r} ({rec.confidence:.2f}) -> {got}"
            + (" STARTED UNCONFIRMED" if unconfirmed else "")
        )
