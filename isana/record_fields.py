"""Readers for the fields of a session-log record: each returns the value with its type or
raises :class:`~isana.errors.LogError` naming the record type and the field (used by
:mod:`isana.records`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from isana.errors import LogError

__all__ = ["field_value", "integer", "item_object", "items", "number", "omit_none", "opt_integer",
           "opt_number", "opt_string", "stamp", "string"]


def field_value(d: Mapping[str, Any], rtype: str, name: str, kinds: tuple[type, ...], what: str,
         *, optional: bool = False) -> Any:
    if name not in d:
        if optional:
            return None
        raise LogError(f"{rtype} record: field '{name}' is missing")
    value = d[name]
    if value is None and optional:
        return None
    if (isinstance(value, bool) and bool not in kinds) or not isinstance(value, kinds):
        raise LogError(f"{rtype} record: field '{name}' must be {what}, got {value!r}")
    return value


def number(d: Mapping[str, Any], rtype: str, name: str) -> float:
    value = float(field_value(d, rtype, name, (int, float), "a number"))
    if not math.isfinite(value):
        raise LogError(f"{rtype} record: field '{name}' must be a finite number, got {value!r}")
    return value


def opt_number(d: Mapping[str, Any], rtype: str, name: str) -> float | None:
    value = field_value(d, rtype, name, (int, float), "a number or null", optional=True)
    return None if value is None else float(value)


def integer(d: Mapping[str, Any], rtype: str, name: str) -> int:
    return int(field_value(d, rtype, name, (int,), "an integer"))


def opt_integer(d: Mapping[str, Any], rtype: str, name: str) -> int | None:
    value = field_value(d, rtype, name, (int,), "an integer or null", optional=True)
    return None if value is None else int(value)


def string(d: Mapping[str, Any], rtype: str, name: str) -> str:
    return str(field_value(d, rtype, name, (str,), "a string"))


def opt_string(d: Mapping[str, Any], rtype: str, name: str) -> str | None:
    value = field_value(d, rtype, name, (str,), "a string or null", optional=True)
    return None if value is None else str(value)


def items(d: Mapping[str, Any], rtype: str, name: str) -> list[Any]:
    return list(field_value(d, rtype, name, (list,), "a list"))


def item_object(item: Any, rtype: str, name: str) -> Mapping[str, Any]:
    if not isinstance(item, Mapping):
        raise LogError(f"{rtype} record: every item of '{name}' must be an object, got {item!r}")
    return item


def stamp(d: Mapping[str, Any], rtype: str) -> float:
    return number(d, rtype, "t")


def omit_none(**values: Any) -> dict[str, Any]:
    return {k: v for k, v in values.items() if v is not None}
