"""The app's settings: read, change (said aloud, applied at once) and kept for the next session."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

from isana.errors import BackendUnavailable

if TYPE_CHECKING:
    from isana_tui.session import FieldSession, TrainerSession

__all__ = ["SettingsMixin"]

VERBOSITY = ("terse", "normal", "chatty")


class SettingsMixin:
    """Setting values and changes for :class:`~isana_tui.app.IsanaApp`."""

    session: TrainerSession | FieldSession
    speech_name: str
    asr_name: str
    voice_profile: str
    progress_setting: str
    trainee: str | None
    _tone: Any

    def say_error(self, text: str) -> None:
        raise NotImplementedError

    def setting_value(self, name: str) -> str:
        """The current value of a setting shown on the settings screen."""
        from isana.guidance.route_guide import GuideSettings

        engine = self.session.engine
        guide = engine.settings.guide or GuideSettings()
        values: dict[str, Any] = {
            "Units": lambda: str(guide.units),
            "Directions": lambda: str(guide.direction_style),
            "Verbosity": lambda: VERBOSITY[min(max(engine.settings.verbosity, 0), 2)],
            "Speech": lambda: self.speech_name.split()[0],
            "Recognizer": lambda: self.asr_name,
            "Voice": lambda: self.voice_profile,
            "Cane cue spoken": lambda: "on" if engine.settings.speak_cue else "off",
            "Cane tone": lambda: "on" if self._tone is not None else "off",
            "Replay progress": lambda: self.progress_setting,
            "Trainee": lambda: self.trainee or "",
        }
        return str(values[name]())

    def _apply(self, name: str, value: str) -> bool:
        """Apply one setting; False when it could not be (and why was said)."""
        from dataclasses import replace

        from isana.guidance.route_guide import GuideSettings

        engine = self.session.engine
        guide = engine.settings.guide or GuideSettings()
        if name == "Units":
            engine.settings = replace(engine.settings, guide=replace(guide, units=cast(Any, value)))
        elif name == "Directions":
            engine.settings = replace(engine.settings, guide=replace(guide, direction_style=cast(Any, value)))
        elif name == "Verbosity":
            level = VERBOSITY.index(value)
            engine.settings = replace(engine.settings, verbosity=level)
            self.session.queue.set_verbosity(level)
        elif name == "Speech":
            self._switch_speech(value)
        elif name == "Recognizer":
            self.asr_name = value
        elif name == "Cane cue spoken":
            engine.settings = replace(engine.settings, speak_cue=value == "on")
        elif name == "Cane tone":
            return self._set_tone(value == "on")
        elif name == "Voice":
            from isana.hmi.tts import load_profile

            self.voice_profile = value
            apply = getattr(self.session.backend, "apply_profile", None)
            if apply is not None:
                apply(load_profile(value))
        elif name == "Replay progress":
            self.progress_setting = value
        elif name == "Trainee":
            self.trainee = value.strip() or None
        return True

    def change_setting(self, name: str, value: str, *, announce: bool = True,
                       save: bool = True) -> None:
        """Change a setting, say so, and keep it for the next session."""
        if not self._apply(name, value):
            return
        if announce:
            extra = " It is written into the next session's log." if name == "Trainee" else ""
            from isana_tui.preferences import value_words

            self.session.notice(f"{name}: {value_words(value)}.{extra}")
        if save:
            from isana_tui.preferences import FREE_TEXT, KNOWN, save_preferences

            why = save_preferences({n: self.setting_value(n) for n in (*KNOWN, *FREE_TEXT)})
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

    def _speech_failed(self, why: str) -> None:
        raise NotImplementedError

    def _switch_speech(self, name: str) -> None:
        from isana.hmi.tts import open_with_fallback
        from isana_tui.session import TranscriptVoice

        backend, why = open_with_fallback(name, fallback=TranscriptVoice(),
                                          on_fallback=self._speech_failed)
        old = self.session.backend
        self.session.backend = backend  # the session's setter switches the queue's voice too
        close = getattr(old, "close", None)
        if close is not None:
            close()
        self.speech_name = name if not why else f"{name} unavailable, transcript only"
        if why:
            self.session.notice(f"Speech {name} is unavailable: {why}")
