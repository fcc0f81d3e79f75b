"""Path planning: inflated traversable grid, exact A*, cognitive waypoints, multi-floor routes
and the re-planning policy (the paper's sections 5, 5.3 and 7.3)."""

from isana.planning.astar import GridSearch, octile_distance
from isana.planning.planner import Leg, PlannerSettings, RoutePlanner
from isana.planning.prune import count_turns, line_of_sight, prune_path
from isana.planning.replan import Assessment, Decision, ReplanPolicy, obstacle_discs

__all__ = [
    "Assessment",
    "Decision",
    "GridSearch",
    "Leg",
    "PlannerSettings",
    "ReplanPolicy",
    "RoutePlanner",
    "count_turns",
    "line_of_sight",
    "obstacle_discs",
    "octile_distance",
    "prune_path",
]
