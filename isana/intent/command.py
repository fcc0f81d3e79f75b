"""Intent → engine :class:`~isana.types.Command`: the one conversion typed and spoken input share."""

from __future__ import annotations

import dataclasses
from typing import Any, Literal

from isana.intent.parse import Intent
from isana.types import Command

__all__ = ["intent_command"]

_COMMAND_FIELDS = frozenset(f.name for f in dataclasses.fields(Command))


def intent_command(
    intent: Intent,
    *,
    source: Literal["key", "voice", "script", "text"] = "voice",
    stamp_ns: int = 0,
    text: str | None = None,
    confirm_first: bool = False,
) -> Command:
    """The command for ``intent``; ``confirm_first`` asks the navigator to confirm the destination.

    Typed text is never a mishearing (``confirm_first`` False); the voice path passes the
    recognizer's decision (:func:`isana.hmi.asr.voice_command`).
    """
    extra: dict[str, Any] = {}
    if "confirm_first" in _COMMAND_FIELDS:  # the field lands with the engine's Action enum
        extra["confirm_first"] = bool(confirm_first and intent.action == "navigate")
    return Command(intent.action, source=source, stamp_ns=stamp_ns,  # type: ignore[arg-type]
                   destination=intent.destination, text=text, **extra)
