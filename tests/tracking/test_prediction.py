"""Covariance ellipses and point tests of predicted tracks."""

from __future__ import annotations

import math

import pytest

from isana.tracking.prediction import PredictedTrack, chi2_2dof_quantile, ellipse_from_covariance


def _predicted(var_x: float, cov_xy: float, var_y: float) -> PredictedTrack:
    return PredictedTrack(track_id=1, confirmed=True, horizon_s=3.0, x_m=1.0, y_m=2.0, vx_mps=0.0,
                          vy_mps=0.0, width_m=0.5, length_m=0.5, var_x_m2=var_x, cov_xy_m2=cov_xy,
                          var_y_m2=var_y)


def test_chi2_quantile_with_two_degrees_of_freedom_is_exact() -> None:
    assert chi2_2dof_quantile(0.95) == pytest.approx(5.991464547)
    assert chi2_2dof_quantile(0.99) == pytest.approx(9.210340372)
    with pytest.raises(ValueError, match="strictly between 0 and 1"):
        chi2_2dof_quantile(1.0)


def test_an_axis_aligned_covariance_gives_an_axis_aligned_ellipse() -> None:
    ell = ellipse_from_covariance(4.0, 0.0, 1.0, confidence=0.95)
    k = math.sqrt(chi2_2dof_quantile(0.95))
    assert ell.semi_major_m == pytest.approx(2.0 * k)
    assert ell.semi_minor_m == pytest.approx(1.0 * k)
    assert ell.angle_rad == pytest.approx(0.0)


def test_a_correlated_covariance_tilts_the_ellipse_along_the_correlation() -> None:
    ell = ellipse_from_covariance(2.0, 1.5, 2.0)
    assert ell.angle_rad == pytest.approx(math.pi / 4)
    assert ell.semi_major_m > ell.semi_minor_m > 0.0


def test_mahalanobis_distance_and_containment_follow_the_covariance() -> None:
    p = _predicted(4.0, 0.0, 0.25)
    assert p.mahalanobis_m(3.0, 2.0) == pytest.approx(1.0)  # 2 m along x is one sigma
    assert p.mahalanobis_m(1.0, 2.5) == pytest.approx(1.0)  # 0.5 m along y is one sigma
    assert p.contains(4.5, 2.0)  # 1.75 sigma along x, inside the 95 % ellipse
    assert not p.contains(1.0, 3.5)  # 3 sigma along y
    assert p.contains(1.0, 3.5, margin_m=0.5)  # a body radius makes it reach


def test_a_degenerate_covariance_only_contains_its_centre() -> None:
    p = _predicted(0.0, 0.0, 0.0)
    assert p.contains(1.0, 2.0)
    assert not p.contains(1.0, 2.1)
    assert p.mahalanobis_m(1.0, 2.1) == math.inf


def test_a_route_through_the_ellipse_intersects_and_one_beside_it_does_not() -> None:
    p = _predicted(0.04, 0.0, 0.04)  # sigma 0.2 m around (1, 2): 95 % radius about 0.49 m
    assert p.intersects_polyline([(-5.0, 2.3), (5.0, 2.3)])
    assert not p.intersects_polyline([(-5.0, 3.0), (5.0, 3.0)])
    assert p.intersects_polyline([(-5.0, 3.0), (5.0, 3.0)], margin_m=0.6)
    assert p.intersects_polyline([(1.0, 2.2)])  # a single route point inside
    assert not p.intersects_polyline([(0.0, 0.0), (0.0, 5.0), (0.1, 5.0)])  # bends around it
    assert not p.intersects_polyline([])
