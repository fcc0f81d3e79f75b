"""Perceiver: the map's walls are known structure, an unmapped box is an obstacle on the map."""

from __future__ import annotations

import math

import pytest

from isana.perception.perceiver import Perceiver, dilated_blocked


def _depth_at(demo_map, obstacles):
    from isana.io.sources.simulator import SimulatorSource
    from isana.sim.scene import scene_from_dict
    from isana.sim.walker import Walker

    walker = Walker(demo_map.level(1), 12.5, 2.5, math.pi)  # the lobby's west wall ~2 m ahead
    source = SimulatorSource(demo_map, scene_from_dict({"obstacles": obstacles}), walker)
    for _ in range(10):
        frame = source.next_frame()
        if frame.depth is not None and frame.pose is not None:
            return frame
    raise AssertionError("no depth frame")


def test_walls_are_masked_and_a_box_is_placed_on_the_map(demo_map):
    frame = _depth_at(demo_map, [])
    assert Perceiver(demo_map).perceive(frame.depth, frame.pose, frame.stamp_ns).obstacles == ()
    frame = _depth_at(demo_map, [{"kind": "box", "at": [11.5, 2.5], "level": 1}])
    seen = Perceiver(demo_map).perceive(frame.depth, frame.pose, frame.stamp_ns)
    assert len(seen.obstacles) == 1
    box = seen.obstacles[0]
    assert box.map_x_m == pytest.approx(11.5, abs=0.4) and box.map_y_m == pytest.approx(2.5, abs=0.4)


def test_without_a_map_the_walls_are_obstacles(demo_map):
    frame = _depth_at(demo_map, [])
    assert Perceiver(None).known_structure(frame.pose) is None
    assert Perceiver(None).perceive(frame.depth, frame.pose, frame.stamp_ns).obstacles


def test_the_mask_grows_walls_by_the_margin(demo_map):
    level = demo_map.level(1)
    assert dilated_blocked(level, 0.5).sum() > dilated_blocked(level, 0.0).sum()
