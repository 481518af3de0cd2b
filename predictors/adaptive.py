"""Adaptive predictor: a bank of precomputed Kalman predictors over a grid of modal frequencies.

The papers found the filter most sensitive to the sea's modal frequency, which
is unknown at sea and drifts. Re-solving a Riccati equation every step is too
slow for an environment step, so the designs are precomputed on a grid of modal
frequencies (the caller builds them, e.g. :func:`ship_env.motion.bank.design_bank`)
and every design runs on the same measurements. Two ways to weigh them:

* ``"mmae"`` -- multiple-model adaptive estimation: each design's innovation
  likelihood updates its probability (Magill 1965); a small per-step probability
  of hopping to a neighbouring grid point (as in an IMM's Markov chain) keeps
  the bank able to follow a drifting sea instead of locking onto one design;
* ``"upcrossing"`` -- the papers' suggestion: the modal frequency estimated from
  the zero up-crossing period (:class:`predictors.modal.UpCrossingEstimator`)
  picks the two bracketing designs and interpolates linearly in log frequency.

Both keep each design's own state estimate running, so moving the weights never
needs a state hand-over between models whose states mean different things. The
forecast is the weighted mixture: mean sum w_g m_g and variance
sum w_g (s_g^2 + (m_g - mean)^2).

Cost per step: G filters of n states (about G times a single
:class:`~predictors.KalmanPredictor`), no matrix factorisation.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence

import numpy as np

from ._checks import check_batch
from .forecast import KalmanPredictor
from .modal import UpCrossingEstimator

WEIGHTINGS = ("mmae", "upcrossing")


class AdaptivePredictor:
    """Forecasts from a bank of Kalman predictors weighted by an on-line modal-frequency estimate.

    Parameters
    ----------
    predictors : G :class:`KalmanPredictor` designs, same dt, horizons, measurements (m) and
        forecast outputs (k); state sizes may differ (padded internally).
    modal_frequencies : (G,) strictly increasing modal frequency of each design, rad/s.
    weighting : "mmae" or "upcrossing" (see the module docstring).
    upcrossing : the estimator (required for "upcrossing"; optional for "mmae", where it only
        runs alongside for comparison).
    upcrossing_channel : index of the measurement fed to the up-crossing estimator.
    hop_probability : MMAE per-step probability of moving to each neighbouring grid point.
    likelihood_scale : exponent on each step's likelihood (<= 1 tempers over-confidence from
        coloured sensor noise and from a truth that lies between grid points).
    nominal_index : design used by "upcrossing" until the window holds 3 crossings
        (default: the middle of the grid).

    State (N, :attr:`state_size`): every design's estimate (G x n_max), the MMAE log
    probabilities (G), then the up-crossing estimator's state if any.
    """

    def __init__(self, predictors: Sequence[KalmanPredictor], modal_frequencies: Sequence[float],
                 weighting: str = "mmae", upcrossing: UpCrossingEstimator | None = None,
                 upcrossing_channel: int = 0, hop_probability: float = 1e-3,
                 likelihood_scale: float = 1.0, nominal_index: int | None = None) -> None:
        preds = list(predictors)
        grid = np.asarray(modal_frequencies, dtype=float)
        if len(preds) < 2 or grid.shape != (len(preds),):
            raise ValueError(f"need >= 2 predictors and one modal frequency each, got {len(preds)} and "
                             f"shape {grid.shape}")
        if not (np.all(np.isfinite(grid)) and np.all(grid > 0) and np.all(np.diff(grid) > 0)):
            raise ValueError("modal_frequencies must be positive, finite and strictly increasing (rad/s)")
        if weighting not in WEIGHTINGS:
            raise ValueError(f"weighting must be one of {WEIGHTINGS}, got {weighting!r}")
        if weighting == "upcrossing" and upcrossing is None:
            raise ValueError("weighting='upcrossing' needs an UpCrossingEstimator (upcrossing=...)")
        if not (0.0 <= hop_probability < 0.5):
            raise ValueError(f"hop_probability must lie in [0, 0.5), got {hop_probability!r}")
        if not (0.0 < likelihood_scale <= 1.0):
            raise ValueError(f"likelihood_scale must lie in (0, 1], got {likelihood_scale!r}")
        first = preds[0]
        m, k = first.filter.n_measurements, first.forecaster.n_outputs
        for i, p in enumerate(preds):
            same = (p.dt == first.dt and p.filter.n_measurements == m and p.forecaster.n_outputs == k
                    and np.array_equal(p.forecaster.horizons, first.forecaster.horizons))
            if not same:
                raise ValueError(f"predictors[{i}] differs from predictors[0] in dt, measurements, outputs "
                                 "or horizons")
        if upcrossing is not None and (not 0 <= upcrossing_channel < m or upcrossing.dt != first.dt):
            raise ValueError(f"upcrossing_channel must lie in [0, {m}) and upcrossing.dt equal {first.dt}")
        G, n = len(preds), max(p.filter.n_states for p in preds)
        H = len(first.forecaster.horizons)
        # Zero padding: padded states start at zero and stay there (zero rows and columns).
        self._F = np.zeros((G, n, n))   # closed loop (I - K H) Ad
        self._Ad = np.zeros((G, n, n))
        self._K = np.zeros((G, n, m))
        self._Hm = np.zeros((G, m, n))
        self._M = np.zeros((G, n, H * k))  # forecast matrices (x -> stacked horizons)
        self._S_inv = np.zeros((G, m, m))
        self._logdet = np.zeros(G)
        self._std = np.zeros((G, H, k))
        for g, p in enumerate(preds):
            f, ng = p.filter, p.filter.n_states
            self._F[g, :ng, :ng] = f.closed_loop
            self._Ad[g, :ng, :ng] = f.Ad
            self._K[g, :ng] = f.K
            self._Hm[g, :, :ng] = f.H
            self._M[g, :ng] = p.forecaster.matrix.T
            self._S_inv[g] = np.linalg.inv(f.S)
            self._logdet[g] = np.linalg.slogdet(f.S)[1]
            self._std[g] = p.forecaster.std
        self.grid = grid
        self._log_grid = np.log(grid)
        self.weighting = weighting
        self.upcrossing = upcrossing
        self.upcrossing_channel = int(upcrossing_channel)
        self.hop_probability = float(hop_probability)
        self.likelihood_scale = float(likelihood_scale)
        self.nominal_index = G // 2 if nominal_index is None else int(nominal_index)
        if not 0 <= self.nominal_index < G:
            raise ValueError(f"nominal_index must lie in [0, {G}), got {nominal_index!r}")
        self.dt = first.dt
        self.horizons = first.forecaster.horizons
        self.n_designs, self.n_design_states, self.n_measurements, self.n_outputs = G, n, m, k

    def with_weighting(self, weighting: str) -> "AdaptivePredictor":
        """The same bank (shared, read-only matrices) with other weights; states are interchangeable."""
        if weighting not in WEIGHTINGS:
            raise ValueError(f"weighting must be one of {WEIGHTINGS}, got {weighting!r}")
        if weighting == "upcrossing" and self.upcrossing is None:
            raise ValueError("weighting='upcrossing' needs an UpCrossingEstimator")
        other = copy.copy(self)
        other.weighting = weighting
        return other

    # ---------------------------------------------------------------- state
    @property
    def state_size(self) -> int:
        extra = 0 if self.upcrossing is None else self.upcrossing.state_size
        return self.n_designs * (self.n_design_states + 1) + extra

    def initial_state(self, n_envs: int) -> np.ndarray:
        """(N, state_size): zero estimates, uniform probabilities, empty up-crossing window."""
        G, n = self.n_designs, self.n_design_states
        x = np.zeros((int(n_envs), self.state_size))
        x[:, G * n:G * (n + 1)] = -np.log(G)
        return x

    def _split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        G, n = self.n_designs, self.n_design_states
        X = x[:, :G * n].reshape(-1, G, n)
        return X, x[:, G * n:G * (n + 1)], x[:, G * (n + 1):]

    def step(self, x_post: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Advance every design and the weights by one measurement: (N, state_size), (N, m) -> new state."""
        x = check_batch("x_post", x_post, self.state_size)
        y = check_batch("y", y, self.n_measurements)
        if x.ndim == 1 or y.ndim == 1:
            raise ValueError("x_post and y must be batched: (N, state_size) and (N, m)")
        if x.shape[0] != y.shape[0]:
            raise ValueError(f"x_post and y must have the same batch size, got {x.shape[0]} and {y.shape[0]}")
        X, logp, extra = self._split(x)
        prior = np.einsum("gij,Ngj->Ngi", self._Ad, X)
        innovation = y[:, None, :] - np.einsum("gmi,Ngi->Ngm", self._Hm, prior)
        X_new = prior + np.einsum("gim,Ngm->Ngi", self._K, innovation)
        out = np.empty_like(x)
        G, n = self.n_designs, self.n_design_states
        out[:, :G * n] = X_new.reshape(len(x), -1)
        out[:, G * n:G * (n + 1)] = self._update_log_probability(logp, innovation)
        if self.upcrossing is not None:
            out[:, G * (n + 1):] = self.upcrossing.step(extra, y[:, self.upcrossing_channel])
        return out

    def _update_log_probability(self, logp: np.ndarray, innovation: np.ndarray) -> np.ndarray:
        p = np.exp(logp - logp.max(axis=1, keepdims=True))
        p /= p.sum(axis=1, keepdims=True)
        e = self.hop_probability
        if e > 0:
            # Random walk on the grid (reflecting ends): p_i <- (1 - 2e) p_i + e (p_{i-1} + p_{i+1}).
            left = np.concatenate([p[:, :1], p[:, :-1]], axis=1)
            right = np.concatenate([p[:, 1:], p[:, -1:]], axis=1)
            p = (1 - 2 * e) * p + e * (left + right)
        quad = np.einsum("Ngm,gmk,Ngk->Ng", innovation, self._S_inv, innovation)
        logp = np.log(np.maximum(p, 1e-300)) - 0.5 * self.likelihood_scale * (quad + self._logdet)
        logp -= logp.max(axis=1, keepdims=True)
        return logp - np.log(np.exp(logp).sum(axis=1, keepdims=True))

    # -------------------------------------------------------------- outputs
    def probabilities(self, x_post: np.ndarray) -> np.ndarray:
        """(N, G) MMAE model probabilities."""
        _, logp, _ = self._split(check_batch("x_post", x_post, self.state_size).reshape(-1, self.state_size))
        p = np.exp(logp - logp.max(axis=1, keepdims=True))
        return p / p.sum(axis=1, keepdims=True)

    def upcrossing_estimate(self, x_post: np.ndarray) -> np.ndarray:
        """(N,) up-crossing modal-frequency estimate, rad/s (NaN before 3 crossings)."""
        if self.upcrossing is None:
            raise ValueError("this AdaptivePredictor has no up-crossing estimator")
        _, _, extra = self._split(check_batch("x_post", x_post, self.state_size).reshape(-1, self.state_size))
        return self.upcrossing.modal_frequency(extra)

    def weights(self, x_post: np.ndarray) -> np.ndarray:
        """(N, G) design weights used by :meth:`forecast` (each row sums to 1)."""
        if self.weighting == "mmae":
            return self.probabilities(x_post)
        w_hat = self.upcrossing_estimate(x_post)
        N, G = len(w_hat), self.n_designs
        t = np.interp(np.log(np.where(np.isfinite(w_hat), w_hat, self.grid[self.nominal_index])),
                      self._log_grid, np.arange(G, dtype=float))
        lo = np.minimum(np.floor(t).astype(int), G - 2)
        frac = t - lo
        W = np.zeros((N, G))
        W[np.arange(N), lo] = 1.0 - frac
        W[np.arange(N), lo + 1] += frac
        return W

    def modal_frequency(self, x_post: np.ndarray) -> np.ndarray:
        """(N,) the estimate the weights stand for, rad/s: exp(sum_g w_g log w_g)."""
        return np.exp(self.weights(x_post) @ self._log_grid)

    def forecast(self, x_post: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forecast mean (N, H, k) and std (N, H, k) of the mixture over the designs."""
        x = check_batch("x_post", x_post, self.state_size).reshape(-1, self.state_size)
        X, _, _ = self._split(x)
        W = self.weights(x)
        H, k = len(self.horizons), self.n_outputs
        means = np.einsum("Ngi,gif->Ngf", X, self._M).reshape(len(x), self.n_designs, H, k)
        mean = np.einsum("Ng,Nghk->Nhk", W, means)
        spread = means - mean[:, None]
        var = np.einsum("Ng,Nghk->Nhk", W, self._std[None] ** 2 + spread**2)
        return mean, np.sqrt(var)
