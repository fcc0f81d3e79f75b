"""Bad speech scripts for ``isana speak``: exit 2 and one line naming the file and the line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.hardening._cli import assert_bad_input, run_cli
from tests.hardening.conftest import JUNK

OK = '{"t": 0, "text": "Turn left", "priority": "guidance"}\n'

CASES: dict[str, tuple[str | bytes, str]] = {
    "binary junk": (JUNK, "not UTF-8"),
    "UTF-16": (OK.encode("utf-16"), "not UTF-8"),
    "not JSON": ("t=0 text=hello\n", ":1: not valid JSON"),
    "no text": ('{"t": 0, "priority": "info"}\n', ":1: 'text' must be a non-empty string"),
    "empty text": ('{"t": 0, "text": "", "priority": "info"}\n', "'text' must be a non-empty string"),
    "text is a number": ('{"t": 0, "text": 5, "priority": "info"}\n', "'text' must be a non-empty string"),
    "unknown priority": ('{"t": 0, "text": "hi", "priority": "urgent"}\n', "unknown priority 'urgent'"),
    "NaN time": ('{"t": NaN, "text": "hi", "priority": "info"}\n', "'t' must be seconds"),
    "1e400 time (issue 22)": ('{"t": 1e400, "text": "hi", "priority": "info"}\n', ":1: the number 1e400"),
    "a 5000-digit time (issue 22)": ('{"t": ' + "9" * 5000 + ', "text": "hi", "priority": "info"}\n',
                                     "5000 digits"),
    "deeply nested (issue 22)": ('{"t": 0, "text": "hi", "priority": "info", "key": '
                                 + "[" * 50000 + "]" * 50000 + "}\n", "nested too deeply"),
    "t = 1e9 (issue 22)": ('{"t": 1e9, "text": "hi", "priority": "info"}\n', "at most 86400"),
    "ttl = 1e300": ('{"t": 0, "text": "hi", "priority": "info", "ttl_s": 1e300}\n', "'ttl_s' must be"),
    "negative time": ('{"t": -1, "text": "hi", "priority": "info"}\n', "'t' must be seconds"),
    "minus infinite ttl": ('{"t": 0, "text": "hi", "priority": "info", "ttl_s": -Infinity}\n',
                           "'ttl_s' must be seconds"),
    "key is a list": ('{"t": 0, "text": "hi", "priority": "info", "key": [1]}\n', "'key' must be a string"),
    "second line cut off": (OK + '{"t": 1, "text": "Tu', ":2: not valid JSON"),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_bad_speech_script_is_refused_in_one_line(case: str, tmp_path: Path) -> None:
    content, match = CASES[case]
    p = tmp_path / "script.jsonl"
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    line = assert_bad_input(run_cli("speak", "--script", p, "--backend", "silent", "--json"), p.name)
    import re

    assert re.search(match, line), line


def test_a_very_long_utterance_is_spoken_on_the_simulated_clock_without_hanging(tmp_path: Path) -> None:
    p = tmp_path / "script.jsonl"
    p.write_text(json.dumps({"t": 0, "text": "word " * 50000, "priority": "info"}) + "\n", encoding="utf-8")
    result = run_cli("speak", "--script", p, "--backend", "silent", "--json", timeout_s=20)
    assert result.code == 0, result.stderr
    (rec,) = [json.loads(line) for line in result.stdout.splitlines()]
    assert rec["end"] == "finished" and rec["end_t"] > 50000 * 60 / 170


def test_an_unknown_backend_is_refused_in_one_line(tmp_path: Path) -> None:
    p = tmp_path / "script.jsonl"
    p.write_text(OK, encoding="utf-8")
    assert_bad_input(run_cli("speak", "--script", p, "--backend", "morse"), match="invalid choice")


@pytest.mark.parametrize("device", ["/dev/zero", "fifo"])
def test_a_device_or_fifo_as_a_script_is_refused_without_hanging(device: str, tmp_path: Path) -> None:
    import os

    p = tmp_path / "script.jsonl"
    if device == "fifo":
        os.mkfifo(p)
    else:
        p.symlink_to(device)
    assert_bad_input(run_cli("speak", "--script", p, timeout_s=10), p.name, match="not a file")


def test_the_text_backend_does_not_wait_for_late_script_lines(tmp_path: Path) -> None:
    """Issue 22: ``speak --backend text`` with a late ``t`` slept until then (t=1e9: decades)."""
    p = tmp_path / "script.jsonl"
    p.write_text(OK + '{"t": 80000, "text": "Much later", "priority": "info"}\n', encoding="utf-8")
    result = run_cli("speak", "--script", p, "--backend", "text", "--json", timeout_s=20)
    assert result.code == 0, result.stderr
    recs = [json.loads(line) for line in result.stdout.splitlines()]
    assert [r["end"] for r in recs] == ["finished", "finished"] and recs[1]["start_t"] == 80000
