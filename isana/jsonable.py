"""Plain JSON for files and output: numpy values converted, floats rounded, NaN refused.

The one serializer for session logs (``isana.io.log``) and the commands' JSON output.
"""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = ["dump_json", "to_jsonable"]


def to_jsonable(value: Any, digits: int = 6) -> Any:
    """Plain JSON values: numpy scalars and arrays converted, floats rounded, NaN refused."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"non-finite number {value!r} cannot be written as JSON")
        rounded = round(value, digits)
        return 0.0 if rounded == 0 else rounded
    if isinstance(value, dict):
        return {str(k): to_jsonable(v, digits) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v, digits) for v in value]
    tolist = getattr(value, "tolist", None)
    if tolist is not None:  # numpy scalar or array
        return to_jsonable(tolist(), digits)
    if hasattr(value, "__float__"):
        return to_jsonable(float(value), digits)
    raise TypeError(f"cannot write {type(value).__name__} as JSON")


def dump_json(value: Any, digits: int = 6) -> str:
    """One compact JSON line."""
    return json.dumps(to_jsonable(value, digits), separators=(",", ":"), allow_nan=False)
