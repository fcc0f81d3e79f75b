"""Control-point CSVs and ``isana align`` on the command line."""

from __future__ import annotations

import json
import math

import pytest

from isana.errors import AlignmentError, InputFileError
from isana.io.control_points import (
    alignment_from_csv,
    append_control_point,
    read_control_points,
    write_control_points,
)
from isana.localization.align import ControlPoint
from isana.localization.place import locate_spoken_place

THETA, TX, TY = 0.7, 12.0, -3.5


def to_map(x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(THETA), math.sin(THETA)
    return (c * x - s * y + TX, s * x + c * y + TY)


def points() -> list[ControlPoint]:
    src = [(0.0, 0.0), (10.0, 0.0), (10.0, 8.0), (0.0, 8.0), (5.0, 4.0)]
    return [ControlPoint(x, y, *to_map(x, y), label=f"p{i}", level=1) for i, (x, y) in enumerate(src)]


def test_control_points_round_trip_through_a_csv(tmp_path):
    path = write_control_points(tmp_path / "cp.csv", points())
    assert path.read_text().splitlines()[0] == "x_src,y_src,x_map,y_map,label,level"
    assert read_control_points(path) == points()


def test_a_recorded_point_is_appended_and_the_header_written_once(tmp_path):
    path = tmp_path / "session-cp.csv"
    for pt in points():
        append_control_point(path, pt)
    lines = path.read_text().splitlines()
    assert len(lines) == 6
    assert lines[0].startswith("x_src,y_src,x_map,y_map")
    a = alignment_from_csv(path)
    assert a.theta_rad == pytest.approx(THETA, abs=1e-9)
    other = tmp_path / "other.csv"
    other.write_text("a,b\n1,2\n")
    with pytest.raises(InputFileError, match="not a control-point file"):
        append_control_point(other, points()[0])


def test_extra_columns_comments_and_blank_lines_are_tolerated(tmp_path):
    path = tmp_path / "cp.csv"
    path.write_text("# recorded by a helper\nx_map,y_map,x_src,y_src,note\n\n1,2,3,4,door\n5,6,7,8,\n")
    pts = read_control_points(path)
    assert [(p.x_src, p.y_src, p.x_map, p.y_map) for p in pts] == [(3, 4, 1, 2), (7, 8, 5, 6)]


def test_malformed_control_files_name_the_line(tmp_path):
    path = tmp_path / "cp.csv"
    path.write_text("x_src,y_src,x_map\n1,2,3\n")
    with pytest.raises(InputFileError, match=r"cp\.csv:1: header .* lacks column\(s\) y_map"):
        read_control_points(path)
    path.write_text("x_src,y_src,x_map,y_map\n1,2,3,four\n")
    with pytest.raises(InputFileError, match=r"cp\.csv:2: y_map 'four' is not a number"):
        read_control_points(path)
    path.write_text("x_src,y_src,x_map,y_map\n1,2,3,nan\n")
    with pytest.raises(InputFileError, match=r"cp\.csv:2: y_map must be finite"):
        read_control_points(path)
    path.write_text("")
    with pytest.raises(InputFileError, match="empty control-point file"):
        read_control_points(path)
    path.write_text("x_src,y_src,x_map,y_map\n1,2,3,4\n")
    with pytest.raises(AlignmentError, match=r"cp\.csv: control points: 1 given but fewer than 2"):
        alignment_from_csv(path)


def test_align_json_follows_the_contract(tmp_path, isana_cli):
    path = write_control_points(tmp_path / "cp.csv", points())
    proc = isana_cli("align", str(path), "--json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert {"theta_rad", "tx_m", "ty_m", "rms_m", "n", "residuals_m"} <= set(doc)
    assert doc["theta_rad"] == pytest.approx(THETA, abs=1e-9)
    assert (doc["tx_m"], doc["ty_m"]) == pytest.approx((TX, TY), abs=1e-9)
    assert doc["n"] == 5
    assert len(doc["residuals_m"]) == 5
    assert doc["rms_m"] < 1e-9


def test_align_accepts_two_collinear_points_and_refuses_one(tmp_path, isana_cli):
    path = tmp_path / "two.csv"
    path.write_text("x_src,y_src,x_map,y_map\n0,0,1,1\n0,5,-4,1\n")
    proc = isana_cli("align", str(path), "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["theta_rad"] == pytest.approx(math.pi / 2)
    assert proc.stderr == ""  # 5 m apart is wide enough
    path.write_text("x_src,y_src,x_map,y_map\n0,0,1,1\n0.0004,0,1.0004,1\n")
    proc = isana_cli("align", str(path), "--json")
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert "fewer than 2 distinct" in proc.stderr
    assert proc.stderr.count("\n") == 1


def test_align_warns_about_a_small_spread_on_stderr_only(tmp_path, isana_cli):
    path = tmp_path / "close.csv"
    path.write_text("x_src,y_src,x_map,y_map\n0,0,0,0\n0.5,0,0.5,0\n0,0.5,0,0.5\n")
    proc = isana_cli("align", str(path), "--json")
    assert proc.returncode == 0
    json.loads(proc.stdout)
    assert "warning" in proc.stderr
    assert "span only" in proc.stderr


def test_align_saves_into_a_map_file_keeping_its_other_keys(tmp_path, isana_cli):
    cp = write_control_points(tmp_path / "cp.csv", points())
    map_path = tmp_path / "building.json"
    map_path.write_text(json.dumps({"schema": 1, "levels": [], "custom": {"keep": True}}, indent=2))
    proc = isana_cli("align", str(cp), "--json", "--save", str(map_path))
    assert proc.returncode == 0, proc.stderr
    text = map_path.read_text()
    assert text.startswith('{\n  "schema"')  # the file keeps its indentation
    saved = json.loads(text)
    assert saved["custom"] == {"keep": True}
    assert saved["alignment"]["theta_rad"] == pytest.approx(THETA, abs=1e-9)
    assert saved["alignment"]["source"] == str(cp)
    missing = isana_cli("align", str(cp), "--save", str(tmp_path / "none.json"))
    assert missing.returncode == 2
    assert "no such map file" in missing.stderr


def test_align_with_scale_recovers_a_scale_drift(tmp_path, isana_cli):
    path = tmp_path / "scaled.csv"
    rows = ["x_src,y_src,x_map,y_map"] + [f"{x},{y},{x * 1.25 + 2},{y * 1.25}" for x, y in
                                          [(0, 0), (8, 0), (8, 6), (0, 6)]]
    path.write_text("\n".join(rows) + "\n")
    doc = json.loads(isana_cli("align", str(path), "--json", "--scale").stdout)
    assert doc["scale"] == pytest.approx(1.25)
    assert doc["rms_m"] < 1e-9


def test_a_helper_records_control_points_by_naming_places_and_they_align(tmp_path):
    from isana.io.control_points import record_control_point
    from isana.types import Pose
    from tests.localization._maps import build_demo_map

    smap = build_demo_map()
    path = tmp_path / "helper.csv"
    inverse_theta = -THETA
    said = ["I am at room 101's door", "door of the Lobby", "the water fountain", "102 door"]
    for phrase in said:
        target = locate_spoken_place(smap, phrase)
        # the odometry frame is the map frame turned by -THETA: where the device would report
        c, s = math.cos(inverse_theta), math.sin(inverse_theta)
        pose = Pose(c * target.x_m - s * target.y_m, s * target.x_m + c * target.y_m, level=1)
        point = record_control_point(path, pose, smap, phrase)
        assert (point.x_map, point.y_map) == (target.x_m, target.y_m)
    recorded = read_control_points(path)
    assert [p.label for p in recorded] == ["door of 101", "door of Lobby", "water fountain", "door of 102"]
    a = alignment_from_csv(path)
    assert a.theta_rad == pytest.approx(THETA, abs=1e-9)
    assert a.rms_m < 1e-9


def test_saving_beside_a_large_floor_warns_when_the_points_cover_little_of_it(tmp_path, isana_cli):
    cp = tmp_path / "corner.csv"
    cp.write_text("x_src,y_src,x_map,y_map\n0,0,0,0\n4,0,4,0\n0,3,0,3\n")
    map_path = tmp_path / "floor.json"
    map_path.write_text(json.dumps({"levels": [{"level": 1, "shape": [350, 371], "resolution_m": 0.1}]}))
    proc = isana_cli("align", str(cp), "--json", "--save", str(map_path))
    assert proc.returncode == 0, proc.stderr
    assert "cover 4.0 m of a 37.1 m floor" in proc.stderr
    assert "cover" in " ".join(json.loads(proc.stdout)["warnings"])
