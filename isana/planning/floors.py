"""Multi-floor routing: which connectors a route walks to and rides, chosen by Dijkstra on
walking-equivalent metres (the paper's intermediate destinations, section 6.1).

The graph's nodes are ``("S",)`` (the start), ``("G",)`` (the goal) and ``(connector index,
level)``; walking between nodes on one level costs the grid distance, riding a connector between
two of its levels costs :func:`ride_cost`. :class:`~isana.planning.planner.RoutePlanner` supplies
the grid distances and turns the cheapest chain into legs.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from isana.mapping.model import Connector

if TYPE_CHECKING:
    from isana.planning.planner import PlannerSettings
    from isana.types import Waypoint

__all__ = [
    "cheapest_chain",
    "connector_usable",
    "ride_cost",
]

Node = tuple[Any, ...]
"""A node of the connector graph: ``("S",)``, ``("G",)`` or ``(connector index, level)``."""


def connector_usable(settings: PlannerSettings, c: Connector) -> bool:
    """Whether the user's preferences allow riding ``c`` (no stairs with ``avoid_stairs``)."""
    return not (settings.avoid_stairs and c.kind == "stairs")


def ride_cost(settings: PlannerSettings, c: Connector, from_level: int, to_level: int) -> float:
    """The walking distance (m) a ride on ``c`` from one level to another is worth."""
    if c.kind == "elevator":
        return settings.elevator_cost_m
    order = sorted(c.levels)
    try:
        span = abs(order.index(to_level) - order.index(from_level))
    except ValueError:
        span = abs(to_level - from_level)
    return settings.stairs_cost_m_per_level * max(1, span)


def cheapest_chain(start: Waypoint, goal: Waypoint, conns: Sequence[Connector],
                   cells: dict[tuple[int, int], tuple[int, int]], nodes_on: dict[int, list[int]],
                   *, goal_cell: tuple[int, int],
                   distance_m: Callable[[int, tuple[float, float], tuple[int, int]], float],
                   ride: Callable[[Connector, int, int], float]) -> list[Node] | None:
    """The cheapest chain of nodes from ``("S",)`` to ``("G",)``, or None when the goal is cut off.

    ``cells[(i, level)]`` is connector ``i``'s free cell on that level (reachable connectors only),
    ``nodes_on[level]`` the connectors with a cell there; ``distance_m(level, point, cell)`` is the
    walking distance on a level (``inf`` when cut off) and ``ride(c, from, to)`` a ride's cost.
    """
    dist: dict[Node, float] = {("S",): 0.0}
    prev: dict[Node, Node] = {}
    heap: list[tuple[float, Node]] = [(0.0, ("S",))]
    done: set[Node] = set()
    while heap:
        d, node = heapq.heappop(heap)
        if node in done:
            continue
        done.add(node)
        if node == ("G",):
            break
        if node == ("S",):
            level, here = start.level, (start.x_m, start.y_m)
        else:
            ci, level = node
            here = (conns[ci].x_m, conns[ci].y_m)
        nbrs: list[tuple[Node, float]] = []
        for j in nodes_on.get(level, []):
            if node != ("S",) and j == node[0]:
                continue
            nbrs.append(((j, level), distance_m(level, here, cells[(j, level)])))
        if level == goal.level:
            nbrs.append((("G",), distance_m(level, here, goal_cell)))
        if node != ("S",):
            ci, level = node
            for lv in conns[ci].levels:
                if lv != level and (ci, lv) in cells:
                    nbrs.append(((ci, lv), ride(conns[ci], level, lv)))
        for nb, w in nbrs:
            if not math.isfinite(w):
                continue
            nd = d + w
            if nd < dist.get(nb, math.inf) - 1e-9:
                dist[nb] = nd
                prev[nb] = node
                heapq.heappush(heap, (nd, nb))
    if ("G",) not in done:
        return None
    chain: list[Node] = [("G",)]
    while chain[-1] != ("S",):
        chain.append(prev[chain[-1]])
    chain.reverse()
    return chain
