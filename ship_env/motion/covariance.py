"""The wave field's exact second-order statistics: what the optimal predictor needs to know.

:class:`~ship_env.motion.field.WaveFieldMotion` sums random-phase components drawn from
the sea's directional spectrum through the vessel's exact response; the ensemble of
those fields is a zero-mean stationary Gaussian process (in the limit of many
components) whose autocovariance is the spectral integral

    R_ab(tau) = int int S(w) D(theta; w) Re[ H_a(w, theta) conj(H_b(w, theta)) e^{i w_e tau} ] dtheta dw,

with ``H`` the exact response at the signed encounter frequency ``w_e(w, theta)`` (a
component of amplitude a contributes ``a^2 / 2 Re(...)`` and ``a^2 = 2 S D dw dtheta``).
:func:`field_autocovariance` evaluates it by quadrature on a fine (frequency x
direction) grid over the same frequency range the field draws from, for the task
point's quantities (z, vz, roll, pitch) and the measured channels, and the sensors'
noise autocovariance (white, plus the coloured hull vibration).
"""

from __future__ import annotations

import numpy as np

from ship_env.motion.config import MotionConfig
from ship_env.motion.designs import point_names
from ship_env.motion.field import fixed_sea, sea_systems, sensor_noise
from ship_env.sea.encounter import encounter_frequencies
from ship_env.simulate import energy_quantile_range
from ship_env.vessels.response import response_table

__all__ = ["field_autocovariance"]

#: Quadrature points whose weight is below this share of the total are dropped (far tails
#: of the spreading: cos^20 at 135 deg off the mean is 5e-9).
_NEGLIGIBLE = 1e-10
_CHUNK = 8192


def field_autocovariance(config: MotionConfig, lags: int, *, n_frequencies: int = 1000,
                         n_directions: int = 180) -> tuple[np.ndarray, np.ndarray]:
    """The truth's and the sensors' autocovariances of a wave-field world on a fixed sea.

    Parameters
    ----------
    config
        a :class:`MotionConfig` (``truth = "spectral"`` or not: the sea, spreading, swell,
        vessel, speed, heading, point, sensors and ``dt`` are what count), with a fixed sea.
    lags
        K: lags 0 .. K - 1 steps of ``config.dt``.
    n_frequencies, n_directions
        the quadrature grid: midpoints of equal bins over the field's frequency range and
        over (-pi, pi] about each system's mean direction (long-crested systems have one).

    Returns
    -------
    autocov
        (K, 4 + m, 4 + m) ``E w(t + k) w(t)^T`` of w = [z m, vz m/s, roll rad, pitch rad at
        the task point, the m measured channels without noise].
    noise_autocov
        (K, m, m) the measurement noise's.
    """
    if config.sea_range is not None:
        raise ValueError("field_autocovariance needs a fixed sea (sea_range None): the statistics of a "
                         "random sea depend on its draw")
    for name, value, low in (("lags", lags, 1), ("n_frequencies", n_frequencies, 8), ("n_directions", n_directions, 8)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise ValueError(f"{name} = {value!r} must be an integer >= {low}")
    params, extra = fixed_sea(config)
    speed = float(params[3])
    systems = sea_systems(params, extra, config)

    def spectrum(w: np.ndarray) -> np.ndarray:
        return sum(sea.spectrum(w) for sea, _, _ in systems)

    lo, hi = energy_quantile_range(spectrum, 1e-6, 1.0 - 1e-3)
    width = (hi - lo) / n_frequencies
    omega = lo + (np.arange(n_frequencies) + 0.5) * width
    freqs, headings, weights = [], [], []
    for sea, heading, spreading in systems:
        S = sea.spectrum(omega) * width
        if spreading is None:
            freqs.append(omega)
            headings.append(np.full(omega.size, heading))
            weights.append(S)
            continue
        theta = -np.pi + (np.arange(n_directions) + 0.5) * (2.0 * np.pi / n_directions)
        D = spreading.density(theta[None, :], omega[:, None], sea.modal_frequency)      # (F, n_dir)
        D = D / D.sum(axis=1, keepdims=True)               # each frequency's directions hold its S exactly
        freqs.append(np.repeat(omega, n_directions))
        headings.append((heading + np.degrees(np.tile(theta, omega.size))) % 360.0)
        weights.append((S[:, None] * D).ravel())
    omega_p, heading_p, weight_p = (np.concatenate(v) for v in (freqs, headings, weights))
    keep = weight_p > _NEGLIGIBLE * weight_p.sum()
    omega_p, heading_p, weight_p = omega_p[keep], heading_p[keep], weight_p[keep]

    names = point_names() + tuple(config.model_measured)
    table = response_table(config.vessel, speed, config.point, names, folded=False)
    H = table(omega_p, heading_p)                          # (P, q) at the signed encounter frequency
    we = encounter_frequencies(omega_p, speed, heading_p)
    q = H.shape[1]
    tau = np.arange(lags) * config.dt
    autocov = np.zeros((lags, q * q))
    for start in range(0, omega_p.size, _CHUNK):
        part = slice(start, start + _CHUNK)
        cross = (weight_p[part, None, None] * H[part, :, None] * np.conj(H[part, None, :])).reshape(-1, q * q)
        autocov += (np.exp(1j * tau[:, None] * we[None, part]) @ cross).real
    return autocov.reshape(lags, q, q), sensor_noise(config).autocovariance(lags)
