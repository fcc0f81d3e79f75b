"""The priority speech queue: what is said, when, and how each utterance ends.

Pure policy on an injected clock (the paper's section 6.2 multi-priority announcements, with
CaBot's PriorityQueueTTS and Soundscape's callout rules): the caller passes ``now_s`` to every
call, so headless replay on a simulated clock is deterministic and an interactive app passes
wall time. The queue drives a :class:`Voice` (``isana.hmi.tts`` backends fit it) but never
imports one.

Rules:

* priorities critical > warning > guidance > location > info, refined into ranks by the timing
  policy (``speech_policy.py``: answers to the user above unsolicited talk, the next action
  above an overview); a higher rank interrupts the utterance in progress, except that a place
  callout never cuts anything; an equal or lower rank waits; offers made at one instant compete
  together (what started at that instant is taken back, unheard, for a better one);
* within a rank, first in, first out;
* a queued message is replaced by a newer one with the same ``key`` and the same or a higher
  priority (a lower one never displaces a higher one);
* a queued message whose ``ttl_s`` has passed when it would start ends ``expired``;
* verbosity (0 terse, 1 normal, 2 chatty) and per-key rate limits decide at offer time what is
  said at all (``dropped``); critical and warning messages are never filtered by verbosity;
* every utterance ends in exactly one of finished, interrupted, replaced, expired, dropped.

Timing: with a voice that reports durations (the silent backend) start and end times are exact
on the caller's clock; otherwise the end is seen at the :meth:`SpeechQueue.advance` call that
finds :meth:`Voice.is_speaking` false. docs/SPEECH.md has the whole policy.
"""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Protocol, runtime_checkable

from isana.guidance.speech_policy import (
    answer_waits,
    confirm_cuts,
    cuts,
    estimate_duration_s,
    is_requested,
    rank,
    said_again_after,
    start_order,
)
from isana.guidance.speech_records import END_STATES, EndState, UtteranceRecord
from isana.types import Announcement, Priority

__all__ = [
    "DEFAULT_VERBOSITY_FLOOR",
    "END_STATES",
    "EndState",
    "QueueSettings",
    "SpeechQueue",
    "UtteranceRecord",
    "Voice",
    "estimate_duration_s",
]

#: lowest verbosity level at which a priority is said when the caller does not say otherwise.
DEFAULT_VERBOSITY_FLOOR: Mapping[Priority, int] = {
    Priority.CRITICAL: 0,
    Priority.WARNING: 0,
    Priority.GUIDANCE: 0,
    Priority.LOCATION: 1,
    Priority.INFO: 1,
}

#: priorities that verbosity never silences (safety first).
_NEVER_FILTERED = frozenset({Priority.CRITICAL, Priority.WARNING})


@runtime_checkable
class Voice(Protocol):
    """What the queue needs of a speech backend (``isana.hmi.tts.SpeechBackend`` fits).

    ``duration_s`` may be absent or return ``None``: the queue then polls ``is_speaking``.
    A ``set_priority(priority)`` method, when present, is called before each ``say``.
    """

    def say(self, text: str) -> None:
        """Start speaking ``text`` at once (the queue never calls it while speaking)."""

    def stop(self) -> None:
        """Cut the utterance in progress, now."""

    def is_speaking(self) -> bool:
        """Whether the last ``say`` is still being heard."""


@dataclass(frozen=True, slots=True)
class QueueSettings:
    """What is said at all: verbosity (0 terse, 1 normal, 2 chatty) and rate limits.

    ``rate_limits_s`` maps a key or a glob pattern over keys (``"distance:*"``) to the least
    number of seconds between two accepted messages of one key; the first matching pattern in
    insertion order wins and keys without a match are not limited. ``verbosity_floor`` is the
    lowest level at which each priority is said when an offer gives no ``min_verbosity``.
    ``None`` for ``verbosity`` turns filtering off altogether (``isana speak`` without
    ``--verbosity``).
    """

    verbosity: int | None = 1
    rate_limits_s: Mapping[str, float] = field(default_factory=dict)
    verbosity_floor: Mapping[Priority, int] = field(default_factory=lambda: dict(DEFAULT_VERBOSITY_FLOOR))

    def __post_init__(self) -> None:
        if self.verbosity is not None and self.verbosity not in (0, 1, 2):
            raise ValueError(f"verbosity must be 0, 1 or 2, got {self.verbosity!r}")
        for pattern, limit_s in self.rate_limits_s.items():
            if not (isinstance(limit_s, (int, float)) and math.isfinite(limit_s) and limit_s >= 0):
                raise ValueError(f"rate limit for key {pattern!r} must be seconds >= 0, got {limit_s!r}")

    def rate_limit_for(self, key: str | None) -> float:
        """Seconds between two accepted messages with ``key`` (0 = not limited)."""
        if key is None:
            return 0.0
        if key in self.rate_limits_s:
            return float(self.rate_limits_s[key])
        for pattern, limit_s in self.rate_limits_s.items():
            if fnmatch.fnmatchcase(key, pattern):
                return float(limit_s)
        return 0.0


@dataclass(slots=True)
class _Pending:
    """A message inside the queue (mutable bookkeeping, never handed out)."""

    seq: int
    text: str
    priority: Priority
    key: str | None
    queued_t: float
    deadline_t: float | None
    requested: bool
    announcement: Announcement
    start_t: float | None = None
    duration_s: float | None = None
    rank: int = 0
    again: bool = False

    def close(self, end: EndState, closed_t: float, *, end_t: float | None = None,
              reason: str = "") -> UtteranceRecord:
        return UtteranceRecord(
            text=self.text,
            priority=self.priority,
            key=self.key,
            queued_t=self.queued_t,
            start_t=self.start_t,
            end_t=end_t if self.start_t is not None else None,
            end=end,
            seq=self.seq,
            closed_t=closed_t,
            reason=reason,
            requested=self.requested,
        )


def _left_s(cur: _Pending, now_s: float) -> float:
    """Seconds until the utterance in progress ends (estimated on a polled voice)."""
    assert cur.start_t is not None
    length_s = cur.duration_s if cur.duration_s is not None else estimate_duration_s(cur.text)
    return cur.start_t + length_s - now_s


def _filter_reason(settings: QueueSettings, last_accepted_s: Mapping[str, float], item: _Pending,
                   min_verbosity: int | None) -> str:
    """Why a message is not said at all (verbosity, a rate limit), or "" when it is."""
    if settings.verbosity is not None and item.priority not in _NEVER_FILTERED:
        floor = settings.verbosity_floor.get(item.priority, 0) if min_verbosity is None else min_verbosity
        if settings.verbosity < floor:
            return f"verbosity {settings.verbosity} < {floor}"
    limit_s = settings.rate_limit_for(item.key)
    if limit_s > 0 and item.key is not None:
        last_s = last_accepted_s.get(item.key)
        if last_s is not None and item.queued_t - last_s < limit_s:
            return f"rate limit {limit_s:g} s for key {item.key!r}"
    return ""


def _without_replaced(queue: list[_Pending], item: _Pending, now_s: float,
                      done: list[UtteranceRecord]) -> list[_Pending]:
    """The waiting messages ``item`` leaves standing: one of its key and no higher priority, one
    whose key it supersedes (not an answer), or the waiting answer to an older question when
    ``item`` answers a newer one (the user asked something new, as when it cuts the older
    answer being said), ends ``replaced`` (recorded in ``done``)."""
    stale = set(item.announcement.supersedes)
    question = item.requested and item.announcement.kind != "confirm"
    kept = []
    for old in queue:
        if (old.key == item.key and item.key is not None and item.priority >= old.priority) \
                or (old.key in stale and not old.requested) \
                or (question and old.requested and old.announcement.kind != "confirm"
                    and old.queued_t < now_s):
            done.append(old.close("replaced", now_s, reason=f"newer message #{item.seq}"))
        else:
            kept.append(old)
    return kept


class SpeechQueue:
    """Priority speech queue in front of one :class:`Voice`.

    Every call takes ``now_s`` (seconds on the caller's clock, never decreasing). Records of
    utterances that have ended are collected and handed out by :meth:`advance` (and
    :meth:`flush`), each exactly once.
    """

    def __init__(self, voice: Voice, settings: QueueSettings | None = None, *,
                 render: Callable[[Announcement], str | None] | None = None) -> None:
        self._voice = voice
        #: words a message's direction at the moment it starts ("Turn to 3 o'clock" said after
        #: the user turned is wrong): the text to say, or ``None`` to drop it as no longer true
        self.render = render
        self._settings = settings or QueueSettings()
        self._queue: list[_Pending] = []
        self._current: _Pending | None = None
        self._done: list[UtteranceRecord] = []
        self._now_s = -math.inf
        self._seq = 0
        self._last_accepted_s: dict[str, float] = {}
        self._last_guidance: _Pending | None = None
        #: texts started and taken back unheard at their own start instant (for tests and logs)
        self.taken_back: list[str] = []

    # -- settings ----------------------------------------------------------------------------

    @property
    def voice(self) -> Voice:
        """The backend the queue speaks through."""
        return self._voice

    def set_voice(self, voice: Voice) -> Voice:
        """Speak through ``voice`` from now on (Settings ▸ Speech); the old voice is stopped and
        returned for the caller to close. What was being said ends when the new voice is silent."""
        old, self._voice = self._voice, voice
        if old is not voice:
            old.stop()
        return old

    @property
    def settings(self) -> QueueSettings:
        """The settings in force."""
        return self._settings

    def configure(self, settings: QueueSettings) -> None:
        """Replace the settings; they apply to later offers."""
        self._settings = settings

    def set_verbosity(self, level: int) -> int:
        """Set verbosity (clamped to 0..2, as the +/- keys do); returns the level in force."""
        level = max(0, min(2, int(level)))
        self._settings = replace(self._settings, verbosity=level)
        return level

    # -- state -------------------------------------------------------------------------------

    @property
    def speaking(self) -> Announcement | None:
        """What is being spoken now (as of the last call), or ``None``.

        The same object for as long as one utterance lasts (``is`` tells a new one apart, even
        with the same text); it is the offered announcement itself.
        """
        cur = self._current
        return None if cur is None else cur.announcement

    @property
    def pending(self) -> int:
        """How many messages wait (not counting the one being spoken)."""
        return len(self._queue)

    @property
    def idle(self) -> bool:
        """Nothing speaking and nothing waiting."""
        return self._current is None and not self._queue

    def next_change_s(self) -> float | None:
        """When the utterance in progress ends on a simulated voice, or ``None`` if unknown."""
        cur = self._current
        if cur is None or cur.duration_s is None or cur.start_t is None:
            return None
        return cur.start_t + cur.duration_s

    # -- the calls ---------------------------------------------------------------------------

    def offer(self, announcement: Announcement, now_s: float, *, min_verbosity: int | None = None,
              requested: bool = False, start: bool = True) -> int:
        """Offer an announcement at ``now_s``; returns its ``seq``.

        ``requested`` marks an answer to the user (a key or a voice query): verbosity and rate
        limits never filter it. ``min_verbosity`` overrides the priority's verbosity floor.
        ``start=False`` starts nothing yet: more offers of the same instant follow, and the
        next :meth:`advance` starts the best of them (a real voice is never handed a message
        only to be stopped at once).
        """
        ttl_s = announcement.ttl_s
        if ttl_s is not None and not (math.isfinite(ttl_s) and ttl_s >= 0):
            raise ValueError(f"ttl_s must be seconds >= 0, got {ttl_s!r}")
        self._tick(now_s, hold_at_now=True)
        requested = is_requested(announcement, requested)
        item = _Pending(
            seq=self._seq,
            text=announcement.text,
            priority=Priority(announcement.priority),
            key=announcement.key,
            queued_t=now_s,
            deadline_t=None if ttl_s is None else now_s + ttl_s,
            requested=requested,
            announcement=announcement,
            rank=rank(Priority(announcement.priority), requested=requested, kind=announcement.kind),
        )
        self._seq += 1
        reason = "" if requested else _filter_reason(self._settings, self._last_accepted_s, item,
                                                     min_verbosity)
        if reason:
            self._done.append(item.close("dropped", now_s, reason=reason))
            if start:
                self._start_next(now_s)  # what the tick held back for this offer
            return item.seq
        if item.key is not None:
            self._last_accepted_s[item.key] = now_s
        self._queue = _without_replaced(self._queue, item, now_s, self._done)
        self._queue.append(item)
        cur = self._current
        # the user's newer question cuts the answer to an older one (not one of the same instant)
        newer_answer = cur is not None and item.requested and cur.requested \
            and item.announcement.kind != "confirm" \
            and cur.start_t is not None and cur.start_t < now_s and item.rank >= cur.rank
        if cur is not None and not newer_answer \
                and answer_waits(item.rank, cur.rank, _left_s(cur, now_s)):
            cur = None  # it ends within a second: the answer goes right after it
        blocked_word = cur is not None and item.announcement.kind == "confirm" and item.requested \
            and confirm_cuts(cur.rank, cur.again, _left_s(cur, now_s))
        if cur is not None and (newer_answer or blocked_word or cuts(item.rank, item.priority,
                                                                     item.requested, cur.rank)):
            self._voice.stop()
            self._current = None
            if cur.start_t == now_s:  # started at this very instant, unheard: it waits again
                cur.start_t, cur.duration_s = None, None
                self._queue.append(cur)
                self.taken_back.append(cur.text)
            else:
                self._done.append(cur.close("interrupted", now_s, end_t=now_s,
                                            reason=f"higher priority #{item.seq}"))
                kind = cur.announcement.kind
                if blocked_word or said_again_after(kind, cur.priority, cur.requested, item.rank):
                    self._say_again(cur, now_s, rank=item.rank - 1 if blocked_word else cur.rank)
        if start:
            self._start_next(now_s)
        return item.seq

    def _say_again(self, cut: _Pending, now_s: float, rank: int) -> None:
        """A message cut in the middle is said again, whole, after what cut it (once): the next
        action, a warning an answer cut, an answer cut by a blocked step (right after its word)."""
        again = _Pending(seq=self._seq, text=cut.text, priority=cut.priority, key=cut.key,
                         queued_t=now_s, deadline_t=cut.deadline_t, requested=cut.requested,
                         announcement=cut.announcement, rank=rank, again=True)
        self._seq += 1
        self._queue.append(again)

    def advance(self, now_s: float) -> list[UtteranceRecord]:
        """Bring the queue to ``now_s`` and hand out every record that ended by then."""
        self._tick(now_s)
        done, self._done = self._done, []
        return done

    def take_records(self) -> list[UtteranceRecord]:
        """Hand out the records that ended so far without moving the clock or starting anything."""
        done, self._done = self._done, []
        return done

    def withdraw(self, key: str, now_s: float) -> int:
        """Drop queued messages with ``key`` (their subject is no longer true); returns how many.

        The utterance in progress is left to finish.
        """
        self._tick(now_s)
        kept = []
        for item in self._queue:
            if item.key == key:
                self._done.append(item.close("dropped", now_s, reason="no longer true"))
            else:
                kept.append(item)
        removed = len(self._queue) - len(kept)
        self._queue = kept
        return removed

    def repeat_last_guidance(self, now_s: float) -> int | None:
        """Speak the last guidance that was started again, as a new requested message.

        Returns its ``seq``, or ``None`` when no guidance has been spoken yet.
        """
        self._tick(now_s)
        last = self._last_guidance
        if last is None:
            return None
        again = Announcement(text=last.text, priority=Priority.GUIDANCE, key="repeat")
        return self.offer(again, now_s, requested=True)

    def flush(self, now_s: float) -> list[UtteranceRecord]:
        """End everything at ``now_s`` (session end, or "stop"): cut, drop, hand out all records."""
        self._tick(now_s)
        cur = self._current
        if cur is not None:
            self._voice.stop()
            self._done.append(cur.close("interrupted", now_s, end_t=now_s, reason="flushed"))
            self._current = None
        for item in self._queue:
            self._done.append(item.close("dropped", now_s, reason="flushed"))
        self._queue = []
        done, self._done = self._done, []
        return done

    def drain(self, now_s: float) -> list[UtteranceRecord]:
        """On a simulated voice, let everything queued be spoken; returns every record.

        Raises ``RuntimeError`` on a voice without durations (poll :meth:`advance` instead).
        """
        self._tick(now_s)
        while self._current is not None:
            end_s = self.next_change_s()
            if end_s is None:
                raise RuntimeError("drain needs a voice that reports durations; call advance() instead")
            self._tick(max(end_s, self._now_s))
        done, self._done = self._done, []
        return done

    # -- internals ---------------------------------------------------------------------------

    def _tick(self, now_s: float, *, hold_at_now: bool = False) -> None:
        """Settle every end that happened by ``now_s`` (simulated ends at their exact times).

        ``hold_at_now``: start nothing at ``now_s`` itself, because an offer at ``now_s`` is about
        to compete for the voice (so a message is never started only to be cut at once).
        """
        if not math.isfinite(now_s):
            raise ValueError(f"now_s must be a finite number of seconds, got {now_s!r}")
        if now_s < self._now_s:
            raise ValueError(f"time went backwards: now_s={now_s} after {self._now_s}")
        free_s: float | None = now_s if self._current is None else None
        while True:
            cur = self._current
            if cur is not None:
                assert cur.start_t is not None
                if cur.duration_s is not None:
                    end_s = cur.start_t + cur.duration_s
                    if end_s > now_s:
                        break
                elif self._voice.is_speaking():
                    break
                else:
                    end_s = now_s
                self._done.append(cur.close("finished", end_s, end_t=end_s))
                self._current = None
                free_s = end_s
            assert free_s is not None
            if hold_at_now and free_s >= now_s:
                break
            self._start_next(free_s)
            if self._current is None:
                break
        self._now_s = now_s

    def _start_next(self, at_s: float) -> None:
        """Start the best waiting message at ``at_s`` if nothing is speaking."""
        if self._current is not None:
            return
        while self._queue:
            best = max(self._queue, key=lambda p: start_order(p.rank, p.seq, p.requested,
                                                              p.announcement.kind))
            self._queue.remove(best)
            if best.deadline_t is not None and at_s > best.deadline_t:
                ttl_s = best.deadline_t - best.queued_t
                self._done.append(best.close("expired", at_s, reason=f"ttl {ttl_s:g} s passed"))
                continue
            if self.render is not None:
                text = self.render(best.announcement)
                if text is None:
                    self._done.append(best.close("dropped", at_s, reason="no longer true when due"))
                    continue
                best.text = text
            best.start_t = at_s
            duration = getattr(self._voice, "duration_s", None)
            best.duration_s = duration(best.text) if callable(duration) else None
            self._current = best
            if best.priority == Priority.GUIDANCE:
                self._last_guidance = best
            set_priority = getattr(self._voice, "set_priority", None)
            if callable(set_priority):  # speech-dispatcher: its native priority too
                set_priority(best.priority)
            self._voice.say(best.text)
            return
