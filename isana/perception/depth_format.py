"""What a 16-bit depth image's numbers mean: known dataset encodings and sanity checks (issue 19).

Depth PNGs all look alike but are not: TUM stores 5000 units per metre, 7-Scenes millimetres
with 65535 for "no return", NYU's raw Kinect frames hold 11-bit *disparity* (2047 = no return),
SUN RGB-D rotates millimetres left by three bits. Read as millimetres, each gives obstacles at
the wrong range with no complaint. :func:`interpret_depth` converts a named format
(``--depth-format``), and without one checks that millimetres are plausible: it converts
the unmistakable encodings (disparity, bit rotation) with a note saying what it assumed, and
refuses a scale that puts the scene out of any indoor depth camera's reach.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from isana.errors import DepthError

__all__ = [
    "DEPTH_FORMATS",
    "DepthInterpretation",
    "interpret_depth",
]

#: format name -> metres per unit after conversion (nyu-raw becomes float metres)
DEPTH_FORMATS: dict[str, float] = {
    "tum": 1.0 / 5000.0,
    "7scenes": 0.001,
    "nyu-raw": 1.0,
    "sunrgbd": 0.001,
    "mm": 0.001,
    "m": 1.0,
}
_KINECT_NO_RETURN = 2047
_MAX_MEDIAN_M = 6.0  # the median valid depth of an indoor frame, beyond any depth camera's reach
_MIN_MAX_M = 0.2  # a frame whose farthest pixel is nearer than this is in another unit


@dataclass(frozen=True, slots=True, eq=False)
class DepthInterpretation:
    """The image as the detector should read it, its metres per unit, and what was assumed."""

    depth: np.ndarray
    scale_m: float
    note: str | None = None


def _nyu_raw(raw: np.ndarray) -> np.ndarray:
    """Kinect v1 disparity (0..2047) to float metres (NYU toolbox: 351.3 / (1092.5 - d)), 0 = none."""
    d = raw.astype(np.float32)
    with np.errstate(divide="ignore"):
        metres = 351.3 / (1092.5 - d)
    ok = (raw > 0) & (raw < _KINECT_NO_RETURN) & (metres > 0) & (metres <= 10.0)
    return np.where(ok, metres, 0.0).astype(np.float32)


def _sunrgbd(raw: np.ndarray) -> np.ndarray:
    """SUN RGB-D's stored value (millimetres rotated left by 3 bits) back to millimetres."""
    v = raw.astype(np.uint16)
    return ((v >> 3) | (v << 13)).astype(np.uint16)


def _convert(depth: np.ndarray, fmt: str, source: str) -> DepthInterpretation:
    if fmt not in DEPTH_FORMATS:
        names = ", ".join(DEPTH_FORMATS)
        raise DepthError(f"{source}: unknown depth format {fmt!r}; expected one of {names}")
    if depth.dtype.kind == "f":
        if fmt != "m":
            raise DepthError(f"{source}: is a float image (metres), not the 16-bit {fmt} encoding; "
                             "drop --depth-format or give --depth-format m")
        return DepthInterpretation(depth, 1.0)
    if fmt == "nyu-raw":
        return DepthInterpretation(_nyu_raw(depth), 1.0)
    if fmt == "sunrgbd":
        return DepthInterpretation(_sunrgbd(depth), 0.001)
    if fmt == "7scenes":
        return DepthInterpretation(np.where(depth == 0xFFFF, 0, depth).astype(depth.dtype), 0.001)
    return DepthInterpretation(depth, DEPTH_FORMATS[fmt])


def interpret_depth(depth: np.ndarray, *, source: str, fmt: str | None = None,
                    scale_m: float | None = None) -> DepthInterpretation:
    """The depth image with its encoding resolved.

    ``fmt`` (a :data:`DEPTH_FORMATS` name) converts as that dataset stores depth, trusted. Else
    a 16-bit image is read at ``scale_m`` metres per unit (default millimetres) after checks:
    raw disparity and bit-rotated values are converted (``note`` says so), a scale that puts
    the median depth beyond 6 m or every pixel nearer than 0.2 m is refused. Float images are
    metres.
    """
    if fmt is not None:
        return _convert(depth, fmt, source)
    if depth.dtype.kind == "f":
        return DepthInterpretation(depth, 1.0)
    scale = 0.001 if scale_m is None else float(scale_m)
    unit = "millimetres" if scale == 0.001 else f"{scale:g} m per unit"
    valid = depth[depth > 0]
    if valid.size == 0:
        return DepthInterpretation(depth, scale)
    top = int(valid.max())
    if top <= _KINECT_NO_RETURN and np.count_nonzero(valid == _KINECT_NO_RETURN) >= 0.001 * depth.size:
        return DepthInterpretation(_nyu_raw(depth), 1.0, (
            f"{source}: assumed raw Kinect disparity (values 0-2047, 2047 = no return, as NYU raw) and "
            "converted it with depth = 351.3 / (1092.5 - d) m; give --depth-format mm if it is millimetres"))
    if valid.size >= 1000 and np.count_nonzero(valid & 7) <= 0.005 * valid.size and top > 8 * 500:
        return DepthInterpretation(_sunrgbd(depth), 0.001, (
            f"{source}: assumed SUN RGB-D depth (millimetres rotated left by 3 bits: every value a "
            "multiple of 8) and converted it; give --depth-format mm if it is plain millimetres"))
    median_m = float(np.median(valid)) * scale
    if median_m > _MAX_MEDIAN_M:
        raise DepthError(
            f"{source}: read as {unit} its median depth is {median_m:.1f} m, beyond an indoor "
            "depth camera's range; give the encoding: --depth-format tum (5000 per metre), "
            "7scenes, nyu-raw, sunrgbd, mm or m, or the right --depth-scale M")
    if top * scale < _MIN_MAX_M:
        raise DepthError(
            f"{source}: read as {unit} every depth is under {_MIN_MAX_M:g} m (largest value {top}); "
            "are the pixels metres? give --depth-format m or the right --depth-scale M")
    return DepthInterpretation(depth, scale)
