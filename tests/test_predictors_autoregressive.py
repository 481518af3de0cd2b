"""The AR predictor on processes whose optimal forecast is known: AR(2) and AR(4).

For an AR(p) process with innovations of variance sigma^2 the optimal s-step forecast is
the model iterated with the true coefficients, and its error variance is
sigma^2 sum_{j<s} psi_j^2 (psi the impulse response). The fitted predictor must match it
within sampling error, and its own std must cover the truth 68 % of the time.
"""

from __future__ import annotations

import numpy as np
import pytest

from predictors import ARModel, Autoregressive, fit_ar

DT = 0.5                     # s
STEPS = np.array([1, 2, 5, 10])
WINDOW = 1000                # samples fitted
T = 8000


def ar_coefficients(poles: list[complex]) -> np.ndarray:
    """phi_1..phi_p of the AR whose characteristic roots are ``poles``."""
    return -np.poly(poles).real[1:]


AR2 = ar_coefficients([0.9 * np.exp(0.5j), 0.9 * np.exp(-0.5j)])
AR4 = ar_coefficients([0.95 * np.exp(0.3j), 0.95 * np.exp(-0.3j), 0.8 * np.exp(1j), 0.8 * np.exp(-1j)])


def simulate_ar(phi: np.ndarray, sigma: float, n: int, rng: np.random.Generator, burn: int = 2000) -> np.ndarray:
    p = len(phi)
    e = sigma * rng.standard_normal(n + burn)
    y = np.zeros(n + burn)
    for t in range(p, n + burn):
        y[t] = phi @ y[t - p:t][::-1] + e[t]
    return y[burn:]


def psi_weights(phi: np.ndarray, n: int) -> np.ndarray:
    psi = [1.0]
    for j in range(1, n):
        psi.append(sum(phi[k] * psi[j - 1 - k] for k in range(min(len(phi), j))))
    return np.array(psi)


def oracle_forecasts(phi: np.ndarray, y: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """(T, S) forecasts with the true coefficients: the optimal predictor."""
    p, n = len(phi), len(y)
    C = np.zeros((p, p))
    C[0], C[1:, :-1] = phi, np.eye(p - 1)
    lags = np.stack([np.concatenate([np.zeros(k), y[:n - k]]) for k in range(p)], axis=1)
    return np.stack([lags @ np.linalg.matrix_power(C, s)[0] for s in steps], axis=1)


def relative_se_of_variance(phi: np.ndarray, s: int, n: int) -> float:
    """Relative standard error of the mean of n squared s-step errors (Gaussian, MA(s-1))."""
    psi = psi_weights(phi, s)
    gamma = np.array([psi[:s - k] @ psi[k:] for k in range(s)])
    rho = gamma / gamma[0]
    return float(np.sqrt(2.0 * (1.0 + 2.0 * np.sum(rho[1:] ** 2)) / n))


@pytest.mark.parametrize("name, phi, seed", [("AR(2)", AR2, 0), ("AR(4)", AR4, 1)])
def test_ar_predictor_reaches_the_optimum_and_its_std_covers_68_percent(name, phi, seed):
    y = simulate_ar(phi, 1.0, T, np.random.default_rng(seed))
    ar = Autoregressive(DT, ["x"], STEPS * DT, window=WINDOW * DT, max_order=10, criterion="bic",
                        refit_every=100)
    mean, std = ar.run(y[:, None])
    truth = ar.truth(y[:, None])[:, :, 0]
    late = slice(WINDOW, None)                                   # after the first fit
    err, std = (truth - mean[:, :, 0])[late], std[late, :, 0]
    oracle_err = (truth - oracle_forecasts(phi, y, STEPS))[late]
    assert ar.model is not None and int(ar.model.order[0]) == len(phi)
    psi = psi_weights(phi, int(STEPS.max()))
    optimum = np.array([np.sum(psi[:s] ** 2) for s in STEPS])   # sigma = 1
    var, oracle_var = np.nanmean(err**2, axis=0), np.nanmean(oracle_err**2, axis=0)
    n = np.sum(np.isfinite(err), axis=0)
    for i, s in enumerate(STEPS):
        se = relative_se_of_variance(phi, int(s), int(n[i]))
        # Within sampling error of the theoretical optimum (4 standard errors).
        assert abs(var[i] / optimum[i] - 1) < 4 * se, (name, s, var[i] / optimum[i], se)
        assert abs(oracle_var[i] / optimum[i] - 1) < 4 * se, (name, s)
        # +-1 sd coverage 68.3 %; the indicators of an MA(s-1) error are correlated over
        # at most 2s - 1 lags, so at least n / (2s - 1) of them are independent.
        coverage = np.nanmean(np.abs(err[:, i]) <= std[:, i])
        p = 0.6827
        assert abs(coverage - p) < 4 * np.sqrt(p * (1 - p) * (2 * s - 1) / n[i]), (name, s, coverage)
    # Paired with the true coefficients on the same record: at one step, the estimated
    # coefficients cost sigma^2 p / N (Akaike's final prediction error), N = the window.
    excess = var[0] / oracle_var[0] - 1
    p_over_n = len(phi) / WINDOW
    assert -p_over_n < excess < 3 * p_over_n, (name, excess)


def test_fit_ar_recovers_coefficients_and_noise_of_a_var():
    """A 2-channel VAR(1) with cross-coupling, noise correlated between channels."""
    rng = np.random.default_rng(5)
    Phi = np.array([[0.6, 0.3], [-0.2, 0.7]])
    L = np.array([[1.0, 0.0], [0.5, 0.8]])
    n = 20000
    y = np.zeros((n, 2))
    e = rng.standard_normal((n, 2)) @ L.T
    for t in range(1, n):
        y[t] = Phi @ y[t - 1] + e[t]
    model = fit_ar(y[None] + 3.0, max_order=5, criterion="bic")
    assert isinstance(model, ARModel) and int(model.order[0]) == 1
    # Standard errors of these estimates are ~ 1/sqrt(n) = 0.007.
    np.testing.assert_allclose(model.coefficients[0, 0], Phi, atol=0.03)
    np.testing.assert_allclose(model.noise_covariance[0], L @ L.T, rtol=0.05)
    np.testing.assert_allclose(model.mean[0], [3.0, 3.0], atol=0.1)
    assert np.all(model.coefficients[0, 1:] == 0)


def test_fit_ar_leaves_gap_rows_out():
    """Gaps in a pure AR(2): the fit on the measured rows is as good as without them."""
    rng = np.random.default_rng(6)
    y = simulate_ar(AR2, 1.0, 6000, rng)
    gappy = y.copy()
    gappy[rng.choice(len(y), 300, replace=False)] = np.nan
    full = fit_ar(y[None, :, None], 6, "bic")
    holed = fit_ar(gappy[None, :, None], 6, "bic")
    assert int(holed.order[0]) == 2
    # Each gap removes the rows it is a target or a lag of (p_max + 1 = 7).
    assert len(y) - 6 - 7 * 300 <= holed.n_samples[0] < full.n_samples[0]
    np.testing.assert_allclose(holed.coefficients[0, :2, 0, 0], AR2, atol=0.04)


def test_multichannel_ar_uses_cross_correlation():
    """Channel b is channel a two steps late plus a little noise: a VAR forecasts b from a,
    scalar ARs cannot, so the VAR's 1-step error on b is far smaller."""
    rng = np.random.default_rng(7)
    a = simulate_ar(AR2, 1.0, 3000, rng)
    b = np.concatenate([np.zeros(2), a[:-2]]) + 0.05 * rng.standard_normal(len(a))
    record = np.stack([a, b], axis=1)
    errors = {}
    for multichannel in (False, True):
        ar = Autoregressive(DT, ["a", "b"], [DT], window=500 * DT, max_order=4, refit_every=250,
                            multichannel=multichannel)
        mean, std = ar.run(record)
        err = (ar.truth(record) - mean)[600:, 0, 1]
        errors[multichannel] = float(np.sqrt(np.nanmean(err**2)))
        # Its std claims what it achieves (within 10 %: 2400 near-independent errors).
        assert np.nanmean(std[600:, 0, 1]) == pytest.approx(errors[multichannel], rel=0.1)
    assert errors[True] < 0.2 * errors[False]


def test_gap_is_bridged_by_the_models_own_forecast_with_its_std():
    y = simulate_ar(AR2, 1.0, 1200, np.random.default_rng(8))
    gappy = y.copy()
    gappy[1100:1103] = np.nan
    ar = Autoregressive(DT, ["x"], [0.0, DT, 2 * DT], window=1000 * DT, max_order=4, refit_every=10_000)
    ar.update(gappy[:1100, None])
    before = ar.forecast()
    ar.update(gappy[1100:1101])                                  # one sample missing
    during = ar.forecast()
    # The forecast one step on is the 2-step forecast made before the gap, with its std.
    np.testing.assert_allclose(during.mean[0], before.mean[1], rtol=1e-12)
    np.testing.assert_allclose(during.std[0], before.std[1], rtol=1e-12)
    np.testing.assert_allclose(during.mean[1], before.mean[2], rtol=1e-12)
    assert before.std[0, 0] == 0.0 and during.std[0, 0] > 0.9  # measured now / forecast now
    ar.update(gappy[1101:1104, None])                            # two more missing, then measured
    after = ar.forecast()
    assert after.std[0, 0] == 0.0 and np.all(np.isfinite(after.mean))


def test_forecast_is_nan_until_the_first_fit_then_stepwise_equals_run():
    y = simulate_ar(AR2, 1.0, 700, np.random.default_rng(9))[:, None]
    ar = Autoregressive(DT, ["x"], STEPS * DT, window=300 * DT, max_order=4, refit_every=37)
    mean, std = ar.run(y)
    assert np.all(np.isnan(mean[:299])) and np.all(np.isfinite(mean[299:]))
    ar.reset()
    for t in range(len(y)):
        ar.update(y[t])
    np.testing.assert_array_equal(ar.forecast().mean, mean[-1])
    np.testing.assert_array_equal(ar.forecast().std, std[-1])
    ar.reset()
    ar.update(y)                                                 # (n, m): n consecutive samples
    np.testing.assert_array_equal(ar.forecast().mean, mean[-1])


@pytest.mark.parametrize("kwargs, error, words", [
    ({"max_order": 0}, ValueError, ["max_order", "0", "[1, 200]"]),
    ({"max_order": 2.5}, TypeError, ["max_order", "2.5"]),
    ({"criterion": "hqic"}, ValueError, ["criterion", "hqic", "aic", "bic"]),
    ({"refit_every": 0}, ValueError, ["refit_every", "0", "[1, inf)"]),
    ({"multichannel": 1}, TypeError, ["multichannel", "1"]),
    ({"window": 10.0, "max_order": 30}, ValueError, ["window", "10.0", "[60.5, inf)"]),
])
def test_bad_arguments_name_the_parameter_value_and_range(kwargs, error, words):
    with pytest.raises(error) as info:
        Autoregressive(DT, ["x"], [DT], **kwargs)
    for word in words:
        assert word in str(info.value), (word, str(info.value))
