"""The planning stage: routes to a destination, and the re-planning policy frame by frame.

Owns the route planner (created on the first route: its kernels take a while to load) and the
:class:`~isana.planning.replan.ReplanPolicy` (off-route timer, time of the last re-plan), and
remembers whether the route is blocked so "route blocked" is logged once per blockage.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from isana.types import Pose, Route, Track, Waypoint

if TYPE_CHECKING:
    from isana.mapping.model import SemanticMap
    from isana.mapping.places import PlaceRef
    from isana.planning.planner import PlannerSettings, RoutePlanner
    from isana.planning.replan import Decision, ReplanPolicy

__all__ = ["Reason", "ReplanStep", "Replanner"]

Disc = tuple[float, float, float]
#: why a route was planned (the ``reason`` of the log's ``route`` record)
Reason = Literal["start", "replan", "reroute"]


@dataclass(frozen=True, slots=True)
class ReplanStep:
    """The policy's answer for one frame."""

    decision: Decision
    #: the route has just become blocked (it was clear on the previous frame)
    newly_blocked: bool = False
    #: obstacle discs on the way to the next waypoint
    blocking: tuple[Disc, ...] = ()


class Replanner:
    """Route planning and the re-planning policy on one building."""

    def __init__(self, smap: SemanticMap | None, settings: PlannerSettings | None = None) -> None:
        self.smap = smap
        self.settings = settings
        self._planner: RoutePlanner | None = None
        self._policy: ReplanPolicy | None = None
        self._blocked = False

    @property
    def planner(self) -> RoutePlanner | None:
        """The route planner (None without a map)."""
        if self._planner is None and self.smap is not None:
            from isana.planning.planner import PlannerSettings, RoutePlanner

            self._planner = RoutePlanner(self.smap, self.settings or PlannerSettings())
        return self._planner

    def replace_map(self, smap: SemanticMap) -> None:
        """Use an edited map; the planner is rebuilt only when levels or connectors changed."""
        same = (self.smap is not None and self.smap.level_numbers == smap.level_numbers
                and self.smap.connectors == smap.connectors)
        self.smap = smap
        if not same:
            self._planner = None

    def plan(self, pose: Pose, dest: PlaceRef, *, reason: Reason,
             extra_blocked: Sequence[Disc] = ()) -> Route:
        """A route from the pose to the place; raises ``PlanningError`` when there is none."""
        from isana.errors import PlanningError

        planner = self.planner
        if planner is None:
            raise PlanningError("no map is loaded")
        return planner.plan(Waypoint(pose.x_m, pose.y_m, pose.level),
                            Waypoint(dest.x_m, dest.y_m, dest.level),
                            reason=reason, destination=dest.name, extra_blocked=extra_blocked)

    def started(self) -> None:
        """A new destination: the policy's timers start again."""
        if self._policy is not None:
            self._policy.reset()

    def assess(self, route: Route, pose: Pose, tracks: Sequence[Track], stamp_ns: int, *,
               next_index: int | None) -> ReplanStep:
        """Nothing, an alert, a re-plan (obstacles on the way) or a re-route (off the route)."""
        policy = self._policy
        if policy is None:
            from isana.planning.replan import ReplanPolicy

            planner = self.planner
            policy = self._policy = ReplanPolicy(planner.settings if planner is not None else None)
        confirmed = [t for t in tracks if t.confirmed]
        decision = policy.assess(route, pose, confirmed, None, stamp_ns, next_index=next_index)
        blocking = policy.last.blocking if policy.last is not None else ()
        blocked_now = decision in ("alert", "replan") and bool(blocking)
        newly = blocked_now and not self._blocked
        self._blocked = blocked_now
        return ReplanStep(decision, newly, tuple(blocking))
