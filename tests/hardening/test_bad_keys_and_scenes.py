"""Bad key files and obstacle scenes for ``isana sim``: exit 2 and one line, before any walking."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.hardening._cli import assert_bad_input, run_cli
from tests.hardening.conftest import JUNK

KEYS: dict[str, tuple[str | bytes, str]] = {
    "binary junk": (JUNK, "not UTF-8"),
    "unknown key name": ('{"t": 0, "key": "banana"}\n', ":1: unknown key 'banana'"),
    "key is a number": ('{"t": 0, "key": 5}\n', ":1: 'key' must be a key name"),
    "NaN time": ('{"t": NaN, "key": "up"}\n', ":1: 't' must be a non-negative number"),
    "negative time": ('{"t": -2, "key": "up"}\n', ":1: 't' must be a non-negative number"),
    "time as text": ('{"t": "soon", "key": "up"}\n', ":1: 't' must be a non-negative number"),
    "time going backwards": ('{"t": 2, "key": "up"}\n{"t": 1, "key": "up"}\n', ":2: times must not go back"),
    "a list, not objects": ('["up", "up"]\n', ":1: expected a JSON object"),
}

SCENES: dict[str, tuple[str | bytes, str]] = {
    "empty file": ("", "scene"),
    "binary junk": (JUNK, "scene|UTF-8|JSON"),
    "a JSON number": ("5", "expected a JSON object"),
    "an unknown key (a typo)": ('{"obstacle": []}', "unknown key"),
    "a person whose path is one number": ('{"schema": 1, "obstacles": [{"kind": "person", "path": [[1]]}]}',
                                           "path|obstacle"),
    "a chair at NaN": ('{"schema": 1, "obstacles": [{"kind": "chair", "level": 1, "at": [NaN, 1]}]}',
                       "finite|NaN|nan|at"),
}


def _write(tmp_path: Path, name: str, content: str | bytes) -> Path:
    p = tmp_path / name
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    return p


@pytest.mark.parametrize("case", KEYS, ids=list(KEYS))
def test_a_bad_key_file_is_refused_in_one_line(case: str, tmp_path: Path) -> None:
    content, match = KEYS[case]
    keys = _write(tmp_path, "keys.jsonl", content)
    log = tmp_path / "log.jsonl"
    assert_bad_input(run_cli("sim", "--from", "Lobby", "--to", "101", "--keys", keys, "--headless",
                             "--log", log), keys.name, match=match)


@pytest.mark.parametrize("case", SCENES, ids=list(SCENES))
def test_a_bad_scene_file_is_refused_in_one_line(case: str, tmp_path: Path) -> None:
    content, match = SCENES[case]
    scene = _write(tmp_path, "scene.json", content)
    assert_bad_input(run_cli("sim", "--from", "Lobby", "--to", "101", "--obstacles", scene, "--headless",
                             "--log", tmp_path / "log.jsonl"), scene.name, match=f"(?i){match}")


@pytest.mark.parametrize(("args", "match"), [
    (("--from", "Narnia", "--to", "101"), "Narnia"),
    (("--from", "Lobby", "--to", "101", "--speed", "0"), "--speed"),
    (("--from", "Lobby", "--to", "101", "--speed", "fast"), "--speed"),
    (("--from", "Lobby", "--to", "101", "--speed", "nan"), "--speed"),
])
def test_a_bad_sim_flag_is_refused_in_one_line(args: tuple[str, ...], match: str, tmp_path: Path) -> None:
    assert_bad_input(run_cli("sim", *args, "--headless", "--log", tmp_path / "log.jsonl"), match=match)


@pytest.mark.parametrize(("bomb", "match"), [("9" * 5000, "5000 digits"),
                                             ("[" * 50000 + "]" * 50000, "nested too deeply"),
                                             ("1e400", "out of range")])
def test_a_number_or_nesting_bomb_in_a_scene_is_refused_in_one_line(bomb: str, match: str,
                                                                    tmp_path: Path) -> None:
    """Issue 22 (found by the per-kind fuzz): ValueError / RecursionError escaped as exit 1."""
    scene = tmp_path / "scene.json"
    scene.write_text('{"schema": 1, "obstacles": [{"kind": "chair", "level": 1, "at": [' + bomb + ", 1]}]}")
    assert_bad_input(run_cli("sim", "--from", "Lobby", "--to", "101", "--obstacles", scene, "--headless",
                             "--log", tmp_path / "l.jsonl"), "scene.json", match=match)


@pytest.mark.parametrize("value", ["1.5", "-0.1", "nan"])
def test_a_bad_voice_confidence_bar_for_the_trainer_is_refused_in_one_line(value: str) -> None:
    assert_bad_input(run_cli("tui", "--plain", "--no-log", "--min-confidence", value),
                     match="--min-confidence")
