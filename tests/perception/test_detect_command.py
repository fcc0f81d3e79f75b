"""``isana detect`` as CONTRACT.md says: JSON lines per frame, bad frames one line each, exit 2."""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from isana.perception.synthetic import Box, Cylinder, Scene, render_depth
from isana.types import Intrinsics

KINECT = Intrinsics(640, 480, 585.0, 585.0, 320.0, 240.0)
K_FLAGS = ["--fx", "585", "--fy", "585", "--cx", "320", "--cy", "240"]


@pytest.fixture(scope="module")
def frames(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("frames")
    scene = Scene((Box(0.5, 2.5, 0.3, 0.2, 0.0, 0.8), Box(-0.8, 3.0, 0.3, 0.05, 1.3, 1.6, kind="sign"),
                   Cylinder(1.2, 4.0, 0.22, 0.0, 1.7)), camera_height_m=1.3, pitch_rad=math.radians(12))
    depth_m, _, _ = render_depth(scene, KINECT)
    mm = np.where(np.isfinite(depth_m) & (depth_m < 8), np.round(depth_m * 1000), 0).astype(np.uint16)
    paths = {
        "scene": folder / "scene.png",
        "colour": folder / "colour.png",
        "grey8": folder / "grey8.png",
        "small": folder / "small.png",
        "zero": folder / "zero.png",
        "empty": folder / "empty.png",
    }
    cv2.imwrite(str(paths["scene"]), mm)
    cv2.imwrite(str(paths["colour"]), np.zeros((480, 640, 3), np.uint8))
    cv2.imwrite(str(paths["grey8"]), np.zeros((480, 640), np.uint8))
    cv2.imwrite(str(paths["small"]), mm[::2, ::2])
    cv2.imwrite(str(paths["zero"]), np.zeros((480, 640), np.uint16))
    paths["empty"].write_bytes(b"")
    return paths


def run_detect(isana_cli, *args: str):
    return isana_cli("detect", *args, *K_FLAGS, "--camera-height-m", "1.3", "--tilt-down-deg", "12")


def test_one_json_line_per_frame_with_the_contract_fields(isana_cli, frames) -> None:
    out = run_detect(isana_cli, str(frames["scene"]), str(frames["scene"]), "--json")
    assert out.returncode == 0, out.stderr
    lines = [json.loads(line) for line in out.stdout.splitlines()]
    assert len(lines) == 2 and lines[0] == lines[1]
    record = lines[0]
    assert record["frame"] == str(frames["scene"])
    assert {"frame", "obstacles", "free_directions_deg"} <= set(record)
    assert {"camera_height_m", "tilt_down_deg", "roll_deg", "floor_seen"} <= set(record)
    obstacles = record["obstacles"]
    assert len(obstacles) == 3
    assert all(set(o) == {"x_m", "z_m", "width_m", "length_m", "bottom_m", "top_m", "head_level"}
               for o in obstacles)
    sign = [o for o in obstacles if o["head_level"]]
    assert len(sign) == 1 and sign[0]["x_m"] < 0 and sign[0]["bottom_m"] >= 1.0
    assert all(isinstance(d, float) for d in record["free_directions_deg"])


def test_bad_frames_get_one_line_each_and_exit_2_while_good_ones_still_count(isana_cli, frames) -> None:
    bad = [frames["colour"], frames["grey8"], frames["small"], frames["empty"]]
    out = run_detect(isana_cli, str(frames["scene"]), *map(str, bad), "--json")
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    errors = out.stderr.splitlines()
    assert len(errors) == len(bad)
    for line, path, what in zip(errors, bad, ["colour PNG", "8-bit", "intrinsics", "empty"]):
        assert line.startswith(f"isana: {path}: ")
        assert what in line
    lines = [json.loads(line) for line in out.stdout.splitlines()]
    assert [line["frame"] for line in lines] == [str(frames["scene"]), *map(str, bad)]
    assert lines[0]["obstacles"]
    assert all("error" in line for line in lines[1:])


def test_an_all_zero_frame_warns_and_gives_an_empty_result(isana_cli, frames) -> None:
    out = run_detect(isana_cli, str(frames["zero"]), "--json")
    assert out.returncode == 0
    assert out.stderr.count("\n") == 1 and "no valid depth" in out.stderr
    empty = {"frame": str(frames["zero"]), "obstacles": [], "free_directions_deg": [],
             "camera_height_m": 1.3, "tilt_down_deg": 12.0, "roll_deg": 0.0, "floor_seen": False}
    assert json.loads(out.stdout) == empty


def test_plain_output_is_one_sentence_per_frame(isana_cli, frames) -> None:
    out = run_detect(isana_cli, str(frames["scene"]))
    assert out.returncode == 0
    line = out.stdout.strip()
    assert line.startswith(f"{frames['scene']}: 3 obstacles: ")
    assert "head level" in line and "o'clock" in line


def test_save_maps_writes_the_top_and_front_views(isana_cli, frames, tmp_path: Path) -> None:
    out = run_detect(isana_cli, str(frames["scene"]), "--save-maps", str(tmp_path / "maps"))
    assert out.returncode == 0, out.stderr
    top = cv2.imread(str(tmp_path / "maps" / "scene.top.png"))
    front = cv2.imread(str(tmp_path / "maps" / "scene.front.png"))
    assert top is not None and front is not None
    assert top.shape[1] == front.shape[1]  # same x axis


def test_bad_flags_are_one_line_usage_errors(isana_cli, frames) -> None:
    out = isana_cli("detect", str(frames["scene"]), *K_FLAGS, "--tilt-down-deg", "95")
    assert out.returncode == 2
    assert out.stderr.strip() == "isana: isana detect: --tilt-down-deg 95 must lie between -90 and 90 degrees"
    out = isana_cli("detect", str(frames["scene"]), "--fx", "585")
    assert out.returncode == 2 and "required" in out.stderr


def test_help_names_the_conventions(isana_cli) -> None:
    out = isana_cli("detect", "--help")
    assert out.returncode == 0
    assert "--tilt-down-deg" in out.stdout and "toward the floor" in out.stdout
