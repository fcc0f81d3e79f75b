"""Routes on a semantic map: A* per level, cognitive waypoints, connectors between levels.

The paper's planner (sections 5, 5.3 and 6.1): A* on the traversable grid layer, pruned into
few "cognitive" waypoints (how many turns to the destination); multi-floor routes go through
elevators or stairs and have intermediate destinations. Re-plans pass the obstacles (or their
predicted positions) as ``extra_blocked``; the goal's cost-to-go field on the static grid is
kept between plans, so a re-plan around a new obstacle costs little more than the detour.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from isana.errors import PlanningError
from isana.mapping.model import Connector, LevelMap, SemanticMap
from isana.planning.astar import GridSearch
from isana.planning.floors import cheapest_chain, connector_usable, ride_cost
from isana.planning.grid import blocked_disc_cells, nearest_free_cell, traversable
from isana.planning.prune import count_turns, polyline_length, prune_path
from isana.types import Route, Waypoint

__all__ = [
    "Leg",
    "PlannerSettings",
    "RoutePlanner",
]


@dataclass(frozen=True, slots=True)
class PlannerSettings:
    """How routes are planned and when they are re-planned (distances in metres, times in s)."""

    safety_radius_m: float = 0.3
    """The user's clearance from walls and furniture; the grid is inflated by it."""
    body_radius_m: float = 0.2
    """Half the user's body width (the trainer's walker, ``SimSettings.walker_radius_m``): no
    fallback, corner smoothing or door opening ever leaves less clearance than this, so a route
    never leads into a door jamb."""
    avoid_stairs: bool = False
    """Never route over stairs (the user's preference); elevators only."""
    replan_period_s: float = 4.0
    """Least time between two re-plans for obstacles (the paper used 3–5 s)."""
    horizon_s: float = 2.0
    """How far ahead a moving obstacle's predicted position is checked against the route."""
    off_route_m: float = 1.0
    """Farther than this from the route counts as off route ..."""
    off_route_s: float = 3.0
    """... and off route for longer than this leads to re-routing (the paper's walking error)."""
    snap_tolerance_m: float = 1.0
    """A start or goal inside a wall moves to the nearest free cell within this distance."""
    turn_min_deg: float = 30.0
    """A waypoint is a turn when the walking direction changes by at least this."""
    turn_merge_m: float = 2.0
    """Direction changes joined by legs shorter than this count as one turn."""
    alert_range_m: float = 3.0
    """Obstacles nearer than this that do not block the route give an alert only."""
    elevator_cost_m: float = 15.0
    """Walking distance an elevator ride is worth (waiting included), per ride."""
    stairs_cost_m_per_level: float = 8.0
    """Walking distance one flight of stairs is worth."""
    min_leg_m: float = 1.5
    """Waypoints closer than this to the next one are merged when the line of sight allows."""
    smooth_radius_fraction: float = 0.5
    """Merging waypoints may cut corners down to this fraction of the safety radius."""
    tiny_leg_m: float = 1.0
    """Legs shorter than this (about a step) are merged even where that grazes a wall corner."""
    """Waypoints closer than this to the next one are merged when the line of sight allows."""
    fallback_radii: tuple[float, ...] = (0.5, 0.0)
    """Fractions of the safety radius tried, in order, when no route keeps the full clearance."""
    field_cache_size: int = 8
    """Cost-to-go fields kept (goals and connectors), each one grid of float64."""


@dataclass(frozen=True, slots=True)
class Leg:
    """One level's part of a route: its waypoints (map frame) and length."""

    level: int
    points: tuple[tuple[float, float], ...]
    length_m: float
    turns: int
    via: Connector | None = None
    """The connector taken at the end of this leg (None on the last leg)."""


@dataclass(slots=True, eq=False)
class _LevelGrids:
    level: LevelMap
    free: np.ndarray
    search: GridSearch
    radius_cells: float
    fallbacks: dict[float, GridSearch] = field(default_factory=dict)


class RoutePlanner:
    """Plans routes on one semantic map; keeps its grids and fields between calls.

    Not thread-safe (one planner per thread): searches reuse work arrays.
    """

    def __init__(self, smap: SemanticMap, settings: PlannerSettings | None = None) -> None:
        if not smap.levels:
            raise PlanningError("the map has no levels; build it again with at least one floor")
        self.smap = smap
        self.settings = settings or PlannerSettings()
        if self.settings.safety_radius_m < 0:
            raise PlanningError(f"safety radius {self.settings.safety_radius_m} m is negative")
        self._grids: dict[int, _LevelGrids] = {}
        self._fields: OrderedDict[tuple[int, int, int], np.ndarray] = OrderedDict()
        self.legs: tuple[Leg, ...] = ()
        """The legs of the last route planned."""

    # ----------------------------------------------------------------- grids
    def grids(self, level: int) -> _LevelGrids:
        """The traversable grid and search of a level (built once)."""
        got = self._grids.get(level)
        if got is not None:
            return got
        try:
            lvl = self.smap.level(level)
        except KeyError:
            known = ", ".join(str(n) for n in self.smap.level_numbers)
            raise PlanningError(f"level {level} is not in the map (levels: {known})") from None
        radius_cells = self.settings.safety_radius_m / lvl.resolution_m
        free = traversable(lvl.blocked, radius_cells, lvl.doors_mask, self._body_cells(lvl))
        got = _LevelGrids(lvl, free, GridSearch(free), radius_cells)
        self._grids[level] = got
        return got

    def traversable(self, level: int) -> np.ndarray:
        """The inflated traversable grid of a level (True = free), read-only."""
        return self.grids(level).search.free

    def clearance_grid(self, level: int, fraction: float) -> np.ndarray:
        """The level's grid inflated by ``fraction`` of the safety radius (doors kept open)."""
        grids = self.grids(level)
        if fraction == 1.0:
            return grids.search.free
        return self._fallback(grids, fraction).free

    def snap(self, level: int, x_m: float, y_m: float, what: str = "point") -> tuple[int, int]:
        """The free cell (row, col) a map point plans from: its own, else the nearest within
        ``snap_tolerance_m``; PlanningError naming ``what`` when there is none."""
        return self._snap(self.grids(level), x_m, y_m, what)

    def _body_cells(self, lvl: Any) -> float:
        """The body radius in cells (never more than the safety radius)."""
        s = self.settings
        return min(s.body_radius_m, s.safety_radius_m) / lvl.resolution_m

    def _fallback(self, grids: _LevelGrids, fraction: float) -> GridSearch:
        got = grids.fallbacks.get(fraction)
        if got is None:
            lvl = grids.level
            body = self._body_cells(lvl)
            free = traversable(lvl.blocked, max(grids.radius_cells * fraction, body), lvl.doors_mask,
                               body)
            got = GridSearch(free)
            grids.fallbacks[fraction] = got
        return got

    def _snap(self, grids: _LevelGrids, x_m: float, y_m: float, what: str,
              free: np.ndarray | None = None) -> tuple[int, int]:
        lvl = grids.level
        free = grids.free if free is None else free
        row, col = lvl.cell_of(x_m, y_m)
        if lvl.in_grid(row, col) and free[row, col]:
            return (row, col)
        cell = nearest_free_cell(free, row, col, self.settings.snap_tolerance_m / lvl.resolution_m)
        if cell is None:
            inside = "outside the map" if not lvl.in_grid(row, col) else "inside a wall or furniture"
            raise PlanningError(
                f"the {what} ({x_m:.2f}, {y_m:.2f}) on level {lvl.level} is {inside}, with no free "
                f"floor within {self.settings.snap_tolerance_m:g} m; choose a point on the floor"
            )
        return cell

    def _field(self, level: int, cell: tuple[int, int]) -> np.ndarray:
        key = (level, cell[0], cell[1])
        got = self._fields.get(key)
        if got is not None:
            self._fields.move_to_end(key)
            return got
        grids = self.grids(level)
        got = grids.search.padded_field(grids.search.cost_to_go(cell))
        self._fields[key] = got
        while len(self._fields) > max(1, self.settings.field_cache_size):
            self._fields.popitem(last=False)
        return got

    # --------------------------------------------------------------- planning
    def plan(self, start: Waypoint, goal: Waypoint, *,
             reason: Literal["start", "replan", "reroute"] = "start",
             destination: str | None = None,
             extra_blocked: Sequence[tuple[float, float, float]] = ()) -> Route:
        """A route from ``start`` to ``goal`` (PlanningError when there is none).

        ``extra_blocked``: obstacles ``(x_m, y_m, radius_m)`` on the start's level, avoided with
        the safety radius added. Ends inside walls snap to the nearest free cell within
        ``snap_tolerance_m``; the route's end points are the snapped ones.
        """
        if start.level == goal.level:
            legs = [self._plan_leg(start.level, (start.x_m, start.y_m), (goal.x_m, goal.y_m),
                                   extra_blocked, None)]
        else:
            legs = self._plan_floors(start, goal, extra_blocked)
        self.legs = tuple(legs)
        waypoints: list[Waypoint] = []
        for leg in legs:
            waypoints.extend(Waypoint(x, y, leg.level) for x, y in leg.points)
        levels: list[int] = []
        for leg in legs:
            if not levels or levels[-1] != leg.level:
                levels.append(leg.level)
        return Route(
            waypoints=tuple(waypoints),
            length_m=float(sum(leg.length_m for leg in legs)),
            turns=int(sum(leg.turns for leg in legs)),
            levels=tuple(levels),
            reason=reason,
            destination=destination,
        )

    def _plan_leg(self, level: int, a: tuple[float, float], b: tuple[float, float],
                  extra_blocked: Sequence[tuple[float, float, float]], via: Connector | None) -> Leg:
        grids = self.grids(level)
        lvl = grids.level
        s = self._snap(grids, a[0], a[1], "start")
        t = self._snap(grids, b[0], b[1], "goal")
        extra = self._disc_cells(grids, extra_blocked, (s, t))
        path, _ = grids.search.path(s, t, field=self._field(level, t), extra_blocked=extra)
        search = grids.search
        if not len(path):
            for fraction in self.settings.fallback_radii:
                search = self._fallback(grids, fraction)
                s2 = self._snap(grids, a[0], a[1], "start", search.free)
                t2 = self._snap(grids, b[0], b[1], "goal", search.free)
                extra2 = self._disc_cells(grids, extra_blocked, (s2, t2), fraction)
                path, _ = search.path(s2, t2, extra_blocked=extra2)
                if len(path):
                    break
        if not len(path):
            raise PlanningError(
                f"no route on level {level} from ({a[0]:.2f}, {a[1]:.2f}) to ({b[0]:.2f}, {b[1]:.2f}): "
                "walls, closed doors or obstacles separate them; check the map or choose another place"
            )
        free = search.free
        if len(extra):
            free = free.copy()
            free.ravel()[extra] = False
        relaxed = self._fallback(grids, self.settings.smooth_radius_fraction).free \
            if search is grids.search else free
        if len(extra):
            relaxed = relaxed.copy()
            relaxed.ravel()[extra] = False
        bare = None
        if self.settings.tiny_leg_m > 0:
            bare = self._fallback(grids, 0.0).free
            if len(extra):
                bare = bare.copy()
                bare.ravel()[extra] = False
        cells = prune_path(free, path, relaxed=relaxed,
                           min_leg_cells=self.settings.min_leg_m / lvl.resolution_m,
                           straight_rad=math.radians(self.settings.turn_min_deg),
                           bare=bare, tiny_leg_cells=self.settings.tiny_leg_m / lvl.resolution_m)
        points = [lvl.centre_of(int(r), int(c)) for r, c in cells]
        # unsnapped ends keep the exact requested point (it lies in the same free cell)
        if lvl.cell_of(*a) == (int(cells[0][0]), int(cells[0][1])):
            points[0] = a
        if lvl.cell_of(*b) == (int(cells[-1][0]), int(cells[-1][1])):
            points[-1] = b
        if len(points) == 1:
            points = [points[0], points[0]]
        pts = tuple((float(x), float(y)) for x, y in points)
        return Leg(level, pts, polyline_length(pts),
                   count_turns(pts, math.radians(self.settings.turn_min_deg), self.settings.turn_merge_m),
                   via)

    def _disc_cells(self, grids: _LevelGrids, discs: Sequence[tuple[float, float, float]],
                    keep_clear: Sequence[tuple[int, int]], fraction: float = 1.0) -> np.ndarray:
        if not discs:
            return np.empty(0, dtype=np.int64)
        lvl = grids.level
        res = lvl.resolution_m
        margin = self.settings.safety_radius_m * fraction
        cell_discs = []
        for x, y, r in discs:
            rc = (y - lvl.origin_y_m) / res - 0.5
            cc = (x - lvl.origin_x_m) / res - 0.5
            full = (r + margin) / res
            bare = r / res
            # an obstacle whose clearance disc covers the user or the goal is avoided bare
            if any((kr - rc) ** 2 + (kc - cc) ** 2 <= full**2 for kr, kc in keep_clear):
                cell_discs.append((rc, cc, bare))
            else:
                cell_discs.append((rc, cc, full))
        return blocked_disc_cells(lvl.shape, cell_discs, keep_clear)

    # ------------------------------------------------------------ multi-floor
    def _distance_m(self, level: int, a: tuple[float, float], b_cell: tuple[int, int]) -> float:
        """Grid distance (m) on the static grid from point ``a`` to the cell ``b_cell``."""
        grids = self.grids(level)
        try:
            s = self._snap(grids, a[0], a[1], "point")
        except PlanningError:
            return math.inf
        fld = self._field(level, b_cell)
        width = grids.search.cols + 2
        return float(fld[(s[0] + 1) * width + s[1] + 1]) * grids.level.resolution_m

    def _plan_floors(self, start: Waypoint, goal: Waypoint,
                     extra_blocked: Sequence[tuple[float, float, float]]) -> list[Leg]:
        self._snap(self.grids(start.level), start.x_m, start.y_m, "start")  # clear refusals first
        self._snap(self.grids(goal.level), goal.x_m, goal.y_m, "goal")
        conns = [c for c in self.smap.connectors if len(c.levels) >= 2]
        usable = [c for c in conns if connector_usable(self.settings, c)]
        legs = self._route_through(start, goal, usable, extra_blocked)
        if legs is not None:
            return legs
        if len(usable) < len(conns) and self._route_through(start, goal, conns, ()) is not None:
            raise PlanningError(
                f"no route from level {start.level} to level {goal.level} without stairs; "
                "allow stairs (avoid_stairs off) or add an elevator to the map"
            )
        raise PlanningError(
            f"no route from level {start.level} to level {goal.level}: no elevator or stairs joins "
            "them where both ends can walk to it; add a connector with 'isana map connect'"
        )

    def _route_through(self, start: Waypoint, goal: Waypoint, conns: list[Connector],
                       extra_blocked: Sequence[tuple[float, float, float]]) -> list[Leg] | None:
        # the connectors' cells per level, then the cheapest chain (floors.cheapest_chain)
        nodes_on: dict[int, list[int]] = {}
        cells: dict[tuple[int, int], tuple[int, int]] = {}
        for i, c in enumerate(conns):
            for lv in c.levels:
                if lv not in self.smap.level_numbers:
                    continue
                try:
                    cells[(i, lv)] = self._snap(self.grids(lv), c.x_m, c.y_m, f"connector '{c.name}'")
                except PlanningError:
                    continue
                nodes_on.setdefault(lv, []).append(i)
        goal_grids = self.grids(goal.level)
        goal_cell = self._snap(goal_grids, goal.x_m, goal.y_m, "goal")
        chain = cheapest_chain(start, goal, conns, cells, nodes_on, goal_cell=goal_cell,
                               distance_m=self._distance_m,
                               ride=lambda c, lv_from, lv_to: ride_cost(self.settings, c, lv_from, lv_to))
        if chain is None:
            return None
        # walk the chain: consecutive nodes on one level form a leg; a level change is a ride
        legs: list[Leg] = []
        pos_level, pos_xy = start.level, (start.x_m, start.y_m)
        blocked = extra_blocked
        for node in chain[1:]:
            if node == ("G",):
                legs.append(self._plan_leg(pos_level, pos_xy, (goal.x_m, goal.y_m), blocked, None))
                break
            ci, lv = node
            c = conns[ci]
            if lv == pos_level:
                legs.append(self._plan_leg(pos_level, pos_xy, (c.x_m, c.y_m), blocked, None))
                pos_xy = (c.x_m, c.y_m)
                blocked = ()
            else:
                last = legs[-1]
                legs[-1] = Leg(last.level, last.points, last.length_m, last.turns, c)
                pos_level = lv
        return _merge_pass_through(legs, math.radians(self.settings.turn_min_deg), self.settings.turn_merge_m)


def _merge_pass_through(legs: list[Leg], min_turn_rad: float, merge_m: float) -> list[Leg]:
    """Join consecutive legs on one level (walking past a connector without riding it)."""
    out: list[Leg] = []
    for leg in legs:
        if out and out[-1].level == leg.level and out[-1].via is None:
            prev = out[-1]
            pts = prev.points + leg.points[1:]
            out[-1] = Leg(leg.level, pts, polyline_length(pts), count_turns(pts, min_turn_rad, merge_m),
                          leg.via)
        else:
            out.append(leg)
    return out
