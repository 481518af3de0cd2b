"""One-sided wave-elevation spectra: Bretschneider, JONSWAP and a two-peaked sea.

All spectra are one-sided, ``S(omega)`` in m^2 s/rad for ``omega`` in rad/s, with
variance ``m0 = int_0^inf S(omega) d omega`` and significant wave height
``Hs = 4 sqrt(m0)``. They return 0 at ``omega <= 0``.

Bretschneider is the papers' form (Triantafyllou & Bodson 1982, eq. 18;
Triantafyllou & Athans 1981, eq. 15)::

    S(w) = (5/16) Hs^2 wm^4 / w^5 * exp(-1.25 (wm / w)^4),   wm = 2 pi / peak_period

whose variance is exactly Hs^2 / 16 (substitute x = (wm/w)^4).

JONSWAP multiplies that shape by the peak enhancement
``gamma ** exp(-(w - wm)^2 / (2 sigma^2 wm^2))`` (sigma = 0.07 below wm, 0.09 above;
Hasselmann et al. 1973) and divides by the enhancement's mean over the spectrum,
computed by quadrature once per (gamma, sigma) pair, so that 4 sqrt(m0) = Hs to
quadrature accuracy (Goda's closed-form factor ``1 - 0.287 ln gamma`` is off by ~0.2 %
at gamma = 3.3: it gives 0.6573 where the exact value is 1 / 1.5249 = 0.6558).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import scipy.integrate

from ship_env.checks import check_choice, check_range

SHAPES = ("bretschneider", "jonswap")
#: JONSWAP spectral widths below / above the peak (Hasselmann et al. 1973).
JONSWAP_SIGMA = (0.07, 0.09)


def check_shape(name: str, shape: str) -> str:
    """Return the lower-cased spectrum shape, or raise ValueError listing the valid ones."""
    return check_choice(name, str(shape).lower(), SHAPES)


def _as_omega(omega: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies as a float array and the mask of strictly positive ones."""
    w = np.asarray(omega, dtype=float)
    return w, w > 0.0


def _bretschneider_unit(x: np.ndarray) -> np.ndarray:
    """Bretschneider shape in x = w / wm for Hs = 1, wm = 1 (x > 0); its integral is 1/16."""
    return (5.0 / 16.0) * x**-5 * np.exp(-1.25 * x**-4)


def _enhancement(x: np.ndarray, gamma: float, sigma: tuple[float, float]) -> np.ndarray:
    width = np.where(x <= 1.0, sigma[0], sigma[1])
    return gamma ** np.exp(-((x - 1.0) ** 2) / (2.0 * width**2))


@lru_cache(maxsize=64)
def jonswap_normalisation(gamma: float, sigma: tuple[float, float] = JONSWAP_SIGMA) -> float:
    """Mean peak enhancement: int S_PM gamma^r dx / int S_PM dx (dimensionless, >= 1).

    Independent of Hs and wm (the shape scales with both), so it is cached per gamma.
    """
    def integrand(x: float) -> float:
        return float(_bretschneider_unit(np.array(x)) * _enhancement(np.array(x), gamma, sigma))

    # The enhancement lives within a few sigma of x = 1: give quad those break points.
    pieces = (0.05, 0.7, 0.9, 1.0, 1.1, 1.4, 3.0)
    total = 0.0
    for lo, hi in zip(pieces[:-1], pieces[1:]):
        total += scipy.integrate.quad(integrand, lo, hi, limit=200, epsabs=0, epsrel=1e-12)[0]
    total += scipy.integrate.quad(integrand, 3.0, np.inf, limit=200, epsabs=0, epsrel=1e-12)[0]
    # Below x = 0.05 the shape is below exp(-1.25 * 0.05**-4) ~ 0: nothing to add.
    return total * 16.0


def bretschneider(omega: np.ndarray | float, hs: float, peak_period: float) -> np.ndarray:
    """Bretschneider spectrum (papers' form), m^2 s/rad, same shape as ``omega`` (rad/s).

    Parameters
    ----------
    hs
        significant wave height, m (>= 0).
    peak_period
        peak (modal) period, s; modal frequency wm = 2 pi / peak_period.
    """
    hs = check_range("hs", hs, 0.0, math.inf)
    peak_period = check_range("peak_period", peak_period, 0.0, math.inf, low_open=True)
    wm = 2.0 * math.pi / peak_period
    w, pos = _as_omega(omega)
    out = np.zeros_like(w)
    out[pos] = hs**2 / wm * _bretschneider_unit(w[pos] / wm)
    return out


def jonswap(
    omega: np.ndarray | float,
    hs: float,
    peak_period: float,
    gamma: float = 3.3,
    sigma: tuple[float, float] = JONSWAP_SIGMA,
) -> np.ndarray:
    """JONSWAP spectrum normalised so that 4 sqrt(m0) = hs, m^2 s/rad; peak at wm.

    Parameters
    ----------
    hs
        significant wave height, m.
    peak_period
        s.
    gamma
        peak enhancement [1, 10]
    (gamma = 1 is Bretschneider).
    sigma
        widths below/above the peak.
    """
    hs = check_range("hs", hs, 0.0, math.inf)
    peak_period = check_range("peak_period", peak_period, 0.0, math.inf, low_open=True)
    gamma = check_range("gamma", gamma, 1.0, 10.0)
    sigma = (float(sigma[0]), float(sigma[1]))
    wm = 2.0 * math.pi / peak_period
    w, pos = _as_omega(omega)
    out = np.zeros_like(w)
    x = w[pos] / wm
    scale = hs**2 / wm / jonswap_normalisation(gamma, sigma)
    out[pos] = scale * _bretschneider_unit(x) * _enhancement(x, gamma, sigma)
    return out


def single_peak(
    omega: np.ndarray | float, hs: float, peak_period: float, shape: str = "bretschneider", gamma: float = 3.3
) -> np.ndarray:
    """Dispatch to :func:`bretschneider` or :func:`jonswap` by ``shape`` name."""
    if check_shape("shape", shape) == "jonswap":
        return jonswap(omega, hs, peak_period, gamma)
    return bretschneider(omega, hs, peak_period)


def double_peaked(
    omega: np.ndarray | float,
    hs: float,
    peak_period: float,
    swell_hs: float,
    swell_peak_period: float,
    shape: str = "bretschneider",
    swell_shape: str = "jonswap",
    gamma: float = 3.3,
    swell_gamma: float = 3.3,
) -> np.ndarray:
    """Wind sea plus swell: the sum of two single-peak spectra, m^2 s/rad.

    Variances add, so the total significant height is sqrt(hs^2 + swell_hs^2).
    """
    return single_peak(omega, hs, peak_period, shape, gamma) + single_peak(
        omega, swell_hs, swell_peak_period, swell_shape, swell_gamma
    )
