"""What every list screen shares: one list of facts, the terminal cursor parked on the fact the
user is on, the list scrolled so that fact is visible, and the keys of the one key table."""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, cast

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.events import Resize
from textual.screen import Screen

from isana_tui.keys import keys_in
from isana_tui.widgets import FactList

if TYPE_CHECKING:
    from isana_tui.app import IsanaApp

__all__ = ["FactScreen", "bindings_for"]


def bindings_for(*groups: str, show: bool = False) -> list[BindingType]:
    """Bindings for every key of these groups of the key table."""
    return [Binding(key, info.action, info.does, show=show)
            for info in keys_in(*groups) if info.action for key in info.keys]


class FactScreen(Screen[None]):
    """A screen that is one list of facts; Up/Down move the reading cursor, Escape goes back."""

    BINDINGS: ClassVar[list[BindingType]] = bindings_for("list")
    #: the screen's name, the start of its first line
    TITLE_TEXT = ""

    def __init__(self) -> None:
        super().__init__()
        self.facts = FactList(id="facts")

    @property
    def isana(self) -> IsanaApp:
        """The app, typed."""
        return cast("IsanaApp", self.app)

    def compose(self) -> ComposeResult:
        yield self.facts

    def on_mount(self) -> None:
        self.facts.set_lines(self.build_lines(), cursor_line=self.initial_cursor())
        self.facts.focus()
        self.park_cursor()
        self.app.call_after_refresh(self.park_cursor)

    def on_screen_resume(self) -> None:
        self.facts.focus()
        self.park_cursor()
        self.app.call_after_refresh(self.park_cursor)

    def on_resize(self, event: Resize) -> None:
        """A new terminal size: the cursor fact stays visible and the cursor on it."""
        self.app.call_after_refresh(self.park_cursor)

    def build_lines(self) -> list[str]:
        """The facts of this screen."""
        return [self.TITLE_TEXT]

    def initial_cursor(self) -> int:
        """Where the reading cursor starts."""
        return 0

    def rebuild(self, cursor_line: int | None = None) -> None:
        """Rebuild the facts (only repaints what changed) and park the cursor."""
        self.facts.set_lines(self.build_lines(), cursor_line=cursor_line)
        self.park_cursor()

    def park_cursor(self) -> None:
        """Put the terminal's real cursor on the reading line (when this screen is shown)."""
        if self.app.screen is not self or not self.facts.is_mounted:
            return
        offset = self.facts.cursor_offset()
        if offset != self.app.cursor_position:
            self.app.cursor_position = offset
            # the terminal only learns where the cursor is with the next update: repaint the
            # one row the cursor is on (a few bytes), so it moves now, not at the next change
            self.facts.refresh_row(offset.y - self.facts.content_region.y)

    def action_cursor(self, delta: int) -> None:
        self.facts.move_cursor(delta)
        self.park_cursor()

    def action_page(self, direction: int) -> None:
        self.facts.move_cursor(direction * max(1, self.facts.size.height - 2))
        self.park_cursor()

    def action_back(self) -> None:
        self.app.pop_screen()
