"""Reading depth images: good formats load, bad files get one clear error each."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from isana.errors import DepthError
from isana.io.depth_png import intrinsics_for_image, read_depth_image


def write(path: Path, image: np.ndarray) -> Path:
    assert cv2.imwrite(str(path), image)
    return path


def test_a_16_bit_png_loads_as_raw_millimetres(tmp_path: Path) -> None:
    depth = (np.arange(480 * 640, dtype=np.uint32) % 5000).astype(np.uint16).reshape(480, 640)
    got = read_depth_image(write(tmp_path / "d.png", depth))
    assert got.dtype == np.uint16
    np.testing.assert_array_equal(got, depth)


def test_float_metres_load_from_tiff_and_npy(tmp_path: Path) -> None:
    depth = np.linspace(0.5, 4.5, 120 * 160, dtype=np.float32).reshape(120, 160)
    np.testing.assert_array_equal(read_depth_image(write(tmp_path / "d.tiff", depth)), depth)
    np.save(tmp_path / "d.npy", depth.astype(np.float64))
    got = read_depth_image(tmp_path / "d.npy")
    assert got.dtype == np.float32
    np.testing.assert_allclose(got, depth)


def test_a_colour_png_is_refused_as_not_depth(tmp_path: Path) -> None:
    path = write(tmp_path / "c.png", np.zeros((48, 64, 3), np.uint8))
    with pytest.raises(DepthError, match=r"c\.png: is an RGB colour PNG \(64×48, 8-bit\), not depth"):
        read_depth_image(path)


def test_a_16_bit_colour_png_is_refused_too(tmp_path: Path) -> None:
    path = write(tmp_path / "c16.png", np.zeros((48, 64, 3), np.uint16))
    with pytest.raises(DepthError, match=r"RGB colour PNG .*16-bit"):
        read_depth_image(path)


def test_an_8_bit_png_is_refused_because_it_lost_the_range(tmp_path: Path) -> None:
    path = write(tmp_path / "g8.png", np.zeros((48, 64), np.uint8))
    with pytest.raises(DepthError, match="8-bit greyscale PNG; depth needs 16 bits"):
        read_depth_image(path)


def test_an_8_bit_image_of_another_format_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path / "g8.tiff", np.zeros((48, 64), np.uint8))
    with pytest.raises(DepthError, match="is an 8-bit image"):
        read_depth_image(path)


def test_an_empty_file_is_refused(tmp_path: Path) -> None:
    (tmp_path / "empty.png").write_bytes(b"")
    with pytest.raises(DepthError, match=r"empty\.png: is empty \(0 bytes\)"):
        read_depth_image(tmp_path / "empty.png")


def test_a_truncated_png_is_refused_without_library_noise(tmp_path: Path, capfd) -> None:
    good = write(tmp_path / "d.png", (np.random.default_rng(0).random((120, 160)) * 4000).astype(np.uint16))
    data = good.read_bytes()
    (tmp_path / "cut.png").write_bytes(data[: len(data) // 2])
    capfd.readouterr()
    with pytest.raises(DepthError, match=r"cut\.png: PNG is truncated or corrupt"):
        read_depth_image(tmp_path / "cut.png")
    assert capfd.readouterr().err == ""  # libpng's own complaint goes into the message
    (tmp_path / "head.png").write_bytes(data[:20])
    with pytest.raises(DepthError, match="truncated before its header"):
        read_depth_image(tmp_path / "head.png")


def test_a_file_that_is_no_image_is_refused(tmp_path: Path) -> None:
    (tmp_path / "notes.png").write_text("not an image at all\n")
    with pytest.raises(DepthError, match="cannot be decoded as an image"):
        read_depth_image(tmp_path / "notes.png")


def test_a_missing_file_and_a_folder_are_refused(tmp_path: Path) -> None:
    with pytest.raises(DepthError, match="no such file"):
        read_depth_image(tmp_path / "nope.png")
    with pytest.raises(DepthError, match="is a folder"):
        read_depth_image(tmp_path)


def test_a_multi_channel_npy_is_refused(tmp_path: Path) -> None:
    np.save(tmp_path / "rgb.npy", np.zeros((4, 4, 3), np.float32))
    with pytest.raises(DepthError, match="has 3 channels"):
        read_depth_image(tmp_path / "rgb.npy")


def test_intrinsics_must_fit_the_image_size(tmp_path: Path) -> None:
    depth = np.zeros((240, 320), np.uint16)
    with pytest.raises(DepthError, match=r"image is 320×240 but the intrinsics \(cx=320, cy=240\) are for "
                                         r"an image of about 640×480"):
        intrinsics_for_image("half.png", depth, fx=585, fy=585, cx=320, cy=240)
    k = intrinsics_for_image("half.png", depth, fx=292.5, fy=292.5, cx=160, cy=120)
    assert (k.width_px, k.height_px, k.cx) == (320, 240, 160)


def test_iterating_with_prefetch_keeps_the_order_and_hands_errors_back(tmp_path: Path) -> None:
    from isana.io.depth_png import iter_depth_images

    paths = []
    for i in range(5):
        paths.append(write(tmp_path / f"{i}.png", np.full((8, 8), i + 1, np.uint16)))
    (tmp_path / "bad.png").write_bytes(b"")
    paths.insert(2, tmp_path / "bad.png")
    got = list(iter_depth_images(paths))
    assert [p for p, _ in got] == paths
    assert isinstance(got[2][1], DepthError)
    assert [int(img[0, 0]) for p, img in got if not isinstance(img, DepthError)] == [1, 2, 3, 4, 5]
    assert [p for p, _ in iter_depth_images(paths, prefetch=False)] == paths
