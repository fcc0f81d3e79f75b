"""Depth images of a level's walls extruded to a height, its furniture, the floor, and scene boxes.

Walls are vertical and the floor flat, and the simulated camera only pitches (no roll), so the
image splits into two cheap parts: what a pixel would hit on the floor or ceiling depends on its
row alone (precomputed once), and where it meets a wall depends only on its horizontal direction.
Each frame casts one 2-D ray per azimuth bin (0.1°, about a pixel) through the grid and gathers
the distances for every pixel; scene boxes are intersected only inside their projected outline.

Depth is the optical-frame z (x right, y down, z forward) in millimetres, ``uint16``, 0 = no return.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from isana.mapping.model import LevelMap
from isana.sim.scene import SceneBox
from isana.sim.settings import SimSettings

__all__ = ["DepthRenderer"]

_FREE, _WALL, _FURNITURE = 0, 1, 2


class _Grid:
    """A level's cells as codes (free, wall, furniture) with a one-cell free border."""

    def __init__(self, level_map: LevelMap) -> None:
        walls = np.asarray(level_map.walls, dtype=bool)
        furniture = np.asarray(level_map.furniture, dtype=bool)
        rows, cols = walls.shape
        codes = np.zeros((rows + 2, cols + 2), dtype=np.uint8)
        codes[1:-1, 1:-1][furniture] = _FURNITURE
        codes[1:-1, 1:-1][walls] = _WALL
        self.codes = codes.ravel()
        self.rows, self.cols = rows, cols
        self.res = float(level_map.resolution_m)
        self.ox, self.oy = float(level_map.origin_x_m), float(level_map.origin_y_m)
        self.has_furniture = bool(furniture.any())


class DepthRenderer:
    """Renders 16-bit depth images for a fixed camera (intrinsics, height, tilt) of :class:`SimSettings`."""

    def __init__(self, settings: SimSettings) -> None:
        self.settings = s = settings
        theta = s.tilt_down_rad
        xn = ((np.arange(s.width_px) - s.cx) / s.fx).astype(np.float64)
        yn = ((np.arange(s.height_px) - s.cy) / s.fy).astype(np.float64)
        # body frame (forward, left, up) components of the un-normalised ray (xn, yn, 1)
        fwd = math.cos(theta) - yn * math.sin(theta)  # (H,)
        left = -xn  # (W,)
        up = -math.sin(theta) - yn * math.cos(theta)  # (H,)
        horiz = np.hypot(fwd[:, None], left[None, :])  # (H, W)
        alpha = np.arctan2(left[None, :], fwd[:, None])  # azimuth relative to the heading, CCW
        step = math.radians(s.azimuth_step_deg)
        self._alpha0 = float(alpha.min())
        self._alpha1 = float(alpha.max())
        self._fwd_min, self._fwd_max = float(fwd.min()), float(fwd.max())
        n_bins = math.ceil((float(alpha.max()) - self._alpha0) / step) + 1
        self._bin_alpha = self._alpha0 + np.arange(n_bins) * step
        self._bins = np.rint((alpha - self._alpha0) / step).astype(np.intp).ravel()
        self._inv_h = (1.0 / horiz).astype(np.float32).ravel()
        self._fwd = fwd.astype(np.float32)
        self._left = left.astype(np.float32)
        self._up = up.astype(np.float32)
        self._up_pix = np.repeat(up.astype(np.float32), s.width_px)
        h = s.camera_height_m
        with np.errstate(divide="ignore"):
            floor_t = np.where(up < 0, h / -up, np.inf)
            ceil_t = (
                np.where(up > 0, (s.wall_height_m - h) / up, np.inf)
                if s.ceiling
                else np.full_like(up, np.inf)
            )
            top_t = np.where(up < 0, (s.furniture_height_m - h) / up, np.inf)
        self._base_t = np.minimum(floor_t, ceil_t).astype(np.float32)  # (H,)
        self._furn_top_t = np.repeat(top_t.astype(np.float32), s.width_px)
        self._wall_limit: np.ndarray | None = None
        if not s.ceiling:
            with np.errstate(divide="ignore"):
                limit = np.where(up > 0, (s.wall_height_m - h) / up, np.inf)
            self._wall_limit = np.repeat(limit.astype(np.float32), s.width_px)
        max_s = s.max_range_m * float(horiz.max())
        self._ray_s = np.arange(0.0, max_s, 1.0).astype(np.float64)  # replaced per grid resolution
        self._grids: list[tuple[LevelMap, _Grid]] = []
        self._samples: dict[float, np.ndarray] = {}
        self._max_s = max_s

    # ---------------------------------------------------------------- 2-D ray casting

    def _grid(self, level_map: LevelMap) -> _Grid:
        """The level's cell codes, cached per level map (the map object is kept, so its id stays unique)."""
        for cached_map, grid in self._grids:
            if cached_map is level_map:
                return grid
        grid = _Grid(level_map)
        self._grids = [(level_map, grid), *self._grids[:7]]
        return grid

    def _sample_distances(self, res: float) -> np.ndarray:
        ds = self._samples.get(res)
        if ds is None:
            step = res / 2.0
            ds = (np.arange(math.ceil(self._max_s / step)) + 0.5) * step
            self._samples[res] = ds
        return ds

    def cast(
        self, level_map: LevelMap, x_m: float, y_m: float, yaw_rad: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Horizontal distances per azimuth bin: (first wall, first furniture entry, its exit); inf = none."""
        grid = self._grid(level_map)
        phi = yaw_rad + self._bin_alpha
        c, s = np.cos(phi), np.sin(phi)
        ds = self._sample_distances(grid.res)
        inv = 1.0 / grid.res
        dsf = ds.astype(np.float32)[None, :]
        colf = (c.astype(np.float32)[:, None] * np.float32(inv)) * dsf
        colf += np.float32((x_m - grid.ox) * inv + 1.0)
        rowf = (s.astype(np.float32)[:, None] * np.float32(inv)) * dsf
        rowf += np.float32((y_m - grid.oy) * inv + 1.0)
        np.clip(colf, 0, grid.cols + 1, out=colf)
        np.clip(rowf, 0, grid.rows + 1, out=rowf)
        col = colf.astype(np.int32)
        row = rowf.astype(np.int32)
        codes = grid.codes[row * np.int32(grid.cols + 2) + col]
        n = ds.size
        wall = codes == _WALL
        k_wall = np.where(wall.any(axis=1), wall.argmax(axis=1), n)
        d_wall = self._refine(grid, x_m, y_m, c, s, row, col, k_wall, ds)
        inf = np.full(phi.size, np.inf)
        if not grid.has_furniture:
            return d_wall, inf, inf
        furn = codes == _FURNITURE
        k_in = np.where(furn.any(axis=1), furn.argmax(axis=1), n)
        k_in = np.where(k_in < k_wall, k_in, n)
        after = (np.arange(n)[None, :] > k_in[:, None]) & ~furn
        k_out = np.where(after.any(axis=1), after.argmax(axis=1), n)
        d_in = self._refine(grid, x_m, y_m, c, s, row, col, k_in, ds, _FURNITURE)
        d_out = np.where(k_out < n, ds[np.minimum(k_out, n - 1)] - ds[0], np.inf)
        d_out = np.where(np.isfinite(d_in), np.maximum(d_out, d_in), np.inf)
        return d_wall, d_in, d_out

    @staticmethod
    def _refine(  # noqa: PLR0917 - the ray cast's arrays, passed as they are
        grid: _Grid,
        x_m: float,
        y_m: float,
        c: np.ndarray,
        s: np.ndarray,
        row: np.ndarray,
        col: np.ndarray,
        k: np.ndarray,
        ds: np.ndarray,
        code: int = _WALL,
    ) -> np.ndarray:
        """Exact entry distance of each ray into the first cell of ``code`` it crosses.

        The first sample inside such a cell may sit one cell past where the ray entered the run
        (it can cross a corner between samples), so the hit cell and its four neighbours are
        intersected exactly and the nearest entry is kept.
        """
        n = ds.size
        hit = k < n
        out = np.full(k.size, np.inf)
        if not hit.any():
            return out
        idx = np.flatnonzero(hit)
        kk = k[idx]
        r0 = row[idx, kk]
        q0 = col[idx, kk]
        cc, ss = c[idx], s[idx]
        best = np.full(idx.size, np.inf)
        width = grid.cols + 2
        with np.errstate(divide="ignore", invalid="ignore"):
            for dr, dq in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)):
                r = np.clip(r0 + dr, 0, grid.rows + 1)
                q = np.clip(q0 + dq, 0, grid.cols + 1)
                is_code = grid.codes[r * width + q] == code
                x0 = grid.ox + (q - 1) * grid.res
                y0 = grid.oy + (r - 1) * grid.res
                tx1, tx2 = (x0 - x_m) / cc, (x0 + grid.res - x_m) / cc
                ty1, ty2 = (y0 - y_m) / ss, (y0 + grid.res - y_m) / ss
                t_in = np.maximum(np.fmin(tx1, tx2), np.fmin(ty1, ty2))
                t_out = np.minimum(np.fmax(tx1, tx2), np.fmax(ty1, ty2))
                ok = is_code & (t_in <= t_out) & (t_out >= 0) & np.isfinite(t_in)
                best = np.where(ok, np.minimum(best, np.maximum(t_in, 0.0)), best)
        out[idx] = np.where(np.isfinite(best), best, ds[kk])
        return out

    # ---------------------------------------------------------------- images

    def render_metres(
        self, level_map: LevelMap, x_m: float, y_m: float, yaw_rad: float, boxes: Sequence[SceneBox] = ()
    ) -> np.ndarray:
        """Depth in metres (float32, inf = no return) as seen from the walker's floor point."""
        s = self.settings
        h_px, w_px = s.height_px, s.width_px
        d_wall, d_in, d_out = self.cast(level_map, x_m, y_m, yaw_rad)
        # a wall beyond where the ray meets the floor (or ceiling) is hidden by it: min() is exact
        t = d_wall.astype(np.float32)[self._bins]
        t *= self._inv_h
        if self._wall_limit is not None:  # no ceiling: rays above the walls see nothing
            t[t > self._wall_limit] = np.inf
        t = t.reshape(h_px, w_px)
        np.minimum(t, self._base_t[:, None], out=t)
        if np.isfinite(d_in).any():
            self._furniture(t, d_in, d_out)
        for box in boxes:
            if box.level == level_map.level:
                self._box(t, box, x_m, y_m, yaw_rad)
        return t

    def _furniture(self, t: np.ndarray, d_in: np.ndarray, d_out: np.ndarray) -> None:
        """Front faces and tops of furniture, only for pixels whose azimuth bin meets some."""
        s = self.settings
        flat = t.reshape(-1)
        idx = np.flatnonzero(np.isfinite(d_in)[self._bins])
        bins = self._bins[idx]
        s_in = d_in.astype(np.float32)[bins]
        s_out = d_out.astype(np.float32)[bins]
        inv_h = self._inv_h[idx]
        t_front = s_in * inv_h
        z = np.float32(s.camera_height_m) + t_front * self._up_pix[idx]
        front = np.where((z >= 0) & (z <= np.float32(s.furniture_height_m)), t_front, np.float32(np.inf))
        top_t = self._furn_top_t[idx]
        s_top = top_t / inv_h
        top = np.where((s_top >= s_in) & (s_top <= s_out), top_t, np.float32(np.inf))
        flat[idx] = np.minimum(flat[idx], np.minimum(front, top))

    def _columns_of(
        self, box: SceneBox, cf: float, cl: float, cp: float, sp: float
    ) -> tuple[int, int] | None:
        """Image columns a box close to or partly behind the camera can cover (None: out of view)."""
        s = self.settings
        corners = [
            (cf + a * cp - b * sp, cl + a * sp + b * cp)
            for a in (-box.length_m / 2, box.length_m / 2)
            for b in (-box.width_m / 2, box.width_m / 2)
        ]
        # the camera inside the footprint (or touching it): every column may see the box, unless the
        # camera is inside the box itself, which then shows nothing (rays start inside and only leave)
        rel_f, rel_l = -cf * cp - cl * sp, cf * sp - cl * cp
        if abs(rel_f) <= box.length_m / 2 + 0.05 and abs(rel_l) <= box.width_m / 2 + 0.05:
            inside = (
                abs(rel_f) < box.length_m / 2
                and abs(rel_l) < box.width_m / 2
                and box.bottom_m < s.camera_height_m < box.top_m
            )
            return None if inside else (0, s.width_px)
        nearest = min(math.hypot(fw, lf) for fw, lf in corners)
        if nearest > self._max_s:
            return None
        centre = math.atan2(cl, cf)
        offsets = [
            math.atan2(math.sin(math.atan2(lf, fw) - centre), math.cos(math.atan2(lf, fw) - centre))
            for fw, lf in corners
        ]
        lo, hi = centre + min(offsets), centre + max(offsets)
        if hi < self._alpha0 - 0.01 or lo > self._alpha1 + 0.01:
            return None
        if self._fwd_min <= 0.05 or lo <= -math.pi / 2 + 0.05 or hi >= math.pi / 2 - 0.05:
            return (0, s.width_px)
        us = [s.cx - s.fx * math.tan(a) * f for a in (lo, hi) for f in (self._fwd_min, self._fwd_max)]
        u0, u1 = max(0, math.floor(min(us)) - 1), min(s.width_px, math.ceil(max(us)) + 2)
        return None if u0 >= u1 else (u0, u1)

    def _box(self, t: np.ndarray, box: SceneBox, x_m: float, y_m: float, yaw_rad: float) -> None:
        s = self.settings
        theta = s.tilt_down_rad
        cy, sy = math.cos(yaw_rad), math.sin(yaw_rad)
        dx, dy = box.x_m - x_m, box.y_m - y_m
        cf, cl = dx * cy + dy * sy, -dx * sy + dy * cy  # box centre, body frame
        psi = box.yaw_rad - yaw_rad
        cp, sp = math.cos(psi), math.sin(psi)
        # project the 8 corners to find the pixel window
        us, vs = [], []
        behind = False
        for a in (-box.length_m / 2, box.length_m / 2):
            for b in (-box.width_m / 2, box.width_m / 2):
                pf, pl = cf + a * cp - b * sp, cl + a * sp + b * cp
                for zz in (box.bottom_m, box.top_m):
                    pu = zz - s.camera_height_m
                    xo = -pl
                    yo = -pf * math.sin(theta) - pu * math.cos(theta)
                    zo = pf * math.cos(theta) - pu * math.sin(theta)
                    if zo <= 0.05:
                        behind = True
                        continue
                    us.append(s.cx + s.fx * xo / zo)
                    vs.append(s.cy + s.fy * yo / zo)
        if not behind:
            u0 = max(0, math.floor(min(us)))
            u1 = min(s.width_px, math.ceil(max(us)) + 1)
            v0 = max(0, math.floor(min(vs)))
            v1 = min(s.height_px, math.ceil(max(vs)) + 1)
            if u0 >= u1 or v0 >= v1:
                return
        else:
            columns = self._columns_of(box, cf, cl, cp, sp)
            if columns is None:
                return
            (u0, u1), v0, v1 = columns, 0, s.height_px
        fwd = self._fwd[v0:v1, None]
        left = self._left[None, u0:u1]
        up = self._up[v0:v1, None]
        o_a = -cf * cp - cl * sp
        o_b = cf * sp - cl * cp
        d_a = fwd * cp + left * sp
        d_b = -fwd * sp + left * cp
        with np.errstate(divide="ignore", invalid="ignore"):
            a1, a2 = (-box.length_m / 2 - o_a) / d_a, (box.length_m / 2 - o_a) / d_a
            b1, b2 = (-box.width_m / 2 - o_b) / d_b, (box.width_m / 2 - o_b) / d_b
            z1 = (box.bottom_m - s.camera_height_m) / up
            z2 = (box.top_m - s.camera_height_m) / up
        near = np.maximum(np.maximum(np.minimum(a1, a2), np.minimum(b1, b2)), np.minimum(z1, z2))
        far = np.minimum(np.minimum(np.maximum(a1, a2), np.maximum(b1, b2)), np.maximum(z1, z2))
        hit = (near <= far) & (near > 0)
        window = t[v0:v1, u0:u1]
        np.minimum(window, np.where(hit, near, np.inf).astype(np.float32), out=window)

    def render(
        self, level_map: LevelMap, x_m: float, y_m: float, yaw_rad: float, boxes: Sequence[SceneBox] = ()
    ) -> np.ndarray:
        """Depth in millimetres (uint16, 0 = no return within ``min_range_m``..``max_range_m``)."""
        s = self.settings
        t = self.render_metres(level_map, x_m, y_m, yaw_rad, boxes)
        t = np.where((t >= s.min_range_m) & (t <= s.max_range_m), t, np.float32(0.0))
        t *= np.float32(1000.0)
        t += np.float32(0.5)
        return t.astype(np.uint16)
