"""The envs' 2-D adaptive bank (issue 11): significant height x modal frequency, learnt on line.

Mechanics on tiny models (product grid, hops along both axes, hs / modal_frequency / now,
the noise-scaled predictor), the exact Hs scaling of the vessel models, and the bank's
convergence on a state-space truth of sea states 3-8 from all weight on the nominal sea
state 5 (the start the envs make: :meth:`AdaptivePredictor.start_state`).
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import scipy.linalg

from predictors import AdaptivePredictor, KalmanPredictor
from ship_env.motion import bank
from ship_env.motion.config import MotionConfig
from ship_env.motion.designs import DesignCache, point_names
from ship_env.sea import SeaState
from ship_env.simulate import StateSpaceTruth

DT = 0.1
NOMINAL = SeaState.from_code(5)


# --------------------------------------------------------------------------- mechanics
def _tiny(decay: float, height: float, horizons=(1.0,)) -> KalmanPredictor:
    """A 2-state oscillator at ``decay`` rad/s driven by noise of std ``height``."""
    A = np.array([[0.0, 1.0], [-decay**2, -0.5 * decay]])
    BBt = np.diag([0.0, height**2])
    return KalmanPredictor(A, BBt, np.array([[1.0, 0.0]]), np.eye(1) * 0.01, DT, np.eye(2), horizons)


def _grid(heights, frequencies):
    H, W = np.meshgrid(heights, frequencies, indexing="ij")
    return H.reshape(-1), W.reshape(-1)


def test_sea_grid_holds_the_nominal_and_covers_sea_states_3_to_8() -> None:
    hs, wm = bank.sea_grid()
    assert hs.shape == wm.shape == (bank.HS_LEVELS * bank.FREQUENCY_LEVELS,)
    levels_h, levels_w = np.unique(hs), np.unique(wm)
    assert levels_h.size * levels_w.size == hs.size                       # a full product grid
    assert NOMINAL.hs in levels_h and NOMINAL.modal_frequency in levels_w  # the nominal design, exactly
    assert levels_h[0] <= SeaState.from_code(3).hs and levels_h[-1] >= SeaState.from_code(8).hs
    np.testing.assert_allclose(levels_w[[0, -1]] / NOMINAL.modal_frequency, [0.5, 2.0])
    for levels in (levels_h, levels_w):                                   # log-spaced
        np.testing.assert_allclose(np.diff(np.log(levels)), np.log(levels[1] / levels[0]))


def test_two_d_bank_reads_its_grid_in_any_order() -> None:
    hs, wm = _grid([1.0, 2.0], [0.5, 0.7, 0.9])
    order = np.array([4, 0, 5, 2, 1, 3])
    preds = [_tiny(w, h) for h, w in zip(hs[order], wm[order])]
    adaptive = AdaptivePredictor(preds, wm[order], significant_heights=hs[order], nominal_index=1)
    assert adaptive.grid_shape == (2, 3)
    x = adaptive.start_state(np.array([[0.3, -0.2]]), np.log(np.eye(6)[5] + 1e-300))   # all on design 5
    assert adaptive.hs(x)[0] == pytest.approx(hs[order][5])
    assert adaptive.modal_frequency(x)[0] == pytest.approx(wm[order][5])
    # now(): that design's filtered outputs C_out x (here the two states themselves)
    X = x[:, :6 * adaptive.n_design_states].reshape(6, 2)
    np.testing.assert_allclose(adaptive.now(x)[0], X[5], rtol=1e-12)
    assert adaptive.now(np.vstack([x, x])).shape == (2, 2)


def test_mmae_hops_along_both_axes() -> None:
    """Identical designs (equal likelihoods): one step is the hop alone. From all weight on the
    middle of a 3 x 3 grid: (1 - 2e)^2 stays, e (1 - 2e) on each of the 4 neighbours, e^2 on
    each corner; the mass is kept."""
    e = 0.01
    hs, wm = _grid([1.0, 2.0, 3.0], [0.5, 0.7, 0.9])
    p = _tiny(0.7, 1.0)
    adaptive = AdaptivePredictor([p] * 9, wm, significant_heights=hs, hop_probability=e)
    x = adaptive.start_state(np.zeros((1, 2)), np.log(np.eye(9)[4] + 1e-300))
    P = adaptive.probabilities(adaptive.step(x, np.zeros((1, 1))))[0].reshape(3, 3)
    expected = np.array([[e * e, e * (1 - 2 * e), e * e], [e * (1 - 2 * e), (1 - 2 * e) ** 2, e * (1 - 2 * e)],
                         [e * e, e * (1 - 2 * e), e * e]])
    np.testing.assert_allclose(P, expected, rtol=1e-9, atol=1e-290)
    assert P.sum() == pytest.approx(1.0)


def test_two_d_bank_refuses_what_it_cannot_be() -> None:
    hs, wm = _grid([1.0, 2.0], [0.5, 0.7])
    preds = [_tiny(w, h) for h, w in zip(hs, wm)]
    with pytest.raises(ValueError, match="full product grid"):
        AdaptivePredictor(preds[:3] + [preds[0]], wm[[0, 1, 2, 0]], significant_heights=hs[[0, 1, 2, 0]])
    with pytest.raises(ValueError, match="one significant height"):
        AdaptivePredictor(preds, wm, significant_heights=hs, weighting="upcrossing", upcrossing=object())
    with pytest.raises(ValueError, match="significant_heights"):
        AdaptivePredictor(preds, wm, significant_heights=hs[:3])
    one_d = AdaptivePredictor(preds[:2], wm[:2])
    assert one_d.grid_shape == (1, 2) and one_d.significant_heights is None
    with pytest.raises(ValueError, match="significant heights"):
        one_d.hs(one_d.initial_state(1))


def test_noise_scaled_predictor_equals_the_built_one() -> None:
    """KalmanPredictor.with_noise_scale(s): the predictor of s^2 BBt, without its exponentials."""
    rng = np.random.default_rng(3)
    A = -np.eye(4) + 0.5 * rng.standard_normal((4, 4))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.3) * np.eye(4)
    B = rng.standard_normal((4, 1))
    H, C, R = rng.standard_normal((2, 4)), rng.standard_normal((3, 4)), np.diag([0.1, 0.2])
    base = KalmanPredictor(A, B @ B.T, H, R, DT, C, [0.5, 2.0])
    for s in (0.3, 2.7):
        built = KalmanPredictor(A, s**2 * B @ B.T, H, R, DT, C, [0.5, 2.0])
        scaled = base.with_noise_scale(s)
        np.testing.assert_allclose(scaled.filter.K, built.filter.K, rtol=1e-8, atol=1e-12)
        np.testing.assert_allclose(scaled.forecaster.std, built.forecaster.std, rtol=1e-8)
        np.testing.assert_allclose(scaled.forecaster.matrix, built.forecaster.matrix, rtol=1e-12)
        np.testing.assert_allclose(scaled.forecaster.stationary_std, built.forecaster.stationary_std, rtol=1e-8)
    np.testing.assert_array_equal(base.forecaster.std, KalmanPredictor(A, B @ B.T, H, R, DT, C, [0.5, 2.0])
                                  .forecaster.std)   # the original is untouched


# --------------------------------------------------------------------------- the vessels
# dd963-papers: exact up to round-off (its filter's gain is Hs by construction); the cascade's
# products put that at ~1e-12 of the peak (1.2e-12 seen on this machine), so 1e-10.
@pytest.mark.parametrize("vessel, gap", [("dd963-papers", 1e-10), ("dd963", 2e-4), ("s175", 2e-4),
                                         ("semisub", None)])
def test_height_is_a_gain_of_the_vessel_models(vessel: str, gap: float | None) -> None:
    """A sea filter's gain is linear in Hs at a fixed spectral shape: the papers' filter by
    construction, the data vessels' least-squares sea filter and per-sea response fits because
    their residuals are relative to the spectrum (whose scale is Hs^2); their optimiser stops
    within its tolerance (measured <= 1.2e-4 apart over speeds 0-6.4 m/s, headings 90-180 deg).
    The semi-submersible's linearised pontoon drag depends on the wave amplitude: its bank
    builds every height."""
    cfg = MotionConfig(vessel=vessel, speed=0.0 if vessel == "semisub" else 6.4)
    ctx = DesignCache(cfg)
    model = ctx.model((NOMINAL, cfg.speed, cfg.heading))
    small = ctx.model((bank.with_height(NOMINAL, 0.88), cfg.speed, cfg.heading))
    r = 0.88 / NOMINAL.hs
    omega = np.geomspace(0.05, 5.0, 200)
    built = small.frequency_response(omega)
    apart = np.max(np.abs(r * model.frequency_response(omega) - built)) / np.max(np.abs(built))
    if gap is None:
        assert apart > 0.1 and not bank.scales_with_height(model, small, r)
    else:
        assert apart < gap and bank.scales_with_height(model, small, r)


# --------------------------------------------------------------------------- convergence
def _setup(cfg: MotionConfig) -> bank.FilterSetup:
    return bank.FilterSetup("deck-point", cfg.measured, noise=cfg.noise_scale, horizons=cfg.horizons,
                            dt=cfg.dt, outputs=point_names())


def _joint_start(truth: KalmanPredictor, filters: list[KalmanPredictor], R: np.ndarray):
    """Stationary joint law of the truth's state and every filter's estimate on its measurements
    (the start the envs draw): estimate = C x + S z."""
    f = truth.filter
    n, m = f.n_states, f.n_measurements
    sizes = [p.filter.n_states for p in filters]
    size = n + sum(sizes)
    A, B = np.zeros((size, size)), np.zeros((size, n + m))
    A[:n, :n], B[:n, :n] = f.Ad, np.eye(n)
    i = n
    for p, k in zip(filters, sizes):
        A[i:i + k, :n], A[i:i + k, i:i + k] = p.filter.K @ f.H @ f.Ad, p.filter.closed_loop
        B[i:i + k, :n], B[i:i + k, n:] = p.filter.K @ f.H, p.filter.K
        i += k
    S = scipy.linalg.solve_discrete_lyapunov(A, B @ scipy.linalg.block_diag(f.Qd, R) @ B.T)
    S = 0.5 * (S + S.T)
    C = np.linalg.lstsq(S[:n, :n], S[n:, :n].T, rcond=1e-12)[0].T
    w, V = np.linalg.eigh(S[n:, n:] - C @ S[n:, :n].T)
    return C, V * np.sqrt(np.clip(w, 0.0, None)), sizes


def _run(ctx: DesignCache, adaptive: AdaptivePredictor, sea: SeaState, n_envs: int, seconds: float, seed: int):
    """The bank on a StateSpaceTruth of ``sea`` (the envs' model), started from the nominal filter's
    stationary estimate with 90 % on the nominal design; the matched filter alongside."""
    cfg = ctx.config
    setup = _setup(cfg)
    rng = np.random.default_rng(seed)
    model = ctx.model((sea, cfg.speed, cfg.heading))
    matched = setup.predictor(model)
    nominal = setup.predictor(ctx.model((cfg.nominal_sea, cfg.speed, cfg.heading)))
    R = setup.measurement().noise_covariance(cfg.dt)
    truth = StateSpaceTruth(model, cfg.dt, n_envs)
    X = truth.reset(rng)
    C, S, (nn, _) = _joint_start(matched, [nominal, matched], R)
    est = X @ C.T + rng.standard_normal((n_envs, S.shape[1])) @ S.T
    x, xm = adaptive.start_state(est[:, :nn]), est[:, nn:]
    Cq, Cm = model.output_matrix(point_names()), model.output_matrix(cfg.measured)
    LR = np.linalg.cholesky(R)
    rec = {k: [] for k in ("wm", "hs", "truth", "bank", "matched")}
    for _ in range(int(round(seconds / cfg.dt))):
        X = truth.step(rng)
        y = X @ Cm.T + rng.standard_normal((n_envs, len(cfg.measured))) @ LR.T
        x, xm = adaptive.step(x, y), matched.step(xm, y)
        rec["wm"].append(adaptive.modal_frequency(x))
        rec["hs"].append(adaptive.hs(x))
        rec["truth"].append(X @ Cq.T)
        rec["bank"].append(adaptive.forecast(x)[0])
        rec["matched"].append(matched.forecast(xm)[0])
    out = {k: np.array(v) for k, v in rec.items()}
    out["rms"] = np.sqrt(np.diag(Cq @ truth.stationary_covariance @ Cq.T))
    out["exact_matched"] = setup.error_pct(matched, model)
    return out


def _error_pct(out: dict, key: str, horizons, start: int) -> np.ndarray:
    """(H, 4) rms error of the forecasts made from step ``start`` on, % of rms motion."""
    res = []
    for h, T in enumerate(horizons):
        s = int(round(T / DT))
        e = out["truth"][start + s:] - out[key][start:len(out[key]) - s, :, h]
        res.append(100 * np.sqrt(np.mean(e**2, axis=(0, 1))) / out["rms"])
    return np.array(res)


SEAS = {"SS3": SeaState.from_code(3), "SS4": SeaState.from_code(4), "SS6": SeaState.from_code(6),
        "SS7": SeaState.from_code(7), "SS8": SeaState.from_code(8),
        "off-grid": SeaState(2.2, 10.3)}   # between the grid's heights and frequencies


@pytest.fixture(scope="module")
def papers_bank() -> tuple[DesignCache, AdaptivePredictor]:
    ctx = DesignCache(MotionConfig(vessel="dd963-papers", predictor="adaptive"))
    return ctx, ctx.bank(ctx.config.speed, ctx.config.heading)


def test_start_state_gives_the_nominal_design_the_estimate(papers_bank) -> None:
    _, adaptive = papers_bank
    n, G = adaptive.n_design_states, adaptive.n_designs
    x_hat = np.random.default_rng(0).standard_normal((3, n))
    x = adaptive.start_state(x_hat)
    X = x[:, :G * n].reshape(3, G, n)
    np.testing.assert_array_equal(X[:, adaptive.nominal_index], x_hat)
    p = adaptive.probabilities(x)
    np.testing.assert_allclose(p[:, adaptive.nominal_index], 0.9)
    assert adaptive.hs(x)[0] == pytest.approx(NOMINAL.hs, rel=0.05)
    assert adaptive.modal_frequency(x)[0] == pytest.approx(NOMINAL.modal_frequency, rel=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(SEAS))
def test_bank_learns_the_sea_within_20_s(papers_bank, name: str) -> None:
    """dd963-papers, 32 seeds, 20 s of measurements from 90 % on the nominal SS5 design.

    Measured (two sets of 32 seeds): the modal frequency is within 15 % in every seed for
    every sea here (median error 0.3-3 %); the height within 35 % in 66-97 % of the seeds
    (median 4-24 %). Why 35 % and not 25 %: between two of the five height levels (1.94x
    apart) the weights settle on one of them, so the estimate can be sqrt(1.94) - 1 = 39 %
    off; within 25 % holds in only 53-91 % (SS4, SS7, the off-grid sea: about a third of the
    seeds fail). The 0.5-10 s forecasts made from 20 to 40 s are within 0.8-4.4 points of rms
    motion of the matched filter's on the same records (worst over 10 horizons x 4
    quantities). Asserted with margins for one set of 32 seeds.
    """
    ctx, adaptive = papers_bank
    sea = SEAS[name]
    out = _run(ctx, adaptive, sea, 32, 40.0, seed=11)
    k = int(round(20.0 / DT)) - 1
    ew = np.abs(out["wm"][k] / sea.modal_frequency - 1)
    eh = np.abs(out["hs"][k] / sea.hs - 1)
    assert np.mean(ew < 0.15) >= 0.85, np.sort(ew)
    assert np.median(ew) < 0.08
    assert np.mean(eh < 0.35) >= 0.55, np.sort(eh)
    assert np.median(eh) < 0.3
    horizons = ctx.config.horizons
    excess = _error_pct(out, "bank", horizons, k + 1) - _error_pct(out, "matched", horizons, k + 1)
    assert np.max(excess) < 6.0, excess
    # the matched filter's Monte Carlo error is its theory's: the comparison is fair
    np.testing.assert_allclose(_error_pct(out, "matched", horizons, k + 1), out["exact_matched"], rtol=0.2)


@pytest.mark.slow
def test_default_vessel_bank_builds_learns_and_costs() -> None:
    """The default vessel ("dd963", BEM data): the bank builds (time printed), learns sea state 7
    and the off-grid sea, and its cost per step (step + forecast) at N = 1 and 256 envs is
    printed beside the matched filter's (the numbers in predictors.adaptive's docstring).

    Measured after 20 s (two sets of 32 seeds): SS7 modal frequency within 15 % in all seeds,
    height within 35 % in 72-78 %, forecasts from 20 to 40 s within 1.3-1.9 points of the
    matched filter's; the off-grid sea (2.2 m, 10.3 s), the hardest here: 75-78 %, 75-84 %,
    5.2-7.5 points (its modal frequency is 6-8 % off at 20 s in the median, 4 % at 40 s).
    """
    ctx = DesignCache(MotionConfig(vessel="dd963", predictor="adaptive"))
    cfg = ctx.config
    t = time.perf_counter()
    adaptive = ctx.bank(cfg.speed, cfg.heading)
    print(f"\ndd963 bank: G = {adaptive.n_designs} designs of n = {adaptive.n_design_states} states, "
          f"built in {time.perf_counter() - t:.1f} s")
    assert adaptive.grid_shape == (bank.HS_LEVELS, bank.FREQUENCY_LEVELS)
    setup = _setup(cfg)
    matched = setup.predictor(ctx.model((cfg.nominal_sea, cfg.speed, cfg.heading)))
    for n_envs in (1, 256):
        y = np.random.default_rng(0).standard_normal((n_envs, len(cfg.measured))) * 0.1
        xb, xk = adaptive.start_state(np.zeros((n_envs, matched.filter.n_states))), matched.initial_state(n_envs)
        costs = []
        for step, x, reps in ((adaptive, xb, 5 if n_envs > 1 else 50), (matched, xk, 50 if n_envs > 1 else 500)):
            step.forecast(step.step(x, y))
            best = math.inf
            for _ in range(3):
                t = time.perf_counter()
                for _ in range(reps):
                    x = step.step(x, y)
                    step.forecast(x)
                best = min(best, (time.perf_counter() - t) / reps)
            costs.append(best)
        print(f"N = {n_envs}: bank {1e3 * costs[0]:.3f} ms, matched filter {1e3 * costs[1]:.4f} ms a step")
    for name in ("SS7", "off-grid"):
        sea = SEAS[name]
        out = _run(ctx, adaptive, sea, 32, 40.0, seed=11)
        k = int(round(20.0 / DT)) - 1
        ew = np.abs(out["wm"][k] / sea.modal_frequency - 1)
        eh = np.abs(out["hs"][k] / sea.hs - 1)
        assert np.mean(ew < 0.15) >= 0.6, (name, np.sort(ew))
        assert np.mean(eh < 0.35) >= 0.5, (name, np.sort(eh))
        excess = _error_pct(out, "bank", cfg.horizons, k + 1) - _error_pct(out, "matched", cfg.horizons, k + 1)
        assert np.max(excess) < 10.0, (name, excess)
