"""Bad depth images and intrinsics for ``isana detect``: exit 2 and one line, or a warning."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from tests.hardening._cli import assert_bad_input, run_cli
from tests.hardening.conftest import JUNK

INTRINSICS = ("--fx", "50", "--fy", "50", "--cx", "32", "--cy", "24")


def _good(tmp_path: Path) -> Path:
    p = tmp_path / "good.png"
    cv2.imwrite(str(p), np.full((48, 64), 1500, np.uint16))
    return p


def _cut(p: Path) -> bytes:
    data = p.read_bytes()
    return data[: len(data) // 2]


def _write(tmp_path: Path, name: str, data: bytes | np.ndarray) -> Path:
    p = tmp_path / name
    if isinstance(data, bytes):
        p.write_bytes(data)
    else:
        assert cv2.imwrite(str(p), data)
    return p


CASES = {
    "empty file": (lambda d: _write(d, "depth.png", b""), "is empty"),
    "binary junk": (lambda d: _write(d, "depth.png", JUNK), "cannot be decoded"),
    "text": (lambda d: _write(d, "depth.png", b"hello"), "cannot be decoded"),
    "truncated": (lambda d: _write(d, "depth.png", _cut(_good(d))), "truncated or corrupt"),
    "the colour image": (lambda d: _write(d, "depth.png", np.zeros((48, 64, 3), np.uint8)), "colour"),
    "another camera's resolution": (lambda d: _write(d, "depth.png", np.ones((1, 1), np.uint16)),
                                    "intrinsics"),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_bad_depth_image_is_refused_in_one_line(case: str, tmp_path: Path) -> None:
    make, match = CASES[case]
    p = make(tmp_path)
    assert_bad_input(run_cli("detect", p, *INTRINSICS, "--json"), p.name, match=match)


def test_one_bad_image_among_good_ones_is_named_counted_and_the_others_still_detected(
        tmp_path: Path) -> None:
    import json

    good = _good(tmp_path)
    bad = _write(tmp_path, "bad.png", JUNK)
    result = run_cli("detect", good, bad, good, *INTRINSICS, "--json")
    assert_bad_input(result, "bad.png", match="cannot be decoded")
    records = [json.loads(line) for line in result.stdout.splitlines()]
    assert [Path(r["frame"]).name for r in records] == ["good.png", "bad.png", "good.png"]
    assert "error" in records[1] and records[0]["obstacles"] and records[2]["obstacles"]


FLAGS = {
    "--fx 0": ("--fx", "0"),
    "--fx NaN": ("--fx", "nan"),
    "--fx negative": ("--fx", "-5"),
    "--depth-scale 0": ("--depth-scale", "0"),
    "--max-range-m inf": ("--max-range-m", "inf"),
    "--camera-height-m negative": ("--camera-height-m", "-1"),
    "--tilt-down-deg 1e300": ("--tilt-down-deg", "1e300"),
    "--fx text": ("--fx", "fifty"),
}


@pytest.mark.parametrize("case", FLAGS, ids=list(FLAGS))
def test_a_bad_intrinsic_or_setting_is_refused_in_one_line(case: str, tmp_path: Path) -> None:
    flag, value = FLAGS[case]
    args = list(INTRINSICS)
    if flag in args:
        args[args.index(flag) + 1] = value
    else:
        args += [flag, value]
    assert_bad_input(run_cli("detect", _good(tmp_path), *args, "--json"), flag)


def test_an_image_with_no_valid_depth_is_a_warning_and_an_empty_result(tmp_path: Path) -> None:
    p = _write(tmp_path, "zeros.png", np.zeros((48, 64), np.uint16))
    result = run_cli("detect", p, *INTRINSICS, "--json")
    assert result.code == 0
    assert len(result.stderr_lines) == 1 and "warning" in result.stderr and "no valid depth" in result.stderr
    assert '"obstacles":[]' in result.stdout


def test_depth_in_metres_saved_as_16_bit_is_refused_not_silence(tmp_path: Path) -> None:
    # a user's converter wrote metres (1, 2, 3) into a millimetre PNG: everything is 1-3 mm away
    p = _write(tmp_path, "metres.png", np.full((48, 64), 2, np.uint16))
    result = run_cli("detect", p, *INTRINSICS, "--json")
    assert result.code == 2
    assert len(result.stderr_lines) == 1, "wrong units must be said, not silently give an empty result"
    assert "under 0.2 m" in result.stderr and "metres" in result.stderr
