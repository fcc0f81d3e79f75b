"""Rigid transforms between two floors' stairs and elevators (rotation, translation, and a
reflection only when the points need one), and how well two floors' walls overlap.

A hypothesis comes from one pair of connector points on each floor (same kinds, same distance
apart): the turn and shift that lay one pair on the other. Every hypothesis is scored by the
connector points it lays within CONNECTOR_MATCH_M of one of the same kind, so a connector
missing on one floor or an extra one costs one match, not the alignment. The winner is refined
by least squares over its matched points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from isana.mapping.connectors import CONNECTOR_MATCH_M

__all__ = ["Hypothesis", "Rigid", "best_transforms", "fit_rigid", "wall_overlap", "wall_samples"]

#: pairs of connectors closer than this give no reliable angle
_MIN_PAIR_M = 2.0
#: at most this many connector points of one floor are paired (a building has a few dozen)
_MAX_POINTS = 40
#: at most this many transforms are tried per floor (regular grids of like symbols repeat them)
_MAX_CANDIDATES = 3_000
#: a fitted turn this close to a multiple of 90° is taken as exactly that multiple
_SNAP_DEG = 0.05

Point = tuple[str, float, float]


@dataclass(frozen=True, slots=True)
class Rigid:
    """``map = R(theta) · M · drawing + (tx, ty)``, M = diag(1, -1) when ``mirrored``;
    ``theta_deg`` counter-clockwise, in (-180, 180] once fitted."""

    theta_deg: float = 0.0
    tx: float = 0.0
    ty: float = 0.0
    mirrored: bool = False

    @property
    def is_identity(self) -> bool:
        return self.theta_deg == 0.0 and self.tx == 0.0 and self.ty == 0.0 and not self.mirrored

    @property
    def turns(self) -> bool:
        return self.theta_deg != 0.0 or self.mirrored

    def cos_sin(self) -> tuple[float, float]:
        """cos and sin of the turn, exact at multiples of 90°."""
        q, r = divmod(self.theta_deg, 90.0)
        if r == 0.0:
            return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[int(q) % 4]
        a = math.radians(self.theta_deg)
        return math.cos(a), math.sin(a)

    def apply(self, pts: np.ndarray) -> np.ndarray:
        """(N, 2) points in the drawing's metres -> the map frame."""
        c, s = self.cos_sin()
        x = pts[:, 0]
        y = -pts[:, 1] if self.mirrored else pts[:, 1]
        return np.column_stack([c * x - s * y + self.tx, s * x + c * y + self.ty])

    def apply_xy(self, x: float, y: float) -> tuple[float, float]:
        c, s = self.cos_sin()
        if self.mirrored:
            y = -y
        return c * x - s * y + self.tx, s * x + c * y + self.ty


@dataclass(frozen=True, slots=True)
class Hypothesis:
    rigid: Rigid
    matches: int
    rms_m: float


def _snap(theta_deg: float) -> float:
    t = theta_deg % 360.0
    nearest = round(t / 90.0) * 90.0
    if abs(t - nearest) <= _SNAP_DEG:
        t = nearest % 360.0
    t = round(t, 3) % 360.0
    return t - 360.0 if t > 180.0 else t


def fit_rigid(src: np.ndarray, dst: np.ndarray, mirrored: bool) -> Rigid:
    """Least-squares turn and shift laying ``src`` (mirrored first if asked) on ``dst``."""
    s = src * np.array([1.0, -1.0]) if mirrored else src
    cs, cd = s.mean(axis=0), dst.mean(axis=0)
    a, b = s - cs, dst - cd
    theta = math.degrees(
        math.atan2(float((a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum()), float((a * b).sum()))
    )
    if len(src) < 2:
        theta = 0.0
    theta = _snap(theta)
    r0 = Rigid(theta, 0.0, 0.0, mirrored)
    moved = r0.apply(src)
    t = dst.mean(axis=0) - moved.mean(axis=0)
    return Rigid(theta, round(float(t[0]), 3), round(float(t[1]), 3), mirrored)


def _count(
    ref_xy: np.ndarray, same: np.ndarray, moved: np.ndarray
) -> tuple[int, list[tuple[int, int, float]]]:
    """Points (moved) lying near a reference point of the same kind (``same[i, j]``):
    (count, (point, reference point, distance) pairs), each reference point used once."""
    d = np.hypot(moved[:, None, 0] - ref_xy[None, :, 0], moved[:, None, 1] - ref_xy[None, :, 1])
    d = np.where(same, d, np.inf)
    pairs: list[tuple[int, int, float]] = []
    used: set[int] = set()
    nearest = d.min(axis=1)
    for i in np.argsort(nearest, kind="stable").tolist():
        if nearest[i] > CONNECTOR_MATCH_M:
            break
        j = int(np.argmin(d[i]))
        if j not in used:
            used.add(j)
            pairs.append((i, j, float(d[i, j])))
    return len(pairs), pairs


def _ref_pairs(ref: list[Point]) -> dict[tuple[str, str, int], list[tuple[int, int, float]]]:
    """Ordered pairs of reference points by (kinds, distance bin of CONNECTOR_MATCH_M)."""
    out: dict[tuple[str, str, int], list[tuple[int, int, float]]] = {}
    for ia, (ka, ax, ay) in enumerate(ref):
        for ib, (kb, bx, by) in enumerate(ref):
            d = math.hypot(bx - ax, by - ay)
            if ia != ib and d >= _MIN_PAIR_M - CONNECTOR_MATCH_M:
                out.setdefault((ka, kb, int(d // CONNECTOR_MATCH_M)), []).append((ia, ib, d))
    return out


def _candidates(ref: list[Point], pts: list[Point], mirrored: bool) -> list[tuple[float, float, float]]:
    """(theta_deg, tx, ty) laying each pair of ``pts`` on each like pair of ``ref`` (the same
    kinds, as far apart within CONNECTOR_MATCH_M), and each single point on a like one by a
    shift alone; at most _MAX_CANDIDATES pairs."""
    out: list[tuple[float, float, float]] = []
    sign = -1.0 if mirrored else 1.0
    if not mirrored:
        out += [(0.0, rx - x, ry - y) for k, x, y in pts for rk, rx, ry in ref if rk == k]
    budget = len(out) + _MAX_CANDIDATES
    by_bin = _ref_pairs(ref)
    order = [(i, j) for i in range(len(pts)) for j in range(len(pts)) if i != j]
    if len(order) > 200:  # spread a cut over all points, not the first few (the same every run)
        order = [order[k] for k in np.random.default_rng(0).permutation(len(order)).tolist()]
    for i, j in order:
        (ki, xi, yi), (kj, xj, yj) = pts[i], pts[j]
        dij = math.hypot(xj - xi, yj - yi)
        if dij < _MIN_PAIR_M:
            continue
        b = int(dij // CONNECTOR_MATCH_M)
        for ia, ib, d in [p for bb in (b - 1, b, b + 1) for p in by_bin.get((ki, kj, bb), ())]:
            if abs(d - dij) > CONNECTOR_MATCH_M:
                continue
            ax, ay, bx, by = ref[ia][1], ref[ia][2], ref[ib][1], ref[ib][2]
            turn = math.atan2(by - ay, bx - ax) - math.atan2(sign * (yj - yi), xj - xi)
            c, s = math.cos(turn), math.sin(turn)
            mx, my = (xi + xj) / 2, sign * (yi + yj) / 2
            tx = (ax + bx) / 2 - (c * mx - s * my)
            ty = (ay + by) / 2 - (s * mx + c * my)
            out.append((math.degrees(turn) % 360.0, tx, ty))
            if len(out) >= budget:
                return out
    return out


def best_transforms(ref: list[Point], pts: list[Point], limit: int = 8) -> list[Hypothesis]:
    """The best-matching rigid transforms of ``pts`` onto ``ref`` (most matches first; a
    reflection only where it matches more than any turn), refined by least squares."""
    ref, pts = ref[:_MAX_POINTS], pts[:_MAX_POINTS]
    if not ref or not pts:
        return []
    ref_xy = np.array([(x, y) for _, x, y in ref], dtype=np.float64)
    src_xy = np.array([(x, y) for _, x, y in pts], dtype=np.float64)
    same = np.array([[p[0] == r[0] for r in ref] for p in pts], dtype=bool)
    found: dict[tuple[bool, int, int, int], Hypothesis] = {}
    tried: set[tuple[bool, int, int, int]] = set()
    for mirrored in (False, True):
        for theta, tx, ty in _candidates(ref, pts, mirrored):
            seen = (mirrored, round(theta), round(tx), round(ty))
            if seen in tried:
                continue  # the same transform from another pair: its refinement is known
            tried.add(seen)
            rough = Rigid(theta, tx, ty, mirrored)
            n, pairs = _count(ref_xy, same, rough.apply(src_xy))
            if n == 0 or (n < 2 and theta != 0.0):
                continue  # one point fixes no turn
            fine = rough
            if n >= 2:
                fine = fit_rigid(src_xy[[p[0] for p in pairs]], ref_xy[[p[1] for p in pairs]], mirrored)
                n2, pairs2 = _count(ref_xy, same, fine.apply(src_xy))
                if n2 >= n:
                    n, pairs = n2, pairs2
                else:
                    fine = rough
            rms = math.sqrt(sum(p[2] ** 2 for p in pairs) / len(pairs))
            key = (mirrored, round(fine.theta_deg), round(fine.tx), round(fine.ty))
            old = found.get(key)
            if old is None or (n, -rms) > (old.matches, -old.rms_m):
                found[key] = Hypothesis(fine, n, rms)
    best_plain = max((h.matches for h in found.values() if not h.rigid.mirrored), default=0)
    hyps = [h for h in found.values() if not h.rigid.mirrored or h.matches > best_plain]
    hyps.sort(key=lambda h: (-h.matches, h.rms_m, _turn_size(h.rigid), math.hypot(h.rigid.tx, h.rigid.ty)))
    return hyps[:limit]


def _turn_size(r: Rigid) -> float:
    t = r.theta_deg % 360.0
    return min(t, 360.0 - t)


def wall_samples(shapes: list[np.ndarray], step_m: float = 0.5, cap: int = 20_000) -> np.ndarray:
    """Points every ``step_m`` along the given polylines (a stride of them beyond ``cap``)."""
    chunks = []
    for pts in shapes:
        if len(pts) < 2:
            continue
        a, b = pts[:-1], pts[1:]
        seg = np.hypot(*(b - a).T)
        n = np.maximum(1, np.ceil(np.nan_to_num(seg) / step_m)).astype(np.int64)
        n = np.minimum(n, 10_000)
        i = np.repeat(np.arange(len(a)), n)
        first = np.repeat(np.cumsum(n) - n, n)
        t = (np.arange(int(n.sum())) - first) / np.repeat(n, n)
        chunks.append(a[i] + (b[i] - a[i]) * t[:, None])
    if not chunks:
        return np.zeros((0, 2))
    allp = np.concatenate(chunks)
    return allp[:: max(1, len(allp) // cap)]


def wall_overlap(ref: np.ndarray, pts: np.ndarray, rigid: Rigid, cell_m: float = 0.5) -> float:
    """Share of ``pts`` (moved by ``rigid``) within a cell of one of ``ref`` (both wall samples)."""
    if not len(ref) or not len(pts):
        return 0.0
    lo = ref.min(axis=0) - 2 * cell_m
    shape = np.ceil((ref.max(axis=0) + 2 * cell_m - lo) / cell_m).astype(int) + 1
    if int(shape[0]) * int(shape[1]) > 20_000_000:
        return 0.0
    occ = np.zeros((int(shape[0]), int(shape[1])), dtype=bool)
    ij = np.floor((ref - lo) / cell_m).astype(int)
    occ[ij[:, 0], ij[:, 1]] = True
    grown = occ.copy()
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            grown[max(di, 0) : occ.shape[0] + min(di, 0), max(dj, 0) : occ.shape[1] + min(dj, 0)] |= occ[
                max(-di, 0) : occ.shape[0] + min(-di, 0), max(-dj, 0) : occ.shape[1] + min(-dj, 0)
            ]
    with np.errstate(invalid="ignore"):
        q = np.floor(np.nan_to_num(rigid.apply(pts) - lo, nan=-1.0, posinf=-1.0, neginf=-1.0) / cell_m)
    q = np.clip(q, -1, max(int(shape[0]), int(shape[1]))).astype(int)
    inside = (q[:, 0] >= 0) & (q[:, 1] >= 0) & (q[:, 0] < occ.shape[0]) & (q[:, 1] < occ.shape[1])
    hits = np.zeros(len(q), dtype=bool)
    hits[inside] = grown[q[inside, 0], q[inside, 1]]
    return float(hits.mean())
