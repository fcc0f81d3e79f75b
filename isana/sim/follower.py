"""A words-only trainee: hears completed utterances (never the route) and walks as they say.

It follows the contract's guidance words (../shared/CONTRACT.md, "Guidance words"): "Turn to N
o'clock" or "straight ahead", "walk N steps", "Next waypoint in N steps, H o'clock", "Go up" /
"Go down" (it rides the connector it stands at) and "arrived". Turns are the trainer's 15° keys,
one step is the trainer's ``up`` (0.7 m) at walking pace. A step the walls stop ends the walk
it was part of; the trainee then waits for words. Used by the tests over every destination and
by ``isana sim --walker words``.
"""

from __future__ import annotations

import re
from collections import deque
from dataclasses import dataclass

__all__ = ["Heard", "WordsFollower", "parse_words"]

_TURN = re.compile(r"\bturn to (\d{1,2}) o'clock\b|\b(\d{1,2}) o'clock\b", re.IGNORECASE)
_STEPS = re.compile(r"\b(\d+) steps?\b|\b(a|one) step\b", re.IGNORECASE)
_AHEAD = re.compile(r"\bstraight ahead\b", re.IGNORECASE)
_RIDE = re.compile(r"\bgo (up|down)\b", re.IGNORECASE)
_AWAY = re.compile(r"\bsteps? away\b|\bto go\b", re.IGNORECASE)
#: sentences that tell where things are, not what to do: reminders, callouts, the overview and
#: the answers to "where am I" ("You are in ...") and "what is around" ("Within 7 steps: ...")
_NOT_ORDERS = re.compile(r"^(in \d+ steps?,|passing|you are in|route to|your destination|going to"
                         r"|obstacle|someone|within \d+)", re.IGNORECASE)


@dataclass(frozen=True, slots=True)
class Heard:
    """What one utterance tells the trainee to do (``None`` fields: nothing of that kind)."""

    turn_deg: float | None = None
    """Clockwise degrees to turn (an hour is 30°)."""
    steps: int | None = None
    ride: str | None = None
    arrived: bool = False


def parse_words(text: str) -> Heard | None:
    """The order in an utterance, or ``None`` when it gives none (reminders, callouts, overviews,
    "Room 601 is 17 steps away"); of several sentences the last with an order wins."""
    found: Heard | None = None
    for sentence in re.split(r"(?<=[.!?])\s+", text.strip()):
        heard = _parse_sentence(sentence)
        if heard is not None:
            found = heard
    return found


def _parse_sentence(sentence: str) -> Heard | None:
    low = sentence.strip().lower()
    if "arrived" in low:
        return Heard(arrived=True)
    ride = _RIDE.search(low)
    if ride:
        return Heard(ride=ride.group(1))
    if _NOT_ORDERS.search(low) or _AWAY.search(low):
        return None
    m = _TURN.search(low)
    turn: float | None = None
    if m:
        hour = int(m.group(1) or m.group(2)) % 12
        turn = 30.0 * hour if hour <= 6 else -30.0 * (12 - hour)
    elif _AHEAD.search(low):
        turn = 0.0
    s = _STEPS.search(low)
    steps = (int(s.group(1)) if s.group(1) else 1) if s else None
    if turn is None and steps is None:
        return None
    return Heard(turn_deg=turn, steps=steps)


class WordsFollower:
    """Turns and steps a :class:`~isana.sim.walker.Walker` as the words it heard say.

    ``hear(text)`` takes one completed utterance; ``act(dt_s)`` presses the keys due in the
    next ``dt_s`` seconds and returns their names (``"up"``, ``"left"``, ``"right"``,
    ``"pageup"``, ``"pagedown"``), so the caller can ride a connector and log what was done.
    """

    def __init__(self, walker: object, *, step_period_s: float = 0.7,
                 turn_period_s: float = 1.0 / 12.0) -> None:
        self.walker = walker
        self.step_period_s = step_period_s
        self.turn_period_s = turn_period_s
        self.arrived = False
        self.bumps = 0
        self._keys: deque[str] = deque()
        self._busy_s = 0.0
        self._order = ""

    @property
    def idle(self) -> bool:
        """Nothing left to do from the words heard so far."""
        return not self._keys

    def hear(self, text: str) -> None:
        """Take one completed utterance: a new order replaces what is left of the old one."""
        heard = parse_words(text)
        if heard is None:
            return
        if text == self._order and self._keys:  # the same words again while doing them
            return
        self._order = text
        if heard.arrived:
            self.arrived = True
            self._keys.clear()
            return
        self._keys.clear()
        if heard.ride is not None:
            self._keys.append("pageup" if heard.ride == "up" else "pagedown")
            return
        if heard.turn_deg:
            n = round(abs(heard.turn_deg) / 15.0)
            self._keys.extend(["right" if heard.turn_deg > 0 else "left"] * n)
        self._keys.extend(["up"] * (heard.steps or 0))

    def act(self, dt_s: float) -> list[str]:
        """Press the keys due within ``dt_s``; a step the walls stop drops the rest of the walk."""
        done: list[str] = []
        self._busy_s -= dt_s
        while self._keys and self._busy_s <= 0:
            key = self._keys.popleft()
            done.append(key)
            if key in ("pageup", "pagedown"):
                continue
            result = self.walker.apply(key)  # type: ignore[attr-defined]
            self._busy_s += self.step_period_s if key == "up" else self.turn_period_s
            if key == "up" and result is not None and result.bumped:
                self.bumps += 1
                self._keys = deque(k for k in self._keys if k != "up")
        if self._busy_s < 0:
            self._busy_s = 0.0
        return done

