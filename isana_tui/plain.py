"""The plain line mode: no Textual, append-only lines, one input a line.

For screen-reader and braille users who prefer a plain console, for ``TERM=dumb`` and for
pipes. Input is a key name (``w``, ``enter``, ``1``, ``up``, ...) or a phrase of the voice
grammar ("where am I", "take me to room 601"); ``mark NAME`` marks the current place;
``quit`` exits with status 0. Output never contains a terminal escape sequence.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import threading
from typing import TextIO

from isana.errors import IsanaError
from isana_tui.facts import compass_words

__all__ = ["PlainConsole", "run_plain", "strip_escapes"]

_ESCAPES = re.compile(r"\x1b\[[0-9;?]*[ -/]*[@-~]|\x1b[@-Z\\-_]|[\x00-\x08\x0b-\x1f\x7f]")
QUIT_WORDS = frozenset({"quit", "exit", "q", "ctrl+q", "bye"})
TICK_S = 0.2

#: other spellings of the trainer's key names, as people type them
KEY_ALIASES = {"h": "h", "?": "h", "+": "plus", "-": "minus", " ": "space",
               "page up": "pageup", "page-up": "pageup", "pgup": "pageup", "page_up": "pageup",
               "page down": "pagedown", "page-down": "pagedown", "pgdn": "pagedown",
               "page_down": "pagedown", "return": "enter", "esc": "escape"}
#: the grammar's connector actions as the trainer's keys
RIDE_ACTIONS = {"ride_up": "pageup", "ride_down": "pagedown"}
#: phrases that ride a connector, for a grammar without ride_up / ride_down
_RIDE_PHRASE = re.compile(r"^(?:please )?(?:go|ride|take|use)\b.*\b(up|upstairs|down|downstairs)\b"
                          r"(?: (?:a|one) floor)?$")
#: the turning keys and the word said for each
TURN_KEYS = {"left": "left", "right": "right", "shift+left": "left a quarter",
             "shift+right": "right a quarter"}
#: what the plain mode takes, for ``help``
PLAIN_HELP = (
    "Plain mode inputs, one a line:",
    "up: one step forward. down: one step back. left, right: turn 15 degrees. "
    "shift+left, shift+right: turn 90 degrees.",
    "pageup or page up, pagedown or page down: ride the elevator or stairs you stand at "
    "(or say go upstairs, ride the elevator down).",
    "1 to 9: choose a destination, 0: next page, enter: go there, escape: clear.",
    "w: where am I. a: what is around. f: how far. space: repeat. s: stop. plus, minus: more or "
    "less talk. c: confirm the heading.",
    "A phrase: take me to room 601, where am I, how far, what is around.",
    "v: push to talk, v again when you have spoken. hear FILE.wav: a recorded command. "
    "A destination heard by voice is said back: answer yes or no (or enter, escape).",
    "mark NAME: mark this place. help: this list. quit: leave.",
)


def strip_escapes(text: str) -> str:
    """Text without escape sequences or control characters (tabs and newlines kept)."""
    return _ESCAPES.sub("", text)


class _PlainOut:
    """A line writer that never emits escape codes."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.lock = threading.Lock()

    def write(self, text: str) -> int:
        clean = strip_escapes(text)
        with self.lock:
            self.stream.write(clean)
            self.stream.flush()
        return len(text)

    def flush(self) -> None:
        with self.lock:
            self.stream.flush()

    def line(self, text: str) -> None:
        self.write(" ".join(text.split()) + "\n")


class PlainConsole:
    """The plain console around a :class:`isana_tui.session.TrainerSession`."""

    def __init__(self, args: argparse.Namespace, stdin: TextIO | None = None,
                 stdout: TextIO | None = None) -> None:
        from isana_tui.session import SessionOptions, TrainerSession

        self.stdin = stdin or sys.stdin
        self.out = _PlainOut(stdout or sys.stdout)
        options = SessionOptions(map_path=args.map, from_place=args.from_place,
                                 to_place=getattr(args, "to_place", None),
                                 scene_path=getattr(args, "obstacles", None),
                                 speech=args.speech, log_path=args.log,
                                 no_log=getattr(args, "no_log", False),
                                 trainee=getattr(args, "trainee", None))
        backend, print_lines = self._backend(args)
        self.session = TrainerSession(options, backend=backend,
                                      on_line=self._print_line if print_lines else None)
        # help (typed, a phrase or a key) answers with this mode's own inputs, not the app's keys
        self.session.engine.navigator.help_keys = " ".join(("Plain mode inputs:", *PLAIN_HELP[1:]))
        from isana_tui.plain_voice import PlainVoice

        self.voice = PlainVoice(self.session, self.out.line, args)
        self._stop = threading.Event()
        self._ticker = threading.Thread(target=self._tick, name="isana-plain-tick", daemon=True)

    def _backend(self, args: argparse.Namespace) -> tuple[object, bool]:
        """The voice and whether the console prints transcript lines itself."""
        from isana.hmi.tts import TextSpeech, open_with_fallback

        if args.no_speech or not args.speech or args.speech == "text":
            return TextSpeech(stream=self.out), False  # type: ignore[arg-type]
        backend, why = open_with_fallback(args.speech, transcript=self.out)  # type: ignore[arg-type]
        if why:
            self.out.line(f"Speech unavailable: {why}. Lines are printed instead.")
            return backend, False
        return backend, True

    def _print_line(self, line: object) -> None:
        self.out.line(getattr(line, "text", str(line)))

    def _tick(self) -> None:
        while not self._stop.wait(TICK_S):
            try:
                self.session.advance()
            except IsanaError as err:
                self.out.line(f"Error: {err}")

    def intro(self) -> None:
        """The first lines: what this is and the numbered destinations."""
        self.out.line("ISANA plain mode. Type a key name or a phrase, one a line. "
                      "Type help for the keys, quit to leave.")
        engine = self.session.engine
        self.out.line(f"Destinations, page 1 of {engine.pages} (type the number, then enter):")
        from isana.guidance.navigator import spoken_name

        for number, place in engine.destination_page(0):
            self.out.line(f"{number}. {spoken_name(place)}, level {place.level}")
        if engine.pages > 1:
            self.out.line("0. next page")

    def handle(self, raw: str) -> bool:
        """One input line; False when the user quits."""
        with self.voice.lock:  # hands-free results wait until the line is handled
            return self._handle(raw)

    def _handle(self, raw: str) -> bool:
        from isana.guidance.cane import command_for_key

        text = raw.strip()
        if not text:
            return True
        low = text.lower()
        if low in QUIT_WORDS:
            return False
        self.session.advance()
        if low.startswith("mark "):
            name = text[5:].strip()
            try:
                self.session.mark_place(name)
            except IsanaError as err:
                self.session.notice(f"Could not mark the place: {err}")
            return True
        if low.startswith("hear ") or low == "hear":
            self.voice.hear(text[5:].strip())
            self.session.advance()
            return True
        key = KEY_ALIASES.get(" ".join(low.split()), low)
        ride = self._ride_key(low)
        if key == "v":
            self.voice.toggle()
        elif key == "l":
            self.voice.toggle_hands_free()
        elif ride is not None:
            self.session.press(ride)
        elif key in ("up", "down"):
            self._step(key)
        elif key in TURN_KEYS:
            self._turn(key)
        elif command_for_key(key) is not None:
            self.session.press(key)
        else:
            self.session.say_phrase(text)
        self.session.advance()
        return True

    def _ride_key(self, low: str) -> str | None:
        """``pageup``/``pagedown`` for a key name or a phrase that rides a connector."""
        key = KEY_ALIASES.get(" ".join(low.split()), low)
        if key in ("pageup", "pagedown"):
            return key
        from isana.intent import parse_intent

        intent = parse_intent(low, [p.name for p in self.session.engine.destinations])
        if intent is not None and str(intent.action) in RIDE_ACTIONS:
            return RIDE_ACTIONS[str(intent.action)]
        m = _RIDE_PHRASE.match(low)
        if m is None or (intent is not None and intent.destination):
            return None
        return "pageup" if m.group(1).startswith("up") else "pagedown"

    def _step(self, key: str) -> None:
        """One step forward or back, and one short line saying whether it happened."""
        walker = self.session.walker
        before = (walker.x_m, walker.y_m)
        self.session.press(key)
        moved = ((walker.x_m - before[0]) ** 2 + (walker.y_m - before[1]) ** 2) ** 0.5
        if moved >= 0.9 * walker.step_m:
            self.out.line("Step.")
            return
        what = "obstacle" if walker.last_obstacle else "wall"
        self.out.line(f"Blocked: {what} {'ahead' if key == 'up' else 'behind'}.")

    def _turn(self, key: str) -> None:
        """A turn, and one short line saying which way the trainee now faces (compass words)."""
        self.session.press(key)
        heading_deg = math.degrees(self.session.walker.yaw_rad)
        self.out.line(f"Turned {TURN_KEYS[key]}, facing {compass_words(heading_deg, points=16)}.")

    def run(self) -> int:
        """Read lines until quit or end of input; returns the exit status."""
        self.intro()
        self.session.advance()
        self._ticker.start()
        try:
            for raw in self.stdin:
                if not self.handle(raw):
                    break
        except KeyboardInterrupt:
            pass
        finally:
            self._stop.set()
            self._ticker.join(timeout=2.0)
            self.voice.close()
            self.session.close()
        self.out.line("Goodbye.")
        return 0


def run_plain(args: argparse.Namespace) -> int:
    """``isana tui --plain``."""
    if getattr(args, "review", None) is not None:
        from isana_tui.plain_review import run_plain_review

        return run_plain_review(args)
    if args.source not in ("sim", None):
        raise IsanaError(f"--source {args.source}: the plain console runs the trainer (sim) only; "
                         "replay a bag headless with 'isana replay BAG --headless --log OUT.jsonl'")
    return PlainConsole(args).run()
