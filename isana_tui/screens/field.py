"""The field console: the main screen over a recording or a live source.

The replay's progress changes all the time, so it never pulls the cursor to itself: its line is
rewritten and said only at the interval the user chose (Settings, Replay progress).
"""

from __future__ import annotations

from isana_tui.screens.main import MainScreen

__all__ = ["PROGRESS_PREFIX", "FieldScreen", "progress_interval_s"]

PROGRESS_PREFIX = "Replay:"


def progress_interval_s(setting: str) -> float | None:
    """``"every 30 s"`` -> 30.0; ``"off"`` -> None (the line shows state only, nothing said)."""
    parts = setting.split()
    if len(parts) == 3 and parts[0] == "every" and parts[1].isdigit():
        return float(parts[1])
    return None


class FieldScreen(MainScreen):
    """The main screen of the field console; the progress line is volatile."""

    def on_mount(self) -> None:
        self.facts.volatile_prefixes = (PROGRESS_PREFIX,)
        super().on_mount()
