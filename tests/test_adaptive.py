"""On-line modal-frequency estimation and the adaptive predictor (predictors.modal, predictors.adaptive)."""

from __future__ import annotations

import numpy as np
import pytest

from predictors import AdaptivePredictor, KalmanPredictor, UpCrossingEstimator
from ship_env.motion import bank
from ship_env.studies import adaptive as study
from ship_env.vessels import catalog
from ship_env.sea import SeaState

DT = 0.1
NOMINAL = SeaState.from_code(5).modal_frequency


def test_upcrossing_period_of_a_sinusoid_is_exact() -> None:
    """Mechanics only: sub-sample crossings of a slow sinusoid give its period to 0.1 %."""
    calibration = np.array([4.0, 12.0]), np.array([1.5, 0.5])
    est = UpCrossingEstimator(DT, 120.0, *calibration, lowpass_frequency=3.0)
    t = np.arange(0, 400, DT)
    periods = np.array([6.3, 8.0, 9.7])
    y = np.sin(2 * np.pi * t[:, None] / periods + 0.3)
    s = est.initial_state(3)
    for row in y:
        s = est.step(s, row)
    np.testing.assert_allclose(est.period(s), periods, rtol=1e-3)
    assert np.all(est.modal_frequency(s) > 0.5) and np.all(est.modal_frequency(s) < 1.5)


@pytest.fixture(scope="module")
def heave_pitch() -> tuple[bank.FilterSetup, AdaptivePredictor]:
    setup = bank.make_setup("heave-pitch")
    return setup, bank.adaptive_predictor("heave-pitch")


def test_upcrossing_recovers_a_known_modal_frequency(heave_pitch) -> None:
    """A 2400 s record of a sea at 0.8 x nominal: the up-crossing estimate (300 s window) is within 8 %
    at the end of each of 4 records and within 5 % on their median (calibrated from the model family).
    Measured: all four read about 3 % low here, a bias of the Rice-formula calibration (see docs)."""
    setup, adaptive = heave_pitch
    truth = 0.8 * NOMINAL
    record = study.simulate_sea(setup, [truth], 24000, 4, np.random.default_rng(7))
    est = adaptive.upcrossing
    s = est.initial_state(4)
    channel = adaptive.upcrossing_channel
    for t in range(record["measured"].shape[1]):
        s = est.step(s, record["measured"][:, t, channel])
    w = est.modal_frequency(s)
    np.testing.assert_allclose(w, truth, rtol=0.08)
    assert abs(np.median(w) / truth - 1) < 0.05


def test_calibration_is_not_the_wave_spectrum_formula(heave_pitch) -> None:
    """The sensor's Tz (response, encounter frequency) differs from the wave spectrum's 0.710 Tp."""
    setup, _ = heave_pitch
    grid = bank.bank_grid()
    channel, w, tz = bank.best_channel(setup, grid)
    assert channel == "heave"
    wave_tz = 0.710 * 2 * np.pi / w
    assert np.max(np.abs(tz / wave_tz - 1)) > 0.1


def test_adaptive_shape_contract(heave_pitch) -> None:
    setup, adaptive = heave_pitch
    x = adaptive.initial_state(5)
    x = adaptive.step(x, np.zeros((5, len(setup.measured))))
    mean, std = adaptive.forecast(x)
    assert mean.shape == (5, len(setup.horizons), len(setup.motions)) == std.shape
    assert np.allclose(adaptive.weights(x).sum(axis=1), 1.0)
    assert adaptive.modal_frequency(x).shape == (5,)


def test_forecast_and_now_is_forecast_and_now_with_std(heave_pitch) -> None:
    """The fused call (the wave field's step) gives both calls' numbers, bit for bit."""
    setup, adaptive = heave_pitch
    rng = np.random.default_rng(3)
    x = adaptive.initial_state(4)
    for _ in range(30):
        x = adaptive.step(x, rng.standard_normal((4, len(setup.measured))))
    fused = adaptive.forecast_and_now(x)
    for got, want in zip(fused, (*adaptive.forecast(x), *adaptive.now_with_std(x))):
        np.testing.assert_array_equal(got, want)


def test_adaptive_converges_on_a_sea_30_percent_off(heave_pitch) -> None:
    """Sea at 0.7 x nominal: the MMAE estimate is within 5 % of the truth after 60 s, and from 200 s on its
    5 s forecasts are within 5 % of the matched filter's error, while the nominal filter's are > 2x worse."""
    setup, adaptive = heave_pitch
    truth = 0.7 * NOMINAL
    record = study.simulate_sea(setup, [truth], 6000, 4, np.random.default_rng(11))
    matched = setup.predictor(catalog.build_model("heave-pitch", SeaState(3.048, 2 * np.pi / truth)).linear)
    nominal = setup.predictor(catalog.build_model("heave-pitch", SeaState.from_code(5)).linear)
    forecasts, estimates = study.run_methods(setup, adaptive, nominal, matched, record)
    assert np.all(np.abs(estimates["mmae"][:, 600:] / truth - 1) < 0.05)
    lag, start = int(round(5.0 / DT)), 2000

    def err(name: str) -> float:
        e = record["motions"][:, start + lag:] - forecasts[name][:, start:-lag]
        return float(np.sqrt(np.mean(e[..., 0] ** 2)))

    assert err("mmae") < 1.05 * err("matched")
    assert err("nominal") > 2 * err("matched")


@pytest.mark.slow
def test_adaptive_keeps_up_with_a_drifting_sea() -> None:
    """Modal frequency 0.8 -> 1.2 x nominal over an hour: the MMAE estimate tracks within 5 % after 600 s."""
    payload = study.adaptive_study(offsets=(), n_records=2, duration_s=600.0)
    drift = payload["drift"]
    t = np.array(drift["time_s"])
    est = np.array(drift["estimate_median"]["mmae"])
    truth = np.array(drift["true_modal_frequency"])
    assert np.all(np.abs(est[t >= 600] / truth[t >= 600] - 1) < 0.05)
    assert drift["summary"]["mmae"]["second_half_error_pct"]["heave"] < \
        drift["summary"]["nominal"]["second_half_error_pct"]["heave"]


def test_bad_inputs_are_named() -> None:
    with pytest.raises(ValueError, match="calibration_period"):
        UpCrossingEstimator(DT, 100.0, np.array([5.0, 6.0, 5.5]), np.array([1.0, 0.9, 0.8]))
    with pytest.raises(ValueError, match="window_s"):
        UpCrossingEstimator(DT, 0.5, np.array([5.0, 6.0]), np.array([1.0, 0.9]))
    A, BBt = np.array([[-0.5]]), np.array([[1.0]])
    p = KalmanPredictor(A, BBt, np.eye(1), np.eye(1), DT, np.eye(1), [1.0])
    with pytest.raises(ValueError, match="weighting"):
        AdaptivePredictor([p, p], [0.5, 0.6], weighting="oracle")
    with pytest.raises(ValueError, match="modal_frequencies"):
        AdaptivePredictor([p, p], [0.6, 0.5])
    with pytest.raises(ValueError, match="upcrossing"):
        AdaptivePredictor([p, p], [0.5, 0.6], weighting="upcrossing")
