"""Absolute trajectory error on evo's ROS_example.bag: isana side by side with evo.

Run in the benchmark environment, which has evo (not a project dependency):

    /work/.venv-bench/bin/python benchmarks/bench_ate.py [BAG]

For ORB-SLAM and S-PTAM against ground truth (ground plane x–z) it prints:
- isana: associate (max 0.01 s), SE(3) Umeyama alignment in 3-D, then projection onto x–z
  (``isana localize eval --plane xz``, as evo_ape since issue 19);
- evo "CLI order" (what ``evo_ape bag BAG groundtruth EST -a --project_to_plane xz`` does):
  SE(3) Umeyama alignment in 3-D, *then* projection (like for like with isana);
- evo "plane first": project, then evo's Umeyama on the planar points (isana before issue 19);
and the median time of each over repeated runs, with ratios.
"""

from __future__ import annotations

import copy
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from isana.io.trajectory import read_trajectory  # noqa: E402
from isana.localization.trajectory import evaluate_ape  # noqa: E402

DEFAULT_BAG = REPO.parent / "shared" / "data" / "rosbags" / "evo_ROS_example.bag"
REPEATS = 7


def median_time(fn, repeats: int = REPEATS) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def evo_stats(ref, est, *, plane_first: bool) -> dict[str, float]:
    from evo.core import metrics, sync
    from evo.core.trajectory import Plane

    r, e = sync.associate_trajectories(copy.deepcopy(ref), copy.deepcopy(est), max_diff=0.01)
    if plane_first:
        r.project(Plane.XZ)
        e.project(Plane.XZ)
        e.align(r, correct_scale=False)
    else:
        e.align(r, correct_scale=False)
        r.project(Plane.XZ)
        e.project(Plane.XZ)
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((r, e))
    stats = ape.get_all_statistics()
    stats["n"] = len(ape.error)
    stats["final"] = float(ape.error[-1])
    return stats


def main() -> int:
    bag = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_BAG
    try:
        from evo.tools import file_interface
        from rosbags.rosbag1 import Reader
    except ImportError:
        print("evo is not installed here; run with the benchmark venv (/work/.venv-bench)", file=sys.stderr)
        return 2
    with Reader(bag) as reader:
        t_evo_read = time.perf_counter()
        evo_ref = file_interface.read_bag_trajectory(reader, "groundtruth")
        evo_est = {name: file_interface.read_bag_trajectory(reader, name) for name in ("ORB-SLAM", "S-PTAM")}
        t_evo_read = time.perf_counter() - t_evo_read
    t_read = time.perf_counter()
    ref = read_trajectory(bag, "groundtruth")
    ests = {name: read_trajectory(bag, name) for name in ("ORB-SLAM", "S-PTAM")}
    t_read = time.perf_counter() - t_read
    print(f"bag: {bag.name}; read 3 topics: isana {t_read * 1000:.0f} ms, evo {t_evo_read * 1000:.0f} ms")
    assert np.allclose(ref.positions_m, evo_ref.positions_xyz)
    print(f"{'estimate':<9} {'method':<24} {'n':>5} {'rmse_m':>8} {'mean_m':>8} {'median':>8} {'max_m':>8} "
          f"{'final':>8} {'ms':>7}")
    for name, est in ests.items():
        t_ours, ours = median_time(lambda est=est: evaluate_ape(est, ref, plane="xz"))
        d = ours.as_dict()
        t_cli, cli = median_time(lambda name=name: evo_stats(evo_ref, evo_est[name], plane_first=False))
        t_pf, pf = median_time(lambda name=name: evo_stats(evo_ref, evo_est[name], plane_first=True))
        rows = [("isana (SE(3), then xz)", d["n"], d["rmse_m"], d["mean_m"], d["median_m"], d["max_m"],
                 d["final_m"], t_ours),
                ("evo CLI order (SE(3))", cli["n"], cli["rmse"], cli["mean"], cli["median"], cli["max"],
                 cli["final"], t_cli),
                ("evo plane first", pf["n"], pf["rmse"], pf["mean"], pf["median"], pf["max"],
                 pf["final"], t_pf)]
        for label, n, rmse, mean, med, mx, final, t in rows:
            print(f"{name:<9} {label:<24} {n:>5} {rmse:>8.4f} {mean:>8.4f} {med:>8.4f} {mx:>8.4f} "
                  f"{final:>8.4f} {t * 1000:>7.1f}")
        print(f"{name:<9} rmse isana - evo CLI order = {d['rmse_m'] - cli['rmse']:.2e} m; "
              f"time ratio evo CLI order / isana = {t_cli / t_ours:.1f}x, "
              f"evo plane first / isana = {t_pf / t_ours:.1f}x")
    evo_ape = Path(sys.executable).with_name("evo_ape")
    if evo_ape.exists():
        for name in ests:
            proc = subprocess.run([str(evo_ape), "bag", str(bag), "groundtruth", name, "-a",
                                   "--project_to_plane", "xz", "--no_warnings"],
                                  capture_output=True, text=True, check=False)
            rmse = [ln.split()[-1] for ln in proc.stdout.splitlines() if ln.strip().startswith("rmse")]
            print(f"evo_ape CLI {name}: rmse {rmse[0] if rmse else '?'} m (exit {proc.returncode})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
