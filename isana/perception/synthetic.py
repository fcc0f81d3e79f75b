"""Ray-cast depth scenes with ground truth, for testing and measuring the detector.

A scene is a floor plus upright boxes (furniture, walls), upright cylinders (people) and
hanging boxes (head-level signs), all in the user frame (x right, y up, z forward, origin on
the floor under the camera). :func:`render_depth` casts one ray per pixel with the same
camera convention as the detector (:mod:`isana.perception.deskew`) and returns the optical
depth and which object every pixel sees; :func:`add_kinect_noise` degrades it like a
Kinect v1 (axial noise growing with the square of the range, millimetre steps, dropouts,
shadows and flying pixels at depth edges); :func:`visible_truth` says what of each object the
camera really saw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import cv2
import numpy as np

from isana.perception.deskew import camera_to_user_rotation
from isana.types import Intrinsics

__all__ = [
    "Box",
    "Cylinder",
    "ObjectTruth",
    "Scene",
    "add_kinect_noise",
    "random_scene",
    "render_depth",
    "visible_truth",
]

Kind = Literal["furniture", "person", "sign", "wall"]


@dataclass(frozen=True, slots=True)
class Box:
    """An upright box: footprint centre (x, z), half sizes, height span and yaw about up."""

    x_m: float
    z_m: float
    half_width_m: float
    half_length_m: float
    bottom_m: float
    top_m: float
    yaw_rad: float = 0.0
    kind: Kind = "furniture"


@dataclass(frozen=True, slots=True)
class Cylinder:
    """An upright cylinder (a person): centre (x, z), radius and height span."""

    x_m: float
    z_m: float
    radius_m: float
    bottom_m: float
    top_m: float
    kind: Kind = "person"


@dataclass(frozen=True, slots=True)
class Scene:
    """Objects on a floor, seen by a camera at a height with a tilt (down > 0) and roll."""

    objects: tuple[Box | Cylinder, ...]
    camera_height_m: float = 1.2
    pitch_rad: float = 0.0
    roll_rad: float = 0.0
    floor: bool = True


@dataclass(frozen=True, slots=True)
class ObjectTruth:
    """What the camera saw of one object (noise-free), in the user frame."""

    index: int
    kind: Kind
    pixels: int
    x_min_m: float
    x_max_m: float
    z_min_m: float
    z_max_m: float
    bottom_m: float
    top_m: float
    head_level: bool
    nearest_m: float = field(default=math.inf)
    cut_below: bool = False  # its lowest visible part touches the bottom of the image
    parts: tuple[tuple[float, float, float, float], ...] = ()  # (x_min, x_max, z_min, z_max) of every part

    @property
    def x_centre_m(self) -> float:
        """Lateral centre of the visible footprint."""
        return 0.5 * (self.x_min_m + self.x_max_m)

    @property
    def z_centre_m(self) -> float:
        """Forward centre of the visible footprint."""
        return 0.5 * (self.z_min_m + self.z_max_m)


def _rays(intrinsics: Intrinsics, scene: Scene) -> np.ndarray:
    u = (np.arange(intrinsics.width_px) - intrinsics.cx) / intrinsics.fx
    v = (np.arange(intrinsics.height_px) - intrinsics.cy) / intrinsics.fy
    cam = np.stack(np.broadcast_arrays(u[None, :], v[:, None], np.ones((1, 1))), axis=-1)
    return cam @ camera_to_user_rotation(scene.roll_rad, scene.pitch_rad).T  # (H, W, 3)


def _hit_box(box: Box, origin: np.ndarray, rays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c, s = math.cos(box.yaw_rad), math.sin(box.yaw_rad)
    ox, oz = origin[0] - box.x_m, origin[2] - box.z_m
    lx, lz = c * ox + s * oz, -s * ox + c * oz  # into the box's frame
    dx = c * rays[..., 0] + s * rays[..., 2]
    dz = -s * rays[..., 0] + c * rays[..., 2]
    dy = rays[..., 1]
    t_near = np.full(dx.shape, -np.inf)
    t_far = np.full(dx.shape, np.inf)
    normal_cos = np.zeros(dx.shape)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for o, d, lo, hi in ((lx, dx, -box.half_width_m, box.half_width_m),
                             (origin[1], dy, box.bottom_m, box.top_m),
                             (lz, dz, -box.half_length_m, box.half_length_m)):
            t1 = (lo - o) / d
            t2 = (hi - o) / d
            t_lo = np.where(d == 0, np.where((o >= lo) & (o <= hi), -np.inf, np.inf), np.minimum(t1, t2))
            t_hi = np.where(d == 0, np.where((o >= lo) & (o <= hi), np.inf, -np.inf), np.maximum(t1, t2))
            better = t_lo > t_near
            normal_cos = np.where(better, np.abs(d), normal_cos)
            t_near = np.maximum(t_near, t_lo)
            t_far = np.minimum(t_far, t_hi)
    hit = (t_near <= t_far) & (t_near > 0)
    return np.where(hit, t_near, np.inf), normal_cos


def _hit_cylinder(cyl: Cylinder, origin: np.ndarray, rays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ox, oz = origin[0] - cyl.x_m, origin[2] - cyl.z_m
    dx, dy, dz = rays[..., 0], rays[..., 1], rays[..., 2]
    a = dx * dx + dz * dz
    b = 2 * (ox * dx + oz * dz)
    c = ox * ox + oz * oz - cyl.radius_m ** 2
    disc = b * b - 4 * a * c
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        root = np.sqrt(np.where(disc >= 0, disc, np.nan))
        t_side = (-b - root) / (2 * a)
        y_side = origin[1] + t_side * dy
        side_ok = (disc >= 0) & (t_side > 0) & (y_side >= cyl.bottom_m) & (y_side <= cyl.top_m)
        t = np.where(side_ok, t_side, np.inf)
        hx, hz = ox + t_side * dx, oz + t_side * dz
        cos_side = np.abs(hx * dx + hz * dz) / (cyl.radius_m * np.sqrt(dx * dx + dy * dy + dz * dz))
        cos = np.where(side_ok, cos_side, 0.0)
        for cap in (cyl.top_m, cyl.bottom_m):
            t_cap = (cap - origin[1]) / dy
            cx, cz = ox + t_cap * dx, oz + t_cap * dz
            cap_ok = (t_cap > 0) & (cx * cx + cz * cz <= cyl.radius_m ** 2) & (t_cap < t)
            t = np.where(cap_ok, t_cap, t)
            cos = np.where(cap_ok, np.abs(dy) / np.sqrt(dx * dx + dy * dy + dz * dz), cos)
    return t, cos


def render_depth(scene: Scene, intrinsics: Intrinsics) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(depth_m float32, label int16, incidence cosine float32) per pixel.

    ``depth_m`` is the optical-axis depth (what a depth camera reports), ``inf`` where the ray
    hits nothing; ``label`` is 0 for the floor, ``i + 1`` for ``scene.objects[i]`` and -1 for
    nothing. The cosine between ray and surface normal drives grazing-angle dropouts.
    """
    rays = _rays(intrinsics, scene)
    norms = np.linalg.norm(rays, axis=-1)
    origin = np.array([0.0, scene.camera_height_m, 0.0])
    depth = np.full(rays.shape[:2], np.inf)
    label = np.full(rays.shape[:2], -1, dtype=np.int16)
    cosine = np.zeros(rays.shape[:2])
    if scene.floor:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            t_floor = np.where(rays[..., 1] < 0, -scene.camera_height_m / rays[..., 1], np.inf)
        depth = t_floor
        label = np.where(np.isfinite(t_floor), 0, -1).astype(np.int16)
        cosine = np.abs(rays[..., 1]) / norms
    for i, obj in enumerate(scene.objects):
        if isinstance(obj, Box):
            t, cos = _hit_box(obj, origin, rays)
            cos = cos / norms
        else:
            t, cos = _hit_cylinder(obj, origin, rays)
        nearer = t < depth
        depth = np.where(nearer, t, depth)
        label = np.where(nearer, i + 1, label).astype(np.int16)
        cosine = np.where(nearer, cos, cosine)
    far = depth > 1.0e6  # grazing floor rays: farther than float32 can say, and than any sensor sees
    depth = np.where(far, np.inf, depth)
    label = np.where(far, -1, label).astype(np.int16)
    return depth.astype(np.float32), label, cosine.astype(np.float32)


def add_kinect_noise(depth_m: np.ndarray, cosine: np.ndarray, rng: np.random.Generator, *,
                     dropout: float = 0.03, min_depth_m: float = 0.5, max_depth_m: float = 6.0,
                     flying: float = 0.3, shadow: float = 0.4, grazing_deg: float = 78.0) -> np.ndarray:
    """A Kinect-v1-like 16-bit millimetre image (0 = no reading) from a clean depth.

    Axial noise ``σ = 1.2 mm + 1.9 mm·(z - 0.4 m)²`` (Nguyen et al. 2012), millimetre
    quantisation, random dropouts (``dropout`` of the pixels plus a few dropout blobs),
    no reading beyond ``[min_depth_m, max_depth_m]`` or at grazing incidence, and at depth
    edges a share ``shadow`` of invalid pixels and ``flying`` of pixels between both sides.
    """
    z = depth_m.astype(np.float64)
    finite = np.isfinite(z)
    z = np.where(finite, z, 0.0)
    sigma = 0.0012 + 0.0019 * (z - 0.4) ** 2
    noisy = z + rng.standard_normal(z.shape) * sigma
    h, w = z.shape
    # Depth edges: a jump of more than 4 % of the range to a 4-neighbour.
    pad = np.pad(np.where(finite, z, 1e3), 1, mode="edge")
    neighbours = np.stack([pad[:-2, 1:-1], pad[2:, 1:-1], pad[1:-1, :-2], pad[1:-1, 2:]])
    far_side = neighbours.max(axis=0)
    edge = (far_side - np.where(finite, z, 1e3)) > 0.04 * np.maximum(z, 0.5)
    edge |= (np.where(finite, z, 1e3)[None] - neighbours).max(axis=0) > 0.04 * np.maximum(z, 0.5)
    roll = rng.random(z.shape)
    flying_px = edge & (roll < flying) & finite & (far_side < 1e3)
    mix = rng.random(z.shape)
    noisy = np.where(flying_px, z + mix * (np.minimum(far_side, 1e3) - z), noisy)
    invalid = ~finite | (z < min_depth_m) | (z > max_depth_m)
    invalid |= edge & (roll >= flying) & (roll < flying + shadow)
    invalid |= rng.random(z.shape) < dropout
    invalid |= cosine < math.cos(math.radians(grazing_deg))
    yy, xx = np.mgrid[0:h, 0:w]
    for _ in range(int(rng.integers(0, 4))):  # specular / absorbing patches
        cy, cx = rng.uniform(0, h), rng.uniform(0, w)
        ry, rx = rng.uniform(3, 12), rng.uniform(3, 20)
        invalid |= ((yy - cy) / ry) ** 2 + ((xx - cx) / rx) ** 2 < 1
    out = np.round(np.clip(noisy, 0, 65.535) * 1000.0)
    out[invalid | (noisy <= 0)] = 0
    return out.astype(np.uint16)


def visible_truth(scene: Scene, intrinsics: Intrinsics, depth_m: np.ndarray, label: np.ndarray,
                  cosine: np.ndarray | None = None, *, max_range_m: float = 5.0,
                  floor_clearance_m: float = 0.1, max_height_m: float = 2.0, head_low_m: float = 1.0,
                  grazing_deg: float = 78.0) -> list[ObjectTruth]:
    """What of each object the clean render shows that a detector could report.

    Only points above ``floor_clearance_m``, within ``max_range_m`` (planar) and, when the
    incidence ``cosine`` is given, seen less obliquely than ``grazing_deg`` (what the sensor
    of :func:`add_kinect_noise` can measure at all) count; an object with none is left out.
    ``pixels`` is how many such points there are; the footprint is that of their largest
    connected part (occlusion can split an object); ``top_m`` is the highest of them (capped at
    ``max_height_m``); ``head_level`` is the truth of the object's geometry (its bottom at or
    above ``head_low_m``).
    """
    rays = _rays(intrinsics, scene)
    pts = rays * np.where(np.isfinite(depth_m), depth_m, 0.0)[..., None]
    pts[..., 1] += scene.camera_height_m
    planar = np.hypot(pts[..., 0], pts[..., 2])
    detectable = (pts[..., 1] >= floor_clearance_m) & (planar <= max_range_m)
    if cosine is not None:
        detectable &= cosine >= math.cos(math.radians(grazing_deg))
    truths = []
    for i, obj in enumerate(scene.objects):
        mine = (label == i + 1) & detectable
        n = int(mine.sum())
        if n == 0:
            continue
        p, parts = _largest_part(pts[mine])
        rows = np.nonzero(mine)[0]
        truths.append(ObjectTruth(
            index=i, kind=obj.kind, pixels=n,
            x_min_m=float(p[:, 0].min()), x_max_m=float(p[:, 0].max()),
            z_min_m=float(p[:, 2].min()), z_max_m=float(p[:, 2].max()),
            bottom_m=float(p[:, 1].min()), top_m=float(min(p[:, 1].max(), max_height_m)),
            head_level=obj.bottom_m >= head_low_m,
            nearest_m=float(np.hypot(p[:, 0], p[:, 2]).min()),
            cut_below=bool(rows.max() >= label.shape[0] - 2),
            parts=parts,
        ))
    return truths


def _largest_part(points: np.ndarray, cell_m: float = 0.05
                  ) -> tuple[np.ndarray, tuple[tuple[float, float, float, float], ...]]:
    """The points of the largest 8-connected part of a footprint, and the extent of every part
    (an object split by occlusion shows as several; a detector reports each, the truth follows
    the biggest)."""
    ix = np.floor(points[:, 0] / cell_m).astype(int)
    iz = np.floor(points[:, 2] / cell_m).astype(int)
    ix -= ix.min()
    iz -= iz.min()
    grid = np.zeros((iz.max() + 1, ix.max() + 1), np.uint8)
    grid[iz, ix] = 1
    n, labels = cv2.connectedComponents(grid, connectivity=8)
    point_label = labels[iz, ix]
    parts = []
    for k in range(1, n):
        q = points[point_label == k]
        parts.append((float(q[:, 0].min()), float(q[:, 0].max()), float(q[:, 2].min()), float(q[:, 2].max())))
    if n <= 2:
        return points, tuple(parts)
    biggest = int(np.argmax(np.bincount(point_label, minlength=n)[1:])) + 1
    return points[point_label == biggest], tuple(parts)


def _footprint_radius(obj: Box | Cylinder) -> float:
    if isinstance(obj, Cylinder):
        return obj.radius_m
    return math.hypot(obj.half_width_m, obj.half_length_m)


def random_scene(rng: np.random.Generator, *, n_objects: tuple[int, int] = (2, 6),
                 max_range_m: float = 5.0, gap_m: float = 0.4) -> Scene:
    """A random room: camera 1.0–1.5 m high, tilted down 0–25°, rolled ±5°; furniture boxes,
    people (cylinders) and hanging signs placed in view, at least ``gap_m`` apart."""
    height = float(rng.uniform(1.0, 1.5))
    pitch = math.radians(float(rng.uniform(0.0, 25.0)))
    roll = math.radians(float(rng.uniform(-5.0, 5.0)))
    objects: list[Box | Cylinder] = []
    wanted = int(rng.integers(n_objects[0], n_objects[1] + 1))
    tries = 0
    while len(objects) < wanted and tries < 200:
        tries += 1
        kind = rng.choice(["furniture", "furniture", "person", "sign"])
        z = float(rng.uniform(0.9, max_range_m - 0.3))
        x = float(rng.uniform(-1.0, 1.0)) * z * math.tan(math.radians(24.0))
        obj: Box | Cylinder
        if kind == "furniture":
            obj = Box(x, z, float(rng.uniform(0.2, 0.6)), float(rng.uniform(0.2, 0.4)), 0.0,
                      float(rng.uniform(0.4, 1.0)), float(rng.uniform(-0.6, 0.6)), "furniture")
        elif kind == "person":
            obj = Cylinder(x, z, float(rng.uniform(0.18, 0.28)), 0.0, float(rng.uniform(1.5, 1.9)))
        else:
            bottom = float(rng.uniform(1.2, 1.6))
            obj = Box(x, z, float(rng.uniform(0.2, 0.45)), float(rng.uniform(0.03, 0.15)), bottom,
                      bottom + float(rng.uniform(0.2, 0.35)), 0.0, "sign")
        r = _footprint_radius(obj)
        if math.hypot(x, z) + r > max_range_m - 0.1:
            continue
        if all(math.hypot(x - o.x_m, z - o.z_m) >= r + _footprint_radius(o) + gap_m for o in objects):
            objects.append(obj)
    return Scene(tuple(objects), height, pitch, roll)
