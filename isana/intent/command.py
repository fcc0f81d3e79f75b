"""Intent → engine :class:`~isana.types.Command`: the one conversion typed and spoken input share."""

from __future__ import annotations

from typing import Literal

from isana.intent.parse import Intent
from isana.types import Action, Command

__all__ = ["intent_command"]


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
    recognizer's decision (:func:`isana.hmi.asr.voice_command`). Only a navigation is confirmed.
    """
    return Command(Action(intent.action), source=source, stamp_ns=stamp_ns, destination=intent.destination,
                   text=text, confirm_first=bool(confirm_first and intent.action == Action.NAVIGATE))
