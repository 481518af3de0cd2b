"""Forecast-error curves: theory (OTC 4388 Figs. 2-3) and Monte Carlo checks.

Curves are rms forecast error as a percentage of rms motion against forecast
time, the papers' measure of predictability.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg

from ._checks import as_matrix, as_psd, as_square
from .discretize import van_loan
from .forecast import Forecaster, KalmanPredictor


def theoretical_error_pct(A: np.ndarray, BBt: np.ndarray, C_out: np.ndarray,
                          horizons: Sequence[float] | np.ndarray,
                          P_est: np.ndarray | None = None) -> np.ndarray:
    """(H, k) rms forecast error in % of rms motion for x' = A x + B w1, BBt = B B'.

    horizons in s. P_est (n, n) is the state-estimate error covariance;
    None means perfect state knowledge (P = 0), the papers' Figs. 2-3 upper
    bound on predictability. A must be stable (the reference is the
    stationary rms).
    """
    n = np.shape(A)[0]
    P = np.zeros((n, n)) if P_est is None else P_est
    return Forecaster(A, BBt, C_out, horizons, P).error_pct()


def mismatched_error_pct(predictor: KalmanPredictor, A_true: np.ndarray, BBt_true: np.ndarray,
                         H_true: np.ndarray, R_true: np.ndarray, C_true: np.ndarray) -> np.ndarray:
    """(H, k) exact rms forecast error in % of rms motion when the data follow another model.

    The papers' sensitivity study (design on one sea, run on another) without
    Monte Carlo. The truth x' = A_true x + B w1 (BBt_true = B B', n_t states)
    is measured as y = H_true x + v, v ~ N(0, R_true), every ``predictor.dt``
    s; ``C_true`` (k, n_t) gives the truth's version of the predictor's
    forecast outputs (same k, same order). Truth state and filter estimate
    form one linear system whose stationary covariance (a discrete Lyapunov
    equation) gives the error of every forecast. With the design model as
    truth this equals ``predictor.forecaster.error_pct()``. A_true must be stable.
    """
    A_t = as_square("A_true", A_true)
    nt = A_t.shape[0]
    BBt_t = as_psd("BBt_true", BBt_true, nt)
    kf, fc = predictor.filter, predictor.forecaster
    H_t = as_matrix("H_true", H_true, (kf.n_measurements, nt))
    R_t = as_psd("R_true", R_true, kf.n_measurements)
    C_t = as_matrix("C_true", C_true, (fc.n_outputs, nt))
    if np.max(np.linalg.eigvals(A_t).real) >= 0:
        raise ValueError("A_true must be stable (all eigenvalues in the left half plane)")
    Ad_t, Qd_t = van_loan(A_t, BBt_t, predictor.dt)
    nd = kf.n_states
    # z_{k+1} = T z_k + G q_k + J v_{k+1}, z = [x_true; x_hat], because
    # x_hat_{k+1} = F x_hat_k + K (H_true x_{k+1} + v_{k+1}).
    KH = kf.K @ H_t
    T = np.block([[Ad_t, np.zeros((nt, nd))], [KH @ Ad_t, kf.closed_loop]])
    G = np.vstack([np.eye(nt), KH])
    J = np.vstack([np.zeros((nt, kf.n_measurements)), kf.K])
    Sigma = scipy.linalg.solve_discrete_lyapunov(T, G @ Qd_t @ G.T + J @ R_t @ J.T)
    Sigma = 0.5 * (Sigma + Sigma.T)
    pairs = [van_loan(A_t, BBt_t, h) for h in fc.horizons]
    M_d = fc.matrix.reshape(len(fc.horizons), fc.n_outputs, nd)        # C_out e^{A_d T}
    var = np.empty((len(fc.horizons), fc.n_outputs))
    for h, (Phi_t, Q_t) in enumerate(pairs):
        L = np.hstack([C_t @ Phi_t, -M_d[h]])
        var[h] = np.diag(L @ Sigma @ L.T) + np.diag(C_t @ Q_t @ C_t.T)
    ref = np.diag(C_t @ Sigma[:nt, :nt] @ C_t.T)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ref > 0, 100.0 * np.sqrt(np.clip(var, 0.0, None) / ref), np.nan)


def monte_carlo_error_pct(truth_outputs: np.ndarray, forecasts: np.ndarray,
                          horizon_steps: Sequence[int] | np.ndarray, skip: int = 0,
                          return_stderr: bool = False
                          ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Empirical rms forecast error in % of the empirical rms of the truth.

    Parameters
    ----------
    truth_outputs : (N, T, k)
        True outputs at steps 0..T-1 of N independent records.
    forecasts : (N, T, H, k)
        Forecast means *made* at step t (from data up to t) for step
        t + horizon_steps[h].
    horizon_steps : (H,)
        Horizons in samples, integers >= 0, each < T - skip.
    skip
        Steps to discard at the start (the filter transient); both the error
        and the reference rms use steps >= skip only.
    return_stderr
        Also return the standard error of each percentage, from the spread
        across the N records (independent, unlike samples within one record)
        by the delta method; needs N >= 2.

    Returns
    -------
    (H, k) array, and the (H, k) standard errors if asked
        The rms is taken about zero, as the papers do for zero-mean motions.
    """
    truth = np.asarray(truth_outputs, dtype=float)
    fc = np.asarray(forecasts, dtype=float)
    if truth.ndim != 3:
        raise ValueError(f"truth_outputs must have shape (N, T, k), got {truth.shape}")
    N, T, k = truth.shape
    steps = np.atleast_1d(np.asarray(horizon_steps))
    if steps.ndim != 1 or steps.size == 0 or not np.issubdtype(steps.dtype, np.integer):
        raise ValueError(f"horizon_steps must be a 1-D sequence of integers, got {steps!r}")
    H = steps.size
    if fc.shape != (N, T, H, k):
        raise ValueError(f"forecasts must have shape (N, T, H, k) = {(N, T, H, k)}, got {fc.shape}")
    if not (isinstance(skip, (int, np.integer)) and 0 <= skip < T):
        raise ValueError(f"skip must be an integer in [0, {T}), got {skip!r}")
    if np.any(steps < 0) or np.any(steps >= T - skip):
        raise ValueError(f"horizon_steps must lie in [0, {T - skip}) (T - skip), got {steps.tolist()}")
    if return_stderr and N < 2:
        raise ValueError("return_stderr needs at least 2 records (N >= 2)")

    ref_ms = np.mean(truth[:, skip:] ** 2, axis=1)                       # (N, k)
    err_ms = np.empty((N, H, k))
    for h, s in enumerate(steps):
        # The forecast made at t targets t + s: pair fc[:, t] with truth[:, t + s].
        e = truth[:, skip + s:] - fc[:, skip:T - s, h]
        err_ms[:, h] = np.mean(e ** 2, axis=1)
    a = err_ms.mean(axis=0)                                              # (H, k)
    b = ref_ms.mean(axis=0)                                              # (k,)
    with np.errstate(divide="ignore", invalid="ignore"):
        pct = 100.0 * np.sqrt(a / b)
    if not return_stderr:
        return pct
    # Delta method on log(pct) = (log a - log b) / 2, with the variances of
    # the record means estimated from the N independent records.
    da = (err_ms - a) / a                                                 # (N, H, k)
    db = (ref_ms - b) / b                                                 # (N, k)
    var_log = np.var(da - db[:, None, :], axis=0, ddof=1) / N
    return pct, 0.5 * pct * np.sqrt(var_log)


def predictable_horizon(horizons: Sequence[float] | np.ndarray, error_pct: np.ndarray,
                        threshold: float = 50.0) -> float | np.ndarray:
    """First horizon (s) at which an error curve reaches ``threshold`` %.

    horizons : (H,) increasing forecast times, s. error_pct : (H,) or (H, k).
    Linear interpolation between the bracketing horizons; ``horizons[0]`` if
    the curve starts at or above the threshold; inf if it never reaches it.
    Returns a float for a 1-D curve, a (k,) array for (H, k).
    """
    h = np.asarray(horizons, dtype=float)
    e = np.asarray(error_pct, dtype=float)
    if h.ndim != 1 or h.size == 0 or np.any(np.diff(h) <= 0):
        raise ValueError("horizons must be a non-empty strictly increasing 1-D sequence (s)")
    if e.shape[:1] != h.shape or e.ndim not in (1, 2):
        raise ValueError(f"error_pct must have shape ({h.size},) or ({h.size}, k), got {e.shape}")
    curves = e.reshape(h.size, -1)
    result = np.full(curves.shape[1], np.inf)
    for j in range(curves.shape[1]):
        above = np.flatnonzero(curves[:, j] >= threshold)
        if above.size == 0:
            continue
        i = above[0]
        if i == 0:
            result[j] = h[0]
        else:
            e0, e1 = curves[i - 1, j], curves[i, j]
            result[j] = h[i - 1] + (threshold - e0) * (h[i] - h[i - 1]) / (e1 - e0)
    return float(result[0]) if e.ndim == 1 else result
