"""The real app in a real terminal (tmux), for what a screen reader sees: the cursor and rows."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

__all__ = ["TmuxApp", "have_tmux"]


def have_tmux() -> bool:
    """tmux is installed."""
    return shutil.which("tmux") is not None


class TmuxApp:
    """``isana tui ARGS`` in a detached tmux session of a given size."""

    def __init__(self, tmp_path: Path, *args: str, width: int = 100, height: int = 30,
                 env: dict[str, str] | None = None) -> None:
        self.name = f"isana-{uuid.uuid4().hex[:8]}"
        self.socket = str(tmp_path / "tmux.sock")
        self.width, self.height = width, height
        full = dict(os.environ, TERM="xterm-256color", ISANA_LOG_DIR=str(tmp_path / "logs"),
                    ISANA_CONFIG_DIR=str(tmp_path / "config"))
        full.update(env or {})
        exports = " ".join(f"{k}={_quote(v)}" for k, v in full.items()
                           if k.startswith(("ISANA_", "NO_COLOR", "PATH", "HOME", "XDG_")))
        program = " ".join(map(_quote, [sys.executable, "-m", "isana", "tui", *args]))
        cmd = f"env -u COLUMNS -u LINES {exports} {program}"
        self._tmux("new-session", "-d", "-s", self.name, "-x", str(width), "-y", str(height), cmd)
        self._tmux("set-option", "-t", self.name, "remain-on-exit", "on")

    def _tmux(self, *args: str) -> str:
        out = subprocess.run(["tmux", "-S", self.socket, *args], capture_output=True, text=True,
                             timeout=20, check=False)
        return out.stdout

    def rows(self) -> list[str]:
        """The screen, one string a row."""
        return self._tmux("capture-pane", "-p", "-t", self.name).split("\n")[: self.height]

    def cursor(self) -> tuple[int, int]:
        """(x, y) of the terminal cursor."""
        x, y = self._tmux("display", "-p", "-t", self.name, "#{cursor_x},#{cursor_y}").split(",")
        return int(x), int(y)

    def marked_rows(self) -> list[int]:
        """Rows that begin with the marker "> "."""
        return [i for i, row in enumerate(self.rows()) if row.startswith("> ") or row == ">"]

    def send(self, *keys: str) -> None:
        """Keys: tmux's names for special keys (``Down``, ``Escape``, ``Enter``), else the
        characters themselves (``h``, ``:``), one key a write as a user types them."""
        for key in keys:
            if len(key) > 1 and key[0].isupper():
                self._tmux("send-keys", "-t", self.name, key)
            else:
                self._tmux("send-keys", "-t", self.name, "-l", key)
            time.sleep(0.08)

    def repeat(self, key: str, times: int) -> None:
        """One special key ``times`` times, as fast as tmux sends them (a held key)."""
        self._tmux("send-keys", "-t", self.name, "-N", str(times), key)

    def wait_for(self, text: str, seconds: float = 40.0) -> list[str]:
        """Wait until ``text`` is on screen; the rows."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rows = self.rows()
            if any(text in row for row in rows):
                return rows
            time.sleep(0.1)
        panes = self._tmux("list-panes", "-t", self.name, "-F", "#{pane_dead} #{pane_dead_status}")
        raise AssertionError(f"{text!r} never appeared (pane dead, status: {panes.strip()}):\n"
                             + "\n".join(self.rows()))

    def settle(self, seconds: float = 0.6) -> None:
        """Let the app repaint (the tick is 0.2 s)."""
        time.sleep(seconds)

    def close(self) -> None:
        """Kill the session (and the app in it)."""
        self._tmux("kill-server")


def _quote(text: str) -> str:
    import shlex

    return shlex.quote(text)
