"""Planning benchmark: exact octile A* against pyastar2d and other planners, side by side.

Run: ``python benchmarks/bench_plan.py [--repeats 3] [--queries 300]``.

1. Whole process, the issue's target: a 700 × 640 building grid (35 × 32 m at 5 cm, walls
   inflated by 0.3 m) with long queries. ``isana plan --grid --scen --json`` against a Python
   process that reads the same files and runs pyastar2d (C++ A*, not exact on diagonals).
2. In process, per query: our jump point search (the default), A* with the octile heuristic,
   A* with ALT landmarks, the plain Python fallback, scipy's Dijkstra, pyastar2d.
3. Inflation, pruning and re-planning around a new obstacle on the same grid.

Absolute times are noise on a shared machine; read the ratios. pyastar2d is needed only here
(``pip install pyastar2d``); it is not a dependency of ISANA.
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _building import building_blocked, long_queries

from isana.planning.astar import GridSearch, _search
from isana.planning.grid import inflate, traversable
from isana.planning.prune import prune_path

RES_M = 0.05
SAFETY_M = 0.3

PYASTAR_SCRIPT = r"""
import sys, numpy as np, pyastar2d
grid_path, scen_path = sys.argv[1], sys.argv[2]
lines = open(grid_path).read().splitlines()
h = int(lines[1].split()[1]); w = int(lines[2].split()[1])
rows = lines[4:4 + h]
free = np.array([[ch in '.GS' for ch in r[:w]] for r in rows])
weights = np.where(free, 1.0, np.inf).astype(np.float32)
out = []
for i, line in enumerate(open(scen_path).read().splitlines()[1:]):
    f = line.split('\t')
    sx, sy, gx, gy = map(int, f[4:8])
    path = pyastar2d.astar_path(weights, (sy, sx), (gy, gx), allow_diagonal=True)
    if path is None:
        out.append('{"index":%d,"length":-1}' % i)
        continue
    d = np.abs(np.diff(path, axis=0)).sum(axis=1)
    length = float((d == 1).sum() + np.sqrt(2.0) * (d == 2).sum())
    out.append('{"index":%d,"length":%r}' % (i, length))
sys.stdout.write('\n'.join(out) + '\n')
"""


def write_benchmark_files(folder: Path, free: np.ndarray, queries) -> tuple[Path, Path]:
    """The grid as a MovingAI .map and the queries as a .scen (x = column, y = row)."""
    rows, cols = free.shape
    grid_path = folder / "building-700-640.map"
    body = "\n".join("".join("." if v else "@" for v in row) for row in free)
    grid_path.write_text(f"type octile\nheight {rows}\nwidth {cols}\nmap\n{body}\n")
    search = GridSearch(free)
    lines = ["version 1"]
    for (sr, sc), (gr, gc) in queries:
        opt = search.length((sr, sc), (gr, gc))
        lines.append(f"0\t{grid_path.name}\t{cols}\t{rows}\t{sc}\t{sr}\t{gc}\t{gr}\t{opt:.8f}")
    scen_path = folder / "building-700-640.scen"
    scen_path.write_text("\n".join(lines) + "\n")
    return grid_path, scen_path


def time_process(cmd: list[str]) -> tuple[float, str]:
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, done.stdout


def median_ms(fn, repeats: int = 20) -> float:
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(ts)


def scipy_graph(free: np.ndarray):
    """The 8-connected, no-corner-cutting grid graph as a scipy CSR matrix."""
    from scipy.sparse import csr_matrix

    rows, cols = free.shape
    idx = np.arange(rows * cols).reshape(rows, cols)
    src, dst, w = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0, r1 = max(0, -dr), rows - max(0, dr)
        c0, c1 = max(0, -dc), cols - max(0, dc)
        a = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        if dr and dc:
            a &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        s = idx[r0:r1, c0:c1][a]
        t = idx[r0 + dr : r1 + dr, c0 + dc : c1 + dc][a]
        cost = math.sqrt(2.0) if dr and dc else 1.0
        src += [s, t]
        dst += [t, s]
        w += [np.full(s.size, cost), np.full(s.size, cost)]
    n = rows * cols
    return csr_matrix((np.concatenate(w), (np.concatenate(src), np.concatenate(dst))), shape=(n, n))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="whole-process runs of each side")
    ap.add_argument("--queries", type=int, default=300)
    args = ap.parse_args()

    blocked = building_blocked(700, 640, res_m=RES_M)
    radius_cells = SAFETY_M / RES_M
    free = traversable(blocked, radius_cells)
    queries = long_queries(free, args.queries)
    print(
        f"grid {free.shape[0]}×{free.shape[1]} cells at {RES_M} m, {int(free.sum())} free after "
        f"{SAFETY_M} m inflation; {len(queries)} long queries (≥ 60% of the diagonal apart)"
    )
    try:
        import pyastar2d
    except ImportError:
        pyastar2d = None
        print("pyastar2d is not installed (pip install pyastar2d): baseline columns skipped")

    # ---------------------------------------------------------------- 1. whole process
    with tempfile.TemporaryDirectory() as tmp:
        grid_path, scen_path = write_benchmark_files(Path(tmp), free, queries)
        ours_cmd = [
            sys.executable,
            "-m",
            "isana",
            "plan",
            "--grid",
            str(grid_path),
            "--scen",
            str(scen_path),
            "--json",
        ]
        base_cmd = [sys.executable, "-c", PYASTAR_SCRIPT, str(grid_path), str(scen_path)]
        time_process(ours_cmd)  # warm the numba cache and the file cache
        ours_t, base_t = [], []
        ours_out = base_out = ""
        for _ in range(args.repeats):
            t, ours_out = time_process(ours_cmd)
            ours_t.append(t)
            if pyastar2d is not None:
                t, base_out = time_process(base_cmd)
                base_t.append(t)
        print("\n1. whole process, 300 long queries")
        print(f"   isana plan --grid --scen : median {statistics.median(ours_t):6.2f} s  runs {_fmt(ours_t)}")
        if base_t:
            print(
                f"   pyastar2d (C++)          : median {statistics.median(base_t):6.2f} s  "
                f"runs {_fmt(base_t)}"
            )
            print(
                f"   ratio isana / pyastar2d  : {statistics.median(ours_t) / statistics.median(base_t):.2f} "
                "(target ≤ 1.5)"
            )
            import json

            ours_len = [json.loads(x)["length"] for x in ours_out.splitlines()]
            base_len = [json.loads(x)["length"] for x in base_out.splitlines()]
            gaps = [b - a for a, b in zip(ours_len, base_len) if a >= 0 and b >= 0]
            print(
                f"   pyastar2d paths longer than the optimum: {sum(g > 1e-6 for g in gaps)}/{len(gaps)}, "
                f"by up to {max(gaps):.2f} cells ({100 * max(g / a for g, a in zip(gaps, ours_len)):.1f} %)"
            )

    # ---------------------------------------------------------------- 2. per query in process
    print("\n2. per long query, in process (median over the queries)")
    search = GridSearch(free)
    search.length(*queries[0])
    sample = queries[: min(100, len(queries))]
    per_jps = _per_query(search.length, sample)
    exp_jps = []
    for s, g in sample[:30]:
        search.length(s, g)
        exp_jps.append(search.expanded)
    print(
        f"   ours, jump point search  : {per_jps:7.2f} ms/query, "
        f"{statistics.median(exp_jps):,.0f} expansions (the default)"
    )

    def astar(s, g):
        return search._run(search._index(s), search._index(g), 0, None)

    per_q = _per_query(astar, sample)
    expansions = []
    for s, g in sample[:30]:
        astar(s, g)
        expansions.append(search.expanded)
    print(
        f"   ours, A* octile heuristic: {per_q:7.2f} ms/query, "
        f"{statistics.median(expansions):,.0f} expansions"
    )
    lm = GridSearch(free)
    t0 = time.perf_counter()
    lm.add_landmarks(12)
    pre = time.perf_counter() - t0
    per_lm = _per_query(lm.length, sample)
    exp_lm = []
    for s, g in sample[:30]:
        lm.length(s, g)
        exp_lm.append(lm.expanded)
    print(
        f"   ours, A* 12 ALT landmarks: {per_lm:7.2f} ms/query, "
        f"{statistics.median(exp_lm):,.0f} expansions "
        f"(+ {pre:.2f} s preprocessing, paid once per grid)"
    )
    if pyastar2d is not None:
        weights = np.where(free, 1.0, np.inf).astype(np.float32)
        per_py = _per_query(lambda s, g: pyastar2d.astar_path(weights, s, g, allow_diagonal=True), sample)
        print(f"   pyastar2d (C++)          : {per_py:7.2f} ms/query")
    py_kernel = getattr(_search, "py_func", None)
    if py_kernel is not None:
        s, g = sample[0]
        a, b = search._index(s), search._index(g)
        t0 = time.perf_counter()
        search._run(a, b, 0, None, kernel=py_kernel)
        print(f"   ours, plain Python kernel: {1e3 * (time.perf_counter() - t0):7.0f} ms/query (one query)")
    try:
        from scipy.sparse.csgraph import dijkstra

        graph = scipy_graph(free)
        cols = free.shape[1]
        t0 = time.perf_counter()
        for s, g in sample[:5]:
            d = dijkstra(graph, indices=s[0] * cols + s[1])
            assert abs(d[g[0] * cols + g[1]] - search.length(s, g)) < 1e-6
        print(
            f"   scipy dijkstra (C)       : {1e3 * (time.perf_counter() - t0) / 5:7.1f} ms/query "
            "(no early exit)"
        )
    except ImportError:
        pass

    # ---------------------------------------------------------------- 3. inflation, pruning, re-plan
    print("\n3. inflation, pruning, re-plan")
    inf_ms = median_ms(lambda: inflate(blocked, radius_cells))
    from scipy import ndimage

    from isana.planning.grid import disc_kernel

    kernel = disc_kernel(radius_cells)
    nd_ms = median_ms(lambda: ndimage.binary_dilation(blocked, kernel), 3)
    print(
        f"   inflation (OpenCV dilate): {inf_ms:6.2f} ms   scipy binary_dilation {nd_ms:6.1f} ms "
        f"(ratio {nd_ms / inf_ms:.0f}×)"
    )
    paths = [search.path(s, g)[0] for s, g in sample[:40]]
    prune_path(free, paths[0])
    prune_ms = [median_ms(lambda p=p: prune_path(free, p), 5) for p in paths]
    print(
        f"   pruning, line of sight    : {statistics.median(prune_ms):6.3f} ms median, "
        f"{max(prune_ms):.3f} ms worst over {len(paths)} paths of "
        f"~{int(np.median([len(p) for p in paths]))} cells"
    )
    _bench_replan(blocked, sample)
    return 0


def _bench_replan(blocked: np.ndarray, sample) -> None:
    from isana.mapping.model import LevelMap, SemanticMap
    from isana.planning.planner import RoutePlanner
    from isana.types import Waypoint

    shape = blocked.shape
    lvl = LevelMap(
        1,
        RES_M,
        0.0,
        0.0,
        blocked,
        np.zeros(shape, bool),
        np.zeros(shape, bool),
        np.full(shape, -1, np.int32),
    )
    planner = RoutePlanner(SemanticMap(levels=(lvl,)))
    from isana.errors import PlanningError

    first, replan, plain = [], [], []
    for (sr, sc), (gr, gc) in sample[:24]:
        start = Waypoint(*lvl.centre_of(sr, sc), 1)
        goal = Waypoint(*lvl.centre_of(gr, gc), 1)
        t0 = time.perf_counter()
        try:
            route = planner.plan(start, goal)
        except PlanningError:  # the two ends lie in separate parts of the floor
            continue
        first.append(time.perf_counter() - t0)
        # an obstacle (a person, 0.4 m) 2 m ahead on the first leg
        a, b = route.waypoints[0], route.waypoints[1]
        leg = math.hypot(b.x_m - a.x_m, b.y_m - a.y_m)
        f = min(1.0, 2.0 / leg) if leg > 0 else 0.0
        obstacle = (a.x_m + f * (b.x_m - a.x_m), a.y_m + f * (b.y_m - a.y_m), 0.4)
        t0 = time.perf_counter()
        planner.plan(start, goal, reason="replan", extra_blocked=[obstacle])
        replan.append(time.perf_counter() - t0)
        grids = planner.grids(1)
        extra = planner._disc_cells(grids, [obstacle], (lvl.cell_of(start.x_m, start.y_m),))
        t0 = time.perf_counter()
        grids.search.path(
            lvl.cell_of(start.x_m, start.y_m), lvl.cell_of(goal.x_m, goal.y_m), extra_blocked=extra
        )
        plain.append(time.perf_counter() - t0)
    print(f"   first plan (field + A*)   : {1e3 * statistics.median(first):6.1f} ms median")
    print(
        f"   re-plan around an obstacle: {1e3 * statistics.median(replan):6.2f} ms median, "
        f"{1e3 * max(replan):.2f} ms worst (target < 50 ms), goal field reused"
    )
    print(f"   same re-plan, JPS, no field: {1e3 * statistics.median(plain):6.2f} ms median")


def _per_query(fn, sample) -> float:
    ts = []
    for s, g in sample:
        t0 = time.perf_counter()
        fn(s, g)
        ts.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(ts)


def _fmt(ts: list[float]) -> str:
    return ", ".join(f"{t:.2f}" for t in ts)


if __name__ == "__main__":
    raise SystemExit(main())
