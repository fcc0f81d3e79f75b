"""The speech-timing policy's ranks: which message is worth more, and what may cut what.

docs/SPEECH.md ("Timing policy") states the rules; the queue (``speech_queue.py``) applies them.
Within one priority the next action ("Turn to 3 o'clock, then walk 5 steps.") comes before an
overview; the user's own answers and confirmations rank above all unsolicited talk except
warnings; a place callout ("passing room 104") never cuts anything, it waits or expires.
"""

from __future__ import annotations

from isana.types import Announcement, Priority

__all__ = ["ANSWER_KEYS", "ANSWER_WAIT_S", "answer_waits", "confirm_cuts", "cuts", "estimate_duration_s",
           "is_requested", "rank", "said_again_after", "start_order"]

#: keys the engine gives its replies to the user's keys and questions (where am I, what is
#: around, how far, help, the destination list, a selection, a setting changed): an offer with
#: one of them is an answer even when the caller does not say ``requested``.
ANSWER_KEYS = frozenset({"where", "around", "how_far", "help", "help_voice", "list", "select",
                         "settings", "repeat", "confirm"})

#: an answer waits for the utterance in progress only when that ends within this many seconds
ANSWER_WAIT_S = 1.0

_RANK_CRITICAL = 60
_RANK_ANSWER = 55
_RANK_WARNING = 50
_RANK_CONFIRM = 40
_RANK_ACTION = 30
_RANK_GUIDANCE = 20
_RANK_LOCATION = 10
_RANK_INFO = 0


def is_requested(announcement: Announcement, requested: bool = False) -> bool:
    """Whether a message answers the user (the flag, the announcement's own, or an answer key)."""
    return requested or announcement.requested or (announcement.key in ANSWER_KEYS)


def rank(priority: Priority, *, requested: bool, kind: str) -> int:
    """The value of a message: a higher rank starts first and may cut a lower one.

    The answer to the user's own question ranks above warnings (it starts within
    :data:`ANSWER_WAIT_S`; only a critical alert cuts or delays it); the word for the user's own
    action (``kind="confirm"``, a blocked step) ranks above unsolicited guidance."""
    if priority == Priority.CRITICAL:
        return _RANK_CRITICAL
    if requested and kind != "confirm":
        return _RANK_ANSWER
    if priority == Priority.WARNING:
        return _RANK_WARNING
    if requested:
        return _RANK_CONFIRM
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


def answer_waits(new_rank: int, current_rank: int, current_left_s: float) -> bool:
    """Whether an answer that outranks the utterance in progress lets it end first: only when
    it ends within :data:`ANSWER_WAIT_S` (a warning or an instruction is then heard whole and
    the answer still starts within a second of the key)."""
    return new_rank == _RANK_ANSWER and new_rank > current_rank and current_left_s <= ANSWER_WAIT_S


def confirm_cuts(current_rank: int, current_again: bool, current_left_s: float) -> bool:
    """Whether the word for the user's own action (a blocked step: "Wall. Door at 2 o'clock")
    cuts the answer being said: when that would hold it back more than :data:`ANSWER_WAIT_S`.
    The answer is said again, whole, after the word; that repeat is not cut again (a trainee
    pressing into a wall every second never starves an answer)."""
    return current_rank == _RANK_ANSWER and not current_again and current_left_s > ANSWER_WAIT_S


def said_again_after(kind: str, priority: Priority, requested: bool, cut_by_rank: int) -> bool:
    """Whether a message cut in the middle is said again, whole, after what cut it: the next
    action always; a warning when the user's own question cut it (it is still true); the answer
    to the user's question when a critical alert cut it (the question still stands)."""
    if kind == "action":
        return True
    if requested and kind != "confirm":
        return cut_by_rank == _RANK_CRITICAL
    return priority == Priority.WARNING and cut_by_rank == _RANK_ANSWER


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
