"""Issue 19 (depth sanity) and 22 (garbage input to detect): the depth's encoding is checked.

Raw Kinect disparity (NYU raw) or SUN RGB-D's bit-rotated millimetres read as millimetres put
obstacles at the wrong range with exit 0; a TUM frame (5000 per metre) read as millimetres puts
the scene five times too far. Known encodings convert (one line says what was assumed) or are
named with --depth-format; a scale out of any depth camera's reach is refused, as are garbage
intrinsics, a PNG whose header claims 20000×20000 pixels and files that are not regular files.
"""

from __future__ import annotations

import json
import struct
import zlib
from pathlib import Path

import cv2
import numpy as np
import pytest

from isana.errors import DepthError
from isana.perception.depth_format import interpret_depth
from isana.perception.synthetic import Box, Scene, render_depth
from isana.types import Intrinsics

K = Intrinsics(640, 480, 585.0, 585.0, 320.0, 240.0)
FLAGS = ("--fx", "585", "--fy", "585", "--cx", "320", "--cy", "240")


@pytest.fixture(scope="module")
def metres() -> np.ndarray:
    """A box 2 m ahead on a floor, camera 1.2 m up tilted 20° down: float metres."""
    scene = Scene((Box(0.0, 2.2, 0.3, 0.2, 0.0, 0.9),), camera_height_m=1.2, pitch_rad=np.radians(20))
    depth_m, _, _ = render_depth(scene, K)
    return np.where(np.isfinite(depth_m) & (depth_m < 8.0), depth_m, 0.0).astype(np.float32)


def _detect(isana_cli, tmp_path: Path, image: np.ndarray, *extra: str):
    path = tmp_path / "d.png"
    assert cv2.imwrite(str(path), image)
    return isana_cli("detect", str(path), *FLAGS, *extra, "--json")


def _box_range(out) -> float:
    record = json.loads(out.stdout)
    return min(o["z_m"] for o in record["obstacles"] if abs(o["x_m"]) < 0.5)


def test_raw_kinect_disparity_is_converted_and_said(isana_cli, tmp_path: Path, metres: np.ndarray) -> None:
    disparity = np.where(metres > 0, np.clip(1092.5 - 351.3 / np.maximum(metres, 1e-3), 0, 2046), 2047)
    out = _detect(isana_cli, tmp_path, np.rint(disparity).astype(np.uint16))
    assert out.returncode == 0, out.stderr
    assert out.stderr.count("\n") == 1 and "disparity" in out.stderr
    assert _box_range(out) == pytest.approx(2.3, abs=0.2)


def test_sunrgbd_bit_rotated_depth_is_converted(isana_cli, tmp_path: Path, metres: np.ndarray) -> None:
    mm = np.rint(metres * 1000).astype(np.uint16)
    rotated = ((mm << 3) | (mm >> 13)).astype(np.uint16)
    out = _detect(isana_cli, tmp_path, rotated)
    assert out.returncode == 0, out.stderr
    assert "SUN RGB-D" in out.stderr
    assert _box_range(out) == pytest.approx(2.3, abs=0.2)
    named = _detect(isana_cli, tmp_path, rotated, "--depth-format", "sunrgbd")
    assert named.returncode == 0 and named.stderr == ""
    assert _box_range(named) == pytest.approx(2.3, abs=0.2)


def test_tum_depth_read_as_millimetres_is_refused_and_tum_format_works(isana_cli, tmp_path: Path,
                                                                        metres: np.ndarray) -> None:
    tum = np.rint(metres * 5000).astype(np.uint16)
    refused = _detect(isana_cli, tmp_path, tum)
    assert refused.returncode == 2
    assert "--depth-format tum" in refused.stderr and refused.stderr.count("\n") == 1
    out = _detect(isana_cli, tmp_path, tum, "--depth-format", "tum")
    assert out.returncode == 0, out.stderr
    assert _box_range(out) == pytest.approx(2.3, abs=0.2)
    scaled = _detect(isana_cli, tmp_path, tum, "--depth-scale", "0.0002")
    assert _box_range(scaled) == pytest.approx(2.3, abs=0.2)


def test_plain_millimetres_pass_untouched(metres: np.ndarray) -> None:
    mm = np.rint(metres * 1000).astype(np.uint16)
    seen = interpret_depth(mm, source="x.png")
    assert seen.note is None and seen.scale_m == 0.001 and seen.depth is mm
    with pytest.raises(DepthError, match="unknown depth format"):
        interpret_depth(mm, source="x.png", fmt="kinect9")


@pytest.mark.parametrize(("flag", "value"), [("--fy", "1e300"), ("--fx", "0.001"), ("--fx", "nan"),
                                            ("--cx", "-5"), ("--cy", "1e9"), ("--depth-scale", "1e300")])
def test_garbage_intrinsics_are_refused_with_the_valid_range(isana_cli, tmp_path: Path, flag: str,
                                                             value: str) -> None:
    path = tmp_path / "d.png"
    cv2.imwrite(str(path), np.full((480, 640), 1500, np.uint16))
    args = dict(zip(FLAGS[::2], FLAGS[1::2]))
    args[flag] = value
    out = isana_cli("detect", str(path), *(x for kv in args.items() for x in kv))
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and flag in out.stderr and "between" in out.stderr


def test_a_png_claiming_a_huge_size_is_refused_before_decoding(isana_cli, tmp_path: Path) -> None:
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", 20000, 20000, 16, 0, 0, 0, 0)
    path = tmp_path / "huge.png"
    body = chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(b"\0" * 4096)) + chunk(b"IEND", b"")
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + body)
    out = isana_cli("detect", str(path), *FLAGS)
    assert out.returncode == 2
    assert "20000×20000" in out.stderr and "not decoded" in out.stderr


def test_a_device_is_not_read(isana_cli) -> None:
    out = isana_cli("detect", "/dev/zero", *FLAGS)
    assert out.returncode == 2
    assert "not a depth image" in out.stderr and out.stderr.count("\n") == 1


@pytest.mark.parametrize(("depth_txt", "truth_txt", "message"), [
    (b"inf depth/a.png\n", b"1.0 0 0 0 0 0 0 1\n", "not a finite number"),
    (b"1e400 depth/a.png\n", b"1.0 0 0 0 0 0 0 1\n", "not a finite number"),
    (b"1.0 depth/\xff\xfe.png\n", b"1.0 0 0 0 0 0 0 1\n", "not UTF-8"),
    (b"1.0 depth/a.png\n", b"1e400 0 0 0 0 0 0 1\n", "expected 8 numbers"),
    (b"1.0 depth/a.png\n", b"\xff 0 0 0 0 0 0 1\n", "not UTF-8"),
])
def test_bad_tum_lists_are_one_line_and_exit_2(isana_cli, tmp_path: Path, depth_txt: bytes,
                                              truth_txt: bytes, message: str) -> None:
    folder = tmp_path / "tum"
    (folder / "depth").mkdir(parents=True)
    (folder / "depth.txt").write_bytes(depth_txt)
    (folder / "groundtruth.txt").write_bytes(truth_txt)
    out = isana_cli("import", "tum", str(folder), "-o", str(tmp_path / "x.bag"))
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and message in out.stderr
    assert "Traceback" not in out.stderr


def test_an_explicit_millimetre_scale_still_catches_disparity(metres: np.ndarray) -> None:
    disparity = np.where(metres > 0, np.clip(1092.5 - 351.3 / np.maximum(metres, 1e-3), 0, 2046), 2047)
    seen = interpret_depth(np.rint(disparity).astype(np.uint16), source="n.png", scale_m=0.001)
    assert seen.note is not None and "disparity" in seen.note
    tum = np.rint(metres * 5000).astype(np.uint16)
    assert interpret_depth(tum, source="t.png", scale_m=0.0002).note is None
    with pytest.raises(DepthError, match="read as millimetres its median depth"):
        interpret_depth(tum, source="t.png", scale_m=0.001)
    trusted = interpret_depth(tum, source="t.png", fmt="mm")
    assert trusted.scale_m == 0.001 and trusted.note is None
