"""Sources benchmark: depth rendering, the simulator, recording and bag replay.

Run: ``python benchmarks/bench_sources.py [--seconds 60] [--repeat 15]``. Each measurement runs its
baseline side by side in this process and prints medians and ratios:

* render: :class:`DepthRenderer` (2-D ray cast per azimuth bin + per-row floor) against a plain
  vectorised 3-D ray march over every pixel (0.05 m steps, rows in blocks), which is also used to
  check the images agree;
* simulator: ``SimulatorSource.next_frame`` while the walker follows a corridor route on the demo
  building (×real time at 30 Hz pose, 5 Hz depth);
* recording: ``BagRecorder`` writing that walk, ROS1 ``.bag`` and ROS 2 ``.mcap``;
* replay: ``open_bag_source`` reading the recording back, against rosbags' own ``AnyReader``
  deserialising the same messages (the floor any reader pays).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from isana.io.bags import BagRecorder, open_bag_source  # noqa: E402
from isana.io.mapfile import load_map  # noqa: E402
from isana.io.sources import SimSettings, SimulatorSource, Walker, load_scene  # noqa: E402
from isana.sim import DepthRenderer  # noqa: E402
from isana.sim.render import _FURNITURE, _WALL, _Grid  # noqa: E402

ROUTE = [(9.0, 6.6), (7.5, 9.0), (7.5, 23.5), (27.0, 24.5), (28.5, 8.0), (9.0, 6.6)]


def median_ms(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1000)
    return statistics.median(times)


def march_render(  # noqa: PLR0917 - a renderer's call plus the baseline's knobs
    renderer: DepthRenderer,
    level_map,
    x_m: float,
    y_m: float,
    yaw_rad: float,
    step_m: float = 0.05,
    block_rows: int = 16,
) -> np.ndarray:
    """Baseline: march every pixel's 3-D ray through the extruded grid, floor and ceiling (metres)."""
    s = renderer.settings
    grid = _Grid(level_map)
    codes = grid.codes.reshape(grid.rows + 2, grid.cols + 2)
    theta = s.tilt_down_rad
    xn = (np.arange(s.width_px) - s.cx) / s.fx
    out = np.full((s.height_px, s.width_px), np.inf, dtype=np.float32)
    n = int(s.max_range_m * 1.1 / step_m)
    t = (np.arange(n) + 0.5) * step_m
    c, sn = math.cos(yaw_rad), math.sin(yaw_rad)
    for v0 in range(0, s.height_px, block_rows):
        yn = (np.arange(v0, min(v0 + block_rows, s.height_px)) - s.cy) / s.fy
        fwd = (math.cos(theta) - yn * math.sin(theta))[:, None, None]
        left = -xn[None, :, None]
        up = (-math.sin(theta) - yn * math.cos(theta))[:, None, None]
        wx = x_m + (fwd * c - left * sn) * t
        wy = y_m + (fwd * sn + left * c) * t
        wz = s.camera_height_m + up * t
        col = np.clip(np.floor((wx - grid.ox) / grid.res).astype(np.intp) + 1, 0, grid.cols + 1)
        row = np.clip(np.floor((wy - grid.oy) / grid.res).astype(np.intp) + 1, 0, grid.rows + 1)
        code = codes[row, col]
        hit = (
            ((code == _WALL) & (wz >= 0) & (wz <= s.wall_height_m))
            | ((code == _FURNITURE) & (wz >= 0) & (wz <= s.furniture_height_m))
            | (wz <= 0)
            | (wz >= s.wall_height_m)
        )
        first = np.where(hit.any(axis=2), hit.argmax(axis=2), -1)
        depth = np.where(first >= 0, t[np.maximum(first, 0)], np.inf)
        out[v0 : v0 + block_rows] = depth
    return out


def walk(smap, scene, settings: SimSettings, seconds: float) -> tuple[SimulatorSource, list]:
    level = smap.level(6)
    walker = Walker(level, 27.0, 6.6, math.pi)
    src = SimulatorSource(smap, scene, walker, settings)
    frames, target = [], 0
    n = round(seconds * settings.pose_rate_hz) + 1
    for _ in range(n):
        frames.append(src.next_frame())
        tx, ty = ROUTE[target]
        if math.hypot(tx - walker.x_m, ty - walker.y_m) < 0.3:
            target = (target + 1) % len(ROUTE)
            tx, ty = ROUTE[target]
        walker.follow(tx, ty, settings.pose_period_s)
    return src, frames


def write_image(renderer: DepthRenderer, level, boxes, path: Path) -> None:
    """Side by side: the view down the east corridor toward the chair, and the north corridor's sign."""
    import cv2

    views = [(28.6, 12.5, math.pi / 2), (14.5, 24.6, 0.0)]
    tiles = []
    for x, y, yaw in views:
        mm = renderer.render(level, x, y, yaw, boxes).astype(np.float32)
        scaled = np.clip(mm / (renderer.settings.max_range_m * 1000.0) * 255.0, 0, 255).astype(np.uint8)
        colour = cv2.applyColorMap(255 - scaled, cv2.COLORMAP_TURBO)
        colour[mm == 0] = 0
        cv2.putText(
            colour,
            f"({x:g}, {y:g}) yaw {math.degrees(yaw):.0f} deg",
            (10, 470),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.6,
            (255, 255, 255),
            1,
            cv2.LINE_AA,
        )
        tiles.append(colour)
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.hstack(tiles))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="length of the simulated walk")
    parser.add_argument("--repeat", type=int, default=15, help="repetitions per timing")
    parser.add_argument("--image", metavar="PNG", help="write a false-colour demo render")
    args = parser.parse_args()

    smap = load_map(REPO / "maps" / "demo" / "building.json")
    scene = load_scene(REPO / "maps" / "demo" / "scene.json")
    settings = SimSettings()
    level = smap.level(6)
    renderer = DepthRenderer(settings)
    poses = [(27.0, 6.6, math.pi), (7.5, 12.0, math.pi / 2), (18.0, 24.6, 0.0), (28.6, 12.0, math.pi / 2)]
    boxes = scene.obstacles_at(0, level=6)
    load = Path("/proc/loadavg").read_text().split()[0]
    print(f"machine load: {load} (2 shared cores; ratios count, not times)")
    print(f"\n== render 640×480 on the demo building level 6 ({len(poses)} poses, {len(boxes)} scene boxes)")
    ours = statistics.median(
        median_ms(lambda p=p: renderer.render(level, *p, boxes), args.repeat) for p in poses
    )
    walls_only = statistics.median(
        median_ms(lambda p=p: renderer.render(level, *p), args.repeat) for p in poses
    )
    t0 = time.perf_counter()
    base_imgs = [march_render(renderer, level, *p) for p in poses]
    base = (time.perf_counter() - t0) * 1000 / len(poses)
    diffs = []
    for p, b in zip(poses, base_imgs):
        ours_m = renderer.render_metres(level, *p)
        both = np.isfinite(b) & np.isfinite(ours_m) & (b < settings.max_range_m)
        diffs.append(float(np.median(np.abs(ours_m[both] - b[both]))))
    print(f"  DepthRenderer.render (walls, furniture, boxes): {ours:8.2f} ms median")
    print(f"  DepthRenderer.render (walls and furniture)    : {walls_only:8.2f} ms median")
    print(f"  baseline 3-D ray march (0.05 m steps)         : {base:8.1f} ms (one run per pose)")
    print(f"  ratio baseline / ours                         : {base / ours:8.1f}×")
    print(
        f"  median |ours − baseline| where both see a surface: {1000 * statistics.median(diffs):.1f} mm "
        "(baseline's own step is 50 mm)"
    )

    if args.image:
        write_image(renderer, level, boxes, Path(args.image))
        print(f"  wrote {args.image}")

    print(f"\n== simulator: a {args.seconds:g} s walk on level 6 (30 Hz pose, 5 Hz depth, following a route)")
    t0 = time.perf_counter()
    src, frames = walk(smap, scene, settings, args.seconds)
    sim_s = time.perf_counter() - t0
    print(
        f"  {len(frames)} frames ({src.stats.depth_frames} with depth) in {sim_s:.2f} s: "
        f"{len(frames) / sim_s:,.0f} frames/s, {args.seconds / sim_s:.1f}× real time; walked "
        f"{src.walker.distance_m:.1f} m"
    )

    with tempfile.TemporaryDirectory() as tmp:
        print("\n== recording that walk")
        bags = {}
        for suffix in (".bag", ".mcap"):
            path = Path(tmp) / f"walk{suffix}"
            t0 = time.perf_counter()
            with BagRecorder(path) as rec:
                for f in frames:
                    rec.write(f)
            dt = time.perf_counter() - t0
            size = path.stat().st_size / 1e6
            bags[suffix] = path
            print(f"  {suffix:6s}: {dt:.2f} s ({args.seconds / dt:.1f}× real time), {size:.0f} MB")

        print("\n== replay: open_bag_source against rosbags AnyReader deserialising the same messages")
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore

        for suffix, path in bags.items():

            def ours_read(path=path) -> int:
                with open_bag_source(path) as source:
                    return sum(1 for _ in source)

            def raw_read(path=path) -> int:
                with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
                    return sum(
                        1 for c, _, raw in reader.messages() if reader.deserialize(raw, c.msgtype) is not None
                    )

            repeat = max(3, args.repeat // 5)
            n = ours_read()
            t_ours = median_ms(ours_read, repeat) / 1000
            t_raw = median_ms(raw_read, repeat) / 1000
            print(
                f"  {suffix:6s}: ours {t_ours:.2f} s = {n / t_ours:,.0f} frames/s, "
                f"{args.seconds / t_ours:.0f}× real time; AnyReader {t_raw:.2f} s; "
                f"ratio ours / AnyReader {t_ours / t_raw:.2f}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
