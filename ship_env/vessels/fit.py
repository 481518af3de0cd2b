"""Stable rational fits of complex frequency responses, and their realisation as state space.

A vessel's exact response to waves (from its hydrodynamic data) is not rational: added
mass, damping and excitation all depend on frequency. The simulator and the Kalman
filter need a finite-dimensional linear model, so each response H(i w) is fitted over
the band where the sea has energy by a ratio of real polynomials N(s) / D(s) with D's
roots (the poles) in the left half plane.

Method: Sanathanan & Koerner (1963) iterations of Levy's (1959) linearised least squares,
min sum_i |W_i (N(s_i) - H_i D(s_i)) / D_prev(s_i)|^2, on a frequency axis scaled by the
band's centre (conditioning); after the iterations any unstable pole is reflected into
the left half plane and the numerator is refitted with the denominator fixed, a linear
least-squares problem in the true error N/D - H. The fit order is the smallest whose
relative rms error over the band is below a target (:func:`fit_response`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ship_env.statespace import LinearModel
from ship_env.vessels.model import companion

__all__ = ["RationalFit", "fit_rational", "fit_response", "minimum_phase", "relative_rms_error"]


@dataclass(frozen=True)
class RationalFit:
    """N(s) / D(s), real coefficients in descending powers of s (s in rad/s); D monic and stable.

    Attributes
    ----------
    numerator, denominator
        polynomial coefficients, descending powers (``numpy.polyval`` order).
    error
        relative rms error over the fitted band (see :func:`relative_rms_error`).
    significant
        False where the fitted response is negligible (its error then means nothing).
    """

    numerator: np.ndarray
    denominator: np.ndarray
    error: float
    significant: bool = True

    @property
    def order(self) -> int:
        """Degree of the denominator: the number of states of the realisation."""
        return self.denominator.size - 1

    @property
    def poles(self) -> np.ndarray:
        """Roots of the denominator, rad/s (all with negative real parts)."""
        return np.roots(self.denominator)

    def __call__(self, omega: np.ndarray) -> np.ndarray:
        """The fit's response at s = i omega, omega (F,) rad/s."""
        s = 1j * np.asarray(omega, dtype=float)
        return np.polyval(self.numerator, s) / np.polyval(self.denominator, s)

    def realise(self, prefix: str, output: str, rate: str) -> LinearModel:
        """Controllable-canonical :class:`LinearModel`: input ``wave_elevation``, outputs
        ``output`` and its time derivative ``rate`` (N s / D)."""
        derivative = np.polymul(self.numerator, [1.0, 0.0])
        if derivative.size > self.denominator.size:   # N s / D must stay proper
            raise ValueError(f"{output}: the fit is biproper, its rate would need a derivative of the input")
        block = companion(self.denominator, [self.numerator, derivative], prefix)
        return LinearModel(block.A, block.B, block.C, block.D, block.state_names, ("wave_elevation",),
                           (output, rate))


def relative_rms_error(H_fit: np.ndarray, H: np.ndarray, weights: np.ndarray | None = None) -> float:
    """sqrt(sum w |H_fit - H|^2 / sum w |H|^2): 0 for a perfect fit, 1 for a zero model."""
    w = np.ones(np.shape(H)) if weights is None else np.asarray(weights, dtype=float)
    denominator = float(np.sum(w * np.abs(H) ** 2))
    if denominator == 0.0:
        return 0.0 if not np.any(H_fit) else np.inf
    return float(np.sqrt(np.sum(w * np.abs(H_fit - H) ** 2) / denominator))


def _vandermonde(s: np.ndarray, degree: int) -> np.ndarray:
    """(F, degree + 1) powers s^degree .. s^0 (descending, as numpy.polyval)."""
    return s[:, None] ** np.arange(degree, -1, -1)[None, :]


def _real_lstsq(M: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Real x minimising |M x - rhs| for complex M, rhs (real and imaginary rows stacked)."""
    A = np.vstack([M.real, M.imag])
    b = np.concatenate([rhs.real, rhs.imag])
    scale = np.linalg.norm(A, axis=0)
    scale[scale == 0] = 1.0
    x = np.linalg.lstsq(A / scale, b, rcond=None)[0]
    return x / scale


def fit_rational(omega: np.ndarray, H: np.ndarray, order: int, numerator_order: int | None = None,
                 weights: np.ndarray | None = None, iterations: int = 30) -> RationalFit:
    """A stable rational fit N(s) / D(s) of ``H`` (F,) at s = i ``omega`` (F,) rad/s.

    Parameters
    ----------
    omega
        frequencies, rad/s, (F,), positive.
    H
        complex response at those frequencies, (F,).
    order
        degree of D (number of states), >= 1.
    numerator_order
        degree of N, <= ``order``; default ``order - 1`` (strictly proper, so the
        response's rate is realisable too).
    weights
        non-negative weights (F,) of the squared errors (e.g. the sea's spectrum, so the
        fit is best where the energy is); default uniform.
    iterations
        Sanathanan-Koerner iterations.

    Raises
    ------
    ValueError
        For orders outside their range, or arrays of different shapes.
    """
    omega = np.asarray(omega, dtype=float)
    H = np.asarray(H, dtype=complex)
    if omega.ndim != 1 or H.shape != omega.shape or omega.size == 0 or np.any(omega <= 0):
        raise ValueError(f"omega must be positive and H of the same 1-D shape, got {omega.shape} and {H.shape}")
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise ValueError(f"order = {order!r} is outside the valid range [1, inf)")
    m = order - 1 if numerator_order is None else int(numerator_order)
    if not 0 <= m <= order:
        raise ValueError(f"numerator_order = {numerator_order!r} is outside the valid range [0, {order}]")
    if omega.size < order + m + 1:
        raise ValueError(f"{omega.size} frequencies cannot determine {order + m + 1} coefficients")
    w = np.ones(omega.size) if weights is None else np.sqrt(np.asarray(weights, dtype=float))
    # Scaled frequency axis: p = s / w0 keeps the powers of order 1 (conditioning).
    w0 = float(np.sqrt(omega.min() * omega.max()))
    p = 1j * omega / w0
    Vd = _vandermonde(p, order)
    Vn = _vandermonde(p, m)
    den = np.zeros(order + 1)
    den[0] = 1.0
    den_prev = np.ones(omega.size, complex)
    for _ in range(iterations):
        # N(p) - H (p^n + a_{n-1} p^{n-1} + ...) = 0, weighted by 1 / D_prev: unknowns b (m+1), a (n).
        row_w = w / den_prev
        M = np.hstack([Vn * row_w[:, None], -(H * row_w)[:, None] * Vd[:, 1:]])
        rhs = H * row_w * Vd[:, 0]
        x = _real_lstsq(M, rhs)
        new_den = np.concatenate([[1.0], x[m + 1:]])
        den_prev = np.polyval(new_den, p)
        if np.allclose(new_den, den, rtol=1e-10, atol=1e-12):
            den = new_den
            break
        den = new_den
    # Stability: reflect right-half-plane poles (keeps |D| on the axis), then refit N.
    roots = np.roots(den)
    roots = np.where(roots.real > 0, -roots.real + 1j * roots.imag, roots)
    roots = np.where(np.abs(roots.real) < 1e-9, roots - 1e-6, roots)  # no poles on the axis
    den = np.real(np.poly(roots))
    D = np.polyval(den, p)
    num = _real_lstsq(Vn * (w / D)[:, None], H * w)
    # Back to s: coefficient of p^j = coefficient of s^j * w0^j.
    num_s = num / w0 ** np.arange(m, -1, -1)
    den_s = den / w0 ** np.arange(order, -1, -1)
    den_s, num_s = den_s / den_s[0], num_s / den_s[0]
    fit = RationalFit(num_s, den_s, 0.0)
    error = relative_rms_error(fit(omega), H, None if weights is None else np.asarray(weights, dtype=float))
    return RationalFit(num_s, den_s, error)


def fit_response(omega: np.ndarray, H: np.ndarray, *, weights: np.ndarray | None = None,
                 target: float = 0.02, max_order: int = 10, min_order: int = 2) -> RationalFit:
    """The lowest-order stable fit of ``H`` whose relative rms error is below ``target``.

    Tries orders ``min_order`` .. ``max_order`` (strictly proper numerators) and returns the
    first that meets ``target``, else the best one found (its ``error`` says how good).
    """
    best = None
    for order in range(int(min_order), int(max_order) + 1):
        try:
            fit = fit_rational(omega, H, order, weights=weights)
        except (np.linalg.LinAlgError, ValueError):
            continue
        if not np.all(np.isfinite(fit.denominator)) or not np.all(np.isfinite(fit.numerator)):
            continue
        if best is None or fit.error < best.error - 1e-12:
            best = fit
        if fit.error <= target:
            return fit
    if best is None:
        raise ValueError("no stable rational fit could be computed for this response")
    return best


def minimum_phase(omega: np.ndarray, magnitude: np.ndarray, *, decay: float = 2.0,
                  top: float = 200.0, n: int = 2**17) -> np.ndarray:
    """Phase (rad) of the minimum-phase response with ``magnitude`` (F,) at ``omega`` (F,) rad/s.

    The log-magnitude is sampled on a uniform grid 0..``top`` rad/s (held at its first
    value below the data, decaying as omega^-``decay`` above it), and the phase is its
    Hilbert transform, computed with the real cepstrum (Oppenheim & Schafer, sec. 5.6).
    The grid's end truncates the transform, so the phase falls short in proportion to
    omega: for 1 / (s^2 + 0.4 s + 1) by 1.5 deg at 1.2 rad/s and 4.9 deg at 4 rad/s with
    the defaults (tests/test_vessel_model.py). The vessel model only needs a smooth,
    nearly causal common phase (see :mod:`ship_env.vessels.vessel`), not the exact one.
    """
    omega = np.asarray(omega, dtype=float)
    log_mag = np.log(np.maximum(np.asarray(magnitude, dtype=float), 1e-12 * np.max(magnitude)))
    grid = np.linspace(0.0, top, n // 2 + 1)
    sampled = np.interp(grid, omega, log_mag)
    above = grid > omega[-1]
    sampled[above] = log_mag[-1] - decay * np.log(grid[above] / omega[-1])
    cepstrum = np.fft.ifft(np.concatenate([sampled, sampled[-2:0:-1]])).real
    folded = np.zeros_like(cepstrum)
    folded[0] = cepstrum[0]
    folded[1:n // 2] = 2.0 * cepstrum[1:n // 2]
    folded[n // 2] = cepstrum[n // 2]
    phase = np.unwrap(np.fft.fft(folded).imag[: n // 2 + 1])
    return np.interp(omega, grid, phase)
