"""Issue 21/22: bad arguments to the app are one line on stderr and exit 2, before any screen
opens, whether or not stdout is a terminal (the real program, stdout on a real pty)."""

from __future__ import annotations

import json
import os
import pty
import subprocess
import sys

import pytest

BAD_ARGS = {
    "unknown start": (["--from", "Narnia"], "Narnia"),
    "missing map": (["--map", "/nope.json"], "/nope.json"),
    "unknown destination": (["--to", "room 999"], "999"),
    "unknown speech": (["--speech", "klingon"], "klingon"),
    "unknown recognizer": (["--asr", "parrot"], "parrot"),
    "missing bag": (["--source", "/nope.bag"], "/nope.bag"),
    "missing obstacles": (["--obstacles", "/nope-scene.json"], "nope-scene.json"),
    "empty trainee": (["--trainee", "  "], "--trainee"),
}


def _run_on_a_terminal(args: list[str], env: dict[str, str], timeout: float = 60):
    """``isana tui ARGS`` with stdout on a pty (as in a real terminal), stderr captured."""
    master, slave = pty.openpty()
    try:
        proc = subprocess.run([sys.executable, "-m", "isana", "tui", *args], stdin=slave,
                              stdout=slave, stderr=subprocess.PIPE, env=env, timeout=timeout,
                              check=False)
    finally:
        os.close(slave)
        os.close(master)
    return proc.returncode, proc.stderr.decode("utf-8", "replace")


@pytest.fixture
def env(tmp_path):
    out = dict(os.environ, TERM="xterm-256color", ISANA_LOG_DIR=str(tmp_path / "logs"),
               ISANA_CONFIG_DIR=str(tmp_path / "cfg"))
    out.pop("ISANA_DEBUG", None)
    return out


def _assert_one_line(rc: int, err: str, needle: str) -> None:
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == 2, (rc, err[-2000:])
    assert len(lines) == 1, err[-2000:]
    assert needle in lines[0] and "Traceback" not in err


@pytest.mark.parametrize("case", sorted(BAD_ARGS))
def test_a_bad_argument_is_one_line_and_exit_2_on_a_terminal(case, env, tmp_path):
    args, needle = BAD_ARGS[case]
    rc, err = _run_on_a_terminal([*args, "--no-speech"], env)
    _assert_one_line(rc, err, needle)
    assert not (tmp_path / "logs").exists() or not any((tmp_path / "logs").iterdir())


@pytest.mark.parametrize("case", ["unknown start", "unknown speech", "unknown destination"])
def test_the_same_argument_is_refused_the_same_way_without_a_terminal(case, env):
    args, needle = BAD_ARGS[case]
    proc = subprocess.run([sys.executable, "-m", "isana", "tui", *args, "--no-speech"],
                          input="", capture_output=True, text=True, env=env, timeout=60,
                          check=False)
    _assert_one_line(proc.returncode, proc.stderr, needle)


def test_a_bag_that_is_not_a_bag_is_refused(env, tmp_path):
    bag = tmp_path / "walk.bag"
    bag.write_bytes(b"#ROSBAG V2.0\n" + b"\x00garbage" * 100)
    rc, err = _run_on_a_terminal(["--source", str(bag), "--no-speech"], env)
    _assert_one_line(rc, err, str(bag))


def test_bad_obstacles_are_refused(env, tmp_path):
    scene = tmp_path / "scene.json"
    scene.write_text('{"obstacles": [{"x": "far"}]}')
    rc, err = _run_on_a_terminal(["--obstacles", str(scene), "--no-speech"], env)
    _assert_one_line(rc, err, str(scene))


def test_a_deeply_nested_settings_file_is_refused(env, tmp_path):
    cfg = tmp_path / "cfg"
    cfg.mkdir()
    (cfg / "settings.json").write_text("[" * 100_000 + "]" * 100_000)
    rc, err = _run_on_a_terminal(["--no-speech"], env)
    _assert_one_line(rc, err, "settings.json")


def test_settings_as_a_link_to_dev_zero_is_refused_at_once(env, tmp_path):
    cfg = tmp_path / "cfg"
    cfg.mkdir()
    (cfg / "settings.json").symlink_to("/dev/zero")
    rc, err = _run_on_a_terminal(["--no-speech"], env, timeout=30)
    _assert_one_line(rc, err, "regular file")


def test_a_settings_link_is_replaced_on_save_never_written_through(tmp_path, monkeypatch):
    from isana_tui.preferences import load_preferences, save_preferences

    target = tmp_path / "elsewhere.json"
    target.write_text(json.dumps({"Units": "feet"}))
    os.chmod(target, 0o644)
    cfg = tmp_path / "cfg"
    cfg.mkdir()
    (cfg / "settings.json").symlink_to(target)
    monkeypatch.setenv("ISANA_CONFIG_DIR", str(cfg))
    assert load_preferences() == {"Units": "feet"}
    assert save_preferences({"Units": "steps", "Trainee": "Dana"}) is None
    assert target.read_text() == json.dumps({"Units": "feet"})
    assert oct(target.stat().st_mode & 0o777) == "0o644"
    saved = cfg / "settings.json"
    assert not saved.is_symlink() and oct(saved.stat().st_mode & 0o777) == "0o600"
    assert load_preferences() == {"Units": "steps", "Trainee": "Dana"}
