"""Scripted scenes: where each obstacle is when, and clear errors for bad scene data."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.errors import InputFileError
from isana.io.sources import load_scene
from isana.sim import scene_from_dict

NS = 1_000_000_000


def test_a_person_walks_along_the_path_and_back() -> None:
    scene = scene_from_dict({"obstacles": [{"kind": "person", "path": [[0, 0], [4, 0]], "speed_mps": 1.0}]})
    (p,) = scene.obstacles_at(1 * NS)
    assert (p.x_m, p.y_m, p.yaw_rad) == pytest.approx((1.0, 0.0, 0.0))
    (p,) = scene.obstacles_at(6 * NS)  # 4 m out, 2 m back
    assert p.x_m == pytest.approx(2.0) and p.yaw_rad == pytest.approx(math.pi)
    assert (p.width_m, p.length_m, p.bottom_m, p.top_m) == (0.5, 0.3, 0.0, 1.7)
    assert not p.head_level


def test_loop_once_and_start_time_modes() -> None:
    data = {
        "obstacles": [
            {"kind": "person", "name": "loop", "path": [[0, 0], [2, 0], [2, 2]], "mode": "loop"},
            {"kind": "person", "name": "once", "path": [[0, 0], [1, 0]], "mode": "once"},
            {"kind": "person", "name": "late", "path": [[0, 0], [3, 0]], "start_s": 2.0},
        ]
    }
    loop, once, late = scene_from_dict(data).obstacles_at(5 * NS)
    # the loop closes back to the start: 2 + 2 + 2.83 m long; 5 m in it is on the diagonal leg home
    assert (
        loop.name == "loop"
        and loop.x_m == pytest.approx(2 - 1 / math.sqrt(2))
        and loop.y_m == pytest.approx(2 - 1 / math.sqrt(2))
    )
    assert (once.x_m, once.y_m) == (1.0, 0.0)
    assert late.x_m == pytest.approx(3.0)
    (late0,) = [b for b in scene_from_dict(data).obstacles_at(NS) if b.name == "late"]
    assert late0.x_m == 0.0


def test_chairs_boxes_and_head_level_signs_have_their_defaults() -> None:
    chair, box, sign = scene_from_dict(
        {
            "obstacles": [
                {"kind": "chair", "at": [1, 2], "yaw_deg": 90},
                {"kind": "box", "at": [3, 4], "height_m": 1.1},
                {"kind": "sign", "at": [5, 6], "level": 2},
            ]
        }
    ).obstacles_at(0)
    assert chair.top_m == 0.9 and chair.yaw_rad == pytest.approx(math.pi / 2)
    assert box.top_m == pytest.approx(1.1)
    assert (sign.bottom_m, sign.top_m, sign.head_level, sign.level) == (1.2, 1.9, True, 2)
    assert scene_from_dict([{"kind": "box", "at": [0, 0]}]).obstacles_at(0, level=1) == ()


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ([1], r"obstacles\[0\]: expected an object"),
        (
            {"obstacles": [{"kind": "dragon", "at": [0, 0]}]},
            "kind 'dragon' is not one of person, chair, box, sign",
        ),
        ({"obstacles": [{"kind": "box"}]}, r'give exactly one of "at": \[x, y\]'),
        ({"obstacles": [{"kind": "box", "at": [0]}]}, r"at must be \[x, y\] in map metres"),
        ({"obstacles": [{"kind": "box", "at": [0, "a"]}]}, "at y must be a number"),
        ({"obstacles": [{"kind": "box", "at": [0, 0], "width_m": -1}]}, "width_m must be positive"),
        (
            {"obstacles": [{"kind": "sign", "at": [0, 0], "bottom_m": 2.0, "top_m": 1.5}]},
            "top_m 1.5 must be above",
        ),
        ({"obstacles": [{"kind": "person", "path": [[0, 0], [1, 1]], "mode": "zigzag"}]}, "mode 'zigzag'"),
        ({"obstacles": [{"kind": "box", "at": [0, 0], "colour": "red"}]}, "unknown key"),
        ({"obstacles": [{"kind": "box", "at": [0, 0], "level": 1.5}]}, "level must be a whole number"),
        ({"obstacles": {}}, "must be a list"),
        ({"schema": 2}, "schema 2 is not supported"),
        ("text", "expected a JSON object"),
    ],
)
def test_bad_scene_data_names_the_entry_and_the_problem(data: object, message: str) -> None:
    with pytest.raises(InputFileError, match=message):
        scene_from_dict(data, source="s.json")


def test_scene_files_are_read_and_bad_files_refused(tmp_path: Path) -> None:
    good = tmp_path / "hall.json"
    good.write_text(json.dumps({"obstacles": [{"kind": "chair", "at": [1, 1]}]}))
    scene = load_scene(good)
    assert scene.name == "hall" and len(scene.obstacles) == 1
    with pytest.raises(InputFileError, match="no such scene file"):
        load_scene(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"obstacles": [\n  {"kind": }]}')
    with pytest.raises(InputFileError, match=r"bad.json:2: not valid JSON"):
        load_scene(bad)
    binary = tmp_path / "bin.json"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(InputFileError, match="not UTF-8"):
        load_scene(binary)


_json = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-5, 5)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from(["person", "chair", "box", "sign", "at", "path", "bounce", ""]),
    lambda children: (
        st.lists(children, max_size=4)
        | st.dictionaries(
            st.sampled_from(
                [
                    "kind",
                    "at",
                    "path",
                    "width_m",
                    "height_m",
                    "top_m",
                    "bottom_m",
                    "speed_mps",
                    "mode",
                    "level",
                    "name",
                    "obstacles",
                    "yaw_deg",
                ]
            ),
            children,
            max_size=5,
        )
    ),
    max_leaves=20,
)


@settings(max_examples=300, deadline=None)
@given(data=_json)
def test_any_json_is_a_scene_or_one_input_file_error(data: object) -> None:
    try:
        scene = scene_from_dict(data, source="s.json")
    except InputFileError as err:
        assert str(err).startswith("s.json") and "\n" not in str(err)
        return
    for box in scene.obstacles_at(3 * NS):
        assert math.isfinite(box.x_m) and math.isfinite(box.y_m) and box.top_m > box.bottom_m


def test_a_kind_that_is_not_a_string_is_an_input_file_error() -> None:
    """Regression: a list as the kind raised TypeError (unhashable) instead of a clear error."""
    with pytest.raises(InputFileError, match=r"kind \[\] is not one of person"):
        scene_from_dict([{"kind": []}], source="s.json")
