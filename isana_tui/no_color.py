"""``NO_COLOR``: no colour codes at all (the toolkit's own filter only turns colours grey)."""

from __future__ import annotations

from rich.segment import Segment
from textual.color import Color
from textual.filter import LineFilter

__all__ = ["StripColor"]


class StripColor(LineFilter):
    """Drop every foreground and background colour; bold, underline and reverse stay, so the
    marked line and focus still show without colour."""

    def apply(self, segments: list[Segment], background: Color) -> list[Segment]:
        """The segments without colour."""
        return [Segment(text, None if style is None else style.without_color, control)
                for text, style, control in segments]
