"""The Help screen: every key of the one key table, in words, one a line."""

from __future__ import annotations

from isana_tui.keys import help_lines
from isana_tui.screens.base import FactScreen

__all__ = ["HelpScreen"]


class HelpScreen(FactScreen):
    """Every key, one a line, grouped by the screen where it acts."""

    TITLE_TEXT = "Help screen. Escape goes back; Up and Down read line by line."

    def build_lines(self) -> list[str]:
        return [self.TITLE_TEXT, *help_lines()]
