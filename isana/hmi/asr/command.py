"""Recognition → engine command: the voice path's one conversion (the app and plain mode call it)."""

from __future__ import annotations

from isana.hmi.asr.base import Recognition
from isana.intent.command import intent_command
from isana.types import Command

__all__ = ["voice_command"]


def voice_command(recognition: Recognition, stamp_ns: int = 0) -> Command | None:
    """The command a recognized utterance asks for, or ``None`` when it was rejected.

    A destination the recognizer could have misheard carries ``confirm_first=True``: the
    navigator says "Room 409. Say yes or press Enter." and waits for "yes" / Enter or "no" / Escape.
    """
    if recognition.intent is None:
        return None
    return intent_command(recognition.intent, source="voice", stamp_ns=stamp_ns,
                          text=recognition.text or None, confirm_first=recognition.confirm_first)
