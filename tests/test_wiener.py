"""The finite-memory optimal linear predictor (predictors.wiener) and the wave field's exact statistics."""

from __future__ import annotations

import numpy as np
import pytest

from predictors.wiener import FiniteMemoryWiener


def ar1_autocov(rho: float, sigma: float, lags: int) -> np.ndarray:
    """(K, 2, 2) autocovariance of w = [x, x] for the AR(1) x_t = rho x_{t-1} + e_t of std sigma."""
    r = sigma**2 * rho ** np.arange(lags)
    return np.repeat(r[:, None, None], 4, axis=1).reshape(lags, 2, 2)


def test_ar1_error_is_the_closed_form() -> None:
    # Noise-free AR(1): the best forecast h ahead is rho^h x_t, error variance sigma^2 (1 - rho^{2h}).
    rho, sigma, steps = 0.9, 2.0, [0, 1, 3, 10]
    predictor = FiniteMemoryWiener(ar1_autocov(rho, sigma, 40), np.zeros((1, 1, 1)), 1, steps, memory=5)
    expected = sigma * np.sqrt(1.0 - rho ** (2 * np.asarray(steps)))
    np.testing.assert_allclose(predictor.error_std[:, 0], expected, atol=1e-6)
    # ... with all the weight on the latest measurement.
    np.testing.assert_allclose(predictor.weights[:, 0, 0, 0], rho ** np.asarray(steps), atol=1e-9)
    np.testing.assert_allclose(predictor.weights[:, 0, 1:, 0], 0.0, atol=1e-9)


def test_noisy_ar1_needs_its_past_and_matches_simulation() -> None:
    # With measurement noise the past helps (error falls with memory) and the theoretical
    # error is what a simulated record gives.
    rho, sigma, noise = 0.95, 1.0, 0.8
    auto = ar1_autocov(rho, sigma, 80)
    short = FiniteMemoryWiener(auto, np.full((1, 1, 1), noise**2), 1, [0, 5], memory=1)
    long = FiniteMemoryWiener(auto, np.full((1, 1, 1), noise**2), 1, [0, 5], memory=40)
    assert np.all(long.error_std < short.error_std - 0.01)
    rng = np.random.default_rng(7)
    n, T = 8, 20_000
    x = np.zeros((n, T))
    e = rng.standard_normal((n, T)) * sigma * np.sqrt(1 - rho**2)
    x[:, 0] = rng.standard_normal(n) * sigma
    for t in range(1, T):
        x[:, t] = rho * x[:, t - 1] + e[:, t]
    y = x + noise * rng.standard_normal((n, T))
    forecast = long.predict(y[..., None])
    for k, h in enumerate(long.horizon_steps):
        err = forecast[:, 39:T - h, k, 0] - x[:, 39 + h:]
        assert np.sqrt(np.mean(err**2)) == pytest.approx(long.error_std[k, 0], rel=0.03)
    assert np.all(np.isnan(forecast[:, :39]))


def test_bad_arguments_name_the_parameter() -> None:
    auto = ar1_autocov(0.5, 1.0, 10)
    with pytest.raises(ValueError, match="memory"):
        FiniteMemoryWiener(auto, np.zeros((1, 1, 1)), 1, [1], memory=0)
    with pytest.raises(ValueError, match="lags"):
        FiniteMemoryWiener(auto, np.zeros((1, 1, 1)), 1, [5], memory=8)
    with pytest.raises(ValueError, match="horizon_steps"):
        FiniteMemoryWiener(auto, np.zeros((1, 1, 1)), 1, [3, 1], memory=2)
    with pytest.raises(ValueError, match="n_targets"):
        FiniteMemoryWiener(auto, np.zeros((1, 1, 1)), 2, [1], memory=2)
    with pytest.raises(ValueError, match="noise_autocov"):
        FiniteMemoryWiener(auto, np.zeros((1, 2, 2)), 1, [1], memory=2)


@pytest.mark.slow
def test_optimal_predictor_in_the_wave_field_is_what_its_statistics_say() -> None:
    # The realistic world's sea (short-crested, hull vibration) in sea state 6: the field's
    # exact autocovariance gives the motion's variance and the optimal predictor's error;
    # the simulated field (200 components per env) and the predictor run in it agree.
    import dataclasses

    from ship_env.envs.config import TaskConfig
    from ship_env.motion import deck_motion
    from ship_env.motion.field import optimal_predictor
    from ship_env.vessels.particulars import FLIGHT_DECK_SPOT

    cfg = TaskConfig(world="realistic", sea_state=6).motion_config(FLIGHT_DECK_SPOT)
    cfg = dataclasses.replace(cfg, predictor="wiener", calibrate=False)
    theory = optimal_predictor(cfg)
    # 32 envs x 4 min: lightly damped roll (7.5 % of critical) decorrelates slowly, so its
    # sample std scatters by a few % even then (seen: 3 % low at 32 x 5 min).
    motion = deck_motion(cfg, 32)
    motion.reset([np.random.default_rng([11, i]) for i in range(32)])
    steps = np.asarray(cfg.horizon_steps)
    T = 2400
    mean, std, truth = [], [], []
    for _ in range(T):
        mean.append(motion.forecast_mean.copy())
        std.append(motion.forecast_std.copy())
        truth.append(motion.true_now.copy())
        motion.step()
    mean, std, truth = np.array(mean), np.array(std), np.array(truth)        # (T, N, H, 4), (T, N, 4)
    np.testing.assert_allclose(truth.std(axis=(0, 1)), theory.target_std, rtol=0.07)
    for k, h in enumerate(steps):
        err = mean[:T - h, :, k] - truth[h:]
        np.testing.assert_allclose(np.sqrt(np.mean(err**2, axis=(0, 1))), theory.error_std[k + 1], rtol=0.1)
        inside = np.mean(np.abs(err) < std[:T - h, :, k], axis=(0, 1))
        assert np.all(np.abs(inside - 0.683) < 0.05), (h, inside)


def test_optimal_predictor_needs_the_wave_field() -> None:
    from ship_env.motion import MotionConfig

    with pytest.raises(ValueError, match="predictor = 'wiener' needs truth = 'spectral'"):
        MotionConfig(predictor="wiener")


def test_bank_finds_the_design_of_the_process() -> None:
    # Two designs, AR(1) with rho 0.5 and 0.95 (targets: the quantity, then the measurement
    # itself); a record of the second: its probability goes to one and its forecast is used.
    from predictors.wiener import WienerBank

    sigma, steps, memory = 1.0, [0, 1, 3], 4
    designs = []
    for rho in (0.5, 0.95):
        r = sigma**2 * rho ** np.arange(20)
        auto = np.repeat(r[:, None, None], 9, axis=1).reshape(20, 3, 3)
        designs.append(FiniteMemoryWiener(auto, np.zeros((1, 1, 1)), 2, steps, memory))
    bank = WienerBank(designs, 1, [3], (1, 2), np.array([1.0, 1.0]), np.array([1.0, 2.0]), nominal_index=0)
    rng = np.random.default_rng(3)
    x = np.zeros((4, 600))
    for t in range(1, 600):
        x[:, t] = 0.95 * x[:, t - 1] + np.sqrt(1 - 0.95**2) * rng.standard_normal(4)
    state = bank.initial_state(4)
    assert np.allclose(bank.probabilities(state)[:, 0], 0.9)
    for t in range(600):
        state = bank.step(state, x[:, t, None])
    assert np.all(bank.probabilities(state)[:, 1] > 0.99)
    mean, std = bank.forecast(state)
    np.testing.assert_allclose(mean[:, 1, 0], 0.95**3 * x[:, -1], atol=1e-9)   # the 0.95 design's forecast
    # The std mixes the designs' variances by probability: the other's hop-fed 1e-3 weighs in.
    np.testing.assert_allclose(std[:, 1, 0], np.sqrt(1 - 0.95**6), rtol=0.01)
    assert bank.modal_frequency(state) == pytest.approx(2.0, rel=0.01)


def test_the_bound_has_converged_in_its_memory() -> None:
    # The envs' 40 s of past against 60 s: the optimal forecast error of the realistic
    # world's deck motion (sea state 6) changes by under 1 % of the motion at every horizon.
    from ship_env.envs.config import TaskConfig
    from ship_env.motion.covariance import field_autocovariance
    from ship_env.motion.field import OPTIMAL_MEMORY_S
    from ship_env.vessels.particulars import FLIGHT_DECK_SPOT

    cfg = TaskConfig(world="realistic", sea_state=6, predictor="none").motion_config(FLIGHT_DECK_SPOT)
    steps = list(cfg.horizon_steps)
    memory = int(round(OPTIMAL_MEMORY_S / cfg.dt))
    autocov, noise = field_autocovariance(cfg, int(1.5 * memory) + steps[-1])
    errors = [FiniteMemoryWiener(autocov, noise, 4, steps, m) for m in (memory // 2, memory, int(1.5 * memory))]
    pct = [100.0 * w.error_std / w.target_std for w in errors]
    assert np.all(pct[1] - pct[2] < 1.0), (pct[1] - pct[2]).round(2)
    assert np.any(pct[0] - pct[1] > 1.0)    # and memory matters: half of it is measurably worse
