"""What a recognizer does with its best hypothesis: accept, reject, or accept but confirm first.

Rejection is by confidence, with a higher bar for commands that change state (cancel, stop,
reset, confirm, and the connector rides): a misheard question costs a repeated answer, a misheard
"cancel" drops the route. A destination is confirmed before the route starts ("Room 409. Say yes
or press Enter.") unless the recognizer is very sure *and* no other destination sounds close
(:mod:`isana.intent.confusion`, computed when the recognizer opens on a map's destinations).
"""

from __future__ import annotations

from dataclasses import dataclass

from isana.intent import Intent
from isana.intent.confusion import Confusability

__all__ = ["STATE_CHANGING", "AcceptPolicy"]

#: Actions whose mishearing changes what the app does (they need a higher confidence margin).
STATE_CHANGING = frozenset({"cancel", "stop", "reset", "confirm", "ride_up", "ride_down"})


@dataclass(frozen=True, slots=True)
class AcceptPolicy:
    """Thresholds on a recognizer's confidence in [0, 1].

    ``min_confidence`` for questions and navigation (which is confirmed anyway when unsure),
    ``min_confidence + state_margin`` for :data:`STATE_CHANGING` actions, ``sure_above`` for a
    destination to start without confirmation (and only when it is not confusable).
    """

    min_confidence: float
    state_margin: float = 0.0
    sure_above: float = 1.01
    #: a destination is asked back below ``sure_above`` anyway, so a navigation needs only this
    #: share of ``min_confidence``: a doubtful one costs a "no", a rejected one a repeat. Long
    #: navigate phrases score lower than short questions (the worst of more words): at the full
    #: bar the default en-us voice at 150 wpm had every "take me to room ..." rejected.
    navigate_share: float = 0.5

    def threshold(self, action: str) -> float:
        """The confidence an utterance of ``action`` needs to be accepted."""
        if action == "navigate":
            return self.min_confidence * self.navigate_share
        return self.min_confidence + (self.state_margin if action in STATE_CHANGING else 0.0)

    def accepts(self, intent: Intent | None, confidence: float) -> bool:
        """True when ``intent`` is a command and its confidence clears its action's threshold."""
        return intent is not None and confidence >= self.threshold(intent.action)

    def confirm_first(self, intent: Intent | None, confidence: float, confusability: Confusability) -> bool:
        """True when the app must ask before acting: a destination not heard beyond doubt."""
        if intent is None or intent.action != "navigate" or intent.destination is None:
            return False
        return confidence < self.sure_above or confusability.is_confusable(intent.destination)
