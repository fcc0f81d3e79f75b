"""The de-skew convention: pitch > 0 tilts the camera down, roll > 0 lowers its right side."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.perception.deskew import camera_to_user_rotation, tilt_from_up_vector


def test_a_level_camera_looks_forward_with_image_down_pointing_down() -> None:
    rot = camera_to_user_rotation(0.0, 0.0)
    np.testing.assert_allclose(rot @ [0, 0, 1], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(rot @ [0, 1, 0], [0, -1, 0], atol=1e-12)
    np.testing.assert_allclose(rot @ [1, 0, 0], [1, 0, 0], atol=1e-12)


def test_positive_pitch_tilts_the_optical_axis_toward_the_floor() -> None:
    axis = camera_to_user_rotation(0.0, math.radians(20)) @ [0, 0, 1]
    np.testing.assert_allclose(axis, [0, -math.sin(math.radians(20)), math.cos(math.radians(20))], atol=1e-12)


def test_positive_roll_lowers_the_cameras_right_side() -> None:
    right = camera_to_user_rotation(math.radians(10), 0.0) @ [1, 0, 0]
    assert right[1] < 0
    r = math.radians(10)
    np.testing.assert_allclose(right, [math.cos(r), -math.sin(r), 0], atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(roll=st.floats(-3.0, 3.0), pitch=st.floats(-1.4, 1.4))
def test_the_matrix_is_orthogonal_and_the_up_vector_gives_back_roll_and_pitch(roll: float,
                                                                               pitch: float) -> None:
    rot = camera_to_user_rotation(roll, pitch)
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(rot) == pytest.approx(-1.0)  # the user frame (y up) is left-handed
    got_roll, got_pitch = tilt_from_up_vector(rot.T @ [0.0, 1.0, 0.0])
    assert got_pitch == pytest.approx(pitch, abs=1e-9)
    assert math.remainder(got_roll - roll, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_an_up_vector_without_direction_is_refused() -> None:
    with pytest.raises(ValueError, match="no direction"):
        tilt_from_up_vector((0.0, 0.0, 0.0))
