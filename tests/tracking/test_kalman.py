"""The TSM-KF against the paper's matrices and against filterpy's KalmanFilter."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.errors import UsageError
from isana.tracking import kalman
from isana.tracking.kalman import KalmanSettings


def _filterpy_filter(z0: np.ndarray, ks: KalmanSettings):
    """filterpy's KalmanFilter set up independently from the paper: F, H, R, Q built by filterpy."""
    from filterpy.common import Q_discrete_white_noise
    from filterpy.kalman import KalmanFilter

    kf = KalmanFilter(dim_x=8, dim_z=4)
    kf.H = np.zeros((4, 8))
    kf.H[0, 0] = kf.H[1, 1] = kf.H[2, 4] = kf.H[3, 5] = 1.0
    kf.R = np.diag([ks.position_m**2] * 2 + [ks.size_m**2] * 2)
    x0, P0 = kalman.initial_state(z0, ks)
    kf.x = x0.reshape(8, 1).copy()
    kf.P = P0.copy()
    return kf, Q_discrete_white_noise


def _filterpy_step(kf, q_white, dt: float, z: np.ndarray, ks: KalmanSettings) -> None:
    F = np.eye(8)
    F[0, 2] = F[1, 3] = dt
    if ks.couple_size_rate:
        F[4, 6] = F[5, 7] = dt
    Q = np.zeros((8, 8))
    for (p, v), sigma in (((0, 2), ks.acceleration_mps2), ((1, 3), ks.acceleration_mps2),
                          ((4, 6), ks.size_rate_mps2), ((5, 7), ks.size_rate_mps2)):
        Q[np.ix_((p, v), (p, v))] = q_white(dim=2, dt=dt, var=sigma**2)
    kf.predict(F=F, Q=Q)
    kf.update(z.reshape(4, 1))


def _sequence(seed: int, n: int = 60) -> tuple[np.ndarray, np.ndarray]:
    """Irregular stamps (Δt 0.05–0.6 s) and noisy observations of a walking, growing box."""
    rng = np.random.default_rng(seed)
    dts = rng.uniform(0.05, 0.6, n)
    t = np.cumsum(dts)
    z = np.column_stack([
        1.0 + 1.2 * t, -2.0 + 0.4 * t, 0.5 + 0.02 * t, 0.4 + 0.01 * t,
    ]) + rng.normal(0.0, [0.15, 0.15, 0.05, 0.05], (n, 4))
    return dts, z


@pytest.mark.parametrize("couple", [True, False])
def test_filter_agrees_with_filterpy_to_1e9_on_irregular_stamps(couple: bool) -> None:
    ks = KalmanSettings(couple_size_rate=couple)
    dts, z = _sequence(1)
    kf, q_white = _filterpy_filter(z[0], ks)
    x, P = kalman.initial_state(z[0], ks)
    for dt, zk in zip(dts[1:], z[1:]):
        _filterpy_step(kf, q_white, float(dt), zk, ks)
        x, P = kalman.predict(x, P, float(dt), ks)
        x, P = kalman.correct(x, P, zk, ks)
        np.testing.assert_allclose(x, kf.x.ravel(), rtol=0, atol=1e-9)
        np.testing.assert_allclose(P, kf.P, rtol=0, atol=1e-9)


@pytest.mark.parametrize("couple", [True, False])
def test_bank_form_agrees_with_filterpy_to_1e9_for_several_filters_at_once(couple: bool) -> None:
    ks = KalmanSettings(couple_size_rate=couple, acceleration_mps2=0.7)
    seqs = [_sequence(seed) for seed in (2, 3, 4)]
    dts = seqs[0][0]  # one shared clock for the bank, as in the tracker
    refs = [_filterpy_filter(z[0], ks) for _, z in seqs]
    X, V = kalman.bank_initial(np.array([z[0] for _, z in seqs]), ks)
    for k in range(1, len(dts)):
        zk = np.array([z[k] for _, z in seqs])
        X, V = kalman.bank_predict(X, V, float(dts[k]), ks)
        X, V = kalman.bank_correct(X, V, zk, ks)
        x, P = kalman.state_from_bank(X, V)
        for i, (kf, q_white) in enumerate(refs):
            _filterpy_step(kf, q_white, float(dts[k]), zk[i], ks)
            np.testing.assert_allclose(x[i], kf.x.ravel(), rtol=0, atol=1e-9)
            np.testing.assert_allclose(P[i], kf.P, rtol=0, atol=1e-9)


def test_matrices_are_those_of_equations_12_and_15() -> None:
    A = kalman.transition_matrix(0.25, KalmanSettings(couple_size_rate=False))
    expected = np.eye(8)
    expected[0, 2] = expected[1, 3] = 0.25
    np.testing.assert_array_equal(A, expected)
    coupled = kalman.transition_matrix(0.25)
    assert coupled[4, 6] == coupled[5, 7] == 0.25
    C = kalman.OBSERVATION_MATRIX
    assert C.shape == (4, 8)
    np.testing.assert_array_equal(np.argmax(C, axis=1), [0, 1, 4, 5])
    assert C.sum() == 4.0


def test_process_noise_is_white_acceleration_per_pair() -> None:
    ks = KalmanSettings(acceleration_mps2=2.0, size_rate_mps2=0.5)
    Q = kalman.process_noise(0.5, ks)
    assert Q[0, 0] == pytest.approx(4.0 * 0.5**4 / 4)
    assert Q[0, 2] == Q[2, 0] == pytest.approx(4.0 * 0.5**3 / 2)
    assert Q[2, 2] == pytest.approx(4.0 * 0.25)
    assert Q[6, 6] == pytest.approx(0.25 * 0.25)
    assert Q[0, 1] == 0.0 and Q[0, 4] == 0.0


def test_zero_step_prediction_changes_nothing() -> None:
    x, P = kalman.initial_state(np.array([1.0, 2.0, 0.5, 0.4]))
    x1, P1 = kalman.predict(x, P, 0.0)
    np.testing.assert_array_equal(x1, x)
    np.testing.assert_array_equal(P1, P)


def test_settings_refuse_non_positive_measurement_noise() -> None:
    with pytest.raises(UsageError, match=r"KalmanSettings.position_m=0.0: measurement noise must be"):
        KalmanSettings(position_m=0.0)
    with pytest.raises(UsageError, match=r"KalmanSettings.acceleration_mps2=nan"):
        KalmanSettings(acceleration_mps2=float("nan"))


def test_bank_refuses_a_covariance_that_couples_pairs() -> None:
    x, P = kalman.initial_state(np.array([[0.0, 0.0, 0.5, 0.5]]))
    P[0, 0, 1] = P[0, 1, 0] = 0.01
    with pytest.raises(ValueError, match="couples different"):
        kalman.bank_from_state(x, P)


def _assert_spd(P: np.ndarray) -> None:
    assert np.all(np.isfinite(P))
    np.testing.assert_allclose(P, np.swapaxes(P, -1, -2), rtol=0, atol=1e-12 * max(1.0, np.abs(P).max()))
    eig = np.linalg.eigvalsh(P)
    assert eig.min() >= -1e-9 * max(1.0, eig.max())


_noise = st.floats(1e-3, 3.0)
_steps = st.lists(
    st.tuples(st.floats(0.0, 5.0), st.floats(-50, 50), st.floats(-50, 50), st.floats(0, 3), st.floats(0, 3),
              st.booleans()),
    min_size=1, max_size=30,
)


_kalman_settings = st.builds(
    KalmanSettings, acceleration_mps2=st.floats(0.0, 5.0), position_m=_noise, size_m=_noise,
    initial_speed_mps=st.floats(0.0, 3.0), couple_size_rate=st.booleans(),
)


@settings(max_examples=60, deadline=None)
@given(steps=_steps, ks=_kalman_settings)
def test_covariance_stays_symmetric_positive_semidefinite(steps, ks: KalmanSettings) -> None:
    x, P = kalman.initial_state(np.array([0.0, 0.0, 0.5, 0.5]), ks)
    X, V = kalman.bank_initial(np.array([[0.0, 0.0, 0.5, 0.5]]), ks)
    for dt, zx, zy, sx, sy, seen in steps:
        x, P = kalman.predict(x, P, dt, ks)
        X, V = kalman.bank_predict(X, V, dt, ks)
        if seen:  # a missed detection is a prediction without a correction
            z = np.array([zx, zy, sx, sy])
            x, P = kalman.correct(x, P, z, ks)
            X, V = kalman.bank_correct(X, V, z[None, :], ks)
        _assert_spd(P)
        _assert_spd(kalman.state_from_bank(X, V)[1][0])


@pytest.mark.parametrize("couple", [True, False])
def test_a_prediction_in_sub_steps_equals_the_steps_taken_one_by_one(couple: bool) -> None:
    ks = KalmanSettings(couple_size_rate=couple, acceleration_mps2=0.9, size_rate_mps2=0.3)
    X, V = kalman.bank_initial(np.array([[1.0, 2.0, 0.5, 0.4], [-3.0, 0.0, 0.7, 0.2]]), ks)
    X, V = kalman.bank_correct(*kalman.bank_predict(X, V, 0.3, ks), np.array([[1.2, 2.1, 0.5, 0.4]] * 2), ks)
    X1, V1 = kalman.bank_predict(X, V, 3.7, ks, steps=9)
    Xs, Vs = X, V
    for _ in range(9):
        Xs, Vs = kalman.bank_predict(Xs, Vs, 3.7 / 9, ks)
    np.testing.assert_allclose(X1, Xs, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(V1, Vs, rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="steps=0: must be at least 1"):
        kalman.bank_predict(X, V, 1.0, ks, steps=0)
