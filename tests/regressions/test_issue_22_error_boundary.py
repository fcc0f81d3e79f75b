"""Issue 22: one error boundary for every entry point: known errors one line + exit 2, unknown ones
one line + exit 1 (traceback only under ISANA_DEBUG=1), third-party warnings folded into the line."""

from __future__ import annotations

import warnings

import pytest

from isana.errors import InputFileError
from tests.hardening._cli import assert_bad_input, run_cli


def _patch_track(monkeypatch: pytest.MonkeyPatch, body: object) -> None:
    import isana.commands.track as track_cmd

    monkeypatch.setattr(track_cmd, "run", body)


def test_a_library_warning_before_a_refusal_is_said_in_the_same_one_line(
        monkeypatch: pytest.MonkeyPatch) -> None:
    def run(args: object) -> int:
        warnings.warn("Mean of empty slice", RuntimeWarning, stacklevel=1)
        warnings.warn("Mean of empty slice", RuntimeWarning, stacklevel=1)
        raise InputFileError("x.jsonl:3: bad detection")

    _patch_track(monkeypatch, run)
    line = assert_bad_input(run_cli("track", "-"), "x.jsonl:3")
    assert line.endswith("(warnings: RuntimeWarning: Mean of empty slice)")


def test_a_library_warning_on_success_is_one_line_on_stderr(monkeypatch: pytest.MonkeyPatch) -> None:
    def run(args: object) -> int:
        warnings.warn("divide by zero encountered\nin log", RuntimeWarning, stacklevel=1)
        return 0

    _patch_track(monkeypatch, run)
    result = run_cli("track", "-")
    assert result.code == 0
    assert result.stderr_lines == ["isana: warning: RuntimeWarning: divide by zero encountered in log"]


@pytest.mark.parametrize("error", [RecursionError("maximum recursion depth exceeded"),
                                   OverflowError("cannot convert float infinity to integer"),
                                   AttributeError("'NoneType' object has no attribute 'msgtype'")])
def test_an_unknown_error_is_one_line_and_exit_1_with_the_traceback_only_when_debugging(
        monkeypatch: pytest.MonkeyPatch, error: Exception) -> None:
    def run(args: object) -> int:
        raise error

    _patch_track(monkeypatch, run)
    monkeypatch.delenv("ISANA_DEBUG", raising=False)
    result = run_cli("track", "-")
    assert result.code == 1
    assert len(result.stderr_lines) == 1 and "Traceback" not in result.stderr
    assert result.stderr_lines[0].startswith("isana: internal error: " + type(error).__name__)
    assert "ISANA_DEBUG=1" in result.stderr_lines[0]
    monkeypatch.setenv("ISANA_DEBUG", "1")
    debug = run_cli("track", "-")
    assert debug.code == 1 and "Traceback" in debug.stderr
