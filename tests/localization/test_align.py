"""Control-point alignment: exact recovery, optimality, reflection guard and refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares

from isana.errors import AlignmentError
from isana.localization.align import Alignment, ControlPoint, align_control_points, align_points
from isana.types import Pose

coords = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False, allow_infinity=False)
angles = st.floats(min_value=-math.pi, max_value=math.pi, allow_nan=False)
rigids = st.tuples(angles, coords, coords)


def transform(points: np.ndarray, theta: float, tx: float, ty: float, scale: float = 1.0) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return scale * points @ np.array([[c, -s], [s, c]]).T + np.array([tx, ty])


def spread_points(draw_points: list[tuple[float, float]]) -> np.ndarray:
    return np.array(draw_points, dtype=float)


def angle_diff(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def independent_rms(src: np.ndarray, dst: np.ndarray) -> float:
    """The optimum of eq. (1) by a general nonlinear least-squares solver, best of 8 starts."""
    def residual(x: np.ndarray) -> np.ndarray:
        return (transform(src, x[0], x[1], x[2]) - dst).ravel()

    best = math.inf
    for start in np.linspace(-math.pi, math.pi, 8, endpoint=False):
        sol = least_squares(residual, x0=[start, 0.0, 0.0], xtol=1e-15, ftol=1e-15, gtol=1e-15)
        best = min(best, math.sqrt(np.mean(np.sum(sol.fun.reshape(-1, 2) ** 2, axis=1))))
    return best


point_sets = st.lists(st.tuples(coords, coords), min_size=2, max_size=30).map(spread_points).filter(
    lambda p: np.ptp(p, axis=0).max() > 0.5)


@settings(deadline=None)  # a loaded CI machine must not fail a correct test
@given(point_sets, angles, coords, coords)
def test_a_random_rigid_transform_is_recovered_from_noise_free_points(src, theta, tx, ty):
    dst = transform(src, theta, tx, ty)
    a = align_points(src, dst)
    assert angle_diff(a.theta_rad, theta) < 1e-9
    assert a.tx_m == pytest.approx(tx, abs=1e-9)
    assert a.ty_m == pytest.approx(ty, abs=1e-9)
    assert a.rms_m < 1e-9
    assert a.n == len(src)


@settings(deadline=None)  # a loaded CI machine must not fail a correct test
@given(st.tuples(coords, coords), st.tuples(coords, coords), st.integers(2, 12), rigids)
def test_collinear_control_points_determine_the_rotation(p0, p1, n, rigid):
    theta, tx, ty = rigid
    start, end = np.array(p0), np.array(p1)
    if np.hypot(*(end - start)) < 0.5:
        end = start + np.array([1.0, 0.5])
    src = np.array([start + (end - start) * k / (n - 1) for k in range(n)])
    dst = transform(src, theta, tx, ty)
    a = align_points(src, dst)
    assert angle_diff(a.theta_rad, theta) < 1e-9
    assert a.rms_m < 1e-9


@settings(deadline=None)  # a loaded CI machine must not fail a correct test
@given(point_sets, angles, coords, coords)
def test_the_rotation_is_proper_even_for_mirrored_input(src, theta, tx, ty):
    mirrored = transform(src * np.array([-1.0, 1.0]), theta, tx, ty)
    a = align_points(src, mirrored)
    R = a.matrix[:2, :2]
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(R.T @ R, np.eye(2), atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(point_sets.filter(lambda p: len(p) >= 3), angles, coords, coords, st.integers(0, 2**31 - 1))
def test_with_noise_the_rms_equals_an_independent_solvers_optimum(src, theta, tx, ty, seed):
    rng = np.random.default_rng(seed)
    dst = transform(src, theta, tx, ty) + rng.normal(0, 0.3, size=src.shape)
    a = align_points(src, dst)
    assert a.rms_m == pytest.approx(independent_rms(src, dst), abs=1e-6)


@settings(deadline=None)  # a loaded CI machine must not fail a correct test
@given(point_sets, rigids, st.integers(0, 2**31 - 1),
       st.tuples(st.floats(-0.2, 0.2), st.floats(-1, 1), st.floats(-1, 1)))
def test_no_perturbed_transform_has_a_lower_rms(src, rigid, seed, delta):
    theta, tx, ty = rigid
    rng = np.random.default_rng(seed)
    dst = transform(src, theta, tx, ty) + rng.normal(0, 0.2, size=src.shape)
    a = align_points(src, dst)
    moved = transform(src, a.theta_rad + delta[0], a.tx_m + delta[1], a.ty_m + delta[2])
    rms_moved = math.sqrt(np.mean(np.sum((moved - dst) ** 2, axis=1)))
    assert rms_moved >= a.rms_m - 1e-12


@settings(deadline=None)  # a loaded CI machine must not fail a correct test
@given(point_sets, angles, coords, coords, st.floats(0.5, 2.0))
def test_the_similarity_mode_recovers_a_scale_drift(src, theta, tx, ty, scale):
    dst = transform(src, theta, tx, ty, scale)
    a = align_points(src, dst, allow_scale=True)
    assert a.scale == pytest.approx(scale, rel=1e-9)
    assert angle_diff(a.theta_rad, theta) < 1e-9
    assert a.rms_m < 1e-8


def test_the_rigid_mode_keeps_scale_one_when_the_source_drifts():
    src = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0]])
    a = align_points(src, src * 1.1)
    assert a.scale == 1.0
    assert a.rms_m > 0.1


@settings(deadline=None)  # a loaded CI machine must not fail a correct test
@given(st.tuples(coords, coords), st.integers(1, 5))
def test_a_single_or_coincident_points_are_refused(p, n):
    src = np.array([p] * n) + np.linspace(0, 0.0004, n)[:, None]
    with pytest.raises(AlignmentError, match="fewer than 2 distinct source points"):
        align_points(src, src + 1.0)


def test_coincident_map_points_are_refused():
    with pytest.raises(AlignmentError, match="fewer than 2 distinct map points"):
        align_points([[0, 0], [5, 0]], [[1, 1], [1, 1]])


def test_mismatched_counts_and_bad_numbers_are_refused():
    with pytest.raises(AlignmentError, match="3 source points but 2 map points"):
        align_points([[0, 0], [1, 0], [2, 0]], [[0, 0], [1, 0]])
    with pytest.raises(AlignmentError, match="must be finite"):
        align_points([[0, 0], [math.nan, 0]], [[0, 0], [1, 0]])
    with pytest.raises(AlignmentError, match="N×2"):
        align_points([0, 1, 2], [0, 1, 2])
    with pytest.raises(AlignmentError, match="no control points"):
        align_control_points([])


def test_a_small_spread_warns_and_a_wide_one_does_not():
    small = np.array([[0.0, 0.0], [0.5, 0.0], [0.0, 0.5]])
    assert any("span only" in w for w in align_points(small, small).warnings)
    wide = small * 20
    assert align_points(wide, wide).warnings == ()


def test_a_grossly_wrong_point_is_flagged_as_an_outlier():
    rng = np.random.default_rng(4)
    src = rng.uniform(0, 30, size=(12, 2))
    dst = transform(src, 0.3, 2.0, -1.0) + rng.normal(0, 0.02, size=src.shape)
    dst[7] += [2.0, -1.5]
    a = align_points(src, dst)
    assert a.outliers == (7,)
    assert any("fit badly" in w for w in a.warnings)
    assert align_points(src, dst, outlier_m=100.0).outliers == ()


def test_apply_pose_turns_the_heading_and_keeps_the_level():
    a = Alignment(math.pi / 2, 10.0, 5.0)
    pose = a.apply_pose(Pose(1.0, 0.0, yaw_rad=0.25, level=6, stamp_ns=7))
    assert (pose.x_m, pose.y_m) == pytest.approx((10.0, 6.0))
    assert pose.yaw_rad == pytest.approx(0.25 + math.pi / 2)
    assert (pose.level, pose.stamp_ns) == (6, 7)


@settings(deadline=None)  # a loaded CI machine must not fail a correct test
@given(st.tuples(angles, coords, coords, st.floats(0.5, 2.0)), coords, coords)
def test_the_inverse_undoes_the_transform(similarity, x, y):
    theta, tx, ty, scale = similarity
    a = Alignment(theta, tx, ty, scale)
    back = a.inverse().apply(*a.apply(x, y))
    assert back == pytest.approx((x, y), abs=1e-8)
    assert a.apply_array(np.array([[x, y]]))[0] == pytest.approx(a.apply(x, y))


def test_an_alignment_round_trips_through_its_dict():
    a = align_control_points([ControlPoint(0, 0, 1, 1), ControlPoint(4, 0, 1, 5), ControlPoint(0, 3, -2, 1)])
    b = Alignment.from_dict(a.as_dict())
    assert b == a
    with pytest.raises(AlignmentError, match="expected numbers theta_rad"):
        Alignment.from_dict({"theta_rad": 1.0})


def test_points_covering_a_small_part_of_the_floor_warn_only_when_the_floor_is_known():
    pts = np.array([[0.0, 0.0], [6.0, 0.0], [0.0, 6.0]])
    assert not any("cover" in w for w in align_points(pts, pts).warnings)
    warned = align_points(pts, pts, floor_span_m=40.0).warnings
    assert any("cover 6.0 m of a 40.0 m floor" in w for w in warned)
    assert not any("cover" in w for w in align_points(pts, pts, floor_span_m=20.0).warnings)
