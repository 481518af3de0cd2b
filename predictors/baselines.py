"""The naive operator's forecasts: persistence, and one or two sinusoids extrapolated.

Neither knows the motion's statistics, so neither has a theoretical error: each
states the rms error its own rule has made so far on this record
(:class:`~predictors.interface.PastErrors`), per horizon and channel, as its std.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import _arguments as args
from .interface import Forecast, PastErrors, Predictor

# Gauss-Newton steps refining the frequencies at most: from a grid point (a quarter of
# the Rayleigh resolution away at worst) a clean sinusoid converges to rounding in ~5.
_GAUSS_NEWTON_STEPS = 10


class Persistence(Predictor):
    """Forecast = the last measured value, at every horizon.

    Parameters as :class:`~predictors.interface.Predictor`; ``outputs`` a subset of the
    channels. Through a gap the last measured value is held. The std at horizon h is the
    rms of ``y(t) - y(t - h)`` over the record seen so far (the rule's own past errors,
    :class:`~predictors.interface.PastErrors`), NaN until t >= h.
    """

    def __init__(self, dt: float, channels: Sequence[str], horizons: Sequence[float] | np.ndarray,
                 outputs: Sequence[str] | None = None) -> None:
        super().__init__(dt, channels, horizons, outputs)
        self._columns = self._require_channel_outputs()
        self._errors = PastErrors(self.horizon_steps, self.n_outputs)
        self._reset()

    def _reset(self) -> None:
        self._last = np.full(self.n_outputs, np.nan)
        self._errors.reset()

    def _mean(self) -> np.ndarray:
        return np.repeat(self._last[None, :], len(self.horizons), axis=0)

    def _step(self, y: np.ndarray) -> None:
        measured = y[self._columns]
        self._last = np.where(np.isnan(measured), self._last, measured)
        self._errors.add(self.steps_seen, self._mean(), measured)

    def forecast(self) -> Forecast:
        """Mean (H, k): the last measured values; std (H, k): the rule's past rms errors."""
        return Forecast(self._mean(), self._errors.std)


class Sinusoid(Predictor):
    """One or two sinusoids plus a constant, fitted to a recent window, extrapolated.

    Parameters
    ----------
    dt, channels, horizons, outputs : as :class:`~predictors.interface.Predictor`
        (``outputs`` a subset of the channels; each is fitted on its own).
    window : length of the fitted window, s; it must hold one period of the lowest
        frequency and at least 4 (1 + 2 n_sinusoids) samples.
    n_sinusoids : 1 or 2.
    frequency_range : (low, high) frequencies searched, rad/s, 0 < low < high <= pi/dt.
    refit_every : samples between fits (>= 1); between fits the last fit is evaluated
        further ahead in time.

    The fit is least squares in amplitude, phase and offset for given frequencies
    (linear), and in the frequencies by a search: a grid at a quarter of the window's
    Rayleigh resolution (2 pi / window) over ``frequency_range``, then Gauss-Newton on
    frequencies, amplitudes and offset together (steps of at most one grid step, taken
    only where they lower the residual). With two sinusoids the second is searched with
    the first in the model, then both are refined together. Gaps are left out of the
    fit; a channel with fewer than 2 (1 + 2 n_sinusoids) measured samples in its window
    is not forecast (NaN) until a later fit. The forecast is NaN until the first window
    is full; its std is the rms of the rule's own past
    errors (:class:`~predictors.interface.PastErrors`).
    """

    def __init__(self, dt: float, channels: Sequence[str], horizons: Sequence[float] | np.ndarray,
                 outputs: Sequence[str] | None = None, *, window: float = 30.0, n_sinusoids: int = 1,
                 frequency_range: tuple[float, float] = (0.25, 3.0), refit_every: int = 10) -> None:
        super().__init__(dt, channels, horizons, outputs)
        self._columns = self._require_channel_outputs()
        self.n_sinusoids = args.integer_in("n_sinusoids", n_sinusoids, 1, 2)
        self.refit_every = args.integer_in("refit_every", refit_every, 1)
        if not isinstance(frequency_range, (tuple, list)) or len(frequency_range) != 2:
            raise TypeError(f"frequency_range must be a (low, high) pair in rad/s, got {frequency_range!r}")
        nyquist = np.pi / self.dt
        low = args.real_in("frequency_range[0]", frequency_range[0], 0.0, nyquist, low_open=True)
        high = args.real_in("frequency_range[1]", frequency_range[1], low, nyquist, low_open=True)
        self.frequency_range = (low, high)
        n_columns = 1 + 2 * self.n_sinusoids
        self.window = args.real_in("window", window, max(2.0 * np.pi / low, 4 * n_columns * self.dt))
        self._window_steps = int(round(self.window / self.dt))
        # Fit time: 0 at the window's last sample, so extrapolated phases stay well conditioned.
        self._tau = (np.arange(self._window_steps) - (self._window_steps - 1)) * self.dt
        step = 0.25 * 2.0 * np.pi / (self._window_steps * self.dt)
        self._grid = np.arange(low, high + 0.5 * step, step).clip(low, high)
        self._grid_step = step
        self._errors = PastErrors(self.horizon_steps, self.n_outputs)
        self._reset()

    def _reset(self) -> None:
        self._buffer = np.full((self._window_steps, self.n_outputs), np.nan)
        self._frequencies: np.ndarray | None = None            # (k, n_sinusoids) rad/s
        self._coefficients: np.ndarray | None = None            # (k, 1 + 2 n_sinusoids)
        self._fit_step = 0
        self._errors.reset()

    @property
    def frequencies(self) -> np.ndarray | None:
        """(k, n_sinusoids) frequencies of the last fit, rad/s (None before the first fit)."""
        return None if self._frequencies is None else self._frequencies.copy()

    def _step(self, y: np.ndarray) -> None:
        measured = y[self._columns]
        self._buffer = np.roll(self._buffer, -1, axis=0)
        self._buffer[-1] = measured
        t = self.steps_seen
        if t + 1 >= self._window_steps and (t + 1 - self._window_steps) % self.refit_every == 0:
            self._frequencies, self._coefficients = _fit_sinusoids(
                self._tau, self._buffer, self.n_sinusoids, self._grid, self._grid_step, self.frequency_range)
            self._fit_step = t
        self._errors.add(t, self._mean(t), measured)

    def _mean(self, latest: int) -> np.ndarray:
        """(H, k) forecasts issued after sample ``latest`` (its index since the reset)."""
        if self._frequencies is None:
            return np.full((len(self.horizons), self.n_outputs), np.nan)
        tau = (latest - self._fit_step + self.horizon_steps) * self.dt                  # (H,)
        basis = _basis(tau[None, :], self._frequencies)                                 # (k, H, P)
        return np.einsum("khp,kp->hk", basis, self._coefficients)

    def forecast(self) -> Forecast:
        """Mean (H, k): the fit at t + h; std (H, k): the rule's past rms errors."""
        return Forecast(self._mean(self.steps_seen - 1), self._errors.std)


def _basis(tau: np.ndarray, frequencies: np.ndarray) -> np.ndarray:
    """(k, W, 1 + 2q) columns [1, cos w_1 tau, sin w_1 tau, ...] per channel; tau (k or 1, W)."""
    phase = tau[:, :, None] * frequencies[:, None, :]                                  # (k, W, q)
    q = phase.shape[2]
    basis = np.empty(phase.shape[:2] + (1 + 2 * q,))
    basis[:, :, 0] = 1.0
    np.cos(phase, out=basis[:, :, 1:1 + q])
    np.sin(phase, out=basis[:, :, 1 + q:])
    return basis


def _solve(gram: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Batched normal equations with a relative ridge of 1e-12: a frequency near 0 makes
    its cosine nearly the constant, and an exact fit must not fail on that."""
    scale = np.trace(gram, axis1=-2, axis2=-1)[..., None, None] / gram.shape[-1]
    ridge = 1e-12 * np.maximum(scale, np.finfo(float).tiny) * np.eye(gram.shape[-1])
    return np.linalg.solve(gram + ridge, rhs[..., None])[..., 0]


def _residual(tau: np.ndarray, y: np.ndarray, weight: np.ndarray, frequencies: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """Weighted least squares for given frequencies (k, q): residual sum of squares (k,)
    and coefficients (k, 1 + 2q). y (W, k) with gaps zeroed, weight (W, k) 0/1."""
    basis = _basis(tau[None, :], frequencies)                                          # (k, W, P)
    weighted = np.swapaxes(basis * weight.T[:, :, None], 1, 2)                          # (k, P, W)
    gram = weighted @ basis
    rhs = (weighted @ y.T[:, :, None])[:, :, 0]
    coefficients = _solve(gram, rhs)
    # The residual itself, not y'y - c'rhs: that difference cancels to rounding near an
    # exact fit, and Gauss-Newton's acceptance test would stop 1e-8 short of it.
    residual = y.T - (basis @ coefficients[:, :, None])[:, :, 0]
    return np.einsum("kw,kw->k", weight.T * residual, residual), coefficients


def _grid_search(tau: np.ndarray, y: np.ndarray, weight: np.ndarray, fixed: np.ndarray,
                 grid: np.ndarray) -> np.ndarray:
    """(k,) the grid frequency whose sinusoid, added to the fixed ones (k, j), fits best."""
    fixed_basis = _basis(tau[None, :], fixed) * np.sqrt(weight.T)[:, :, None]           # (k, W, f)
    wy = weight * y                                                                      # (W, k)
    cos, sin = np.cos(grid[:, None] * tau[None, :]), np.sin(grid[:, None] * tau[None, :])  # (G, W)
    # Gram blocks of [fixed, cos, sin] per (grid point, channel): matmuls over time only.
    ff = np.swapaxes(fixed_basis, 1, 2) @ fixed_basis                                    # (k, f, f)
    root = np.sqrt(weight)
    k, W, f = fixed_basis.shape
    weighted_fixed = (fixed_basis * root.T[:, :, None]).transpose(1, 0, 2).reshape(W, k * f)
    fc = (cos @ weighted_fixed).reshape(-1, k, f)
    fs = (sin @ weighted_fixed).reshape(-1, k, f)
    cc, ss, cs = cos**2 @ weight, sin**2 @ weight, (cos * sin) @ weight                  # (G, k)
    G = len(grid)
    gram = np.empty((G, k, f + 2, f + 2))
    gram[:, :, :f, :f] = ff[None]
    gram[:, :, :f, f], gram[:, :, f, :f] = fc, fc
    gram[:, :, :f, f + 1], gram[:, :, f + 1, :f] = fs, fs
    gram[:, :, f, f], gram[:, :, f + 1, f + 1] = cc, ss
    gram[:, :, f, f + 1] = gram[:, :, f + 1, f] = cs
    rhs = np.empty((G, k, f + 2))
    rhs[:, :, :f] = ((np.swapaxes(fixed_basis, 1, 2) * root.T[:, None, :]) @ y.T[:, :, None])[None, :, :, 0]
    rhs[:, :, f], rhs[:, :, f + 1] = cos @ wy, sin @ wy
    # Minimising the residual = maximising the explained part c' rhs.
    explained = np.einsum("gki,gki->gk", _solve(gram, rhs), rhs)
    return grid[np.argmax(explained, axis=0)]


def _gauss_newton(tau: np.ndarray, y: np.ndarray, weight: np.ndarray, frequencies: np.ndarray,
                  max_step: float, bounds: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (k, q) refined jointly by Gauss-Newton on the full least-squares problem,
    and the coefficients (k, 1 + 2q) at them. A step is taken only where it lowers the
    residual, and is at most ``max_step`` rad/s: the grid point is within half a step of
    the minimum, and a longer jump could land on a side lobe."""
    q = frequencies.shape[1]
    ss, coefficients = _residual(tau, y, weight, frequencies)
    for _ in range(_GAUSS_NEWTON_STEPS):
        basis = _basis(tau[None, :], frequencies)                                        # (k, W, P)
        phase = tau[None, :, None] * frequencies[:, None, :]
        a, b = coefficients[:, None, 1:1 + q], coefficients[:, None, 1 + q:]
        d_frequency = tau[None, :, None] * (b * np.cos(phase) - a * np.sin(phase))      # (k, W, q)
        jacobian = np.concatenate([basis, d_frequency], axis=2)
        residual = y.T - (basis @ coefficients[:, :, None])[:, :, 0]                     # (k, W)
        weighted = np.swapaxes(jacobian * weight.T[:, :, None], 1, 2)
        delta = _solve(weighted @ jacobian, (weighted @ residual[:, :, None])[:, :, 0])
        step = np.clip(delta[:, 1 + 2 * q:], -max_step, max_step)
        trial = np.clip(frequencies + step, *bounds)
        ss_trial, coefficients_trial = _residual(tau, y, weight, trial)
        better = ss_trial < ss
        frequencies = np.where(better[:, None], trial, frequencies)
        coefficients = np.where(better[:, None], coefficients_trial, coefficients)
        ss = np.where(better, ss_trial, ss)
        if not np.any(better & np.any(np.abs(step) > 1e-13 * np.abs(frequencies), axis=1)):
            break
    return frequencies, coefficients


def _fit_sinusoids(tau: np.ndarray, samples: np.ndarray, n_sinusoids: int, grid: np.ndarray,
                   grid_step: float, bounds: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (k, q) and coefficients (k, 1 + 2q) of each channel of samples (W, k);
    channels with too few measured samples get NaN coefficients."""
    weight = np.isfinite(samples).astype(float)
    y = np.where(weight > 0, samples, 0.0)
    k = samples.shape[1]
    frequencies = np.empty((k, 0))
    for _ in range(n_sinusoids):
        found = _grid_search(tau, y, weight, frequencies, grid)
        # Refining all frequencies together: each earlier one was found without this one.
        frequencies, coefficients = _gauss_newton(
            tau, y, weight, np.concatenate([frequencies, found[:, None]], axis=1), grid_step, bounds)
    too_few = weight.sum(axis=0) < 2 * (1 + 2 * n_sinusoids)
    coefficients[too_few] = np.nan
    return frequencies, coefficients
