"""The simulator as a frame source: timing, drift, determinism, the detector, and record → replay."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from isana.errors import UsageError
from isana.geometry import user_to_map
from isana.io.bags import BagRecorder, open_bag_source
from isana.io.sources import FrameSource, PoseDrift, SimSettings, SimulatorSource, Walker, load_scene
from isana.perception.detector import ObstacleDetector
from isana.sim import scene_from_dict
from tests.sim.rooms import box_room, one_level_map

NS = 1_000_000_000


def make_source(**settings: object) -> SimulatorSource:
    room = box_room(12.0, 6.0)
    scene = scene_from_dict(
        {
            "obstacles": [
                {"kind": "box", "at": [6.0, 3.0]},
                {"kind": "person", "path": [[9.0, 1.0], [9.0, 5.0]]},
            ]
        }
    )
    return SimulatorSource(one_level_map(room), scene, Walker(room, 2.0, 3.0, 0.0), SimSettings(**settings))


def test_the_simulator_is_a_frame_source_with_30_hz_pose_and_5_hz_depth() -> None:
    src = make_source()
    assert isinstance(src, FrameSource)
    frames = [src.next_frame() for _ in range(31)]
    assert [f.stamp_ns for f in frames[:4]] == [0, 33_333_333, 66_666_667, 100_000_000]
    assert frames[30].stamp_ns == NS
    assert [i for i, f in enumerate(frames) if f.depth is not None] == [0, 6, 12, 18, 24, 30]
    assert all(f.pose is not None and f.pose.stamp_ns == f.stamp_ns for f in frames)
    depth = frames[6].depth
    assert depth.depth.shape == (480, 640) and depth.depth.dtype == np.uint16 and depth.depth_scale_m == 0.001
    assert depth.intrinsics == SimSettings().intrinsics and depth.stamp_ns == frames[6].stamp_ns
    assert frames[0].pose.pitch_rad == pytest.approx(math.radians(10))  # tilt down = positive pitch
    assert src.stats.frames_read == 31 and src.stats.depth_frames == 6
    assert "640×480 depth at 5 Hz, pose at 30 Hz" in src.describe()


def test_iteration_stops_after_the_duration_and_close_stops_it() -> None:
    src = make_source()
    src.duration_s = 2.0
    frames = list(src)
    assert len(frames) == 61 and frames[-1].stamp_ns == 2 * NS
    src.close()
    with pytest.raises(UsageError, match="closed"):
        src.next_frame()


def test_the_walker_is_steered_between_frames() -> None:
    src = make_source()
    src.next_frame()
    src.walker.apply("up")
    assert src.next_frame().pose.x_m == pytest.approx(2.7)
    for _ in range(30):
        src.walker.follow(4.0, 3.0, src.settings.pose_period_s)
        frame = src.next_frame()
    assert frame.pose.x_m == pytest.approx(3.7)


def test_two_runs_give_identical_frames() -> None:
    def run() -> list[tuple[int, float, float, bytes | None]]:
        src = make_source()
        out = []
        for _ in range(40):
            f = src.next_frame()
            src.walker.follow(8.0, 2.0, src.settings.pose_period_s)
            out.append(
                (f.stamp_ns, f.pose.x_m, f.pose.yaw_rad, None if f.depth is None else f.depth.depth.tobytes())
            )
        return out

    assert run() == run()


def test_drifting_poses_start_in_the_odometry_frame_the_alignment_recovers() -> None:
    drift = PoseDrift(theta_rad=0.5, tx_m=3.0, ty_m=-1.0)
    src = make_source(drift=drift)
    first = src.next_frame().pose
    truth = src.true_pose()
    # map = R(theta)·odom + t
    c, s = math.cos(0.5), math.sin(0.5)
    assert (c * first.x_m - s * first.y_m + 3.0, s * first.x_m + c * first.y_m - 1.0) == pytest.approx(
        (truth.x_m, truth.y_m)
    )
    assert first.yaw_rad == pytest.approx(truth.yaw_rad - 0.5)
    for _ in range(60):
        src.walker.follow(6.0, 3.0, src.settings.pose_period_s)
        odom = src.next_frame().pose
    truth = src.true_pose()
    assert (c * odom.x_m - s * odom.y_m + 3.0, s * odom.x_m + c * odom.y_m - 1.0) == pytest.approx(
        (truth.x_m, truth.y_m), abs=1e-9
    )


def test_heading_drift_and_scale_make_odometry_wander_from_the_truth() -> None:
    src = make_source(drift=PoseDrift(yaw_drift_deg_per_min=60.0, scale=1.05))
    src.next_frame()
    for _ in range(90):
        src.walker.follow(5.0, 3.0, src.settings.pose_period_s)
        pose = src.next_frame().pose
    walked = src.walker.distance_m
    assert walked == pytest.approx(3.0)
    assert math.hypot(pose.x_m - 2.0, pose.y_m - 3.0) == pytest.approx(1.05 * walked, rel=1e-3)
    assert pose.yaw_rad == pytest.approx(math.radians(3.0), abs=1e-3)  # 60°/min for 3 s


def test_the_detector_finds_a_rendered_box_where_it_was_put() -> None:
    src = make_source()
    frame = src.next_frame()
    pose = frame.pose
    detection = ObstacleDetector().detect(
        frame.depth.depth,
        frame.depth.intrinsics,
        depth_scale_m=0.001,
        pitch_rad=pose.pitch_rad,
        camera_height_m=src.settings.camera_height_m,
    )
    assert detection.obstacles, "the box 4 m ahead was not found"
    nearest = min(detection.obstacles, key=lambda o: o.range_m)
    x_map, y_map = user_to_map(pose, nearest.x_m, nearest.z_m)
    # the footprint centre of what is seen (the box's front half) lies within the box's footprint ± 0.3 m
    assert abs(x_map - 6.0) <= 0.4 and abs(y_map - 3.0) <= 0.3
    assert nearest.top_m == pytest.approx(0.6, abs=0.15) and not nearest.head_level


def test_the_detector_finds_the_demo_buildings_chair_and_head_level_sign(repo_root: Path) -> None:
    from isana.io.mapfile import load_map

    smap = load_map(repo_root / "maps" / "demo" / "building.json")
    scene = load_scene(repo_root / "maps" / "demo" / "scene.json")
    level = smap.level(6)
    detector = ObstacleDetector()
    for kind, start, yaw in (("chair", (28.6, 13.0), math.pi / 2), ("sign", (15.0, 24.8), 0.0)):
        src = SimulatorSource(smap, scene, Walker(level, *start, yaw))
        frame = src.next_frame()
        (truth,) = [b for b in src.scene_obstacles_at(frame.stamp_ns) if b.kind == kind]
        det = detector.detect(
            frame.depth.depth, frame.depth.intrinsics, depth_scale_m=0.001, pitch_rad=frame.pose.pitch_rad
        )
        placed = [(*user_to_map(frame.pose, o.x_m, o.z_m), o) for o in det.obstacles]
        near = [(x, y, o) for x, y, o in placed if math.hypot(x - truth.x_m, y - truth.y_m) < 0.6]
        assert near, f"the {kind} at ({truth.x_m}, {truth.y_m}) was not detected: {placed}"
        assert near[0][2].head_level == (kind == "sign")


def test_a_simulated_walk_records_and_replays_frame_for_frame(tmp_path: Path) -> None:
    src = make_source()
    frames = []
    with BagRecorder(tmp_path / "walk.bag") as rec:
        for _ in range(61):
            f = src.next_frame()
            frames.append(f)
            rec.write(f)
            src.walker.follow(8.0, 4.0, src.settings.pose_period_s)
    with open_bag_source(tmp_path / "walk.bag") as replay:
        back = list(replay)
    assert [f.stamp_ns for f in back] == [f.stamp_ns for f in frames]
    for a, b in zip(frames, back):
        assert (a.depth is None) == (b.depth is None)
        assert b.pose.x_m == pytest.approx(a.pose.x_m) and b.pose.yaw_rad == pytest.approx(a.pose.yaw_rad)
        assert b.pose.pitch_rad == pytest.approx(a.pose.pitch_rad)
        if a.depth is not None:
            assert np.array_equal(a.depth.depth, b.depth.depth)


def test_a_walker_on_a_level_the_map_lacks_is_refused() -> None:
    room, other = box_room(), box_room(level=3)
    with pytest.raises(UsageError, match="level 3, which the map does not have"):
        SimulatorSource(one_level_map(room), None, Walker(other, 2.0, 3.0))


def test_with_obstacles_blocking_the_walker_stops_at_the_scene_box() -> None:
    src = make_source(obstacles_block=True)
    src.next_frame()
    for _ in range(150):
        src.walker.follow(10.0, 3.0, src.settings.pose_period_s)
        src.next_frame()
    assert src.walker.x_m < 6.0 - 0.3 - src.walker.radius_m + 0.05  # stopped by the box at x = 6 (0.6 m wide)
    unblocked = make_source()
    unblocked.next_frame()
    for _ in range(150):
        unblocked.walker.follow(10.0, 3.0, unblocked.settings.pose_period_s)
        unblocked.next_frame()
    assert unblocked.walker.x_m > 6.5


def test_depth_noise_and_dropouts_are_deterministic_and_grow_with_range() -> None:
    clean = make_source().next_frame().depth.depth.astype(int)
    noisy_a = make_source(depth_noise_m_per_m2=0.002, dropout_fraction=0.05, noise_seed=7).next_frame()
    noisy_b = make_source(depth_noise_m_per_m2=0.002, dropout_fraction=0.05, noise_seed=7).next_frame()
    other = make_source(depth_noise_m_per_m2=0.002, dropout_fraction=0.05, noise_seed=8).next_frame()
    a = noisy_a.depth.depth.astype(int)
    assert np.array_equal(a, noisy_b.depth.depth) and not np.array_equal(a, other.depth.depth)
    both = (a > 0) & (clean > 0)
    dropped = ((a == 0) & (clean > 0)).sum() / (clean > 0).sum()
    assert 0.04 < dropped < 0.06
    err = np.abs(a - clean)[both] / 1000.0
    z = clean[both] / 1000.0
    near, far = err[z < 2.5], err[z > 5.0]
    assert near.size and far.size
    assert np.median(far) > 3 * np.median(near)
    with pytest.raises(UsageError, match=r"dropout fraction 1\.5 must be in"):
        SimSettings(dropout_fraction=1.5)


def test_control_points_taken_on_a_drifting_walk_let_the_alignment_recover_the_map(tmp_path: Path) -> None:
    from isana.localization.align import align_points

    src = make_source(drift=PoseDrift(theta_rad=-0.7, tx_m=1.5, ty_m=2.5))
    with pytest.raises(UsageError, match="no frame yet"):
        src.control_point()
    rows = []
    for target in ((5.0, 2.0), (9.0, 4.5), (3.0, 4.0)):
        for _ in range(200):
            src.walker.follow(*target, src.settings.pose_period_s)
            src.next_frame()
        rows.append(src.control_point())
    result = align_points([(r[0], r[1]) for r in rows], [(r[2], r[3]) for r in rows])
    assert result.theta_rad == pytest.approx(-0.7, abs=1e-6)
    assert (result.tx_m, result.ty_m) == pytest.approx((1.5, 2.5), abs=1e-6)
