"""TrackStage: tracks in the map frame; only confirmed standing obstacles are remembered."""

from __future__ import annotations

from isana.tracking.stage import MemorySettings, TrackStage, blocking_discs, covering_discs
from isana.types import NS_PER_S, Obstacle, Pose

POSE = Pose(0.0, 0.0, 0.0, 1)
CHAIR = Obstacle(x_m=0.0, z_m=2.0, width_m=0.5, length_m=0.5, bottom_m=0, top_m=0.9,
                 head_level=False, map_x_m=2.0, map_y_m=0.0)


def test_a_standing_obstacle_is_remembered_once_confirmed_and_forgotten_later():
    stage = TrackStage(memory=MemorySettings(obstacle_memory_s=10.0))
    for i in range(6):
        tracks = stage.update([CHAIR], POSE, i * NS_PER_S // 5)
    assert any(t.confirmed for t in tracks)
    discs = stage.remembered(1)
    assert discs and all(abs(x - 2.0) < 0.5 for x, _y, _r in discs)
    assert stage.remembered(2) == []
    stage.update([], POSE, 20 * NS_PER_S)
    assert stage.remembered(1) == []


def test_an_unconfirmed_obstacle_is_not_remembered():
    stage = TrackStage()
    stage.update([CHAIR], POSE, 0)
    assert stage.remembered(1) == []


def test_a_long_thin_obstacle_is_covered_by_several_small_discs():
    sign = Obstacle(x_m=0.0, z_m=2.0, width_m=2.0, length_m=0.2, bottom_m=0, top_m=1,
                    head_level=False, map_x_m=2.0, map_y_m=0.0)
    discs = covering_discs(sign, POSE)
    assert len(discs) >= 5 and max(r for *_xy, r in discs) < 0.3
    # a blocking disc around the sign becomes its covering discs; a predicted one stays as is
    assert len(blocking_discs([sign], POSE, [(2.0, 0.0, 1.0)])) == len(discs)
    assert blocking_discs([sign], POSE, [(9.0, 9.0, 0.5)]) == [(9.0, 9.0, 0.5)]
