"""Rational shaping filters for the sea: the papers' 0.707-damped cascade and a general fit.

A shaping filter H(s) driven by unit-intensity white noise ``sea_noise`` outputs a
wave elevation ``wave_elevation`` whose one-sided spectrum is |H(i w)|^2 / pi
(project convention, see ship_env.statespace). Every filter here is realised as a
cascade of second-order sections in a scaled companion form (states x1 = w_n^2/den u
and x2 = x1'/w_n, so every matrix entry is O(w_n)); states are ``sea_0``, ``sea_1``, ...

The papers' filter (Triantafyllou & Bodson 1982, eqs. 21-25; Triantafyllou & Athans
1981, eq. 20) is

    H(s) = K s^2 / (s^2 + 2 zeta w0 s + w0^2)^3,   zeta = 0.707.

We take zeta = 1/sqrt(2) exactly (0.707 is its rounding): then
|s^2 + sqrt(2) w0 s + w0^2|^2 = w0^4 + w^4 at s = i w, so

    |H|^2 = K^2 w^4 / (w0^4 + w^4)^3,  peaking at w = w0 / 2^(1/4),
    variance = (1/pi) int_0^inf |H|^2 dw = K^2 w0^-7 * 3 sqrt(2) / 128

(substitute w = w0 x: int_0^inf x^4 / (1 + x^4)^3 dx = B(5/4, 7/4) / 4 = 3 pi sqrt(2) / 128).
The papers fit w0 and K so the filter's peak sits on the spectrum's peak and its
variance gives the sea's Hs; here the peak is that of the *encounter* spectrum,
found numerically.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.integrate
import scipy.optimize

from ship_env.statespace import LinearModel
from ship_env.sea.encounter import (
    encounter_coefficient,
    encounter_frequency_band,
    encounter_peak_frequency,
    encounter_spectrum,
    energy_beyond_turning_point,
    is_many_to_one,
    turning_point,
)
from ship_env.sea.state import SeaState

ZETA = 1.0 / math.sqrt(2.0)  # papers: 0.707
INPUT_NAME = "sea_noise"
OUTPUT_NAME = "wave_elevation"
# variance of s^2 / (s^2 + sqrt(2) w0 s + w0^2)^3 for w0 = 1, unit white noise (see docstring)
_PAPERS_UNIT_VARIANCE = 3.0 * math.sqrt(2.0) / 128.0
_PAPERS_PEAK_RATIO = 2.0 ** -0.25  # |H|^2 peak / w0

Quadratic = tuple[float, float, float]  # (c2, c1, c0): c2 s^2 + c1 s + c0


# ---------------------------------------------------------------- realisation
def _section(num: Quadratic, den: Quadratic) -> tuple[LinearModel, float]:
    """One section num(s)/den(s) (den monic, Hurwitz), scaled to unit gain at w_n = sqrt(den0).

    Returns the 2-state model of num/(c den) and the factor c taken out.
    """
    b2, b1, b0 = (float(c) for c in num)
    _, a1, a0 = (float(c) for c in den)
    wn = math.sqrt(a0)
    c = abs(np.polyval(num, 1j * wn) / np.polyval(den, 1j * wn))
    b2, b1, b0 = b2 / c, b1 / c, b0 / c
    A = np.array([[0.0, wn], [-wn, -a1]])
    B = np.array([[0.0], [wn]])
    # y = b2 u + (b1 - b2 a1) s/den u + (b0 - b2 a0) 1/den u, with 1/den u = x1 / wn^2, s/den u = x2 / wn
    C = np.array([[(b0 - b2 * a0) / wn**2, (b1 - b2 * a1) / wn]])
    return LinearModel(A, B, C, np.array([[b2]])), float(c)


def _cascade(numerators: Sequence[Quadratic], denominators: Sequence[Quadratic], gain: float) -> LinearModel:
    """gain * prod_i num_i / den_i as a cascade of sections, first section driven by the noise.

    The product of the sections' scale factors and ``gain`` is applied at the output, so the
    internal states stay O(1) whatever the sea's height.
    """
    model: LinearModel | None = None
    total = float(gain)
    for num, den in zip(numerators, denominators, strict=True):
        sec, c = _section(num, den)
        total *= c
        model = sec if model is None else model.series(sec, keep_outputs=False)
    assert model is not None
    n = model.n_states
    return LinearModel(
        model.A, model.B, total * model.C, total * model.D,
        state_names=tuple(f"sea_{i}" for i in range(n)),
        input_names=(INPUT_NAME,),
        output_names=(OUTPUT_NAME,),
    )


def _quadratics_from_roots(roots: np.ndarray, tol: float = 1e-9) -> list[Quadratic]:
    """Monic real quadratics whose roots are ``roots`` (closed under conjugation, even count)."""
    roots = np.asarray(roots, dtype=complex)
    scale = max(float(np.max(np.abs(roots))), 1.0) if roots.size else 1.0
    upper = sorted((r for r in roots if r.imag > tol * scale), key=lambda r: abs(r))
    real = sorted(r.real for r in roots if abs(r.imag) <= tol * scale)
    if len(real) % 2:
        raise ValueError("an odd number of real roots cannot be paired into real quadratics")
    quads: list[Quadratic] = [(1.0, -2.0 * r.real, abs(r) ** 2) for r in upper]
    quads += [(1.0, -(p + q), p * q) for p, q in zip(real[::2], real[1::2])]
    return quads


def _papers_quadratic(w0: float) -> Quadratic:
    return (1.0, 2.0 * ZETA * w0, w0 * w0)


# ------------------------------------------------------------- papers' filter
def _check_sea(sea: SeaState) -> None:
    if not isinstance(sea, SeaState):
        raise TypeError(f"sea must be a SeaState, got {type(sea).__name__}")
    if sea.is_calm:
        raise ValueError(
            "sea is calm (hs = 0): there is no wave elevation to shape; use a sea-state code >= 1 "
            "or skip the sea filter"
        )


def papers_design(peak_frequency: float, m0: float) -> tuple[float, float]:
    """(w0, K) of the papers' filter whose |H|^2 peaks at ``peak_frequency`` (rad/s) with variance m0 (m^2)."""
    w0 = peak_frequency / _PAPERS_PEAK_RATIO
    gain = math.sqrt(m0 * w0**7 / _PAPERS_UNIT_VARIANCE)
    return w0, gain


def papers_sea_filter(sea: SeaState, speed: float, heading: float, single_peak: bool = False) -> LinearModel:
    """The papers' six-state sea filter in the encounter frame, as a LinearModel.

    H(s) = K s^2 / (s^2 + 2 (0.707) w0 s + w0^2)^3, input ``sea_noise`` (unit white
    noise), output ``wave_elevation`` (m), states ``sea_0..sea_5``. w0 puts the peak of
    |H|^2 on the encounter spectrum's peak; K makes the output variance the sea's m0.

    A sea with swell gets one such filter per component (peak on that component's
    encounter peak, variance its m0), and their spectra are summed exactly: the sum
    |H1|^2 + |H2|^2 is spectrally factorised into one 12-state minimum-phase filter
    driven by the single noise input. ``single_peak=True`` instead fits one six-state
    filter to the whole sea (highest peak, total m0), as in the papers' sensitivity study.

    Parameters
    ----------
    sea
        the sea state.
    speed
        ship speed, m/s.
    heading
        wave heading, deg (180 head seas).

    Raises
    ------
    ValueError
        calm sea, or an encounter map that is many-to-one (following seas
        with energy beyond the turning point) -- use :func:`fit_sea_filter` there.
    """
    _check_sea(sea)
    if is_many_to_one(sea, speed, heading):
        frac = energy_beyond_turning_point(sea, speed, heading)
        raise ValueError(
            f"papers_sea_filter needs a one-to-one encounter map, but at speed = {speed} m/s and "
            f"heading = {heading} deg {100 * frac:.1f} % of the sea's variance lies beyond the turning "
            f"point w* = g / (2 U cos) = {1 / (2 * encounter_coefficient(speed, heading)):.3f} rad/s, "
            "so the encounter spectrum folds; use head, bow or beam seas or a lower speed, or fit "
            "the encounter spectrum with fit_sea_filter(...)"
        )
    if single_peak or not sea.has_swell:
        w0, gain = papers_design(encounter_peak_frequency(sea, speed, heading), sea.m0)
        den = _papers_quadratic(w0)
        return _cascade([(0, 1, 0), (0, 1, 0), (0, 0, 1)], [den] * 3, gain)
    return sum_of_papers_filters(_place_two_peaks(sea, speed, heading))


def _local_peak(f, guess: float, window: float = 0.3) -> float | None:
    """Local maximum of the scalar function f within guess * [1 - window, 1 + window], or None."""
    lo, hi = guess * (1 - window), guess * (1 + window)
    res = scipy.optimize.minimize_scalar(lambda x: -f(x), bounds=(lo, hi), method="bounded",
                                         options={"xatol": 1e-10 * guess})
    inside = lo * 1.001 < res.x < hi * 0.999  # a maximiser on the edge is no local peak
    return float(res.x) if inside else None


def _place_two_peaks(sea: SeaState, speed: float, heading: float) -> list[tuple[float, float]]:
    """(w0, K) per component so the *summed* filter spectrum peaks where the sea's does.

    Each component's tail shifts the other's peak in the sum (by ~3 % for a swell under
    a wind sea), so the placements are corrected by a few fixed-point steps until the
    local maxima of sum |H_i|^2 sit on the local maxima of the total encounter spectrum.
    Variances are unaffected (each K_i keeps its component's m0).
    """
    parts = sea.components()
    own = [encounter_peak_frequency(p, speed, heading) for p in parts]
    total = lambda x: float(encounter_spectrum(np.array([x]), sea, speed, heading)[0])  # noqa: E731
    targets = [_local_peak(total, p) or p for p in own]
    placed = list(targets)
    for _ in range(20):
        designs = [papers_design(p, c.m0) for p, c in zip(placed, parts)]
        summed = lambda x: sum(k * k * x**4 / (w0**4 + x**4) ** 3 for w0, k in designs)  # noqa: E731
        found = [_local_peak(summed, t) for t in targets]
        if any(f is None for f in found):
            break  # the peaks merge in the filter: keep the last placement
        step = [t / f for t, f in zip(targets, found)]
        placed = [p * r for p, r in zip(placed, step)]
        if max(abs(r - 1) for r in step) < 1e-9:
            break
    return [papers_design(p, c.m0) for p, c in zip(placed, parts)]


def sum_of_papers_filters(designs: Sequence[tuple[float, float]]) -> LinearModel:
    """One filter whose spectrum is the sum of two papers' filters' spectra (12 states).

    With u = w^2, |H_i|^2 = K_i^2 u^2 / (w_i^4 + u^2)^3, so the sum is u^2 P(u) / prod_i (w_i^4 + u^2)^3
    with P(u) = K_1^2 (w_2^4 + u^2)^3 + K_2^2 (w_1^4 + u^2)^3 > 0 for real u. Each root u_k of
    P gives the left-half-plane zero s_k = -sqrt(-u_k) (principal root, Re > 0, negated),
    and H = sqrt(K_1^2 + K_2^2) s^2 prod (s - s_k) / prod_i den_i^3 has exactly that spectrum.
    """
    (w1, k1), (w2, k2) = designs
    r = math.sqrt(w1 * w2)  # work in u / r^2 so the polynomial's coefficients are O(1)
    cube = lambda wq: np.polynomial.polynomial.polypow([(wq / r) ** 4, 0.0, 1.0], 3)  # noqa: E731
    p = (k1 / r**6) ** 2 * cube(w2) + (k2 / r**6) ** 2 * cube(w1)  # K scaled consistently below
    u_roots = np.polynomial.polynomial.polyroots(p)
    s_roots = -np.sqrt(-u_roots.astype(complex)) * r
    # -sqrt(z) with the principal branch has Re <= 0; P > 0 on the real axis keeps it off the axis.
    zero_quads = _quadratics_from_roots(s_roots)
    gain = math.hypot(k1, k2)
    dens = [_papers_quadratic(min(w1, w2))] * 3 + [_papers_quadratic(max(w1, w2))] * 3
    nums = [(0, 1, 0), (0, 1, 0), *zero_quads, (0, 0, 1)]
    return _cascade(nums, dens, gain)


# ------------------------------------------------------------------ reporting
def transfer(model: LinearModel, omega: np.ndarray, output: str = OUTPUT_NAME) -> np.ndarray:
    """Complex response of ``output`` to the (first) noise input at s = i omega, shape omega.shape.

    Solves (i w I - A) x = B per frequency instead of diagonalising A: the papers'
    filter has a triple pole, where eigenvector-based evaluation loses accuracy.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    row = model.output_index(output)
    n = model.n_states
    lhs = 1j * w.reshape(-1, 1, 1) * np.eye(n) - model.A
    x = np.linalg.solve(lhs, np.broadcast_to(model.B[:, :1], (w.size, n, 1)))
    return ((model.C[row] @ x)[..., 0] + model.D[row, 0]).reshape(np.shape(omega))


def model_spectrum(model: LinearModel, omega: np.ndarray, output: str = OUTPUT_NAME) -> np.ndarray:
    """One-sided output spectrum |H(i w)|^2 / pi of a unit-white-noise-driven model, m^2 s/rad."""
    return np.abs(transfer(model, omega, output)) ** 2 / math.pi


@dataclass(frozen=True)
class FitReport:
    """How well a filter's output spectrum matches a target spectrum.

    Attributes
    ----------
    hs_target, hs_fit
        4 sqrt(m0) of the target (over the grid, or as given) and of the
        filter (exact stationary variance), m.
    peak_frequency_target, peak_frequency_fit
        frequency of the highest peak, rad/s.
    hs_error, peak_error
        relative errors fit / target - 1 (signed).
    spectrum_error
        int |S_fit - S| / int S over the grid (shape mismatch, dimensionless).
    """

    hs_target: float
    hs_fit: float
    peak_frequency_target: float
    peak_frequency_fit: float
    hs_error: float
    peak_error: float
    spectrum_error: float


def _parabolic_peak(x: np.ndarray, y: np.ndarray) -> float:
    """Abscissa of the grid maximum of y(x), refined by a parabola through its neighbours."""
    k = int(np.argmax(y))
    if k == 0 or k == y.size - 1:
        return float(x[k])
    xs, ys = x[k - 1:k + 2], y[k - 1:k + 2]
    c2, c1, _ = np.polyfit(xs - x[k], ys, 2)
    return float(x[k] - c1 / (2 * c2)) if c2 < 0 else float(x[k])


def _check_grid(omega: np.ndarray, spectrum: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    w = np.asarray(omega, dtype=float)
    s = np.asarray(spectrum, dtype=float)
    if w.ndim != 1 or w.size < 8 or w.shape != s.shape:
        raise ValueError(f"omega and spectrum must be 1-D of equal length >= 8, got shapes {w.shape}, {s.shape}")
    if not (np.all(np.isfinite(w)) and np.all(np.diff(w) > 0) and w[0] >= 0):
        raise ValueError("omega must be finite, non-negative and strictly increasing (rad/s)")
    if not np.all(np.isfinite(s)) or np.any(s < 0) or not np.any(s > 0):
        raise ValueError("spectrum must be finite, >= 0 and not identically zero (m^2 s/rad)")
    return w, s


def report_fit(
    model: LinearModel,
    omega: np.ndarray,
    target_spectrum: np.ndarray,
    target_m0: float | None = None,
    output: str = OUTPUT_NAME,
) -> FitReport:
    """Compare ``model``'s output spectrum with a target on a grid (both one-sided).

    Parameters
    ----------
    model
        stable filter driven by unit white noise.
    omega
        increasing grid, rad/s, (F,).
    target_spectrum
        target S on that grid, m^2 s/rad, (F,).
    target_m0
        the target's exact
        variance, m^2, if known (else the trapezoidal integral over the grid: give a grid
        that covers the tail). output: the model output compared.
    """
    w, target = _check_grid(omega, target_spectrum)
    fit = model_spectrum(model, w, output)
    m0_target = float(scipy.integrate.trapezoid(target, w)) if target_m0 is None else float(target_m0)
    row = model.output_matrix([output])
    m0_fit = float((row @ model.stationary_covariance() @ row.T)[0, 0])
    hs_t, hs_f = 4 * math.sqrt(m0_target), 4 * math.sqrt(m0_fit)
    peak_t = _parabolic_peak(w, target)
    # The model is a smooth function: refine its grid peak with a bounded scalar search.
    k = int(np.argmax(fit))
    lo, hi = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
    res = scipy.optimize.minimize_scalar(
        lambda x: -float(model_spectrum(model, np.array([x]), output)[0]),
        bounds=(lo, hi), method="bounded", options={"xatol": 1e-10 * max(w[k], 1e-6)},
    )
    peak_f = float(res.x)
    return FitReport(
        hs_target=hs_t,
        hs_fit=hs_f,
        peak_frequency_target=peak_t,
        peak_frequency_fit=peak_f,
        hs_error=hs_f / hs_t - 1.0,
        peak_error=peak_f / peak_t - 1.0,
        spectrum_error=float(scipy.integrate.trapezoid(np.abs(fit - target), w) / scipy.integrate.trapezoid(target, w)),
    )


# ------------------------------------------------------------ least-squares fit
@dataclass(frozen=True)
class _Structure:
    """Shape of a fitted filter: n/2 pole pairs, s^z at the origin, q zero pairs, gain."""

    order: int

    @property
    def n_poles(self) -> int:
        return self.order // 2

    @property
    def origin_zeros(self) -> int:
        # s^2 like the papers (wave spectra vanish faster than any power at w -> 0); one s
        # for order 2, which must stay strictly proper to have a finite variance.
        return 1 if self.order == 2 else 2

    @property
    def n_zero_pairs(self) -> int:
        return self.n_poles - self.origin_zeros if self.order > 2 else 0

    @property
    def relative_degree(self) -> int:
        return self.order - self.origin_zeros - 2 * self.n_zero_pairs

    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
        """Log-parameters -> pole frequencies, pole dampings, zero frequencies, zero dampings, K."""
        p, q = self.n_poles, self.n_zero_pairs
        e = np.exp(x)
        return e[:p], e[p:2 * p], e[2 * p:2 * p + q], e[2 * p + q:2 * p + 2 * q], float(e[-1])

    def squared_gain(self, x: np.ndarray, w: np.ndarray) -> np.ndarray:
        """|H(i w)|^2 for log-parameters x, shape w.shape."""
        wp, zp, wz, zz, k = self.unpack(x)
        w2 = w[:, None] ** 2
        den = np.prod((wp**2 - w2) ** 2 + (2 * zp * wp * w[:, None]) ** 2, axis=1)
        num = np.prod((1 - w2 / wz**2) ** 2 + (2 * zz * w[:, None] / wz) ** 2, axis=1)
        return k * k * w ** (2 * self.origin_zeros) * num / den

    def log_gradient(self, x: np.ndarray, w: np.ndarray) -> np.ndarray:
        """d log|H(i w)|^2 / d x for log-parameters x, shape (len(w), len(x))."""
        wp, zp, wz, zz, _ = self.unpack(x)
        col = w[:, None]
        gap, damp = wp**2 - col**2, (2 * zp * wp * col) ** 2
        den = gap**2 + damp
        rz, dz = 1 - col**2 / wz**2, (2 * zz * col / wz) ** 2
        num = rz**2 + dz
        return np.hstack([
            -(4 * wp**2 * gap + 2 * damp) / den,  # d/d log w_i (w_i' = w_i)
            -2 * damp / den,  # d/d log zeta_i
            (4 * rz * col**2 / wz**2 - 2 * dz) / num,  # d/d log v_j
            2 * dz / num,  # d/d log xi_j
            np.full((w.size, 1), 2.0),  # d/d log K
        ])

    def model(self, x: np.ndarray) -> LinearModel:
        wp, zp, wz, zz, k = self.unpack(x)
        order = np.argsort(wp)
        dens = [(1.0, 2 * zp[i] * wp[i], wp[i] ** 2) for i in order]
        nums: list[Quadratic] = [(0.0, 1.0, 0.0)] * self.origin_zeros
        nums += [(1 / wz[j] ** 2, 2 * zz[j] / wz[j], 1.0) for j in np.argsort(wz)]
        # pole sections ascend in frequency, so the zero pairs (v beyond the peak) sit on the
        # higher-frequency sections and the s factors on the lower ones, keeping gains moderate
        nums += [(0.0, 0.0, 1.0)] * (self.n_poles - len(nums))
        return _cascade(nums, dens, k)


def _find_peaks(w: np.ndarray, s: np.ndarray, rel_height: float = 0.1) -> list[float]:
    """Frequencies of local maxima above rel_height * max, highest first."""
    inner = (s[1:-1] > s[:-2]) & (s[1:-1] >= s[2:]) & (s[1:-1] > rel_height * s.max())
    idx = np.nonzero(inner)[0] + 1
    return [float(w[i]) for i in idx[np.argsort(-s[idx])]] or [float(w[np.argmax(s)])]


def _initial_guesses(structure: _Structure, peaks: list[float]) -> list[np.ndarray]:
    """Starting points: poles clustered on the main peak (papers-like), or shared between peaks."""
    p, q = structure.n_poles, structure.n_zero_pairs
    main = peaks[0]
    # s^2 / den^p with 0.707 damping peaks at w0 (p - 1)^(-1/4); for order 2 at w0.
    w0 = main * (p - 1) ** 0.25 if p > 1 else main
    zeros_w = np.full(q, 3.0 * max(peaks))
    zeros_z = np.full(q, 0.7)
    clusters = [(np.full(p, w0) * np.exp(np.linspace(-0.1, 0.1, p)), np.full(p, ZETA)),
                (np.full(p, main) * np.exp(np.linspace(-0.25, 0.25, p)), np.full(p, 0.3))]
    if len(peaks) > 1 and p >= 2:
        split = np.array([peaks[i % 2] for i in range(p)])
        clusters.append((split, np.full(p, 0.25)))
    return [np.log(np.concatenate([wp, zp, zeros_w, zeros_z, [1.0]])) for wp, zp in clusters]


def fit_sea_filter(
    omega: np.ndarray,
    spectrum: np.ndarray,
    order: int = 6,
    *,
    log_weight: float = 0.3,
    max_nfev: int = 400,
    n_fit_points: int = 500,
    target_m0: float | None = None,
) -> LinearModel:
    """Least-squares rational shaping filter of even ``order`` for any one-sided spectrum.

    H(s) = K s^2 prod_j (s^2/v_j^2 + 2 xi_j s/v_j + 1) / prod_i (s^2 + 2 zeta_i w_i s + w_i^2),
    relative degree 2 (order 2: K s / (s^2 + ...)). Frequencies and dampings are fitted as
    logarithms, so every pole and zero stays in the left half-plane (stable, minimum phase)
    by construction. The residuals are the spectrum's error relative to its peak (which
    places the peak), a log-spectrum error weighted by the spectrum (the shape around it),
    and the variance error (Hs), minimised with scipy.optimize.least_squares from a few
    starting points (poles clustered on the highest peak, or shared between two peaks).

    Parameters
    ----------
    omega
        increasing grid, rad/s, (F,) -- cover the spectrum's tail.
    spectrum
        target one-sided spectrum on the grid, m^2 s/rad, (F,).
    order
        number of states, even, 2..16.
    log_weight
        weight of the log-spectrum residuals relative to the linear ones.
    max_nfev
        evaluations per starting point.
    n_fit_points
        size of the log-spaced
        grid the target is resampled on for fitting (the variance uses the full grid).
    target_m0
        the variance to match, m^2, when the grid cannot integrate it (e.g. a
        following sea's fold spike, or a truncated tail); default: trapezoid over the grid.

    Returns
    -------
    LinearModel with input ``sea_noise``, output ``wave_elevation``, states ``sea_0..``.
    """
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not (2 <= order <= 16) or order % 2:
        raise ValueError(f"order = {order!r} must be an even integer in [2, 16]")
    w_user, s_user = _check_grid(omega, spectrum)
    structure = _Structure(int(order))
    m0 = float(scipy.integrate.trapezoid(s_user, w_user)) if target_m0 is None else float(target_m0)
    if not (np.isfinite(m0) and m0 > 0):
        raise ValueError(f"target_m0 = {target_m0!r} must be a positive variance, m^2")
    # Fit on a log-spaced resampling of the significant band: a few hundred points resolve
    # the peak as well as the user's (often 10^4-point) grid at a fraction of the cost.
    significant = np.nonzero(s_user > 1e-8 * s_user.max())[0]
    w_lo = max(w_user[significant[0]], 1e-6 * w_user[-1])
    w = np.geomspace(w_lo, w_user[-1], min(n_fit_points, w_user.size))
    target = np.interp(w, w_user, s_user)
    s_max = float(target.max())
    dw = np.gradient(w)
    quad_w = np.sqrt(dw / (w[-1] - w[0]))  # residual norms approximate integrals over omega
    floor = 1e-6 * s_max  # below this the log residual would chase numerical dust
    log_target = np.log(target + floor)
    log_w = log_weight * quad_w * np.sqrt(target / s_max)
    tail = 1.0 / (2 * structure.relative_degree - 1)  # int_W^inf (W/w)^(2r) dw = W / (2r - 1)

    def variance(s_fit: np.ndarray) -> float:
        return float(scipy.integrate.trapezoid(s_fit, w) + s_fit[-1] * w[-1] * tail)

    def residuals(x: np.ndarray) -> np.ndarray:
        s_fit = structure.squared_gain(x, w) / math.pi
        return np.concatenate([
            quad_w * (s_fit - target) / s_max,
            log_w * (np.log(s_fit + floor) - log_target),
            [variance(s_fit) / m0 - 1.0],
        ])

    def jacobian(x: np.ndarray) -> np.ndarray:
        # analytic: d S / d x = S d log S / d x; ~n_params times cheaper than differencing
        s_fit = structure.squared_gain(x, w) / math.pi
        ds = s_fit[:, None] * structure.log_gradient(x, w)
        dvar = scipy.integrate.trapezoid(ds, w, axis=0) + ds[-1] * w[-1] * tail
        return np.vstack([
            (quad_w / s_max)[:, None] * ds,
            (log_w / (s_fit + floor))[:, None] * ds,
            dvar[None, :] / m0,
        ])

    # Box the log-parameters: frequencies within a factor 4 of the band (zeros may sit
    # further out, where they flatten the tail), dampings in [0.02, 5] (5: two real poles).
    w_lo, w_hi = max(w[0], 1e-3 * w[-1]), w[-1]
    p, q = structure.n_poles, structure.n_zero_pairs
    log = math.log
    lower = np.r_[np.full(p, log(w_lo / 4)), np.full(p, log(0.02)),
                  np.full(q, log(w_lo / 4)), np.full(q, log(0.02)), -np.inf]
    upper = np.r_[np.full(p, log(4 * w_hi)), np.full(p, log(5.0)),
                  np.full(q, log(40 * w_hi)), np.full(q, log(5.0)), np.inf]
    best = None
    for x0 in _initial_guesses(structure, _find_peaks(w, target)):
        x0 = np.clip(x0, lower + 1e-9, upper - 1e-9)
        # start with the gain that matches the variance, so the first steps shape, not scale
        x0[-1] = 0.5 * math.log(m0 / variance(structure.squared_gain(x0, w) / math.pi))
        res = scipy.optimize.least_squares(residuals, x0, jac=jacobian, bounds=(lower, upper),
                                           max_nfev=max_nfev, xtol=1e-8, ftol=1e-6)
        if best is None or res.cost < best.cost:
            best = res
    assert best is not None
    return structure.model(best.x)


def sea_filter(sea: SeaState, speed: float, heading: float, order: int | None = None) -> LinearModel:
    """The sea's shaping filter in the encounter frame, whatever the heading.

    ``order=None`` on a one-to-one encounter map: :func:`papers_sea_filter` (6 states, 12
    with swell). Otherwise (an explicit ``order``, or a following sea that folds) the
    least-squares :func:`fit_sea_filter` of that order (default 6, or 8 with swell) to the
    encounter spectrum on an automatic grid, with the variance held at the sea's m0.
    """
    _check_sea(sea)
    if order is None and not is_many_to_one(sea, speed, heading):
        return papers_sea_filter(sea, speed, heading)
    if order is None:
        order = 8 if sea.has_swell else 6
    lo, hi = encounter_frequency_band(sea, speed, heading)
    grid = np.linspace(0.2 * lo, 2.0 * hi, 8001)
    tp = turning_point(speed, heading)
    if tp is not None:
        grid = grid[np.abs(grid / tp[1] - 1.0) > 1e-3]  # the fold is an integrable +inf
    return fit_sea_filter(grid, encounter_spectrum(grid, sea, speed, heading), order, target_m0=sea.m0)
