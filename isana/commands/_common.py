"""Small helpers shared by command modules (standard library only)."""

from __future__ import annotations

import math
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from isana.errors import InputFileError, UsageError
from isana.jsonable import dump_json, to_jsonable

__all__ = [
    "dump_json",
    "existing_file",
    "parse_float_list",
    "parse_int_list",
    "print_json",
    "read_jsonl",
    "to_jsonable",
]


def print_json(value: Any, digits: int = 6) -> None:
    """Print one JSON line on stdout and flush it."""
    sys.stdout.write(dump_json(value, digits) + "\n")
    sys.stdout.flush()


def existing_file(path: str | Path, what: str = "file") -> Path:
    """The path, or UsageError naming it when it does not exist or is not a file."""
    p = Path(path)
    if not p.exists():
        raise UsageError(f"{p}: no such {what}; check the path")
    if not p.is_file():
        kind = "a folder" if p.is_dir() else "a device, pipe or socket"
        raise UsageError(f"{p}: is not a file but {kind} (expected a {what})")
    return p


def read_jsonl(path: str | Path, what: str = "JSON-lines file") -> Iterator[tuple[int, dict[str, Any]]]:
    """(line number, object) for each non-blank line; InputFileError names the bad line.

    Each line goes through :func:`isana.io.limits.load_json` (no deep nesting, huge integers,
    ``1e400`` or ``NaN``) and may be at most ``LIMITS.text_line_chars_max`` characters long.
    """
    from isana.io.limits import LIMITS, load_json

    p = existing_file(path, what)
    limit = LIMITS.text_line_chars_max
    try:
        with p.open("r", encoding="utf-8") as fh:
            lineno = 0
            while line := fh.readline(limit + 1):
                lineno += 1
                if len(line) > limit and not line.endswith("\n"):
                    raise InputFileError(f"{p}:{lineno}: a line of more than {limit:,} characters; "
                                         f"expected a {what}")
                if not line.strip():
                    continue
                obj = load_json(line, f"{p}:{lineno}", what=f"JSON object (one per line of a {what})",
                                allow_constants=True)  # NaN: each reader names the bad field
                if not isinstance(obj, dict):
                    raise InputFileError(
                        f"{p}:{lineno}: expected a JSON object, found {type(obj).__name__}"
                    )
                yield lineno, obj
    except UnicodeDecodeError:
        raise InputFileError(f"{p}: not UTF-8 text; expected a {what}") from None


def parse_float_list(text: str, n: int | None = None, what: str = "value") -> list[float]:
    """``"1.5,2"`` -> [1.5, 2.0]; UsageError when malformed or of the wrong length."""
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise UsageError(f"{what} {text!r}: expected comma-separated numbers") from None
    if n is not None and len(values) != n:
        raise UsageError(f"{what} {text!r}: expected {n} comma-separated numbers")
    if not all(math.isfinite(v) for v in values):
        raise UsageError(f"{what} {text!r}: numbers must be finite")
    return values


def parse_int_list(text: str, what: str = "value") -> list[int]:
    """``"1,6"`` -> [1, 6]; UsageError when malformed."""
    try:
        return [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise UsageError(f"{what} {text!r}: expected comma-separated whole numbers") from None
