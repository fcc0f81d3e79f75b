"""The depth renderer against geometry worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.sim import DepthRenderer, SceneBox, SimSettings
from tests.sim.rooms import box_room


def level_settings(**kw: object) -> SimSettings:
    return SimSettings(tilt_down_deg=0.0, **kw)  # type: ignore[arg-type]


def test_the_wall_straight_ahead_is_at_its_distance() -> None:
    room = box_room(10.0, 6.0)
    r = DepthRenderer(level_settings())
    depth = r.render(room, 2.0, 3.0, 0.0)
    # the inner face of the east wall is at x = 9.9 m; the centre ray is horizontal
    assert depth.dtype == np.uint16 and depth.shape == (480, 640)
    assert abs(int(depth[240, 320]) - 7900) <= 3


def test_depth_is_the_optical_z_so_a_flat_wall_has_one_depth_across_a_row() -> None:
    room = box_room(20.0, 20.0)
    r = DepthRenderer(level_settings(max_range_m=20.0))
    depth = r.render(room, 10.0, 15.0, -math.pi / 2)  # facing south, wall face at y = 0.1
    row = depth[240, 100:540].astype(int)
    assert np.all(np.abs(row - 14900) <= 8)  # 0.1° azimuth bins: under 1 cm at 15 m


def test_the_floor_is_where_the_tilt_and_height_put_it() -> None:
    s = SimSettings(tilt_down_deg=30.0, camera_height_m=1.2)
    room = box_room(20.0, 20.0)
    depth = DepthRenderer(s).render(room, 2.0, 10.0, 0.0)
    # row 240 is half a pixel below the optical axis, which meets the floor after 1.2 / sin 30° = 2.4 m
    yn = (240 - s.cy) / s.fy
    expected = 1.2 / (math.sin(math.radians(30)) + yn * math.cos(math.radians(30)))
    assert abs(int(depth[240, 320]) - round(expected * 1000)) <= 1
    # a row of floor pixels all have the same depth (optical z of a level floor line)
    assert np.ptp(depth[300, 200:440].astype(int)) <= 2


def test_the_ceiling_is_seen_above_and_can_be_switched_off() -> None:
    room = box_room(30.0, 30.0)
    up_pixel = (20, 320)
    with_ceiling = DepthRenderer(level_settings(max_range_m=20.0)).render(room, 15.0, 15.0, 0.0)
    v = up_pixel[0]
    tan_up = (239.5 - v) / 525.0
    assert abs(int(with_ceiling[up_pixel]) - round((2.6 - 1.2) / tan_up * 1000)) <= 3
    open_top = DepthRenderer(level_settings(ceiling=False, max_range_m=20.0)).render(room, 15.0, 15.0, 0.0)
    assert open_top[up_pixel] == 0  # nothing above the walls
    assert open_top[240, 320] == with_ceiling[240, 320]


def test_beyond_the_range_there_is_no_return() -> None:
    room = box_room(40.0, 6.0)
    depth = DepthRenderer(level_settings(max_range_m=8.0)).render(room, 2.0, 3.0, 0.0)
    assert depth[240, 320] == 0


def test_a_box_appears_in_front_of_the_wall_at_its_distance() -> None:
    room = box_room(10.0, 6.0)
    r = DepthRenderer(level_settings())
    box = SceneBox("box", "b", 5.3, 3.0, 0.0, 0.6, 0.6, 0.0, 1.5, 0)
    depth = r.render(room, 2.0, 3.0, 0.0, [box])
    assert abs(int(depth[240, 320]) - 3000) <= 2  # front face at x = 5.0
    above = r.render(room, 2.0, 3.0, 0.0, [SceneBox("box", "b", 5.3, 3.0, 0.0, 0.6, 0.6, 0.0, 1.0, 0)])
    assert abs(int(above[240, 320]) - 7900) <= 3  # a 1 m box is below the horizontal centre ray
    other_level = r.render(room, 2.0, 3.0, 0.0, [SceneBox("box", "b", 5.3, 3.0, 0.0, 0.6, 0.6, 0.0, 1.5, 3)])
    assert abs(int(other_level[240, 320]) - 7900) <= 3


def test_a_hanging_sign_leaves_the_floor_below_it_visible() -> None:
    s = SimSettings(tilt_down_deg=20.0)
    room = box_room(10.0, 6.0)
    r = DepthRenderer(s)
    bare = r.render(room, 2.0, 3.0, 0.0)
    sign = SceneBox("sign", "s", 4.0, 3.0, 0.0, 0.8, 0.1, 1.2, 1.9, 0)  # thin along the heading (x)
    seen = r.render(room, 2.0, 3.0, 0.0, [sign])
    changed = seen != bare
    rows = np.flatnonzero(changed.any(axis=1))
    assert rows.size > 0
    # the bottom rows still see the floor in front of the sign
    assert not changed[-40:, :].any()
    # the sign's face at x = 1.95 m from the camera
    v = rows[len(rows) // 2]
    assert changed[v, 320]
    # optical z of a point of the face 1.95 m ahead, u above the camera: 1.95 cos 20° - u sin 20°
    z = seen[v, 320] / 1000.0
    lo, hi = (
        1.95 * math.cos(math.radians(20)) - 0.7 * math.sin(math.radians(20)),
        1.95 * math.cos(math.radians(20)),
    )
    assert lo - 0.01 <= z <= hi + 0.01


def test_furniture_is_extruded_to_its_height() -> None:
    s = SimSettings(tilt_down_deg=25.0)
    room = box_room(10.0, 6.0, furniture=((4.0, 2.0, 5.0, 4.0),))
    r = DepthRenderer(s)
    depth = r.render(room, 2.0, 3.0, 0.0)
    plain = r.render(box_room(10.0, 6.0), 2.0, 3.0, 0.0)
    diff = depth.astype(int) - plain.astype(int)
    assert (diff < -50).sum() > 1000  # the table hides floor and wall behind it
    # the centre ray (25° down) meets the front face at 2 m: height 1.2 - 2 tan 25° = 0.27 m
    assert abs(int(depth[240, 320]) - round(2.0 / math.cos(math.radians(25)) * 1000)) <= 15


def test_renders_are_deterministic() -> None:
    room = box_room()
    r1, r2 = DepthRenderer(SimSettings()), DepthRenderer(SimSettings())
    box = SceneBox("person", "p", 6.0, 2.5, 1.0, 0.5, 0.3, 0.0, 1.7, 0)
    assert np.array_equal(r1.render(room, 3.0, 3.0, 0.2, [box]), r2.render(room, 3.0, 3.0, 0.2, [box]))


@settings(max_examples=40, deadline=None)
@given(
    x=st.floats(1.0, 9.0), y=st.floats(1.0, 5.0), yaw=st.floats(-math.pi, math.pi), col=st.integers(0, 639)
)
def test_horizontal_rays_hit_the_walls_of_a_rectangle_exactly(
    x: float, y: float, yaw: float, col: int
) -> None:
    """Row 239.5 is level with tilt 0: its depth is the distance to the first wall face along the ray."""
    s = SimSettings(tilt_down_deg=0.0, cy=240.0, max_range_m=20.0, azimuth_step_deg=0.02)
    room = box_room(10.0, 6.0)
    depth = DepthRenderer(s).render_metres(room, x, y, yaw)
    xn = (col - s.cx) / s.fx
    ang = yaw + math.atan2(-xn, 1.0)
    dx, dy = math.cos(ang), math.sin(ang)
    dists = []
    for face, comp, pos in ((9.9, dx, x), (0.1, dx, x), (5.9, dy, y), (0.1, dy, y)):
        if abs(comp) > 1e-9:
            t = (face - pos) / comp
            if t > 0:
                dists.append(t)
    horizontal = min(dists)
    expected_z = horizontal / math.hypot(1.0, xn)
    assert float(depth[240, col]) == pytest.approx(expected_z, abs=0.02 + 0.004 * expected_z)


@settings(max_examples=40, deadline=None)
@given(
    dx=st.floats(-3.0, 3.0),
    dy=st.floats(-3.0, 3.0),
    yaw=st.floats(-math.pi, math.pi),
    box_yaw=st.floats(-math.pi, math.pi),
    top=st.floats(0.3, 2.0),
)
def test_the_pixel_window_of_a_near_box_loses_none_of_it(
    dx: float, dy: float, yaw: float, box_yaw: float, top: float
) -> None:
    """Boxes beside, behind or around the camera render as if every pixel had been intersected."""
    room = box_room(12.0, 12.0)
    box = SceneBox("person", "p", 6.0 + dx, 6.0 + dy, box_yaw, 0.5, 0.3, 0.0, top, 0)
    fast = DepthRenderer(SimSettings())
    full = DepthRenderer(SimSettings())
    full._columns_of = lambda *a: (0, 640)  # type: ignore[method-assign]  # every column, every row
    a = fast.render_metres(room, 6.0, 6.0, yaw, [box])
    b = full.render_metres(room, 6.0, 6.0, yaw, [box])
    assert np.array_equal(a, b)


def test_a_camera_inside_a_box_sees_through_it() -> None:
    """A walker who walks into a person (obstacles not blocking) sees the room, not the person's inside."""
    room = box_room(10.0, 6.0)
    r = DepthRenderer(SimSettings())
    person = SceneBox("person", "p", 2.05, 3.0, 0.0, 0.5, 0.3, 0.0, 1.7, 0)
    assert np.array_equal(r.render(room, 2.0, 3.0, 0.0, [person]), r.render(room, 2.0, 3.0, 0.0))
    # but a sign hanging right above the camera still shows its underside to rays looking up
    s = SimSettings(tilt_down_deg=-40.0)
    up = DepthRenderer(s)
    sign = SceneBox("sign", "s", 2.0, 3.0, 0.0, 0.8, 0.8, 1.5, 1.9, 0)
    assert not np.array_equal(up.render(room, 2.0, 3.0, 0.0, [sign]), up.render(room, 2.0, 3.0, 0.0))
