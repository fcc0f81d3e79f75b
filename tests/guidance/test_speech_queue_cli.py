"""``isana speak --script``: the contract's semantics, run as a user would."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

WORD_S = 60 / 170


def write_script(tmp_path: Path, lines: list[dict]) -> Path:
    path = tmp_path / "script.jsonl"
    path.write_text("".join(json.dumps(line) + "\n" for line in lines), encoding="utf-8")
    return path


def speak(isana_cli, path: Path, *extra: str) -> list[dict]:
    done = isana_cli("speak", "--script", str(path), "--json", *extra)
    assert done.returncode == 0, done.stderr
    return [json.loads(line) for line in done.stdout.splitlines()]


def test_speak_reports_each_line_in_script_order_with_contract_fields(isana_cli, tmp_path) -> None:
    path = write_script(tmp_path, [
        {"t": 0, "text": "Walk forward ten steps to the door", "priority": "guidance", "key": "dist"},
        {"t": 0.5, "text": "You are in the lobby", "priority": "location", "key": "place"},
        {"t": 1.0, "text": "Stop obstacle ahead", "priority": "critical"},
        {"t": 1.1, "text": "Eight steps to the door", "priority": "guidance", "key": "dist"},
        {"t": 1.2, "text": "Six steps to the door", "priority": "guidance", "key": "dist"},
        {"t": 1.3, "text": "Battery low", "priority": "info", "ttl_s": 1.0},
    ])
    out = speak(isana_cli, path)
    ends = [o["end"] for o in out]
    assert ends == ["interrupted", "finished", "finished", "replaced", "finished", "expired"]
    for o in out:
        assert {"text", "priority", "queued_t", "start_t", "end_t", "end"} <= set(o)
    walk, lobby, stop, eight, six, battery = out
    assert walk["end_t"] == pytest.approx(1.0)
    assert stop["start_t"] == pytest.approx(1.0)
    assert stop["end_t"] == pytest.approx(1.0 + 0.4 + 3 * WORD_S, abs=1e-5)
    assert six["start_t"] == pytest.approx(stop["end_t"], abs=1e-5)  # guidance before location
    assert lobby["start_t"] == pytest.approx(six["end_t"], abs=1e-5)
    assert lobby["end_t"] == pytest.approx(lobby["start_t"] + 0.4 + 5 * WORD_S, abs=1e-5)
    assert eight["start_t"] is None and eight["end_t"] is None
    assert battery["start_t"] is None and battery["queued_t"] == pytest.approx(1.3)


def test_script_lines_out_of_time_order_are_reported_in_script_order(isana_cli, tmp_path) -> None:
    path = write_script(tmp_path, [
        {"t": 5.0, "text": "later", "priority": "info"},
        {"t": 0.0, "text": "first of all", "priority": "info"},
    ])
    later, first = speak(isana_cli, path)
    assert (later["text"], first["text"]) == ("later", "first of all")
    assert first["end_t"] == pytest.approx(0.4 + 3 * WORD_S, abs=1e-5)
    assert later["start_t"] == pytest.approx(5.0)


def test_a_plain_script_never_drops_but_verbosity_and_rate_limits_do(isana_cli, tmp_path) -> None:
    lines = [
        {"t": 0, "text": "You are in the lobby", "priority": "location", "key": "place"},
        {"t": 5, "text": "You are in the hallway", "priority": "location", "key": "place"},
        {"t": 6, "text": "Obstacle ahead", "priority": "warning"},
    ]
    path = write_script(tmp_path, lines)
    assert "dropped" not in {o["end"] for o in speak(isana_cli, path)}
    terse = speak(isana_cli, path, "--verbosity", "0")
    assert [o["end"] for o in terse] == ["dropped", "dropped", "finished"]
    limited = speak(isana_cli, path, "--rate-limit", "place=10")
    assert [o["end"] for o in limited] == ["finished", "dropped", "finished"]


def test_the_text_backend_keeps_stdout_for_json_and_writes_lines_to_stderr(isana_cli, tmp_path) -> None:
    path = write_script(tmp_path, [{"t": 0, "text": "Turn left", "priority": "guidance"},
                                   {"t": 0.05, "text": "Stop", "priority": "critical"}])
    done = isana_cli("speak", "--script", str(path), "--backend", "text", "--json")
    assert done.returncode == 0, done.stderr
    out = [json.loads(line) for line in done.stdout.splitlines()]
    assert [o["end"] for o in out] == ["finished", "finished"]
    assert done.stderr.splitlines() == ["Turn left", "Stop"]


def test_without_json_speak_prints_a_readable_table(isana_cli, tmp_path) -> None:
    path = write_script(tmp_path, [{"t": 0, "text": "Turn left", "priority": "guidance"}])
    done = isana_cli("speak", "--script", str(path))
    assert done.returncode == 0
    assert "finished" in done.stdout and "Turn left" in done.stdout


@pytest.mark.parametrize(("line", "message"), [
    ({"t": 0, "text": "x", "priority": "urgent"}, r"script.jsonl:1: unknown priority 'urgent'"),
    ({"t": -1, "text": "x", "priority": "info"}, r"script.jsonl:1: 't' must be seconds (>= 0|from 0)"),
    ({"t": 0, "text": "", "priority": "info"}, r"script.jsonl:1: 'text' must be a non-empty string"),
    ({"t": 0, "text": "x", "priority": "info", "ttl_s": "soon"}, r"'ttl_s' must be seconds (>= 0|from 0)"),
    ({"t": 0, "text": "x"}, r"'priority' must be one of critical, warning"),
])
def test_a_bad_script_line_exits_2_naming_the_file_and_line(isana_cli, tmp_path, line, message) -> None:
    path = write_script(tmp_path, [line])
    done = isana_cli("speak", "--script", str(path), "--json")
    assert done.returncode == 2
    assert done.stdout == ""
    assert re.search(message, done.stderr), done.stderr
    assert len(done.stderr.splitlines()) == 1


def test_a_missing_script_and_a_bad_rate_limit_exit_2(isana_cli, tmp_path) -> None:
    done = isana_cli("speak", "--script", str(tmp_path / "none.jsonl"), "--json")
    assert done.returncode == 2 and "none.jsonl: no such speech script" in done.stderr
    path = write_script(tmp_path, [{"t": 0, "text": "x", "priority": "info"}])
    done = isana_cli("speak", "--script", str(path), "--rate-limit", "place", "--json")
    assert done.returncode == 2 and "expected KEY=SECONDS" in done.stderr
