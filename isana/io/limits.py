"""Input limits as data, and a JSON loader that enforces them with one clear error.

Every limit lives in :data:`LIMITS` (one frozen dataclass) so tests, docs and readers share the
same figures. The JSON loader refuses what Python's ``json`` would turn into an escape or a
silent garbage value: nesting deeper than the limit (``RecursionError``), integers with more
digits than the limit (Python refuses over 4,300 with a ``ValueError`` from deep inside), numbers
that overflow to ``inf`` (``1e400``) and the non-standard ``NaN``/``Infinity`` constants.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

from isana.errors import InputFileError, IsanaError

__all__ = ["LIMITS", "InputLimits", "check_line", "load_json", "parse_finite_float"]


@dataclass(frozen=True)
class InputLimits:
    """What ISANA accepts from a file before it does any work on it."""

    json_depth_max: int = 64  #: nesting of objects and lists
    json_int_digits_max: int = 30  #: digits of one JSON integer
    json_file_bytes_max: int = 256 * 1024 * 1024  #: a map or settings JSON file
    settings_bytes_max: int = 1024 * 1024  #: settings.json
    text_line_chars_max: int = 1024 * 1024  #: one line of a JSONL/CSV/TUM text file
    text_field_chars_max: int = 4096  #: one CSV field or scalar text token
    text_file_bytes_max: int = 512 * 1024 * 1024  #: a JSONL script, CSV or TUM list
    message_bytes_max: int = 64 * 1024 * 1024  #: one bag message (a 4K depth frame is 16 MB)
    message_count_max: int = 50_000_000  #: messages in one bag
    grid_cells_max: int = 100_000_000  #: cells of one grid (MovingAI map, map level)
    grid_side_max: int = 100_000  #: cells along one side of a grid
    speech_time_max_s: float = 24 * 3600.0  #: a speech script's t, ttl_s


LIMITS = InputLimits()


class _Refused(Exception):
    def __init__(self, why: str) -> None:
        super().__init__(why)
        self.why = why


def _parse_int(text: str, limits: InputLimits) -> int:
    digits = len(text.lstrip("-"))
    if digits > limits.json_int_digits_max:
        raise _Refused(f"an integer of {digits} digits (at most {limits.json_int_digits_max})")
    return int(text)


def _parse_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _Refused(f"the number {text[:40]} is out of range")
    return value


def _parse_constant(text: str) -> float:
    raise _Refused(f"{text} is not a number JSON allows")


def _depth_ok(value: Any, depth_max: int) -> bool:
    stack: list[tuple[Any, int]] = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            children: Any = item.values()
        elif isinstance(item, list):
            children = item
        else:
            continue
        if depth > depth_max:
            return False
        stack.extend((child, depth + 1) for child in children if isinstance(child, (dict, list)))
    return True


def load_json(text: str | bytes, where: str, *, what: str = "JSON",
              error: type[IsanaError] = InputFileError, limits: InputLimits = LIMITS,
              allow_constants: bool = False) -> Any:
    """Parse JSON text; ``error`` naming ``where`` (a file, or ``file:line``) on any refusal.

    ``allow_constants`` lets ``NaN``/``Infinity`` through (Python's json writes them) for a
    caller that checks every number's range itself and names the field.
    """
    try:
        value = json.loads(
            text,
            parse_int=lambda s: _parse_int(s, limits),
            parse_float=_parse_float,
            parse_constant=float if allow_constants else _parse_constant,
        )
    except _Refused as err:
        raise error(f"{where}: {err.why}; expected a valid {what}") from None
    except RecursionError:
        raise error(f"{where}: nested too deeply (over {limits.json_depth_max} levels); "
                    f"expected a valid {what}") from None
    except json.JSONDecodeError as err:
        raise error(f"{where}: not valid JSON ({err.msg} at line {err.lineno} column {err.colno}); "
                    f"expected a valid {what}") from None
    except UnicodeDecodeError:
        raise error(f"{where}: not UTF-8 text; expected a valid {what}") from None
    except ValueError as err:  # int conversion limits and the like
        raise error(f"{where}: {err}; expected a valid {what}") from None
    if not _depth_ok(value, limits.json_depth_max):
        raise error(f"{where}: nested too deeply (over {limits.json_depth_max} levels); "
                    f"expected a valid {what}")
    return value


def check_line(line: str, where: str, *, error: type[IsanaError] = InputFileError,
               limits: InputLimits = LIMITS) -> str:
    """``line`` when it is within the line-length limit; else ``error`` naming ``where``."""
    if len(line) > limits.text_line_chars_max:
        raise error(f"{where}: a line of {len(line):,} characters "
                    f"(at most {limits.text_line_chars_max:,}); is this the right file?")
    return line


def parse_finite_float(text: str, where: str, what: str, *, low: float = -math.inf,
                       high: float = math.inf, error: type[IsanaError] = InputFileError) -> float:
    """A finite float in ``[low, high]`` from text; ``error`` naming where, what and the range."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise error(f"{where}: {what} {str(text)[:40]!r} is not a number") from None
    if not math.isfinite(value) or not low <= value <= high:
        raise error(f"{where}: {what} {str(text)[:40]} is out of range "
                    f"(expected {low:g} to {high:g})")
    return value
