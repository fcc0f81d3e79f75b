"""Control-point alignment of odometry to the map and place lookup with hysteresis (pure).

- :mod:`~isana.localization.align`: least-squares rigid (or similarity) transform from control
  points, solved by SVD with a reflection guard (paper §4.3, eqs. (1)–(6)).
- :mod:`~isana.localization.place`: the place a map-frame pose is in, location events on change,
  "where am I" and "what is around" answers.
- :mod:`~isana.localization.trajectory`: absolute trajectory error against ground truth (§7.1).
"""

from isana.localization.align import Alignment, ControlPoint, align_control_points, align_points
from isana.localization.place import (
    MapPoint,
    PlaceSettings,
    PlaceTracker,
    format_distance,
    locate_spoken_place,
    region_name,
)
from isana.localization.trajectory import Trajectory, TrajectoryError, associate, evaluate_ape

__all__ = [
    "Alignment",
    "ControlPoint",
    "MapPoint",
    "PlaceSettings",
    "PlaceTracker",
    "Trajectory",
    "TrajectoryError",
    "align_control_points",
    "align_points",
    "associate",
    "evaluate_ape",
    "format_distance",
    "locate_spoken_place",
    "region_name",
]
