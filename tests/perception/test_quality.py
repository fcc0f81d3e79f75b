"""The issue's quality numbers on random ray-cast rooms with Kinect-like noise."""

from __future__ import annotations

import numpy as np
import pytest

from isana.perception.detector import DetectionSettings, ObstacleDetector
from isana.perception.evaluation import MatchScore, score_obstacles
from isana.perception.synthetic import add_kinect_noise, random_scene, render_depth, visible_truth
from isana.types import Intrinsics

KINECT = Intrinsics(640, 480, 585.0, 585.0, 320.0, 240.0)
TANGO = Intrinsics(224, 172, 210.0, 210.0, 111.5, 85.5)


def score_rooms(n: int, intrinsics: Intrinsics, seed: int) -> MatchScore:
    rng = np.random.default_rng(seed)
    total = MatchScore()
    for k in range(n):
        scene = random_scene(rng)
        depth_m, label, cosine = render_depth(scene, intrinsics)
        noisy = add_kinect_noise(depth_m, cosine, rng)
        truths = visible_truth(scene, intrinsics, depth_m, label, cosine)
        result = ObstacleDetector(DetectionSettings(camera_height_m=scene.camera_height_m)).detect(
            noisy, intrinsics, depth_scale_m=0.001, roll_rad=scene.roll_rad, pitch_rad=scene.pitch_rad)
        total.merge(score_obstacles(result.obstacles, truths, tag=f"room {k}"))
    return total


def assert_meets_the_issue(score: MatchScore) -> None:
    assert score.truths >= 10
    assert score.recall >= 0.95, score.missed
    assert score.precision >= 0.90, score.false
    assert score.head_level_wrong == 0
    assert max(score.top_errors_m) <= 0.2
    assert max(score.lateral_errors_m) <= 0.15


def test_random_rooms_meet_the_recall_precision_and_error_targets() -> None:
    assert_meets_the_issue(score_rooms(8, KINECT, seed=20261212))


def test_tango_size_frames_meet_the_targets_too() -> None:
    assert_meets_the_issue(score_rooms(8, TANGO, seed=7))


@pytest.mark.slow
def test_two_hundred_random_rooms_meet_the_targets() -> None:
    assert_meets_the_issue(score_rooms(200, KINECT, seed=2026))


def test_the_scorer_counts_a_missed_object_and_a_false_box() -> None:
    from isana.perception.synthetic import ObjectTruth
    from isana.types import Obstacle

    truth = ObjectTruth(0, "person", 500, -0.2, 0.2, 2.0, 2.2, 0.1, 1.7, False)
    false_box = Obstacle(2.0, 3.0, 0.3, 0.3, 0.0, 1.0, False)
    score = score_obstacles([false_box], [truth])
    assert (score.truths, score.found, score.detections, score.true_detections) == (1, 0, 1, 0)
    assert score.recall == 0.0 and score.precision == 0.0
    hit = Obstacle(0.05, 2.1, 0.4, 0.3, 0.0, 1.65, False)
    good = score_obstacles([hit], [truth])
    assert good.recall == 1.0 and good.precision == 1.0
    assert good.lateral_errors_m == [pytest.approx(0.05)]
