"""The floor plane estimate itself (perception.floor_plane): grazing floors, walls, tables, priors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from isana.perception.floor_plane import FloorPlane, FloorTracker, estimate_floor_plane
from isana.perception.synthetic import Box, Scene, render_depth
from isana.types import Intrinsics

QVGA = Intrinsics(320, 240, 262.5, 262.5, 159.5, 119.5)


def grid(scene: Scene, k: Intrinsics = QVGA, stride: int = 8) -> np.ndarray:
    depth, _, _ = render_depth(scene, k)
    z = np.where(np.isfinite(depth) & (depth < 8), depth, 0.0)[::stride, ::stride]
    v, u = np.mgrid[0:k.height_px:stride, 0:k.width_px:stride]
    return np.stack([(u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z], axis=-1)


def test_a_grazing_floor_under_a_wall_is_found_exactly() -> None:
    # The simulator's view: 320×240, 10° down, a wall 3 m ahead, floor only in the lowest quarter.
    # (Its floor recedes fast; an edge test on raw depth steps used to drop every floor normal.)
    wall = Box(0.0, 3.2, 4.0, 0.1, 0.0, 2.6, kind="wall")
    scene = Scene((wall,), camera_height_m=1.2, pitch_rad=math.radians(10))
    plane = estimate_floor_plane(grid(scene), FloorPlane.from_pose(0.0, 0.0, 1.5))
    assert plane is not None and plane.seen
    roll, pitch = plane.roll_pitch_rad
    assert math.degrees(pitch) == pytest.approx(10.0, abs=0.2)
    assert math.degrees(roll) == pytest.approx(0.0, abs=0.2)
    assert plane.height_m == pytest.approx(1.2, abs=0.01)


def test_the_lowest_level_wins_over_a_big_table_top() -> None:
    table = Box(0.0, 2.0, 1.0, 0.8, 0.0, 0.75)
    scene = Scene((table,), camera_height_m=1.5, pitch_rad=math.radians(35))
    plane = estimate_floor_plane(grid(scene, Intrinsics(640, 480, 525.0, 525.0, 319.5, 239.5)),
                                 FloorPlane.from_pose(0.0, 0.0, 1.2))
    assert plane is not None
    assert plane.height_m == pytest.approx(1.5, abs=0.02)  # the floor, not the table 0.75 m below


def test_no_level_surface_gives_none_and_the_tracker_keeps_the_last_plane() -> None:
    tracker = FloorTracker()
    scene = Scene((), camera_height_m=0.9, pitch_rad=math.radians(20), roll_rad=math.radians(3))
    first = tracker.update(grid(scene), FloorPlane.from_pose(0.0, 0.0, 1.2))
    assert first.seen and first.height_m == pytest.approx(0.9, abs=0.01)
    wall = np.zeros((30, 40, 3))
    wall[..., 2] = 0.8  # a wall filling the view 0.8 m ahead
    v, u = np.mgrid[0:240:8, 0:320:8]
    wall[..., 0] = (u - QVGA.cx) / QVGA.fx * 0.8
    wall[..., 1] = (v - QVGA.cy) / QVGA.fy * 0.8
    assert estimate_floor_plane(wall, first) is None
    kept = tracker.update(wall, FloorPlane.from_pose(0.0, 0.0, 1.2))
    assert not kept.seen
    assert kept.height_m == pytest.approx(first.height_m, abs=1e-9)
    assert kept.roll_pitch_rad == pytest.approx(first.roll_pitch_rad, abs=1e-9)


def test_the_prior_carries_the_learned_correction_when_the_pose_changes() -> None:
    tracker = FloorTracker()
    seen = grid(Scene((), camera_height_m=1.3, pitch_rad=math.radians(12)))
    tracker.update(seen, FloorPlane.from_pose(0.0, 0.0, 1.2))
    # The source's pitch rises by 5° (the wearer looks down more) and the floor is out of view:
    # the kept plane is the new prior plus the learned correction (12° - 0° and 1.3 - 1.2 m).
    blind = np.zeros((30, 40, 3))
    kept = tracker.update(blind, FloorPlane.from_pose(0.0, math.radians(5), 1.2))
    assert not kept.seen
    assert math.degrees(kept.roll_pitch_rad[1]) == pytest.approx(17.0, abs=0.3)
    assert kept.height_m == pytest.approx(1.3, abs=0.02)
