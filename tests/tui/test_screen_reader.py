"""The app under a real console screen reader (Fenrir, PTY mode, speech to a file): what a blind
user hears after ``w``, after opening Help, and after a guidance line. Fenrir's "read current
line" reads the line the terminal cursor is on, so these pin that the cursor is on the fact."""

from __future__ import annotations

import sys

import pytest

from tests.tui.fenrir import READ_LINE, Fenrir, have_fenrir

pytestmark = pytest.mark.skipif(not have_fenrir(), reason="Fenrir (fenrir package) is not installed")

BYPASS_ESCAPE = "\x1b:\x1b"  # Fenrir's bypass key, then Escape for the app


def _app(tmp_path) -> list[str]:
    return ["/usr/bin/env", "-u", "COLUMNS", "-u", "LINES", f"ISANA_LOG_DIR={tmp_path}/logs",
            f"ISANA_CONFIG_DIR={tmp_path}/cfg", sys.executable, "-m", "isana", "tui",
            "--no-speech"]


def _started(tmp_path) -> tuple[Fenrir, list[str]]:
    """Fenrir with the app, once the first screen has been read ("Mode: Idle" said).

    Fenrir's speech is cut by the next screen change: on a loaded machine (a fresh clone's CI,
    nothing compiled yet) the first screen's long read was once cut by the Where line filling in,
    and only "Where: ..." was said. That start is tried once more; everything after is strict.
    """
    for attempt in (1, 2):
        tmp = tmp_path / f"try{attempt}"
        tmp.mkdir()
        reader = Fenrir(tmp, _app(tmp))
        try:
            return reader, reader.wait_said("Mode: Idle", limit_s=40.0 if attempt == 2 else 25.0)
        except AssertionError:
            reader.close()
            if attempt == 2:
                raise
    raise AssertionError("unreachable")


def test_fenrir_reads_the_answer_the_help_title_and_the_guidance(tmp_path):
    reader, first = _started(tmp_path)  # the screen is read when it appears
    try:
        assert any("ISANA trainer" in line for line in first)
        reader.quiet()

        heard = reader.after("w")  # the answer is read as it appears ...
        assert any("Said: You are in the Lobby" in line for line in heard), heard
        line = reader.after(READ_LINE)  # ... and "read current line" is that answer
        assert len(line) == 1 and line[0].strip().startswith("Said: You are in the Lobby"), line

        reader.after("h")
        line = reader.after(READ_LINE)  # the cursor is on Help's first line: what screen this is
        assert len(line) == 1 and line[0].strip().startswith("Help screen"), line
        line = reader.after("\x1b[B")  # Down: the next line is read
        assert any("SmartCane keys" in text for text in line), line

        reader.after(BYPASS_ESCAPE)
        reader.after("1")
        reader.send("\r")
        heard = reader.wait_said("Route to room 101")  # the guidance line is read by itself
        reader.quiet()
        line = reader.after(READ_LINE)
        assert len(line) == 1, line
        assert "Navi-aid, going to room 101" in line[0].replace("Navi dash aid", "Navi-aid"), line
        assert not any("Replay" in text for text in heard)
    finally:
        reader.close()
