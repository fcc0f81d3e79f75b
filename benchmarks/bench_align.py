"""Control-point alignment: speed and accuracy of isana's SVD solver against baselines.

    python benchmarks/bench_align.py            (project venv)
    /work/.venv-bench/bin/python benchmarks/bench_align.py   (adds evo's umeyama_alignment)

Baselines run side by side in this process on the same 10,000 noisy point pairs:
- the paper's linear form (eqs. (3)–(6)): least squares of M x = b with four free unknowns
  [cos θ, sin θ, tx, ty] (numpy lstsq): fast, but not a rotation under noise;
- scipy.optimize.least_squares on (θ, tx, ty): the independent optimum;
- evo's umeyama_alignment (3-D, points padded with z = 0), when evo is installed.
Prints median times, ratios, and the RMS each reaches.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from isana.localization.align import align_points

N = 10_000
REPEATS = 21


def paper_linear(src: np.ndarray, dst: np.ndarray) -> tuple[float, float, float, float]:
    """Eq. (4): M x = b, x = [cos θ, sin θ, tx, ty] solved without the unit-norm constraint."""
    n = len(src)
    M = np.zeros((2 * n, 4))
    M[0::2, 0], M[0::2, 1], M[0::2, 2] = src[:, 0], -src[:, 1], 1.0
    M[1::2, 0], M[1::2, 1], M[1::2, 3] = src[:, 1], src[:, 0], 1.0
    b = dst.reshape(-1)
    a, s, tx, ty = np.linalg.lstsq(M, b, rcond=None)[0]
    return float(a), float(s), float(tx), float(ty)


def rms_of(src: np.ndarray, dst: np.ndarray, params: tuple[float, float, float, float]) -> float:
    a, s, tx, ty = params
    pred = np.column_stack([a * src[:, 0] - s * src[:, 1] + tx, s * src[:, 0] + a * src[:, 1] + ty])
    return float(math.sqrt(np.mean(np.sum((pred - dst) ** 2, axis=1))))


def timed(fn, repeats: int = REPEATS) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> int:
    rng = np.random.default_rng(2026)
    theta, tx, ty = 0.83, 41.0, -17.5
    src = rng.uniform(-30, 30, size=(N, 2))
    c, s = math.cos(theta), math.sin(theta)
    exact = src @ np.array([[c, -s], [s, c]]).T + [tx, ty]
    noisy = exact + rng.normal(0, 0.25, size=src.shape)

    exact_fit = align_points(src, exact)
    err_theta = abs(exact_fit.theta_rad - theta)
    err_t = max(abs(exact_fit.tx_m - tx), abs(exact_fit.ty_m - ty))
    print(f"noise-free, {N} pairs: |dtheta| = {err_theta:.1e} rad, |dt| = {err_t:.1e} m")

    t_ours, ours = timed(lambda: align_points(src, noisy))
    t_lin, lin = timed(lambda: paper_linear(src, noisy))
    a, sn, ltx, lty = lin
    print(f"{'method':<34} {'median ms':>10} {'ratio':>7} {'rms m':>12}  note")
    print(f"{'isana align_points (SVD)':<34} {t_ours * 1e3:>10.3f} {1.0:>7.2f} {ours.rms_m:>12.9f}  "
          "det R = +1")
    print(f"{'paper linear form (lstsq, eq. 4)':<34} {t_lin * 1e3:>10.3f} {t_lin / t_ours:>7.2f} "
          f"{rms_of(src, noisy, (a, sn, ltx, lty)):>12.9f}  cos²+sin² = {a * a + sn * sn:.6f}")
    norm = math.hypot(a, sn)
    print(f"{'  ... re-normalised to a rotation':<34} {'':>10} {'':>7} "
          f"{rms_of(src, noisy, (a / norm, sn / norm, ltx, lty)):>12.9f}  (t not re-fitted)")
    try:
        from scipy.optimize import least_squares
    except ImportError:
        least_squares = None
    if least_squares is not None:
        def solve():
            def res(x):
                cc, ss = math.cos(x[0]), math.sin(x[0])
                pred = np.column_stack([cc * src[:, 0] - ss * src[:, 1] + x[1],
                                        ss * src[:, 0] + cc * src[:, 1] + x[2]])
                return (pred - noisy).ravel()
            return least_squares(res, x0=[0.0, 0.0, 0.0], xtol=1e-15, ftol=1e-15, gtol=1e-15)
        t_ls, sol = timed(solve, repeats=5)
        rms_ls = float(math.sqrt(np.mean(np.sum(sol.fun.reshape(-1, 2) ** 2, axis=1))))
        print(f"{'scipy least_squares (theta,tx,ty)':<34} {t_ls * 1e3:>10.3f} {t_ls / t_ours:>7.2f} "
              f"{rms_ls:>12.9f}  |rms - isana| = {abs(rms_ls - ours.rms_m):.1e}")
    try:
        from evo.core.geometry import umeyama_alignment
    except ImportError:
        print("(evo not installed here: run with /work/.venv-bench/bin/python for its umeyama_alignment)")
    else:
        x3 = np.vstack([src.T, np.zeros(N)])
        y3 = np.vstack([noisy.T, np.zeros(N)])
        t_evo, (r, t, _c) = timed(lambda: umeyama_alignment(x3, y3, False))
        pred = (r @ x3 + t[:, None])[:2].T
        rms_evo = float(math.sqrt(np.mean(np.sum((pred - noisy) ** 2, axis=1))))
        print(f"{'evo umeyama_alignment (3-D)':<34} {t_evo * 1e3:>10.3f} {t_evo / t_ours:>7.2f} "
              f"{rms_evo:>12.9f}  |rms - isana| = {abs(rms_evo - ours.rms_m):.1e}")
    verdict = "OK" if t_ours < 0.050 else "SLOW"
    print(f"isana: {N} pairs in {t_ours * 1e3:.2f} ms (target < 50 ms): {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
