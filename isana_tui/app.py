"""The Textual app: trainer (simulated walk), field console (bag replay) and review.

Accessible first: every action has a key, every fact is a line of text (never only a colour or a
position), the terminal's real cursor sits on the line that matters (``App.cursor_position``),
animations are off, nothing redraws while idle (the tick only repaints when a fact changed), and
everything said is also appended to a transcript the user can read back (``t``).
"""

from __future__ import annotations

import argparse
import os
from typing import Any, ClassVar

from textual.app import App, ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.screen import ModalScreen, Screen
from textual.widgets import Input, Static

from isana.errors import BackendUnavailable, IsanaError
from isana_tui.facts import main_facts
from isana_tui.preferences import KNOWN as KNOWN_SETTINGS
from isana_tui.session import (
    FieldSession,
    LiveSession,
    SessionOptions,
    TrainerSession,
    TranscriptLine,
    TranscriptVoice,
)
from isana_tui.widgets import FactList

__all__ = ["IsanaApp", "run_app"]

TICK_S = 0.2

#: the SmartCane / trainer keys of the main screen: (key, description)
CANE_KEYS: tuple[tuple[str, str], ...] = (
    ("1", "choose destination 1"), ("2", "choose destination 2"), ("3", "choose destination 3"),
    ("4", "choose destination 4"), ("5", "choose destination 5"), ("6", "choose destination 6"),
    ("7", "choose destination 7"), ("8", "choose destination 8"), ("9", "choose destination 9"),
    ("0", "next page of destinations"),
    ("enter", "confirm the destination"), ("escape", "reset: clear the choice or stop navigating"),
    ("w", "where am I"), ("a", "what is around"), ("f", "how far"), ("space", "repeat"),
    ("c", "confirm rotation (set heading)"), ("s", "stop navigating"),
    ("plus", "more verbose"), ("minus", "less verbose"),
    ("up", "step forward"), ("left", "turn left 15 degrees"), ("right", "turn right 15 degrees"),
    ("shift+left", "turn left 90 degrees"), ("shift+right", "turn right 90 degrees"),
    ("pageup", "ride the elevator or stairs up"), ("pagedown", "ride the elevator or stairs down"),
)
#: the app's own keys: (key, action, description)
APP_KEYS: tuple[tuple[str, str, str], ...] = (
    ("h", "help", "help: every key"), ("question_mark", "help", "help: every key"),
    ("t", "transcript", "transcript of everything said"), ("m", "map", "map of the floor"),
    ("r", "review", "review sessions"), ("o", "settings", "settings"),
    ("colon", "command", "type a command, as you would say it"),
    ("k", "mark", "mark this place with a name"), ("v", "listen", "push to talk"),
    ("n", "control_point", "record a control point here (for aligning a building)"),
    ("b", "building", "trainer: open another building (a built map) and choose where to start"),
    ("p", "pause", "field console: pause or resume the replay"),
    ("full_stop", "step", "field console: one frame forward"),
    ("right_square_bracket", "faster", "field console: replay faster"),
    ("left_square_bracket", "slower", "field console: replay slower"),
)


class _Unclosed:
    """Stands in for a voice handed on to another session, so closing the old one keeps it."""

    def close(self) -> None:
        """Nothing: the voice lives on in the new session."""


class PromptScreen(ModalScreen[str | None]):
    """One line of typed input (a command phrase or a place name); Escape cancels."""

    BINDINGS: ClassVar[list[BindingType]] = [Binding("escape", "cancel", "cancel")]

    def __init__(self, prompt: str) -> None:
        super().__init__()
        self.prompt = prompt

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Static(self.prompt, id="prompt-label")
            yield Input(placeholder=self.prompt, id="prompt-input")

    def on_mount(self) -> None:
        field = self.query_one(Input)
        field.cursor_blink = False
        field.focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self.dismiss(event.value.strip() or None)

    def action_cancel(self) -> None:
        self.dismiss(None)


class FactScreen(Screen[None]):
    """A screen that is one list of facts; up/down move the reading cursor, Escape goes back."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "back", "back"), Binding("q", "back", "back", show=False),
        Binding("up", "cursor(-1)", "previous line"), Binding("down", "cursor(1)", "next line"),
        Binding("home", "cursor(-100000)", "first line"), Binding("end", "cursor(100000)", "last line"),
    ]
    TITLE_TEXT = ""

    def __init__(self) -> None:
        super().__init__()
        self.facts = FactList(id="facts")

    def compose(self) -> ComposeResult:
        yield self.facts

    def on_mount(self) -> None:
        self.facts.set_lines(self.build_lines(), cursor_line=self.initial_cursor())
        self.facts.focus()
        self.app.call_after_refresh(self.park_cursor)

    def on_screen_resume(self) -> None:
        self.facts.focus()
        self.app.call_after_refresh(self.park_cursor)

    def build_lines(self) -> list[str]:
        """The facts of this screen."""
        return [self.TITLE_TEXT]

    def initial_cursor(self) -> int:
        """Where the reading cursor starts."""
        return 0

    def rebuild(self, cursor_line: int | None = None) -> None:
        """Rebuild the facts (only repaints when they changed)."""
        self.facts.set_lines(self.build_lines(), cursor_line=cursor_line)
        self.park_cursor()

    def park_cursor(self) -> None:
        """Put the terminal's real cursor on the reading line."""
        if self.app.screen is self:
            self.app.cursor_position = self.facts.cursor_offset()

    def action_cursor(self, delta: int) -> None:
        self.facts.move_cursor(delta)
        self.park_cursor()

    def action_back(self) -> None:
        self.app.pop_screen()


class HelpScreen(FactScreen):
    """Every key, one a line."""

    def build_lines(self) -> list[str]:
        lines = ["Help. Escape goes back. Up and down read line by line.", "SmartCane and trainer keys:"]
        lines += [f"{key}: {what}" for key, what in CANE_KEYS]
        lines.append("App keys:")
        lines += [f"{key}: {what}" for key, _action, what in APP_KEYS if key != "question_mark"]
        lines += ["ctrl+q: quit",
                  "On every list screen: up and down move, Escape goes back.",
                  "Review: n next event, p previous event, e next walking error, enter opens a session."]
        return lines


class TranscriptScreen(FactScreen):
    """Everything said this session, oldest first, the cursor on the newest."""

    def build_lines(self) -> list[str]:
        app: IsanaApp = self.app  # type: ignore[assignment]
        lines = [f"Transcript: {len(app.transcript)} lines. Escape goes back."]
        lines += [f"{line.t_s:7.1f} s, {line.priority}: {line.text}" for line in app.transcript]
        return lines

    def initial_cursor(self) -> int:
        app: IsanaApp = self.app  # type: ignore[assignment]
        return len(app.transcript)


class MapScreen(FactScreen):
    """A drawing of the floor for sighted instructors, with the same facts in words above it."""

    def build_lines(self) -> list[str]:
        from isana_tui.drawing import draw_level

        app: IsanaApp = self.app  # type: ignore[assignment]
        session = app.session
        state = session.state
        pose = state.pose
        if session.smap is None:
            return ["Map: no map is loaded (open one with --map). Escape goes back.",
                    f"You: x {pose.x_m:.1f} m, y {pose.y_m:.1f} m" if pose else "You: unknown",
                    f"Obstacles seen: {len(state.obstacles)}"]
        level = pose.level if pose else session.smap.levels[0].level
        lines = [f"Map of level {level}. Legend: # wall, + door, = furniture, arrow you "
                 "(pointing where you face), * route, o obstacle, space free floor. "
                 "Escape goes back."]
        if pose is not None:
            lines.append(f"You: x {pose.x_m:.1f} m, y {pose.y_m:.1f} m, level {pose.level}")
        if state.route is not None:
            lines.append(f"Route: {len(state.route.waypoints)} waypoints, {state.route.length_m:.1f} m")
        lines.append(f"Obstacles seen: {len(state.obstacles)}")
        width = max(20, (self.app.size.width or 80) - 4)
        lines += draw_level(session.smap.level(level), pose=pose, route=state.route,
                            obstacles=state.obstacles, width=width)
        return lines


class SettingsScreen(FactScreen):
    """Units, direction style, verbosity, speech backend and recognizer; left/right change."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("left", "change(-1)", "previous value"), Binding("right", "change(1)", "next value"),
        Binding("enter", "change(1)", "next value"),
    ]
    OPTIONS: ClassVar[dict[str, tuple[str, ...]]] = KNOWN_SETTINGS

    def build_lines(self) -> list[str]:
        app: IsanaApp = self.app  # type: ignore[assignment]
        lines = ["Settings. Up and down choose, left and right change. Escape goes back."]
        for name in self.OPTIONS:
            lines.append(f"{name}: {app.setting_value(name)}")
        return lines

    def initial_cursor(self) -> int:
        return 1

    def action_change(self, step: int) -> None:
        app: IsanaApp = self.app  # type: ignore[assignment]
        index = self.facts.cursor_line - 1
        names = list(self.OPTIONS)
        if not 0 <= index < len(names):
            return
        name = names[index]
        values = self.OPTIONS[name]
        current = app.setting_value(name)
        pos = values.index(current) if current in values else 0
        app.change_setting(name, values[(pos + step) % len(values)])
        self.rebuild(cursor_line=index + 1)


class ReviewScreen(FactScreen):
    """Sessions, their metrics, and a timeline navigable by keys (n, p, e)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("enter", "open", "open session"), Binding("n", "step(1)", "next event"),
        Binding("p", "step(-1)", "previous event"), Binding("e", "next_error", "next walking error"),
    ]

    def __init__(self, logs: list[str]) -> None:
        super().__init__()
        self.logs = logs
        self.review: Any = None
        self.cursor: Any = None

    def build_lines(self) -> list[str]:
        if self.review is None:
            if not self.logs:
                return ["Review. No session logs found. Logs are written to the logs folder "
                        "(ISANA_LOG_DIR). Escape goes back."]
            lines = [f"Review. {len(self.logs)} sessions; choose one with up and down, Enter opens."]
            lines += [os.path.basename(p) for p in self.logs]
            return lines
        r = self.review
        lines = [f"Session {r.name}. n next event, p previous, e next walking error, Escape back.",
                 f"Arrived: {'yes' if r.arrived else 'no'}",
                 f"Travel time: {r.travel_time_s:.1f} s; distance walked {r.distance_m:.1f} m",
                 f"Walking errors: {r.walking_errors}; time off course {r.time_off_course_s:.1f} s",
                 f"Re-plans: {r.replans}; re-routes: {r.reroutes}",
                 "Alerts: " + (", ".join(f"{k} {v}" for k, v in sorted(r.alerts.items())) or "none"),
                 "Utterances: " + (", ".join(f"{k} {v}" for k, v in sorted(r.utterances.items()))
                                   or "none"),
                 "Timeline:"]
        lines += [f"{e.t_s:7.1f} s {e.kind}{' (error)' if e.is_error else ''}: {e.text}"
                  for e in r.timeline]
        return lines

    def initial_cursor(self) -> int:
        return 1

    def _timeline_line(self) -> int:
        return 8 + (self.cursor.index if self.cursor is not None else 0)

    def action_open(self) -> None:
        from isana.review import TimelineCursor, review_log

        if self.review is not None or not self.logs:
            return
        index = self.facts.cursor_line - 1
        if not 0 <= index < len(self.logs):
            return
        app: IsanaApp = self.app  # type: ignore[assignment]
        try:
            self.review = review_log(self.logs[index])
        except (IsanaError, ValueError) as err:
            app.say_error(f"Cannot open the session: {err}")
            return
        self.cursor = TimelineCursor(self.review.timeline)
        self.rebuild(cursor_line=1)

    def action_step(self, delta: int) -> None:
        if self.cursor is None:
            return
        entry = self.cursor.next() if delta > 0 else self.cursor.previous()
        if entry is not None:
            self.rebuild(cursor_line=self._timeline_line())

    def action_next_error(self) -> None:
        if self.cursor is None:
            return
        app: IsanaApp = self.app  # type: ignore[assignment]
        if self.cursor.next_error() is None:
            app.session.notice("No more walking errors.")
            return
        self.rebuild(cursor_line=self._timeline_line())

    def action_back(self) -> None:
        if self.review is not None:
            self.review = None
            self.cursor = None
            self.rebuild(cursor_line=1)
            return
        super().action_back()


class MainScreen(FactScreen):
    """Idle and Navigate in one list of facts; the cane and trainer keys act here."""

    BINDINGS: ClassVar[list[BindingType]] = [
        *[Binding(key, f"cane('{key}')", what, show=False) for key, what in CANE_KEYS],
        *[Binding(key, f"app.{action}", what, show=False) for key, action, what in APP_KEYS],
        Binding("q", "quit_hint", "how to quit", show=False),
    ]

    def action_quit_hint(self) -> None:
        """`q` does not quit by accident on the main screen; it says how."""
        app: IsanaApp = self.app  # type: ignore[assignment]
        app.session.notice("To quit, press control Q.")
        app.refresh_main()

    def build_lines(self) -> list[str]:
        app: IsanaApp = self.app  # type: ignore[assignment]
        return app.main_lines()

    def initial_cursor(self) -> int:
        return 2

    def action_cane(self, key: str) -> None:
        app: IsanaApp = self.app  # type: ignore[assignment]
        app.press(key)

    def action_back(self) -> None:
        """Escape on the main screen is the cane's reset, not "back"."""
        self.action_cane("escape")

    def on_key(self, event: Any) -> None:
        """A key no binding takes is answered in words (silence would leave the user guessing)."""
        bound = {key for key, _ in CANE_KEYS} | {key for key, _a, _w in APP_KEYS} | {
            "ctrl+q", "up", "down", "home", "end", "tab", "shift+tab", "q"}
        if event.key in bound or (event.key.startswith(("ctrl+", "alt+", "f")) and len(event.key) > 1):
            return
        if event.character and event.character.isprintable():
            app: IsanaApp = self.app  # type: ignore[assignment]
            app.session.notice(f"The key {event.character} does nothing here. Press h for help.")
            app.refresh_main()


class IsanaApp(App[int]):
    """ISANA trainer and console."""

    TITLE = "ISANA"
    CSS = """
    Screen { layout: vertical; }
    PromptScreen { align: center middle; }
    PromptScreen > Vertical { width: 80%; height: auto; border: solid $accent; padding: 1; }
    """
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("ctrl+q", "quit", "quit", priority=True),
    ]

    def __init__(self, options: SessionOptions, *, speech: str | None, no_speech: bool,
                 asr: str | None = None, vosk_model: str | None = None,
                 review_logs: list[str] | None = None, clock: Any = None,
                 field_source: str | None = None, speed: float = 1.0) -> None:
        super().__init__()
        self.options = options
        self.field_source = field_source
        self.speed = speed
        self.speech_name = "off (screen reader)" if no_speech else (speech or "espeak")
        self.no_speech = no_speech
        self.asr_name = asr or "pocketsphinx"
        self.vosk_model = vosk_model
        self.review_logs = review_logs
        self.clock = clock
        self.transcript: list[TranscriptLine] = []
        self.listening = False
        self._recognizer: Any = None
        self._place_text: str | None = None
        self._pending_notice: str | None = None
        self.voice_profile = "default"
        self._tone: Any = None
        self.session: TrainerSession | FieldSession
        self.animation_level = "none"
        self.main_screen = MainScreen()

    # -- start and stop -----------------------------------------------------------------
    def on_mount(self) -> None:
        backend = self._open_backend()
        kwargs = {"clock": self.clock} if self.clock is not None else {}
        if self.field_source is not None and self.field_source.startswith("live"):
            self.session = LiveSession(self.options, self.field_source, backend=backend,
                                       on_line=self._on_line, **kwargs)
        elif self.field_source is not None:
            self.session = FieldSession(self.options, self.field_source, backend=backend,
                                        on_line=self._on_line, speed=self.speed, **kwargs)
        else:
            self.session = TrainerSession(self.options, backend=backend, on_line=self._on_line,
                                          **kwargs)
        if self._pending_notice:
            self.session.notice(self._pending_notice)
        self._apply_preferences()
        self._refresh_place()
        self.push_screen(self.main_screen)
        if self.review_logs is not None:
            self.action_review()
        self.set_interval(TICK_S, self._tick)

    def _apply_preferences(self) -> None:
        """The settings saved last time (speech backend choice is the command line's)."""
        from isana_tui.preferences import load_preferences

        for name, value in load_preferences().items():
            if name == "Speech":
                continue  # --speech / --no-speech decide the voice at start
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
        if changed:
            self._refresh_place()
            self.refresh_main()
        if self._tone is not None:
            self._tone.play(self.session.state.haptic)

    def _refresh_place(self) -> None:
        pose = self.session.state.pose
        places = self.session.engine.places
        if pose is not None and places is not None:
            self._place_text = places.describe(pose)
        elif pose is not None:
            self._place_text = f"x {pose.x_m:.1f} m, y {pose.y_m:.1f} m (no map loaded)"

    def refresh_main(self) -> None:
        """Rebuild the main screen's facts (a no-op when nothing changed)."""
        if self.main_screen.is_mounted:
            self.main_screen.rebuild()

    def main_lines(self) -> list[str]:
        """The main screen's facts."""
        s = self.session
        name = os.path.basename(str(s.map_path)) if s.map_path else "no map"
        if isinstance(s, FieldSession):
            title = f"ISANA field console, {os.path.basename(self.field_source or '')} on {name}. " \
                    "Press h for help."
        else:
            title = f"ISANA trainer, {name}. Press h for help."
        lines = main_facts(s.engine, s.state, title=title, speech=self.speech_name,
                           listening=self.listening,
                           last_said=self.transcript[-1].text if self.transcript else None,
                           place_text=self._place_text)
        if isinstance(s, FieldSession):
            state = "finished" if s.finished else ("paused" if s.paused else "playing")
            lines.insert(1, f"Replay: {state} at {s.speed:g} times, "
                            f"{s.runner.t_of(s.state.stamp_ns):.1f} s of the recording")
        return lines

    def _on_line(self, line: TranscriptLine) -> None:
        self.transcript.append(line)

    # -- keys ---------------------------------------------------------------------------
    def press(self, key: str) -> None:
        """A cane or trainer key from the main screen."""
        try:
            handled = self.session.press(key)
        except IsanaError as err:
            self.say_error(str(err))
            return
        if not handled:
            self.session.notice(f"The key {key} does nothing here. Press h for help.")
        self._refresh_place()
        self.refresh_main()

    def say_error(self, text: str) -> None:
        """Errors are spoken and shown."""
        self.session.notice(text)
        self.refresh_main()

    def action_help(self) -> None:
        self.push_screen(HelpScreen())
        self.session.press("h")  # the spoken summary of the keys, for the transcript too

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

    def action_command(self) -> None:
        def done(text: str | None) -> None:
            if text:
                self.session.say_phrase(text)
                self.refresh_main()

        self.push_screen(PromptScreen("Type a command, as you would say it (Escape cancels)"), done)

    def action_mark(self) -> None:
        def done(name: str | None) -> None:
            if not name:
                return
            try:
                self.session.mark_place(name)
            except IsanaError as err:
                self.say_error(f"Could not mark the place: {err}")
            self.refresh_main()

        self.push_screen(PromptScreen("Name for this place (Escape cancels)"), done)

    def _field(self) -> FieldSession | None:
        if isinstance(self.session, FieldSession):
            return self.session
        self.session.notice("That key is for the field console (isana tui --source BAG).")
        self.refresh_main()
        return None

    def action_pause(self) -> None:
        if (field := self._field()) is not None:
            field.pause()
            self.refresh_main()

    def action_step(self) -> None:
        if (field := self._field()) is not None:
            field.step()
            self._refresh_place()
            self.refresh_main()

    def action_faster(self) -> None:
        if (field := self._field()) is not None:
            field.set_speed(field.speed * 2)
            self.refresh_main()

    def action_slower(self) -> None:
        if (field := self._field()) is not None:
            field.set_speed(field.speed / 2)
            self.refresh_main()

    def action_building(self) -> None:
        """Open another built map in the trainer, then choose the start place."""
        if isinstance(self.session, FieldSession):
            self.session.notice("The field console replays one recording; restart it with --map.")
            self.refresh_main()
            return

        def chosen_start(map_path: str, start: str | None) -> None:
            from dataclasses import replace as dc_replace

            options = dc_replace(self.options, map_path=map_path, from_place=start, to_place=None)
            try:
                backend = self.session.backend
                session = TrainerSession(options, backend=backend, on_line=self._on_line,
                                         **({"clock": self.clock} if self.clock is not None else {}))
            except (IsanaError, OSError) as err:
                self.say_error(f"Could not open {map_path}: {err}")
                return
            old = self.session
            old.backend = _Unclosed()  # the voice moves to the new session
            old.close()
            self.session, self.options = session, options
            self._refresh_place()
            self.session.notice(f"Opened {os.path.basename(map_path)}.")
            self.refresh_main()

        def chosen_map(text: str | None) -> None:
            if not text:
                return
            self.push_screen(PromptScreen("Start place (a room or point of interest; Enter for "
                                          "the default)"), lambda start: chosen_start(text, start))

        self.push_screen(PromptScreen("Path of a built map, e.g. maps/demo/building.json "
                                      "(Escape cancels)"), chosen_map)

    def action_control_point(self) -> None:
        from isana.io.log import default_log_dir

        csv_path = default_log_dir() / "control_points.csv"

        def done(text: str | None) -> None:
            if not text:
                return
            try:
                self.session.record_control_point(text, csv_path)
            except IsanaError as err:
                self.say_error(f"Could not record the control point: {err}")
            self.refresh_main()

        self.push_screen(PromptScreen("Which map place are you at? e.g. room 601's door "
                                      f"(saved to {csv_path}; Escape cancels)"), done)

    def action_listen(self) -> None:
        """Push to talk: the first press starts listening, the second recognises."""
        if not self.listening:
            try:
                from isana.hmi.asr import open_recognizer
                from isana.hmi.asr.microphone import PushToTalk

                names = [p.name for p in self.session.engine.destinations]
                recognizer = open_recognizer(self.asr_name, names, vosk_model=self.vosk_model)
                self._recognizer = PushToTalk(recognizer)
                self._recognizer.start()
            except (BackendUnavailable, IsanaError, ImportError) as err:
                self.say_error(f"Voice input is unavailable: {err}. Press colon to type a command.")
                return
            self.listening = True
            self.session.notice("Listening. Press v again when you have spoken.")
        else:
            self.listening = False
            self.session.notice("Recognising.")
            recognizer = self._recognizer
            # decoding takes a moment: off the UI thread, the result comes back through
            # call_from_thread (Textual calls from other threads must go that way)
            self.run_worker(lambda: self._recognise(recognizer), thread=True, exclusive=True,
                            group="voice")
        self.refresh_main()

    def _recognise(self, recognizer: Any) -> None:
        try:
            result = recognizer.stop()
        except IsanaError as err:
            self.call_from_thread(self.say_error, f"Voice input failed: {err}")
            return
        self.call_from_thread(self._heard, result)

    def _heard(self, result: Any) -> None:
        """A recognised utterance, back on the UI thread: shown, spoken and executed."""
        if result.intent is None or not result.text:
            self.session.notice("I did not understand.")
        else:
            self.session.notice(f"Heard: {result.text}.")
            self.session.say_phrase(result.text, source="voice")
        self.refresh_main()

    # -- settings -----------------------------------------------------------------------
    def setting_value(self, name: str) -> str:
        """The current value of a setting shown on the settings screen."""
        from isana.guidance.route_guide import GuideSettings

        engine = self.session.engine
        guide = engine.settings.guide or GuideSettings()
        if name == "Units":
            return str(guide.units)
        if name == "Directions":
            return str(guide.direction_style)
        if name == "Verbosity":
            return ("terse", "normal", "chatty")[engine.settings.verbosity]
        if name == "Speech":
            return self.speech_name.split()[0]
        if name == "Recognizer":
            return self.asr_name
        if name == "Voice":
            return self.voice_profile
        if name == "Cane cue spoken":
            return "on" if engine.settings.speak_cue else "off"
        if name == "Cane tone":
            return "on" if self._tone is not None else "off"
        raise KeyError(name)

    def change_setting(self, name: str, value: str, *, announce: bool = True,
                       save: bool = True) -> None:
        """Change a setting, say so, and keep it for the next session."""
        from dataclasses import replace

        from isana.guidance.route_guide import GuideSettings

        engine = self.session.engine
        guide = engine.settings.guide or GuideSettings()
        if name == "Units":
            engine.settings = replace(engine.settings, guide=replace(guide, units=value))
        elif name == "Directions":
            engine.settings = replace(engine.settings, guide=replace(guide, direction_style=value))
        elif name == "Verbosity":
            level = ("terse", "normal", "chatty").index(value)
            engine.settings = replace(engine.settings, verbosity=level)
            self.session.queue.set_verbosity(level)
        elif name == "Speech":
            self._switch_speech(value)
        elif name == "Recognizer":
            self.asr_name = value
        elif name == "Cane cue spoken":
            engine.settings = replace(engine.settings, speak_cue=value == "on")
        elif name == "Cane tone":
            if not self._set_tone(value == "on"):
                return
        elif name == "Voice":
            from isana.hmi.tts import load_profile

            self.voice_profile = value
            apply = getattr(self.session.backend, "apply_profile", None)
            if apply is not None:
                apply(load_profile(value))
        if announce:
            self.session.notice(f"{name}: {value}.")
        if save:
            from isana_tui.preferences import KNOWN, save_preferences

            why = save_preferences({n: self.setting_value(n) for n in KNOWN})
            if why:
                self.session.notice(f"The setting is used now but could not be saved: {why}")

    def _set_tone(self, on: bool) -> bool:
        """Turn the stereo cane tone on or off; False (and why, spoken) when it cannot be."""
        if not on:
            if self._tone is not None:
                self._tone.close()
                self._tone = None
            return True
        from isana.hmi.cue_tone import open_cue_tone

        try:
            self._tone = open_cue_tone()
        except BackendUnavailable as err:
            self.say_error(f"The cane tone is unavailable: {err}")
            return False
        return True

    def _switch_speech(self, name: str) -> None:
        from isana.hmi.tts import open_with_fallback

        backend, why = open_with_fallback(name, fallback=TranscriptVoice(),
                                          on_fallback=self._speech_failed)
        old = self.session.backend
        self.session.backend = backend
        self.session.queue.voice = backend
        close = getattr(old, "close", None)
        if close is not None:
            close()
        self.speech_name = name if not why else f"{name} unavailable, transcript only"
        if why:
            self.session.notice(f"Speech {name} is unavailable: {why}")


def run_app(args: argparse.Namespace) -> int:
    """``isana`` / ``isana tui`` in a terminal."""
    options = SessionOptions(map_path=args.map, from_place=args.from_place,
                             to_place=getattr(args, "to_place", None),
                             scene_path=getattr(args, "obstacles", None), speech=args.speech,
                             log_path=args.log, no_log=getattr(args, "no_log", False))
    field_source = None
    if args.source not in ("sim", None):
        from pathlib import Path

        if args.source.startswith("live"):
            from isana.io.sources.live import parse_live_spec

            parse_live_spec(args.source)  # a malformed spec is refused before the app opens
        elif not Path(args.source).exists():
            from isana.errors import UsageError

            raise UsageError(f"{args.source}: no such bag; --source takes sim, live or a bag path")
        field_source = args.source
    app = IsanaApp(options, speech=args.speech, no_speech=args.no_speech, asr=args.asr,
                   vosk_model=args.vosk_model, review_logs=args.review,
                   field_source=field_source, speed=float(getattr(args, "speed", 1.0) or 1.0))
    result = app.run()
    return int(result or 0)
