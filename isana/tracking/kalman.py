"""The TSM-KF: an 8-state linear Kalman filter per obstacle (paper section 5.2, eqs. (7)–(16)).

State (9) ``X = [px, py, vx, vy, sx, sy, svx, svy]``: footprint centre (m), its velocity (m/s),
footprint size along x and y (m) and the size change rates (m/s). Observation (14)
``Z = [px, py, sx, sy]`` through the selection matrix ``C`` of (15).

Every function works on one filter (``x`` of shape (8,), ``P`` of shape (8, 8)) or on a bank of
filters stacked along a leading axis (``(N, 8)`` and ``(N, 8, 8)``), so the tracker advances all
its tracks with a handful of numpy calls. Δt comes from the frame stamps (the caller passes it),
not from a constant period.

Two documented departures from the printed equations, both equal to the paper's maths:

* the transition (12) as printed leaves the size rates uncoupled from the sizes, so ``svx`` and
  ``svy`` would never change; by default we integrate them like the positions
  (``sx_k = sx_{k-1} + svx_{k-1} Δt``, the zero-mean-acceleration model (11) applied to size).
  ``KalmanSettings(couple_size_rate=False)`` gives (12) exactly as printed;
* the covariance correction (16) ``Σ = (I − K C) Σ̂`` is computed in Joseph form
  ``(I − K C) Σ̂ (I − K C)ᵀ + K R Kᵀ``, algebraically identical for the optimal gain (13) but
  symmetric positive semi-definite under rounding (it is also what filterpy computes).

Process noise ``Q`` is the discrete white-noise-acceleration model per axis pair:
``σ² [[Δt⁴/4, Δt³/2], [Δt³/2, Δt²]]`` for (position, velocity) and for (size, size rate).

The bank form (:func:`bank_predict`, :func:`bank_correct`) is the same filter, faster. A, C, Q, R
and Σ_0 never couple the four (value, rate) pairs (px, vx), (py, vy), (sx, svx), (sy, svy), so Σ
stays block diagonal in them for ever and each pair is a 2-state filter with a scalar
observation. The bank keeps the state as ``X[:, 0] = [px, py, sx, sy]``, ``X[:, 1] = [vx, vy, svx,
svy]`` and Σ as its three distinct entries per pair, ``V[:, 0]`` = var(value), ``V[:, 1]`` =
cov(value, rate), ``V[:, 2]`` = var(rate): elementwise numpy instead of 8×8 products and a 4×4
inverse. :func:`bank_from_state` and :func:`state_from_bank` convert; a test holds both forms and
filterpy to 1e-9 of each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from isana.errors import UsageError

__all__ = [
    "KalmanSettings",
    "MEASUREMENT_SIZE",
    "OBSERVATION_MATRIX",
    "OBSERVED_INDICES",
    "RATE_INDICES",
    "STATE_SIZE",
    "bank_correct",
    "bank_from_state",
    "bank_initial",
    "bank_predict",
    "correct",
    "initial_state",
    "measurement_noise",
    "predict",
    "process_noise",
    "state_from_bank",
    "transition_matrix",
]

#: n, the dimension of the state (9).
STATE_SIZE = 8
#: m, the dimension of the observation (14).
MEASUREMENT_SIZE = 4
#: state indices that C of (15) selects: px, py, sx, sy.
OBSERVED_INDICES = (0, 1, 4, 5)
#: state indices of the rates paired with the observed values: vx, vy, svx, svy.
RATE_INDICES = (2, 3, 6, 7)

_OBS = np.array(OBSERVED_INDICES)
_POS_VEL_PAIRS = ((0, 2), (1, 3))
_SIZE_RATE_PAIRS = ((4, 6), (5, 7))


def _observation_matrix() -> np.ndarray:
    C = np.zeros((MEASUREMENT_SIZE, STATE_SIZE))
    for row, col in enumerate(OBSERVED_INDICES):
        C[row, col] = 1.0
    C.setflags(write=False)
    return C


#: C of (15): maps the state to the observation [px, py, sx, sy].
OBSERVATION_MATRIX = _observation_matrix()
_IDENTITY = np.eye(STATE_SIZE)
_IDENTITY.setflags(write=False)


@dataclass(frozen=True, slots=True)
class KalmanSettings:
    """Noise of the TSM-KF as standard deviations; the defaults suit walking people seen at 2–5 Hz.

    ``acceleration_mps2`` drives Q for (position, velocity): how hard a person can change pace or
    direction between frames. ``size_rate_mps2`` drives Q for (size, size rate). ``position_m`` and
    ``size_m`` are R, the detector's error on the footprint centre and size. ``initial_speed_mps``
    and ``initial_size_rate_mps`` are the prior spread of the unobserved rates at a track's birth
    (a new obstacle may be standing or walking). ``couple_size_rate`` integrates the size rates
    into the sizes (True) or keeps (12) exactly as printed (False).
    """

    acceleration_mps2: float = 0.4
    size_rate_mps2: float = 0.05
    position_m: float = 0.15
    size_m: float = 0.10
    initial_speed_mps: float = 1.3
    initial_size_rate_mps: float = 0.1
    couple_size_rate: bool = True

    def __post_init__(self) -> None:
        for name in ("acceleration_mps2", "size_rate_mps2", "initial_speed_mps", "initial_size_rate_mps"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise UsageError(f"KalmanSettings.{name}={value!r}: must be a finite number >= 0")
        for name in ("position_m", "size_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise UsageError(
                    f"KalmanSettings.{name}={value!r}: measurement noise must be a finite number > 0"
                )


def transition_matrix(dt_s: float, settings: KalmanSettings | None = None) -> np.ndarray:
    """A_k of (12) for a step of ``dt_s`` seconds (constant velocity; see the module note on size).

    The result is cached per (Δt, settings) and read-only.
    """
    return _transition(float(dt_s), settings or _DEFAULT)


def process_noise(dt_s: float, settings: KalmanSettings | None = None) -> np.ndarray:
    """Q_k for a step of ``dt_s`` seconds: discrete white acceleration per (value, rate) pair (read-only)."""
    return _process(float(dt_s), settings or _DEFAULT)


def measurement_noise(settings: KalmanSettings | None = None) -> np.ndarray:
    """R_k: independent errors on px, py (``position_m``) and sx, sy (``size_m``) (read-only)."""
    return _measurement(settings or _DEFAULT)


_DEFAULT = KalmanSettings()


@lru_cache(maxsize=64)
def _transition(dt_s: float, s: KalmanSettings) -> np.ndarray:
    A = np.eye(STATE_SIZE)
    for p, v in _POS_VEL_PAIRS:
        A[p, v] = dt_s
    if s.couple_size_rate:
        for p, v in _SIZE_RATE_PAIRS:
            A[p, v] = dt_s
    A.setflags(write=False)
    return A


@lru_cache(maxsize=64)
def _process(dt_s: float, s: KalmanSettings) -> np.ndarray:
    Q = np.zeros((STATE_SIZE, STATE_SIZE))
    dt2 = dt_s * dt_s
    for pairs, sigma in ((_POS_VEL_PAIRS, s.acceleration_mps2), (_SIZE_RATE_PAIRS, s.size_rate_mps2)):
        var = sigma * sigma
        for p, v in pairs:
            Q[p, p] = 0.25 * dt2 * dt2 * var
            Q[p, v] = Q[v, p] = 0.5 * dt2 * dt_s * var
            Q[v, v] = dt2 * var
    Q.setflags(write=False)
    return Q


@lru_cache(maxsize=16)
def _measurement(s: KalmanSettings) -> np.ndarray:
    R = np.diag([s.position_m**2, s.position_m**2, s.size_m**2, s.size_m**2])
    R.setflags(write=False)
    return R


def initial_state(z: np.ndarray, settings: KalmanSettings | None = None) -> tuple[np.ndarray, np.ndarray]:
    """X_0 and Σ_0 from first observation(s) ``z`` = [px, py, sx, sy] (shape (4,) or (N, 4)).

    Observed components start at the measurement with the measurement's variance; the rates
    start at zero with the prior spread of the settings.
    """
    s = settings or KalmanSettings()
    z = np.asarray(z, dtype=float)
    x = np.zeros((*z.shape[:-1], STATE_SIZE))
    x[..., _OBS] = z
    diag = np.array([
        s.position_m**2, s.position_m**2, s.initial_speed_mps**2, s.initial_speed_mps**2,
        s.size_m**2, s.size_m**2, s.initial_size_rate_mps**2, s.initial_size_rate_mps**2,
    ])
    P = np.broadcast_to(np.diag(diag), (*z.shape[:-1], STATE_SIZE, STATE_SIZE)).copy()
    return x, P


def predict(
    x: np.ndarray, P: np.ndarray, dt_s: float, settings: KalmanSettings | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Prediction (10): ``X̂ = A X``, ``Σ̂ = A Σ Aᵀ + Q`` over ``dt_s`` seconds (one filter or a bank)."""
    A = transition_matrix(dt_s, settings)
    Q = process_noise(dt_s, settings)
    x_pred = x @ A.T
    P_pred = A @ P @ A.T + Q
    return x_pred, P_pred


def correct(
    x: np.ndarray, P: np.ndarray, z: np.ndarray, settings: KalmanSettings | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Gain (13) and correction (16) with observation(s) ``z`` = [px, py, sx, sy].

    ``K = Σ̂ Cᵀ (C Σ̂ Cᵀ + R)⁻¹``, ``X = X̂ + K (Z − C X̂)``, ``Σ = (I − K C) Σ̂ (I − K C)ᵀ + K R Kᵀ``.
    """
    R = measurement_noise(settings)
    z = np.asarray(z, dtype=float)
    PCt = P[..., :, _OBS]  # Σ̂ Cᵀ, (…, 8, 4)
    S = PCt[..., _OBS, :] + R  # C Σ̂ Cᵀ + R, (…, 4, 4)
    K = np.swapaxes(np.linalg.solve(S, np.swapaxes(PCt, -1, -2)), -1, -2)  # (13); S is symmetric
    innovation = z - x[..., _OBS]
    x_new = x + (K @ innovation[..., None])[..., 0]
    I_KC = _IDENTITY - K @ OBSERVATION_MATRIX
    Kt = np.swapaxes(K, -1, -2)
    P_new = I_KC @ P @ np.swapaxes(I_KC, -1, -2) + K @ R @ Kt
    P_new = 0.5 * (P_new + np.swapaxes(P_new, -1, -2))
    return x_new, P_new


# -- the bank form: N filters, four decoupled (value, rate) pairs each ------------------------

_RATE = np.array(RATE_INDICES)


@lru_cache(maxsize=64)
def _pair_constants(dt_s: float, s: KalmanSettings, steps: int = 1) -> tuple[np.ndarray, ...]:
    """Per pair: the coupling of A over ``dt_s`` (Δt or 0) and the three entries of the noise Q
    accumulated over ``steps`` equal sub-steps of Δ = dt_s / steps, in closed form.

    With ``g = [Δ²/2, Δ]`` and ``A(kΔ) g = Δ [Δ(k + ½), 1]``, the sum over k < n of
    ``A(kΔ) Q(Δ) A(kΔ)ᵀ`` is ``σ² Δ² [[Δ² n(4n² − 1)/12, Δ n²/2], [Δ n²/2, n]]`` (n = 1 gives Q(Δ));
    an uncoupled pair (A = I) just adds n copies of Q(Δ).
    """
    n = steps
    d = dt_s / n
    var = np.array([s.acceleration_mps2**2] * 2 + [s.size_rate_mps2**2] * 2)
    d2 = d * d
    coupled = np.array([True, True, s.couple_size_rate, s.couple_size_rate])
    k = np.where(coupled, dt_s, 0.0)
    q_vv = np.where(coupled, d2 * d2 * n * (4 * n * n - 1) / 12.0, 0.25 * d2 * d2 * n) * var
    q_vr = np.where(coupled, 0.5 * d2 * d * n * n, 0.5 * d2 * d * n) * var
    q_rr = d2 * n * var
    out = (k, q_vv, q_vr, q_rr)
    for a in out:
        a.setflags(write=False)
    return out


@lru_cache(maxsize=16)
def _pair_measurement(s: KalmanSettings) -> np.ndarray:
    r = np.array([s.position_m**2] * 2 + [s.size_m**2] * 2)
    r.setflags(write=False)
    return r


def bank_initial(z: np.ndarray, settings: KalmanSettings | None = None, r: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Bank form of :func:`initial_state` for observations ``z`` of shape (N, 4): ``(X, V)``.

    ``r``: optional per-observation variances (N, 4) instead of the settings' R.
    """
    s = settings or _DEFAULT
    z = np.asarray(z, dtype=float).reshape(-1, MEASUREMENT_SIZE)
    n = len(z)
    X = np.zeros((n, 2, 4))
    X[:, 0] = z
    V = np.zeros((n, 3, 4))
    V[:, 0] = _pair_measurement(s) if r is None else r
    V[:, 2] = [s.initial_speed_mps**2] * 2 + [s.initial_size_rate_mps**2] * 2
    return X, V


def bank_predict(
    X: np.ndarray, V: np.ndarray, dt_s: float, settings: KalmanSettings | None = None, steps: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """Prediction (10) in bank form: ``value += k·rate`` and Σ̂ = A Σ Aᵀ + Q entry by entry.

    ``steps > 1`` gives exactly ``steps`` successive predictions of ``dt_s / steps`` in one call
    (the white-acceleration noise of each sub-step accumulated in closed form), so a long gap costs
    no more than a frame.
    """
    if steps < 1:
        raise ValueError(f"steps={steps!r}: must be at least 1")
    k, q_vv, q_vr, q_rr = _pair_constants(float(dt_s), settings or _DEFAULT, int(steps))
    Xn = X.copy()
    Xn[:, 0] += k * X[:, 1]
    p_vv, p_vr, p_rr = V[:, 0], V[:, 1], V[:, 2]
    k_rr = k * p_rr
    Vn = np.empty_like(V)
    Vn[:, 0] = p_vv + k * (2.0 * p_vr + k_rr) + q_vv
    Vn[:, 1] = p_vr + k_rr + q_vr
    Vn[:, 2] = p_rr + q_rr
    return Xn, Vn


def bank_correct(
    X: np.ndarray, V: np.ndarray, z: np.ndarray, settings: KalmanSettings | None = None,
    r: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Gain (13) and correction (16) in bank form, with observations ``z`` of shape (N, 4).

    ``r``: optional per-observation variances (N, 4) of [px, py, sx, sy] (R_k varying with
    the detection: range, a view cut by the image edge); the settings' R otherwise.

    Per pair: ``s = var(value) + r``, gains ``var(value)/s`` and ``cov/s``; the covariance update
    ``Σ − K S Kᵀ`` equals the Joseph form for this gain and keeps each 2×2 block's determinant
    at ``(r/s)·det`` ≥ 0 (the rate variance is clamped at 0 against rounding).
    """
    if r is None:
        r = _pair_measurement(settings or _DEFAULT)
    p_vv, p_vr, p_rr = V[:, 0], V[:, 1], V[:, 2]
    inv_s = 1.0 / (p_vv + r)
    innovation = z - X[:, 0]
    g_v = p_vv * inv_s
    g_r = p_vr * inv_s
    Xn = np.empty_like(X)
    Xn[:, 0] = X[:, 0] + g_v * innovation
    Xn[:, 1] = X[:, 1] + g_r * innovation
    shrink = r * inv_s
    Vn = np.empty_like(V)
    Vn[:, 0] = p_vv * shrink
    Vn[:, 1] = p_vr * shrink
    Vn[:, 2] = np.maximum(p_rr - g_r * p_vr, 0.0)
    return Xn, Vn


def state_from_bank(X: np.ndarray, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The paper's ``x`` (N, 8) and ``Σ`` (N, 8, 8) of a bank."""
    n = len(X)
    x = np.empty((n, STATE_SIZE))
    x[:, _OBS] = X[:, 0]
    x[:, _RATE] = X[:, 1]
    P = np.zeros((n, STATE_SIZE, STATE_SIZE))
    P[:, _OBS, _OBS] = V[:, 0]
    P[:, _OBS, _RATE] = V[:, 1]
    P[:, _RATE, _OBS] = V[:, 1]
    P[:, _RATE, _RATE] = V[:, 2]
    return x, P


def bank_from_state(x: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A bank from ``x`` (N, 8) and ``Σ`` (N, 8, 8); Σ must be block diagonal in the pairs."""
    x = np.asarray(x, dtype=float).reshape(-1, STATE_SIZE)
    P = np.asarray(P, dtype=float).reshape(-1, STATE_SIZE, STATE_SIZE)
    X = np.stack([x[:, _OBS], x[:, _RATE]], axis=1)
    V = np.stack([P[:, _OBS, _OBS], P[:, _OBS, _RATE], P[:, _RATE, _RATE]], axis=1)
    rebuilt = state_from_bank(X, V)[1]
    if not np.allclose(rebuilt, P, rtol=0.0, atol=1e-12 * max(1.0, float(np.abs(P).max(initial=0.0)))):
        raise ValueError("covariance couples different (value, rate) pairs; the bank form cannot hold it")
    return X, V
