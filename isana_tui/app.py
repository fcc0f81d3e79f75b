"""The Textual app: trainer (simulated walk), field console (bag replay) and review.

Accessible first: every action has a key, every fact is a line of text (never only a colour or a
position), the terminal's real cursor sits on the line that matters (``App.cursor_position``),
animations are off, nothing redraws while idle (the tick only repaints when a fact changed), and
everything said is also appended to a transcript the user can read back (``t``). The screens are
modules of :mod:`isana_tui.screens`; the keys come from :mod:`isana_tui.keys`.
"""

from __future__ import annotations

import argparse
import math
import os
from typing import Any, ClassVar

from textual.app import App
from textual.binding import Binding, BindingType

from isana.errors import IsanaError
from isana_tui.app_actions import ActionsMixin
from isana_tui.app_settings import SettingsMixin
from isana_tui.facts import main_facts
from isana_tui.hands_free_input import HandsFreeInput
from isana_tui.screens.field import PROGRESS_PREFIX, FieldScreen, progress_interval_s
from isana_tui.screens.help import HelpScreen
from isana_tui.screens.main import MainScreen
from isana_tui.screens.map import MapScreen
from isana_tui.screens.review import ReviewScreen
from isana_tui.screens.settings import SettingsScreen
from isana_tui.screens.transcript import TranscriptScreen
from isana_tui.session import (
    FieldSession,
    LiveSession,
    SessionOptions,
    TrainerSession,
    TranscriptLine,
    TranscriptVoice,
)
from isana_tui.voice_input import VoiceInput

__all__ = ["IsanaApp", "run_app"]

TICK_S = 0.2
#: facts of the field console that change with every frame: they never pull the cursor
#: the trainer's: the cane cue follows every small turn (the tone and the words carry it)
TRAINER_VOLATILE = ("Cane:",)
FIELD_VOLATILE = (PROGRESS_PREFIX, "Level ", "Next waypoint", "Cane:", "Obstacle")


class IsanaApp(SettingsMixin, ActionsMixin, App[int]):
    """ISANA trainer and console."""

    TITLE = "ISANA"
    CSS = """
    Screen { layout: vertical; }
    PromptScreen { align: center middle; }
    PromptScreen > Vertical { width: 90%; height: auto; border: solid $accent; padding: 0 1; }
    """
    BINDINGS: ClassVar[list[BindingType]] = [Binding("ctrl+q", "quit", "quit", priority=True)]

    def __init__(self, options: SessionOptions, *, speech: str | None, no_speech: bool,
                 asr: str | None = None, vosk_model: str | None = None,
                 min_confidence: float | None = None, review_logs: list[str] | None = None, clock: Any = None,
                 field_source: str | None = None, speed: float = 1.0,
                 trainee: str | None = None) -> None:
        super().__init__()
        self.options = options
        self.field_source = field_source
        self.speed = speed
        self.speech_name = "off (screen reader)" if no_speech else (speech or "espeak")
        self.no_speech = no_speech
        self.asr_name = asr or "pocketsphinx"
        self.vosk_model = vosk_model
        self.min_confidence = min_confidence
        self.review_logs = review_logs
        self.clock = clock
        self.transcript: list[TranscriptLine] = []
        self.listening = False
        self._recognizer: Any = None
        #: the recognizer, kept from one push to talk to the next (reopened on a new map)
        self.voice_input = VoiceInput()
        #: hands-free listening (l), over the same recognizer
        self.hands_free = HandsFreeInput(self.voice_input)
        self.recognising = False
        self._place_text: str | None = None
        self._pending_notice: str | None = None
        self._map_notice: str | None = None
        self.voice_profile = "default"
        self.progress_setting = "every 30 s"
        self._trainee_arg = trainee
        self.trainee: str | None = trainee
        self._said_progress = 0
        self._tone: Any = None
        #: plays the bump cue of a blocked step (the Cane tone's player when that is on; else
        #: opened at the first bump unless speech is off; False: no audio output here)
        self.bump_tone: Any = None
        self._last_bump_s: float | None = None
        self._prefs: dict[str, str] | None = None
        self.session: TrainerSession | FieldSession
        self.animation_level = "none"
        if self.no_color:
            from isana_tui.no_color import StripColor

            self._filters = [StripColor()]
        self.main_screen: MainScreen = FieldScreen() if field_source else MainScreen()

    # -- start and stop -----------------------------------------------------------------
    def prepare(self) -> None:
        """Read the settings, open the voice and build the session: called before the screen
        opens, so a bad argument is one line and exit 2, never a screen or a traceback."""
        if hasattr(self, "session"):
            return
        from isana_tui.preferences import load_preferences

        self._prefs = load_preferences()
        if self._trainee_arg is None and self._prefs.get("Trainee"):
            self.trainee = self._prefs["Trainee"]
        self._choose_options()
        backend = self._open_backend()
        kwargs = {"clock": self.clock} if self.clock is not None else {}
        try:
            if self.field_source is not None and self.field_source.startswith("live"):
                self.session = LiveSession(self.options, self.field_source, backend=backend,
                                           on_line=self._on_line, **kwargs)
            elif self.field_source is not None:
                self.session = FieldSession(self.options, self.field_source, backend=backend,
                                            on_line=self._on_line, speed=self.speed, **kwargs)
            else:
                self.session = self._new_trainer(self.options, backend)
        except BaseException:
            close = getattr(backend, "close", None)
            if close is not None:
                close()
            raise

    def _choose_options(self) -> None:
        """The trainee into the log header; the building a recording was made in, when no
        --map was given and its poses lie in the default building."""
        from dataclasses import replace

        self.options = replace(self.options, trainee=self.trainee)
        source = self.field_source
        if source is None or source.startswith("live") or self.options.map_path is not None:
            return
        from isana_tui.bag_map import recorded_in_default_building

        found = recorded_in_default_building(source)
        if found is not None:
            self.options = replace(self.options, map_path=str(found))
            self._map_notice = (f"No map was given: the recording's poses lie in the "
                                f"{found.stem} map, so it is used.")

    def _new_trainer(self, options: SessionOptions, backend: Any) -> TrainerSession:
        kwargs = {"clock": self.clock} if self.clock is not None else {}
        return TrainerSession(options, backend=backend, on_line=self._on_line, **kwargs)

    def on_mount(self) -> None:
        try:
            self.prepare()
        except IsanaError as err:
            self.exit(2, return_code=2, message=f"isana: {err}")
            return
        for notice in (self._pending_notice, self._map_notice):
            if notice:
                self.session.notice(notice)
        self._apply_preferences()
        self._refresh_place()
        self.main_screen.facts.volatile_prefixes = (
            FIELD_VOLATILE if isinstance(self.session, FieldSession) else TRAINER_VOLATILE)
        self.push_screen(self.main_screen)
        if self.review_logs is not None:
            self.action_review()
        self.set_interval(TICK_S, self._tick)

    def _apply_preferences(self) -> None:
        """The settings saved last time (speech backend choice is the command line's)."""
        for name, value in (self._prefs or {}).items():
            if name in ("Speech", "Trainee"):
                continue  # --speech / --no-speech decide the voice; --trainee the trainee
            if value != self.setting_value(name):
                self.change_setting(name, value, announce=False, save=False)

    def _open_backend(self) -> Any:
        from isana.hmi.tts import open_with_fallback

        if self.no_speech:
            return TranscriptVoice()
        backend, why = open_with_fallback(self.speech_name, fallback=TranscriptVoice(),
                                          on_fallback=self._speech_failed)
        if why:
            self._pending_notice = f"Speech is off: {why}. Everything said appears in the transcript."
            self.speech_name = f"{self.speech_name} unavailable, transcript only"
        return backend

    def _speech_failed(self, why: str) -> None:
        self.speech_name = "transcript only"
        self.transcript.append(TranscriptLine(0.0, f"Speech failed: {why}. Transcript only.", "warning"))

    def on_unmount(self) -> None:
        if self._tone is not None:
            self._tone.close()
        if self.bump_tone:
            self.bump_tone.close()
        if self._recognizer is not None:
            self._recognizer.cancel()  # a microphone still open when the app quits
        self.hands_free.stop()
        self.voice_input.close()
        session = getattr(self, "session", None)
        if session is not None:
            session.close()

    # -- the tick: advance the world, repaint only on change --------------------------------
    def _tick(self) -> None:
        try:
            changed = self.session.advance()
        except IsanaError as err:
            self.say_error(str(err))
            return
        self._say_progress()
        if changed:
            self._refresh_place()
            self.refresh_main()
        if self._tone is not None:
            self._tone.play(self.session.state.haptic)

    def _refresh_place(self) -> None:
        pose = self.session.state.pose
        places = self.session.engine.places
        if pose is not None and places is not None and isinstance(self.session, FieldSession):
            # the field console moves by itself: the room only (w says the whole description)
            from isana.localization.place import region_name

            self._place_text = f"You are in {region_name(places.region_at(pose))}, on level " \
                               f"{pose.level}."
        elif pose is not None and places is not None:
            self._place_text = places.describe(pose)
        elif pose is not None:
            self._place_text = f"x {pose.x_m:.1f} m, y {pose.y_m:.1f} m (no map loaded)"

    def refresh_main(self) -> None:
        """Rebuild the main screen's facts (a no-op when nothing changed)."""
        if self.main_screen.is_mounted:
            self.main_screen.rebuild()

    def _replay_seconds(self) -> float:
        s = self.session
        return s.runner.t_of(s.state.stamp_ns) if isinstance(s, FieldSession) else 0.0

    def _say_progress(self) -> None:
        """Say how far the replay is, once per interval the user chose (never when off)."""
        s = self.session
        interval = progress_interval_s(self.progress_setting)
        if not isinstance(s, FieldSession) or interval is None or s.paused or s.finished:
            return
        done = math.floor(self._replay_seconds() / interval)
        if done > self._said_progress:
            self._said_progress = done
            s.notice(f"{done * interval:g} seconds of the recording played.")
            self.refresh_main()

    def _progress_line(self, s: FieldSession) -> str:
        state = "finished" if s.finished else ("paused" if s.paused else "playing")
        interval = progress_interval_s(self.progress_setting)
        line = f"{PROGRESS_PREFIX} {state} at {s.speed:g} times"
        if s.finished:
            line += f", {self._replay_seconds():.0f} s of the recording played"
        elif interval is not None:
            shown = math.floor(self._replay_seconds() / interval) * interval
            line += f", {shown:g} s of the recording played"
        return line

    def main_lines(self) -> list[str]:
        """The main screen's facts."""
        s = self.session
        name = os.path.basename(str(s.map_path)) if s.map_path else "no map"
        if isinstance(s, FieldSession):
            title = f"ISANA field console, {os.path.basename(self.field_source or '')} on " \
                    f"{name}. Press h for help."
        else:
            title = f"ISANA trainer, {name}. Press h for help."
        lines = main_facts(s.engine, s.state, title=title, speech=self.speech_name,
                           listening=self.listening, hands_free=self.hands_free.on,
                           last_said=self.transcript[-1].text if self.transcript else None,
                           place_text=self._place_text)
        if isinstance(s, FieldSession):
            lines.insert(1, self._progress_line(s))
        return lines

    def _on_line(self, line: TranscriptLine) -> None:
        self.transcript.append(line)

    # -- keys ---------------------------------------------------------------------------
    def press(self, key: str) -> None:
        """A cane or trainer key from the main screen."""
        from isana_tui.keys import key_words

        walker = getattr(self.session, "walker", None)
        bumps = getattr(walker, "bumps", 0)
        try:
            handled = self.session.press(key)
        except IsanaError as err:
            self.say_error(str(err))
            return
        if getattr(walker, "bumps", 0) > bumps:
            self._bump()
        if not handled:
            self.session.notice(f"The key {key_words(key)} does nothing here. Press h for help.")
        self._refresh_place()
        self.refresh_main()

    def say_error(self, text: str) -> None:
        """Errors are spoken and shown."""
        self.session.notice(text)
        self.refresh_main()

    def say_prompt(self, text: str) -> None:
        """A prompt that opened is said, like every other fact."""
        self.session.notice(text)

    def action_help(self) -> None:
        from isana_tui.keys import spoken_help

        self.push_screen(HelpScreen())
        # the engine records the request for help (the review counts them) and says every key
        # of the main screen from the key table, then the voice commands: help is said once
        self.session.engine.navigator.help_keys = spoken_help()
        self.session.press("h")

    def action_transcript(self) -> None:
        self.push_screen(TranscriptScreen())

    def action_map(self) -> None:
        self.push_screen(MapScreen())

    def action_settings(self) -> None:
        self.push_screen(SettingsScreen())

    def action_review(self) -> None:
        from isana.io.log import default_log_dir

        logs = list(self.review_logs or [])
        if not logs:
            folder = default_log_dir()
            if folder.is_dir():
                logs = sorted(str(p) for p in folder.glob("*.jsonl"))
        self.push_screen(ReviewScreen(logs))


def run_app(args: argparse.Namespace) -> int:
    """``isana`` / ``isana tui`` in a terminal: everything is checked and the session built
    before the screen opens."""
    options = SessionOptions(map_path=args.map, from_place=args.from_place,
                             to_place=getattr(args, "to_place", None),
                             scene_path=getattr(args, "obstacles", None), speech=args.speech,
                             log_path=args.log, no_log=getattr(args, "no_log", False))
    field_source = args.source if args.source not in ("sim", None) else None
    app = IsanaApp(options, speech=args.speech, no_speech=args.no_speech, asr=args.asr,
                   vosk_model=args.vosk_model,
                   min_confidence=getattr(args, "min_confidence", None), review_logs=args.review,
                   field_source=field_source, speed=float(getattr(args, "speed", 1.0) or 1.0),
                   trainee=getattr(args, "trainee", None))
    app.prepare()
    result = app.run(mouse=not getattr(args, "no_mouse", False))
    if app.return_code not in (None, 0):
        return int(app.return_code or 0)
    return int(result or 0)
