"""Per-intrinsics ray tables of the detector: normalised image coordinates of every pixel.

Built once per image size and pixel stride and reused for every frame (the detector's speed
rests on never building a point list).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from isana.types import Intrinsics

__all__ = ["FLOOR_STRIDE", "Rays", "rays_for"]

FLOOR_STRIDE = 8  # the floor estimate and refinement look at every 8th pixel in each direction


@dataclass(slots=True)
class Rays:
    """Per-intrinsics tables: normalised image coordinates of every (strided) pixel."""

    a: np.ndarray  # (u - cx) / fx, float32, image shaped
    b: np.ndarray  # (v - cy) / fy
    border_a: np.ndarray
    border_b: np.ndarray
    floor_a: np.ndarray  # sub-sampled for the floor fit, float64
    floor_b: np.ndarray
    work: list[np.ndarray] = field(default_factory=list)
    # The three per-axis coefficient images of the last rotation: a camera on a fixed mount
    # (or a frame source that repeats the tilt) reuses them.
    coeff_key: tuple[float, ...] = ()
    coeffs: list[np.ndarray] = field(default_factory=list)


def rays_for(intrinsics: Intrinsics, stride: int) -> Rays:
    u = np.arange(0, intrinsics.width_px, stride, dtype=np.float64)
    v = np.arange(0, intrinsics.height_px, stride, dtype=np.float64)
    a_u = (u - intrinsics.cx) / intrinsics.fx
    b_v = (v - intrinsics.cy) / intrinsics.fy
    a = np.ascontiguousarray(np.broadcast_to(a_u.astype(np.float32)[None, :], (v.size, u.size)))
    b = np.ascontiguousarray(np.broadcast_to(b_v.astype(np.float32)[:, None], (v.size, u.size)))
    border_a = np.concatenate([a_u, a_u, np.full(v.size, a_u[0]), np.full(v.size, a_u[-1])])
    border_b = np.concatenate([np.full(u.size, b_v[0]), np.full(u.size, b_v[-1]), b_v, b_v])
    fa = a[::FLOOR_STRIDE, ::FLOOR_STRIDE].astype(np.float64)
    fb = b[::FLOOR_STRIDE, ::FLOOR_STRIDE].astype(np.float64)
    work = [np.empty((v.size, u.size), np.float32) for _ in range(3)]
    return Rays(a, b, border_a, border_b, fa, fb, work)
