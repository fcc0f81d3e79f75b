"""``isana asr WAV... [--map MAP.json] [--backend vosk|pocketsphinx] [--vosk-model DIR] --json``.

Recognizes voice commands in WAV files (any common rate) with the command grammar and the map's
destinations; prints one line per file. Rejected speech has ``"intent": null``;
``"confirm_first": true`` when the app would confirm the intent before acting (a destination
that could be a mishearing). Without ``--map`` (and without ``--destination``) the destinations
are the demo building's, as in the app. ``--hands-free``: each WAV is a long recording, as an open
microphone hears it; it is cut into utterances and only those that begin with the wake word are
commands (one line per utterance, with ``start_s``, ``end_s`` and ``woke``).
"""

from __future__ import annotations

import argparse
import os
import sys

from isana.commands._common import existing_file, print_json
from isana.errors import UsageError

NAME = "asr"



def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        NAME,
        help="recognize voice commands in WAV files",
        description=(
            "Recognize ISANA voice commands (wake word 'ISANA' optional) in WAV files with a fixed "
            "grammar plus the map's destinations. PocketSphinx with its bundled English model is the "
            "default; Vosk is used when a model folder is given (--vosk-model or ISANA_VOSK_MODEL). "
            "Speech that is not a command is rejected (intent null), never guessed."
        ),
    )
    p.add_argument("wavs", nargs="+", metavar="WAV", help="WAV recordings, one utterance each")
    p.add_argument("--map", metavar="MAP.json",
                   help="semantic map whose places are the destinations (default: the demo building, "
                        "as the app uses)")
    p.add_argument(
        "--destination",
        action="append",
        default=[],
        metavar="NAME",
        help="a destination name (repeatable), in addition to or instead of --map",
    )
    p.add_argument("--backend", choices=["vosk", "pocketsphinx"], default=None,
                   help="recognizer (default: vosk when a Vosk model is configured, else pocketsphinx)")
    p.add_argument("--vosk-model", metavar="DIR", default=None,
                   help="Vosk model folder (default: $ISANA_VOSK_MODEL)")
    p.add_argument("--language", choices=["en", "ko"], default="en",
                   help="command grammar (voices/LANG/commands.toml; ko needs a Korean Vosk model)")
    p.add_argument("--min-confidence", type=float, default=None, metavar="C",
                   help="reject utterances below this confidence (0..1; backend default when omitted)")
    p.add_argument("--hands-free", action="store_true",
                   help="each WAV is a long recording: cut it into utterances (as hands-free listening "
                        "does) and take only those that begin with the wake word as commands")
    p.add_argument("--json", action="store_true",
                   help='JSON lines {"file","text","intent","confirm_first"} (plain text otherwise)')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from isana.hmi.asr import open_recognizer

    wavs = [existing_file(w, "WAV file") for w in args.wavs]
    names: list[str] = []
    if args.map or not args.destination:
        from isana.io.mapfile import load_map
        from isana.mapping.places import destinations
        from isana.resources import DEMO_DIR

        map_path = existing_file(args.map, "map file") if args.map else DEMO_DIR / "building.json"
        names.extend(place.name for place in destinations(load_map(map_path)))
    names.extend(args.destination)
    if args.min_confidence is not None and not 0.0 <= args.min_confidence <= 1.0:
        raise UsageError(f"--min-confidence {args.min_confidence}: expected a number from 0 to 1")
    options: dict[str, object] = {}
    if args.min_confidence is not None:
        options["min_confidence"] = args.min_confidence
    if args.language != "en":
        from isana.intent import load_grammar
        from isana.resources import VOICES_DIR

        options["grammar"] = load_grammar(VOICES_DIR / args.language / "commands.toml")
    model = args.vosk_model or os.environ.get("ISANA_VOSK_MODEL")
    recognizer = open_recognizer(args.backend, names, vosk_model=model, **options)
    try:
        for wav in wavs:
            if args.hands_free:
                _hands_free(recognizer, wav, args.json)
                continue
            rec = recognizer.recognize_file(wav)
            if rec.note:
                print(f"isana asr: warning: {rec.note}", file=sys.stderr, flush=True)
            _print(rec, {"file": str(wav)}, str(wav), args.json)
    finally:
        recognizer.close()
    return 0


def _print(rec, where: dict[str, object], label: str, as_json: bool, woke: bool | None = None) -> None:
    intent = None
    if rec.intent is not None:
        intent = {"action": rec.intent.action}
        if rec.intent.destination is not None:
            intent["destination"] = rec.intent.destination
    if as_json:
        extra = {} if woke is None else {"woke": woke}
        print_json({**where, **extra, "text": rec.text, "intent": intent, "confirm_first": rec.confirm_first})
        return
    what = "not understood" if intent is None else " ".join(
        [intent["action"], *([intent["destination"]] if "destination" in intent else [])]
    )
    if woke is False:
        what = "no wake word"
    ask = " (confirm first)" if rec.confirm_first else ""
    heard = rec.text or (rec.heard if woke is False else "")
    print(f"{label}: {what}{ask}" + (f" ({heard!r})" if heard else ""), flush=True)


def _hands_free(recognizer, wav, as_json: bool) -> None:
    """Every utterance of a long recording, as hands-free listening cuts and hears it."""
    from isana.hmi.asr.audio import DECODER_RATE_HZ, read_wav, to_pcm16
    from isana.hmi.asr.segmenter import UtteranceSegmenter
    from isana.hmi.asr.wake import WakeFilter, grammar_of

    samples, rate_hz = read_wav(wav)
    pcm = to_pcm16(samples, rate_hz, DECODER_RATE_HZ)
    segmenter = UtteranceSegmenter(DECODER_RATE_HZ)
    listener = WakeFilter(recognizer, grammar_of(recognizer))
    found = 0
    for cut in [*segmenter.push(pcm), *segmenter.flush()]:
        found += 1
        result = listener.listen(cut.pcm, DECODER_RATE_HZ)
        start_s, end_s = cut.start_sample / DECODER_RATE_HZ, cut.end_sample / DECODER_RATE_HZ
        where = {"file": str(wav), "start_s": round(start_s, 2), "end_s": round(end_s, 2)}
        _print(result.recognition, where, f"{wav} {start_s:.1f}-{end_s:.1f} s", as_json, result.woke)
    if not found:
        print(f"isana asr: {wav}: no speech found above the recording's noise floor", file=sys.stderr,
              flush=True)
