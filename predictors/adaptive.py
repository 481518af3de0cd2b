"""Adaptive predictor: a bank of precomputed Kalman predictors over a grid of sea states.

The papers found the filter most sensitive to the sea's modal frequency, which
is unknown at sea and drifts; a realistic world does not know the significant
height either. Re-solving a Riccati equation every step is too slow for an
environment step, so the designs are precomputed on a grid -- of modal
frequencies (1-D), or of significant heights x modal frequencies (2-D, a full
product grid) -- by the caller (e.g. :func:`ship_env.motion.bank.design_bank`),
and every design runs on the same measurements. Two ways to weigh them:

* ``"mmae"`` -- multiple-model adaptive estimation: each design's innovation
  likelihood updates its probability (Magill 1965); a small per-step probability
  of hopping to a neighbouring grid point (as in an IMM's Markov chain; along
  both axes of a 2-D grid) keeps the bank able to follow a drifting sea instead
  of locking onto one design;
* ``"upcrossing"`` -- the papers' suggestion: the modal frequency estimated from
  the zero up-crossing period (:class:`predictors.modal.UpCrossingEstimator`)
  picks the two bracketing designs and interpolates linearly in log frequency
  (1-D grids only: the period says nothing about the height).

Both keep each design's own state estimate running, so moving the weights never
needs a state hand-over between models whose states mean different things. The
forecast is the weighted mixture: mean sum w_g m_g and variance
sum w_g (s_g^2 + (m_g - mean)^2). :meth:`AdaptivePredictor.modal_frequency` and
:meth:`AdaptivePredictor.hs` are the sea the weights stand for (weighted means in
log frequency and log height); :meth:`AdaptivePredictor.now` the mixture's
filtered outputs at the current time.

Starting the bank from one filter's estimate (an env's reset draws the nominal
filter's): :meth:`AdaptivePredictor.start_state` gives each design its own estimate,
the regression on the nominal's under that design's model, so that the design of the
true sea forecasts at its steady-state error from the first step. A plain copy of the
nominal estimate into every design leaves the others a start-up transient as slow as
their closed loops (60-130 s for the envs' models): measured on sea state 7 from a
nominal 5, the right design's 5 s deck-point forecast error was 4-40x its steady one
over the first minute and still 3x after it (copy), steady from the start (regression).

Cost per step (step + forecast): G filters of n states and G forecast products
(about G times a single :class:`~predictors.KalmanPredictor`), no matrix
factorisation: batched matrix products over the designs (``numpy.matmul`` on
(G, N, n) views), then the mixture's weighted sums. Measured for the envs' bank on the
default vessel ("dd963": G = 5 heights x 29 modal frequencies = 145 designs of n = 30
states, m = 3 measurements, 10 horizons x 4 outputs; one shared core,
OPENBLAS_NUM_THREADS=1) against the matched filter (one KalmanPredictor of the same
model): N = 1 env, 0.24 ms against 0.005 ms a step (~50x: Python overhead of a few
dozen array operations); N = 256 envs, 18.5 ms against 0.03 ms (~640x: the per-design
products and the (G, N, 40) forecast means are memory-bound, and the matched filter's
two BLAS calls are not). For scale: the 13-design 1-D bank it replaces in the envs
cost 0.07 ms and 4.6 ms. ``tests/test_bank_2d.py::test_default_vessel_bank_builds_learns_and_costs``
prints both.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence

import numpy as np
import scipy.linalg

from ._checks import check_batch
from ._grid import grid_hop
from .forecast import KalmanPredictor
from .modal import UpCrossingEstimator

WEIGHTINGS = ("mmae", "upcrossing")
#: :meth:`AdaptivePredictor.start_state`'s default prior: this much probability shared by the
#: designs other than the nominal one. Sure of the nominal sea (others at 1e-300) the weights
#: reach a distant design only by hops through every design between, each of which must win
#: first. Measured on sea state 3 from a nominal 5 (low signal-to-noise), envs' 145-design
#: bank, median modal-frequency error after 20 s: 12 % sure of the nominal (dd963-papers),
#: 11 % with a 1 % spread (dd963); with this 10 % spread (7e-4 a design), 3 % and 7 %; a
#: uniform prior is hardly faster (2 %, 5.5 %). The first forecasts are then 90 % the
#: nominal filter's, their std widened by the others' spread: a sea not yet known.
START_SPREAD = 0.1


def _levels(values: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Sorted distinct values (L,) and each entry's level index (G,) (exact float equality)."""
    if not (np.all(np.isfinite(values)) and np.all(values > 0)):
        raise ValueError(f"{name} must be positive and finite")
    levels, index = np.unique(values, return_inverse=True)
    return levels, index.reshape(-1)


def _start_maps(filters: list, nominal: int, n: int) -> np.ndarray:
    """(G, n_nom, n) transposed maps x_hat_nominal -> E[x_hat_g | x_hat_nominal] (see start_state).

    Design g's model as the truth, x' = Ad x + q, y = H x + v, and both steady filters on
    the same y: z = [x, x_hat_g, x_hat_nom] is a stable linear recursion whose stationary
    covariance S solves one discrete Lyapunov equation; the map is S_gn S_nn^+. Where it
    has no finite solution (a design model that is not stable) and the sizes agree, the
    design gets the copy (identity) instead.
    """
    fn = filters[nominal]
    nn = fn.n_states
    out = np.zeros((len(filters), nn, n))
    for g, fd in enumerate(filters):
        nd = fd.n_states
        if g == nominal:
            out[g, :, :nn] = np.eye(nn)
            continue
        m = fd.n_measurements
        A = np.zeros((2 * nd + nn, 2 * nd + nn))
        A[:nd, :nd] = fd.Ad
        A[nd:2 * nd, :nd] = fd.K @ fd.H @ fd.Ad
        A[nd:2 * nd, nd:2 * nd] = fd.closed_loop
        A[2 * nd:, :nd] = fn.K @ fd.H @ fd.Ad
        A[2 * nd:, 2 * nd:] = fn.closed_loop
        B = np.zeros((2 * nd + nn, nd + m))
        B[:nd, :nd] = np.eye(nd)
        B[nd:2 * nd] = np.hstack([fd.K @ fd.H, fd.K])
        B[2 * nd:] = np.hstack([fn.K @ fd.H, fn.K])
        Q = np.zeros((nd + m, nd + m))
        Q[:nd, :nd], Q[nd:, nd:] = fd.Qd, fd.R
        try:
            S = scipy.linalg.solve_discrete_lyapunov(A, B @ Q @ B.T)
            ok = bool(np.all(np.isfinite(S))) and np.max(np.abs(np.linalg.eigvals(fd.Ad))) < 1.0
        except (np.linalg.LinAlgError, ValueError):
            ok = False
        if not ok:
            if nd != nn:
                raise ValueError(f"predictors[{g}]: no stationary start map (unstable design model) and its "
                                 f"{nd} states differ from the nominal design's {nn}")
            out[g, :, :nd] = np.eye(nn)
            continue
        S_gn, S_nn = S[nd:2 * nd, 2 * nd:], S[2 * nd:, 2 * nd:]
        # Scaled least squares: states in m, rad and their rates differ by orders of magnitude.
        d = np.sqrt(np.clip(np.diag(S_nn), 0.0, None))
        d = np.where(d > 0, d, 1.0)
        X = np.linalg.lstsq(S_nn / np.outer(d, d), (S_gn / d).T, rcond=1e-12)[0]   # (nn, nd)
        out[g, :, :nd] = X / d[:, None]
    return out


class AdaptivePredictor:
    """Forecasts from a bank of Kalman predictors weighted by an on-line sea-state estimate.

    Parameters
    ----------
    predictors : G :class:`KalmanPredictor` designs, same dt, horizons, measurements (m) and
        forecast outputs (k); state sizes may differ (padded internally).
    modal_frequencies : (G,) modal frequency of each design, rad/s: strictly increasing for a
        1-D bank; with ``significant_heights``, any order.
    weighting : "mmae" or "upcrossing" (see the module docstring; "upcrossing" needs a
        single height level).
    upcrossing : the estimator (required for "upcrossing"; optional for "mmae", where it only
        runs alongside for comparison).
    upcrossing_channel : index of the measurement fed to the up-crossing estimator.
    hop_probability : MMAE per-step probability of moving to each neighbouring modal frequency
        (and, unless ``hs_hop_probability`` is given, to each neighbouring height).
    likelihood_scale : exponent on each step's likelihood (<= 1 tempers over-confidence from
        coloured sensor noise and from a truth that lies between grid points).
    nominal_index : design used by "upcrossing" until the window holds 3 crossings
        (default: the middle of the grid).
    significant_heights : (G,) significant wave height of each design, m, or None (a 1-D
        bank over modal frequencies). The pairs (height, modal frequency) must form a full
        product grid (every height with every modal frequency, once).
    hs_hop_probability : MMAE per-step probability of moving to each neighbouring height
        (default: ``hop_probability``).

    State (N, :attr:`state_size`): every design's estimate (G x n_max), the MMAE log
    probabilities (G), then the up-crossing estimator's state if any.
    """

    def __init__(self, predictors: Sequence[KalmanPredictor], modal_frequencies: Sequence[float],
                 weighting: str = "mmae", upcrossing: UpCrossingEstimator | None = None,
                 upcrossing_channel: int = 0, hop_probability: float = 1e-3,
                 likelihood_scale: float = 1.0, nominal_index: int | None = None,
                 significant_heights: Sequence[float] | None = None,
                 hs_hop_probability: float | None = None) -> None:
        preds = list(predictors)
        wm = np.asarray(modal_frequencies, dtype=float)
        if len(preds) < 2 or wm.shape != (len(preds),):
            raise ValueError(f"need >= 2 predictors and one modal frequency each, got {len(preds)} and "
                             f"shape {wm.shape}")
        G = len(preds)
        if significant_heights is None:
            if not (np.all(np.isfinite(wm)) and np.all(wm > 0) and np.all(np.diff(wm) > 0)):
                raise ValueError("modal_frequencies must be positive, finite and strictly increasing (rad/s)")
            hs, cells = None, np.arange(G).reshape(1, G)
            frequency_levels, hs_levels = wm.copy(), None
        else:
            hs = np.asarray(significant_heights, dtype=float)
            if hs.shape != (G,):
                raise ValueError(f"significant_heights must have one entry per predictor ({G}), got shape {hs.shape}")
            hs_levels, i_h = _levels(hs, "significant_heights")
            frequency_levels, i_w = _levels(wm, "modal_frequencies")
            L, F = len(hs_levels), len(frequency_levels)
            cells = np.full((L, F), -1)
            cells[i_h, i_w] = np.arange(G)
            if L * F != G or np.any(cells < 0):
                raise ValueError(f"the designs must form a full product grid of significant_heights x "
                                 f"modal_frequencies: {G} designs over {L} heights x {F} modal frequencies")
        if weighting not in WEIGHTINGS:
            raise ValueError(f"weighting must be one of {WEIGHTINGS}, got {weighting!r}")
        if weighting == "upcrossing" and upcrossing is None:
            raise ValueError("weighting='upcrossing' needs an UpCrossingEstimator (upcrossing=...)")
        if weighting == "upcrossing" and cells.shape[0] > 1:
            raise ValueError("weighting='upcrossing' estimates the modal frequency only: it needs a bank with "
                             "one significant height (use 'mmae' on a 2-D grid)")
        hs_hop = hop_probability if hs_hop_probability is None else hs_hop_probability
        for name, value in (("hop_probability", hop_probability), ("hs_hop_probability", hs_hop)):
            if not (0.0 <= value < 0.5):
                raise ValueError(f"{name} must lie in [0, 0.5), got {value!r}")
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
        n = max(p.filter.n_states for p in preds)
        H = len(first.forecaster.horizons)
        # Zero padding: padded states start at zero and stay there (zero rows and columns).
        # Stored transposed and stacked per design, for batched products on (G, N, n) views:
        # [x_post' | innovation prediction] = x_post @ [F' | (H Ad)'] + y @ [K' | 0].
        self._step_T = np.zeros((G, n, n + m))  # [(I - K H) Ad, H Ad]'
        self._K_T = np.zeros((G, m, n))
        self._M = np.zeros((G, n, H * k))      # forecast matrices (x -> stacked horizons)
        self._C_now = np.zeros((G, n, k))      # forecast outputs now (x -> C_out x)
        self._var_now = np.zeros((G, k))       # their posterior error variances
        self._white = np.zeros((G, m, m))      # innovation whitening: e' S^-1 e = |e @ W|^2
        self._logdet = np.zeros(G)
        self._std = np.zeros((G, H, k))
        for g, p in enumerate(preds):
            f, ng = p.filter, p.filter.n_states
            self._step_T[g, :ng, :ng] = f.closed_loop.T
            self._step_T[g, :ng, n:] = (f.H @ f.Ad).T
            self._K_T[g, :, :ng] = f.K.T
            self._M[g, :ng] = p.forecaster.matrix.T
            self._C_now[g, :ng] = p.forecaster.C_out.T
            C_out = p.forecaster.C_out
            self._var_now[g] = np.einsum("kn,nm,km->k", C_out, p.filter.P_post, C_out)
            # S^-1 = W W' with W = L^-T (S = L L'), so e' S^-1 e = |e @ W|^2.
            self._white[g] = np.linalg.inv(np.linalg.cholesky(f.S)).T
            self._logdet[g] = np.linalg.slogdet(f.S)[1]
            self._std[g] = p.forecaster.std
        self._var = (self._std**2).reshape(G, H * k)
        L, F = cells.shape
        self.nominal_index = int(cells[L // 2, F // 2]) if nominal_index is None else int(nominal_index)
        if not 0 <= self.nominal_index < G:
            raise ValueError(f"nominal_index must lie in [0, {G}), got {nominal_index!r}")
        self._start_T = _start_maps([p.filter for p in preds], self.nominal_index, n)   # (G, n_nom, n)
        self.modal_frequencies = wm
        self.significant_heights = hs
        #: (G,) per-design modal frequencies (for a 1-D bank: the grid), rad/s.
        self.grid = wm
        self.frequency_levels = frequency_levels
        self.hs_levels = hs_levels
        self.grid_shape = cells.shape            # (heights, modal frequencies); (1, G) for 1-D
        self._cells = cells                      # (L, F) design index of each grid cell
        self._identity = bool(np.array_equal(cells.reshape(-1), np.arange(G)))
        self._log_wm = np.log(wm)
        self._log_hs = None if hs is None else np.log(hs)
        self._log_grid = np.log(frequency_levels)
        self.weighting = weighting
        self.upcrossing = upcrossing
        self.upcrossing_channel = int(upcrossing_channel)
        self.hop_probability = float(hop_probability)
        self.hs_hop_probability = float(hs_hop)
        self.likelihood_scale = float(likelihood_scale)
        self.dt = first.dt
        self.horizons = first.forecaster.horizons
        self.n_designs, self.n_design_states, self.n_measurements, self.n_outputs = G, n, m, k
        for a in (self._step_T, self._K_T, self._M, self._C_now, self._var_now, self._white, self._logdet, self._std,
                  self._var, self._start_T):
            a.setflags(write=False)

    def with_weighting(self, weighting: str) -> "AdaptivePredictor":
        """The same bank (shared, read-only matrices) with other weights; states are interchangeable."""
        if weighting not in WEIGHTINGS:
            raise ValueError(f"weighting must be one of {WEIGHTINGS}, got {weighting!r}")
        if weighting == "upcrossing" and self.upcrossing is None:
            raise ValueError("weighting='upcrossing' needs an UpCrossingEstimator")
        if weighting == "upcrossing" and self.grid_shape[0] > 1:
            raise ValueError("weighting='upcrossing' needs a bank with one significant height")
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

    def start_state(self, x_hat: np.ndarray, log_probabilities: np.ndarray | None = None) -> np.ndarray:
        """(N, state_size) the bank started from the nominal design's estimate ``x_hat`` (N, n_nominal).

        Design g starts from E[x_hat_g | x_hat], the regression of its own steady estimate on
        the nominal's in their joint stationary law with design g's model as the truth (one
        discrete Lyapunov equation per design, solved at construction): if g is the sea, its
        estimate starts where its filter would be, and the weights can move at once. Copying
        x_hat into every design instead leaves each design a start-up transient as slow as
        its closed loop (60-130 s for the envs' models), during which its forecasts are
        several times worse than its steady ones. ``log_probabilities`` (G,) or (N, G): the
        MMAE prior (default: 1 - :data:`START_SPREAD` on the nominal design, the rest shared
        by the others); the up-crossing window starts empty.
        """
        nn = self._start_T.shape[1]
        x_hat = check_batch("x_hat", x_hat, nn).reshape(-1, nn)
        N, G, n = len(x_hat), self.n_designs, self.n_design_states
        x = self.initial_state(N)
        np.matmul(x_hat, self._start_T, out=x[:, :G * n].reshape(N, G, n).transpose(1, 0, 2))
        if log_probabilities is None:
            log_probabilities = np.full(G, np.log(START_SPREAD / (G - 1)))
            log_probabilities[self.nominal_index] = np.log1p(-START_SPREAD)
        lp = np.asarray(log_probabilities, dtype=float)
        if lp.shape not in ((G,), (N, G)) or not np.all(lp < np.inf):
            raise ValueError(f"log_probabilities must have shape ({G},) or ({N}, {G}) and no +inf, got {lp.shape}")
        lp = np.broadcast_to(lp, (N, G))
        x[:, G * n:G * (n + 1)] = lp - lp.max(axis=1, keepdims=True)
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
        G, n, N = self.n_designs, self.n_design_states, len(x)
        out = np.empty_like(x)
        # (G, N, n + m): the closed-loop update without its y term, and H Ad x (the prediction of y).
        Z = np.matmul(X.transpose(1, 0, 2), self._step_T)
        new = out[:, :G * n].reshape(N, G, n).transpose(1, 0, 2)
        np.add(Z[..., :n], np.matmul(y, self._K_T), out=new)
        innovation = y - Z[..., n:]                                  # (G, N, m)
        out[:, G * n:G * (n + 1)] = self._update_log_probability(logp, innovation)
        if self.upcrossing is not None:
            out[:, G * (n + 1):] = self.upcrossing.step(extra, y[:, self.upcrossing_channel])
        return out

    def _hop(self, p: np.ndarray) -> np.ndarray:
        """One step of the random walk on the grid (reflecting ends), along each axis:
        p_i <- (1 - 2e) p_i + e (p_{i-1} + p_{i+1}) (the one walk of predictors._grid)."""
        L, F = self.grid_shape
        cells = p if self._identity else p[:, self._cells.reshape(-1)]
        flat = grid_hop(cells, (L, F), self.hop_probability, self.hs_hop_probability)
        if self._identity:
            return flat
        out = np.empty_like(flat)
        out[:, self._cells.reshape(-1)] = flat
        return out

    def _update_log_probability(self, logp: np.ndarray, innovation: np.ndarray) -> np.ndarray:
        """logp (N, G), innovation (G, N, m) -> the new normalised log probabilities (N, G)."""
        p = np.exp(logp - logp.max(axis=1, keepdims=True))
        p /= p.sum(axis=1, keepdims=True)
        p = self._hop(p)
        white = np.matmul(innovation, self._white)                   # (G, N, m)
        quad = np.einsum("gNm,gNm->Ng", white, white)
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
        N, F = len(w_hat), self.grid_shape[1]
        nominal = self.modal_frequencies[self.nominal_index]
        t = np.interp(np.log(np.where(np.isfinite(w_hat), w_hat, nominal)), self._log_grid,
                      np.arange(F, dtype=float))
        lo = np.minimum(np.floor(t).astype(int), F - 2)
        frac = t - lo
        cells = self._cells[0]
        W = np.zeros((N, self.n_designs))
        W[np.arange(N), cells[lo]] = 1.0 - frac
        W[np.arange(N), cells[lo + 1]] += frac
        return W

    def modal_frequency(self, x_post: np.ndarray) -> np.ndarray:
        """(N,) the modal frequency the weights stand for, rad/s: exp(sum_g w_g log w_g)."""
        return np.exp(self.weights(x_post) @ self._log_wm)

    def hs(self, x_post: np.ndarray) -> np.ndarray:
        """(N,) the significant height the weights stand for, m: exp(sum_g w_g log Hs_g) (2-D banks)."""
        if self._log_hs is None:
            raise ValueError("this AdaptivePredictor has no significant heights (a 1-D bank over modal "
                             "frequencies): build it with significant_heights=...")
        return np.exp(self.weights(x_post) @ self._log_hs)

    def now(self, x_post: np.ndarray) -> np.ndarray:
        """(N, k) the mixture's posterior mean of the forecast outputs now: sum_g w_g C_out,g x_g."""
        return self.now_with_std(x_post)[0]

    def now_with_std(self, x_post: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, k) mean and (N, k) std of the mixture's posterior of the forecast outputs now:
        each design's posterior variance plus the spread of the designs' means, weighted."""
        x = check_batch("x_post", x_post, self.state_size).reshape(-1, self.state_size)
        X, _, _ = self._split(x)
        return self._now_with_std(X, self.weights(x))

    def _now_with_std(self, X: np.ndarray, W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        per_design = np.matmul(X.transpose(1, 0, 2), self._C_now)   # (G, N, k)
        mean = np.einsum("Ng,gNk->Nk", W, per_design)
        var = W @ self._var_now + np.einsum("Ng,gNk->Nk", W, (per_design - mean[None]) ** 2)
        return mean, np.sqrt(var)

    def forecast_and_now(self, x_post: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`forecast` and :meth:`now_with_std` in one call (the weights computed once):
        the same numbers, bit for bit, for the calibrated wave field's every step."""
        x = check_batch("x_post", x_post, self.state_size).reshape(-1, self.state_size)
        X, _, _ = self._split(x)
        W = self.weights(x)
        return (*self._forecast(X, W, len(x)), *self._now_with_std(X, W))

    def forecast(self, x_post: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forecast mean (N, H, k) and std (N, H, k) of the mixture over the designs."""
        x = check_batch("x_post", x_post, self.state_size).reshape(-1, self.state_size)
        X, _, _ = self._split(x)
        return self._forecast(X, self.weights(x), len(x))

    def _forecast(self, X: np.ndarray, W: np.ndarray, N: int) -> tuple[np.ndarray, np.ndarray]:
        H, k = len(self.horizons), self.n_outputs
        means = np.matmul(X.transpose(1, 0, 2), self._M)                      # (G, N, H k)
        mean = np.einsum("Ng,gNf->Nf", W, means)                              # (N, H k)
        # sum_g w_g (s_g^2 + (m_g - mean)^2) = W s^2 + (W m^2 - mean^2), rows of W summing
        # to 1; the spread (second term) is >= 0, clipped against rounding.
        spread = np.einsum("Ng,gNf->Nf", W, means * means) - mean * mean
        var = W @ self._var + np.maximum(spread, 0.0)
        return mean.reshape(N, H, k), np.sqrt(var).reshape(N, H, k)
