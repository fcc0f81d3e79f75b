"""Widgets built for screen readers: one fact a line, the real cursor on the line that matters."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

from rich.segment import Segment
from textual.events import Resize
from textual.geometry import Offset, Region
from textual.strip import Strip
from textual.widget import Widget

__all__ = ["FactList", "wrap_fact"]

MARK = "> "
BLANK = "  "


def wrap_fact(line: str, width: int, *, marked: bool) -> list[str]:
    """One fact as screen rows: the marker (or two spaces) first, long facts wrapped by words."""
    return textwrap.wrap(line, max(3, width), initial_indent=MARK if marked else BLANK,
                         subsequent_indent=BLANK, drop_whitespace=True,
                         replace_whitespace=True) or [MARK if marked else BLANK]


class FactList(Widget, can_focus=True):
    """Lines of plain facts ("Mode: Idle", "Where: You are in the Lobby").

    ``cursor_line`` is the fact where the app parks the terminal's real cursor (Speakup, BRLTTY
    and Fenrir read there); it follows the newest fact unless the user moves it with up/down,
    and the list scrolls so that it is always on screen. The first fact (what screen this is)
    stays on the top row while the list is scrolled. Only rows whose text changed are repainted,
    so a fact that changes costs one row, and nothing is written while nothing changes. Facts
    never depend on colour: the text says everything, the cursor fact begins with "> ".
    """

    DEFAULT_CSS = """
    FactList { height: 1fr; width: 1fr; }
    FactList:focus { text-style: bold; }
    """

    def __init__(self, lines: Sequence[str] = (), *, id: str | None = None) -> None:
        super().__init__(id=id)
        self._lines: list[str] = list(lines)
        self.cursor_line = 0
        #: facts that change often (progress) never pull the cursor to themselves
        self.volatile_prefixes: tuple[str, ...] = ()
        self._top = 0
        self._shown: list[str] = []

    @property
    def lines(self) -> list[str]:
        """The facts shown, in order."""
        return list(self._lines)

    # -- content ------------------------------------------------------------------------
    def set_lines(self, lines: Sequence[str], *, cursor_line: int | None = None) -> bool:
        """Replace the facts; repaint only the rows that changed. True when a fact changed."""
        new = list(lines)
        changed = new != self._lines
        if cursor_line is not None:
            self.cursor_line = max(0, min(cursor_line, len(new) - 1))
        elif changed:
            self.cursor_line = self._follow(self._lines, new)
        self._lines = new
        self._repaint()
        return changed

    def _follow(self, old: Sequence[str], new: Sequence[str]) -> int:
        """The first new fact (one that was not shown before), skipping volatile ones; without
        one, the cursor stays on the fact it was on (wherever that fact moved)."""
        before = set(old)
        volatile = self.volatile_prefixes
        for i, line in enumerate(new):
            if line not in before and not (volatile and line.startswith(volatile)):
                return i
        if 0 <= self.cursor_line < len(old) and old[self.cursor_line] in new:
            return list(new).index(old[self.cursor_line])
        return max(0, min(self.cursor_line, len(new) - 1))

    def move_cursor(self, delta: int) -> None:
        """Move the reading cursor (up/down when focused)."""
        if self._lines:
            self.cursor_line = max(0, min(self.cursor_line + delta, len(self._lines) - 1))
            self._repaint()

    # -- layout -------------------------------------------------------------------------
    def _rows(self, width: int) -> tuple[list[str], list[tuple[int, int]]]:
        """All rows of all facts, and each fact's (first row, end row)."""
        rows: list[str] = []
        spans: list[tuple[int, int]] = []
        marked = self.has_focus
        for i, line in enumerate(self._lines or [""]):
            start = len(rows)
            rows += wrap_fact(line, width, marked=marked and i == self.cursor_line)
            spans.append((start, len(rows)))
        return rows, spans

    def _screen_rows(self) -> list[str]:
        """What each row of the widget shows now, the cursor fact scrolled into view."""
        width, height = self.size.width or 80, max(1, self.size.height or 24)
        rows, spans = self._rows(width)
        if len(rows) <= height:
            self._top = 0
            return rows + [""] * (height - len(rows))
        start, end = spans[min(self.cursor_line, len(spans) - 1)]
        if self.cursor_line == 0:
            top = 0
        else:  # rows top+1 .. top+height-1 show under the title's first row
            top = min(max(self._top, end - height), start - 1)
        self._top = max(0, min(top, len(rows) - height))
        shown = [rows[0], *rows[self._top + 1: self._top + height]]
        return shown + [""] * (height - len(shown))

    def _repaint(self) -> None:
        """Refresh only the rows whose text differs from what is on screen."""
        if not self.is_mounted:
            return
        new = self._screen_rows()
        width = self.size.width
        if len(new) != len(self._shown):
            self._shown = new
            self.refresh()
            return
        dirty = [Region(0, y, width, 1) for y, (a, b) in enumerate(zip(self._shown, new, strict=True))
                 if a != b]
        self._shown = new
        if dirty:
            self.refresh(*dirty)

    def render_line(self, y: int) -> Strip:
        """One row of the widget."""
        if not self._shown or len(self._shown) != max(1, self.size.height):
            self._shown = self._screen_rows()
        text = self._shown[y] if 0 <= y < len(self._shown) else ""
        style = self.rich_style
        return Strip([Segment(text, style)]).adjust_cell_length(self.size.width, style)

    def on_resize(self, event: Resize) -> None:
        """A new size wraps the facts anew."""
        self._shown = []
        self.refresh()

    def on_focus(self) -> None:
        """The marker shows where the cursor is while the list has focus."""
        self._repaint()

    def on_blur(self) -> None:
        """Without focus the marker goes (the focused input holds the cursor then)."""
        self._repaint()

    def cursor_offset(self) -> Offset:
        """Screen offset of the cursor fact's first character (after the marker)."""
        region = self.content_region
        width = max(1, region.width or 80)
        _rows, spans = self._rows(width)
        if not self._shown:
            self._shown = self._screen_rows()
        start = spans[min(self.cursor_line, len(spans) - 1)][0]
        row = 0 if self.cursor_line == 0 else start - self._top
        return Offset(region.x + len(MARK), region.y + max(0, row))

    def refresh_row(self, row: int) -> None:
        """Repaint one row (so the terminal gets the cursor's new place with it)."""
        if self.is_mounted and 0 <= row < max(1, self.size.height):
            self.refresh(Region(0, row, max(1, self.size.width), 1))

    def cursor_screen_row(self) -> int:
        """The widget row of the cursor fact (for tests and the screens)."""
        return self.cursor_offset().y - self.content_region.y
