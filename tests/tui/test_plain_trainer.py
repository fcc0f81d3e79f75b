"""Plain mode as a full trainer (issue 17): driven by lines, as a screen-reader user types them."""

from __future__ import annotations

import argparse
import io

import pytest

from isana_tui.plain import PlainConsole


def _console(tmp_path) -> tuple[PlainConsole, io.StringIO]:
    out = io.StringIO()
    args = argparse.Namespace(map=None, from_place="Lobby", to_place=None, obstacles=None,
                              speech=None, no_speech=True, log=str(tmp_path / "plain.jsonl"),
                              no_log=False, source="sim", review=None)
    return PlainConsole(args, stdin=io.StringIO(""), stdout=out), out


def _new_lines(out: io.StringIO, seen: list[int]) -> list[str]:
    lines = out.getvalue().splitlines()
    fresh, seen[0] = lines[seen[0]:], len(lines)
    return fresh


def test_destinations_are_listed_as_they_are_said(tmp_path):
    console, out = _console(tmp_path)
    try:
        console.intro()
    finally:
        console.session.close()
    assert "1. room 101, level 1" in out.getvalue().splitlines()


def test_help_lists_the_plain_mode_s_own_inputs(tmp_path):
    console, out = _console(tmp_path)
    try:
        console.handle("help")
    finally:
        console.session.close()
    text = out.getvalue()
    for word in ("pageup", "page up", "up: one step forward", "mark NAME", "quit"):
        assert word in text, word
    # the app's own keys (push-to-talk, control q) are not this mode's inputs
    assert "v to speak" not in text and "control q" not in text, text


@pytest.mark.parametrize("asked", ["h", "what can I say"])
def test_help_asked_any_way_answers_with_the_plain_inputs_once(tmp_path, asked):
    console, out = _console(tmp_path)
    try:
        console.handle(asked)
        for _ in range(5):
            console.session.advance()
    finally:
        console.session.close()
    text = out.getvalue()
    assert text.count("up: one step forward") == 1, text
    assert "control q" not in text, text


def test_every_turn_says_which_way_the_trainee_now_faces(tmp_path):
    console, out = _console(tmp_path)
    seen = [0]
    try:
        console.handle("left")
        first = _new_lines(out, seen)
        console.handle("shift+right")
        second = _new_lines(out, seen)
    finally:
        console.session.close()
    assert any(line.startswith("Turned left, facing ") and line.endswith(".") for line in first), first
    assert any(line.startswith("Turned right a quarter, facing ") for line in second), second
    # compass words, never counter-clockwise degrees
    assert not any("degree" in line for line in first + second)


def test_every_step_says_one_short_line(tmp_path):
    console, out = _console(tmp_path)
    seen = [0]
    try:
        console.handle("up")
        assert "Step." in _new_lines(out, seen)
        for _ in range(40):  # walk into the lobby's wall
            console.handle("up")
        assert any(line.startswith("Blocked: wall ahead.") for line in _new_lines(out, seen))
    finally:
        console.session.close()


@pytest.mark.parametrize("words", ["pageup", "page up", "go upstairs", "ride the elevator up"])
def test_connectors_are_ridden_by_key_name_and_by_phrase(tmp_path, words):
    console, out = _console(tmp_path)
    try:
        walker = console.session.walker
        elevator = next(c for c in console.session.smap.connectors if c.kind == "elevator")
        walker.place(elevator.x_m, elevator.y_m)
        console.handle(words)
        assert walker.level == 6, out.getvalue()[-400:]
        assert "I did not understand" not in out.getvalue()
    finally:
        console.session.close()


class _Keys:
    """A walker for the follower that presses plain-mode lines instead of moving itself."""

    def __init__(self, console: PlainConsole, out: io.StringIO, seen: list[int]) -> None:
        self.console, self.out, self.seen = console, out, seen
        self.heard: list[str] = []

    def apply(self, key: str):
        from isana.sim.walker import WalkResult

        self.console.handle(key)
        fresh = _new_lines(self.out, self.seen)
        self.heard += fresh
        return WalkResult(key, 0.0, 0.0, any(line.startswith("Blocked") for line in fresh))


@pytest.mark.parametrize(("room", "level"), [("101", 1), ("601", 6)])
def test_the_issue_s_trips_can_be_finished_in_plain_mode_by_the_words(tmp_path, room, level):
    """The issue's walk to room 101 (stuck at a jamb, nothing said) and the README's to 601:
    a trainee doing only what the printed lines say arrives."""
    from isana.sim.follower import WordsFollower

    console, out = _console(tmp_path)
    seen = [0]
    keys = _Keys(console, out, seen)
    follower = WordsFollower(keys, step_period_s=0.0, turn_period_s=0.0)
    try:
        console.intro()
        console.handle(f"take me to room {room}")
        for _ in range(3000):
            for line in keys.heard + _new_lines(out, seen):
                follower.hear(line)
            keys.heard = []
            if follower.arrived:
                break
            for key in follower.act(0.0):
                if key in ("pageup", "pagedown"):
                    console.handle(key)
            if follower.idle:
                console.handle("f")  # ask the way, as a trainee would
    finally:
        console.session.close()
    assert follower.arrived, "\n".join(out.getvalue().splitlines()[-30:])
    assert console.session.walker.level == level

