"""Depth to obstacles: points, de-skew, voxels, time-stamped maps, components, VFH (pure).

The integrator's entry points: :class:`ObstacleDetector` (one per depth stream) built from
:class:`DetectionSettings`, whose ``detect(depth, intrinsics, depth_scale_m=..., roll_rad=...,
pitch_rad=..., stamp_ns=...)`` returns a :class:`Detection`; :func:`obstacles_in_map_frame`
places its obstacles on the map. Conventions (pitch > 0 = tilted down) are in
:mod:`isana.perception.deskew`.
"""

from isana.perception.deskew import camera_to_user_rotation, tilt_from_up_vector
from isana.perception.detector import Detection, DetectionSettings, ObstacleDetector, obstacles_in_map_frame
from isana.perception.floor import FloorFit
from isana.perception.occupancy import OccupancyMap, VoxelGrid
from isana.perception.vfh import PolarHistogram

__all__ = [
    "Detection",
    "DetectionSettings",
    "FloorFit",
    "ObstacleDetector",
    "OccupancyMap",
    "PolarHistogram",
    "VoxelGrid",
    "camera_to_user_rotation",
    "obstacles_in_map_frame",
    "tilt_from_up_vector",
]
