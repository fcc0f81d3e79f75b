"""Issue 21: keys named in words everywhere, every key listed, one entry per destination, the
trainee recorded in the log header and shown, with date, route and result, on the review list."""

from __future__ import annotations

import json

from isana_tui.keys import KEYS, help_lines, key_from_text, key_words, spoken_help

TOOLKIT_NAMES = ("full_stop", "square_bracket", "question_mark", "pageup", "pagedown", "shift+",
                 "ctrl+", "escape", "enter")


def test_help_and_spoken_help_name_keys_in_words_only():
    text = "\n".join(help_lines())
    for name in TOOLKIT_NAMES:
        assert name not in text, name
        assert name not in spoken_help(), name
    for words in ("period:", "left bracket:", "right bracket:", "colon:", "question mark",
                  "Page Up:", "Page Down:", "Home:", "End:", "q:", "Control Q:", "Shift Left arrow:"):
        assert words in text, words


def test_every_bound_key_is_listed_in_help():
    text = "\n".join(help_lines())
    for info in KEYS:
        for key in info.keys:
            assert key_words(key) in text or info.words in text, key


def test_the_spoken_help_says_every_main_screen_key():
    said = spoken_help()
    for words in ("f, how far", "k, mark", "t, transcript", "m, map", "o, settings", "r, review",
                  "s, stop", "Page Up,", "Page Down,", "period,", "colon,", "Control Q, quit"):
        assert words in said, words


def test_plain_mode_words_name_the_same_keys():
    assert key_from_text(".") == "full_stop" and key_from_text("period") == "full_stop"
    assert key_from_text("Page Up") == "pageup" and key_from_text("[") == "left_square_bracket"
    assert key_from_text("w") == "w" and key_from_text("nonsense") is None


def test_one_entry_per_destination_on_the_demo_building():
    from isana.mapping.places import destinations, resolve_place
    from isana.session import load_map_or_demo

    smap, _ = load_map_or_demo(None)
    places = destinations(smap)
    keys = [(p.name, p.level) for p in places]
    assert len(keys) == len(set(keys))
    names = {p.name for p in places}
    assert "Elevator" in names and "Stairs" in names
    assert "Elevator 1" not in names and "Stair 1" not in names  # the shaft and the stairwell
    assert resolve_place(smap, "Elevator 1").level == 1  # still a name a user may type


async def test_the_trainee_is_in_the_log_header_and_on_the_review_list(tmp_path):
    from isana_tui.app import IsanaApp
    from isana_tui.session import SessionOptions
    from isana_tui.session_list import describe_log

    log = tmp_path / "walk.jsonl"
    app = IsanaApp(SessionOptions(log_path=str(log), to_place="room 101"), speech=None,
                   no_speech=True, trainee="Dana Example")
    async with app.run_test() as pilot:
        await pilot.pause()
    header = json.loads(log.read_text().splitlines()[0])
    assert header["trainee"] == "Dana Example"
    line = describe_log(str(log))
    assert line.startswith("Dana Example, 20") and "Lobby to" in line and "did not arrive" in line


async def test_help_is_said_from_the_key_table_and_logged_as_a_request_for_help(tmp_path):
    from isana_tui.app import IsanaApp
    from isana_tui.session import SessionOptions

    log = tmp_path / "help.jsonl"
    app = IsanaApp(SessionOptions(log_path=str(log)), speech=None, no_speech=True)
    async with app.run_test() as pilot:
        await pilot.press("h")
        await pilot.pause()
        said = [line.text for line in app.transcript]
    assert spoken_help() in said
    records = [json.loads(line) for line in log.read_text().splitlines()]
    assert any(r.get("type") == "command" and r.get("action") == "help" for r in records)


def test_plain_mode_records_the_trainee_too(tmp_path):
    import os
    import subprocess
    import sys

    log = tmp_path / "plain.jsonl"
    env = dict(os.environ, ISANA_LOG_DIR=str(tmp_path))
    subprocess.run([sys.executable, "-m", "isana", "tui", "--plain", "--no-speech", "--trainee",
                    "Dana", "--log", str(log)], input="w\nquit\n", capture_output=True,
                   text=True, env=env, timeout=120, check=True)
    assert json.loads(log.read_text().splitlines()[0])["trainee"] == "Dana"
