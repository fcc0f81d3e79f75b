"""The speech-timing policy's ranks: which message is worth more, and what may cut what.

docs/SPEECH.md ("Timing policy") states the rules; the queue (``speech_queue.py``) applies them.
Within one priority the next action ("Turn to 3 o'clock, then walk 5 steps.") comes before an
overview; the user's own answers and confirmations rank above all unsolicited talk except
warnings; a place callout ("passing room 104") never cuts anything, it waits or expires.
"""

from __future__ import annotations

from isana.types import Announcement, Priority

__all__ = ["ANSWER_KEYS", "cuts", "estimate_duration_s", "is_requested", "rank", "start_order"]

#: keys the engine gives its replies to the user's keys and questions (where am I, what is
#: around, how far, help, the destination list, a selection, a setting changed): an offer with
#: one of them is an answer even when the caller does not say ``requested``.
ANSWER_KEYS = frozenset({"where", "around", "how_far", "help", "help_voice", "list", "select",
                         "settings", "repeat", "confirm"})

_RANK_CRITICAL = 60
_RANK_WARNING = 50
_RANK_ANSWER = 40
_RANK_ACTION = 30
_RANK_GUIDANCE = 20
_RANK_LOCATION = 10
_RANK_INFO = 0


def is_requested(announcement: Announcement, requested: bool = False) -> bool:
    """Whether a message answers the user (the flag, the announcement's own, or an answer key)."""
    return requested or announcement.requested or (announcement.key in ANSWER_KEYS)


def rank(priority: Priority, *, requested: bool, kind: str) -> int:
    """The value of a message: a higher rank starts first and may cut a lower one."""
    if priority == Priority.CRITICAL:
        return _RANK_CRITICAL
    if priority == Priority.WARNING:
        return _RANK_WARNING
    if requested:
        return _RANK_ANSWER
    if priority == Priority.GUIDANCE:
        return _RANK_ACTION if kind == "action" else _RANK_GUIDANCE
    if priority == Priority.LOCATION:
        return _RANK_LOCATION
    return _RANK_INFO


def cuts(new_rank: int, new_priority: Priority, new_requested: bool, current_rank: int) -> bool:
    """Whether a new message interrupts the one being spoken.

    Only a higher rank cuts; an unsolicited place callout (location) never cuts anything.
    """
    if new_rank <= current_rank:
        return False
    return not (new_priority == Priority.LOCATION and not new_requested)


def start_order(rank_: int, seq: int, requested: bool, kind: str) -> tuple[int, int]:
    """Sort key of waiting messages (the largest starts): best rank first; within a rank first
    in, first out, except that the user's newest question is answered first."""
    newest_first = requested and kind != "confirm"
    return (rank_, seq if newest_first else -seq)


def estimate_duration_s(text: str, words_per_minute: float = 170.0, lead_s: float = 0.4) -> float:
    """Seconds a voice takes for ``text``: ``lead_s`` plus 60/wpm per whitespace-separated word.

    The ``silent`` backend's deterministic model (CONTRACT.md ``isana speak``); the guide's
    lead distances use it too.
    """
    if words_per_minute <= 0:
        raise ValueError(f"words_per_minute must be positive, got {words_per_minute}")
    return lead_s + len(text.split()) * 60.0 / words_per_minute
