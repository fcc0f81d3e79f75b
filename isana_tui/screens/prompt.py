"""The typing prompt (a command phrase, a place name, a map path): spoken when it opens, the
terminal cursor held in the input while the user types."""

from __future__ import annotations

from typing import ClassVar

from rich.cells import cell_len
from textual.app import ComposeResult
from textual.binding import BindingType
from textual.containers import Vertical
from textual.geometry import Offset
from textual.screen import ModalScreen
from textual.widgets import Input, Static

from isana_tui.screens.base import bindings_for

__all__ = ["PromptScreen"]


class PromptScreen(ModalScreen[str | None]):
    """One line of typed input; Enter is done, Escape cancels."""

    BINDINGS: ClassVar[list[BindingType]] = bindings_for("prompt")

    def __init__(self, prompt: str) -> None:
        super().__init__()
        self.prompt = prompt

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Static(f"Prompt: {self.prompt}", id="prompt-label")
            yield Input(id="prompt-input")

    def on_mount(self) -> None:
        field = self.query_one(Input)
        field.cursor_blink = False
        field.focus()
        say = getattr(self.app, "say_prompt", None)
        if say is not None:
            say(self.prompt)
        self.app.call_after_refresh(self.park_cursor)

    def on_screen_resume(self) -> None:
        self.app.call_after_refresh(self.park_cursor)

    def park_cursor(self) -> None:
        """The terminal cursor where the next typed character goes."""
        if self.app.screen is not self:
            return
        field = self.query_one(Input)
        region = field.content_region
        column = cell_len(field.value[: field.cursor_position])
        offset = Offset(region.x + min(column, max(0, region.width - 1)), region.y)
        if offset != self.app.cursor_position:
            self.app.cursor_position = offset
            field.refresh()  # the terminal learns the cursor's place with the next update

    def on_input_changed(self, event: Input.Changed) -> None:
        self.app.call_after_refresh(self.park_cursor)

    def on_key(self) -> None:
        """Cursor moves inside the input (Left, Home...) move the terminal cursor too."""
        self.app.call_after_refresh(self.park_cursor)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self.dismiss(event.value.strip() or None)

    def action_cancel(self) -> None:
        self.dismiss(None)
