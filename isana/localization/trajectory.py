"""Trajectory evaluation: absolute trajectory error of an estimate against ground truth (paper §7.1).

The paper compares ISANA's semantic localization with pure visual odometry by their error against
a ground-truth path over time (Fig. 12, Fig. 13). :func:`evaluate_ape` does that for any two
stamped trajectories: associate poses by time (nearest stamp within ``max_diff_s``, as evo
does), fit the estimate onto the reference in 3-D (Umeyama: rigid, or a similarity with
``scale``) exactly like evo's ``evo_ape -a [-s]``, optionally project both onto a plane only
*after* the alignment (evo's ``--project_to_plane``), and report the per-pose error and its
statistics. (Projecting first cannot compare a z-up ground truth with a camera-frame estimate.)
Aligning on the first seconds only (``align_first_s``)
shows drift the way the paper's figure does: a drifting odometry's error grows with time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from isana.errors import AlignmentError

__all__ = [
    "PLANES",
    "Trajectory",
    "TrajectoryError",
    "associate",
    "evaluate_ape",
    "umeyama",
]

Plane = Literal["xy", "xz", "yz"]
#: plane name -> the two position columns that span it
PLANES: dict[str, tuple[int, int]] = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}


@dataclass(frozen=True, slots=True, eq=False)
class Trajectory:
    """Stamped 3-D positions (seconds, metres); stamps strictly increasing after :meth:`sorted`."""

    stamps_s: np.ndarray
    positions_m: np.ndarray
    name: str = ""

    def __post_init__(self) -> None:
        stamps = np.asarray(self.stamps_s, dtype=float).reshape(-1)
        pos = np.asarray(self.positions_m, dtype=float)
        if pos.ndim != 2 or pos.shape[1] not in (2, 3) or len(pos) != len(stamps):
            raise ValueError(f"trajectory {self.name!r}: expected N stamps and N×3 positions, found "
                             f"{stamps.shape} and {pos.shape}")
        if pos.shape[1] == 2:
            pos = np.column_stack([pos, np.zeros(len(pos))])
        object.__setattr__(self, "stamps_s", stamps)
        object.__setattr__(self, "positions_m", pos)

    def __len__(self) -> int:
        return len(self.stamps_s)

    def sorted(self) -> Trajectory:
        """The same poses in time order with duplicate stamps dropped (first kept)."""
        order = np.argsort(self.stamps_s, kind="stable")
        stamps = self.stamps_s[order]
        keep = np.concatenate([[True], np.diff(stamps) > 0]) if len(stamps) else np.zeros(0, bool)
        return Trajectory(stamps[keep], self.positions_m[order][keep], self.name)

    def planar(self, plane: str = "xy") -> np.ndarray:
        """N×2 positions projected onto a plane of the source frame (``"xz"`` for camera-style data)."""
        try:
            a, b = PLANES[plane]
        except KeyError:
            raise ValueError(f"plane {plane!r}: expected one of {', '.join(PLANES)}") from None
        return self.positions_m[:, [a, b]]

    @property
    def duration_s(self) -> float:
        """Time from the first to the last pose."""
        return float(self.stamps_s[-1] - self.stamps_s[0]) if len(self) else 0.0

    def length_m(self, plane: str | None = None) -> float:
        """Path length, in 3-D or in a plane."""
        pts = self.positions_m if plane is None else self.planar(plane)
        if len(pts) < 2:
            return 0.0
        return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def umeyama(src: np.ndarray, dst: np.ndarray, *, with_scale: bool = False
            ) -> tuple[np.ndarray, np.ndarray, float]:
    """(R, t, s) minimising ``Σ |dst - (s·R·src + t)|²`` over N×3 point pairs (Umeyama 1991).

    The rotation is proper (det +1); ``s`` is 1 unless ``with_scale``. Raises AlignmentError
    when the points do not determine it (fewer than 2, or all in one spot).
    """
    src = np.asarray(src, dtype=float)
    dst = np.asarray(dst, dtype=float)
    if len(src) < 2 or src.shape != dst.shape:
        raise AlignmentError(f"alignment needs at least 2 pose pairs, found {len(src)}")
    mu_src, mu_dst = src.mean(axis=0), dst.mean(axis=0)
    a, b = src - mu_src, dst - mu_dst
    var_src = float(np.mean(np.sum(a * a, axis=1)))
    if not var_src > 1e-18:
        raise AlignmentError("the estimate does not move: its poses cannot be aligned")
    cov = b.T @ a / len(src)
    u, d, vt = np.linalg.svd(cov)
    sign = np.eye(src.shape[1])
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        sign[-1, -1] = -1.0
    rot = u @ sign @ vt
    scale = float(np.trace(np.diag(d) @ sign) / var_src) if with_scale else 1.0
    t = mu_dst - scale * rot @ mu_src
    return rot, t, scale


def associate(est: Trajectory, ref: Trajectory, *, max_diff_s: float = 0.01, offset_s: float = 0.0
              ) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (est, ref) of poses whose stamps differ by at most ``max_diff_s``.

    As evo's ``associate_trajectories``: each pose of the shorter trajectory is matched to the
    nearest stamp of the longer one (``offset_s`` is added to the estimate's stamps).
    """
    est_stamps = est.stamps_s + offset_s
    ref_stamps = ref.stamps_s
    swap = len(est_stamps) > len(ref_stamps)
    short, long_ = (ref_stamps, est_stamps) if swap else (est_stamps, ref_stamps)
    if len(short) == 0 or len(long_) == 0:
        return np.zeros(0, int), np.zeros(0, int)
    order = np.argsort(long_, kind="stable")
    sorted_long = long_[order]
    pos = np.searchsorted(sorted_long, short)
    left = np.clip(pos - 1, 0, len(sorted_long) - 1)
    right = np.clip(pos, 0, len(sorted_long) - 1)
    d_left = np.abs(short - sorted_long[left])
    d_right = np.abs(sorted_long[right] - short)
    nearest = np.where(d_right < d_left, right, left)
    diff = np.minimum(d_left, d_right)
    ok = diff <= max_diff_s
    idx_short = np.flatnonzero(ok)
    idx_long = order[nearest[ok]]
    if swap:
        return idx_long, idx_short
    return idx_short, idx_long


@dataclass(frozen=True, slots=True, eq=False)
class TrajectoryError:
    """Absolute trajectory error of one estimate, per associated pose and in summary."""

    name: str
    reference: str
    plane: str | None
    stamps_s: np.ndarray
    errors_m: np.ndarray
    est_xy: np.ndarray
    """The estimate's associated positions after alignment (3-D, or in ``plane``)."""
    ref_xy: np.ndarray
    length_m: float
    aligned_on: int
    extra: dict[str, Any] = field(default_factory=dict)
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    translation_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    scale: float = 1.0

    @property
    def n(self) -> int:
        """Associated pose pairs."""
        return len(self.errors_m)

    @property
    def rmse_m(self) -> float:
        """Root-mean-square error (the ATE)."""
        return float(math.sqrt(float(np.mean(self.errors_m ** 2))))

    @property
    def closed_loop_m(self) -> float:
        """The error of the whole run's displacement, ``|(est_end - est_start) - (ref_end - ref_start)|``.

        For a loop that ends where it started (the paper's Fig. 12) this is the loop-closure
        error, and it does not depend on where the alignment put the start.
        """
        d_est = self.est_xy[-1] - self.est_xy[0]
        d_ref = self.ref_xy[-1] - self.ref_xy[0]
        return float(np.linalg.norm(d_est - d_ref))

    def as_dict(self) -> dict[str, Any]:
        """Summary statistics (the keys evo's ``ape`` reports, in metres) plus our extras."""
        e = self.errors_m
        return {
            "name": self.name,
            "reference": self.reference,
            "plane": self.plane,
            "n": self.n,
            "rmse_m": self.rmse_m,
            "mean_m": float(np.mean(e)),
            "median_m": float(np.median(e)),
            "std_m": float(np.std(e)),
            "min_m": float(np.min(e)),
            "max_m": float(np.max(e)),
            "sse_m2": float(np.sum(e ** 2)),
            "final_m": float(e[-1]),
            "closed_loop_m": self.closed_loop_m,
            "length_m": self.length_m,
            "final_pct_of_length": 100.0 * float(e[-1]) / self.length_m if self.length_m > 0 else None,
            "duration_s": float(self.stamps_s[-1] - self.stamps_s[0]),
            "aligned_on": self.aligned_on,
            "alignment": {"rotation": self.rotation.tolist(), "translation_m": self.translation_m.tolist(),
                          "scale": self.scale},
            **self.extra,
        }


def evaluate_ape(
    est: Trajectory,
    ref: Trajectory,
    *,
    plane: str | None = None,
    align: bool = True,
    scale: bool = False,
    max_diff_s: float = 0.01,
    offset_s: float = 0.0,
    align_first_s: float | None = None,
) -> TrajectoryError:
    """Associate, align in 3-D (unless ``align=False``), project to ``plane`` if given, measure.

    As evo's ``evo_ape REF EST -a [-s] [--project_to_plane P]``: the Umeyama fit uses the 3-D
    positions; the plane only decides in which coordinates the error is taken afterwards.
    ``align_first_s`` fits the alignment on the poses of the first seconds only (the rest is
    then pure dead reckoning), which exposes drift. Raises :class:`AlignmentError` when the
    trajectories share too few stamps or poses to align.
    """
    if plane is not None and plane not in PLANES:
        raise ValueError(f"plane {plane!r}: expected one of {', '.join(PLANES)}")
    est_s, ref_s = est.sorted(), ref.sorted()
    i_est, i_ref = associate(est_s, ref_s, max_diff_s=max_diff_s, offset_s=offset_s)
    if len(i_est) < 2:
        raise AlignmentError(
            f"{est.name or 'estimate'} and {ref.name or 'reference'}: only {len(i_est)} poses have "
            f"stamps within {max_diff_s:g} s of each other; raise --max-diff-s or give --offset-s")
    p_est = est_s.positions_m[i_est]
    p_ref = ref_s.positions_m[i_ref]
    stamps = ref_s.stamps_s[i_ref]
    rot, t, s = np.eye(3), np.zeros(3), 1.0
    aligned_on = 0
    if align:
        use = np.ones(len(stamps), dtype=bool)
        if align_first_s is not None:
            use = stamps <= stamps[0] + align_first_s
            if int(np.sum(use)) < 2:
                raise AlignmentError(f"only {int(np.sum(use))} associated poses in the first "
                                     f"{align_first_s:g} s; align on a longer start")
        rot, t, s = umeyama(p_est[use], p_ref[use], with_scale=scale)
        aligned_on = int(np.sum(use))
    moved = p_est @ (s * rot).T + t
    if plane is not None:
        cols = list(PLANES[plane])
        moved, p_ref = moved[:, cols], p_ref[:, cols]
    errors = np.linalg.norm(moved - p_ref, axis=1)
    return TrajectoryError(
        name=est.name,
        reference=ref.name,
        plane=plane,
        stamps_s=stamps,
        errors_m=errors,
        est_xy=moved,
        ref_xy=p_ref,
        length_m=float(np.sum(np.linalg.norm(np.diff(p_ref, axis=0), axis=1))),
        aligned_on=aligned_on,
        rotation=rot,
        translation_m=t,
        scale=s,
    )
