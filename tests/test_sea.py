"""Tests for the sea layer: spectra, sea states, encounter frequency, shaping filters."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from ship_env.sea import (
    FitReport,
    SEA_STATE_TABLE,
    SeaState,
    bretschneider,
    double_peaked,
    encounter_frequency,
    encounter_peak_frequency,
    encounter_spectrum,
    energy_beyond_turning_point,
    fit_sea_filter,
    is_many_to_one,
    jonswap,
    model_spectrum,
    papers_design,
    papers_sea_filter,
    report_fit,
    sea_filter,
    turning_point,
)
from ship_env.sea.encounter import encounter_frequency_band
from ship_env.sea.factorization import sum_of_papers_filters
from ship_env.statespace import LinearModel


def _m0(spectrum, peaks) -> float:
    """Variance of a spectrum callable by adaptive quadrature, split at its peaks (m^2)."""
    f = lambda w: float(spectrum(w))  # noqa: E731
    edges = [0.0] + sorted(p * k for p in peaks for k in (0.5, 1.0, 2.0)) + [20.0 * max(peaks)]
    total = sum(scipy.integrate.quad(f, a, b, limit=200)[0] for a, b in zip(edges[:-1], edges[1:]))
    return total + scipy.integrate.quad(f, edges[-1], np.inf, limit=200)[0]


# ------------------------------------------------------------------ spectra
@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 7.0])
def test_jonswap_hs(gamma: float) -> None:
    wm = 2 * math.pi / 9.0
    m0 = _m0(lambda w: jonswap(w, 3.0, 9.0, gamma), [wm])
    assert 4 * math.sqrt(m0) == pytest.approx(3.0, rel=1e-6)


def test_bretschneider_hs_and_papers_form() -> None:
    hs, wm = 3.048, 0.72
    w = np.array([0.4, 0.72, 1.3])
    expected = 5 / 16 * hs**2 * wm**4 / w**5 * np.exp(-1.25 * (wm / w) ** 4)
    np.testing.assert_allclose(bretschneider(w, hs, 2 * math.pi / wm), expected, rtol=1e-12)
    assert 4 * math.sqrt(_m0(lambda x: bretschneider(x, hs, 2 * math.pi / wm), [wm])) == pytest.approx(hs, rel=1e-8)


def test_double_peaked_hs() -> None:
    spec = lambda w: double_peaked(w, 2.0, 7.0, 1.5, 14.0)  # noqa: E731
    m0 = _m0(spec, [2 * math.pi / 7.0, 2 * math.pi / 14.0])
    assert 4 * math.sqrt(m0) == pytest.approx(math.hypot(2.0, 1.5), rel=1e-6)


@pytest.mark.parametrize("shape", ["bretschneider", "jonswap"])
def test_peak_at_modal_frequency(shape: str) -> None:
    sea = SeaState(2.5, 10.0, shape=shape)
    w = np.linspace(0.3, 1.5, 120001)
    assert w[np.argmax(sea.spectrum(w))] == pytest.approx(sea.modal_frequency, abs=2e-5)


def test_zero_and_negative_frequencies() -> None:
    sea = SeaState(3.0, 9.0, shape="jonswap", swell_hs=1.0, swell_peak_period=15.0)
    np.testing.assert_array_equal(sea.spectrum(np.array([-1.0, 0.0])), [0.0, 0.0])
    assert sea.spectrum(np.array([[0.5, 0.7]])).shape == (1, 2)


# --------------------------------------------------------------- sea state
def test_sea_state_properties() -> None:
    sea = SeaState(3.0, 9.0, swell_hs=2.0, swell_peak_period=16.0)
    assert sea.modal_frequency == pytest.approx(2 * math.pi / 9.0)
    assert sea.swell_modal_frequency == pytest.approx(2 * math.pi / 16.0)
    assert sea.total_hs == pytest.approx(math.hypot(3.0, 2.0))
    assert 4 * math.sqrt(_m0(sea.spectrum, sea.modal_frequencies)) == pytest.approx(sea.total_hs, rel=1e-6)
    assert len(sea.components()) == 2


def test_presets() -> None:
    assert sorted(SEA_STATE_TABLE) == list(range(10))
    papers = SeaState.from_code(5)
    assert papers.hs == pytest.approx(3.048)
    assert papers.modal_frequency == pytest.approx(0.72)
    assert papers.peak_period == pytest.approx(8.727, abs=1e-3)
    assert SeaState.papers() == papers
    assert SeaState.from_code(0).is_calm
    heights = [SeaState.from_code(c).hs for c in range(10)]
    assert heights == sorted(heights)
    assert SeaState.from_code(6, shape="jonswap").shape == "jonswap"


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(hs=-1.0, peak_period=9.0), "hs"),
        (dict(hs=25.0, peak_period=9.0), "hs"),
        (dict(hs=float("nan"), peak_period=9.0), "hs"),
        (dict(hs=3.0, peak_period=1.0), "peak_period"),
        (dict(hs=3.0, peak_period=30.0), "peak_period"),
        (dict(hs=3.0, peak_period=9.0, shape="pm"), "shape"),
        (dict(hs=3.0, peak_period=9.0, gamma=0.5), "gamma"),
        (dict(hs=3.0, peak_period=9.0, swell_hs=1.0), "swell_peak_period"),
        (dict(hs=3.0, peak_period=9.0, swell_hs=0.0, swell_peak_period=15.0), "swell_hs"),
        (dict(hs=3.0, peak_period=9.0, swell_hs=1.0, swell_peak_period=40.0), "swell_peak_period"),
    ],
)
def test_bad_sea_state(kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        SeaState(**kwargs)


@pytest.mark.parametrize("code", [-1, 10, 2.5, True])
def test_bad_code(code) -> None:
    # Named as users know it (the env's sea_state keyword, the CLI's --sea-state), not 'code'.
    with pytest.raises(ValueError, match=r"^sea_state = .* valid sea states: integers 1\.\.9"):
        SeaState.from_code(code)


def test_non_numeric_rejected() -> None:
    with pytest.raises(TypeError, match="hs"):
        SeaState("3", 9.0)


# --------------------------------------------------------------- encounter
def test_encounter_frequency_conventions() -> None:
    w = np.array([0.5, 1.0])
    np.testing.assert_allclose(encounter_frequency(w, 5.0, 180.0), w + w**2 * 5.0 / 9.80665)
    np.testing.assert_allclose(encounter_frequency(w, 5.0, 0.0), w - w**2 * 5.0 / 9.80665)
    np.testing.assert_allclose(encounter_frequency(w, 5.0, 90.0), w)
    np.testing.assert_allclose(encounter_frequency(w, 0.0, 0.0), w)


def _encounter_m0(sea: SeaState, speed: float, heading: float) -> float:
    """int_0^inf S_e(we) dwe, integrating in we itself (not in w).

    Below a following sea's fold we_max the spike ~ 1/sqrt(we_max - we) is removed by
    substituting we = we_max (1 - t^2); above it S_e is smooth.
    """
    se = lambda v: float(encounter_spectrum(np.array([v]), sea, speed, heading)[0])  # noqa: E731
    peak = encounter_peak_frequency(sea, speed, heading)
    tp = turning_point(speed, heading)
    if tp is None:
        pts = sorted({peak * k for k in (0.25, 0.5, 0.8, 1.0, 1.25, 2.0, 4.0)})
        inner = scipy.integrate.quad(se, 0.0, pts[-1], points=pts[:-1], limit=400)[0]
        return inner + scipy.integrate.quad(se, pts[-1], np.inf, limit=400)[0]
    we_max = tp[1]
    below = scipy.integrate.quad(
        lambda t: se(we_max * (1 - t * t)) * 2 * we_max * t, 0.0, 1.0, limit=400, epsabs=1e-12
    )[0]
    above = scipy.integrate.quad(se, we_max, 4 * we_max, limit=400)[0]
    return below + above + scipy.integrate.quad(se, 4 * we_max, np.inf, limit=400)[0]


@pytest.mark.parametrize(
    "sea, speed, heading, many",
    [
        (SeaState.papers(), 6.4, 180.0, False),  # head seas, heave-pitch case of the papers
        (SeaState.papers(), 4.7, 135.0, False),  # bow seas, sway-roll-yaw case
        (SeaState.papers(), 5.0, 90.0, False),  # beam seas
        (SeaState.papers(), 1.5, 0.0, False),  # slow following: one-to-one in practice
        (SeaState.papers(), 5.0, 0.0, True),  # following, ~30 % of m0 beyond the fold
        (SeaState.papers(), 10.0, 0.0, True),  # nearly all energy overtaken
        (SeaState(2.0, 7.0, "jonswap", swell_hs=1.5, swell_peak_period=14.0), 6.0, 45.0, True),
    ],
)
def test_encounter_spectrum_conserves_m0(sea: SeaState, speed: float, heading: float, many: bool) -> None:
    assert is_many_to_one(sea, speed, heading) is many
    assert _encounter_m0(sea, speed, heading) == pytest.approx(sea.m0, rel=1e-5)


def test_zero_speed_encounter_is_sea_spectrum() -> None:
    sea = SeaState(3.0, 9.0, "jonswap", swell_hs=1.0, swell_peak_period=15.0)
    w = np.linspace(-0.5, 3.0, 301)
    for heading in (0.0, 45.0, 180.0):
        np.testing.assert_allclose(encounter_spectrum(w, sea, 0.0, heading), sea.spectrum(w), rtol=1e-14)
    np.testing.assert_allclose(encounter_spectrum(w, sea, 7.0, 90.0), sea.spectrum(w), rtol=1e-14)


def test_following_sea_branches_sum() -> None:
    """A value below we_max collects the three wave frequencies that map onto it."""
    sea, speed = SeaState.papers(), 5.0
    a = speed / 9.80665
    v = 0.3
    roots = [w for w in np.roots([a, -1.0, v]).real] + [max(np.roots([a, -1.0, -v]).real)]
    expected = sum(float(sea.spectrum(w)) / abs(1 - 2 * a * w) for w in roots)
    assert float(encounter_spectrum(np.array([v]), sea, speed, 0.0)[0]) == pytest.approx(expected, rel=1e-12)


def test_many_to_one_tolerance_and_turning_point() -> None:
    sea = SeaState.papers()
    assert turning_point(6.4, 180.0) is None
    w_star, we_max = turning_point(2.0, 0.0)
    assert w_star == pytest.approx(9.80665 / 4.0) and we_max == pytest.approx(w_star / 2)
    frac = energy_beyond_turning_point(sea, 2.0, 0.0)
    assert 0.001 < frac < 0.02
    assert is_many_to_one(sea, 2.0, 0.0, energy_tol=frac / 2)
    assert not is_many_to_one(sea, 2.0, 0.0, energy_tol=frac * 2)
    assert not is_many_to_one(SeaState.from_code(0), 5.0, 0.0)


def test_head_sea_peak_moves_up() -> None:
    sea = SeaState.papers()
    assert encounter_peak_frequency(sea, 0.0, 180.0) == pytest.approx(0.72, rel=1e-6)
    assert encounter_peak_frequency(sea, 6.4, 180.0) > 0.72 * 1.3


@pytest.mark.parametrize("speed, heading, name", [(-1.0, 180.0, "speed"), (50.0, 0.0, "speed"),
                                                  (5.0, float("inf"), "heading")])
def test_bad_speed_heading(speed: float, heading: float, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        encounter_spectrum(np.array([1.0]), SeaState.papers(), speed, heading)


# ----------------------------------------------------------- shaping filters
def _zeros(model: LinearModel) -> np.ndarray:
    """Finite transmission zeros of a SISO model: generalised eigenvalues of the system pencil."""
    n = model.n_states
    M = np.block([[model.A, model.B[:, :1]], [model.C[:1], model.D[:1, :1]]])
    N = scipy.linalg.block_diag(np.eye(n), 0.0)
    vals = scipy.linalg.eigvals(M, N)
    return vals[np.isfinite(vals)]


def _assert_stable_minimum_phase(model: LinearModel) -> None:
    scale = float(np.max(np.abs(model.poles())))
    assert model.is_stable()
    zeros = _zeros(model)
    # s^2 (or s) zeros at the origin are allowed; everything else in the closed left half-plane
    assert np.all(zeros.real <= 1e-7 * scale), zeros


def _encounter_grid(sea: SeaState, speed: float, heading: float, n: int = 20000) -> np.ndarray:
    lo, hi = encounter_frequency_band(sea, speed, heading)
    return np.linspace(0.2 * lo, 2.0 * hi, n)


def _variance(model: LinearModel) -> float:
    return float(model.output_std(["wave_elevation"])[0] ** 2)


PAPERS_CASES = [
    (SeaState.papers(), 6.4, 180.0),  # 21 ft/s head seas (heave-pitch model)
    (SeaState.papers(), 4.7, 135.0),  # 15.5 ft/s, 45 deg off the bow (sway-roll-yaw model)
    (SeaState.papers(), 5.0, 90.0),
    (SeaState.papers(), 0.0, 0.0),
    (SeaState.papers(), 1.5, 0.0),  # slow following: one-to-one in practice
    (SeaState(4.0, 11.0, "jonswap"), 8.0, 160.0),
]


@pytest.mark.parametrize("sea, speed, heading", PAPERS_CASES)
def test_papers_filter_variance_peak_and_names(sea: SeaState, speed: float, heading: float) -> None:
    model = papers_sea_filter(sea, speed, heading)
    assert model.state_names == tuple(f"sea_{i}" for i in range(6))
    assert model.input_names == ("sea_noise",) and model.output_names == ("wave_elevation",)
    assert _variance(model) == pytest.approx(sea.m0, rel=1e-9)
    _assert_stable_minimum_phase(model)
    # 0.707-damped triple pole at w0 = 2^(1/4) * peak
    peak = encounter_peak_frequency(sea, speed, heading)
    np.testing.assert_allclose(np.abs(model.poles()), 2**0.25 * peak, rtol=1e-4)
    np.testing.assert_allclose(-model.poles().real / np.abs(model.poles()), 1 / math.sqrt(2), rtol=1e-4)
    grid = _encounter_grid(sea, speed, heading)
    report = report_fit(model, grid, encounter_spectrum(grid, sea, speed, heading))
    assert isinstance(report, FitReport)
    assert abs(report.hs_error) < 0.005
    assert abs(report.peak_error) < 0.01
    assert report.peak_frequency_fit == pytest.approx(peak, rel=1e-6)


def test_papers_filter_closed_form() -> None:
    sea, speed, heading = SeaState.papers(), 6.4, 180.0
    model = papers_sea_filter(sea, speed, heading)
    w0 = 2**0.25 * encounter_peak_frequency(sea, speed, heading)
    k2 = sea.m0 * w0**7 * 128 / (3 * math.sqrt(2))
    w = np.linspace(0.05, 6.0, 500)
    np.testing.assert_allclose(model_spectrum(model, w), k2 * w**4 / (w0**4 + w**4) ** 3 / math.pi, rtol=1e-10)


def test_papers_filter_double_peak() -> None:
    sea = SeaState(2.0, 7.0, swell_hs=1.5, swell_peak_period=14.0)
    speed, heading = 6.4, 180.0
    both = papers_sea_filter(sea, speed, heading)
    assert both.n_states == 12 and both.state_names[-1] == "sea_11"
    assert _variance(both) == pytest.approx(sea.m0, rel=1e-9)
    _assert_stable_minimum_phase(both)
    # the 12-state factor has exactly the summed spectrum of the two 6-state papers' filters
    designs = [papers_design(0.6, 0.14), papers_design(1.4, 0.25)]
    w = np.linspace(0.05, 5.0, 800)
    parts = sum(k * k * w**4 / (w0**4 + w**4) ** 3 / math.pi for w0, k in designs)
    np.testing.assert_allclose(model_spectrum(sum_of_papers_filters(designs), w), parts, rtol=1e-9)
    single = papers_sea_filter(sea, speed, heading, single_peak=True)
    assert single.n_states == 6
    assert _variance(single) == pytest.approx(sea.m0, rel=1e-9)
    grid = _encounter_grid(sea, speed, heading)
    target = encounter_spectrum(grid, sea, speed, heading)
    two, one = report_fit(both, grid, target), report_fit(single, grid, target)
    assert abs(two.hs_error) < 0.005 and abs(two.peak_error) < 0.01
    assert two.spectrum_error < one.spectrum_error  # modelling the swell peak matters


def test_papers_filter_refuses_folded_following_sea() -> None:
    with pytest.raises(ValueError, match=r"speed = 5\.0 m/s.*heading = 0\.0 deg.*fit_sea_filter"):
        papers_sea_filter(SeaState.papers(), 5.0, 0.0)


def test_filters_refuse_calm_sea() -> None:
    with pytest.raises(ValueError, match="calm"):
        papers_sea_filter(SeaState.from_code(0), 6.4, 180.0)


FIT_SEAS = {
    "bretschneider": SeaState.papers(),
    "jonswap": SeaState(3.0, 9.0, "jonswap", gamma=3.3),
    "double_peaked": SeaState(2.0, 7.0, swell_hs=1.5, swell_peak_period=14.0),
}


@pytest.mark.parametrize("order", [4, 6, 8])
@pytest.mark.parametrize("name", list(FIT_SEAS))
def test_least_squares_fit(name: str, order: int) -> None:
    sea, speed, heading = FIT_SEAS[name], 6.4, 180.0
    grid = _encounter_grid(sea, speed, heading, n=4000)
    target = encounter_spectrum(grid, sea, speed, heading)
    model = fit_sea_filter(grid, target, order)
    assert model.n_states == order
    assert model.state_names[0] == "sea_0" and model.input_names == ("sea_noise",)
    assert model.output_names == ("wave_elevation",)
    _assert_stable_minimum_phase(model)
    report = report_fit(model, grid, target, target_m0=sea.m0)
    assert abs(report.hs_error) < 0.03, report
    assert abs(report.peak_error) < 0.03, report


def test_fit_sea_frame_and_improves_with_order() -> None:
    sea = FIT_SEAS["jonswap"]
    w = np.linspace(0.05, 6.0, 3000)
    errors = [report_fit(fit_sea_filter(w, sea.spectrum(w), n), w, sea.spectrum(w)).spectrum_error
              for n in (2, 4, 8)]
    assert errors[0] > errors[1] > errors[2]


def test_fit_following_sea_that_papers_refuse() -> None:
    """The folded encounter spectrum of a fast following sea can still be fitted."""
    sea, speed, heading = SeaState.papers(), 5.0, 0.0
    assert is_many_to_one(sea, speed, heading)
    w_star, we_max = turning_point(speed, heading)
    grid = np.linspace(0.01, 3.0, 6001)
    grid = grid[np.abs(grid / we_max - 1) > 1e-3]  # the fold is an integrable +inf
    target = encounter_spectrum(grid, sea, speed, heading)
    # the grid's trapezoid misses part of the spike's (integrable) mass: pass the true m0
    assert scipy.integrate.trapezoid(target, grid) < 0.97 * sea.m0
    model = fit_sea_filter(grid, target, 6, target_m0=sea.m0)
    _assert_stable_minimum_phase(model)
    assert _variance(model) == pytest.approx(sea.m0, rel=0.03)


@pytest.mark.parametrize("order", [0, 3, 18, 4.0, True])
def test_fit_bad_order(order) -> None:
    w = np.linspace(0.1, 3, 100)
    with pytest.raises(ValueError, match="order"):
        fit_sea_filter(w, bretschneider(w, 3.0, 9.0), order)


def test_fit_bad_grid() -> None:
    w = np.linspace(0.1, 3, 100)
    with pytest.raises(ValueError, match="omega"):
        fit_sea_filter(w[::-1], bretschneider(w, 3.0, 9.0), 4)
    with pytest.raises(ValueError, match="spectrum"):
        fit_sea_filter(w, np.full(100, np.inf), 4)
    with pytest.raises(ValueError, match="spectrum"):
        fit_sea_filter(w, np.zeros(100), 4)


def test_sea_filter_chooses_papers_or_fit() -> None:
    sea = SeaState.papers()
    head = sea_filter(sea, 6.4, 180.0)
    np.testing.assert_allclose(head.A, papers_sea_filter(sea, 6.4, 180.0).A)
    following = sea_filter(sea, 5.0, 0.0)
    assert following.n_states == 6 and following.output_names == ("wave_elevation",)
    _assert_stable_minimum_phase(following)
    assert _variance(following) == pytest.approx(sea.m0, rel=0.03)
    assert sea_filter(sea, 6.4, 180.0, order=4).n_states == 4
    with pytest.raises(ValueError, match="calm"):
        sea_filter(SeaState.from_code(0), 6.4, 180.0)
