"""The Settings screen: one setting a line; Left and Right change it, Enter types a name."""

from __future__ import annotations

from typing import ClassVar

from textual.binding import BindingType

from isana_tui.preferences import FREE_TEXT, KNOWN, value_words
from isana_tui.screens.base import FactScreen, bindings_for

__all__ = ["SettingsScreen"]


class SettingsScreen(FactScreen):
    """Units, directions, verbosity, speech, voice, recognizer, cane cues, progress, trainee."""

    BINDINGS: ClassVar[list[BindingType]] = bindings_for("settings")
    OPTIONS: ClassVar[dict[str, tuple[str, ...]]] = KNOWN

    @property
    def names(self) -> list[str]:
        """The settings in screen order (line 1 is the first)."""
        return [*self.OPTIONS, *FREE_TEXT]

    def build_lines(self) -> list[str]:
        lines = ["Settings screen. Up and Down choose, Left and Right change, Enter on Trainee "
                 "types a name. Escape goes back."]
        lines += [f"{name}: {value_words(self.isana.setting_value(name)) or 'none'}" for name in self.names]
        return lines

    def initial_cursor(self) -> int:
        return 1

    def action_change(self, step: int) -> None:
        index = self.facts.cursor_line - 1
        if not 0 <= index < len(self.names):
            return
        name = self.names[index]
        if name in FREE_TEXT:
            self._type_value(name)
            return
        values = self.OPTIONS[name]
        current = self.isana.setting_value(name)
        pos = values.index(current) if current in values else 0
        self.isana.change_setting(name, values[(pos + step) % len(values)])
        self.rebuild(cursor_line=index + 1)

    def _type_value(self, name: str) -> None:
        from isana_tui.screens.prompt import PromptScreen

        index = self.names.index(name) + 1

        def done(text: str | None) -> None:
            if text:
                self.isana.change_setting(name, text[: FREE_TEXT[name]])
            self.rebuild(cursor_line=index)

        self.app.push_screen(PromptScreen(f"{name} name (Escape cancels)"), done)
