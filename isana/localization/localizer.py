"""The localization stage: each pose → the place the user is in (with hysteresis), and whether
the position is lost (no pose for a while) or back.

Poses come at 30 Hz; the place (with its hysteresis of about a second) needs far fewer lookups,
so it is looked up at most every ``place_period_s`` unless the user moved ``PLACE_STEP_M`` or
changed floor. The place tracker's callouts ("You are in the Lobby", "passing room 104") are
returned as announcements; the alerts stage words "position lost" and "position found".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from isana.types import Announcement, Pose, s_from_ns

if TYPE_CHECKING:
    from isana.localization.place import PlaceSettings, PlaceTracker
    from isana.mapping.model import SemanticMap

__all__ = ["PLACE_STEP_M", "Located", "Localizer"]

#: moving this far (metres) since the last place lookup triggers a new one at once
PLACE_STEP_M = 0.25


@dataclass(frozen=True, slots=True)
class Located:
    """One pose through the stage: the pose (stamped), place callouts, and whether the
    position came back after being lost."""

    pose: Pose
    callouts: tuple[Announcement, ...] = ()
    back: bool = False


class Localizer:
    """Place lookup with hysteresis and the lost/back state of the position."""

    def __init__(self, smap: SemanticMap | None, settings: PlaceSettings | None = None, *,
                 place_period_s: float = 0.2, lost_after_s: float = 2.0) -> None:
        self.settings = settings
        self.place_period_s = place_period_s
        self.lost_after_s = lost_after_s
        self.places: PlaceTracker | None = None
        self.lost = False
        self.last_pose_ns: int | None = None
        self._last_lookup: Pose | None = None
        if smap is not None:
            self.replace_map(smap)

    def replace_map(self, smap: SemanticMap) -> None:
        """Use an edited map (new POIs): the place tracker starts again."""
        from isana.localization.place import PlaceSettings, PlaceTracker

        self.places = PlaceTracker(smap, self.settings or PlaceSettings())

    def start(self, pose: Pose | None, stamp_ns: int) -> None:
        """Begin a session, at a known pose or none."""
        self.lost = False
        self.last_pose_ns = stamp_ns if pose is not None else None

    def locate(self, pose: Pose, stamp_ns: int) -> Located:
        """The pose at ``stamp_ns``: the place callouts due, and "back" after a loss."""
        pose = replace(pose, stamp_ns=stamp_ns)
        callouts: tuple[Announcement, ...] = ()
        if self.places is not None and self._lookup_due(pose):
            callouts = tuple(replace(a, stamp_ns=stamp_ns) for a in self.places.update(pose))
        back, self.lost = self.lost, False
        self.last_pose_ns = stamp_ns
        return Located(pose, callouts, back)

    def check_lost(self, stamp_ns: int, *, navigating: bool) -> bool:
        """True once when, while navigating, no pose came for ``lost_after_s`` seconds."""
        if (not navigating or self.lost or self.last_pose_ns is None
                or s_from_ns(stamp_ns - self.last_pose_ns) <= self.lost_after_s):
            return False
        self.lost = True
        return True

    def _lookup_due(self, pose: Pose) -> bool:
        last = self._last_lookup
        due = (last is None or pose.level != last.level
               or s_from_ns(pose.stamp_ns - last.stamp_ns) >= self.place_period_s
               or math.hypot(pose.x_m - last.x_m, pose.y_m - last.y_m) >= PLACE_STEP_M)
        if due:
            self._last_lookup = pose
        return due
