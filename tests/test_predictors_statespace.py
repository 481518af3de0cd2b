"""Kalman predictors behind the record interface.

KalmanAdapter must give exactly the wrapped KalmanPredictor's numbers; through a gap
its std must be the filter's true one. IdentifiedKalman, on a record of a known VAR,
must identify it and forecast it about as well as the true model does.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_predictors import DT, R_Z, Z, sea_and_oscillator, simulate
from test_predictors_autoregressive import AR2, oracle_forecasts, psi_weights, simulate_ar

from predictors import DiscreteForecaster, IdentifiedKalman, KalmanAdapter, KalmanPredictor, discretize

HORIZONS = [0.0, 1.0, 5.0, 10.0]


def sea_record(n_steps: int, seed: int) -> np.ndarray:
    A, BBt = sea_and_oscillator()
    _, ys = simulate(*discretize(A, BBt, DT), Z, R_Z, 1, n_steps, np.random.default_rng(seed))
    return ys[0]


@pytest.mark.parametrize("startup", [False, True])
def test_adapter_equals_the_kalman_predictor(startup):
    A, BBt = sea_and_oscillator()
    kp = KalmanPredictor(A, BBt, Z, R_Z, DT, Z, HORIZONS, output_names=["z"], startup=startup)
    ys = sea_record(600, 3)
    mean, std = KalmanAdapter(kp, ["z"]).run(ys)
    x = kp.initial_state()
    for t, y in enumerate(ys):
        k = t if startup else None
        x = kp.step(x, y, k)
        want_mean, want_std = kp.forecast(x, k)
        np.testing.assert_array_equal(mean[t], want_mean)
        np.testing.assert_array_equal(std[t], want_std)
    if startup:                                     # the start-up std is larger than the steady one
        assert np.all(std[0, 1:] > kp.forecaster.std[1:])


def test_adapter_through_a_gap_predicts_and_its_std_is_the_filters():
    A, BBt = sea_and_oscillator()
    # Horizons 0 and 1 s = 4 steps: after a 4-sample gap, the 0 s forecast is the 1 s
    # forecast made before the gap, with the same error covariance.
    kp = KalmanPredictor(A, BBt, Z, R_Z, DT, Z, [0.0, 4 * DT], output_names=["z"])
    ys = sea_record(2400, 4)
    gappy = ys.copy()
    gappy[300:304] = np.nan
    adapter = KalmanAdapter(kp, ["z"])
    mean, std = adapter.run(gappy)
    np.testing.assert_allclose(mean[303, 0], mean[299, 1], rtol=1e-12)
    np.testing.assert_allclose(std[303, 0], std[299, 1], rtol=1e-12)
    np.testing.assert_array_equal(mean[:300], adapter.run(ys).mean[:300])
    # After the gap the fixed-gain filter's covariance, propagated exactly, falls back to
    # the steady one: above it at first, equal to it once the slow mode (77 s) has decayed.
    assert std[304, 1, 0] > kp.forecaster.std[1, 0] * 1.01
    np.testing.assert_allclose(std[-1], kp.forecaster.std, rtol=1e-6)


def test_adapter_gap_std_matches_monte_carlo():
    """2000 records with the same gap: the error spread after it is what the adapter claims
    (with the exact start-up gains, so that the filter's covariance is exact from the start)."""
    A, BBt = sea_and_oscillator()
    kp = KalmanPredictor(A, BBt, Z, R_Z, DT, Z, [2.0], output_names=["z"], startup=True)
    Ad, Qd = discretize(A, BBt, DT)
    n_envs, t_check = 2000, 309
    xs, ys = simulate(Ad, Qd, Z, R_Z, n_envs, t_check + 9, np.random.default_rng(5))
    ys[:, 300:306] = np.nan
    x, updates = kp.initial_state(n_envs), 0
    for t in range(t_check + 1):                 # the adapter's steps, batched over records
        if np.isnan(ys[0, t, 0]):
            x = kp.filter.predict(x)
        else:
            x, updates = kp.step(x, ys[:, t], updates), updates + 1
    _, std = KalmanAdapter(kp, ["z"]).run(ys[0])
    error = xs[:, t_check + 8] @ Z[0] - kp.forecaster.mean(x)[:, 0, 0]
    # 2000 independent Gaussian errors: the rms has a relative standard error of 1/sqrt(2 n).
    assert np.sqrt(np.mean(error**2)) == pytest.approx(std[t_check, 0, 0], rel=4 / np.sqrt(2 * n_envs))
    assert std[t_check, 0, 0] > 1.05 * kp.forecaster.std[0, 0]


def test_adapter_checks_its_names():
    A, BBt = sea_and_oscillator()
    kp = KalmanPredictor(A, BBt, Z, R_Z, DT, Z, [1.0])
    with pytest.raises(ValueError, match="outputs must name"):
        KalmanAdapter(kp, ["z"])
    with pytest.raises(ValueError, match="channels must name the predictor's 1 measurements"):
        KalmanAdapter(kp, ["z", "pitch"], outputs=["z"])
    with pytest.raises(TypeError, match="predictor must be a KalmanPredictor"):
        KalmanAdapter("kalman", ["z"], outputs=["z"])  # type: ignore[arg-type]
    kp_off = KalmanPredictor(A, BBt, Z, R_Z, DT, Z, [0.3], output_names=["z"])
    with pytest.raises(ValueError, match="multiples of dt"):
        KalmanAdapter(kp_off, ["z"])


def test_discrete_forecaster_agrees_with_the_continuous_one():
    A, BBt = sea_and_oscillator()
    kp = KalmanPredictor(A, BBt, Z, R_Z, DT, Z, HORIZONS, output_names=["z"])
    Ad, Qd = discretize(A, BBt, DT)
    d = DiscreteForecaster(Ad, Qd, Z, np.rint(np.array(HORIZONS) / DT).astype(int))
    x = np.random.default_rng(1).standard_normal(4)
    np.testing.assert_allclose(d.mean(x), kp.forecaster.mean(x), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(d.std_for(kp.filter.P_post), kp.forecaster.std, rtol=1e-9)


def test_identified_kalman_recovers_an_ar2_and_forecasts_near_the_optimum():
    steps = np.array([1, 2, 5, 10])
    dt = 0.5
    y = simulate_ar(AR2, 1.0, 6000, np.random.default_rng(21))
    ik = IdentifiedKalman(dt, ["x"], steps * dt, identify_seconds=1000 * dt, max_order=8, criterion="bic")
    mean, std = ik.run(y[:, None])
    assert np.all(np.isnan(mean[:999])) and np.all(np.isfinite(mean[999:]))
    assert int(ik.model.order[0]) == 2 and ik.state_space[0].shape == (2, 2)
    np.testing.assert_allclose(ik.model.coefficients[0, :2, 0, 0], AR2, atol=0.05)
    truth = ik.truth(y[:, None])[1000:, :, 0]
    err = truth - mean[1000:, :, 0]
    oracle = (truth - oracle_forecasts(AR2, y, steps)[1000:])
    # A model fitted once on 1000 samples: within 3 % (p/N = 0.2 % at one step) of the
    # true model's error on the same samples.
    ratio = np.sqrt(np.nanmean(err**2, axis=0) / np.nanmean(oracle**2, axis=0))
    assert np.all(ratio < 1.03) and np.all(ratio > 0.99), ratio
    # The Kalman filter on the companion form with R ~ 0 is the VAR iterated.
    psi = psi_weights(ik.model.coefficients[0, :2, 0, 0], 11)
    sigma2 = ik.model.noise_covariance[0, 0, 0]
    np.testing.assert_allclose(std[-1, :, 0], np.sqrt([sigma2 * np.sum(psi[:s] ** 2) for s in steps]),
                               rtol=1e-4)


def test_identified_kalman_uses_cross_channel_structure_and_bridges_gaps():
    rng = np.random.default_rng(22)
    a = simulate_ar(AR2, 1.0, 3000, rng)
    b = np.concatenate([np.zeros(2), a[:-2]]) + 0.05 * rng.standard_normal(len(a))
    record = np.stack([a, b], axis=1)
    record[2000:2004, 0] = np.nan                       # one channel missing: no update
    ik = IdentifiedKalman(0.5, ["a", "b"], [0.5, 1.0], outputs=["b"], identify_seconds=500.0, max_order=4)
    mean, std = ik.run(record)
    err = (ik.truth(record) - mean)[1100:1900, 0, 0]
    # b one step ahead is a one step late: known up to b's own noise (0.05).
    assert np.sqrt(np.mean(err**2)) < 0.1
    assert np.all(np.isfinite(mean[2000:2004]))
    assert std[2002, 0, 0] > 2 * std[1999, 0, 0]        # b's forecast must now forecast a too


def test_identified_kalman_errors():
    with pytest.raises(ValueError, match=r"identify_seconds = 10.0 is outside the valid range \[105.5, inf\)"):
        IdentifiedKalman(0.5, ["x", "y"], [1.0], identify_seconds=10.0, max_order=30)
    with pytest.raises(ValueError, match=r"criterion = 'fpe' is not valid"):
        IdentifiedKalman(0.5, ["x"], [1.0], criterion="fpe")
    y = simulate_ar(AR2, 1.0, 400, np.random.default_rng(2))[:, None]
    y[::3] = np.nan                                      # no 3 consecutive samples measured
    ik = IdentifiedKalman(0.5, ["x"], [1.0], identify_seconds=100.0, max_order=4)
    with pytest.raises(ValueError, match="gap-free rows"):
        ik.run(y)
