"""The optimal linear predictor of a stationary process from a finite past of noisy measurements.

Given the autocovariance of a zero-mean stationary vector process ``w(t) = [q(t), s(t)]``
(targets q, the measured signals s) and of the measurement noise ``n(t)``, with
``y(t) = s(t) + n(t)``, the linear minimum-mean-square-error forecast of ``q(t + h)``
from ``y(t), y(t - 1), ..., y(t - M + 1)`` is (Wiener 1949, Kolmogorov 1941; here the
finite-memory, discrete form, i.e. the normal equations)

    q_hat(t + h) = sum_j W_h[j] y(t - j),   W = Sigma_qy Sigma_yy^{-1},

    Sigma_yy[i, j] = E y(t - i) y(t - j)^T = R_ss(j - i) + R_nn(j - i)    (block Toeplitz),
    Sigma_qy[j]    = E q(t + h) y(t - j)^T  = R_qs(h + j),

with the error covariance ``R_qq(0) - Sigma_qy Sigma_yy^{-1} Sigma_yq``. For Gaussian
processes no predictor from the same M measurements does better; as M grows the error
decreases to the infinite-past (Wiener-Kolmogorov) limit (the envs' 40 s are within 1 % of
60 s at every horizon: docs/worlds.md).

Plain arrays; no ``ship_env`` import.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import scipy.linalg

from ._grid import grid_hop

__all__ = ["FiniteMemoryWiener", "WienerBank"]


class FiniteMemoryWiener:
    """Weights and error of the optimal linear predictor from the last ``memory`` measurements.

    Parameters
    ----------
    autocov
        (K, p, p) ``R(k) = E w(t + k) w(t)^T`` for lags k = 0 .. K - 1 of the signal
        ``w = [q, s]``: its first ``n_targets`` components are the targets q, the rest
        (m = p - n_targets) the measured signals s. K must exceed ``memory - 1 + max(horizon_steps)``.
    noise_autocov
        (Kn, m, m) the measurement noise's autocovariance for lags 0 .. Kn - 1 (zero
        beyond; Kn = 1 for white noise).
    n_targets
        how many of w's components are targets.
    horizon_steps
        forecast horizons in steps, >= 0, increasing.
    memory
        M, how many past measurement vectors (now included) the forecast uses, >= 1.

    Attributes
    ----------
    weights
        (H, n_targets, M, m): ``q_hat(t + h_k) = sum_j weights[k, :, j] @ y(t - j)``.
    error_std
        (H, n_targets) the forecast error's standard deviation, in the targets' units.
    error_cov
        (H, n_targets, n_targets) the forecast errors' covariance.
    target_std
        (n_targets,) the targets' standard deviation.
    """

    def __init__(self, autocov: np.ndarray, noise_autocov: np.ndarray, n_targets: int,
                 horizon_steps: Sequence[int], memory: int) -> None:
        R = np.asarray(autocov, dtype=float)
        if R.ndim != 3 or R.shape[1] != R.shape[2]:
            raise ValueError(f"autocov must have shape (K, p, p), got {R.shape}")
        p = R.shape[1]
        if not (isinstance(n_targets, (int, np.integer)) and 1 <= n_targets < p):
            raise ValueError(f"n_targets = {n_targets!r} must be an integer in [1, {p - 1}]")
        m = p - int(n_targets)
        Rn = np.asarray(noise_autocov, dtype=float)
        if Rn.ndim != 3 or Rn.shape[1:] != (m, m):
            raise ValueError(f"noise_autocov must have shape (Kn, {m}, {m}), got {Rn.shape}")
        steps = np.asarray(horizon_steps)
        if steps.ndim != 1 or steps.size == 0 or not np.issubdtype(steps.dtype, np.integer) \
                or np.any(steps < 0) or np.any(np.diff(steps) <= 0):
            raise ValueError(f"horizon_steps must be increasing integers >= 0, got {horizon_steps!r}")
        if not (isinstance(memory, (int, np.integer)) and memory >= 1):
            raise ValueError(f"memory = {memory!r} must be an integer >= 1")
        M = int(memory)
        if R.shape[0] < M + int(steps[-1]):
            raise ValueError(f"autocov holds {R.shape[0]} lags; memory = {M} with horizons up to "
                             f"{int(steps[-1])} steps needs at least {M + int(steps[-1])}")
        nq = int(n_targets)
        self.memory, self.n_targets, self.n_measured = M, nq, m
        self.horizon_steps = steps.astype(int)
        Rss = R[:, nq:, nq:]
        Rnn = np.zeros((M, m, m))
        kn = min(M, Rn.shape[0])
        Rnn[:kn] = Rn[:kn]
        # Sigma_yy[i, j] = Ryy(j - i): lag k >= 0 above the diagonal, its transpose below.
        Ryy = Rss[:M] + Rnn
        lag = np.arange(M)[None, :] - np.arange(M)[:, None]                  # (M, M) j - i
        blocks = np.where((lag >= 0)[..., None, None], Ryy[np.abs(lag)],
                          np.swapaxes(Ryy[np.abs(lag)], -1, -2))             # (M, M, m, m)
        sigma_yy = blocks.transpose(0, 2, 1, 3).reshape(M * m, M * m)
        # Sigma_qy[h][:, j] = R_qs(h + j): (H, nq, M, m)
        j = np.arange(M)
        sigma_qy = R[self.horizon_steps[:, None] + j[None, :], :nq, nq:]      # (H, M, nq, m)
        rhs = sigma_qy.transpose(1, 3, 0, 2).reshape(M * m, -1)              # (M m, H nq)
        factor = scipy.linalg.cho_factor(sigma_yy, lower=True)
        solved = scipy.linalg.cho_solve(factor, rhs)                          # Sigma_yy^{-1} Sigma_yq
        H = self.horizon_steps.size
        self.weights = solved.reshape(M, m, H, nq).transpose(2, 3, 0, 1).copy()
        r3, s3 = rhs.reshape(M * m, H, nq), solved.reshape(M * m, H, nq)
        self.error_cov = R[0, :nq, :nq][None] - np.einsum("ahq,ahp->hqp", r3, s3)
        self.target_std = np.sqrt(np.diag(R[0, :nq, :nq]))
        self.error_std = np.sqrt(np.maximum(np.einsum("hqq->hq", self.error_cov), 0.0))

    def predict(self, measurements: np.ndarray) -> np.ndarray:
        """Forecasts from a record: (n, T, m) measurements -> (n, T, H, n_targets).

        Row t is the forecast issued at step t (for t + h); rows t < memory - 1 are NaN
        (their past is not in the record).
        """
        y = np.asarray(measurements, dtype=float)
        if y.ndim != 3 or y.shape[2] != self.n_measured:
            raise ValueError(f"measurements must have shape (n, T, {self.n_measured}), got {y.shape}")
        n, T, m = y.shape
        M = self.memory
        out = np.full((n, T, self.horizon_steps.size, self.n_targets), np.nan)
        if T < M:
            return out
        # windows[:, t, j] = y(t + M - 1 - j): the past of the forecast issued at t + M - 1.
        windows = np.lib.stride_tricks.sliding_window_view(y, M, axis=1)[..., ::-1]  # (n, T-M+1, m, M)
        out[:, M - 1:] = np.einsum("ntmj,hqjm->nthq", windows, self.weights, optimize=True)
        return out


class WienerBank:
    """The sea estimated on line: optimal predictors of a grid of seas, weighted by their likelihoods.

    Each design g is a :class:`FiniteMemoryWiener` of one sea (heights x modal frequencies,
    heights major) whose targets are the k forecast quantities followed by the m
    measurements themselves (signal and noise), at horizon steps 0, 1 and the forecast
    horizons: its one-step forecast of the measurements gives the innovation
    ``y(t + 1) - y_hat_g``, whose Gaussian likelihood (its covariance: the design's
    one-step error covariance of the measurements) updates the design's
    probability (multiple-model adaptive estimation, Magill 1965), with a small per-step
    probability of hopping to a neighbouring design along each grid axis (as
    :class:`~predictors.adaptive.AdaptivePredictor` does) so a drifting sea can be followed.
    Every design reads the same past (a finite-memory predictor has no state of its own),
    so the bank's state is one measurement history plus G log-probabilities, and a design
    can take over at any step without a transient. The forecast mean is the most probable
    design's (mixing all G would cost G forecast products a step); its variance the
    probability-weighted mean of the designs' (the sea's uncertainty in the std).

    State (N, M m + G): the last M measurements, newest first, then the log-probabilities.
    Likelihoods count only once the history is full.
    """

    def __init__(self, designs: Sequence[FiniteMemoryWiener], n_quantities: int, horizon_steps: Sequence[int],
                 grid_shape: tuple[int, int], significant_heights: np.ndarray,
                 modal_frequencies: np.ndarray, nominal_index: int, hop_probability: float = 1e-3) -> None:
        if not designs:
            raise ValueError("designs must hold at least one FiniteMemoryWiener")
        G = len(designs)
        first = designs[0]
        M, m, k = first.memory, first.n_measured, int(n_quantities)
        if first.n_targets != k + m:
            raise ValueError(f"each design's targets must be the {k} quantities then the {m} measurements, "
                             f"got n_targets = {first.n_targets}")
        steps = [int(h) for h in horizon_steps]
        index = {int(h): j for j, h in enumerate(first.horizon_steps)}
        if 0 not in index or 1 not in index or any(h not in index for h in steps):
            raise ValueError(f"each design needs horizon steps 0, 1 and {steps}, got {list(first.horizon_steps)}")
        if int(np.prod(grid_shape)) != G:
            raise ValueError(f"grid_shape {grid_shape} does not hold {G} designs")
        if not 0 <= nominal_index < G:
            raise ValueError(f"nominal_index = {nominal_index!r} is outside the valid range [0, {G})")
        if not 0.0 <= hop_probability < 0.5:
            raise ValueError(f"hop_probability = {hop_probability!r} is outside the valid range [0, 0.5)")
        cols = [index[0]] + [index[h] for h in steps]
        one = index[1]
        # (M m, G (1 + H) k): forecasts of the quantities now and at each horizon, design-major.
        self._forecast = np.stack([d.weights[cols][:, :k].transpose(2, 3, 0, 1).reshape(M * m, -1)
                                   for d in designs])                          # (G, M m, (1 + H) k)
        # (M m, G m): every design's one-step forecast of the measured signals.
        self._one_step = np.concatenate([d.weights[one, k:].transpose(1, 2, 0).reshape(M * m, m)
                                         for d in designs], axis=1)
        S = np.stack([d.error_cov[one, k:, k:] for d in designs])                # (G, m, m)
        self._white = np.linalg.inv(np.linalg.cholesky(S)).transpose(0, 2, 1)   # e S^-1 e' = |e @ W|^2
        self._logdet = np.linalg.slogdet(S)[1]
        self._std = np.stack([d.error_std[cols][:, :k] for d in designs])       # (G, 1 + H, k)
        self._var = (self._std**2).reshape(G, -1)
        self.memory, self.n_measurements, self.n_quantities = M, m, k
        self.n_designs, self.grid_shape = G, (int(grid_shape[0]), int(grid_shape[1]))
        self.nominal_index = int(nominal_index)
        self.hop_probability = float(hop_probability)
        self.significant_heights = np.asarray(significant_heights, dtype=float)
        self.modal_frequencies = np.asarray(modal_frequencies, dtype=float)
        self.state_size = M * m + G + 1

    def initial_state(self, n_envs: int) -> np.ndarray:
        """(N, state_size): an empty history (age 0), all probability on the nominal design but a 10 % spread."""
        G = self.n_designs
        x = np.zeros((int(n_envs), self.state_size))
        logp = np.full(G, np.log(0.1 / max(G - 1, 1)))
        logp[self.nominal_index] = np.log(0.9) if G > 1 else 0.0
        x[:, self.memory * self.n_measurements:-1] = logp
        return x

    def step(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """(N, state_size), (N, m) -> the new state: innovations, probabilities, history."""
        Mm, m, G = self.memory * self.n_measurements, self.n_measurements, self.n_designs
        history, logp, age = x[:, :Mm], x[:, Mm:Mm + G], x[:, -1]
        out = np.empty_like(x)
        innovation = y[:, None, :] - (history @ self._one_step).reshape(len(x), G, m)        # (N, G, m)
        white = np.einsum("Ngm,gmj->Ngj", innovation, self._white)
        loglik = -0.5 * (np.einsum("Ngj,Ngj->Ng", white, white) + self._logdet)
        p = _normalised(logp)
        p = grid_hop(p, self.grid_shape, self.hop_probability)
        full = (age >= self.memory)[:, None]
        new = np.log(np.maximum(p, 1e-300)) + np.where(full, loglik, 0.0)
        new -= new.max(axis=1, keepdims=True)
        out[:, Mm:Mm + G] = new - np.log(np.exp(new).sum(axis=1, keepdims=True))
        out[:, :m] = y
        out[:, m:Mm] = history[:, :-m]
        out[:, -1] = age + 1
        return out

    def forecast(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forecast mean (the most probable design's) and std (the designs' variances weighted by
        their probabilities), each (N, 1 + H, k) (horizon 0 = now)."""
        Mm, G, k = self.memory * self.n_measurements, self.n_designs, self.n_quantities
        best = np.argmax(x[:, Mm:Mm + G], axis=1)
        mean = np.empty((len(x), self._std.shape[1] * k))
        for g in np.unique(best):                       # envs grouped by design: a few products a step
            rows = np.flatnonzero(best == g)
            mean[rows] = x[rows, :Mm] @ self._forecast[g]
        std = np.sqrt(_normalised(x[:, Mm:Mm + G]) @ self._var)
        return mean.reshape(len(x), -1, k), std.reshape(len(x), -1, k)

    def probabilities(self, x: np.ndarray) -> np.ndarray:
        """(N, G) the designs' probabilities."""
        Mm = self.memory * self.n_measurements
        return _normalised(x[:, Mm:Mm + self.n_designs])

    def hs(self, x: np.ndarray) -> np.ndarray:
        """(N,) the significant height the probabilities stand for (weighted mean of log Hs), m."""
        return np.exp(self.probabilities(x) @ np.log(self.significant_heights))

    def modal_frequency(self, x: np.ndarray) -> np.ndarray:
        """(N,) the modal frequency the probabilities stand for (weighted mean in log), rad/s."""
        return np.exp(self.probabilities(x) @ np.log(self.modal_frequencies))


def _normalised(logp: np.ndarray) -> np.ndarray:
    p = np.exp(logp - logp.max(axis=1, keepdims=True))
    return p / p.sum(axis=1, keepdims=True)
