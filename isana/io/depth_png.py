"""Reading depth images from files, with one clear error per unusable file.

Depth comes as 16-bit single-channel PNG (``16UC1``; millimetres in Kinect, RealSense, TUM and
7-Scenes data, any scale with ``depth_scale_m``), as 32-bit float TIFF / EXR / ``.npy``
(``32FC1``, metres), or as 16-bit TIFF / PGM. A colour image, an 8-bit image, an empty or
truncated file and an image whose size does not fit the intrinsics are refused with a
:class:`~isana.errors.DepthError` naming the file, what was found and what to do.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import struct
import sys
import tempfile
from collections.abc import Iterable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

import cv2
import numpy as np

from isana.errors import DepthError
from isana.types import Intrinsics

__all__ = [
    "intrinsics_for_image",
    "iter_depth_images",
    "read_depth_image",
]

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNG_COLOUR = {0: "greyscale", 2: "RGB colour", 3: "palette colour", 4: "greyscale + alpha",
               6: "RGBA colour"}
_WANT = "a single-channel depth image (16-bit PNG in millimetres, or 32-bit float metres)"
_PRINCIPAL_POINT_SLACK = 0.2  # the principal point must lie within 20 % of the image centre
MAX_FILE_BYTES = 256 * 1024 * 1024
MAX_SIDE_PX = 16384
MAX_PIXELS = 40_000_000  # 16-bit: 80 MB decoded; the largest depth sensors give ~1 million


_sink: list = []  # one scratch file per process for native stderr


@contextlib.contextmanager
def _native_stderr_captured() -> Iterator[list[str]]:
    """Capture what C libraries (libpng) write on file descriptor 2 while decoding."""
    captured: list[str] = []
    fd = 2  # what C code writes to, whatever sys.stderr has become
    try:
        os.fstat(fd)
    except OSError:
        yield captured
        return
    if not _sink:
        _sink.append(tempfile.TemporaryFile())  # noqa: SIM115 - kept open for the process
        atexit.register(_sink[0].close)  # closed at exit, not left to the garbage collector
    sink = _sink[0]
    with contextlib.suppress(AttributeError, OSError, ValueError):
        sys.stderr.flush()
    saved = os.dup(fd)
    os.dup2(sink.fileno(), fd)
    try:
        yield captured
    finally:
        os.dup2(saved, fd)
        os.close(saved)
        if sink.tell() or os.fstat(sink.fileno()).st_size:
            sink.seek(0)
            text = sink.read().decode("utf-8", "replace")
            sink.seek(0)
            sink.truncate()
            captured.extend(line.strip() for line in text.splitlines() if line.strip())


def _png_header(path: Path, data: bytes) -> tuple[int, int, int, int] | None:
    """(width, height, bit depth, colour type) of a PNG, None when ``data`` is not a PNG."""
    if not data.startswith(_PNG_SIGNATURE):
        return None
    if len(data) < 33 or data[12:16] != b"IHDR":
        raise DepthError(f"{path}: PNG file is truncated before its header; re-export the depth image")
    width, height, bit_depth, colour = struct.unpack(">IIBB", data[16:26])
    return width, height, bit_depth, colour


def _check_png(path: Path, header: tuple[int, int, int, int]) -> None:
    width, height, bit_depth, colour = header
    if width > MAX_SIDE_PX or height > MAX_SIDE_PX or width * height > MAX_PIXELS:
        raise DepthError(f"{path}: PNG header says {width}×{height} pixels, more than a depth camera gives "
                         f"(at most {MAX_SIDE_PX} a side and {MAX_PIXELS // 1_000_000} million pixels); "
                         "not decoded; pass a depth frame")
    if colour != 0:
        kind = _PNG_COLOUR.get(colour, f"colour type {colour}")
        article = "an" if kind[0] in "AERaeiou" else "a"
        raise DepthError(f"{path}: is {article} {kind} PNG ({width}×{height}, {bit_depth}-bit), not depth; "
                         f"expected {_WANT}; pass the depth image, not the colour one")
    if bit_depth < 16:
        raise DepthError(f"{path}: is an {bit_depth}-bit greyscale PNG; depth needs 16 bits per pixel "
                         "(an 8-bit image has lost the range); export the depth as 16-bit millimetres")
    if width == 0 or height == 0:
        raise DepthError(f"{path}: PNG has no pixels ({width}×{height})")


def _check_array(path: Path, image: np.ndarray) -> np.ndarray:
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[:, :, 0]
    if image.ndim != 2:
        channels = image.shape[2] if image.ndim == 3 else "?"
        raise DepthError(f"{path}: has {channels} channels (a colour image?); expected {_WANT}")
    if image.size == 0:
        raise DepthError(f"{path}: image has no pixels")
    if image.dtype in (np.uint8, np.int8):
        raise DepthError(f"{path}: is an 8-bit image; depth needs 16-bit integers (millimetres) or "
                         "32-bit floats (metres); export the depth at full precision")
    if image.dtype in (np.uint16, np.float32):
        return image
    if image.dtype == np.float64:
        return image.astype(np.float32)
    if image.dtype in (np.uint32, np.int32, np.int16) and image.size and int(image.min()) >= 0 \
            and int(image.max()) <= 0xFFFF:
        return image.astype(np.uint16)
    raise DepthError(f"{path}: pixels of type {image.dtype} are not depth; expected {_WANT}")


def read_depth_image(path: str | Path) -> np.ndarray:
    """The depth image in ``path``: a 2-D ``uint16`` (raw units) or ``float32`` (metres) array.

    Raises:
        DepthError: missing, empty, truncated or undecodable file; colour, multi-channel or
            8-bit image; pixels that are not numbers.
    """
    from isana.io.safe_files import read_regular_bytes

    p = Path(path)
    if not p.exists():
        raise DepthError(f"{p}: no such file; check the path")
    # Regular files only (/dev/zero, a FIFO), and no file bigger than a depth image can be.
    data = read_regular_bytes(p, "depth image", max_bytes=MAX_FILE_BYTES, error=DepthError)
    if not data:
        raise DepthError(f"{p}: is empty (0 bytes); expected {_WANT}")
    if p.suffix.lower() == ".npy":
        return _read_npy(p)
    header = _png_header(p, data)
    if header is not None:
        _check_png(p, header)
    with _native_stderr_captured() as native:
        image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None:
        detail = f" ({native[-1].removeprefix('libpng error: ')})" if native else ""
        what = "PNG is truncated or corrupt" if header is not None else "cannot be decoded as an image"
        raise DepthError(f"{p}: {what}{detail}; expected {_WANT}")
    if native and image is not None:
        sys.stderr.write("".join(f"isana: {p}: {line}\n" for line in native))
    return _check_array(p, image)


def _read_npy(path: Path) -> np.ndarray:
    try:
        image = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as err:
        raise DepthError(f"{path}: is not a readable .npy array ({err}); expected {_WANT}") from None
    if not isinstance(image, np.ndarray):
        raise DepthError(f"{path}: holds no array; expected {_WANT}")
    return _check_array(path, image)


def intrinsics_for_image(path: str | Path, depth: np.ndarray, *, fx: float, fy: float, cx: float,
                         cy: float) -> Intrinsics:
    """The intrinsics of ``depth`` (its own size), or DepthError when the size does not fit.

    A principal point (cx, cy) outside the middle of the image means the image is not the
    one the intrinsics describe (e.g. a 320×240 frame with 640×480 intrinsics).
    """
    height, width = int(depth.shape[0]), int(depth.shape[1])
    off_x = abs(cx - (width - 1) / 2) / width
    off_y = abs(cy - (height - 1) / 2) / height
    if off_x > _PRINCIPAL_POINT_SLACK or off_y > _PRINCIPAL_POINT_SLACK:
        expected = f"about {round(2 * cx)}×{round(2 * cy)}"
        raise DepthError(f"{path}: image is {width}×{height} but the intrinsics (cx={cx:g}, cy={cy:g}) are "
                         f"for an image of {expected}; pass the intrinsics of this camera and resolution")
    return Intrinsics(width, height, fx, fy, cx, cy)


def _read_or_error(path: str | Path) -> np.ndarray | DepthError:
    try:
        return read_depth_image(path)
    except DepthError as err:
        return err


def iter_depth_images(paths: Iterable[str | Path], *, prefetch: bool = True
                      ) -> Iterator[tuple[str | Path, np.ndarray | DepthError]]:
    """(path, image or the DepthError it raised) for each path, in order.

    With ``prefetch`` the next file is read and decoded on a helper thread while the caller
    works on the current one (OpenCV decodes without holding the GIL), so a long run of
    frames costs about max(decode, detect) a frame instead of their sum.
    """
    items = list(paths)
    if not prefetch or len(items) < 2:
        for path in items:
            yield path, _read_or_error(path)
        return
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="depth-read") as pool:
        pending: Future = pool.submit(_read_or_error, items[0])
        for i, path in enumerate(items):
            result = pending.result()
            if i + 1 < len(items):
                pending = pool.submit(_read_or_error, items[i + 1])
            yield path, result
