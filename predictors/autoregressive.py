"""Autoregressive forecasts: least-squares AR (or VAR) fits, order by AIC or BIC.

Model (per batch of c channels, deviations from the window mean mu):
``y_t - mu = sum_{k=1}^{p} Phi_k (y_{t-k} - mu) + e_t``, ``e_t ~ N(0, Sigma)``. The
s-step forecast iterates it with future innovations set to zero; its error
covariance is ``sum_{j<s} Psi_j Sigma Psi_j'`` with the impulse response (psi weights)
``Psi_0 = I, Psi_j = sum_k Phi_k Psi_{j-k}``. Both come from the companion matrix C of
the fit: the s-step forecast of ``y`` from the lag vector ``z_t = [y_t, ..., y_{t-p+1}]``
is ``E_1 C^s z_t`` and ``Psi_j = E_1 C^j E_1'``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from . import _arguments as args
from .interface import Forecast, Predictor

CRITERIA = ("aic", "bic")
MAX_ORDER_LIMIT = 200

# Residual covariances are floored at 1e-12 of the data's variance: an exact fit (a
# noise-free sinusoid is an exact AR(2)) then ties with every higher order at the floor
# and the criterion's penalty picks the lowest, instead of rounding picking any.
_VARIANCE_FLOOR = 1e-12


@dataclass(frozen=True)
class ARModel:
    """A batch of b fitted AR models of c channels each (c = 1: scalar AR; b = 1: one VAR).

    Attributes
    ----------
    mean : (b, c) mean removed before fitting, units of the channels.
    coefficients : (b, p_max, c, c) Phi_k; zero beyond each model's order.
    order : (b,) chosen orders p (0 where too few samples were measured to fit).
    noise_covariance : (b, c, c) innovation covariance Sigma (residual sum of squares over
        samples minus fitted coefficients); NaN where the fit failed.
    n_samples : (b,) regression rows used (rows with a gap in the target or a lag are left out).
    """

    mean: np.ndarray
    coefficients: np.ndarray
    order: np.ndarray
    noise_covariance: np.ndarray
    n_samples: np.ndarray

    @property
    def fitted(self) -> np.ndarray:
        """(b,) True where the model was fitted."""
        return self.order > 0

    def companion(self) -> np.ndarray:
        """(b, p_max c, p_max c) companion matrices: z_{t+1} = C z_t + [e_{t+1}, 0, ...]."""
        b, p, c, _ = self.coefficients.shape
        C = np.zeros((b, p * c, p * c))
        C[:, :c, :] = self.coefficients.transpose(0, 2, 1, 3).reshape(b, c, p * c)
        C[:, c:, :-c] = np.eye((p - 1) * c)
        return C


def fit_ar(samples: np.ndarray, max_order: int, criterion: str = "aic") -> ARModel:
    """Least-squares AR fits of orders 1..max_order to samples (b, N, c); keep the best.

    NaN entries are gaps: a regression row whose target or any of its max_order lags
    has one is left out, for every order alike, so the criteria compare fits on the
    same rows. The criterion is ``n log det Sigma_ml + penalty p c^2`` with penalty 2
    (AIC) or log n (BIC), n the rows used. A model with fewer than 3 p_max c + 1 rows
    is not fitted (order 0).
    """
    samples = np.asarray(samples, dtype=float)
    if samples.ndim != 3:
        raise ValueError(f"samples must have shape (b, N, c), got {samples.shape}")
    max_order = args.integer_in("max_order", max_order, 1, MAX_ORDER_LIMIT)
    criterion = args.choice("criterion", criterion, CRITERIA)
    b, N, c = samples.shape
    p, P = max_order, max_order * c
    if N <= p:
        raise ValueError(f"samples must be longer than max_order = {p}, got N = {N}")
    measured = np.all(np.isfinite(samples), axis=2)                                     # (b, N)
    count = measured.sum(axis=1)
    mean = np.where(measured[..., None], samples, 0.0).sum(axis=1) / np.maximum(count, 1)[:, None]
    centred = np.where(measured[..., None], samples - mean[:, None, :], 0.0)
    # Row t (target y_t, lags y_{t-1..t-p}) is used if all p + 1 samples were measured.
    rows = np.all(sliding_window_view(measured, p + 1, axis=1), axis=2)                # (b, N - p)
    target = centred[:, p:] * rows[..., None]                                           # (b, R, c)
    lags = np.concatenate([centred[:, p - k:N - k] for k in range(1, p + 1)], axis=2) * rows[..., None]
    n = rows.sum(axis=1)                                                                 # (b,)
    lags_T = np.swapaxes(lags, 1, 2)
    gram, cross = lags_T @ lags, lags_T @ target                                        # (b, P, P), (b, P, c)
    floor = _VARIANCE_FLOOR * np.maximum(np.einsum("brc,brc->b", target, target) / np.maximum(n * c, 1),
                                         np.finfo(float).tiny)
    penalty = 2.0 * np.ones(b) if criterion == "aic" else np.log(np.maximum(n, 2))
    best = np.full(b, np.inf)
    order = np.zeros(b, dtype=int)
    coefficients = np.zeros((b, P, c))
    residual_ss = np.full((b, c, c), np.nan)
    for k in range(1, p + 1):
        q = k * c
        ridge = 1e-12 * np.trace(gram[:, :q, :q], axis1=1, axis2=2)[:, None, None] / q * np.eye(q)
        B = np.linalg.solve(gram[:, :q, :q] + ridge + np.finfo(float).tiny * np.eye(q), cross[:, :q])
        # The residual itself, not y'y - B'X'y: that cancels near an exact fit.
        residual = target - lags[:, :, :q] @ B
        ss = np.swapaxes(residual, 1, 2) @ residual                                      # (b, c, c)
        sigma_ml = ss / np.maximum(n, 1)[:, None, None] + floor[:, None, None] * np.eye(c)
        score = n * np.linalg.slogdet(sigma_ml)[1] + penalty * q * c
        better = score < best
        best = np.where(better, score, best)
        order = np.where(better, k, order)
        coefficients = np.where(better[:, None, None], np.pad(B, ((0, 0), (0, P - q), (0, 0))), coefficients)
        residual_ss = np.where(better[:, None, None], ss, residual_ss)
    enough = n >= 3 * P + 1
    order = np.where(enough, order, 0)
    dof = np.maximum(n - order * c, 1)[:, None, None]
    noise = np.where(enough[:, None, None], residual_ss / dof, np.nan)
    # B stacks [Phi_1'; ...; Phi_p'] (regression y' = z' B): Phi_k = B[kc:(k+1)c].T.
    phi = np.where(enough[:, None, None, None], coefficients.reshape(b, p, c, c).transpose(0, 1, 3, 2), 0.0)
    return ARModel(mean=mean, coefficients=phi, order=order, noise_covariance=noise, n_samples=n)


class ARForecasts:
    """Forecast matrices and error variances of an :class:`ARModel` for s = 0, 1, ... steps.

    ``matrices[s]`` (b, c, p c) maps the centred lag vector z_t to the s-step forecast;
    ``variances[s]`` (b, c) is its error variance diag(sum_{j<s} Psi_j Sigma Psi_j').
    :meth:`extend` adds steps (a gap of g steps needs g + s).
    """

    def __init__(self, model: ARModel, n_steps: int) -> None:
        self.model = model
        self._C = model.companion()
        b, p, c, _ = model.coefficients.shape
        first = np.zeros((b, c, p * c))
        first[:, :, :c] = np.eye(c)
        self.matrices = first[None]                                                     # E_1 C^s
        self.variances = np.zeros((1, b, c))
        self._covariance = np.zeros((b, c, c))
        self.extend(n_steps)

    def extend(self, n_steps: int) -> None:
        """Make ``matrices`` and ``variances`` reach s = n_steps."""
        c = self.model.coefficients.shape[2]
        matrices, variances = [self.matrices[-1]], []
        for _ in range(len(self.matrices), n_steps + 1):
            psi = matrices[-1][:, :, :c]                                                 # Psi_j = E_1 C^j E_1'
            self._covariance = self._covariance + psi @ self.model.noise_covariance @ np.swapaxes(psi, 1, 2)
            variances.append(np.diagonal(self._covariance, axis1=1, axis2=2))
            matrices.append(matrices[-1] @ self._C)
        if variances:
            self.matrices = np.concatenate([self.matrices, np.stack(matrices[1:])])
            self.variances = np.concatenate([self.variances, np.stack(variances)])


# Rows of lag history kept beyond max_order before it is compacted (one copy per this many steps).
_HISTORY_SLACK = 1024


class Autoregressive(Predictor):
    """AR forecasts refitted on a sliding window, std from the fit's residuals.

    Parameters
    ----------
    dt, channels, horizons, outputs : as :class:`~predictors.interface.Predictor`
        (``outputs`` a subset of the channels).
    window : fitted window, s (the last window / dt samples of every channel); it must
        hold at least max_order (3 c + 1) + 1 samples (c = 1, or m with ``multichannel``).
    max_order : highest AR order tried (1..200); the order is chosen by ``criterion``.
    criterion : ``"aic"`` or ``"bic"`` (:func:`fit_ar`).
    refit_every : samples between fits (>= 1).
    multichannel : False: one scalar AR per channel; True: one vector AR (VAR) of all
        channels, which uses their cross-correlation (heave and pitch).

    The first fit is made when the window is full; until then the forecast is NaN. The
    s-step mean iterates the fit from the latest samples, the std is
    sqrt(diag sum_{j<s} Psi_j Sigma Psi_j') (module docstring). Gaps: a missing sample is
    replaced in the lags by the fit's own one-step forecast (and left out of the next
    fits); until the next measured sample the forecast is a (g + s)-step one from the
    last measured sample, g steps ago, with that std (for the VAR, g counts samples with
    any channel missing). A gap before the first fit is filled with the window mean.
    """

    def __init__(self, dt: float, channels: Sequence[str], horizons: Sequence[float] | np.ndarray,
                 outputs: Sequence[str] | None = None, *, window: float = 300.0, max_order: int = 30,
                 criterion: str = "aic", refit_every: int = 50, multichannel: bool = False) -> None:
        super().__init__(dt, channels, horizons, outputs)
        self._columns = self._require_channel_outputs()
        self.max_order = args.integer_in("max_order", max_order, 1, MAX_ORDER_LIMIT)
        self.criterion = args.choice("criterion", criterion, CRITERIA)
        self.refit_every = args.integer_in("refit_every", refit_every, 1)
        if not isinstance(multichannel, (bool, np.bool_)):
            raise TypeError(f"multichannel must be True or False, got {multichannel!r} "
                            f"({type(multichannel).__name__})")
        self.multichannel = bool(multichannel)
        width = self.n_channels if self.multichannel else 1
        needed = self.max_order * (3 * width + 1) + 1
        self.window = args.real_in("window", window, needed * self.dt)
        self._window_steps = int(round(self.window / self.dt))
        self._reset()

    def _reset(self) -> None:
        m, p = self.n_channels, self.max_order
        self._raw = np.full((self._window_steps, m), np.nan)            # ring buffer of samples
        self._history = np.full((p + _HISTORY_SLACK, m), np.nan)        # gaps filled, oldest first
        self._end = p                                                    # rows of _history in use
        self._since_measured = np.full(m, self._window_steps)            # g per channel
        self.model: ARModel | None = None
        self._forecasts: ARForecasts | None = None

    def _lag_vector(self) -> np.ndarray:
        """Centred lags as the model's z: (m, p) per channel, (1, p m) for the VAR."""
        z = self._history[self._end - self.max_order:self._end][::-1] - self._mean
        return z.reshape(1, -1) if self.multichannel else z.T

    def _centred_forecast(self, matrices: np.ndarray) -> np.ndarray:
        """matrices (b, S c, P) stacked over S step counts -> centred forecasts (S, m)."""
        z = self._lag_vector()
        out = (matrices @ z[:, :, None])[:, :, 0]                                       # (b, S c)
        b, c = self.model.mean.shape
        return out.reshape(b, -1, c).transpose(1, 0, 2).reshape(-1, b * c)

    def _fit(self) -> None:
        oldest_first = np.roll(self._raw, -(self.steps_seen + 1), axis=0)
        samples = oldest_first[None] if self.multichannel else oldest_first.T[:, :, None]
        self.model = fit_ar(samples, self.max_order, self.criterion)
        s_max = int(self.horizon_steps.max())
        self._forecasts = ARForecasts(self.model, s_max)
        b, c = self.model.mean.shape
        self._mean = self.model.mean.reshape(-1)
        self._unfitted = ~self.model.fitted.repeat(c)
        # (b, H c, P) and (b, c, P): the horizons' and the one-step forecast, one matmul each.
        M = self._forecasts.matrices
        self._horizon_matrices = M[self.horizon_steps].transpose(1, 0, 2, 3).reshape(b, -1, M.shape[-1])
        self._one_step = M[1] if s_max >= 1 else ARForecasts(self.model, 1).matrices[1]
        self._steady_std = np.sqrt(self._forecasts.variances[self.horizon_steps].reshape(-1, b * c))
        recent = self._history[self._end - self.max_order:self._end]
        # A gap before the first fit: the mean stands in (there was no model to forecast it).
        recent[...] = np.where(np.isnan(recent), self._mean, recent)

    def _step(self, y: np.ndarray) -> None:
        missing = np.isnan(y)
        filled = y
        if self.model is not None and missing.any():
            filled = np.where(missing, self._centred_forecast(self._one_step)[0] + self._mean, y)
        if self._end == len(self._history):
            self._history[:self.max_order] = self._history[-self.max_order:]
            self._end = self.max_order
        self._history[self._end] = filled
        self._end += 1
        self._raw[self.steps_seen % self._window_steps] = y
        self._since_measured = np.where(missing, np.minimum(self._since_measured + 1, self._window_steps), 0)
        t = self.steps_seen + 1 - self._window_steps
        if t >= 0 and t % self.refit_every == 0:
            self._fit()

    def forecast(self) -> Forecast:
        """Mean (H, k) iterated from the fit; std (H, k) from its residuals' psi weights."""
        shape = (len(self.horizons), self.n_outputs)
        if self.model is None:
            return Forecast(np.full(shape, np.nan), np.full(shape, np.nan))
        mean = self._centred_forecast(self._horizon_matrices) + self._mean
        mean[:, self._unfitted] = np.nan
        gap = self._since_measured
        if not gap.any():
            std = self._steady_std
        else:
            if self.multichannel:
                gap = np.full_like(gap, gap.max())
            # The forecast after a gap of g samples is a (g + s)-step one.
            steps = gap[None, :] + self.horizon_steps[:, None]                          # (H, m)
            self._forecasts.extend(int(steps.max()))
            variance = self._forecasts.variances.reshape(len(self._forecasts.variances), -1)
            std = np.sqrt(variance[steps, np.arange(self.n_channels)[None, :]])
        return Forecast(mean[:, self._columns], std[:, self._columns])
