"""Boxes the edge of the view cuts are marked truncated; boxes in full view are not (issue 19)."""

from __future__ import annotations

import math

from isana.perception.detector import ObstacleDetector
from isana.perception.synthetic import Box, Cylinder, Scene
from tests.perception.test_detector import KINECT, depth_mm


def test_a_counter_running_out_of_view_is_truncated_and_a_person_ahead_is_not() -> None:
    scene = Scene((Box(-2.0, 2.5, 1.2, 0.3, 0.0, 0.9),  # a counter from far left into the view
                   Cylinder(0.3, 3.0, 0.25, 0.0, 1.75)),  # a person ahead, all of them in view
                  camera_height_m=1.4, pitch_rad=math.radians(15))
    result = ObstacleDetector().detect(depth_mm(scene, noise_seed=2), KINECT, depth_scale_m=0.001)
    by_side = {o.x_m < -0.3: o for o in result.obstacles}
    assert len(result.obstacles) == 2
    assert by_side[True].truncated
    assert not by_side[False].truncated


def test_a_table_cut_by_the_bottom_of_the_image_is_truncated() -> None:
    # Camera 1.5 m up, 25° down: the lowest image row meets a 0.75 m table top about 0.7 m ahead.
    scene = Scene((Box(0.0, 0.9, 0.4, 0.4, 0.0, 0.75),), camera_height_m=1.5, pitch_rad=math.radians(25))
    result = ObstacleDetector().detect(depth_mm(scene, noise_seed=3), KINECT, depth_scale_m=0.001)
    assert len(result.obstacles) == 1 and result.obstacles[0].truncated
    far = Scene((Box(0.0, 2.2, 0.3, 0.2, 0.0, 0.75),), camera_height_m=1.5, pitch_rad=math.radians(25))
    seen = ObstacleDetector().detect(depth_mm(far, noise_seed=3), KINECT, depth_scale_m=0.001)
    assert len(seen.obstacles) == 1 and not seen.obstacles[0].truncated
