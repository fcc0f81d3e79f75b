"""The Transcript screen: everything said this session, oldest first."""

from __future__ import annotations

from isana_tui.screens.base import FactScreen

__all__ = ["TranscriptScreen"]


class TranscriptScreen(FactScreen):
    """Everything said, the cursor on the newest line (scrolled into view)."""

    def build_lines(self) -> list[str]:
        transcript = self.isana.transcript
        lines = [f"Transcript screen: {len(transcript)} lines. Escape goes back."]
        lines += [f"{line.t_s:7.1f} s, {line.priority}: {line.text}" for line in transcript]
        return lines

    def initial_cursor(self) -> int:
        return len(self.isana.transcript)
