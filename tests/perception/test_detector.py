"""ObstacleDetector on ray-cast scenes whose answer is known."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.errors import DepthError, UsageError
from isana.perception.deskew import camera_to_user_rotation
from isana.perception.detector import DetectionSettings, ObstacleDetector, obstacles_in_map_frame
from isana.perception.reference import ReferenceDetector
from isana.perception.synthetic import Box, Cylinder, Scene, add_kinect_noise, random_scene, render_depth
from isana.types import Intrinsics, Obstacle, Pose

KINECT = Intrinsics(640, 480, 585.0, 585.0, 320.0, 240.0)
SMALL = Intrinsics(160, 120, 146.0, 146.0, 80.0, 60.0)


def depth_mm(scene: Scene, intrinsics: Intrinsics = KINECT, noise_seed: int | None = None) -> np.ndarray:
    depth_m, _, cosine = render_depth(scene, intrinsics)
    if noise_seed is not None:
        return add_kinect_noise(depth_m, cosine, np.random.default_rng(noise_seed))
    out = np.where(np.isfinite(depth_m) & (depth_m < 8.0), np.round(depth_m * 1000), 0)
    return out.astype(np.uint16)


def detect(scene: Scene, intrinsics: Intrinsics = KINECT, noise_seed: int | None = None, **overrides):
    settings_ = DetectionSettings(camera_height_m=scene.camera_height_m, **overrides)
    return ObstacleDetector(settings_).detect(depth_mm(scene, intrinsics, noise_seed), intrinsics,
                                              depth_scale_m=0.001, roll_rad=scene.roll_rad,
                                              pitch_rad=scene.pitch_rad, stamp_ns=123)


def test_a_box_ahead_is_one_obstacle_with_its_place_and_height() -> None:
    scene = Scene((Box(0.5, 2.5, 0.3, 0.2, 0.0, 0.8),), camera_height_m=1.2, pitch_rad=math.radians(15))
    result = detect(scene)
    assert len(result.obstacles) == 1
    box = result.obstacles[0]
    assert box.x_m == pytest.approx(0.5, abs=0.1)
    assert box.z_m - box.length_m / 2 == pytest.approx(2.3, abs=0.1)  # the visible front face
    assert box.width_m == pytest.approx(0.6, abs=0.15)
    assert box.bottom_m == 0.0
    assert box.top_m == pytest.approx(0.8, abs=0.1)
    assert not box.head_level
    assert box.stamp_ns == 123


@settings(max_examples=15, deadline=None)
@given(height=st.floats(1.0, 1.5), tilt_deg=st.floats(0.0, 30.0), roll_deg=st.floats(-8.0, 8.0))
def test_the_floor_alone_is_never_an_obstacle(height: float, tilt_deg: float, roll_deg: float) -> None:
    scene = Scene((), camera_height_m=height, pitch_rad=math.radians(tilt_deg),
                  roll_rad=math.radians(roll_deg))
    result = detect(scene, SMALL)
    assert result.obstacles == ()
    assert not result.horizontal.occupied.any()


def test_the_floor_estimate_absorbs_a_wrong_tilt_and_height() -> None:
    scene = Scene((Cylinder(0.0, 3.0, 0.25, 0.0, 1.7),), camera_height_m=1.3, pitch_rad=math.radians(10))
    depth = depth_mm(scene, noise_seed=3)
    # Told 7° and 1.2 m instead of 10° and 1.3 m: 5 m away the floor would sit 0.36 m too high.
    wrong = {"depth_scale_m": 0.001, "pitch_rad": math.radians(7), "camera_height_m": 1.2}
    refined = ObstacleDetector().detect(depth, KINECT, **wrong)
    assert refined.floor_seen
    assert math.degrees(refined.pitch_rad) == pytest.approx(10.0, abs=0.3)
    assert refined.camera_height_m == pytest.approx(1.3, abs=0.02)
    assert [round(o.x_m, 1) for o in refined.obstacles] == [0.0]
    assert refined.obstacles[0].top_m == pytest.approx(1.7, abs=0.15)
    # The older, small refinement alone still absorbs this 3° (it is capped at 4°).
    small = ObstacleDetector(DetectionSettings(estimate_floor=False)).detect(depth, KINECT, **wrong)
    assert small.floor.applied and small.floor.tilt_error_deg == pytest.approx(3.0, abs=0.5)
    trusting = ObstacleDetector(DetectionSettings(estimate_floor=False, refine_floor=False)).detect(
        depth, KINECT, **wrong)
    assert len(trusting.obstacles) > 1 or trusting.obstacles[0].width_m > 1.0  # the floor leaks in


def test_a_far_wrong_prior_is_corrected_from_the_floor() -> None:
    # The detect command's default prior (1.2 m, level) on a camera at 0.6 m tilted 30° down.
    scene = Scene((Box(0.0, 2.0, 0.3, 0.3, 0.0, 0.4),), camera_height_m=0.6, pitch_rad=math.radians(30),
                  roll_rad=math.radians(6))
    result = ObstacleDetector().detect(depth_mm(scene, noise_seed=5), KINECT, depth_scale_m=0.001)
    assert result.floor_seen
    assert result.camera_height_m == pytest.approx(0.6, abs=0.03)
    assert math.degrees(result.pitch_rad) == pytest.approx(30.0, abs=0.5)
    assert math.degrees(result.roll_rad) == pytest.approx(6.0, abs=0.5)
    assert len(result.obstacles) == 1 and result.obstacles[0].top_m == pytest.approx(0.4, abs=0.12)


def test_no_floor_in_view_keeps_the_last_good_plane_and_says_so() -> None:
    detector = ObstacleDetector()
    seen = detector.detect(depth_mm(Scene((), camera_height_m=1.1, pitch_rad=math.radians(20)), noise_seed=1),
                           KINECT, depth_scale_m=0.001)
    assert seen.floor_seen and seen.camera_height_m == pytest.approx(1.1, abs=0.03)
    wall = np.full((480, 640), 800, np.uint16)  # a wall 0.8 m ahead fills the view
    blind = detector.detect(wall, KINECT, depth_scale_m=0.001)
    assert not blind.floor_seen
    assert blind.camera_height_m == pytest.approx(seen.camera_height_m, abs=1e-6)
    assert blind.pitch_rad == pytest.approx(seen.pitch_rad, abs=1e-6)
    assert blind.as_json("w.png")["floor_seen"] is False


def test_a_hanging_sign_is_head_level_and_a_person_is_not() -> None:
    scene = Scene((Box(-0.6, 2.5, 0.3, 0.05, 1.3, 1.6, kind="sign"), Cylinder(0.7, 3.0, 0.22, 0.0, 1.75)),
                  camera_height_m=1.4, pitch_rad=math.radians(5))
    result = detect(scene, noise_seed=1)
    by_side = {o.x_m < 0: o for o in result.obstacles}
    assert len(result.obstacles) == 2
    assert by_side[True].head_level
    assert by_side[True].bottom_m == pytest.approx(1.3, abs=0.1)
    assert not by_side[False].head_level
    assert by_side[False].top_m == pytest.approx(1.75, abs=0.15)


def test_a_sign_above_a_table_is_its_own_head_level_obstacle() -> None:
    scene = Scene((Box(0.0, 2.5, 0.5, 0.4, 0.0, 0.75), Box(0.0, 2.6, 0.3, 0.05, 1.4, 1.7, kind="sign")),
                  camera_height_m=1.3, pitch_rad=math.radians(10))
    result = detect(scene, noise_seed=2)
    assert sorted(o.head_level for o in result.obstacles) == [False, True]
    sign = next(o for o in result.obstacles if o.head_level)
    assert sign.bottom_m == pytest.approx(1.4, abs=0.1)
    assert sign.top_m == pytest.approx(1.7, abs=0.15)


def test_a_person_partly_hidden_behind_a_sign_is_not_cut_in_two() -> None:
    scene = Scene((Box(0.0, 1.2, 0.35, 0.05, 1.15, 1.5, kind="sign"), Cylinder(0.0, 3.0, 0.25, 0.0, 1.8)),
                  camera_height_m=1.35, pitch_rad=math.radians(5))
    result = detect(scene, noise_seed=4)
    far = [o for o in result.obstacles if o.z_m > 2.0]
    assert len(far) == 1
    assert far[0].bottom_m == 0.0 and not far[0].head_level


def test_nothing_beyond_the_range_is_reported() -> None:
    scene = Scene((Box(0.0, 6.5, 0.5, 0.3, 0.0, 1.0), Box(0.0, 4.0, 0.2, 0.2, 0.0, 0.6)),
                  camera_height_m=1.2, pitch_rad=0.0)
    result = detect(scene)
    assert [round(o.z_m) for o in result.obstacles] == [4]
    assert all(o.range_m <= 5.0 for o in result.obstacles)
    shorter = detect(scene, max_range_m=3.0, min_range_m=0.2)
    assert shorter.obstacles == ()


def test_float_metres_and_millimetres_at_any_scale_give_the_same_obstacles() -> None:
    scene = Scene((Box(0.4, 2.0, 0.3, 0.3, 0.0, 0.9), Cylinder(-0.8, 3.5, 0.2, 0.0, 1.6)),
                  camera_height_m=1.2, pitch_rad=math.radians(10))
    mm = depth_mm(scene)
    detector = ObstacleDetector()
    kw = {"pitch_rad": scene.pitch_rad}
    from_mm = detector.detect(mm, KINECT, depth_scale_m=0.001, **kw).obstacles
    metres = np.where(mm > 0, mm / 1000.0, np.nan).astype(np.float32)
    from_m = detector.detect(metres, KINECT, depth_scale_m=0.001, **kw).obstacles
    tenth_mm = np.minimum(mm.astype(np.uint32) * 10, 65535).astype(np.uint16)
    from_tenths = detector.detect(tenth_mm, KINECT, depth_scale_m=0.0001, **kw).obstacles
    assert len(from_mm) == 2
    assert from_m == from_mm
    assert from_tenths == from_mm


def test_invalid_depths_are_ignored() -> None:
    scene = Scene((Box(0.0, 2.0, 0.3, 0.3, 0.0, 0.9),), camera_height_m=1.2, pitch_rad=math.radians(10))
    metres = depth_mm(scene).astype(np.float32) / 1000
    rng = np.random.default_rng(0)
    junk = rng.random(metres.shape)
    metres[junk < 0.05] = np.nan
    metres[(junk >= 0.05) & (junk < 0.08)] = np.inf
    metres[(junk >= 0.08) & (junk < 0.1)] = -1.0
    metres[(junk >= 0.1) & (junk < 0.11)] = 1e30
    result = ObstacleDetector().detect(metres, KINECT, depth_scale_m=1.0, pitch_rad=scene.pitch_rad)
    assert len(result.obstacles) == 1
    assert result.obstacles[0].x_m == pytest.approx(0.0, abs=0.1)


def test_an_all_zero_frame_is_blank_with_nothing_free() -> None:
    result = ObstacleDetector().detect(np.zeros((480, 640), np.uint16), KINECT, depth_scale_m=0.001)
    assert result.blank
    assert result.obstacles == ()
    assert result.free_directions_deg == ()
    assert result.valid_fraction == 0.0


def test_free_directions_avoid_the_obstacle_and_stay_inside_the_view() -> None:
    scene = Scene((Box(0.0, 1.5, 0.3, 0.2, 0.0, 1.0),), camera_height_m=1.2, pitch_rad=math.radians(20))
    result = detect(scene)
    free = result.free_directions_deg
    assert 0.0 not in free
    assert any(d < -15 for d in free) and any(d > 15 for d in free)
    assert list(free) == sorted(free)
    assert result.histogram.cost[list(result.histogram.centres_deg).index(0.0)] > 0
    corners = np.array([[(u - 320) / 585, (v - 240) / 585, 1.0] for u in (0, 639) for v in (0, 479)])
    rays = corners @ camera_to_user_rotation(0.0, scene.pitch_rad).T
    widest = np.degrees(np.abs(np.arctan2(rays[:, 0], rays[:, 2]))).max()
    assert all(abs(d) + 2.5 <= widest + 1e-6 for d in free)  # nothing unseen is free


def test_an_open_floor_is_free_across_the_whole_view() -> None:
    result = detect(Scene((), camera_height_m=1.2, pitch_rad=math.radians(20)))
    assert 0.0 in result.free_directions_deg
    assert len(result.free_directions_deg) >= 9


def test_maps_are_time_stamped_and_agree_with_the_obstacles() -> None:
    scene = Scene((Box(1.0, 3.0, 0.3, 0.3, 0.0, 1.2),), camera_height_m=1.2, pitch_rad=math.radians(10))
    result = detect(scene)
    assert result.horizontal.stamp_ns == result.vertical.stamp_ns == 123
    assert result.horizontal.view == "horizontal" and result.vertical.view == "vertical"
    centres = result.horizontal.occupied_centres_m()
    assert centres[:, 0].mean() == pytest.approx(1.0, abs=0.15)
    heights = result.vertical.occupied_centres_m()[:, 1]
    assert heights.max() == pytest.approx(1.15, abs=0.1)


def test_the_fast_voxel_counts_match_the_plain_numpy_reference() -> None:
    rng = np.random.default_rng(11)
    for _ in range(3):
        scene = random_scene(rng)
        depth = depth_mm(scene, noise_seed=int(rng.integers(1000)))
        settings_ = DetectionSettings(camera_height_m=scene.camera_height_m, refine_floor=False)
        kw = {"depth_scale_m": 0.001, "roll_rad": scene.roll_rad, "pitch_rad": scene.pitch_rad}
        fast, _, valid_fast = ObstacleDetector(settings_).count_voxels(depth, KINECT, **kw)
        slow, _, valid_slow = ReferenceDetector(settings_).count_voxels(depth, KINECT, **kw)
        inner = (slice(1, -1),) * 3
        # float32 against float64: a point on a voxel boundary may fall either side.
        assert np.abs(fast[inner] - slow[inner]).sum() <= max(5, slow[inner].sum() // 10000)
        assert valid_fast == pytest.approx(valid_slow)


def test_a_coarser_pixel_stride_still_sees_the_obstacles() -> None:
    scene = Scene((Box(0.5, 2.5, 0.3, 0.2, 0.0, 0.8), Cylinder(-0.7, 3.5, 0.2, 0.0, 1.7)),
                  camera_height_m=1.2, pitch_rad=math.radians(15))
    result = detect(scene, noise_seed=5, pixel_stride=2)
    assert len(result.obstacles) == 2


def test_obstacles_are_placed_on_the_map_by_the_pose() -> None:
    obstacle = Obstacle(x_m=1.0, z_m=2.0, width_m=0.5, length_m=0.5, bottom_m=0.0, top_m=1.0,
                        head_level=False)
    north = Pose(x_m=10.0, y_m=20.0, yaw_rad=math.pi / 2)  # facing north: right is east
    (placed,) = obstacles_in_map_frame([obstacle], north)
    assert placed.map_x_m == pytest.approx(11.0)
    assert placed.map_y_m == pytest.approx(22.0)
    assert placed.x_m == 1.0 and placed.z_m == 2.0


def test_the_json_record_has_exactly_the_contract_keys() -> None:
    scene = Scene((Box(0.0, 2.0, 0.3, 0.3, 0.0, 0.9),), camera_height_m=1.2, pitch_rad=math.radians(10))
    record = detect(scene).as_json("a.png")
    assert list(record) == ["frame", "obstacles", "free_directions_deg", "camera_height_m", "tilt_down_deg",
                            "roll_deg", "floor_seen"]
    assert list(record["obstacles"][0]) == ["x_m", "z_m", "width_m", "length_m", "bottom_m", "top_m",
                                            "head_level"]


def test_an_image_of_the_wrong_size_for_the_intrinsics_is_refused() -> None:
    with pytest.raises(DepthError, match=r"image is 320×240 but the intrinsics are for 640×480"):
        ObstacleDetector().detect(np.zeros((240, 320), np.uint16), KINECT, depth_scale_m=0.001)


def test_a_colour_array_is_refused() -> None:
    with pytest.raises(DepthError, match="single-channel"):
        ObstacleDetector().detect(np.zeros((480, 640, 3), np.uint8), KINECT, depth_scale_m=0.001)


def test_a_bad_depth_scale_is_refused() -> None:
    with pytest.raises(DepthError, match="depth scale"):
        ObstacleDetector().detect(np.zeros((480, 640), np.uint16), KINECT, depth_scale_m=0.0)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"voxel_m": 0.0}, "voxel_m=0.0: must be a positive number"),
        ({"min_range_m": 6.0}, "min_range_m 6.0 must be below max_range_m"),
        ({"vfh_sector_deg": 7.0}, "must divide 90"),
        ({"min_points_per_voxel": 0}, "must be at least 1"),
        ({"voxel_m": 0.005}, "use a coarser voxel"),
    ],
)
def test_unusable_settings_are_refused(overrides: dict, message: str) -> None:
    with pytest.raises(UsageError, match=message):
        DetectionSettings(**overrides)


def test_known_structure_is_not_an_obstacle_but_still_closes_directions() -> None:
    scene = Scene((Box(0.0, 1.5, 0.4, 0.1, 0.0, 1.5, kind="wall"), Cylinder(1.2, 3.0, 0.2, 0.0, 1.7)),
                  camera_height_m=1.2, pitch_rad=math.radians(15))
    detector = ObstacleDetector()
    depth = depth_mm(scene)
    plain = detector.detect(depth, KINECT, depth_scale_m=0.001, pitch_rad=scene.pitch_rad)
    grid = detector.grid
    known = np.zeros((grid.nz, grid.nx), dtype=bool)
    cols = np.abs(grid.x_centres_m()) < 0.6
    rows = np.abs(grid.z_centres_m() - 1.5) < 0.3
    known[np.ix_(rows, cols)] = True
    told = detector.detect(depth, KINECT, depth_scale_m=0.001, pitch_rad=scene.pitch_rad, known_top=known)
    assert len(plain.obstacles) == 2
    assert len(told.obstacles) == 1
    assert told.obstacles[0].x_m == pytest.approx(1.2, abs=0.1)
    assert 0.0 not in told.free_directions_deg  # the wall ahead still blocks the way
    assert told.free_directions_deg == plain.free_directions_deg


def test_the_foot_of_a_wall_is_not_mistaken_for_a_tilted_floor() -> None:
    # The wall fills the view so low that hardly any floor shows: only its foot lies in the
    # floor band, and a plane through a line must not re-level the frame.
    scene = Scene((Box(0.0, 1.9, 2.5, 0.1, 0.0, 2.6, kind="wall"),), camera_height_m=1.2,
                  pitch_rad=math.radians(10))
    result = detect(scene, noise_seed=8)
    assert not result.floor.applied or result.floor.tilt_error_deg < 1.0
    assert len(result.obstacles) == 1
    wall = result.obstacles[0]
    assert wall.bottom_m == 0.0
    assert wall.top_m == pytest.approx(1.2 + 1.8 * math.tan(math.atan(240 / 585) - math.radians(10)), abs=0.1)


def test_walls_around_a_well_seen_floor_do_not_tilt_the_floor_fit() -> None:
    walls = (Box(-1.6, 3.0, 0.1, 3.0, 0.0, 2.6, kind="wall"), Box(1.6, 3.0, 0.1, 3.0, 0.0, 2.6, kind="wall"),
             Box(0.0, 4.0, 1.7, 0.1, 0.0, 2.6, kind="wall"), Box(-0.5, 2.2, 0.25, 0.25, 0.0, 0.45))
    for tilt_deg in (0, 10, 25):
        scene = Scene(walls, camera_height_m=1.2, pitch_rad=math.radians(tilt_deg))
        result = detect(scene, noise_seed=tilt_deg)
        assert result.floor_seen
        assert math.degrees(result.pitch_rad) == pytest.approx(tilt_deg, abs=0.5)
        assert math.degrees(result.roll_rad) == pytest.approx(0.0, abs=0.5)
        assert result.camera_height_m - result.floor.offset_m == pytest.approx(1.2, abs=0.03)
        assert all(o.top_m > 0.3 for o in result.obstacles)  # no slab of floor
        assert any(round(o.x_m, 1) == -0.5 and round(o.z_m, 1) == 2.2 for o in result.obstacles)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), tilt_deg=st.floats(-10.0, 40.0), roll_deg=st.floats(-20.0, 20.0),
       height=st.floats(0.5, 2.0), blank=st.floats(0.0, 1.0))
def test_any_depth_image_gives_well_formed_obstacles(seed: int, tilt_deg: float, roll_deg: float,
                                                     height: float, blank: float) -> None:
    rng = np.random.default_rng(seed)
    depth = (rng.random((120, 160)) * 6000).astype(np.uint16)
    depth[rng.random(depth.shape) < blank] = 0
    result = ObstacleDetector(DetectionSettings(camera_height_m=height)).detect(
        depth, SMALL, depth_scale_m=0.001, roll_rad=math.radians(roll_deg), pitch_rad=math.radians(tilt_deg))
    for o in result.obstacles:
        assert o.width_m > 0 and o.length_m > 0
        assert 0.0 <= o.bottom_m < o.top_m <= 2.0
        assert o.head_level == (1.0 <= o.bottom_m < 2.0)
        assert o.range_m <= 5.0 + 0.1
    assert list(result.free_directions_deg) == sorted(result.free_directions_deg)
    assert 0.0 <= result.valid_fraction <= 1.0


def test_byte_order_and_memory_layout_do_not_matter() -> None:
    scene = Scene((Box(0.3, 2.5, 0.3, 0.3, 0.0, 0.9),), camera_height_m=1.2, pitch_rad=math.radians(10))
    mm = depth_mm(scene)
    detector = ObstacleDetector()
    kw = {"depth_scale_m": 0.001, "pitch_rad": scene.pitch_rad}
    expected = detector.detect(mm, KINECT, **kw).obstacles
    big_endian = mm.astype(">u2")
    strided = np.asfortranarray(mm)
    as_int32 = mm.astype(np.int32)
    for variant in (big_endian, strided, as_int32):
        assert detector.detect(variant, KINECT, **kw).obstacles == expected
