"""``isana asr WAV... [--map MAP.json] [--backend vosk|pocketsphinx] [--vosk-model DIR] --json``.

Recognizes voice commands in WAV files (any common rate) with the command grammar and the map's
destinations; prints one line per file. Rejected speech has ``"intent": null``;
``"confirm_first": true`` when the app would confirm the intent before acting (a destination
that could be a mishearing). Without ``--map`` (and without ``--destination``) the destinations
are the demo building's, as in the app.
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
            rec = recognizer.recognize_file(wav)
            if rec.note:
                print(f"isana asr: warning: {rec.note}", file=sys.stderr, flush=True)
            intent = None
            if rec.intent is not None:
                intent = {"action": rec.intent.action}
                if rec.intent.destination is not None:
                    intent["destination"] = rec.intent.destination
            if args.json:
                print_json({"file": str(wav), "text": rec.text, "intent": intent,
                            "confirm_first": rec.confirm_first})
            else:
                what = "not understood" if intent is None else " ".join(
                    [intent["action"], *([intent["destination"]] if "destination" in intent else [])]
                )
                ask = " (confirm first)" if rec.confirm_first else ""
                print(f"{wav}: {what}{ask}" + (f" ({rec.text!r})" if rec.text else ""), flush=True)
    finally:
        recognizer.close()
    return 0
