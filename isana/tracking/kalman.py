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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from isana.errors import UsageError

__all__ = [
    "MEASUREMENT_SIZE",
    "OBSERVATION_MATRIX",
    "OBSERVED_INDICES",
    "STATE_SIZE",
    "KalmanSettings",
    "correct",
    "initial_state",
    "measurement_noise",
    "predict",
    "process_noise",
    "transition_matrix",
]

#: n, the dimension of the state (9).
STATE_SIZE = 8
#: m, the dimension of the observation (14).
MEASUREMENT_SIZE = 4
#: state indices that C of (15) selects: px, py, sx, sy.
OBSERVED_INDICES = (0, 1, 4, 5)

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

    acceleration_mps2: float = 1.0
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
    """A_k of (12) for a step of ``dt_s`` seconds (constant velocity; see the module note on size)."""
    s = settings or KalmanSettings()
    A = np.eye(STATE_SIZE)
    for p, v in _POS_VEL_PAIRS:
        A[p, v] = dt_s
    if s.couple_size_rate:
        for p, v in _SIZE_RATE_PAIRS:
            A[p, v] = dt_s
    return A


def process_noise(dt_s: float, settings: KalmanSettings | None = None) -> np.ndarray:
    """Q_k for a step of ``dt_s`` seconds: discrete white acceleration per (value, rate) pair."""
    s = settings or KalmanSettings()
    Q = np.zeros((STATE_SIZE, STATE_SIZE))
    dt2 = dt_s * dt_s
    block = np.array([[0.25 * dt2 * dt2, 0.5 * dt2 * dt_s], [0.5 * dt2 * dt_s, dt2]])
    for (p, v), sigma in (
        *((pair, s.acceleration_mps2) for pair in _POS_VEL_PAIRS),
        *((pair, s.size_rate_mps2) for pair in _SIZE_RATE_PAIRS),
    ):
        Q[np.ix_((p, v), (p, v))] = block * (sigma * sigma)
    return Q


def measurement_noise(settings: KalmanSettings | None = None) -> np.ndarray:
    """R_k: independent errors on px, py (``position_m``) and sx, sy (``size_m``)."""
    s = settings or KalmanSettings()
    return np.diag([s.position_m**2, s.position_m**2, s.size_m**2, s.size_m**2])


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
    S_inv = np.linalg.inv(S)
    K = PCt @ S_inv  # (13)
    innovation = z - x[..., _OBS]
    x_new = x + (K @ innovation[..., None])[..., 0]
    I_KC = np.broadcast_to(np.eye(STATE_SIZE), P.shape).copy()
    I_KC[..., :, _OBS] -= K
    P_new = I_KC @ P @ np.swapaxes(I_KC, -1, -2) + K @ R @ np.swapaxes(K, -1, -2)
    P_new = 0.5 * (P_new + np.swapaxes(P_new, -1, -2))
    return x_new, P_new
