"""On-line modal-frequency estimation from the zero up-crossing period of a measured motion.

Triantafyllou & Athans (1981) and Triantafyllou & Bodson (1982) suggest estimating
the sea's modal frequency at sea from the average zero up-crossing period. The
period a sensor sees is not the wave spectrum's (Tz = 0.710 Tp for Bretschneider):
it is the *response's*, in *encounter* frequency, after the ship's own filtering
and after the sensor noise, so the mapping Tz -> modal frequency must come from
the model family in use. This module takes that mapping as a plain calibration
table (arrays built by the caller, e.g. :func:`ship_env.motion.bank.modal_calibration`)
and needs nothing but numpy.

The measured channel is first low-passed (a critically damped second-order
filter, exactly discretized with the input held over each sample) so that the
12 rad/s hull vibration and white sensor noise do not add spurious crossings;
the calibration must include the same low-pass (Rice: Tz = 2 pi sqrt(m0/m2) of
the *filtered* signal). Up-crossings are located to sub-sample precision by
linear interpolation; the estimate over a sliding window is
(t_last - t_first) / (crossings - 1), which, unlike window / count, has no
edge quantisation.

Everything is batched over N environments and the whole estimator state is one
float array (N, state_size), so it can sit inside a larger flat filter state.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from ._checks import check_batch


def lowpass_matrices(lowpass_frequency: float) -> tuple[np.ndarray, np.ndarray]:
    """(A (2, 2), B (2,)) of the continuous low-pass wc^2 / (s + wc)^2 (state: output, its rate).

    Exposed so that a calibration can put exactly the estimator's filter behind the model.
    """
    wc = float(lowpass_frequency)
    return np.array([[0.0, 1.0], [-wc * wc, -2.0 * wc]]), np.array([0.0, wc * wc])


class UpCrossingEstimator:
    """Sliding-window zero up-crossing period and modal frequency, batched.

    Parameters
    ----------
    dt : sample interval, s.
    window_s : length of the sliding window, s (longer: less variance, slower tracking).
    calibration_period : (G,) up-crossing periods Tz, s, of the low-passed channel ...
    calibration_modal_frequency : (G,) ... at these modal frequencies, rad/s. Tz must be
        strictly monotone in the modal frequency (the caller checks its channel is usable).
    lowpass_frequency : corner of the critically damped low-pass, rad/s (must match the
        calibration).
    capacity : most up-crossings kept per window (default: window / (4 dt), far above any
        wave-band rate).

    State layout (per environment, see :attr:`state_size`): low-pass states (2), previous
    filtered value, clock (s), count, head, then ``capacity`` crossing times (s).
    """

    def __init__(self, dt: float, window_s: float, calibration_period: np.ndarray,
                 calibration_modal_frequency: np.ndarray, lowpass_frequency: float = 2.0,
                 capacity: int | None = None) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a finite time step > 0 s, got {dt!r}")
        if not (np.isfinite(window_s) and window_s > 10 * dt):
            raise ValueError(f"window_s must exceed 10 dt = {10 * dt} s, got {window_s!r}")
        if not (np.isfinite(lowpass_frequency) and 0 < lowpass_frequency < math.pi / dt):
            raise ValueError(f"lowpass_frequency must lie in (0, pi/dt) rad/s, got {lowpass_frequency!r}")
        tz = np.asarray(calibration_period, dtype=float)
        wm = np.asarray(calibration_modal_frequency, dtype=float)
        if tz.ndim != 1 or tz.shape != wm.shape or tz.size < 2 or not np.all(np.isfinite(tz) & (tz > 0)):
            raise ValueError("calibration_period and calibration_modal_frequency must be 1-D, equal length >= 2, "
                             "positive and finite")
        d = np.diff(tz)
        if not (np.all(d > 0) or np.all(d < 0)):
            raise ValueError("calibration_period must be strictly monotone in the modal frequency "
                             "(choose a channel whose up-crossing period follows the sea)")
        order = np.argsort(tz)
        self._tz, self._log_wm = tz[order], np.log(wm[order])
        self.dt, self.window_s = float(dt), float(window_s)
        self.lowpass_frequency = float(lowpass_frequency)
        self.capacity = int(capacity) if capacity is not None else max(8, int(window_s / (4 * dt)))
        # Critically damped 2nd-order low-pass wc^2 / (s + wc)^2, exact for a held input.
        A, B = lowpass_matrices(self.lowpass_frequency)
        E = scipy.linalg.expm(np.block([[A, B[:, None]], [np.zeros((1, 3))]]) * dt)
        self._Ad, self._Bd = E[:2, :2], E[:2, 2]

    # --------------------------------------------------------------- state
    @property
    def state_size(self) -> int:
        return 6 + self.capacity

    def initial_state(self, n_envs: int) -> np.ndarray:
        """(N, state_size) state of a fresh estimator (no crossings, filter at rest)."""
        return np.zeros((int(n_envs), self.state_size))

    def step(self, state: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Advance by one sample of the channel y (N,): returns the new state (N, state_size)."""
        s = check_batch("state", state, self.state_size)
        if s.ndim != 2:
            raise ValueError(f"state must have shape (N, {self.state_size})")
        y = np.asarray(y, dtype=float).reshape(-1)
        if y.shape != (s.shape[0],):
            raise ValueError(f"y must have shape ({s.shape[0]},), got {y.shape}")
        s = s.copy()
        lp, prev, clock = s[:, :2], s[:, 2].copy(), s[:, 3]
        count, head, times = s[:, 4], s[:, 5], s[:, 6:]
        lp[:] = lp @ self._Ad.T + y[:, None] * self._Bd
        now = lp[:, 0]
        started = clock > 0  # no "previous" value on the first sample
        up = started & (prev < 0.0) & (now >= 0.0)
        # Sub-sample crossing time by linear interpolation between the two samples.
        frac = np.where(up, -prev / np.where(up, now - prev, 1.0), 0.0)
        t_cross = clock - self.dt + frac * self.dt  # clock = this sample's time
        rows = np.flatnonzero(up)
        if rows.size:
            full = count[rows] >= self.capacity
            head[rows[full]] = (head[rows[full]] + 1) % self.capacity  # drop the oldest
            count[rows[full]] -= 1
            slot = ((head[rows] + count[rows]) % self.capacity).astype(int)
            times[rows, slot] = t_cross[rows]
            count[rows] += 1
        clock += self.dt
        # Expire crossings older than the window (at most a few per step).
        while True:
            idx = np.arange(s.shape[0])
            oldest = times[idx, head.astype(int)]
            old = (count > 0) & (oldest < clock - self.window_s)
            if not old.any():
                break
            head[old] = (head[old] + 1) % self.capacity
            count[old] -= 1
        s[:, 2] = now
        return s

    def period(self, state: np.ndarray) -> np.ndarray:
        """(N,) mean up-crossing period over the window, s; NaN with fewer than 3 crossings."""
        s = check_batch("state", state, self.state_size).reshape(-1, self.state_size)
        count, head, times = s[:, 4].astype(int), s[:, 5].astype(int), s[:, 6:]
        idx = np.arange(s.shape[0])
        first = times[idx, head]
        last = times[idx, (head + np.maximum(count, 1) - 1) % self.capacity]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(count >= 3, (last - first) / (count - 1), np.nan)

    def modal_frequency(self, state: np.ndarray) -> np.ndarray:
        """(N,) modal-frequency estimate, rad/s, from the calibration (clamped to its range); NaN early."""
        return self.to_modal_frequency(self.period(state))

    def to_modal_frequency(self, period: np.ndarray) -> np.ndarray:
        """Map up-crossing periods (s) to modal frequencies (rad/s) through the calibration table."""
        p = np.asarray(period, dtype=float)
        out = np.exp(np.interp(np.log(np.where(np.isfinite(p) & (p > 0), p, 1.0)), np.log(self._tz), self._log_wm))
        return np.where(np.isfinite(p) & (p > 0), out, np.nan)

