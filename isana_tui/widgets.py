"""Widgets built for screen readers: one fact a line, the real cursor on the line that matters."""

from __future__ import annotations

from collections.abc import Sequence

from rich.text import Text
from textual.geometry import Offset
from textual.widget import Widget

__all__ = ["FactList"]


class FactList(Widget, can_focus=True):
    """Lines of plain facts ("Mode: Idle", "Where: You are in the Lobby").

    ``cursor_line`` is the line where the app parks the terminal's real cursor (Speakup and
    BRLTTY read there); it follows the newest fact unless the user moves it with up/down when
    the list has focus. Facts never depend on colour: the text says everything.
    """

    DEFAULT_CSS = """
    FactList { height: auto; padding: 0 1; }
    FactList:focus { text-style: bold; }
    """

    def __init__(self, lines: Sequence[str] = (), *, id: str | None = None) -> None:
        super().__init__(id=id)
        self._lines: list[str] = list(lines)
        self.cursor_line = 0

    @property
    def lines(self) -> list[str]:
        """The facts shown, in order."""
        return list(self._lines)

    def set_lines(self, lines: Sequence[str], *, cursor_line: int | None = None) -> bool:
        """Replace the facts; refresh only when something changed. True when it did."""
        new = list(lines)
        changed = new != self._lines
        if cursor_line is not None:
            self.cursor_line = max(0, min(cursor_line, len(new) - 1))
        elif changed:
            self.cursor_line = _first_difference(self._lines, new)
        if changed:
            self._lines = new
            self.refresh(layout=True)
        return changed

    def move_cursor(self, delta: int) -> None:
        """Move the reading cursor (up/down when focused)."""
        if self._lines:
            self.cursor_line = max(0, min(self.cursor_line + delta, len(self._lines) - 1))
            self.refresh()

    def render(self) -> Text:
        """Each fact on its own line; the cursor line marked with '>' (not by colour alone)."""
        out = Text()
        for i, line in enumerate(self._lines):
            mark = "> " if i == self.cursor_line and self.has_focus else "  "
            out.append(mark + line)
            if i < len(self._lines) - 1:
                out.append("\n")
        return out

    def get_content_height(self, container, viewport, width: int) -> int:  # type: ignore[no-untyped-def]
        """One row a fact (long facts wrap)."""
        rows = 0
        for line in self._lines or [""]:
            rows += max(1, -(-(len(line) + 2) // max(1, width)))
        return rows

    def cursor_offset(self) -> Offset:
        """Screen offset of the cursor line's first character (after the marker)."""
        region = self.content_region
        row = 0
        width = max(1, region.width)
        for line in self._lines[: self.cursor_line]:
            row += max(1, -(-(len(line) + 2) // width))
        return Offset(region.x + 2, region.y + row)


def _first_difference(old: Sequence[str], new: Sequence[str]) -> int:
    for i, line in enumerate(new):
        if i >= len(old) or old[i] != line:
            return i
    return max(0, len(new) - 1)
