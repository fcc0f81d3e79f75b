"""When to re-plan: obstacles on the way to the next waypoint, or the user off the route.

The paper (sections 5.3 and 7.3): an obstacle, or its predicted position, that lies on the
path to the next waypoint triggers a new path around it; an obstacle that does not conflict
with the route gives an alert only. Re-plans for obstacles are at least ``replan_period_s``
apart (the paper used 3–5 s). Being farther than ``off_route_m`` from the route for longer
than ``off_route_s`` (the paper's walking error) leads to re-routing from where the user is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from isana.planning.planner import PlannerSettings
from isana.types import NS_PER_S, Obstacle, Pose, Route, Track

__all__ = [
    "Assessment",
    "Decision",
    "ReplanPolicy",
    "obstacle_discs",
    "segment_distance_m",
]

Decision = Literal["none", "alert", "replan", "reroute"]
ObstacleLike = Track | Obstacle | tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Assessment:
    """The last decision and what it rests on."""

    decision: Decision
    next_index: int
    """Index in ``route.waypoints`` of the waypoint the user is heading for."""
    off_route_m: float
    """Distance from the user to the route on the user's level (inf when on no route level)."""
    blocking: tuple[tuple[float, float, float], ...] = ()
    """Obstacle discs ``(x_m, y_m, radius_m)`` on the way to the next waypoint: pass these to
    ``RoutePlanner.plan(..., extra_blocked=...)``."""
    nearby: tuple[tuple[float, float, float], ...] = ()
    """Obstacle discs within ``alert_range_m`` that do not block the route."""


def segment_distance_m(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    """Distance from point ``p`` to the segment ``a``–``b``."""
    (px, py), (ax, ay), (bx, by) = p, a, b
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    t = 0.0 if den == 0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / den))
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))


def obstacle_discs(items: Sequence[ObstacleLike], horizon_s: float = 0.0,
                   ) -> tuple[list[tuple[float, float, float]], list[tuple[float, float, float]]]:
    """(current discs, predicted discs at ``horizon_s``) in the map frame.

    A track's footprint becomes the disc around its box (half the diagonal); its prediction
    moves the disc by velocity × horizon. An ``Obstacle`` needs ``map_x_m``/``map_y_m``
    (others are skipped: they are not placed on the map yet). Tuples are taken as discs.
    """
    now: list[tuple[float, float, float]] = []
    ahead: list[tuple[float, float, float]] = []
    for item in items:
        if isinstance(item, Track):
            r = 0.5 * math.hypot(item.width_m, item.length_m)
            now.append((item.x_m, item.y_m, r))
            if horizon_s > 0 and (item.vx_mps or item.vy_mps):
                ahead.append((item.x_m + item.vx_mps * horizon_s, item.y_m + item.vy_mps * horizon_s, r))
        elif isinstance(item, Obstacle):
            if item.map_x_m is None or item.map_y_m is None:
                continue
            now.append((item.map_x_m, item.map_y_m, 0.5 * math.hypot(item.width_m, item.length_m)))
        else:
            x, y, r = item
            now.append((float(x), float(y), float(r)))
    return now, ahead


class ReplanPolicy:
    """Decides, frame by frame, between nothing, an alert, a re-plan and a re-route.

    Stateful (the off-route timer and the time of the last re-plan), pure (times come in as
    ``stamp_ns``). A "replan" or "reroute" answer is taken as acted upon at that stamp.
    """

    def __init__(self, settings: PlannerSettings | None = None) -> None:
        self.settings = settings or PlannerSettings()
        self._off_since_ns: int | None = None
        self._last_replan_ns: int | None = None
        self.last: Assessment | None = None
        """The last assessment (for the caller: obstacles to avoid, next waypoint)."""

    def reset(self) -> None:
        """Forget timers (a new destination)."""
        self._off_since_ns = None
        self._last_replan_ns = None
        self.last = None

    def assess(self, route: Route, pose: Pose, obstacles: Sequence[ObstacleLike] = (),
               predictions: Sequence[ObstacleLike] | None = None, stamp_ns: int | None = None, *,
               next_index: int | None = None) -> Decision:
        """``"none" | "alert" | "replan" | "reroute"`` for the user at ``pose``.

        ``obstacles``: tracks or placed obstacles (map frame) or ``(x_m, y_m, radius_m)``;
        ``predictions``: their positions at the horizon, or None to predict tracks by their
        velocity over ``horizon_s``; ``next_index``: the guide's next waypoint, else the end of
        the route segment nearest to the user.
        """
        s = self.settings
        now_ns = pose.stamp_ns if stamp_ns is None else stamp_ns
        wps = route.waypoints
        off_m, nearest_next = _distance_to_route(route, pose)
        nxt = nearest_next if next_index is None else max(1, min(next_index, len(wps) - 1))
        # --- off route: distance beyond the setting for longer than the setting
        if off_m > s.off_route_m:
            if self._off_since_ns is None:
                self._off_since_ns = now_ns
            if (now_ns - self._off_since_ns) / NS_PER_S > s.off_route_s:
                self._off_since_ns = None
                self._last_replan_ns = now_ns
                return self._keep(Assessment("reroute", nxt, off_m))
        else:
            self._off_since_ns = None
        # --- obstacles on the way to the next waypoint (now or at the horizon)
        now_discs, ahead = obstacle_discs(obstacles, s.horizon_s)
        if predictions is not None:
            ahead = obstacle_discs(predictions)[0]
        blocking: list[tuple[float, float, float]] = []
        nearby: list[tuple[float, float, float]] = []
        target = wps[nxt] if len(wps) > 1 else None
        on_level = target is not None and target.level == pose.level
        for disc, predicted in [(d, False) for d in now_discs] + [(d, True) for d in ahead]:
            x, y, r = disc
            if on_level and target is not None:
                gap = segment_distance_m((x, y), (pose.x_m, pose.y_m), (target.x_m, target.y_m))
                if gap < r + s.safety_radius_m:
                    blocking.append(disc)
                    continue
            if not predicted and math.hypot(x - pose.x_m, y - pose.y_m) - r <= s.alert_range_m:
                nearby.append(disc)
        if blocking:
            due = (self._last_replan_ns is None
                   or (now_ns - self._last_replan_ns) / NS_PER_S >= s.replan_period_s)
            if due:
                self._last_replan_ns = now_ns
                return self._keep(Assessment("replan", nxt, off_m, tuple(blocking), tuple(nearby)))
            return self._keep(Assessment("alert", nxt, off_m, tuple(blocking), tuple(nearby)))
        if nearby:
            return self._keep(Assessment("alert", nxt, off_m, (), tuple(nearby)))
        return self._keep(Assessment("none", nxt, off_m))

    def _keep(self, a: Assessment) -> Decision:
        self.last = a
        return a.decision


def _distance_to_route(route: Route, pose: Pose) -> tuple[float, int]:
    """(distance to the nearest route segment on the pose's level, index of that segment's end)."""
    wps = route.waypoints
    best, best_next = math.inf, min(1, len(wps) - 1)
    for i in range(1, len(wps)):
        a, b = wps[i - 1], wps[i]
        if a.level != pose.level or b.level != pose.level:
            continue
        d = segment_distance_m((pose.x_m, pose.y_m), (a.x_m, a.y_m), (b.x_m, b.y_m))
        if d < best - 1e-9:
            best, best_next = d, i
    if len(wps) == 1 and wps[0].level == pose.level:
        best = pose.distance_to(wps[0].x_m, wps[0].y_m)
    return best, best_next
