"""The real app in a real pseudo-terminal (pexpect + pyte), and plain mode through pipes."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time

import pexpect
import pyte
import pytest

ESCAPE = re.compile(r"\x1b")


def _spawn(tmp_path, *args: str) -> tuple[pexpect.spawn, pyte.Screen, pyte.ByteStream]:
    env = dict(os.environ, TERM="xterm-256color", ISANA_LOG_DIR=str(tmp_path), COLUMNS="100",
               LINES="40")
    env.pop("NO_COLOR", None)
    child = pexpect.spawn(sys.executable, ["-m", "isana", *args], env=env, dimensions=(40, 100),
                          timeout=60)
    screen = pyte.Screen(100, 40)
    stream = pyte.ByteStream(screen)
    return child, screen, stream


def _pump(child: pexpect.spawn, stream: pyte.ByteStream, seconds: float) -> int:
    """Feed what the app writes for ``seconds`` into the emulator; returns the byte count."""
    end = time.monotonic() + seconds
    total = 0
    while time.monotonic() < end:
        try:
            data = child.read_nonblocking(65536, timeout=0.1)
        except pexpect.TIMEOUT:
            continue
        except pexpect.EOF:
            break
        total += len(data)
        stream.feed(data)
    return total


def _wait_for(child, screen, stream, text: str, seconds: float = 40.0) -> str:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        _pump(child, stream, 0.3)
        shown = "\n".join(screen.display)
        if text in shown:
            return shown
    raise AssertionError(f"{text!r} never appeared; screen was:\n" + "\n".join(screen.display))


def test_the_app_answers_w_writes_nothing_while_idle_and_quits_with_ctrl_q(tmp_path):
    child, screen, stream = _spawn(tmp_path, "--no-speech")
    try:
        _wait_for(child, screen, stream, "Mode: Idle")
        child.send("w")
        shown = _wait_for(child, screen, stream, "Said: You are")
        assert "Lobby" in shown
        _pump(child, stream, 1.0)  # let the last repaint settle
        idle_bytes = _pump(child, stream, 2.0)
        assert idle_bytes == 0, f"the app wrote {idle_bytes} bytes while idle"
        # the real cursor is parked on a line of facts, not in a corner
        assert screen.cursor.y > 0
        child.sendcontrol("q")
        child.expect(pexpect.EOF, timeout=20)
    finally:
        child.close()
    assert child.exitstatus == 0


def run_plain(tmp_path, lines: str, *extra: str, env_extra: dict[str, str] | None = None):
    env = dict(os.environ, ISANA_LOG_DIR=str(tmp_path))
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-m", "isana", "tui", *extra], input=lines,
                          capture_output=True, text=True, timeout=120, env=env, check=False)


def test_plain_mode_answers_w_with_you_are_and_writes_no_escape_codes(tmp_path):
    proc = run_plain(tmp_path, "w\nquit\n", "--plain")
    assert proc.returncode == 0, proc.stderr
    assert not ESCAPE.search(proc.stdout)
    lines = proc.stdout.splitlines()
    assert any(line.startswith("You are") for line in lines), proc.stdout
    assert any(line.startswith("1. ") for line in lines)


def test_plain_mode_is_chosen_when_stdout_is_not_a_terminal(tmp_path):
    proc = run_plain(tmp_path, "where am i\nquit\n")
    assert proc.returncode == 0, proc.stderr
    assert any(line.startswith("You are") for line in proc.stdout.splitlines())


@pytest.mark.parametrize("env", [{"ACCESSIBLE": "1"}, {"TERM": "dumb"}])
def test_plain_mode_follows_accessible_and_dumb_terminals(tmp_path, env):
    proc = run_plain(tmp_path, "quit\n", env_extra=env)
    assert proc.returncode == 0
    assert "ISANA plain mode" in proc.stdout


def test_plain_mode_takes_phrases_and_navigates(tmp_path):
    proc = run_plain(tmp_path, "take me to room 101\nhow far\nescape\nquit\n", "--plain")
    assert proc.returncode == 0, proc.stderr
    assert "Going to room 101" in proc.stdout
    assert "Navigation cancelled" in proc.stdout


def test_plain_mode_rejects_gibberish_without_guessing(tmp_path):
    proc = run_plain(tmp_path, "purple monkey dishwasher\nquit\n", "--plain")
    assert proc.returncode == 0
    assert "I did not understand" in proc.stdout


def test_plain_mode_writes_a_session_log_with_its_header(tmp_path):
    log = tmp_path / "plain.jsonl"
    proc = run_plain(tmp_path, "w\nquit\n", "--plain", "--log", str(log))
    assert proc.returncode == 0
    first = log.read_text().splitlines()[0]
    assert '"type":"session"' in first
    assert oct(log.stat().st_mode & 0o777) == "0o600"


def test_plain_review_prints_the_table_and_timeline_without_escape_codes(tmp_path):
    log = tmp_path / "walk.jsonl"
    demo = subprocess.run([sys.executable, "-m", "isana", "demo", "--headless", "--log", str(log)],
                          capture_output=True, text=True, timeout=300, check=False)
    assert demo.returncode == 0, demo.stderr
    proc = run_plain(tmp_path, "", "--plain", "--review", str(log))
    assert proc.returncode == 0, proc.stderr
    assert not ESCAPE.search(proc.stdout)
    assert proc.stdout.splitlines()[1].startswith("walk ")
    assert "Timeline of walk:" in proc.stdout
