"""The record of one offered utterance and its end states (split from ``speech_queue.py``).

Every utterance the queue is offered ends in exactly one of :data:`END_STATES`; its
:class:`UtteranceRecord` is what the session log and ``isana speak`` write.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from isana.types import Priority

__all__ = ["END_STATES", "EndState", "UtteranceRecord"]

EndState = Literal["finished", "interrupted", "replaced", "expired", "dropped"]

#: every end state an utterance can have, in the order of CONTRACT.md.
END_STATES: tuple[EndState, ...] = ("finished", "interrupted", "replaced", "expired", "dropped")


@dataclass(frozen=True, slots=True)
class UtteranceRecord:
    """One offered announcement and how it ended; times are seconds on the caller's clock.

    ``start_t``/``end_t`` bound what was actually spoken (both ``None`` when nothing was);
    ``closed_t`` is when the end state was settled (the replacing offer, the would-be start
    of an expired message, the filtering offer of a dropped one, or ``end_t``).
    ``seq`` numbers offers in the order they were made, from 0.
    """

    text: str
    priority: Priority
    key: str | None
    queued_t: float
    start_t: float | None
    end_t: float | None
    end: EndState
    seq: int
    closed_t: float
    reason: str = ""
    requested: bool = False

    def log_fields(self) -> dict[str, object]:
        """Fields of the session log's ``announce`` record (add ``x_m``/``y_m`` and ``t`` = ``closed_t``)."""
        return {
            "text": self.text,
            "priority": self.priority.label,
            "end": self.end,
            "key": self.key,
            "queued_t": self.queued_t,
            "start_t": self.start_t,
            "end_t": self.end_t,
            "reason": self.reason,
            "requested": self.requested,
        }

    def as_json(self) -> dict[str, object]:
        """The CONTRACT.md ``isana speak`` line (plus ``key``, ``closed_t`` and ``reason``)."""
        return {
            "text": self.text,
            "priority": self.priority.label,
            "queued_t": self.queued_t,
            "start_t": self.start_t,
            "end_t": self.end_t,
            "end": self.end,
            "key": self.key,
            "closed_t": self.closed_t,
            "reason": self.reason,
        }
