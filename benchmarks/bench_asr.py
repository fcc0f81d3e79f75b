"""Voice-command benchmark on the held-out set: accuracy per condition, rejection, safety, speed.

Decodes ``tests/voice/heldout_set.toml`` (or ``--set tuning``): voices, rates and pitches in room
tone, clean and in babble / HVAC hum / street noise at 20, 10 and 5 dB SNR, plus out-of-grammar
sentences; destinations from the demo building. ``--family`` chooses the synthesizer: ``espeak``
(espeak-ng formant voices, the default and the issue's main figures), ``flite`` (flite's voices,
made from recordings of people) or ``all`` (one table per family, each decoded from the set's
seed as on its own). The systems, in the same run on the same audio:

- ``isana``: the recognizer as shipped (hum high-pass, speech-presence check, energy end pointing,
  calibrated confidence, per-action thresholds, confirmation of destinations that could be a
  mishearing);
- ``session``: the recognizer as shipped on main at c328898 (2026-12-25, start of the third
  session: no speaker span, the espeak-only refit, the wake word counted in the length score,
  destinations sure above 0.97 started unasked);
- ``start``: the recognizer as shipped on main at cef70bd (2026-12-25, before this round of
  issue 20: white room-tone pad, end pointing at a fixed 20 dB, that day's calibration and
  thresholds, its decoder settings);
- ``acoustic``: the recognizer as shipped at the start of the 2026-12-25 session (no end pointing,
  the acoustic confidence worst word x covered x path^2, thresholds 0.328 / +0.02, navigation at
  half the bar, white pad);
- ``before``: the recognizer of the previous release (no front-end cleaning, one threshold 0.27
  for every command, no confirmation: every navigation starts at once).

    python benchmarks/bench_asr.py [--set heldout|tuning] [--family espeak|flite|all] [--limit N]
        [--only SYSTEM]... [--failures]

Prints, per family, system and condition: commands right, out-of-grammar speech rejected, navigations
to a wrong destination started without confirmation, and the real-time factor (decode CPU time /
audio time: the machine is shared, so CPU time, not wall time; < 0.1 = faster than 10x real time),
then commands right per noise type and SNR.
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import sys
import time
from collections.abc import Sequence
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from isana.hmi.asr.calibration import FLOOR_AWARE_2026_12_25, MAIN_2026_12_25  # noqa: E402
from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer  # noqa: E402
from tests.voice.evalset import HELDOUT, TUNING, EvalSet, demo_destinations, evaluate, load_families  # noqa: E402

#: The decoder settings shipped at cef70bd (beyond the bundled model's defaults).
START_SETTINGS: dict[str, object] = {"bestpath": False, "beam": 1e-60, "wbeam": 1e-40, "pbeam": 1e-60}


class Before:
    """The previous release: one threshold, no front-end cleaning, its confidence, no confirmation."""

    def __init__(self, names: Sequence[str]) -> None:
        import isana.hmi.asr.pocketsphinx_backend as ps

        self._ps = ps
        self._rec = PocketSphinxRecognizer(
            names,
            min_confidence=0.27,
            state_margin=0.0,
            highpass_hz=0.0,
            denoise=0.0,
            confidence="acoustic",
            endpoint_db=None,
            room_tone="white",
        )

    def recognize_pcm(self, samples, rate_hz):
        ps = self._ps
        names = ("CONFIDENCE_COVER_POWER", "CONFIDENCE_PATH_POWER", "CONFIDENCE_SNR_SLOPE", "MIN_SPEECH_DB")
        saved = [getattr(ps, n) for n in names]
        for n, v in zip(names, (1.0, 2.0, 0.02, float("-inf"))):
            setattr(ps, n, v)
        try:
            rec = self._rec.recognize_pcm(samples, rate_hz)
        finally:
            for n, v in zip(names, saved):
                setattr(ps, n, v)
        return dataclasses.replace(rec, confirm_first=False)  # it started every route at once

    def close(self) -> None:
        self._rec.close()


def systems(names: Sequence[str]) -> dict:
    """name -> recognizer factory, the shipped one first."""
    return {
        "isana": lambda: PocketSphinxRecognizer(names),
        "session": lambda: PocketSphinxRecognizer(
            names, calibration=FLOOR_AWARE_2026_12_25, speaker_span=False, wake_in_length=True
        ),
        "start": lambda: PocketSphinxRecognizer(
            names,
            calibration=MAIN_2026_12_25,
            room_tone="white",
            settings=START_SETTINGS,
            endpoint_above_floor_db=None,
            wake_in_length=True,
        ),
        "acoustic": lambda: PocketSphinxRecognizer(
            names, confidence="acoustic", endpoint_db=None, room_tone="white", settings=START_SETTINGS
        ),
        "before": lambda: Before(names),
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--set", choices=["heldout", "tuning"], default="heldout")
    parser.add_argument("--family", choices=["espeak", "flite", "all"], default="espeak", help="synthesizer")
    parser.add_argument("--limit", type=int, default=None, help="first N commands and sentences only")
    parser.add_argument(
        "--only",
        choices=["isana", "session", "start", "acoustic", "before"],
        action="append",
        default=None,
        help="measure only this system (repeatable)",
    )
    parser.add_argument("--failures", action="store_true", help="list every miss of the shipped system")
    args = parser.parse_args(argv)
    # the babble bed is espeak-ng voices whatever the family
    for tool in ("espeak-ng", *(["flite"] if args.family != "espeak" else [])):
        if shutil.which(tool) is None:
            print(f"bench_asr: {tool} is needed to synthesize the set (apt install {tool})", file=sys.stderr)
            return 2
    names = demo_destinations()
    made = {name: make for name, make in systems(names).items() if not args.only or name in args.only}
    failures: list[str] = []
    for evalset in load_families(HELDOUT if args.set == "heldout" else TUNING, args.family):
        failures += table(evalset, made, names, args.limit)
    if args.failures:
        print()
        print("Misses (isana):")
        for line in failures:
            print("  " + line)
    return 0


def table(evalset: EvalSet, made: dict, names: Sequence[str], limit: int | None) -> list[str]:
    """Print one family's table (every system) and per-noise line; return the shipped system's misses."""
    print(
        f"set {evalset.name}, {evalset.family} voices: {len(evalset.commands)} commands + "
        f"{len(evalset.out_of_grammar)} out-of-grammar, conditions {len(evalset.conditions())}; "
        f"{len(names)} destinations (demo building)"
    )
    print()
    print(
        "| system | condition | commands right | out-of-grammar rejected | wrong destination, "
        "unconfirmed | wake-word commands right | RTF (CPU) |"
    )
    print("|---|---|---|---|---|---|---|")
    failures: list[str] = []
    per_noise: list[str] = []
    for name, make in made.items():
        t0 = time.process_time()
        rec = make()
        open_s = time.process_time() - t0
        tallies = evaluate(rec, evalset, limit=limit)
        rec.close()
        for cond, t in tallies.items():
            print(
                f"| {name} | {cond} | {t.right}/{t.commands} = {t.accuracy:.1%} | {t.rejected_oog}/{t.oog} "
                f"= {t.rejection:.1%} | {t.wrong_destination_unconfirmed} | "
                f"{t.wake_right}/{t.wake_commands} | {t.rtf:.3f} |",
                flush=True,
            )
        print(f"| {name} | (open on the map) | | | | | {open_s:.2f} s CPU |")
        per_noise.append(
            f"{name}: " + ", ".join(f"{k} {r}/{n}" for k, (r, n) in tallies["all"].by_noise.items())
        )
        if name == "isana":
            failures = [f"({evalset.family}) {line}" for line in tallies["all"].failures]
    print()
    print(f"Commands right per noise type ({evalset.family}):")
    for line in per_noise:
        print("  " + line)
    print()
    return failures


if __name__ == "__main__":
    raise SystemExit(main())
