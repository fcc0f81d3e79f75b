"""ETH/UCY evaluation of ``isana track`` against a plain reference tracker, side by side.

Ground truth: the four OpenTraj sequences in ``../shared/data/trajectories`` (positions in metres
every 0.4 s). Detections: every truth point with Gaussian noise (0.15 m on x and y) and 10 % of
them dropped, seeded. The detections go through ``isana track --json`` (a subprocess, as a user
runs it); the printed tracks are matched to truth each frame (optimal assignment, 1 m gate) and
scored with :func:`isana.tracking.evaluation.score_tracks`.

The plain reference tracker: a constant-velocity Kalman filter (4 states) per track in numpy,
scipy's ``linear_sum_assignment`` on centre distances, a track is deleted at its first miss.
Run time: both trackers in this process on the same detections, median of three interleaved runs.

    python benchmarks/bench_track.py            # the table
    python benchmarks/bench_track.py --sweep    # confirmation / coasting trade-off (library only)
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from isana.tracking.evaluation import FrameTracks, FrameTruth, TrackingScores, score_tracks  # noqa: E402
from isana.tracking.tracker import Tracker, TrackerSettings  # noqa: E402
from isana.types import NS_PER_S, Track, ns_from_s  # noqa: E402

DATA = REPO.parent / "shared" / "data" / "trajectories"
SEQUENCES = {
    "eth": "ETH__seq_eth__obsmat.txt",
    "hotel": "ETH__seq_hotel__obsmat.txt",
    "zara01": "UCY__zara01__obsmat.txt",
    "zara02": "UCY__zara02__obsmat.txt",
}
STEP_S = 0.4
NOISE_M = 0.15
DROP = 0.10
GATE_M = 1.0


@dataclass(frozen=True)
class Sequence:
    """Truth and synthetic detections of one sequence, frame by frame (empty frames included)."""

    name: str
    t_s: list[float]
    truth: list[FrameTruth]
    detections: list[list[tuple[float, float, float, float]]]
    detection_truth: list[np.ndarray]  # (k, 2) true positions of each kept detection


def load_sequence(path: Path, seed: int) -> Sequence:
    """Read an obsmat file (frame id x z y vx vz vy) and make noisy, thinned detections."""
    a = np.loadtxt(path)
    frames = np.unique(a[:, 0])
    step = float(np.median(np.diff(frames)))
    grid = [float(frames[0])]
    for f in frames[1:]:
        while f - grid[-1] > 1.5 * step:  # fill gaps with empty frames every step
            grid.append(grid[-1] + step)
        grid.append(float(f))
    rng = np.random.default_rng(seed)
    by_frame = {float(f): a[a[:, 0] == f] for f in frames}
    t_s, truth, dets, det_truth = [], [], [], []
    for f in grid:
        rows = by_frame.get(f, np.zeros((0, 8)))
        t_s.append(round((f - grid[0]) / step * STEP_S, 6))
        xy = rows[:, [2, 4]]
        truth.append(FrameTruth(ids=rows[:, 1].astype(np.int64), xy_m=xy, v_mps=rows[:, [5, 7]]))
        keep = rng.random(len(rows)) >= DROP
        noisy = xy + rng.normal(0.0, NOISE_M, size=xy.shape)
        sizes = np.clip(np.column_stack([
            0.5 + rng.normal(0.0, 0.05, len(rows)), 0.4 + rng.normal(0.0, 0.05, len(rows)),
        ]), 0.05, None)
        d = np.column_stack([noisy, sizes])[keep]
        dets.append([tuple(row) for row in d.tolist()])
        det_truth.append(xy[keep])
    return Sequence(path.stem, t_s, truth, dets, det_truth)


def detection_rmse(seq: Sequence) -> float:
    """2-D RMSE of the raw detections against the truth they came from."""
    sq = n = 0.0
    for dets, xy in zip(seq.detections, seq.detection_truth):
        if dets:
            sq += float(np.sum((np.asarray(dets)[:, :2] - xy) ** 2))
            n += len(dets)
    return math.sqrt(sq / n)


def frame_tracks(tracks) -> FrameTracks:
    """Tracks (isana Track values or CLI dicts) of one frame as arrays for scoring."""
    if not tracks:
        return FrameTracks(np.zeros(0, np.int64), np.zeros(0, bool), np.zeros((0, 2)), np.zeros((0, 2)))
    if isinstance(tracks[0], dict):
        rows = [(t["id"], t["confirmed"], t["x_m"], t["z_m"], t["vx_mps"], t["vz_mps"]) for t in tracks]
    else:
        rows = [(t.track_id, t.confirmed, t.x_m, t.y_m, t.vx_mps, t.vy_mps) for t in tracks]
    ids, conf, x, y, vx, vy = zip(*rows)
    return FrameTracks(
        np.array(ids), np.array(conf, bool), np.column_stack([x, y]), np.column_stack([vx, vy])
    )


def run_cli(seq: Sequence, extra: list[str] | None = None) -> tuple[list[FrameTracks], float]:
    """Feed the detections to ``isana track --json``; the parsed output and the wall time."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{seq.name}.jsonl"
        with path.open("w") as fh:
            for t, dets in zip(seq.t_s, seq.detections):
                fh.write(json.dumps({"t": t, "detections": [
                    {"x_m": x, "z_m": y, "width_m": w, "length_m": ln} for x, y, w, ln in dets
                ]}) + "\n")
        start = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "isana", "track", str(path), "--json", *(extra or [])],
            capture_output=True, text=True, check=False, cwd=REPO,
        )
        wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"isana track failed ({proc.returncode}): {proc.stderr.strip()}")
    lines = [json.loads(line) for line in proc.stdout.splitlines()]
    if len(lines) != len(seq.t_s):
        raise SystemExit(f"isana track printed {len(lines)} lines for {len(seq.t_s)} input lines")
    return [frame_tracks(line["tracks"]) for line in lines], wall


class PlainTracker:
    """The reference: a constant-velocity Kalman filter per track, Hungarian assignment, no coasting."""

    def __init__(self, acceleration_mps2: float = 1.0, noise_m: float = NOISE_M, gate_m: float = 1.5,
                 confirm_hits: int = 3) -> None:
        self.q = acceleration_mps2**2
        self.R = np.eye(2) * noise_m**2
        self.H = np.hstack([np.eye(2), np.zeros((2, 2))])
        self.gate_m = gate_m
        self.confirm_hits = confirm_hits
        self.tracks: list[dict] = []
        self.next_id = 1
        self.stamp_ns: int | None = None

    def update(self, detections, stamp_ns: int) -> tuple[Track, ...]:
        dt = 0.0 if self.stamp_ns is None else (stamp_ns - self.stamp_ns) / NS_PER_S
        self.stamp_ns = stamp_ns
        F = np.eye(4)
        F[0, 2] = F[1, 3] = dt
        g = np.array([[0.5 * dt * dt], [0.5 * dt * dt], [dt], [dt]])
        Q = np.zeros((4, 4))
        Q[np.ix_((0, 2), (0, 2))] = self.q * np.array([[g[0, 0] ** 2, g[0, 0] * dt], [g[0, 0] * dt, dt * dt]])
        Q[np.ix_((1, 3), (1, 3))] = Q[np.ix_((0, 2), (0, 2))]
        for tr in self.tracks:
            tr["x"] = F @ tr["x"]
            tr["P"] = F @ tr["P"] @ F.T + Q
        Z = np.asarray(detections, dtype=float).reshape(-1, 4)
        matched_tracks: set[int] = set()
        matched_dets: set[int] = set()
        if self.tracks and len(Z):
            pred = np.array([tr["x"][:2] for tr in self.tracks])
            d = np.linalg.norm(pred[:, None, :] - Z[None, :, :2], axis=2)
            rows, cols = linear_sum_assignment(d)
            for r, c in zip(rows.tolist(), cols.tolist()):
                if d[r, c] > self.gate_m:
                    continue
                tr = self.tracks[r]
                S = self.H @ tr["P"] @ self.H.T + self.R
                K = tr["P"] @ self.H.T @ np.linalg.inv(S)
                tr["x"] = tr["x"] + K @ (Z[c, :2] - self.H @ tr["x"])
                tr["P"] = (np.eye(4) - K @ self.H) @ tr["P"]
                tr["size"] = (Z[c, 2], Z[c, 3])
                tr["hits"] += 1
                matched_tracks.add(r)
                matched_dets.add(c)
        self.tracks = [tr for i, tr in enumerate(self.tracks) if i in matched_tracks]
        for c in range(len(Z)):
            if c not in matched_dets:
                x = np.array([Z[c, 0], Z[c, 1], 0.0, 0.0])
                P = np.diag([self.R[0, 0], self.R[1, 1], 1.3**2, 1.3**2])
                self.tracks.append(
                    {"id": self.next_id, "x": x, "P": P, "size": (Z[c, 2], Z[c, 3]), "hits": 1}
                )
                self.next_id += 1
        return tuple(
            Track(track_id=tr["id"], confirmed=tr["hits"] >= self.confirm_hits, x_m=float(tr["x"][0]),
                  y_m=float(tr["x"][1]), vx_mps=float(tr["x"][2]), vy_mps=float(tr["x"][3]),
                  width_m=float(tr["size"][0]), length_m=float(tr["size"][1]), stamp_ns=stamp_ns,
                  hits=tr["hits"])
            for tr in self.tracks
        )


def run_in_process(seq: Sequence, tracker) -> tuple[list[tuple[Track, ...]], float]:
    """Every frame through ``tracker.update``; the outputs and the seconds it took."""
    stamps = [ns_from_s(t) for t in seq.t_s]
    out = []
    start = time.perf_counter()
    for dets, stamp in zip(seq.detections, stamps):
        out.append(tracker.update(dets, stamp))
    return out, time.perf_counter() - start


def timing(seq: Sequence, settings: TrackerSettings, runs: int) -> tuple[float, float]:
    """Median seconds of (isana Tracker, plain tracker) over ``runs`` interleaved runs."""
    ours, plain = [], []
    for r in range(runs):
        pair = [("ours", lambda: Tracker(settings)), ("plain", PlainTracker)]
        if r % 2:
            pair.reverse()
        for name, make in pair:
            _, seconds = run_in_process(seq, make())
            (ours if name == "ours" else plain).append(seconds)
    return statistics.median(ours), statistics.median(plain)


def _fmt(scores: TrackingScores) -> str:
    return (f"{scores.coverage:8.3f} {scores.position_rmse_m:8.3f} {scores.velocity_rmse_mps:8.3f} "
            f"{scores.id_switches:6d} {scores.id_switches_per_pedestrian:7.2f}")


def _mean_scores(seqs: list[Sequence], st: TrackerSettings) -> tuple[float, float, float, float]:
    cov, ratio, vel, sw = [], [], [], []
    for s in seqs:
        out, _ = run_in_process(s, Tracker(st))
        sc = score_tracks(s.truth, [frame_tracks(o) for o in out], GATE_M)
        cov.append(sc.coverage)
        ratio.append(sc.position_rmse_m / detection_rmse(s))
        vel.append(sc.velocity_rmse_mps)
        sw.append(sc.id_switches_per_pedestrian)
    return float(np.mean(cov)), float(np.mean(ratio)), float(np.mean(vel)), float(np.mean(sw))


def sweep(seqs: list[Sequence], base: TrackerSettings) -> None:
    """Trade-offs of confirmation, coasting, process noise and gate (library in process)."""
    print("means over the four sequences (library in process, same detections)\n")
    print("confirm_hits  max_misses conf/tent  coverage  pos/raw  vel_rmse  idsw/ped")
    for hits in (1, 2, 3, 4, 5):
        for conf_miss, tent_miss in ((0, 0), (1, 0), (2, 1), (4, 2), (8, 3)):
            st = replace(
                base, confirm_hits=hits, max_misses_confirmed=conf_miss, max_misses_tentative=tent_miss
            )
            cov, ratio, vel, sw = _mean_scores(seqs, st)
            print(f"{hits:12d}  {conf_miss:10d}/{tent_miss:<9d} {cov:9.3f} {ratio:8.3f} {vel:9.3f} {sw:9.2f}")
    print("\nacceleration_mps2  gate_chi2  coverage  pos/raw  vel_rmse  idsw/ped")
    for acc in (0.2, 0.4, 0.7, 1.0):
        for gate in (9.21, 20.0):
            st = replace(base, kalman=replace(base.kalman, acceleration_mps2=acc), gate_chi2=gate)
            cov, ratio, vel, sw = _mean_scores(seqs, st)
            print(f"{acc:17.1f}  {gate:9.2f} {cov:9.3f} {ratio:8.3f} {vel:9.3f} {sw:9.2f}")


def draw_figure(seq: Sequence, settings: TrackerSettings, out: Path, first: int = 300, n: int = 12) -> None:
    """The paper's Fig. 16 on real data: detections, estimates and 95 % ellipses over ``n`` frames."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse

    tracker = Tracker(settings)
    stamps = [ns_from_s(t) for t in seq.t_s]
    for k in range(first):
        tracker.update(seq.detections[k], stamps[k])
    fig, ax = plt.subplots(figsize=(7, 6), dpi=110)
    cmap = plt.get_cmap("tab20")
    for k in range(first, first + n):
        gt = seq.truth[k]
        ax.plot(gt.xy_m[:, 0], gt.xy_m[:, 1], "+", color="0.6", ms=6, label="truth" if k == first else None)
        det = np.asarray(seq.detections[k]).reshape(-1, 4)
        ax.plot(det[:, 0], det[:, 1], ".", color="k", ms=3, label="detections" if k == first else None)
        tracks = tracker.update(seq.detections[k], stamps[k])
        pred = {p.track_id: p for p in tracker.predict(0.0)}
        for tr in tracks:
            if not tr.confirmed:
                continue
            e = pred[tr.track_id].ellipse(0.95)
            color = cmap(tr.track_id % 20)
            ax.add_patch(Ellipse((tr.x_m, tr.y_m), 2 * e.semi_major_m, 2 * e.semi_minor_m,
                                 angle=np.degrees(e.angle_rad), fill=False, color=color, lw=0.8))
            ax.plot(tr.x_m, tr.y_m, "o", color=color, ms=3)
    for p in tracker.predict(1.0):
        if p.confirmed:
            e = p.ellipse(0.95)
            ax.add_patch(Ellipse((p.x_m, p.y_m), 2 * e.semi_major_m, 2 * e.semi_minor_m,
                                 angle=np.degrees(e.angle_rad), fill=False, color="r", ls="--", lw=1.0))
    ax.plot([], [], "--", color="r", label="predicted 1 s ahead (95 %)")
    ax.plot([], [], "o-", color=cmap(0), label="confirmed estimate + 95 % ellipse")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    t0, t1 = seq.t_s[first], seq.t_s[first + n - 1]
    ax.set_title(f"UCY zara01, t = {t0:.1f}–{t1:.1f} s: TSM-KF tracks (0.15 m noise, 10 % dropped)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out)
    print(f"wrote {out}")


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--data", type=Path, default=DATA, help="folder of the obsmat files")
    parser.add_argument("--seed", type=int, default=0, help="seed of the detection noise and drops")
    parser.add_argument("--runs", type=int, default=3, help="interleaved timing runs (median)")
    parser.add_argument("--sweep", action="store_true", help="print the confirmation/coasting trade-off")
    parser.add_argument("--figure", type=Path, default=None, metavar="PNG",
                        help="draw tracks with covariance ellipses on a stretch of zara01 and exit")
    args = parser.parse_args()
    if not args.data.is_dir():
        print(f"no trajectory data at {args.data}", file=sys.stderr)
        return 2
    settings = TrackerSettings()
    seqs = [load_sequence(args.data / fname, args.seed + i) for i, fname in enumerate(SEQUENCES.values())]
    if args.sweep:
        sweep(seqs, settings)
        return 0
    if args.figure is not None:
        draw_figure(seqs[2], settings, args.figure)
        return 0
    print(f"detections: truth + N(0, {NOISE_M} m) per axis, {DROP:.0%} dropped, seed {args.seed}; "
          f"match gate {GATE_M} m; timing median of {args.runs} interleaved runs\n")
    print(f"{'sequence':8s} {'tracker':7s} {'coverage':>8s} {'pos_rmse':>8s} {'vel_rmse':>8s} "
          f"{'idsw':>6s} {'idsw/ped':>7s} {'pos/raw':>7s} {'time_s':>8s} {'ratio':>6s}")
    sw_ours, sw_plain, total_ours, total_plain = [], [], 0.0, 0.0
    for name, seq in zip(SEQUENCES, seqs):
        raw = detection_rmse(seq)
        cli_tracks, cli_wall_s = run_cli(seq)
        ours = score_tracks(seq.truth, cli_tracks, GATE_M)
        plain_out, _ = run_in_process(seq, PlainTracker())
        plain = score_tracks(seq.truth, [frame_tracks(o) for o in plain_out], GATE_M)
        t_ours, t_plain = timing(seq, settings, args.runs)
        total_ours += t_ours
        total_plain += t_plain
        sw_ours.append(ours.id_switches_per_pedestrian)
        sw_plain.append(plain.id_switches_per_pedestrian)
        print(f"{name:8s} {'isana':7s} {_fmt(ours)} {ours.position_rmse_m / raw:7.3f} {t_ours:8.3f} "
              f"{t_ours / t_plain:6.2f}")
        print(f"{'':8s} {'plain':7s} {_fmt(plain)} {plain.position_rmse_m / raw:7.3f} {t_plain:8.3f} "
              f"{1.0:6.2f}")
        print(f"{'':8s} {'raw det':7s} {'':8s} {raw:8.3f}  ({ours.truth_points} truth points, "
              f"{ours.pedestrians} pedestrians, {len(seq.t_s)} frames; "
              f"isana track CLI wall time {cli_wall_s:.2f} s incl. start-up and JSON)")
    print(f"\nidentity switches per pedestrian, mean over sequences: isana {np.mean(sw_ours):.2f}, "
          f"plain {np.mean(sw_plain):.2f}")
    print(f"run time, all sequences: isana {total_ours:.3f} s, plain {total_plain:.3f} s, "
          f"ratio {total_ours / total_plain:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
