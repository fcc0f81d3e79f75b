"""The user's walking pace and stillness, measured from poses (for lead distances and for
re-orienting a user who has stopped); pure, stamps from the poses themselves."""

from __future__ import annotations

import math

from isana.geometry import wrap_angle_rad
from isana.types import NS_PER_S, Pose

__all__ = ["Pace", "Stillness"]

#: below this pace a user counts as standing; the lead never assumes less
_MIN_SPEED_MPS = 0.3
#: poses further apart than this in time start the measurement afresh
_GAP_S = 1.0


class Pace:
    """Walking speed as an exponential average over about a second of poses."""

    def __init__(self, prior_mps: float, window_s: float = 1.0) -> None:
        self.prior_mps = prior_mps
        self.window_s = window_s
        self._speed: float | None = None
        self._last: Pose | None = None

    @property
    def speed_mps(self) -> float:
        """The pace to plan with: the measured one, the prior until there is one, never ~0."""
        return max(_MIN_SPEED_MPS, self.prior_mps if self._speed is None else self._speed)

    def update(self, pose: Pose) -> None:
        """Take a new pose into the average."""
        last, self._last = self._last, pose
        if last is None or last.level != pose.level:
            return
        dt_s = (pose.stamp_ns - last.stamp_ns) / NS_PER_S
        if not 0 < dt_s <= _GAP_S:
            return
        v = pose.distance_to(last.x_m, last.y_m) / dt_s
        a = min(1.0, dt_s / self.window_s)
        self._speed = v if self._speed is None else (1 - a) * self._speed + a * v


class Stillness:
    """Tells when a user has neither moved nor turned for a while (once per still spell,
    then again after twice as long, and so on)."""

    def __init__(self, move_m: float = 0.15, turn_rad: float = math.radians(20.0)) -> None:
        self.move_m = move_m
        self.turn_rad = turn_rad
        self._anchor: Pose | None = None
        self._wait_s = 0.0
        self._talk_until_s = -math.inf

    def reset(self, pose: Pose, grace_s: float = 0.0, *, keep_wait: bool = False) -> None:
        """Start a new still spell at ``pose``; ``grace_s``: the user is hearing what to do for
        this long, and standing still meanwhile is not being stuck."""
        self._anchor = pose
        # words queue behind each other: the user is busy listening until all of them are said
        start_s = max(pose.stamp_ns / NS_PER_S, self._talk_until_s)
        self._talk_until_s = start_s + grace_s
        if not keep_wait:
            self._wait_s = 0.0

    def stuck(self, pose: Pose, after_s: float) -> bool:
        """True when the user has been still for ``after_s`` (then for 2x, 4x ... as long)."""
        a = self._anchor
        if (a is None or a.level != pose.level or pose.distance_to(a.x_m, a.y_m) > self.move_m
                or abs(wrap_angle_rad(pose.yaw_rad - a.yaw_rad)) > self.turn_rad):
            self.reset(pose)
            return False
        if self._wait_s == 0.0:
            self._wait_s = after_s
        since_s = pose.stamp_ns / NS_PER_S - max(a.stamp_ns / NS_PER_S, self._talk_until_s)
        if since_s < self._wait_s:
            return False
        self._wait_s *= 2.0
        return True
