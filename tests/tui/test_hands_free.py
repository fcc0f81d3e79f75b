"""Hands-free listening (``l``) in the app and in plain mode: real espeak-ng speech through a fake
microphone stream, real PocketSphinx, real session; only "isana, <command>" is acted on."""

from __future__ import annotations

import argparse
import io
import shutil
import time

import numpy as np
import pytest

pytestmark = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")


def _talk(*phrases: str, voice: str = "en-gb") -> np.ndarray:
    """The phrases in an espeak-ng voice with 1.5 s of faint room tone around each."""
    from tests.voice.evalset import synthesize

    rng = np.random.default_rng(11)
    parts = [rng.normal(0, 30, 24_000)]
    for phrase in phrases:
        parts += [synthesize(phrase, voice, 150), rng.normal(0, 30, 24_000)]
    return np.clip(np.concatenate(parts), -32768, 32767).astype(np.int16)


def _factory(pcm: np.ndarray):
    """A microphone that hands the whole recording to the callback when it starts."""

    class Stream:
        def __init__(self, rate_hz, callback):
            self.callback = callback

        def start(self):
            self.callback(pcm.reshape(-1, 1), pcm.size, None, None)

        def stop(self):
            pass

        def close(self):
            pass

    return Stream


def test_plain_mode_l_acts_on_the_wake_command_and_ignores_the_rest(tmp_path):
    pytest.importorskip("pocketsphinx")
    from isana_tui.plain import PlainConsole

    out = io.StringIO()
    args = argparse.Namespace(
        map=None, from_place="Lobby", to_place=None, obstacles=None, speech=None, no_speech=True,
        log=str(tmp_path / "plain.jsonl"), no_log=False, source="sim", review=None, asr=None,
        vosk_model=None, min_confidence=None,
    )
    console = PlainConsole(args, stdin=io.StringIO(""), stdout=out)
    console.voice.hands_free.stream_factory = _factory(_talk("where am i", "isana where am i"))
    try:
        console.handle("l")
        assert "Hands-free listening on. Say ISANA" in out.getvalue()
        console.handle("v")
        assert "Hands-free listening is on" in out.getvalue()
        for _ in range(100):
            if "You are in the Lobby, on level" in out.getvalue():
                break
            time.sleep(0.1)
        console.handle("l")
        assert "Hands-free listening off." in out.getvalue()
    finally:
        console.voice.close()
        console.session.close()
    text = out.getvalue()
    assert text.count("Heard: isana where am i.") == 1, text
    assert text.count("You are in the Lobby, on level") == 1, text  # the bare "where am i" was conversation
    assert "I did not understand" not in text


async def test_the_app_l_key_listens_hands_free_and_says_so_on_the_screen(tmp_path):
    pytest.importorskip("pocketsphinx")
    from isana_tui.app import IsanaApp
    from isana_tui.session import SessionOptions
    from isana_tui.widgets import FactList

    app = IsanaApp(SessionOptions(log_path=str(tmp_path / "s.jsonl")), speech=None, no_speech=True,
                   clock=lambda: 1000.0)
    app.hands_free.stream_factory = _factory(_talk("the lift is slow today", "isana where am i"))
    said = lambda: [line.text for line in app.transcript]  # noqa: E731
    async with app.run_test() as pilot:
        await pilot.press("l")
        await pilot.pause()
        assert any(t.startswith("Hands-free listening on") for t in said()), said()
        for _ in range(100):
            await pilot.pause(0.1)
            if any(t.startswith("You are in the Lobby") for t in said()):
                break
        assert any(t.startswith("Heard: isana where am i") for t in said()), said()
        facts = "\n".join(app.screen.query_one(FactList).lines)
        assert "hands-free: say ISANA, then a command" in facts, facts
        await pilot.press("v")
        await pilot.pause()
        assert any(t.startswith("Hands-free listening is on") for t in said())
        await pilot.press("l")
        await pilot.pause()
        assert any(t.startswith("Hands-free listening off") for t in said())
        assert not app.hands_free.on
    assert not any("did not understand" in t for t in said()), said()


async def test_hands_free_a_destination_is_said_back_and_a_bare_yes_starts_it(tmp_path):
    """"isana go to the lobby" is asked back; "yes" without the wake word answers it."""
    pytest.importorskip("pocketsphinx")
    from isana_tui.app import IsanaApp
    from isana_tui.session import SessionOptions

    app = IsanaApp(SessionOptions(log_path=str(tmp_path / "s.jsonl"), from_place="Restroom"), speech=None,
                   no_speech=True, clock=lambda: 1000.0)
    app.hands_free.stream_factory = _factory(_talk("isana go to the lobby", "yes", voice="en-us"))
    said = lambda: [line.text for line in app.transcript]  # noqa: E731
    async with app.run_test() as pilot:
        await pilot.press("l")
        for _ in range(150):
            await pilot.pause(0.1)
            if app.session.state.mode == "navi":
                break
        assert any("Say yes or press Enter" in t for t in said()), said()
        assert app.session.state.mode == "navi", said()
        await pilot.press("l")
        await pilot.pause()
