"""Plain mode by voice (issue 20): real espeak-ng speech, real PocketSphinx, real session."""

from __future__ import annotations

import argparse
import io
import shutil
import wave

import pytest

from isana_tui.plain import PlainConsole

pytestmark = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")


def _console(tmp_path, **extra) -> tuple[PlainConsole, io.StringIO]:
    pytest.importorskip("pocketsphinx")
    out = io.StringIO()
    args = argparse.Namespace(
        map=None,
        from_place="Lobby",
        to_place=None,
        obstacles=None,
        speech=None,
        no_speech=True,
        log=str(tmp_path / "plain.jsonl"),
        no_log=False,
        source="sim",
        review=None,
        asr=None,
        vosk_model=None,
        **extra,
    )
    return PlainConsole(args, stdin=io.StringIO(""), stdout=out), out


def _wav(tmp_path, text: str) -> str:
    """A recorded command: espeak-ng speech with half a second of quiet each side (as a push to
    talk records it; the recognizer's own accuracy on bare synthesizer files is docs/VOICE.md's)."""
    from tests.tui.fake_microphone import spoken

    audio, rate = spoken(tmp_path, text)
    path = tmp_path / (text.replace(" ", "_") + ".wav")
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(audio.astype("<i2").tobytes())
    return str(path)


def _settle(console: PlainConsole) -> None:
    for _ in range(5):
        console.session.advance()


def test_a_heard_destination_is_asked_back_and_started_by_yes(tmp_path):
    """The destination is said back; "reset" while the answer waits changes nothing; "yes" starts
    the route. The bar is lowered as in the app's test: espeak-ng's default voice scores room
    numbers below the shipped navigation bar (docs/VOICE.md)."""
    console, out = _console(tmp_path, min_confidence=0.02)
    try:
        console.handle("hear " + _wav(tmp_path, "take me to room one oh five"))
        _settle(console)
        assert "Say yes or press Enter" in out.getvalue(), out.getvalue()
        assert console.session.state.pending is not None and console.session.state.mode == "idle"
        console.handle("hear " + _wav(tmp_path, "reset"))
        _settle(console)
        assert "I did not understand." in out.getvalue()
        assert console.session.state.pending is not None
        console.handle("hear " + _wav(tmp_path, "yes"))
        _settle(console)
        assert "Heard: yes." in out.getvalue(), out.getvalue()
        assert console.session.state.mode == "navi"
    finally:
        console.voice.close()
        console.session.close()
    assert "\x1b" not in out.getvalue()


def test_no_said_back_drops_the_destination(tmp_path):
    console, _out = _console(tmp_path, min_confidence=0.02)
    try:
        console.handle("hear " + _wav(tmp_path, "take me to room one oh five"))
        console.handle("hear " + _wav(tmp_path, "no"))
        _settle(console)
        assert console.session.state.pending is None and console.session.state.mode == "idle"
    finally:
        console.voice.close()
        console.session.close()


def test_a_missing_or_broken_recording_is_one_line(tmp_path):
    console, out = _console(tmp_path, min_confidence=None)
    broken = tmp_path / "broken.wav"
    broken.write_bytes(b"RIFF\x00\x00")
    try:
        before = len(out.getvalue().splitlines())
        console.handle(f"hear {tmp_path / 'nope.wav'}")
        console.handle(f"hear {broken}")
        console.handle("hear")
        lines = out.getvalue().splitlines()[before:]
    finally:
        console.voice.close()
        console.session.close()
    assert sum(line.startswith("Could not hear ") for line in lines) == 2, lines
    assert any(line.startswith("hear: give a WAV file") for line in lines), lines
    assert not any("Traceback" in line for line in lines)


def test_push_to_talk_hears_the_microphone(tmp_path):
    """``v``, speak, ``v``: a fake microphone stream carries real speech."""
    from tests.tui.fake_microphone import spoken, stream_factory

    audio, rate = spoken(tmp_path, "where am i")
    console, out = _console(tmp_path, min_confidence=None)
    console.voice._stream_factory = stream_factory([audio], rate)
    try:
        console.handle("v")
        assert "Listening. Type v again" in out.getvalue()
        console.handle("v")
        _settle(console)
    finally:
        console.voice.close()
        console.session.close()
    assert "Heard: where am i." in out.getvalue(), out.getvalue()
    assert "You are in the Lobby" in out.getvalue()
