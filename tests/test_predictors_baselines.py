"""The record-predictor interface and the naive baselines: persistence and fitted sinusoids.

Persistence on an AR(1) of correlation rho and unit variance has the error
y(t + h) - y(t) of variance 2 (1 - rho^h) exactly; a sinusoid fit to a noise-free
sinusoid extrapolates it to rounding.
"""

from __future__ import annotations

import numpy as np
import pytest

from predictors import Forecast, PastErrors, Persistence, Predictor, Sinusoid

DT = 0.1  # s


def ar1(rho: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """Stationary AR(1) of unit variance."""
    e = np.sqrt(1 - rho**2) * rng.standard_normal(n)
    y = np.empty(n)
    y[0] = rng.standard_normal()
    for t in range(1, n):
        y[t] = rho * y[t - 1] + e[t]
    return y


def test_persistence_error_matches_theory_on_an_ar1():
    rho, n = 0.9, 20000
    y = ar1(rho, n, np.random.default_rng(11))
    steps = np.array([1, 3, 10, 30])
    p = Persistence(DT, ["x"], steps * DT)
    mean, std = p.run(y[:, None])
    np.testing.assert_array_equal(mean[:, :, 0], np.repeat(y[:, None], len(steps), axis=1))
    for i, h in enumerate(steps):
        theory = 2 * (1 - rho**h)
        # Exact standard error of the mean of d^2, d = y(t + h) - y(t) Gaussian with
        # autocovariance g(k) = 2 rho^|k| - rho^|k - h| - rho^|k + h|.
        k = np.arange(-2000, 2001)
        g = 2 * rho ** np.abs(k) - rho ** np.abs(k - h) - rho ** np.abs(k + h)
        se = np.sqrt(2 * np.sum(g**2) / (n - h)) / theory
        assert abs(std[-1, i, 0] ** 2 / theory - 1) < 4 * se, (h, std[-1, i, 0] ** 2 / theory, se)


def test_persistence_std_is_the_rms_of_its_own_past_errors_and_gaps_hold_the_last_value():
    rng = np.random.default_rng(12)
    y = rng.standard_normal((300, 2))
    y[100:105, 1] = np.nan
    p = Persistence(DT, ["heave", "pitch"], [0.0, 0.2, 0.5], outputs=["pitch"])
    mean, std = p.run(y)
    assert mean.shape == std.shape == (300, 3, 1)
    np.testing.assert_array_equal(mean[104, :, 0], y[99, 1])   # held through the gap
    held = y[:, 1].copy()
    for t in range(100, 105):
        held[t] = held[t - 1]
    for t in (3, 150, 299):
        for i, h in enumerate((0, 2, 5)):
            if t < h:
                assert np.isnan(std[t, i, 0])
                continue
            err = y[h:t + 1, 1] - held[:t + 1 - h]             # the rule's forecast of y(s), issued at s - h
            ok = np.isfinite(err)
            assert std[t, i, 0] == pytest.approx(np.sqrt(np.mean(err[ok] ** 2)), rel=1e-12)
    assert np.isnan(std[3, 2, 0])                              # horizon 5 not scored yet at t = 3


def test_sinusoid_is_near_exact_on_a_noise_free_sinusoid():
    t = np.arange(1200) * DT
    y = np.stack([0.8 * np.sin(0.63 * t + 0.4) + 0.1,                # heave, m
                  0.02 * np.cos(1.137 * t)], axis=1)                 # pitch, rad
    horizons = [0.0, 1.0, 5.0, 10.0]
    s = Sinusoid(DT, ["heave", "pitch"], horizons, window=30.0, refit_every=7)
    mean, std = s.run(y)
    late = slice(300, None)
    err = (s.truth(y) - mean)[late]
    amplitude = np.array([0.8, 0.02])
    assert np.nanmax(np.abs(err) / amplitude) < 1e-9
    np.testing.assert_allclose(s.frequencies[:, 0], [0.63, 1.137], rtol=1e-10)
    assert np.all(np.isnan(mean[:299])) and np.all(np.isfinite(mean[299:]))
    # Its std is its own past rms error: tiny too, once any has been scored.
    assert np.nanmax(std[-1] / amplitude) < 1e-9


def test_two_sinusoids_are_fitted_together():
    t = np.arange(900) * DT
    y = (0.5 * np.sin(0.45 * t) + 0.3 * np.cos(1.1 * t + 1.0))[:, None]
    one = Sinusoid(DT, ["roll"], [2.0, 8.0], window=40.0, refit_every=25)
    two = Sinusoid(DT, ["roll"], [2.0, 8.0], window=40.0, n_sinusoids=2, refit_every=25)
    err_one = (one.truth(y) - one.run(y).mean)[400:]
    err_two = (two.truth(y) - two.run(y).mean)[400:]
    np.testing.assert_allclose(np.sort(two.frequencies[0]), [0.45, 1.1], rtol=1e-9)
    assert np.nanmax(np.abs(err_two)) < 1e-9
    assert np.nanmax(np.abs(err_one)) > 0.1               # one sinusoid cannot follow two


def test_sinusoid_fit_ignores_gaps():
    t = np.arange(600) * DT
    y = (0.8 * np.sin(0.7 * t))[:, None]
    gappy = y.copy()
    gappy[250:262] = np.nan
    s = Sinusoid(DT, ["heave"], [3.0], window=30.0, refit_every=4)
    mean = s.run(gappy).mean
    # Forecasts issued when the window held the gap are made, and still exact.
    assert np.all(np.isfinite(mean[300:540]))
    assert np.max(np.abs(s.truth(y) - mean)[300:540]) < 1e-9


def test_run_equals_step_by_step_and_truth_lines_up():
    rng = np.random.default_rng(13)
    y = rng.standard_normal((50, 3))
    p = Persistence(DT, ["heave", "pitch", "roll"], [0.0, 0.3])
    mean, std = p.run(y)
    assert isinstance(p.run(y), Forecast)
    p.reset()
    for row in y[:20]:
        p.update(row)
    p.update(y[20:])
    got = p.forecast()
    np.testing.assert_array_equal(got.mean, mean[-1])
    np.testing.assert_array_equal(got.std, std[-1])
    truth = p.truth(y)
    np.testing.assert_array_equal(truth[10, 1], y[13])
    assert np.all(np.isnan(truth[-3:, 1])) and np.all(np.isfinite(truth[-3:, 0]))


def test_past_errors_score_each_forecast_once_when_its_time_comes():
    errors = PastErrors(np.array([0, 2]), 1)
    for t, value in enumerate([1.0, 2.0, 4.0, 8.0]):
        errors.add(t, np.array([[value], [value]]), np.array([value]))
    # Horizon 0: forecasts equal the sample; horizon 2: 4 - 1 and 8 - 2.
    np.testing.assert_allclose(errors.std[:, 0], [0.0, np.sqrt((3.0**2 + 6.0**2) / 2)])
    np.testing.assert_array_equal(errors.count[:, 0], [4, 2])


def test_predictor_is_an_abstract_interface():
    with pytest.raises(TypeError):
        Predictor(DT, ["x"], [DT])  # type: ignore[abstract]


@pytest.mark.parametrize("make, error, words", [
    (lambda: Persistence(0.0, ["x"], [1.0]), ValueError, ["dt", "0.0", "(0, inf)"]),
    (lambda: Persistence("0.1", ["x"], [1.0]), TypeError, ["dt", "'0.1'", "str"]),
    (lambda: Persistence(DT, [], [1.0]), ValueError, ["channels", "[]"]),
    (lambda: Persistence(DT, "heave", [1.0]), TypeError, ["channels", "'heave'"]),
    (lambda: Persistence(DT, ["x", "x"], [1.0]), ValueError, ["channels", "distinct"]),
    (lambda: Persistence(DT, ["x"], [0.25]), ValueError, ["horizons", "multiples of dt", "0.25"]),
    (lambda: Persistence(DT, ["x"], [-1.0]), ValueError, ["horizons", "-1.0", "[0, inf)"]),
    (lambda: Persistence(DT, ["x"], []), ValueError, ["horizons", "non-empty"]),
    (lambda: Persistence(DT, ["x"], [1.0], outputs=["y"]), ValueError, ["outputs", "['y']", "['x']"]),
    (lambda: Sinusoid(DT, ["x"], [1.0], n_sinusoids=3), ValueError, ["n_sinusoids", "3", "[1, 2]"]),
    (lambda: Sinusoid(DT, ["x"], [1.0], refit_every=0.5), TypeError, ["refit_every", "0.5"]),
    (lambda: Sinusoid(DT, ["x"], [1.0], window=5.0), ValueError, ["window", "5.0", "25.13"]),
    (lambda: Sinusoid(DT, ["x"], [1.0], frequency_range=(0.3, 40.0)), ValueError,
     ["frequency_range[1]", "40.0", "31.4159"]),
    (lambda: Sinusoid(DT, ["x"], [1.0], frequency_range=(1.0, 0.5)), ValueError,
     ["frequency_range[1]", "0.5", "(1, 31.4159]"]),
    (lambda: Sinusoid(DT, ["x"], [1.0], frequency_range=0.5), TypeError, ["frequency_range", "0.5"]),
])
def test_bad_arguments_name_the_parameter_value_and_range(make, error, words):
    with pytest.raises(error) as info:
        make()
    for word in words:
        assert word in str(info.value), (word, str(info.value))


def test_bad_samples_are_refused_with_their_shape():
    p = Persistence(DT, ["heave", "pitch"], [1.0])
    with pytest.raises(ValueError, match=r"y must have shape \(2,\) or \(n, 2\).*got \(3,\)"):
        p.update([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"record must have shape \(T, 2\).*got \(2,\)"):
        p.run(np.zeros(2))
    with pytest.raises(ValueError, match="inf"):
        p.update([np.inf, 0.0])
    with pytest.raises(TypeError, match="numeric"):
        p.update(["a", "b"])
