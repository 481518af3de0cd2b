"""The motion core on a sea the model only approximates: a wave field through the exact response.

:class:`WaveFieldMotion` has :class:`~ship_env.motion.DeckMotion`'s interface
(``reset``, ``step``, ``true_now``, ``forecast_mean``, ...) and is what ``truth =
"spectral"`` runs. Per env and episode:

* **the sea**: its own sea (a fixed one, or drawn from ``sea_range``: Hs, peak period,
  heading, speed, and where asked a JONSWAP peak enhancement and a swell from its own
  direction), summed from ``SPECTRAL_COMPONENTS`` random-phase components by the
  single-summation method: component i has its own frequency (stratified in bins of the
  env's spectrum, :func:`ship_env.simulate.spectral_bin_edges`), amplitude
  ``sqrt(2 S(w_i) dw_i)`` and, for a short-crested sea, one direction drawn from the
  spreading function at its frequency (:class:`ship_env.sea.Spreading`); no two
  components share a frequency, so the field is ergodic and ``sum a_i^2 / 2`` is an
  unbiased estimate of m0;
* **the truth**: each component passes through the vessel's *exact* response at its
  own relative heading (:func:`ship_env.vessels.response.response_table`), at its
  encounter frequency; a ring keeps the true quantities and measurements from now to
  the longest horizon, so ``true_future`` is exact (a time shift is a phase shift);
* **the sensors**: white noise of the filter's assumed covariance and, with
  ``vibration``, the narrow-band hull vibration (12 rad/s) of
  :class:`ship_env.simulate.MeasurementModel` as a coloured process (the filter treats
  it as white, as the papers' filter does);
* **the predictor**: one filter shared by the batch (it needs a fixed heading and
  speed): the steady-state Kalman filter designed for the true sea ("true", fixed seas
  only) or for ``nominal_sea`` ("nominal"), or the bank of designs over Hs and modal
  frequency weighted on line ("estimated", :mod:`ship_env.motion.bank`). Before each
  episode the filter runs over ``WARMUP_S`` of past record of the same sea, so the
  episode starts with a converged estimate (a ship's predictor runs all the time);
* **the calibration** (``calibrate``): the forecast std is scaled per horizon and
  quantity so that the +-1 sd interval holds 68.3 % of what follows, from what the ship
  measures. Where the quantity is measured (roll, pitch, and z at the point from heave,
  pitch and roll at the CG), the forecast issued ``h`` ago is compared with the
  measurement now; otherwise (vz) with the filter's estimate now, against the issued
  variance less the estimate's own (``P(0)``, scaled as z's shortest-horizon scale is:
  an assumption). Errors are averaged over ``AVERAGE`` steps (0.5 s, one period of the
  12 rad/s hull vibration, whose slow envelope is otherwise in the forecast and the
  measurement alike). The scale tracks the 1-sd quantile by stochastic approximation
  (Robbins & Monro 1951): its log moves up by ``QUANTILE_GAIN`` x 0.683 when an error
  falls outside and down by ``QUANTILE_GAIN`` x 0.317 when inside. Quantiles, not the
  variance: the realistic world's errors are heavy-tailed at long horizons (a
  variance-matched std there covers 75-79 % at +-1 sd). The warm-up gives it its start.

Draws per env, in this order, all from the env's generator: the sea (with a range),
``random((4, M))`` for the components (position in the bin, phase, direction and its
stratum: the directions are stratified, a Latin hypercube over the M components), one
``standard_normal`` call for the sensors of the warm-up, of the ring and of the first
noise block; later blocks of ``_BLOCK`` steps one call each. Every predictor makes the
same draws, so a seed gives the same sea record whatever the predictor; nothing an env
draws depends on N or on the other envs.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Sequence

import numpy as np

from ship_env.motion.config import MotionConfig
from ship_env.motion.covariance import field_autocovariance, field_autocovariances, fixed_sea, sea_systems, sensor_noise
from ship_env.motion.designs import DesignCache, point_names
from ship_env.sea import SeaState
from ship_env.sea.encounter import encounter_frequencies
from ship_env.simulate import energy_quantile_range, folded_coefficients, spectral_bin_edges
from ship_env.vessels.response import response_table

__all__ = ["WaveFieldMotion", "SPECTRAL_COMPONENTS", "WARMUP_S", "BANK_WARMUP_S", "AVERAGE", "QUANTILE_GAIN",
           "OPTIMAL_MEMORY_S", "OPTIMAL_BANK", "optimal_predictor", "optimal_bank"]

#: The task point's quantities every motion core gives, in this order: z m (up), vz m/s,
#: roll rad, pitch rad.
QUANTITIES = ("z", "vz", "roll", "pitch")
#: Wave components per env (stratified in frequency): one env's variance is within
#: about 1 % of the spectral integral for heave and pitch, a few % for lightly damped roll.
SPECTRAL_COMPONENTS = 200
#: Past record, s, the filter and the calibration run on before each episode: the bank
#: converges within 20 s, the calibration needs its first long-horizon errors.
WARMUP_S = 60.0
#: Of it, the last seconds run the bank of filter_design "estimated" (its weights converge
#: within 20 s); before them the nominal design alone (one filter) starts the estimate.
BANK_WARMUP_S = 40.0
#: Steps the calibration averages each error over: 0.5 s, one period of the hull vibration.
AVERAGE = 5
#: Per-step gain of the calibration's log scale, and the share of errors outside +-1 sd it aims at.
QUANTILE_GAIN = 0.02
OUTSIDE_1SD = 0.3173
#: Steps of sensor noise drawn per env per generator call (a constant: what an env draws
#: never depends on N).
_BLOCK = 256
#: Steps between exact recomputations of the phasors (round-off never accumulates).
_REANCHOR = 1000


class WaveFieldMotion:
    """N envs' deck motion in a wave field: exact truth, noisy sensors, a filter and its forecasts.

    Same interface as :class:`~ship_env.motion.DeckMotion` (see the module doc for
    what differs underneath). Call :meth:`reset` before the first :meth:`step`.

    Parameters
    ----------
    config
        a :class:`MotionConfig` with ``truth="spectral"``.
    n_envs
        N >= 1.
    """

    QUANTITIES = QUANTITIES

    def __init__(self, config: MotionConfig, n_envs: int) -> None:
        n_envs = check_motion_args(config, n_envs)
        if config.truth != "spectral":
            raise ValueError(f"WaveFieldMotion runs truth = 'spectral', got {config.truth!r} (use DeckMotion)")
        if config.hook_on != "fixed":
            raise ValueError("truth = 'spectral' needs hook_on = 'fixed': the ship-rig model has no exact "
                             "response per heading (use truth='state-space' for the crane's semisub hook)")
        self.config = cfg = config
        self.n_envs = N = int(n_envs)
        self._ctx = DesignCache(config)
        self._steps = np.asarray(config.horizon_steps)
        self._mode = _predictor_mode(config)
        self._span = span = int(self._steps[-1]) + 1       # times kept: now .. now + max horizon
        self._slots = span + 1                              # and the step before now
        self._W = int(round(WARMUP_S / cfg.dt))
        self._M = SPECTRAL_COMPONENTS
        self._names = point_names() + cfg.model_measured
        m = self._m = len(cfg.measured)
        self._q = 4 + m
        nh = self._n_horizons = len(self._steps)
        self._check_fixed_ship()

        # ---- sensors: white noise and, optionally, the hull vibration (coloured)
        sensors = sensor_noise(cfg)
        self._white, self._vib_std = sensors.white_std, sensors.vibration_std
        self._vib_Ad = sensors.Ad.T.copy()                  # row-vector form: v' = v @ Ad'
        self._vib_L = np.linalg.cholesky(sensors.Qd).T
        self._vib_scale = sensors.stationary_std
        self._per_step = 3 * m                               # normals a step: white, vibration x 2

        # ---- buffers
        M, q = self._M, self._q
        self._ring = np.zeros((self._slots, N, q))
        self._now = 0
        self._phasor = np.ones((N, M), complex)              # e^{i |we| t_lead}
        self._rotation = np.ones((N, M), complex)
        self._we = np.zeros((N, M))
        self._coef = np.zeros((N, q, 2 * M))                 # real view of conj(c), folded
        self._lead_step = np.zeros(N, dtype=np.int64)        # steps from the episode's start to the lead
        self._since_anchor = np.zeros(N, dtype=np.int64)
        self._vib = np.zeros((N, m, 2))
        self._noise = np.zeros((N, _BLOCK, self._per_step))
        self._noise_pos = np.zeros(N, dtype=np.int64)
        self._rngs: list[np.random.Generator | None] = [None] * N
        self._ready = np.zeros(N, dtype=bool)
        self.sea_params = np.zeros((N, 4))
        #: (N, 4) JONSWAP gamma (1 = Bretschneider), swell Hs m, swell peak period s and
        #: swell heading deg (NaN without swell) of each env's sea.
        self.sea_extra = np.full((N, 4), np.nan)
        self.motion_std = np.zeros((N, 4))
        self._zeros = np.zeros((N, nh, 4))
        self._zeros.setflags(write=False)
        self._predictor = _Predictor(self, N) if self._mode in ("kalman", "estimated", "wiener") else None
        if self._predictor is not None:
            self.forecast_std = self._predictor.std_out
        else:
            self.forecast_std = np.zeros((N, nh, 4))

    # ------------------------------------------------------------ set-up
    def _check_fixed_ship(self) -> None:
        cfg, r = self.config, self.config.sea_range
        if self._mode == "wiener" and r is not None and cfg.filter_design == "true":
            raise ValueError("predictor = 'wiener' with filter_design 'true' needs a fixed sea (sea_range None): "
                             "its weights come from the sea's exact statistics, computed once per sea; with "
                             "random seas use filter_design 'nominal' or 'estimated'")
        if r is None or self._mode not in ("kalman", "estimated", "wiener"):
            return
        if r.heading[0] != r.heading[1] or r.speed[0] != r.speed[1]:
            raise ValueError(f"truth = 'spectral' with a filter needs a fixed heading and speed (one design "
                             f"for the batch), got sea_range.heading = {r.heading!r}, speed = {r.speed!r}; "
                             "vary hs and peak_period, or use predictor 'none' or 'oracle'")
        if self._mode == "kalman" and cfg.filter_design == "true":
            raise ValueError("truth = 'spectral' with random seas needs filter_design 'nominal' or 'estimated' "
                             "(a filter designed for each env's sea is the state-space truth's ideal)")

    def _fixed_ship(self) -> tuple[float, float]:
        cfg = self.config
        if cfg.sea_range is None:
            return float(cfg.speed), float(cfg.heading)
        return float(cfg.sea_range.speed[0]), float(cfg.sea_range.heading[0]) % 360.0

    def vessel_model(self, i: int = 0) -> Any:
        """The vessel model (rational fit, the filter's) of env ``i``'s sea at its heading and speed."""
        return self._ctx.vessel(self._sea_key(i))

    def linear_model(self, i: int = 0) -> Any:
        """The reduced LinearModel of env ``i``'s sea (the model a "true" filter is designed on)."""
        return self._ctx.model(self._sea_key(i))

    def _sea_key(self, i: int) -> tuple:
        hs, tp, heading, speed = self.sea_params[i]
        return (_sea_of(hs, tp, self.sea_extra[i]), float(speed), float(heading))

    # ------------------------------------------------------------ outputs
    @property
    def true_now(self) -> np.ndarray:
        """(N, 4) true QUANTITIES now (view)."""
        return self._ring[self._now, :, :4]

    @property
    def previous_true(self) -> np.ndarray:
        """(N, 4) true QUANTITIES one step before now (view)."""
        return self._ring[self._now - 1, :, :4]

    @property
    def measured_now(self) -> np.ndarray:
        """(N, m) noisy measurements now (view)."""
        return self._ring[self._now, :, 4:]

    @property
    def true_future(self) -> np.ndarray:
        """(N, H, 4) true QUANTITIES at now + horizons (a fresh gather)."""
        slots = (self._now + self._steps) % self._slots
        return self._ring[slots, :, :4].transpose(1, 0, 2)

    @property
    def forecast_mean(self) -> np.ndarray:
        """(N, H, 4) forecast of QUANTITIES at each horizon."""
        if self._predictor is not None:
            return self._predictor.mean
        if self._mode == "oracle":
            return self.true_future
        return self._zeros

    @property
    def modal_frequency_estimate(self) -> np.ndarray:
        """(N,) filter_design "estimated": the modal frequency the bank's weights stand for, rad/s."""
        if self._predictor is not None and self._predictor.wiener_bank is not None:
            return self._predictor.wiener_bank.modal_frequency(self._predictor.x)
        if self._mode != "estimated":
            raise ValueError("modal_frequency_estimate needs filter_design = 'estimated' (or predictor 'adaptive')")
        return self._predictor.bank.modal_frequency(self._predictor.x)

    @property
    def hs_estimate(self) -> np.ndarray:
        """(N,) filter_design "estimated": the significant wave height the bank's weights stand for, m."""
        if self._predictor is not None and self._predictor.wiener_bank is not None:
            return self._predictor.wiener_bank.hs(self._predictor.x)
        if self._mode != "estimated":
            raise ValueError("hs_estimate needs filter_design = 'estimated' (or predictor 'adaptive')")
        return self._predictor.bank.hs(self._predictor.x)

    # ------------------------------------------------------------ reset
    def reset(self, rngs: Sequence[np.random.Generator], mask: np.ndarray | None = None) -> None:
        """Start new episodes in the masked envs (all if ``mask`` is None), each from its own generator."""
        idx = reset_rows(rngs, mask, self.n_envs)
        if idx.size == 0:
            return
        k, M, W, span, m = idx.size, self._M, self._W, self._span, self._m
        U = np.empty((k, 4, M))
        z = np.empty((k, 2 * m + (W + span + _BLOCK) * self._per_step))
        for j, i in enumerate(idx):
            rng = rngs[i]
            if not isinstance(rng, np.random.Generator):
                raise TypeError(f"rngs[{i}] must be a numpy.random.Generator, got {type(rng).__name__}")
            self._rngs[i] = rng
            self._draw_sea(int(i), rng)
            rng.random(out=U[j])
            rng.standard_normal(out=z[j])
        for j, i in enumerate(idx):
            self._components(int(i), U[j])
        vib0 = z[:, :2 * m].reshape(k, m, 2)
        noise = z[:, 2 * m:].reshape(k, W + span + _BLOCK, self._per_step)
        predicting = self._predictor is not None
        start = -W if predicting else 0                      # the warm-up only feeds a filter
        record = self._record(idx, start, span)              # (k, T, q) true outputs at start .. span - 1
        vib = vib0 * self._vib_scale                         # stationary start of the vibration states
        first = W + start                                    # the noise rows of time `start`
        self._add_noise(record, noise[:, first:W + span], vib)
        self._vib[idx] = vib
        slots = (self._now + np.arange(span)) % self._slots
        self._ring[slots[:, None], idx[None, :]] = record[:, -span:].transpose(1, 0, 2)
        # The lead is span - 1 steps ahead of now: the next step moves it one on.
        self._lead_step[idx] = span - 1
        self._reanchor(idx)
        self._noise[idx] = noise[:, W + span:]
        self._noise_pos[idx] = 0
        if predicting:
            self._predictor.warm_up(idx, record[:, :W + 1, 4:])
        self._ready[idx] = True

    def _draw_sea(self, i: int, rng: np.random.Generator) -> None:
        cfg = self.config
        if cfg.sea_range is None:
            self.sea_params[i], self.sea_extra[i] = fixed_sea(cfg)
            return
        draw = cfg.sea_range.draw_sea(rng)
        self.sea_params[i] = draw[:4]
        self.sea_extra[i] = draw[4:]

    def _components(self, i: int, U: np.ndarray) -> None:
        """Env i's wave components from uniforms U (4, M): frequencies, phases, directions; its coefficients."""
        cfg, M = self.config, self._M
        # Directions stratified: component i's uniform lies in the stratum its rank in U[3]
        # gives, so the M directions cover the spreading function evenly (far less scatter
        # of a narrow-band motion's variance, e.g. roll, than M independent draws).
        u_dir = (np.argsort(np.argsort(U[3])) + U[2]) / M
        hs, tp, heading, speed = self.sea_params[i]
        (wind, _, spreading), *rest = sea_systems(self.sea_params[i], self.sea_extra[i], cfg)
        swell, swell_heading, swell_spreading = rest[0] if rest else (None, None, None)

        def spectrum(w: np.ndarray) -> np.ndarray:
            s = wind.spectrum(w)
            return s if swell is None else s + swell.spectrum(w)

        lo, hi = energy_quantile_range(spectrum, 1e-6, 1.0 - 1e-3)
        edges = spectral_bin_edges(spectrum, lo, hi, M)
        width = np.diff(edges)
        omega = edges[:-1] + U[0] * width
        S_wind = wind.spectrum(omega)
        S = S_wind if swell is None else S_wind + swell.spectrum(omega)
        amplitude = np.sqrt(2.0 * S * width)
        phase = 2.0 * np.pi * U[1]
        direction = np.full(M, heading)
        if swell is None:
            if spreading is not None:
                direction = heading + np.degrees(spreading.sample(u_dir, omega, wind.modal_frequency))
        else:
            # One uniform picks the system (wind sea with probability S_wind / S) and the direction in it.
            p_wind = np.divide(S_wind, S, out=np.ones(M), where=S > 0)
            is_wind = u_dir < p_wind
            u_wind = np.where(is_wind, u_dir / np.maximum(p_wind, 1e-300), 0.5)
            u_swell = np.where(is_wind, 0.5, (u_dir - p_wind) / np.maximum(1.0 - p_wind, 1e-300))
            u_wind, u_swell = np.clip(u_wind, 0.0, 1.0 - 1e-12), np.clip(u_swell, 0.0, 1.0 - 1e-12)
            if spreading is None:
                direction = np.where(is_wind, heading, swell_heading)
            else:
                wind_dir = heading + np.degrees(spreading.sample(u_wind, omega, wind.modal_frequency))
                swell_dir = swell_heading + np.degrees(swell_spreading.sample(u_swell, omega, swell.modal_frequency))
                direction = np.where(is_wind, wind_dir, swell_dir)
        direction = np.mod(direction, 360.0)
        table = response_table(cfg.vessel, float(speed), cfg.point, self._names, folded=False)
        H = table(omega, direction)                           # (M, q), as motion_rao at each heading
        we = encounter_frequencies(omega, float(speed), direction)
        self._coef[i], c = folded_coefficients(amplitude, phase, H.T, we < 0.0)
        self._we[i] = np.abs(we)
        self._rotation[i] = np.exp(1j * self._we[i] * self.config.dt)
        self.motion_std[i] = np.sqrt(0.5 * np.sum(np.abs(c[:4]) ** 2, axis=1))

    def _record(self, idx: np.ndarray, start: int, span: int) -> np.ndarray:
        """True outputs (k, span - start, q) of envs idx at steps start .. span - 1 from now."""
        dt = self.config.dt
        we, D = self._we[idx], self._coef[idx]
        phasor = np.exp(1j * we * (start * dt))
        rotation = self._rotation[idx]
        T = span - start
        out = np.empty((idx.size, T, self._q))
        for t in range(T):
            if t and t % _REANCHOR == 0:
                phasor = np.exp(1j * we * ((start + t) * dt))
            out[:, t] = np.einsum("kqj,kj->kq", D, phasor.view(float))
            phasor = phasor * rotation
        return out

    def _add_noise(self, record: np.ndarray, normals: np.ndarray, vib: np.ndarray) -> None:
        """Sensor noise onto the measured columns of record (k, T, q), in place; vib (k, m, 2) advanced."""
        m = self._m
        record[..., 4:] += self._white * normals[..., :m]
        if not np.any(self._vib_std):
            return
        for t in range(record.shape[1]):
            record[:, t, 4:] += self._vib_std * vib[..., 0]
            e = normals[:, t, m:].reshape(-1, m, 2)
            vib[:] = vib @ self._vib_Ad + e @ self._vib_L

    def _reanchor(self, idx: np.ndarray) -> None:
        self._phasor[idx] = np.exp(1j * self._we[idx] * (self._lead_step[idx] * self.config.dt)[:, None])
        self._since_anchor[idx] = 0

    # ------------------------------------------------------------ step
    def step(self, active: np.ndarray | None = None) -> None:
        """Advance every (active) env by dt: truth at the lead, measurement, filter, forecast.

        Envs not ``active`` keep their state and draw nothing (next-step autoreset).
        """
        if not self._ready.all():
            raise RuntimeError("reset every env (reset(rngs)) before step()")
        if active is not None:
            active = check_active(active, self.n_envs)
            if active.all():
                active = None
        idle = None if active is None else np.flatnonzero(~active)
        kept = None if idle is None else self._keep(idle)
        self._advance(active)
        if idle is not None:
            self._restore(idle, kept)

    def _advance(self, active: np.ndarray | None = None) -> None:
        N, m = self.n_envs, self._m
        self._lead_step += 1
        self._since_anchor += 1
        np.multiply(self._phasor, self._rotation, out=self._phasor)
        due = np.flatnonzero(self._since_anchor >= _REANCHOR)
        if due.size:
            self._reanchor(due)
        lead = np.einsum("nqj,nj->nq", self._coef, self._phasor.view(float))
        rows = np.arange(N)
        e = self._noise[rows, self._noise_pos]               # (N, 3m)
        lead[:, 4:] += self._white * e[:, :m]
        if np.any(self._vib_std):
            lead[:, 4:] += self._vib_std * self._vib[..., 0]
            self._vib = self._vib @ self._vib_Ad + e[:, m:].reshape(N, m, 2) @ self._vib_L
        self._noise_pos += 1
        spent = self._noise_pos >= _BLOCK
        spent = np.flatnonzero(spent if active is None else spent & active)  # idle envs draw nothing
        for i in spent:                                      # once per _BLOCK steps per env
            self._rngs[i].standard_normal(out=self._noise[i])
        self._noise_pos[spent] = 0
        self._ring[self._now - 1] = lead                     # the slot before now becomes the lead
        self._now = (self._now + 1) % self._slots
        if self._predictor is not None:
            self._predictor.step(self._ring[self._now, :, 4:])

    def _keep(self, idle: np.ndarray) -> dict[str, np.ndarray]:
        kept = {name: getattr(self, name)[idle].copy()
                for name in ("_phasor", "_lead_step", "_since_anchor", "_vib", "_noise_pos")}
        if self._predictor is not None:
            kept["predictor"] = self._predictor.keep(idle)
        return kept

    def _restore(self, idle: np.ndarray, kept: dict[str, np.ndarray]) -> None:
        """Put the idle envs back: their state as kept, their rings rotated by the shared clock's step."""
        for name in ("_phasor", "_lead_step", "_since_anchor", "_vib", "_noise_pos"):
            getattr(self, name)[idle] = kept[name]
        self._ring[:, idle] = np.roll(self._ring[:, idle], 1, axis=0)
        if self._predictor is not None:
            self._predictor.restore(idle, kept["predictor"])


class _Predictor:
    """The filter (one design, or the bank) of a WaveFieldMotion batch, with its calibration.

    State per env: the filter's estimate, the forecasts and stds it issued over the last
    max-horizon steps (a ring), and the calibration's weighted sums. One code path serves
    the warm-up (a batch of the envs being reset) and the step (all envs).
    """

    def __init__(self, motion: WaveFieldMotion, n: int) -> None:
        cfg = motion.config
        self.motion = motion
        self.steps = motion._steps
        self.L = int(self.steps[-1]) + 1
        nh = len(self.steps)
        self.calibrate = bool(cfg.calibrate)
        speed, heading = motion._fixed_ship()
        ctx = motion._ctx
        self.optimal = self.wiener_bank = None
        if motion._mode == "wiener" and cfg.filter_design == "estimated":
            self.bank = None
            self.wiener_bank = optimal_bank(cfg, speed, heading)
        elif motion._mode == "wiener":
            self.bank = None
            design_sea = cfg.sea if cfg.filter_design == "true" else cfg.nominal_sea
            self.optimal = optimal_predictor(dataclasses.replace(cfg, sea=design_sea, sea_range=None, speed=speed,
                                                                 heading=heading))
            w = self.optimal.weights                        # (1 + H, 4, M, m), horizon 0 first
            self.optimal_weights = np.ascontiguousarray(w.transpose(2, 3, 0, 1).reshape(-1, w.shape[0] * 4))
            self.optimal_std = self.optimal.error_std[1:]
            self.optimal_var0 = self.optimal.error_std[0] ** 2
        elif motion._mode == "estimated":
            self.bank = ctx.bank(speed, heading)
            nominal = ctx.filter((cfg.nominal_sea, speed, heading))
            self.nominal_K = np.ascontiguousarray(nominal.K.T)
            self.nominal_CL = np.ascontiguousarray(nominal.closed_loop.T)
        else:
            self.bank = None
            sea = cfg.sea if cfg.filter_design == "true" else cfg.nominal_sea
            key = (sea, speed, heading)
            design = ctx.filter(key)
            model = ctx.model(key)
            self.KT = np.ascontiguousarray(design.K.T)
            self.CLT = np.ascontiguousarray(design.closed_loop.T)
            self.F = design.F
            self.Cq = np.ascontiguousarray(model.C[:4].T)   # (nf, 4): estimate -> quantities now
            self.std_model = design.std
            self.var0 = np.einsum("nk,nm,mk->k", self.Cq, design.P_post, self.Cq)
        self._reveal_setup(cfg)
        self._allocate(n)
        self.std_out = self.std if not self.calibrate else np.zeros((n, nh, 4))
        if self.calibrate:
            self.std_out[:] = self.std

    def _reveal_setup(self, cfg: MotionConfig) -> None:
        """Which quantities the measurements reveal: y @ reveal gives them, noise_var the noise of
        their AVERAGE-step mean (the sensors' exact autocovariance: the coloured vibration
        nearly cancels over one of its periods, the white noise only by AVERAGE)."""
        names = list(cfg.model_measured)
        auto = sensor_noise(cfg).autocovariance(AVERAGE)
        lag_count = AVERAGE - np.arange(AVERAGE)                     # pairs (i, j) with |i - j| = k, halved
        R = (auto[0].diagonal() * AVERAGE + 2.0 * np.einsum("k,kcc->c", lag_count[1:], auto[1:])) / AVERAGE**2
        x, y_arm = cfg.point
        reveal = np.zeros((len(names), 4))
        noise_var = np.zeros(4)
        measured = np.zeros(4, dtype=bool)
        col = {n: j for j, n in enumerate(names)}
        if "heave" in col and ("pitch" in col or x == 0.0) and ("roll" in col or y_arm == 0.0):
            for name, gain in (("heave", 1.0), ("pitch", -x), ("roll", y_arm)):  # z = heave - x pitch + y roll
                if name in col:
                    reveal[col[name], 0] = gain
                    noise_var[0] += gain**2 * R[col[name]]
            measured[0] = True
        for q, name in ((2, "roll"), (3, "pitch")):
            if name in col:
                reveal[col[name], q] = 1.0
                noise_var[q] = R[col[name]]
                measured[q] = True
        self.reveal, self.reveal_noise, self.revealed = reveal, noise_var, measured

    def _allocate(self, n: int) -> None:
        nh, L = len(self.steps), self.L
        if self.bank is not None:
            self.x = self.bank.initial_state(n)
        elif self.wiener_bank is not None:
            self.x = self.wiener_bank.initial_state(n)
        elif self.optimal is not None:
            self.x = np.zeros((n, self.optimal.memory * self.optimal.n_measured))   # the past, newest first
        else:
            self.x = np.zeros((n, self.F.shape[0]))
        self.mean = np.zeros((n, nh, 4))
        self.std = np.zeros((n, nh, 4))
        self.var_now = np.zeros((n, 4))
        self.past_mean = np.zeros((L, n, nh, 4))
        self.past_var = np.zeros((L, n, nh, 4))
        self.pos = 0
        self.age = np.zeros(n, dtype=np.int64)
        self.scale_now = np.ones((n, nh, 4))
        self.errors = np.zeros((AVERAGE, len(self.steps), n, 4))

    # ---------------------------------------------------------------- filter
    def _filter(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
        """One update: state, forecast mean and std, the estimate now and its variance."""
        if self.wiener_bank is not None:
            x = self.wiener_bank.step(x, y)
            out, std = self.wiener_bank.forecast(x)                   # horizon 0 (now) first
            return x, out[:, 1:], std[:, 1:], out[:, 0], std[:, 0] ** 2
        if self.optimal is not None:
            m = y.shape[1]
            x = np.concatenate([y, x[:, :-m]], axis=1)
            out = (x @ self.optimal_weights).reshape(len(x), -1, 4)    # horizon 0 (now) first
            std = np.broadcast_to(self.optimal_std, out[:, 1:].shape)
            return x, out[:, 1:], std, out[:, 0], np.broadcast_to(self.optimal_var0, (len(x), 4))
        if self.bank is None:
            x = x @ self.CLT + y @ self.KT
            mean = (x @ self.F).reshape(len(x), len(self.steps), 4)
            std = np.broadcast_to(self.std_model, mean.shape)
            return x, mean, std, x @ self.Cq, np.broadcast_to(self.var0, (len(x), 4))
        x = self.bank.step(x, y)
        mean, std, now, now_std = self.bank.forecast_and_now(x)
        return x, mean, std, now, now_std**2

    def step(self, y: np.ndarray) -> None:
        self.x, mean, std, now, var_now = self._filter(self.x, y)
        if self.calibrate:  # the value each quantity's forecasts are judged against, and its offset
            now = np.where(self.revealed, y @ self.reveal, now)
            if self.revealed[0]:
                # The estimate's own error is larger than P(0) when the model is off: by as
                # much as z's shortest-horizon error is (measured), is the assumption.
                var_now = var_now * self.scale_sq()[:, :1, 0]
            var_now = np.where(self.revealed, self.reveal_noise, -var_now)
        self._issue(mean, std, now, var_now)

    def _issue(self, mean: np.ndarray, std: np.ndarray, now: np.ndarray, offset: np.ndarray) -> None:
        """Record the step's forecasts, update the calibration with the errors now revealed."""
        self.mean[:] = mean
        self.std[:] = std
        self.pos = (self.pos + 1) % self.L
        if self.calibrate:
            L, steps = self.L, self.steps
            slots = (self.pos - steps) % L                   # the forecasts issued `steps` ago
            then_mean = self.past_mean[slots, :, np.arange(len(steps))]   # (H, n, 4)
            then_var = self.past_var[slots, :, np.arange(len(steps))]
            # Errors averaged over the last AVERAGE steps: one period of the 12 rad/s hull
            # vibration, whose slow envelope would otherwise be in the forecast and in the
            # measurement alike (correlated noise biases the sample low at short horizons).
            self.errors[self.pos % AVERAGE] = now[None] - then_mean
            mean_error = self.errors.mean(axis=0)
            # Quantile tracking: the scale moves up when an error falls outside +-1 scaled sd
            # and down when inside, balanced where 68.3 % fall inside (a stochastic
            # approximation of the 1-sd quantile; Robbins & Monro 1951). It needs no
            # Gaussian errors: the realistic world's are heavy-tailed at long horizons.
            # The averaged error's white noise is added to the issued variance it is judged by.
            # Measured: the sensors' noise, averaged over AVERAGE steps, adds to the error; an
            # estimate's comparison (vz) lacks its own error P(0), which is taken off.
            noise = offset
            judged = np.sqrt(np.maximum(then_var + noise[None], 1e-6 * then_var))
            valid = (self.age[None, :] >= steps[:, None] + AVERAGE - 1)[..., None]     # (H, n, 1)
            scaled = self.scale_now * judged.transpose(1, 0, 2)
            outside = (np.abs(mean_error).transpose(1, 0, 2) > scaled).astype(float)
            step = np.where(valid.transpose(1, 0, 2), QUANTILE_GAIN * (outside - OUTSIDE_1SD), 0.0)
            self.scale_now *= np.exp(step)
            self.past_mean[self.pos] = mean
            self.past_var[self.pos] = std**2
            np.multiply(std, self.scale(), out=self.std_out)
        self.age += 1

    def scale_sq(self) -> np.ndarray:
        """(n, H, 4) the calibration's factor on the variance (the tracked scale, squared)."""
        if self.revealed[0] and not self.revealed[1]:
            # vz, not measured, takes z's scale at each horizon: the two come from one filter
            # and share their errors' causes. (Its own comparison, the forecast against the
            # estimate now less the estimate's P(0), over-covered: 75-88 % at +-1 sd.)
            scale = self.scale_now.copy()
            scale[:, :, 1] = scale[:, :, 0]
            return scale**2
        return self.scale_now**2

    def scale(self) -> np.ndarray:
        """(n, H, 4) the calibration factor on the std (ones without calibration)."""
        if not self.calibrate:
            return np.ones_like(self.std)
        return np.sqrt(self.scale_sq())

    # ---------------------------------------------------------------- warm-up
    def warm_up(self, idx: np.ndarray, y: np.ndarray) -> None:
        """Run envs idx's filter from a cold start over past measurements y (k, W + 1, m); 'now' is the last."""
        k = idx.size
        sub = _Predictor.__new__(_Predictor)
        sub.__dict__.update({key: val for key, val in self.__dict__.items()})
        sub._allocate(k)
        first = 0
        if self.bank is not None:
            # The nominal design alone over the record's start (one filter: cheap), then every
            # design from its regression on that estimate (AdaptivePredictor.start_state), so
            # no design carries a cold-start transient into the episode; the bank (weights
            # and calibration) runs the last BANK_WARMUP_S.
            first = max(y.shape[1] - int(round(BANK_WARMUP_S / self.motion.config.dt)), 0)
            x_hat = np.zeros((k, self.nominal_K.shape[1]))
            for t in range(first):
                x_hat = x_hat @ self.nominal_CL + y[:, t] @ self.nominal_K
            sub.x = self.bank.start_state(x_hat)
        sub.std_out = np.zeros_like(sub.std)
        for t in range(first, y.shape[1]):
            sub.step(y[:, t])
        self.x[idx] = sub.x
        self.mean[idx] = sub.mean
        self.std[idx] = sub.std
        shift = self.pos - sub.pos                            # align the rings' clocks
        self.past_mean[:, idx] = np.roll(sub.past_mean, shift, axis=0)
        self.past_var[:, idx] = np.roll(sub.past_var, shift, axis=0)
        self.age[idx] = sub.age
        self.scale_now[idx] = sub.scale_now
        self.errors[:, :, idx] = np.roll(sub.errors, self.pos - sub.pos, axis=0)
        if self.calibrate:
            self.std_out[idx] = sub.std_out

    # ---------------------------------------------------------------- idle envs
    def keep(self, idle: np.ndarray) -> dict[str, np.ndarray]:
        names = ("x", "mean", "std", "age", "scale_now", "past_mean", "past_var")
        kept = {name: getattr(self, name)[idle].copy() for name in names[:-2]}
        kept.update(past_mean=self.past_mean[:, idle].copy(), past_var=self.past_var[:, idle].copy(),
                    errors=self.errors[:, :, idle].copy())
        if self.calibrate:
            kept["std_out"] = self.std_out[idle].copy()
        return kept

    def restore(self, idle: np.ndarray, kept: dict[str, np.ndarray]) -> None:
        for name, value in kept.items():
            if name in ("past_mean", "past_var"):  # rotated: the shared ring clock moved on
                getattr(self, name)[:, idle] = np.roll(value, 1, axis=0)
            elif name == "errors":
                self.errors[:, :, idle] = np.roll(value, 1, axis=0)
            else:
                getattr(self, name)[idle] = value


def check_motion_args(config: Any, n_envs: Any) -> int:
    """A motion core's arguments: a MotionConfig and N >= 1 (TypeError / ValueError otherwise)."""
    if not isinstance(config, MotionConfig):
        raise TypeError(f"config must be a MotionConfig, got {type(config).__name__}")
    if isinstance(n_envs, bool) or not isinstance(n_envs, (int, np.integer)) or n_envs < 1:
        raise ValueError(f"n_envs = {n_envs!r} must be an integer >= 1")
    return int(n_envs)


def reset_rows(rngs: Sequence[np.random.Generator], mask: np.ndarray | None, n_envs: int) -> np.ndarray:
    """The envs a reset starts: all (mask None) or the masked ones; one generator per env checked."""
    if len(rngs) != n_envs:
        raise ValueError(f"rngs must hold one Generator per env ({n_envs}), got {len(rngs)}")
    if mask is None:
        return np.arange(n_envs)
    mask = np.asarray(mask)
    if mask.dtype != bool or mask.shape != (n_envs,):
        raise ValueError(f"mask must be a boolean array of shape ({n_envs},), got {mask.dtype} {mask.shape}")
    return np.flatnonzero(mask)


def check_active(active: Any, n_envs: int) -> np.ndarray:
    """A step's ``active`` mask: a boolean array of shape (N,)."""
    active = np.asarray(active)
    if active.dtype != bool or active.shape != (n_envs,):
        raise ValueError(f"active must be a boolean array of shape ({n_envs},), got {active.dtype} {active.shape}")
    return active


#: Past, s, the optimal predictor weighs: its error is within 1 % of a 60 s memory's at
#: every horizon (the roll resonance's slow decay sets it; docs/worlds.md).
OPTIMAL_MEMORY_S = 40.0
_OPTIMAL_CACHE: dict[tuple, Any] = {}


def optimal_predictor(config: MotionConfig) -> Any:
    """The optimal linear predictor (:class:`predictors.wiener.FiniteMemoryWiener`) of config's fixed sea.

    Its weights come from the field's exact autocovariance
    (:func:`ship_env.motion.covariance.field_autocovariance`) with OPTIMAL_MEMORY_S of
    past and the horizons 0 (the estimate now) and ``config.horizons``; cached per
    config (a few seconds to build; at most 16 kept).
    """
    from predictors.wiener import FiniteMemoryWiener

    key = (config.vessel, config.sea, config.heading, config.speed, config.point, config.dt, config.horizons,
           config.measured, config.noise_scale, config.spreading, config.swell_spreading, config.swell_heading,
           config.vibration)
    if key not in _OPTIMAL_CACHE:
        memory = int(round(OPTIMAL_MEMORY_S / config.dt))
        steps = [0, *config.horizon_steps]
        autocov, noise = field_autocovariance(config, memory + steps[-1])
        if len(_OPTIMAL_CACHE) >= 16:
            _OPTIMAL_CACHE.pop(next(iter(_OPTIMAL_CACHE)))
        _OPTIMAL_CACHE[key] = FiniteMemoryWiener(autocov, noise, 4, steps, memory)
    return _OPTIMAL_CACHE[key]


#: The optimal predictors' bank (predictor "wiener", filter_design "estimated"): heights x
#: modal frequencies. Heights cost one solve each (the signal's covariance scales with
#: Hs^2), and the likelihood tells them apart only by level: with 3 levels over sea states
#: 3-8 (0.8 / 3.0 / 11.5 m) a 5 m sea was read as 3 or 11.5 m and the std jumped with it.
OPTIMAL_BANK = {"hs_levels": 7, "size": 11}
_BANK_CACHE: dict[tuple, Any] = {}


def optimal_bank(config: MotionConfig, speed: float, heading: float) -> Any:
    """The optimal predictors of the wave field's bank of seas (:class:`predictors.wiener.WienerBank`).

    The grid of :data:`OPTIMAL_BANK` about ``config.nominal_sea`` (heights x modal
    frequencies, spanning sea states 3-8 as filter_design "estimated"'s Kalman bank), at this speed
    (m/s) and heading (deg), with the config's spreading, sensors and point. One field
    autocovariance per modal frequency: the signal's scales exactly with Hs^2 (the noise's
    does not), so the heights cost one solve each. Cached per config (at most 4 kept).
    """
    from predictors.wiener import FiniteMemoryWiener, WienerBank
    from ship_env.motion.bank import sea_grid, with_modal_frequency

    key = (config.vessel, config.nominal_sea, float(heading), float(speed), config.point, config.dt,
           config.horizons, config.measured, config.noise_scale, config.spreading, config.vibration)
    if key in _BANK_CACHE:
        return _BANK_CACHE[key]
    nominal = config.nominal_sea
    hs, wm = sea_grid(nominal, **OPTIMAL_BANK)
    memory = int(round(OPTIMAL_MEMORY_S / config.dt))
    steps = sorted({0, 1, *config.horizon_steps})
    m = len(config.measured)
    # Targets: the quantities and the measurements themselves (signal + noise, so the coloured
    # vibration's predictable part is predicted too and the innovations are what the sensors
    # cannot foresee), against the measured signals.
    aug = [0, 1, 2, 3, *range(4, 4 + m), *range(4, 4 + m)]
    cfg = dataclasses.replace(config, sea_range=None, speed=float(speed), heading=float(heading))
    levels = np.unique(wm)
    autocovs = field_autocovariances(cfg, [with_modal_frequency(nominal, float(w)) for w in levels],
                                     memory + steps[-1])
    signals = {w: R[:, aug][:, :, aug] for w, R in zip(levels, autocovs)}
    noise = sensor_noise(cfg).autocovariance(memory + steps[-1])
    designs = []
    for h, w in zip(hs, wm):
        scaled = signals[w] * (float(h) / nominal.hs) ** 2
        scaled[:, 4:4 + m, 4 + m:] += noise                           # E y(t + k) y(t)^T = R_ss + R_nn
        scaled[0, 4:4 + m, 4:4 + m] += noise[0]
        designs.append(FiniteMemoryWiener(scaled, noise, 4 + m, steps, memory))
    L, F = OPTIMAL_BANK["hs_levels"], OPTIMAL_BANK["size"]
    nominal_index = int(np.argmin(np.abs(np.log(hs / nominal.hs)) + np.abs(np.log(wm / nominal.modal_frequency))))
    bank = WienerBank(designs, 4, config.horizon_steps, (L, F), hs, wm, nominal_index)
    if len(_BANK_CACHE) >= 4:
        _BANK_CACHE.pop(next(iter(_BANK_CACHE)))
    _BANK_CACHE[key] = bank
    return bank


def _predictor_mode(config: MotionConfig) -> str:
    if config.predictor == "adaptive" or (config.predictor == "kalman" and config.filter_design == "estimated"):
        return "estimated"
    return config.predictor


def _sea_of(hs: float, peak_period: float, extra: np.ndarray) -> SeaState:
    """The SeaState (long-crested, one direction) of a drawn sea: what a "true" design is built for."""
    gamma, swell_hs, swell_tp, _ = (float(v) for v in extra)
    shape = "bretschneider" if not (gamma > 1.0) else "jonswap"
    kwargs: dict[str, Any] = {"shape": shape, "gamma": gamma if shape == "jonswap" else 3.3}
    if not np.isnan(swell_hs):
        kwargs.update(swell_hs=swell_hs, swell_peak_period=swell_tp)
    return SeaState(float(hs), float(peak_period), **kwargs)
