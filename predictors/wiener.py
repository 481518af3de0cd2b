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
decreases to the infinite-past (Wiener-Kolmogorov) limit, which :func:`ship_env.studies.bound`
shows it has reached by doubling M.

Plain arrays; no ``ship_env`` import.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import scipy.linalg

__all__ = ["FiniteMemoryWiener"]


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
        explained = np.einsum("am,am->m", rhs, solved).reshape(H, nq)
        self.target_std = np.sqrt(np.diag(R[0, :nq, :nq]))
        self.error_std = np.sqrt(np.maximum(self.target_std[None, :] ** 2 - explained, 0.0))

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
