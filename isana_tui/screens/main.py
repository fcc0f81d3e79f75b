"""The main screen: Idle and Navigate in one list of facts; the cane and trainer keys act here."""

from __future__ import annotations

from typing import ClassVar

from textual.binding import Binding, BindingType
from textual.events import Key

from isana_tui.keys import KEYS, keys_in
from isana_tui.screens.base import FactScreen

__all__ = ["MainScreen"]

#: keys the main screen leaves to the toolkit (focus moves) or answers itself
_PASSED = {"tab", "shift+tab", "down", "home", "end"}


def _main_bindings() -> list[BindingType]:
    out: list[BindingType] = []
    for info in keys_in("cane", "trainer"):
        out += [Binding(key, f"cane('{key}')", info.does, show=False) for key in info.keys]
    for info in keys_in("app", "field"):
        if info.action == "quit":
            continue  # the app's priority binding
        target = info.action if info.action == "quit_hint" else f"app.{info.action}"
        out += [Binding(key, target, info.does, show=False) for key in info.keys]
    return out


class MainScreen(FactScreen):
    """Idle and Navigate in one list of facts; the cane and trainer keys act here."""

    BINDINGS: ClassVar[list[BindingType]] = _main_bindings()

    def action_quit_hint(self) -> None:
        """`q` does not quit by accident on the main screen; it says how."""
        self.isana.session.notice("To quit, press Control Q.")
        self.isana.refresh_main()

    def build_lines(self) -> list[str]:
        return self.isana.main_lines()

    def initial_cursor(self) -> int:
        return 2

    def action_cane(self, key: str) -> None:
        self.isana.press(key)

    def action_back(self) -> None:
        """Escape on the main screen is the cane's reset, not "back"."""
        self.action_cane("escape")

    def on_key(self, event: Key) -> None:
        """A key no binding takes is answered in words (silence would leave the user guessing)."""
        bound = {key for info in KEYS for key in info.keys if info.group != "list"} | _PASSED
        if event.key in bound or (event.key.startswith(("ctrl+", "alt+", "f"))
                                  and len(event.key) > 1):
            return
        if event.character and event.character.isprintable():
            self.isana.session.notice(f"The key {event.character} does nothing here. "
                                      "Press h for help.")
            self.isana.refresh_main()
