"""Obstacle detection: speed against the plain numpy baseline, and quality on known scenes.

    python benchmarks/bench_detect.py [--quick] [--scenes N] [--figures docs/img] [--json OUT]

Speed: the 50 real 7-Scenes frames (640×480 16-bit PNG, decoding included) and ray-cast
224×172 Tango-size frames, the fast detector and the plain numpy one
(:mod:`isana.perception.reference`: float64 points, ``np.add.at``) interleaved frame by frame
in this process; medians and ratios. The floor is "decode + one float pass over the pixels".
Quality: random ray-cast rooms (floor, furniture boxes, people as cylinders, hanging signs;
camera 1.0–1.5 m, tilt 0–25°, roll ±5°, Kinect-like noise) scored against the ground truth,
and the 7-Scenes frames levelled from their poses, checked for consistency frame to frame.
The machine is shared: absolute times are noise, ratios are what count.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import cv2
import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from isana.io.depth_png import read_depth_image  # noqa: E402
from isana.perception.detector import DetectionSettings, ObstacleDetector  # noqa: E402
from isana.perception.evaluation import MatchScore, score_obstacles  # noqa: E402
from isana.perception.floor import level_sequence  # noqa: E402
from isana.perception.reference import ReferenceDetector  # noqa: E402
from isana.perception.synthetic import (  # noqa: E402
    Scene,
    add_kinect_noise,
    random_scene,
    render_depth,
    visible_truth,
)
from isana.types import Intrinsics  # noqa: E402

SEVEN = REPO.parent / "shared" / "data" / "depth" / "7scenes_tsdf_fusion_50frames"
KINECT = Intrinsics(640, 480, 585.0, 585.0, 320.0, 240.0)
TANGO = Intrinsics(224, 172, 210.0, 210.0, 111.5, 85.5)


def _ms(seconds: list[float]) -> float:
    return statistics.median(seconds) * 1e3


def _best_of_rounds(seconds: list[float], n_frames: int) -> float:
    """Median over frames of each frame's fastest round: the cost with the least interference."""
    per_frame = np.asarray(seconds[: len(seconds) // n_frames * n_frames]).reshape(-1, n_frames)
    return float(np.median(per_frame.min(axis=0))) * 1e3


def _p10(seconds: list[float]) -> float:
    """The 10th percentile: close to what the code costs when the shared machine is quiet."""
    return float(np.percentile(seconds, 10)) * 1e3


def seven_scenes() -> tuple[list[Path], list[np.ndarray]]:
    """The 7-Scenes depth files and their camera-to-world poses."""
    files = sorted(SEVEN.glob("frame-*.depth.png"))
    poses = [np.loadtxt(str(f).replace(".depth.png", ".pose.txt")) for f in files]
    return files, poses


def bench_speed_seven(rounds: int, baseline_frames: int) -> dict[str, float]:
    """Decode + detect per 640×480 frame, fast and baseline interleaved."""
    files, poses = seven_scenes()
    depths = [read_depth_image(f).astype(np.float64) / 1000 for f in files]
    _, levels = level_sequence(depths, poses, KINECT)
    fast = ObstacleDetector()
    slow = ReferenceDetector()
    t_fast, t_detect, t_decode, t_floor, t_slow = [], [], [], [], []
    args = [{"depth_scale_m": 0.001, "roll_rad": lv.roll_rad, "pitch_rad": lv.pitch_rad,
             "camera_height_m": lv.camera_height_m} for lv in levels]
    # Each round runs every variant over the frames in turn (so none pays for the cache damage
    # another leaves), the slow baseline on the first rounds only.
    for r in range(rounds):
        for f in files:  # the floor: decode, then one float pass over the pixels
            t0 = time.perf_counter()
            d = read_depth_image(f)
            t1 = time.perf_counter()
            _ = d.astype(np.float32) * np.float32(0.001)
            t_floor.append(time.perf_counter() - t0)
            t_decode.append(t1 - t0)
        for f, kw in zip(files, args):
            t0 = time.perf_counter()
            d = read_depth_image(f)
            t1 = time.perf_counter()
            fast.detect(d, KINECT, **kw)
            t2 = time.perf_counter()
            t_fast.append(t2 - t0)
            t_detect.append(t2 - t1)
        if r < 2:
            for f, kw in list(zip(files, args))[: max(1, baseline_frames // 2)]:
                t0 = time.perf_counter()
                d = read_depth_image(f)
                slow.detect(d, KINECT, **kw)
                t_slow.append(time.perf_counter() - t0)
    # Throughput as `isana detect` runs a list of frames: the next PNG decodes on a helper
    # thread while this one is detected.
    from isana.io.depth_png import iter_depth_images

    t_stream = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for (_, d), lv in zip(iter_depth_images(files), levels):
            fast.detect(d, KINECT, depth_scale_m=0.001, roll_rad=lv.roll_rad, pitch_rad=lv.pitch_rad,
                        camera_height_m=lv.camera_height_m)
        t_stream.append((time.perf_counter() - t0) / len(files))
    out = {
        "fast_stream_ms": min(t_stream) * 1e3,
        "fast_ms": _ms(t_fast), "fast_detect_only_ms": _ms(t_detect), "decode_ms": _ms(t_decode),
        "floor_ms": _ms(t_floor), "baseline_ms": _ms(t_slow),
        "fast_p10_ms": _p10(t_fast), "fast_detect_only_p10_ms": _p10(t_detect),
        "decode_p10_ms": _p10(t_decode),
        "floor_p10_ms": _p10(t_floor), "baseline_p10_ms": _p10(t_slow),
        "fast_best_ms": _best_of_rounds(t_fast, len(files)),
        "fast_detect_only_best_ms": _best_of_rounds(t_detect, len(files)),
        "decode_best_ms": _best_of_rounds(t_decode, len(files)),
        "floor_best_ms": _best_of_rounds(t_floor, len(files)),
        "baseline_best_ms": _best_of_rounds(t_slow, max(1, baseline_frames // 2)),
    }
    out["ratio_fast_to_baseline"] = out["fast_ms"] / out["baseline_ms"]
    out["ratio_fast_to_floor"] = out["fast_ms"] / out["floor_ms"]
    out["rate_hz"] = 1000.0 / out["fast_ms"]
    return out


def bench_speed_tango(n_frames: int, rounds: int) -> dict[str, float]:
    """Decode + detect per 224×172 frame (ray-cast, encoded as 16-bit PNG in memory)."""
    rng = np.random.default_rng(7)
    encoded = []
    scenes: list[Scene] = []
    for _ in range(n_frames):
        scene = random_scene(rng)
        depth_m, _, cosine = render_depth(scene, TANGO)
        ok, buf = cv2.imencode(".png", add_kinect_noise(depth_m, cosine, rng))
        assert ok
        encoded.append(buf)
        scenes.append(scene)
    fast = ObstacleDetector()
    slow = ReferenceDetector()
    t_fast, t_slow = [], []
    for r in range(rounds):
        for buf, scene in zip(encoded, scenes):
            kw = {"depth_scale_m": 0.001, "roll_rad": scene.roll_rad, "pitch_rad": scene.pitch_rad,
                  "camera_height_m": scene.camera_height_m}
            t0 = time.perf_counter()
            d = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED)
            fast.detect(d, TANGO, **kw)
            t_fast.append(time.perf_counter() - t0)
            if r == 0:
                t0 = time.perf_counter()
                d = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED)
                slow.detect(d, TANGO, **kw)
                t_slow.append(time.perf_counter() - t0)
    return {"fast_ms": _ms(t_fast), "baseline_ms": _ms(t_slow), "fast_p10_ms": _p10(t_fast),
            "baseline_p10_ms": _p10(t_slow), "ratio_fast_to_baseline": _ms(t_fast) / _ms(t_slow)}


def bench_quality(n_scenes: int, intrinsics: Intrinsics,
                  seed: int = 2026) -> tuple[MatchScore, dict[str, int]]:
    """Recall, precision and errors over random ray-cast rooms."""
    rng = np.random.default_rng(seed)
    total = MatchScore()
    kinds: dict[str, int] = {}
    for k in range(n_scenes):
        scene = random_scene(rng)
        depth_m, label, cosine = render_depth(scene, intrinsics)
        noisy = add_kinect_noise(depth_m, cosine, rng)
        truths = visible_truth(scene, intrinsics, depth_m, label, cosine)
        for t in truths:
            kinds[t.kind] = kinds.get(t.kind, 0) + 1
        detector = ObstacleDetector(DetectionSettings(camera_height_m=scene.camera_height_m))
        result = detector.detect(noisy, intrinsics, depth_scale_m=0.001, roll_rad=scene.roll_rad,
                                 pitch_rad=scene.pitch_rad)
        total.merge(score_obstacles(result.obstacles, truths,
                                    tag=f"scene {k} (h {scene.camera_height_m:.2f} m, "
                                        f"tilt {math.degrees(scene.pitch_rad):.0f}°)"))
    return total, kinds


def bench_seven_consistency(figures: Path | None) -> dict[str, object]:
    """All 50 frames processed; obstacles followed in the world frame from frame to frame."""
    files, poses = seven_scenes()
    depths = [read_depth_image(f) for f in files]
    up, levels = level_sequence([d.astype(np.float64) / 1000 for d in depths], poses, KINECT)
    detector = ObstacleDetector()
    results = []
    for d, lv in zip(depths, levels):
        results.append(detector.detect(d, KINECT, depth_scale_m=0.001, roll_rad=lv.roll_rad,
                                       pitch_rad=lv.pitch_rad, camera_height_m=lv.camera_height_m))
    # World position of each obstacle's footprint centre: user frame → camera → world.
    tracks: list[list[tuple[int, np.ndarray, object]]] = []
    from isana.perception.deskew import camera_to_user_rotation

    for i, (res, lv, pose) in enumerate(zip(results, levels, poses)):
        rot = camera_to_user_rotation(lv.roll_rad, lv.pitch_rad)
        for o in res.obstacles:
            user = np.array([o.x_m, lv.camera_height_m, o.z_m])  # at camera height, above the centre
            cam = rot.T @ (user - np.array([0.0, lv.camera_height_m, 0.0]))
            world = pose[:3, :3] @ cam + pose[:3, 3]
            best = None
            for tr in tracks:
                last_i, last_w, _ = tr[-1]
                dist = float(np.linalg.norm(last_w - world))
                if last_i == i - 1 and dist < 0.35 and (best is None or dist < best[0]):
                    best = (dist, tr)
            if best is None:
                tracks.append([(i, world, o)])
            else:
                best[1].append((i, world, o))
    long_tracks = [tr for tr in tracks if len(tr) >= 10]
    summary = {
        "frames": len(results),
        "obstacles_per_frame": [len(r.obstacles) for r in results],
        "floor_fit_applied": sum(r.floor.applied for r in results),
        "up_world": [round(float(v), 4) for v in up],
        "pitch_deg_range": [round(math.degrees(min(lv.pitch_rad for lv in levels)), 1),
                            round(math.degrees(max(lv.pitch_rad for lv in levels)), 1)],
        "roll_deg_range": [round(math.degrees(min(lv.roll_rad for lv in levels)), 1),
                           round(math.degrees(max(lv.roll_rad for lv in levels)), 1)],
        "height_m_range": [round(min(lv.camera_height_m for lv in levels), 3),
                           round(max(lv.camera_height_m for lv in levels), 3)],
        "tracks": [
            {"frames": len(tr), "first": tr[0][0], "last": tr[-1][0],
             "world_spread_m": round(float(np.linalg.norm(np.std([w for _, w, _ in tr], axis=0))), 3),
             "top_m": [round(min(o.top_m for _, _, o in tr), 2), round(max(o.top_m for _, _, o in tr), 2)],
             "bottom_m": [round(min(o.bottom_m for _, _, o in tr), 2),
                          round(max(o.bottom_m for _, _, o in tr), 2)],
             "width_m": [round(min(o.width_m for _, _, o in tr), 2),
                         round(max(o.width_m for _, _, o in tr), 2)]}
            for tr in long_tracks
        ],
    }
    if figures is not None:
        _write_figures(figures, files, depths, results)
    return summary


def _sheet(depth_mm: np.ndarray, result, max_mm: float) -> np.ndarray:
    from isana.perception.render import render_front_view, render_top_view

    colour = cv2.applyColorMap(np.clip(depth_mm / max_mm * 255, 0, 255).astype(np.uint8), cv2.COLORMAP_TURBO)
    colour[depth_mm == 0] = 0
    top = render_top_view(result, px_per_cell=4)
    front = render_front_view(result, px_per_cell=4)
    scale = top.shape[1] / colour.shape[1]
    colour = cv2.resize(colour, (top.shape[1], round(colour.shape[0] * scale)), interpolation=cv2.INTER_AREA)
    return np.vstack([colour, top, front])


def write_raycast_figure(folder: Path) -> None:
    """A ray-cast room with a person, a chair-sized box and a head-level sign, as the docs show."""
    from isana.perception.synthetic import Box, Cylinder

    scene = Scene((Box(-0.9, 2.2, 0.3, 0.25, 0.0, 0.8, 0.3), Cylinder(0.6, 3.2, 0.22, 0.0, 1.75),
                   Box(-0.2, 1.8, 0.3, 0.05, 1.35, 1.65, 0.0, "sign"), Box(1.6, 4.3, 0.5, 0.3, 0.0, 1.0)),
                  camera_height_m=1.3, pitch_rad=math.radians(12), roll_rad=math.radians(3))
    depth_m, _, cosine = render_depth(scene, KINECT)
    noisy = add_kinect_noise(depth_m, cosine, np.random.default_rng(1))
    result = ObstacleDetector(DetectionSettings(camera_height_m=1.3)).detect(
        noisy, KINECT, depth_scale_m=0.001, roll_rad=scene.roll_rad, pitch_rad=scene.pitch_rad)
    folder.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(folder / "perception_raycast_example.png"), _sheet(noisy, result, 5000))
    for o in result.obstacles:
        print(f"  figure obstacle x {o.x_m:+.2f} z {o.z_m:.2f} w {o.width_m:.2f} "
              f"{o.bottom_m:.2f}-{o.top_m:.2f} m"
              f"{' head level' if o.head_level else ''}")
    print(f"  figure free directions {list(result.free_directions_deg)}")


def _write_figures(folder: Path, files: list[Path], depths: list[np.ndarray], results: list) -> None:
    write_raycast_figure(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for index in (0, 25, 49):
        name = files[index].name.replace(".depth.png", "")
        sheet = _sheet(depths[index], results[index], 3000)
        cv2.imwrite(str(folder / f"perception_7scenes_{name}.png"), sheet)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer rounds and scenes")
    parser.add_argument("--scenes", type=int, default=None, help="ray-cast scenes for quality (default 200)")
    parser.add_argument("--figures", type=Path, default=None, help="write perception_* figures here")
    parser.add_argument("--json", type=Path, default=None, help="also write the numbers as JSON")
    args = parser.parse_args()
    quick = args.quick
    n_scenes = args.scenes or (40 if quick else 200)
    report: dict[str, object] = {}

    if SEVEN.is_dir():
        speed = bench_speed_seven(rounds=2 if quick else 4, baseline_frames=10 if quick else 50)
        report["speed_640x480_7scenes"] = speed
        print("640×480 7-Scenes frames, PNG decoding included (median per frame; 10th percentile)")
        print(f"  fast detector      {speed['fast_ms']:7.2f} ms; {speed['fast_p10_ms']:.2f} ms  "
              f"({speed['rate_hz']:.0f} Hz; {speed['fast_detect_only_ms']:.2f}; "
              f"{speed['fast_detect_only_p10_ms']:.2f} ms after decoding)")
        print(f"  fast, streamed     {speed['fast_stream_ms']:7.2f} ms a frame (decoding the next frame "
              "on a helper thread, as isana detect does)")
        print(f"  plain numpy        {speed['baseline_ms']:7.2f} ms; {speed['baseline_p10_ms']:.2f} ms")
        print(f"  floor (decode+1 pass) {speed['floor_ms']:4.2f} ms; {speed['floor_p10_ms']:.2f} ms  "
              f"(PNG decode alone {speed['decode_ms']:.2f}; {speed['decode_p10_ms']:.2f} ms)")
        print(f"  fast / baseline    {speed['ratio_fast_to_baseline']:7.3f}   (target <= 0.25)")
        print(f"  fast / floor       {speed['ratio_fast_to_floor']:7.2f}")
        print(f"  best of rounds (median over frames): fast {speed['fast_best_ms']:.2f} ms "
              f"(detect {speed['fast_detect_only_best_ms']:.2f} + decode {speed['decode_best_ms']:.2f}), "
              f"floor {speed['floor_best_ms']:.2f} ms, plain numpy {speed['baseline_best_ms']:.1f} ms")
    else:
        print(f"7-Scenes frames not found at {SEVEN}; skipping the real-frame benchmarks")
    tango = bench_speed_tango(n_frames=10 if quick else 30, rounds=3 if quick else 10)
    report["speed_224x172_raycast"] = tango
    print("224×172 ray-cast frames, PNG decoding included (median per frame; 10th percentile)")
    print(f"  fast {tango['fast_ms']:.2f}; {tango['fast_p10_ms']:.2f} ms, plain numpy "
          f"{tango['baseline_ms']:.2f}; {tango['baseline_p10_ms']:.2f} ms, "
          f"ratio {tango['ratio_fast_to_baseline']:.3f}")

    for name, intrinsics in (("640x480", KINECT), ("224x172", TANGO)):
        t0 = time.perf_counter()
        score, kinds = bench_quality(n_scenes if name == "640x480" else max(20, n_scenes // 4), intrinsics)
        lat = score.lateral_errors_m or [0.0]
        top = score.top_errors_m or [0.0]
        q = {
            "scenes": n_scenes if name == "640x480" else max(20, n_scenes // 4),
            "visible_objects_counted": score.truths, "recall": score.recall, "precision": score.precision,
            "detections": score.detections, "fragments": score.fragments,
            "head_level_wrong": score.head_level_wrong,
            "head_level_unknowable": score.head_level_unknowable,
            "head_level_unknowable_flagged": score.head_level_unknowable_flagged,
            "top_error_max_m": max(top), "top_error_p95_m": float(np.percentile(top, 95)),
            "top_within_0.2_m": float(np.mean(np.array(top) <= 0.2)),
            "lateral_error_max_m": max(lat), "lateral_error_p95_m": float(np.percentile(lat, 95)),
            "lateral_within_0.15_m": float(np.mean(np.array(lat) <= 0.15)),
            "objects_seen_by_kind": kinds, "missed": score.missed[:20], "false": score.false[:20],
        }
        report[f"quality_raycast_{name}"] = q
        print(f"ray-cast scenes {name}: {q['scenes']} rooms, {score.truths} visible obstacles "
              f"({time.perf_counter() - t0:.0f} s)")
        print(f"  recall {score.recall:.3f}  precision {score.precision:.3f} "
              f"({score.detections} boxes, {score.fragments} fragments of occluded objects)")
        print(f"  head-level flag wrong {score.head_level_wrong} of "
              f"{score.found - score.head_level_unknowable} ({score.head_level_unknowable} more cut off "
              f"below 1 m by the image edge, {score.head_level_unknowable_flagged} of them flagged)")
        print(f"  top error max {q['top_error_max_m']:.3f} m "
              f"(p95 {q['top_error_p95_m']:.3f}); lateral centre error max {q['lateral_error_max_m']:.3f} m "
              f"(p95 {q['lateral_error_p95_m']:.3f})")
        for line in score.missed[:5] + score.false[:5]:
            print("   ", line)

    if SEVEN.is_dir():
        seven = bench_seven_consistency(args.figures)
        report["seven_scenes"] = seven
        print(f"7-Scenes: {seven['frames']} frames processed; obstacles per frame "
              f"{min(seven['obstacles_per_frame'])}–{max(seven['obstacles_per_frame'])}; "
              f"pitch {seven['pitch_deg_range']}°, roll {seven['roll_deg_range']}°, "
              f"camera height {seven['height_m_range']} m (levelled from the poses)")
        for tr in seven["tracks"]:
            print(f"  obstacle seen in {tr['frames']} frames ({tr['first']}–{tr['last']}), world spread "
                  f"{tr['world_spread_m']} m, width {tr['width_m']} m, bottom {tr['bottom_m']}, "
                  f"top {tr['top_m']} m")
    if args.json:
        args.json.write_text(json.dumps(report, indent=2, default=float) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
