"""Direction words worded when they are spoken, not when they are offered.

"Turn to 3 o'clock, then walk 4 steps." is true for the heading and the place where it was
worded. It may wait in the speech queue behind a warning or an answer while the user turns or
walks, and said as worded it is wrong by the time it is heard (a words-only trainee who had
already turned turned again, into a wall). The guide notes how to word each heading-relative
message again; the speech queue asks for the words when the message starts
(``SpeechQueue.render``) and says them from the pose at that moment, or drops the message
when it is no longer true (the leg it was about is behind the user).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from isana.types import Pose

__all__ = ["SAME_PLACE_M", "SAME_YAW_RAD", "SpeakTime"]

#: a pose this near the one a message was worded at gives the same words (metres, radians)
SAME_PLACE_M = 0.1
SAME_YAW_RAD = math.radians(5.0)

Render = Callable[[Pose], "str | None"]


class SpeakTime:
    """The heading-relative messages not yet spoken and how to word each of them again."""

    def __init__(self, cap: int = 32) -> None:
        self._cap = cap
        self._notes: dict[str, tuple[Pose, Render]] = {}

    def note(self, text: str, pose: Pose | None, render: Render) -> str:
        """Remember that ``text`` (worded at ``pose``) is worded again by ``render``; returns it."""
        if pose is None:
            return text
        self._notes.pop(text, None)
        self._notes[text] = (pose, render)
        while len(self._notes) > self._cap:  # the oldest notes are long spoken or replaced
            self._notes.pop(next(iter(self._notes)))
        return text

    def render(self, text: str, pose: Pose | None) -> str | None:
        """The words for ``text`` from ``pose``: the same when unknown or the user has not moved
        or turned since, new words otherwise, ``None`` when it is no longer true."""
        hit = self._notes.get(text)
        if hit is None or pose is None:
            return text
        at, render = hit
        if (
            at.level == pose.level
            and at.distance_to(pose.x_m, pose.y_m) < SAME_PLACE_M
            and abs(math.remainder(pose.yaw_rad - at.yaw_rad, 2 * math.pi)) < SAME_YAW_RAD
        ):
            return text
        new = render(pose)
        if new is not None and new != text:
            self._notes[new] = (pose, render)  # a cut message said again is worded from here
        return new
