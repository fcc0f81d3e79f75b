"""Map building speed on a 50,000-entity plan, and what the cache and the region growing save.

    python benchmarks/bench_map.py [--entities 50000] [--repeat 3] [--baseline-tree DIR]

Prints medians (seconds) and ratios, each against a baseline run side by side in this process:
  * reading: our reader vs exploding every entity through ezdxf's generic path tools
    (``virtual_entities`` + ``ezdxf.path.make_path(...).flattening``),
  * building twice: the first build vs loading the cached result (target < 10 s and < 0.2 s),
  * region growing: connected-component labelling vs the paper's Prim's MST grown from every seed,
  * with ``--baseline-tree DIR`` (an earlier checkout's source, e.g. from
    ``git archive COMMIT isana | tar -x -C DIR``): that version's first build of the same plan,
    run in a child process, side by side with this one's (the speed must stay within it).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from isana.io import map_cache  # noqa: E402
from isana.io.floorplan import read_floorplan  # noqa: E402
from isana.mapping.build import build_semantic_map  # noqa: E402
from isana.mapping.regions import grow_region_prim, label_regions  # noqa: E402
from tests.mapping.plangen import PlanSpec, write_plan  # noqa: E402


def make_big_plan(path: Path, entities: int) -> int:
    """A long double-loaded corridor with furniture until the plan holds ``entities`` entities."""
    import ezdxf

    rooms = 60
    write_plan(
        PlanSpec(
            rooms_per_side=rooms, room_width_m=4.0, room_depth_m=6.0, door_style="mixed", label_entity="mixed"
        ),
        path,
    )
    doc = ezdxf.readfile(path)
    msp = doc.modelspace()
    chair = doc.blocks.new("CHAIR")
    chair.add_circle((0, 0), 0.22)
    chair.add_line((-0.2, -0.22), (0.2, -0.22))
    rng = np.random.default_rng(1)
    k = 0
    while len(msp) < entities:
        side = k % 2
        i = (k // 2) % rooms
        x = i * 4.0 + rng.uniform(0.4, 3.6)
        y = rng.uniform(0.4, 3.4) if side == 0 else 8.0 + rng.uniform(2.6, 5.6)
        kind = k % 4
        if kind == 0:
            msp.add_blockref(
                "CHAIR", (x, y), dxfattribs={"layer": "I-FURN", "rotation": float(rng.uniform(0, 360))}
            )
        elif kind == 1:
            msp.add_circle((x, y), 0.05, dxfattribs={"layer": "I-FURN"})
        elif kind == 2:
            msp.add_line((x, y), (x + 0.3, y), dxfattribs={"layer": "I-FURN"})
        else:
            msp.add_lwpolyline(
                [(x, y), (x + 0.2, y), (x + 0.2, y + 0.2)], close=True, dxfattribs={"layer": "I-FURN"}
            )
        k += 1
    doc.saveas(path)
    return len(msp)


def read_baseline(path: Path) -> int:
    """Explode and flatten every entity with ezdxf's generic tools (what a first attempt does)."""
    import ezdxf
    from ezdxf import path as dxf_path
    from ezdxf.disassemble import recursive_decompose

    doc = ezdxf.readfile(path)
    n = 0
    for e in recursive_decompose(doc.modelspace()):
        if e.dxftype() in ("TEXT", "MTEXT", "ATTRIB", "INSERT"):
            continue
        try:
            p = dxf_path.make_path(e)
        except TypeError:
            continue
        n += len(list(p.flattening(0.02)))
    return n


def median_time(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


_CHILD_BUILD = """
import sys, time
t0, c0 = time.perf_counter(), time.process_time()
from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
smap = build_semantic_map([read_floorplan(sys.argv[1])])
lvl = smap.levels[0]
print(time.perf_counter() - t0, len(lvl.rooms), len(lvl.doors), time.process_time() - c0)
"""


def child_build(tree: Path | None, plan: Path) -> tuple[float, int, int, float]:
    """(seconds, rooms, doors, CPU seconds) of one first build by the source tree ``tree``
    (None: this one), imports included."""
    import subprocess

    env = dict(os.environ, PYTHONPATH=str(tree or REPO))
    out = subprocess.run(
        [sys.executable, "-c", _CHILD_BUILD, str(plan)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        cwd=str(tree or REPO),
    ).stdout.split()
    return float(out[0]), int(out[1]), int(out[2]), float(out[3])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--entities", type=int, default=50_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline-tree", type=Path, help="an earlier version's source tree to compare with")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmpd = Path(tmp)
        plan = tmpd / "big.dxf"
        n = make_big_plan(plan, args.entities)
        print(
            f"plan: {n} modelspace entities, {plan.stat().st_size / 1e6:.1f} MB; "
            f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
        )

        # interleaved, so that both see the same load on a shared machine
        import ezdxf

        ours, base, floor = [], [], []
        for _ in range(args.repeat):
            floor.append(median_time(lambda: ezdxf.readfile(plan), 1))
            ours.append(median_time(lambda: read_floorplan(plan), 1))
            base.append(median_time(lambda: read_baseline(plan), 1))
        t_floor, t_ours, t_base = (statistics.median(v) for v in (floor, ours, base))
        print(
            f"read  ours {t_ours:.2f} s   baseline (recursive_decompose + make_path) {t_base:.2f} s   "
            f"ratio {t_base / t_ours:.2f}x   [ezdxf.readfile alone {t_floor:.2f} s: "
            f"ours adds {t_ours - t_floor:.2f} s, the baseline {t_base - t_floor:.2f} s]"
        )

        os.environ["ISANA_CACHE_DIR"] = str(tmpd / "cache")
        settings = {"bench": True}

        def first_build() -> None:
            key = map_cache.cache_key([plan], settings)
            smap = build_semantic_map([read_floorplan(plan)])
            map_cache.store_cached(key, smap)

        def cached_load() -> None:
            key = map_cache.cache_key([plan], settings)
            assert map_cache.load_cached(key) is not None

        t_first = median_time(first_build, args.repeat)
        t_cached = median_time(cached_load, max(args.repeat, 5))
        smap = map_cache.load_cached(map_cache.cache_key([plan], settings))
        assert smap is not None
        lvl = smap.levels[0]
        print(
            f"build first {t_first:.2f} s (target < 10 s)   cached load {t_cached:.3f} s (target < 0.2 s)   "
            f"ratio {t_first / t_cached:.0f}x   "
            f"[{len(lvl.rooms)} rooms, {len(lvl.doors)} doors, grid {lvl.shape}]"
        )

        if args.baseline_tree is not None:
            ours_t, base_t = [], []
            for _ in range(args.repeat):  # interleaved, fresh processes (imports included)
                ours_t.append(child_build(None, plan))
                base_t.append(child_build(args.baseline_tree, plan))
            o = statistics.median(r[0] for r in ours_t)
            b = statistics.median(r[0] for r in base_t)
            oc = statistics.median(r[3] for r in ours_t)
            bc = statistics.median(r[3] for r in base_t)
            print(
                f"first build, fresh process: this tree {o:.2f} s (CPU {oc:.2f} s, "
                f"{ours_t[0][1]} rooms, {ours_t[0][2]} doors)   baseline tree {b:.2f} s (CPU {bc:.2f} s, "
                f"{base_t[0][1]} rooms, {base_t[0][2]} doors)   ratio {o / b:.2f} (CPU {oc / bc:.2f})   "
                f"[runs: this {', '.join(f'{r[0]:.2f}' for r in ours_t)}; "
                f"baseline {', '.join(f'{r[0]:.2f}' for r in base_t)}]"
            )

        print(f"load average at the end {os.getloadavg()[0]:.1f}")
        # region growing on this plan's free grid: all regions at once vs Prim's from every seed
        free = ~(lvl.walls | lvl.doors_mask)
        seeds = [lvl.cell_of(*r.anchor) for r in lvl.regions]

        def prim_all() -> None:
            done = np.zeros_like(free)
            for s in seeds:
                if not done[s]:
                    done |= grow_region_prim(free, s)

        t_cc = median_time(lambda: label_regions(free), args.repeat)
        t_prim = median_time(prim_all, 1)
        print(
            f"regions  labelling {t_cc * 1000:.1f} ms   Prim's MST per seed {t_prim:.2f} s   "
            f"ratio {t_prim / t_cc:.0f}x   ({len(seeds)} seeds, {free.size} cells)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
