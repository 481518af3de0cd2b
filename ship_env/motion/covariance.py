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

import dataclasses
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ship_env.motion.config import MotionConfig
from ship_env.motion.designs import point_names
from ship_env.sea.encounter import encounter_frequencies
from ship_env.sea import SeaState, Spreading
from ship_env.simulate import MeasurementModel, energy_quantile_range
from ship_env.vessels.response import response_table

__all__ = ["field_autocovariance", "field_autocovariances", "SensorNoise", "sensor_noise", "sea_systems", "fixed_sea"]

#: Quadrature points whose weight is below this share of the total are dropped (far tails
#: of the spreading: cos^20 at 135 deg off the mean is 5e-9).
_NEGLIGIBLE = 1e-10
_CHUNK = 8192
#: Encounter-frequency bins the cross-spectra are gathered on, rad/s.
_BIN = 0.002


@dataclass(frozen=True)
class SensorNoise:
    """The wave field's sensor noise per measured channel: white plus the coloured hull vibration.

    ``y = truth + white_std e + vibration_std v``: e white, standard normal per sample; v
    the unit-variance vibration process sampled every dt, its state (v, v') advancing as
    ``x' = Ad x + w``, ``w ~ N(0, Qd)``, stationary std ``stationary_std`` (zeros, and
    ``vibration_std`` zeros, without vibration: then ``white_std`` carries the whole R).
    """

    white_std: np.ndarray
    vibration_std: np.ndarray
    Ad: np.ndarray
    Qd: np.ndarray
    stationary_std: np.ndarray

    def autocovariance(self, lags: int) -> np.ndarray:
        """(lags, m, m) the noise's autocovariance E n(t + k) n(t)^T, k = 0 .. lags - 1 (diagonal)."""
        m = self.white_std.size
        out = np.zeros((lags, m, m))
        diag = np.arange(m)
        out[0, diag, diag] = self.white_std**2
        if np.any(self.vibration_std):
            P = np.diag(self.stationary_std**2)
            corr = np.empty(lags)
            for k in range(lags):  # (Ad^k P)[0, 0]: the vibration's own autocovariance
                corr[k] = P[0, 0]
                P = self.Ad @ P
            out[:, diag, diag] += corr[:, None] * self.vibration_std**2
        return out


def sensor_noise(cfg: MotionConfig) -> SensorNoise:
    """The sensors of ``cfg.measured``: the filter's white noise and, with ``cfg.vibration``, the vibration."""
    sensors = MeasurementModel(cfg.measured, dt=cfg.dt).scaled(cfg.noise_scale)
    disc = sensors.vibration_model.discretize(cfg.dt)
    if cfg.vibration:
        # The model has unit variance, so the stationary std of (v, v') is (1, w_v).
        return SensorNoise(sensors.white_std.copy(), sensors.vibration_std.copy(), disc.Ad, disc.Qd,
                           np.array([1.0, sensors.vibration_frequency]))
    # White noise with the filter's whole R: the vibration's variance as white.
    m = len(cfg.measured)
    return SensorNoise(np.sqrt(np.diag(sensors.noise_covariance(cfg.dt))), np.zeros(m), disc.Ad, disc.Qd,
                       np.zeros(2))


def fixed_sea(cfg: MotionConfig) -> tuple[np.ndarray, np.ndarray]:
    """A fixed sea's (sea_params, sea_extra) as :func:`sea_systems` takes them (``cfg.sea``, no range)."""
    sea = cfg.sea
    swell = (np.nan, np.nan, np.nan) if not sea.has_swell else \
        (sea.swell_hs, sea.swell_peak_period, cfg.heading % 360.0 if cfg.swell_heading is None
         else cfg.swell_heading % 360.0)
    gamma = sea.gamma if sea.shape == "jonswap" else 1.0
    return (np.array([sea.hs, sea.peak_period, cfg.heading % 360.0, cfg.speed], float),
            np.array([gamma, *swell], float))


def sea_systems(sea_params: np.ndarray, sea_extra: np.ndarray,
                cfg: MotionConfig) -> list[tuple[SeaState, float, Spreading | None]]:
    """An env's sea as its systems: the wind sea and, where there is one, the swell.

    Each as (its SeaState, long-crested; its mean relative heading, deg; its spreading or
    None for long-crested). ``sea_params`` (hs m, peak period s, heading deg, speed m/s)
    and ``sea_extra`` (JONSWAP gamma or 1 for Bretschneider, swell Hs m, swell peak
    period s, swell heading deg; NaN without swell) as :class:`WaveFieldMotion` holds them.
    """
    hs, tp, heading, _ = (float(v) for v in sea_params)
    gamma, swell_hs, swell_tp, swell_heading = (float(v) for v in sea_extra)
    wind = SeaState(hs, tp, shape="bretschneider" if gamma == 1.0 else "jonswap",
                    gamma=1.0 if gamma == 1.0 else gamma)
    systems = [(wind, heading, cfg.spreading)]
    if not np.isnan(swell_hs):
        swell = SeaState(swell_hs, swell_tp, shape="jonswap", gamma=3.3)
        systems.append((swell, swell_heading, cfg.swell_spreading if cfg.spreading is not None else None))
    return systems


def field_autocovariance(config: MotionConfig, lags: int, *, n_frequencies: int = 500,
                         n_directions: int = 90) -> tuple[np.ndarray, np.ndarray]:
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
        The defaults agree with 1000 x 180 to 0.1 % of the optimal forecast errors.

    Returns
    -------
    autocov
        (K, 4 + m, 4 + m) ``E w(t + k) w(t)^T`` of w = [z m, vz m/s, roll rad, pitch rad at
        the task point, the m measured channels without noise]: at lag 0 whole, at lags
        k > 0 the columns of the measured channels (every w against the measurements:
        what a predictor from them needs), the other entries NaN.
    noise_autocov
        (K, m, m) the measurement noise's.
    """
    if config.sea_range is not None:
        raise ValueError("field_autocovariance needs a fixed sea (sea_range None): the statistics of a "
                         "random sea depend on its draw")
    return field_autocovariances(config, [config.sea], lags, n_frequencies=n_frequencies,
                                 n_directions=n_directions)[0], sensor_noise(config).autocovariance(lags)


def field_autocovariances(config: MotionConfig, seas: Sequence[SeaState], lags: int, *, n_frequencies: int = 500,
                          n_directions: int = 90) -> list[np.ndarray]:
    """:func:`field_autocovariance`'s autocov for each of several seas, config's ship and sensors otherwise.

    One evaluation of the exact response serves them all (the costly part): the seas share
    a frequency grid over the union of their ranges (``n_frequencies`` points per range's
    width, at least that many) and the direction grid about the config's heading.
    """
    for name, value, low in (("lags", lags, 1), ("n_frequencies", n_frequencies, 8), ("n_directions", n_directions, 8)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise ValueError(f"{name} = {value!r} must be an integer >= {low}")
    speed = float(config.speed)
    systems_of = []
    for sea in seas:
        params, extra = fixed_sea(dataclasses.replace(config, sea=sea, sea_range=None))
        systems_of.append(sea_systems(params, extra, config))
    ranges = [energy_quantile_range(lambda w, sy=sy: sum(sea.spectrum(w) for sea, _, _ in sy), 1e-6, 1.0 - 1e-3)
              for sy in systems_of]
    narrowest = min(hi - lo for lo, hi in ranges)
    lo, hi = min(r[0] for r in ranges), max(r[1] for r in ranges)
    count = int(np.ceil(n_frequencies * (hi - lo) / narrowest))
    width = (hi - lo) / count
    omega = lo + (np.arange(count) + 0.5) * width
    theta = -np.pi + (np.arange(n_directions) + 0.5) * (2.0 * np.pi / n_directions)
    # Points (omega, absolute heading) of every system of every sea; weights per sea.
    point_index: dict[tuple[float, bool], int] = {}
    blocks = []                                        # (omega (P,), heading (P,)) per distinct direction set
    weights: list[list[tuple[int, np.ndarray]]] = []
    for systems, (s_lo, s_hi) in zip(systems_of, ranges):
        inside = (omega >= s_lo) & (omega <= s_hi)     # each sea over its own range, as the field draws it
        parts = []
        for sea, heading, spreading in systems:
            S = np.where(inside, sea.spectrum(omega), 0.0) * width
            key = (float(heading) % 360.0, spreading is not None)
            if key not in point_index:
                point_index[key] = len(blocks)
                if spreading is None:
                    blocks.append((omega, np.full(omega.size, key[0])))
                else:
                    blocks.append((np.repeat(omega, n_directions),
                                   (key[0] + np.degrees(np.tile(theta, omega.size))) % 360.0))
            if spreading is None:
                parts.append((point_index[key], S))
                continue
            D = spreading.density(theta[None, :], omega[:, None], sea.modal_frequency)      # (F, n_dir)
            D = D / D.sum(axis=1, keepdims=True)       # each frequency's directions hold its S exactly
            parts.append((point_index[key], (S[:, None] * D).ravel()))
        weights.append(parts)
    offsets = np.cumsum([0] + [b[0].size for b in blocks])
    total = np.zeros(offsets[-1])
    per_sea = []
    for parts in weights:
        w = np.zeros(offsets[-1])
        for block, values in parts:
            w[offsets[block]:offsets[block + 1]] += values
        per_sea.append(w)
        total = np.maximum(total, w / w.sum())
    keep = total > _NEGLIGIBLE
    omega_p = np.concatenate([b[0] for b in blocks])[keep]
    heading_p = np.concatenate([b[1] for b in blocks])[keep]

    names = point_names() + tuple(config.model_measured)
    table = response_table(config.vessel, speed, config.point, names, folded=False)
    H = table(omega_p, heading_p)                      # (P, q) at the signed encounter frequency
    we = encounter_frequencies(omega_p, speed, heading_p)
    q, m = H.shape[1], H.shape[1] - 4
    tau = np.arange(lags) * config.dt
    cross = (H[:, :, None] * np.conj(H[:, None, 4:])).reshape(-1, q * m)
    # The points' cross-spectra binned linearly onto a fine grid of encounter frequency
    # (spacing _BIN rad/s): e^{i w tau} is then interpolated between nodes, an error of
    # (_BIN tau)^2 / 8 relative (1e-3 at tau = 50 s), for ~20x fewer terms.
    w_lo = we.min()
    pos = (we - w_lo) / _BIN
    left = np.floor(pos).astype(int)
    frac = pos - left
    n_nodes = int(left.max()) + 2
    grid = w_lo + _BIN * np.arange(n_nodes)
    phases = [np.exp(1j * tau[:, None] * grid[None, part]) for part in
              (slice(a, a + _CHUNK) for a in range(0, n_nodes, _CHUNK))]
    out = []
    for w in per_sea:
        w = w[keep]
        nodes = np.empty((n_nodes, q * m), complex)
        for c in range(q * m):                          # bincount: far faster than np.add.at
            value = w * cross[:, c]
            for part, data in ((0, value.real), (1, value.imag)):
                col = np.bincount(left, (1.0 - frac) * data, n_nodes) + np.bincount(left + 1, frac * data, n_nodes)
                if part:
                    nodes[:, c].imag = col
                else:
                    nodes[:, c].real = col
        against = np.zeros((lags, q * m))
        for k, phase in enumerate(phases):
            against += (phase @ nodes[k * _CHUNK:(k + 1) * _CHUNK]).real
        autocov = np.full((lags, q, q), np.nan)
        autocov[:, :, 4:] = against.reshape(lags, q, m)
        autocov[0] = np.einsum("p,pa,pb->ab", w, H, np.conj(H)).real
        out.append(autocov)
    return out
