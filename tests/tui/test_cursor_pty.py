"""Focus that follows, in a real terminal (tmux): on every screen, at 100×30 and 40×12, the
terminal cursor is on the line marked "> " after opening the screen, after moving, and after
going back; the first row says what screen it is. What a screen reader reads is that line."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

from tests.tui.tmux_app import TmuxApp, have_tmux

pytestmark = pytest.mark.skipif(not have_tmux(), reason="tmux is not installed")

SIZES = [(100, 30), (40, 12)]


@pytest.fixture(scope="module")
def demo_log(tmp_path_factory) -> str:
    """A whole walk (the scripted demo), for the review screen."""
    path = tmp_path_factory.mktemp("review") / "demo.jsonl"
    subprocess.run([sys.executable, "-m", "isana", "demo", "--headless", "--log", str(path)],
                   capture_output=True, timeout=120, check=True)
    return str(path)


def _on_mark(app: TmuxApp, what: str) -> int:
    """The cursor is on the one marked row (just after the marker); returns that row."""
    seen = None
    for _ in range(30):  # a repaint may still be on its way: the same answer twice running
        time.sleep(0.15)
        marked, cursor = app.marked_rows(), app.cursor()
        if len(marked) == 1 and cursor == (2, marked[0]):
            if seen == marked[0]:
                return seen
            seen = marked[0]
        else:
            seen = None
    raise AssertionError(f"{what}: cursor {cursor}, marked rows {marked}\n" + "\n".join(app.rows()))


def _first_row_says(app: TmuxApp, words: str) -> None:
    assert words in app.rows()[0].replace(">", " "), app.rows()[0]


@pytest.mark.parametrize(("width", "height"), SIZES)
def test_the_cursor_follows_the_marked_line_on_every_screen(tmp_path, demo_log, width, height):
    app = TmuxApp(tmp_path, "--no-speech", "--review", demo_log, width=width, height=height)
    try:
        # the review screen opens first (--review), with the session list
        app.wait_for("Review screen")
        _first_row_says(app, "Review screen")
        _on_mark(app, "review opened")
        app.send("Enter")
        app.wait_for("Trainee:")
        _on_mark(app, "review session")
        first = _on_mark(app, "review session")
        app.send("n")
        moved = _on_mark(app, "review n")
        assert moved != first
        assert "0.0 s session:" in app.rows()[moved]  # at once: the first event
        app.send("n")
        second = _on_mark(app, "review second n")
        assert second > moved and "command" in app.rows()[second]
        app.send("p")
        back = _on_mark(app, "review p")
        assert "0.0 s session:" in app.rows()[back]
        app.send("e")  # no walking error in the demo: the cursor stays, and that is said
        assert _on_mark(app, "review e") == back
        app.send("Escape", "Escape")
        app.wait_for("Mode: Idle")
        _first_row_says(app, "ISANA trainer")
        main_row = _on_mark(app, "main")
        app.send("Down", "Down")
        _on_mark(app, "main after Down")
        for key, title in (("h", "Help screen"), ("t", "Transcript screen"), ("m", "Map screen"),
                           ("o", "Settings screen")):
            app.send(key)
            app.wait_for(title)
            _first_row_says(app, title)
            _on_mark(app, f"{title} opened")
            app.repeat("Down", 45)
            _on_mark(app, f"{title} after 45 Down")
            app.send("Home")
            _on_mark(app, f"{title} after Home")
            app.send("End")
            _on_mark(app, f"{title} after End")
            app.send("Escape")
            app.wait_for("Mode: Idle")
            _on_mark(app, f"back from {title}")
        app.send("o")
        app.wait_for("Settings screen")
        app.send("Down", "Right")
        app.wait_for("Directions: left or right")
        _on_mark(app, "settings changed")
        app.send("Escape")
        app.wait_for("Mode: Idle")
        assert _on_mark(app, "back from settings") >= 0 and main_row >= 0
    finally:
        app.close()


@pytest.mark.parametrize(("width", "height"), SIZES)
def test_a_prompt_is_said_and_holds_the_cursor_in_its_input(tmp_path, width, height):
    app = TmuxApp(tmp_path, "--no-speech", width=width, height=height)
    try:
        app.wait_for("Mode: Idle")
        for key, words in ((":", "Type a command"), ("k", "Name for this place"),
                           ("b", "Path of a built map"), ("n", "Which map place")):
            app.send(key)
            rows = app.wait_for("Prompt:")
            label = next(i for i, row in enumerate(rows) if "Prompt:" in row)
            app.send("a", "b")
            app.settle()
            x, y = app.cursor()
            assert y > label, (key, (x, y), label)
            assert "ab" in app.rows()[y], app.rows()[y]
            assert x == app.rows()[y].index("ab") + 2, (x, app.rows()[y])
            app.send("Escape")
            app.wait_for("Mode: Idle")
            _on_mark(app, f"back from the {key} prompt")
            app.send("t")
            app.wait_for("Transcript screen")
            assert any(words in row for row in app.rows()) or height < 20
            app.send("Escape")
            app.wait_for("Mode: Idle")
    finally:
        app.close()
