"""The app's actions that ask for typed input or run on a worker: typed commands, marking a
place, opening another building, control points, push to talk, and the replay controls."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from isana.errors import BackendUnavailable, IsanaError
from isana_tui.screens.prompt import PromptScreen

if TYPE_CHECKING:
    from isana_tui.hands_free_input import HandsFreeInput
    from isana_tui.session import FieldSession, SessionOptions, TrainerSession
    from isana_tui.voice_input import VoiceInput

__all__ = ["ActionsMixin"]


class _Unclosed:
    """Stands in for a voice handed on to another session, so closing the old one keeps it."""

    def close(self) -> None:
        """Nothing: the voice lives on in the new session."""


class ActionsMixin:
    """Prompted and threaded actions of :class:`~isana_tui.app.IsanaApp`."""

    session: TrainerSession | FieldSession
    options: SessionOptions
    clock: Any
    listening: bool
    recognising: bool
    asr_name: str
    vosk_model: str | None
    min_confidence: float | None
    _recognizer: Any
    voice_input: VoiceInput
    hands_free: HandsFreeInput
    _tone: Any
    bump_tone: Any
    _last_bump_s: float | None
    no_speech: bool

    # provided by the app
    def say_error(self, text: str) -> None:
        raise NotImplementedError

    def refresh_main(self) -> None:
        raise NotImplementedError

    def _refresh_place(self) -> None:
        raise NotImplementedError

    def _new_trainer(self, options: SessionOptions, backend: Any) -> TrainerSession:
        raise NotImplementedError

    def _prompt(self, text: str, done: Callable[[str | None], None]) -> None:
        self.push_screen(PromptScreen(text), done)  # type: ignore[attr-defined]

    def action_command(self) -> None:
        def done(text: str | None) -> None:
            if text:
                self.session.say_phrase(text)
                self.refresh_main()

        self._prompt("Type a command, as you would say it (Escape cancels)", done)

    def action_mark(self) -> None:
        def done(name: str | None) -> None:
            if not name:
                return
            try:
                self.session.mark_place(name)
            except IsanaError as err:
                self.say_error(f"Could not mark the place: {err}")
            self.refresh_main()

        self._prompt("Name for this place (Escape cancels)", done)

    def _field(self) -> FieldSession | None:
        from isana_tui.session import FieldSession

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
        from isana_tui.session import FieldSession

        if isinstance(self.session, FieldSession):
            self.session.notice("The field console replays one recording; restart it with --map.")
            self.refresh_main()
            return

        def chosen_start(map_path: str, start: str | None) -> None:
            from dataclasses import replace as dc_replace

            options = dc_replace(self.options, map_path=map_path, from_place=start, to_place=None,
                                 trainee=getattr(self, "trainee", None))
            try:
                session = self._new_trainer(options, self.session.backend)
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
            if text:
                self._prompt("Start place (a room or point of interest; Enter for the default)",
                             lambda start: chosen_start(text, start))

        self._prompt("Path of a built map, e.g. maps/demo/building.json (Escape cancels)",
                     chosen_map)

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

        self._prompt(f"Which map place are you at? e.g. room 601's door (saved to {csv_path}; "
                     "Escape cancels)", done)

    def action_hands_free(self) -> None:
        """Hands-free listening on or off: "isana, <command>" is heard at any time."""
        hands_free = self.hands_free
        if hands_free.on:
            hands_free.stop()
            self.session.notice("Hands-free listening off. Press v to talk, or l to listen again.")
            self.refresh_main()
            return
        if self.listening or self.recognising:
            self.session.notice("Push to talk is in use: press v to finish it first.")
            self.refresh_main()
            return
        try:
            hands_free.start(self.session, self.asr_name,
                             lambda r: self._from_worker(self._heard_hands_free, r),
                             vosk_model=self.vosk_model, min_confidence=self.min_confidence,
                             on_error=lambda e: self._from_worker(self.say_error, f"Voice input failed: {e}"))
        except (BackendUnavailable, IsanaError, ImportError) as err:
            self.say_error(f"Hands-free listening is unavailable: {err}. Press colon to type a command.")
            return
        self.session.notice("Hands-free listening on. Say ISANA, then a command. Press l to stop.")
        self.refresh_main()

    def _from_worker(self, method: Callable[..., Any], *args: Any) -> None:
        """Runs ``method`` on the UI thread; nothing once the app has closed (a last utterance
        decoded while it quit)."""
        with contextlib.suppress(RuntimeError):
            self.call_from_thread(method, *args)  # type: ignore[attr-defined]

    def _heard_hands_free(self, result: Any) -> None:
        """A hands-free utterance, back on the UI thread: run when it began with the wake word."""
        from isana_tui.hands_free_input import act_on_wake

        act_on_wake(self.session, result)
        if result.woke:  # overheard conversation changes nothing on the screen
            self.refresh_main()

    def action_listen(self) -> None:
        """Push to talk: the first press starts listening, the second recognises."""
        if self.hands_free.on:
            self.session.notice("Hands-free listening is on: say ISANA, then a command, or press l "
                                "to turn it off.")
            self.refresh_main()
            return
        if self.recognising:
            self.session.notice("Still recognising the last command.")
            self.refresh_main()
            return
        if not self.listening:
            try:
                from isana.hmi.asr.microphone import PushToTalk

                # while a destination waits for its answer, only "yes" / "no" are heard
                recognizer = self.voice_input.for_session(
                    self.session, self.asr_name, vosk_model=self.vosk_model,
                    min_confidence=self.min_confidence)
                self._recognizer = PushToTalk(recognizer)
                self._recognizer.start()
            except (BackendUnavailable, IsanaError, ImportError) as err:
                self.say_error(f"Voice input is unavailable: {err}. Press colon to type a command.")
                return
            self.listening = True
            self.session.notice("Listening. Press v again when you have spoken.")
        else:
            self.listening = False
            self.recognising = True
            self.session.notice("Recognising.")
            recognizer = self._recognizer
            # decoding takes a moment: off the UI thread, the result comes back through
            # call_from_thread (Textual calls from other threads must go that way)
            self.run_worker(lambda: self._recognise(recognizer),  # type: ignore[attr-defined]
                            thread=True, exclusive=True, group="voice")
        self.refresh_main()

    def _recognise(self, recognizer: Any) -> None:
        call = self.call_from_thread  # type: ignore[attr-defined]
        try:
            result = recognizer.stop()
        except IsanaError as err:
            call(self._voice_failed, f"Voice input failed: {err}")
            return
        call(self._heard, result)

    def _voice_failed(self, message: str) -> None:
        self.recognising = False
        self.say_error(message)

    def _heard(self, result: Any) -> None:
        """A recognised utterance, back on the UI thread: shown, spoken and executed (a destination
        the recognizer may have misheard is confirmed first)."""
        from isana_tui.voice_input import act_on

        self.recognising = False
        act_on(self.session, result)
        self.refresh_main()

    def _bump(self) -> None:
        """The cane's bump cue for a blocked step, at most once a second of session time (the
        engine says the word for it at the same rate)."""
        s = self.session
        now_s = s.runner.t_of(s.state.stamp_ns)
        if self._last_bump_s is not None and now_s - self._last_bump_s < 1.0:
            return
        self._last_bump_s = now_s
        tone = self._tone if self._tone is not None else self.bump_tone
        if tone is None and not self.no_speech:
            from isana.hmi.cue_tone import open_cue_tone

            try:
                tone = self.bump_tone = open_cue_tone()
            except BackendUnavailable:
                tone = self.bump_tone = False  # no audio output: the spoken word only
        if tone:
            tone.bump()
