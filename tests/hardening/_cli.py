"""Run ``isana`` in-process with captured streams and a wall-clock limit, and judge the outcome."""

from __future__ import annotations

import contextlib
import io
import signal
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from isana.cli import main

__all__ = ["CliResult", "Hung", "assert_bad_input", "assert_clean", "run_cli", "time_limit"]


class Hung(AssertionError):
    """The command did not finish within its time limit."""


@dataclass(frozen=True)
class CliResult:
    """What a command did: exit status and its two streams."""

    argv: tuple[str, ...]
    code: int
    stdout: str
    stderr: str

    @property
    def stderr_lines(self) -> list[str]:
        """The non-blank lines written on stderr."""
        return [line for line in self.stderr.splitlines() if line.strip()]


@contextlib.contextmanager
def time_limit(seconds: float, what: str) -> Iterator[None]:
    """Raise :class:`Hung` when the block runs longer than ``seconds`` (SIGALRM, main thread)."""

    def _alarm(signum: int, frame: object) -> None:
        raise Hung(f"{what}: still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def run_cli(*argv: str | Path, timeout_s: float = 30.0) -> CliResult:
    """``isana ARGV`` through :func:`isana.cli.main` with stdout and stderr captured."""
    args = tuple(str(a) for a in argv)
    out, err = io.StringIO(), io.StringIO()
    with time_limit(timeout_s, "isana " + " ".join(args)), \
            contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(args))
    return CliResult(args, code, out.getvalue(), err.getvalue())


def assert_clean(result: CliResult) -> None:
    """No traceback and no internal error, whatever the exit status."""
    assert "Traceback" not in result.stderr, result.stderr
    assert "internal error" not in result.stderr, result.stderr
    assert result.code in (0, 2), (result.code, result.stderr)


def assert_bad_input(result: CliResult, *mentions: str | Path, match: str | None = None) -> str:
    """Exit 2 with exactly one clear stderr line naming each of ``mentions``; returns that line."""
    assert "Traceback" not in result.stderr, result.stderr
    assert result.code == 2, (result.code, result.stdout[-400:], result.stderr)
    lines = result.stderr_lines
    assert len(lines) == 1, f"expected one line on stderr, got {len(lines)}:\n{result.stderr}"
    line = lines[0]
    assert line.startswith("isana"), line
    assert "internal error" not in line, line
    for mention in mentions:
        assert str(Path(mention).name if isinstance(mention, Path) else mention) in line, (mention, line)
    if match is not None:
        import re

        assert re.search(match, line), (match, line)
    return line
