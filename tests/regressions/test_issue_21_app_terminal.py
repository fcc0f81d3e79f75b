"""Issue 21: what the app writes to a real terminal: no colour under NO_COLOR, no mouse tracking
under --no-mouse, and a field console that is quiet enough for a screen reader (under 2 KB per
5 s while playing, the cursor never on the progress line); the demo recording opens on the demo
building it was recorded on."""

from __future__ import annotations

import os
import re
import sys
import time

import pexpect
import pyte

SGR = re.compile(rb"\x1b\[([0-9;]*)m")
MOUSE_ON = re.compile(rb"\x1b\[\?(1000|1002|1003|1006|1015)h")


def _spawn(tmp_path, *args: str, no_color: bool = False):
    env = dict(os.environ, TERM="xterm-256color", ISANA_LOG_DIR=str(tmp_path / "logs"),
               ISANA_CONFIG_DIR=str(tmp_path / "cfg"))
    env.pop("NO_COLOR", None)
    env.pop("COLUMNS", None)
    env.pop("LINES", None)
    if no_color:
        env["NO_COLOR"] = "1"
    child = pexpect.spawn(sys.executable, ["-m", "isana", "tui", "--no-speech", *args], env=env,
                          dimensions=(30, 100), timeout=60)
    screen = pyte.Screen(100, 30)
    return child, screen, pyte.ByteStream(screen)


def _pump(child, stream, seconds: float, out: bytearray | None = None) -> int:
    total, end = 0, time.monotonic() + seconds
    while time.monotonic() < end:
        try:
            data = child.read_nonblocking(65536, timeout=0.1)
        except pexpect.TIMEOUT:
            continue
        except pexpect.EOF:
            break
        total += len(data)
        stream.feed(data)
        if out is not None:
            out += data
    return total


def _wait(child, screen, stream, text: str, out: bytearray | None = None) -> None:
    end = time.monotonic() + 60
    while time.monotonic() < end:
        _pump(child, stream, 0.3, out)
        if text in "\n".join(screen.display):
            return
    raise AssertionError(f"{text!r} never appeared:\n" + "\n".join(screen.display))


def _session_output(tmp_path, *args: str, no_color: bool = False) -> bytes:
    child, screen, stream = _spawn(tmp_path, *args, no_color=no_color)
    out = bytearray()
    try:
        _wait(child, screen, stream, "Mode: Idle", out)
        child.send("w")
        _wait(child, screen, stream, "Said: You are", out)
        child.send("h")
        _wait(child, screen, stream, "Help screen", out)
        child.sendcontrol("q")
        child.expect(pexpect.EOF, timeout=20)
    finally:
        child.close()
    return bytes(out)


def _colour_codes(data: bytes) -> int:
    """SGR sequences that set a foreground or background colour (30-49, 90-107)."""
    return sum(1 for params in SGR.findall(data)
               if any(p and (30 <= int(p) <= 49 or 90 <= int(p) <= 107)
                      for p in params.split(b";") if p.isdigit()))


def test_no_color_writes_no_colour_code_and_no_mouse_turns_tracking_off(tmp_path):
    plain = _session_output(tmp_path / "a", "--no-mouse", no_color=True)
    coloured = _session_output(tmp_path / "b")
    assert _colour_codes(coloured) > 0  # the baseline in the same run
    assert _colour_codes(plain) == 0
    assert MOUSE_ON.search(coloured) is not None  # mouse tracking on by default
    assert MOUSE_ON.search(plain) is None


def test_the_field_console_is_quiet_while_playing_and_opens_the_demo_building(tmp_path,
                                                                             repo_root):
    bag = str(repo_root / "maps" / "demo" / "demo_walk.bag")
    child, screen, stream = _spawn(tmp_path, "--source", bag)
    try:
        _wait(child, screen, stream, "Replay: playing")
        shown = "\n".join(screen.display)
        assert "on building.json" in shown and "no map" not in shown
        _pump(child, stream, 1.0)
        written = _pump(child, stream, 5.0)
        row = screen.display[screen.cursor.y]
        assert "Replay:" in "\n".join(screen.display)
        assert written < 2048, f"{written} bytes in 5 s while playing"
        assert not row.startswith("> Replay"), row
        assert row.startswith("> "), (screen.cursor.y, row)
        child.sendcontrol("q")
        child.expect(pexpect.EOF, timeout=20)
    finally:
        child.close()


async def test_replay_progress_is_said_at_the_interval_chosen_and_never_when_off(tmp_path,
                                                                              repo_root):
    from isana_tui.app import IsanaApp
    from isana_tui.session import SessionOptions

    said: dict[str, list[str]] = {}
    for setting in ("every 10 s", "off"):
        clock = _Clock()
        app = IsanaApp(SessionOptions(log_path=str(tmp_path / f"{setting}.jsonl")), speech=None,
                       no_speech=True, clock=clock,
                       field_source=str(repo_root / "maps" / "demo" / "demo_walk.bag"))
        async with app.run_test() as pilot:
            await pilot.pause()
            app.change_setting("Replay progress", setting, announce=False, save=False)
            for _ in range(14):
                clock.t += 1.0
                await pilot.pause(0.25)
            said[setting] = [line.text for line in app.transcript]
            shown = app.main_screen.facts.lines
        assert any("recording's poses lie in the building map" in t for t in said[setting])
        if setting == "off":
            assert any(line.startswith("Replay: playing at 1 times") for line in shown) or \
                any(line.startswith("Replay: finished") for line in shown)
    assert "10 seconds of the recording played." in said["every 10 s"]
    assert not any("of the recording played" in t for t in said["off"])


class _Clock:
    def __init__(self) -> None:
        self.t = 1000.0

    def __call__(self) -> float:
        return self.t
