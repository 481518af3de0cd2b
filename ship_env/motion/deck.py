"""The motion core: truth, measurements, Kalman filter and forecasts, batched over N envs.

This is the one place where the vessel's linear model, its truth simulation, the
noisy sensors, the steady-state Kalman filter and the T-seconds-ahead forecasts meet.
Everything that does not change during an episode is precomputed per sea (and cached
per process), so a step is five numpy calls on preallocated arrays:

* truth: the state-space truth runs ``max(horizons)`` ahead of "now";
  ``[e, x_lead] @ [E; T] = [x_lead', quantities', measurements']`` fuses the noise, the
  exact discretization and the outputs, and a ring buffer keeps the true quantities
  and noisy measurements from now to the lead, so ``true_future`` is exact;
* filter + forecast: ``[y, x_post] @ K_big = [x_post', forecasts']`` fuses the
  predict/update ``x_post' = (I - K H) Ad x_post + K y`` with the forecast matrix of
  the four task quantities at every horizon; ``forecast_std`` is the steady Riccati
  value, computed once per sea;
* noise: each env draws its standard normals from its own generator in blocks of
  ``_BLOCK`` steps (the only per-env Python loop, once per block). A reset discards the
  env's unused rows and starts a fresh block, so what an env draws depends only on its
  own generator and its own steps, never on N or on the other envs.

A fixed sea shares one set of matrices ((N, n) @ (n, k) products); random seas
(``sea_range``) give each env its own, stacked (N, n, k) and zero-padded to the largest
model in the batch (state counts differ between bow, beam and head seas). Both paths
run the same arithmetic. Rows of a batched BLAS product may differ from the same rows
computed alone in the last bit (BLAS picks kernels by size), so batches and separate
instances agree to round-off (~1e-15 relative), which the stable filter never amplifies.

Sensor noise is white Gaussian with the covariance ``MeasurementModel.noise_covariance``
gives the filter (the hull vibration treated as white, as the papers' filter does), so
the realised forecast error is exactly what the Riccati equation predicts. The sea the
model only approximates (``truth="spectral"``, the realistic world) runs in
:class:`ship_env.motion.field.WaveFieldMotion`, same interface; :func:`deck_motion`
picks the one a config needs.

Arrays handed out (``true_now``, ``forecast_mean``, ...) are views of internal
buffers that later steps overwrite: copy them to keep them.

Why one module of about 800 lines: :class:`DeckMotion` is one batched state machine
whose reset and step paths (fixed sea, random seas, the adaptive bank)
write into the same preallocated ring, work and noise buffers; split over modules,
every piece would have to reach into the others' buffers. The per-sea matrices it
consumes are built in :mod:`ship_env.motion.designs`.
"""

from __future__ import annotations

import itertools
from typing import Any, Sequence

import numpy as np

from ship_env.motion.config import MotionConfig
from ship_env.motion.designs import DesignCache, frozen
from ship_env.motion.field import QUANTITIES, WaveFieldMotion, check_active, check_motion_args, reset_rows
from ship_env.sea import SeaState

__all__ = ["DeckMotion", "deck_motion"]

#: Steps of noise drawn per env per generator call. A constant (never a function of N)
#: so that when an env is reset and its unused rows are discarded, the number of draws
#: an env consumes depends only on its own history, not on the batch it lives in.
_BLOCK = 256

# ================================================================ the batch
def deck_motion(config: MotionConfig, n_envs: int) -> "DeckMotion | WaveFieldMotion":
    """The motion core a config needs: :class:`DeckMotion` for the state-space truth,
    :class:`~ship_env.motion.field.WaveFieldMotion` for the wave field (same interface)."""
    if not isinstance(config, MotionConfig):
        raise TypeError(f"config must be a MotionConfig, got {type(config).__name__}")
    if config.truth == "spectral":
        return WaveFieldMotion(config, n_envs)
    if config.truth == "recorded":
        from ship_env.motion.recorded import RecordedMotion

        return RecordedMotion(config, n_envs)
    return DeckMotion(config, n_envs)


class DeckMotion:
    """N envs' deck motion: truth, noisy measurements, filter forecasts. See the module doc.

    Call :meth:`reset` (all envs) before the first :meth:`step`. Beyond the contract:
    ``step(active)`` leaves idle envs untouched (next-step autoreset), and
    ``SeaRange.resolution`` sets the grid random seas are rounded to (for the cache).

    Parameters
    ----------
    config
        a :class:`MotionConfig`.
    n_envs
        N >= 1.

    Attributes
    ----------
    true_now : (N, 4)
        True QUANTITIES now: m, m/s, rad, rad. Like every attribute here, a view that
        later steps overwrite (N envs, H horizons, m channels).
    measured_now : (N, m)
        Noisy measurements now, in the channels' units.
    forecast_mean : (N, H, 4)
        Forecast of QUANTITIES at each horizon (kalman: filter; adaptive: the bank's
        mixture; oracle: the true future; none: zeros).
    forecast_std : (N, H, 4)
        Its error std (kalman: Riccati theory, fixed per episode; adaptive: the
        mixture's, every step; else zeros).
    true_future : (N, H, 4)
        The true QUANTITIES at now + horizons.
    previous_true : (N, 4)
        The true QUANTITIES one step before now (after a step).
    sea_params : (N, 4)
        hs m, peak_period s, heading deg, speed m/s.
    motion_std : (N, 4)
        Stationary std of QUANTITIES in the episode's sea.
    """

    QUANTITIES = QUANTITIES

    def __init__(self, config: MotionConfig, n_envs: int) -> None:
        n_envs = check_motion_args(config, n_envs)
        if config.truth != "state-space":
            raise ValueError(f"DeckMotion runs truth = 'state-space', got {config.truth!r}: "
                             "use deck_motion(config, n_envs) (WaveFieldMotion for the wave field)")
        self.config = config
        self.n_envs = N = int(n_envs)
        self._ctx = DesignCache(config)
        self._steps = np.asarray(config.horizon_steps)
        self._random = config.sea_range is not None
        self._kalman = config.predictor == "kalman"
        self._adaptive = config.predictor == "adaptive"
        self._estimate = self._kalman or self._adaptive  # draws a converged estimate at reset
        if self._adaptive:
            self._check_adaptive()

        # Probe model: fixes the buffers' sizes (and validates the fixed sea or the range's
        # centre, and the point) at construction rather than at the first reset.
        key0 = self._sea_key(self._probe_params())
        truth0 = self._ctx.truth(key0)
        self._check_point(key0)
        filt0 = self._ctx.filter(self._filter_key(key0)) if self._estimate else None
        m, nh = len(config.measured), len(self._steps)
        self._m, self._q, self._n_horizons = m, 4 + m, nh
        self._span = span = int(self._steps[-1]) + 1         # times kept: now .. now + max horizon
        # Ring slots: those span and the step before now, which a step leaves in place so that
        # previous_true needs no copy before the step (the single env's wait step).
        self._slots = span + 1
        # With random seas the model's state count depends on the sea (beam and head seas
        # excite fewer force terms): per-env matrices are zero-padded to a capacity that
        # grows when a larger model turns up. Padded states stay exactly zero.
        self._n = 0
        self._nf = 0
        self._r = 0
        self._size = np.zeros((N, 3), dtype=np.int64)  # each env's own (n, nf, r)

        # ---- buffers (all preallocated; a step allocates nothing)
        self._ring = np.zeros((self._slots, N, self._q))   # [quantities, measurements] per time
        self._rngs: list[np.random.Generator | None] = [None] * N
        self._refill_phase = np.zeros(N, dtype=np.int64)
        self._refill_due: list[bool] = [False] * _BLOCK   # phases at which some env's block runs out
        self._phase = 0
        self._now = 0
        self._wa = 0
        self._fa = 0
        self._ready = np.zeros(N, dtype=bool)
        self._all_ready = False                        # a Python bool: checked every step
        self.sea_params = np.zeros((N, 4))
        self.motion_std = np.zeros((N, 4))
        self.forecast_std = np.zeros((N, nh, 4))
        self._zeros = np.zeros((N, nh, 4))
        self._zeros.setflags(write=False)
        nf0 = filt0.closed_loop.shape[0] if filt0 is not None else 0
        if self._random:
            self._grow(truth0.Ad.shape[0], nf0, truth0.r)
        else:
            # One sea for all: shared 2-D matrices, plain (N, n) @ (n, k) products.
            self._n, self._nf, self._r = truth0.Ad.shape[0], nf0, truth0.r
            self._TE = truth0.TE
            self._allocate_state()
            self.sea_params[:] = self._probe_params()
            self.motion_std[:] = truth0.motion_std
            if self._kalman:
                self._K, self._F = filt0.K_big, filt0.F
                self.forecast_std[:] = filt0.std
            self._make_views()
        if self._adaptive:
            self._init_bank(key0, nf0)

    def _check_adaptive(self) -> None:
        cfg = self.config
        if cfg.truth != "state-space":
            raise ValueError(f"predictor = 'adaptive' needs truth = 'state-space', got {cfg.truth!r}")
        if getattr(cfg, "hook_on", "fixed") != "fixed":
            raise ValueError("predictor = 'adaptive' needs hook_on = 'fixed' (the bank models one ship)")
        r = cfg.sea_range
        if r is not None and (r.heading[0] != r.heading[1] or r.speed[0] != r.speed[1]):
            raise ValueError(f"predictor = 'adaptive' needs a fixed heading and speed (one bank of designs), "
                             f"got sea_range.heading = {r.heading!r}, speed = {r.speed!r}")

    def _init_bank(self, key: tuple, nf: int) -> None:
        """predictor="adaptive": the bank (cached per nominal sea, speed, heading) and its state."""
        bank = self._bank = self._ctx.bank(key[1], key[2])
        if bank.n_design_states != nf:
            raise RuntimeError(f"adaptive bank designs have {bank.n_design_states} states, the nominal filter {nf}")
        self._bank_x = bank.initial_state(self.n_envs)     # (N, S): G estimates, G log probabilities
        self._bank_mean = np.zeros((self.n_envs, self._n_horizons, 4))

    def _start_bank(self, idx: np.ndarray, x_hat: np.ndarray) -> None:
        """Every design of envs ``idx`` starts from its regression on the nominal filter's
        estimate x_hat (k, nf) (AdaptivePredictor.start_state: no design carries a cold-start
        transient), the weights mostly on the nominal design: the sea is learnt on line."""
        bank = self._bank
        x = bank.start_state(x_hat[:, :bank.n_design_states])
        self._bank_x[idx] = x
        self._bank_mean[idx], self.forecast_std[idx] = bank.forecast(x)

    def _step_bank(self, y: np.ndarray) -> None:
        """Every design's filter update and the weights from measurements y (N, m), then the
        mixture's forecast mean and std (AdaptivePredictor.step / forecast)."""
        bank = self._bank
        x = self._bank_x = bank.step(self._bank_x, y)
        self._bank_mean, std = bank.forecast(x)
        np.copyto(self.forecast_std, std)

    @property
    def modal_frequency_estimate(self) -> np.ndarray:
        """(N,) predictor="adaptive": the modal frequency the bank's weights stand for, rad/s."""
        if not self._adaptive:
            raise ValueError(f"modal_frequency_estimate needs predictor = 'adaptive', got {self.config.predictor!r}")
        return self._bank.modal_frequency(self._bank_x)

    def _allocate_state(self, old: dict[str, np.ndarray] | None = None,
                        old_sizes: tuple[int, int, int] | None = None) -> None:
        """(Re)allocate the per-env dynamic buffers for the current capacity (n, nf, r).

        With ``old`` buffers and their capacity, their contents are carried over, padded.
        """
        N, n, nf, r, m, q, nh = self.n_envs, self._n, self._nf, self._r, self._m, self._q, self._n_horizons
        w = r + m + n + q
        shapes = {"work0": (N, w), "work1": (N, w), "noise": (N, _BLOCK, r + m),
                  "filt0": (N, m + nf + 4 * nh), "filt1": (N, m + nf + 4 * nh)}
        bufs = {k: np.zeros(v) for k, v in shapes.items()}
        if old is not None:
            n0, nf0, r0 = old_sizes
            work = {1: ([r0, m, n0, q], [r, m, n, q])}
            layout = {"work0": work, "work1": work, "noise": {2: ([r0, m], [r, m])},
                      "filt0": {1: ([m, nf0, 4 * nh], [m, nf, 4 * nh])},
                      "filt1": {1: ([m, nf0, 4 * nh], [m, nf, 4 * nh])}}
            for k in bufs:
                bufs[k] = _embed(old[k], layout[k])
        self._work = (bufs["work0"], bufs["work1"])    # truth ping-pong [e, x, outputs]
        self._noise = bufs["noise"]                    # standard normals, rows by phase
        self._filt = (bufs["filt0"], bufs["filt1"])    # filter ping-pong [y, x_post, forecasts]

    def _grow(self, n: int, nf: int, r: int) -> None:
        """Raise the per-env capacity to (n, nf) states and r noises (random seas), keeping data."""
        n, nf, r = max(n, self._n), max(nf, self._nf), max(r, self._r)
        if (n, nf, r) == (self._n, self._nf, self._r):
            return
        N, m, q, nh = self.n_envs, self._m, self._q, self._n_horizons
        n0, nf0, r0 = self._n, self._nf, self._r
        if n0 == 0:
            old = None
            mats = {"TE": np.zeros((N, m, q)), "K": np.zeros((N, m, 4 * nh)), "F": np.zeros((N, 0, 4 * nh))}
        else:
            old = {"work0": self._work[0], "work1": self._work[1], "noise": self._noise,
                   "filt0": self._filt[0], "filt1": self._filt[1]}
            mats = {"TE": self._TE, "K": self._K, "F": self._F}
        self._n, self._nf, self._r = n, nf, r
        self._allocate_state(old, (n0, nf0, r0))
        self._TE = _embed(mats["TE"], {1: ([r0, m, n0], [r, m, n]), 2: ([n0, q], [n, q])})
        self._K = _embed(mats["K"], {1: ([m, nf0], [m, nf]), 2: ([nf0, 4 * nh], [nf, 4 * nh])})
        self._F = _embed(mats["F"], {1: ([nf0], [nf])})
        self._make_views()

    # ------------------------------------------------------------ set-up
    def vessel_model(self, i: int = 0) -> Any:
        """The vessel model (with the task point's outputs) of env ``i``'s current sea."""
        return self._ctx.vessel(self._sea_key(tuple(self.sea_params[i])))

    def linear_model(self, i: int = 0) -> Any:
        """The reduced :class:`~ship_env.statespace.LinearModel` env ``i``'s truth and filter run:
        outputs the task point's z, vz, roll, pitch, then the measured channels."""
        return self._ctx.model(self._sea_key(tuple(self.sea_params[i])))

    def _probe_params(self) -> tuple[float, float, float, float]:
        cfg = self.config
        if cfg.sea_range is None:
            return cfg.sea.hs, cfg.sea.peak_period, cfg.heading, cfg.speed
        r = cfg.sea_range
        mid = [0.5 * (lo + hi) for lo, hi in (r.hs, r.peak_period, r.heading, r.speed)]
        mid[2] %= 360.0
        return mid[0], mid[1], mid[2], mid[3]

    def _sea_key(self, params: tuple[float, float, float, float]) -> tuple:
        """Cache key (sea, speed, heading) of the episode's true sea."""
        cfg = self.config
        hs, tp, heading, speed = params
        sea = cfg.sea if cfg.sea_range is None else SeaState(hs, tp)
        return (sea, float(speed), float(heading))

    def _filter_key(self, truth_key: tuple) -> tuple:
        # The adaptive bank starts from the nominal filter's estimate, whatever filter_design.
        if self.config.filter_design == "true" and not self._adaptive:
            return truth_key
        return (self.config.nominal_sea,) + truth_key[1:]

    def _check_point(self, key: tuple) -> None:
        x, y = self.config.point
        ship = self._ctx.particulars(key)
        half_l, half_b = 0.5 * ship.length, 0.5 * ship.beam
        if abs(x) > half_l or abs(y) > half_b:
            raise ValueError(f"point = {self.config.point!r} m lies off the ship: need |x| <= {half_l:.2f} "
                             f"(half length) and |y| <= {half_b:.2f} (half beam)")

    def _make_views(self) -> None:
        """Precompute every per-slot / per-phase view the step uses (no view building per step)."""
        n, N = self._n, self.n_envs
        stacked = self._random

        def row(a: np.ndarray) -> np.ndarray:
            # (N, k) -> (N, 1, k) for the per-env (N, k, j) matrices of random seas.
            return a[:, None, :] if stacked else a

        e = self._r + self._m                          # work rows: [e (e), x (n), outputs (q)]
        # One env, shared matrices: np.dot reaches BLAS with less overhead than np.matmul
        # (0.45 vs 0.75 us a product; the same kernel, the same bits). It needs C-contiguous
        # outputs, which the (1, k) row slices are; at N > 1 they are not.
        self._mul = np.dot if N == 1 and not stacked else np.matmul
        self._w_e = tuple(w[:, :e] for w in self._work)
        self._w_in = tuple(row(w[:, :e + n]) for w in self._work)
        self._w_out = tuple(row(w[:, e:]) for w in self._work)
        self._w_obs = tuple(w[:, e + n:] for w in self._work)
        self._noise_rows = [self._noise[:, p] for p in range(_BLOCK)]
        slots = self._slots
        self._ring_y = [self._ring[s, :, 4:] for s in range(slots)]
        self._ring_true = [self._ring[s, :, :4] for s in range(slots)]  # views: no indexing per access
        self._ring_lead = [self._ring[(s + self._span) % slots] for s in range(slots)]  # a step's new lead, from now = s
        self._future_slots = [(s + self._steps) % slots for s in range(slots)]
        if self._kalman:
            m, nf = self._m, self._nf
            self._f_y = tuple(f[:, :m] for f in self._filt)
            self._f_in = tuple(row(f[:, :m + nf]) for f in self._filt)
            self._f_out = tuple(row(f[:, m:]) for f in self._filt)
            self._f_x = tuple(f[:, m:m + nf] for f in self._filt)
            self._f_mean = tuple(f[:, m + nf:].reshape(N, self._n_horizons, 4) for f in self._filt)

    # ------------------------------------------------------------ pickling
    #: Attributes that are views of the buffers (or hold them): rebuilt, not pickled,
    #: because unpickling would turn each view into a copy the step no longer writes.
    _VIEWS = ("_mul", "_w_e", "_w_in", "_w_out", "_w_obs", "_noise_rows", "_ring_y", "_ring_true", "_ring_lead",
              "_future_slots", "_f_y", "_f_in", "_f_out", "_f_x", "_f_mean")

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        for name in self._VIEWS:
            state.pop(name, None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._make_views()

    # ------------------------------------------------------------ outputs
    @property
    def true_now(self) -> np.ndarray:
        """(N, 4) true QUANTITIES now (view)."""
        return self._ring_true[self._now]

    @property
    def previous_true(self) -> np.ndarray:
        """(N, 4) true QUANTITIES one step before now (view; after a step, until the next one)."""
        return self._ring_true[self._now - 1]  # now = 0: [-1] is the last slot, as the ring wraps

    @property
    def measured_now(self) -> np.ndarray:
        """(N, m) noisy measurements now (view)."""
        return self._ring_y[self._now]

    @property
    def true_future(self) -> np.ndarray:
        """(N, H, 4) true QUANTITIES at now + horizons (a fresh gather on each access)."""
        return self._ring[self._future_slots[self._now], :, :4].transpose(1, 0, 2)

    @property
    def forecast_mean(self) -> np.ndarray:
        """(N, H, 4) forecast of QUANTITIES at each horizon (kalman / adaptive / oracle / zeros)."""
        if self._kalman:
            return self._f_mean[self._fa]
        if self._adaptive:
            return self._bank_mean
        if self.config.predictor == "oracle":
            return self.true_future
        return self._zeros

    # ------------------------------------------------------------ reset
    def reset(self, rngs: Sequence[np.random.Generator], mask: np.ndarray | None = None) -> None:
        """Start new episodes in the masked envs (all if ``mask`` is None).

        ``rngs[i]`` is env i's own generator; only masked envs draw from theirs, in this
        order: the sea (``random(4)``, with a sea range), then one ``standard_normal``
        call for the truth's stationary start, its first max(horizons) steps and the
        first noise block, then one ``integers(2**63)`` that seeds the generator of the
        estimate's draw (its normals given the truth). Every predictor makes exactly these
        draws from ``rngs[i]``, so a seed gives the same sea record -- at reset and in
        every later noise block -- for "kalman", "adaptive", "none" and "oracle".
        """
        idx = reset_rows(rngs, mask, self.n_envs)
        if idx.size == 0:
            return
        if not self._random and self._reset_fixed(rngs, idx):
            return
        m, span = self._m, self._span
        plans = []
        for i in idx:
            rng = rngs[i]
            if not isinstance(rng, np.random.Generator):
                raise TypeError(f"rngs[{i}] must be a numpy.random.Generator, got {type(rng).__name__}")
            self._rngs[i] = rng
            plan = self._plan_episode(int(i), rng)
            n_i, nf_i, r_i = plan["size"]
            # One call per env: the truth's start, its run-up to the lead, the first block.
            plan["z"] = rng.standard_normal(n_i + m + (span - 1 + _BLOCK) * (r_i + m))
            # The estimate draws from a child generator that every predictor seeds (one
            # integer), so rng's stream stays the truth's whatever the predictor needs.
            child = _child(rng)
            plan["z_e"] = child.standard_normal(nf_i)
            plans.append(plan)
        if self._random:
            self._grow(*np.max([p["size"] for p in plans], axis=0))
        n, nf, r = self._n, self._nf, self._r
        k = idx.size
        z0 = np.empty((k, n + m + nf))
        steps = np.empty((k, span - 1 + _BLOCK, r + m))
        starts = np.empty((k, n + m + nf, n + nf + self._q))
        for j, plan in enumerate(plans):
            n_i, nf_i, r_i = plan["size"]
            cut = n_i + m
            z0[j] = _embed(np.concatenate([plan["z"][:cut], plan["z_e"]]), {0: ([n_i, m, nf_i], [n, m, nf])})
            steps[j] = _embed(plan["z"][cut:].reshape(span - 1 + _BLOCK, r_i + m), {1: ([r_i, m], [r, m])})
            starts[j] = _embed(plan["start"], {0: ([n_i, m, nf_i], [n, m, nf]),
                                               1: ([n_i, nf_i, self._q], [n, nf, self._q])})
            if self._random:
                self._place(plan)
        self._start(idx, z0, starts)
        self._fill(idx, steps[:, :span - 1])
        self._finish_reset(idx, steps[:, span - 1:])

    def _reset_fixed(self, rngs: Sequence[np.random.Generator], idx: np.ndarray) -> bool:
        """``reset`` for a fixed sea: the same draws, in the same order, as the general path.

        Every env shares one plan (nothing is padded), so each env's normals go straight
        into its row of one (k, .) buffer -- ``standard_normal(out=row)`` gives the numbers
        ``standard_normal(size)`` would -- and the start matrix is broadcast, not stacked
        per env: no per-env copies, and no temporaries of tens of MB at large N. Returns
        False, having drawn nothing, if the plan's sizes are not the buffers' (then the
        general path runs)."""
        m, span, n, nf, r = self._m, self._span, self._n, self._nf, self._r
        k = idx.size
        for i in idx:
            if not isinstance(rngs[i], np.random.Generator):
                raise TypeError(f"rngs[{i}] must be a numpy.random.Generator, got {type(rngs[i]).__name__}")
        plan = self._plan_episode(int(idx[0]), rngs[idx[0]])  # a fixed sea draws nothing here
        if tuple(plan["size"]) != (n, nf, r):
            return False
        self._size[idx] = plan["size"]
        cut = n + m
        z = np.empty((k, cut + (span - 1 + _BLOCK) * (r + m)))
        z0 = np.empty((k, cut + nf))
        for j, i in enumerate(idx):
            rng = self._rngs[i] = rngs[i]
            # One call per env: the truth's start, its run-up to the lead, the first block.
            rng.standard_normal(out=z[j])
            # The estimate draws from a child generator that every predictor seeds (one
            # integer), so rng's stream stays the truth's whatever the predictor needs.
            _child(rng).standard_normal(out=z0[j, cut:])
        z0[:, :cut] = z[:, :cut]
        steps = z[:, cut:].reshape(k, span - 1 + _BLOCK, r + m)
        start = plan["start"]
        self._start(idx, z0, np.broadcast_to(start, (k,) + start.shape))
        self._fill(idx, steps[:, :span - 1])
        self._finish_reset(idx, steps[:, span - 1:])
        return True

    def _finish_reset(self, idx: np.ndarray, block: np.ndarray) -> None:
        """First noise block (k, _BLOCK, r + m) in draw order, and the envs' bookkeeping."""
        self._write_block(idx, block, self._phase)
        self._refill_phase[idx] = self._phase
        self._regroup()
        self._ready[idx] = True
        self._all_ready = bool(self._ready.all())

    def _plan_episode(self, i: int, rng: np.random.Generator) -> dict[str, Any]:
        """Env i's sea (drawn from rng with a range) and the designs it needs (cached)."""
        params = self.config.sea_range.draw(rng) if self._random else self._probe_params()
        key = self._sea_key(params)
        truth = self._ctx.truth(key)
        plan: dict[str, Any] = {"i": i, "params": params, "truth": truth}
        if self._estimate:
            fkey = self._filter_key(key)
            plan["filter"] = filt = self._ctx.filter(fkey)
            plan["start"] = self._ctx.start(key, fkey).init
            plan["size"] = (truth.Ad.shape[0], filt.closed_loop.shape[0], truth.r)
        else:
            plan["start"] = truth.init
            plan["size"] = (truth.Ad.shape[0], 0, truth.r)
        self._size[i] = plan["size"]
        return plan

    def _place(self, plan: dict[str, Any]) -> None:
        """Write env i's (padded) matrices into the per-env stacks (random seas)."""
        i, truth = plan["i"], plan["truth"]
        n, nf, m, q, nh = self._n, self._nf, self._m, self._q, self._n_horizons
        n_i, nf_i, r_i = plan["size"]
        r = self._r
        self._TE[i] = _embed(truth.TE, {0: ([r_i, m, n_i], [r, m, n]), 1: ([n_i, q], [n, q])})
        self.sea_params[i] = plan["params"]
        self.motion_std[i] = truth.motion_std
        if self._kalman:
            filt = plan["filter"]
            self._K[i] = _embed(filt.K_big, {0: ([m, nf_i], [m, nf]), 1: ([nf_i, 4 * nh], [nf, 4 * nh])})
            self._F[i] = _embed(filt.F, {0: ([nf_i], [nf])})
            self.forecast_std[i] = filt.std

    def _start(self, idx: np.ndarray, z: np.ndarray, starts: np.ndarray) -> None:
        """Stationary truth (and converged estimate) at 'now' for envs ``idx`` from normals z."""
        n, nf = self._n, self._nf
        vals = np.einsum("kd,kdj->kj", z, starts)      # (k, n + nf + q)
        self._ring[self._now, idx] = vals[:, n + nf:]
        e = self._r + self._m
        self._work[self._wa][idx, e:e + n] = vals[:, :n]
        if self._kalman:
            x_hat = vals[:, n:n + nf]
            buf = self._filt[self._fa]
            m = self._m
            buf[idx, m:m + nf] = x_hat
            F = self._F[idx] if self._random else self._F
            buf[idx, m + nf:] = _apply(x_hat, F)
        elif self._adaptive:
            self._start_bank(idx, vals[:, n:n + nf])

    def _fill(self, idx: np.ndarray, e: np.ndarray) -> None:
        """Run the truth of envs ``idx`` from now to now + max horizon, filling the ring.

        e: (k, span - 1, r + m) standard normals, one row per step.
        """
        n, span, k, w = self._n, self._span, idx.size, self._r + self._m
        TE = self._TE[idx] if self._random else self._TE
        E, T = TE[..., :w, :], TE[..., w:, :]
        shared = T.ndim == 2
        if shared:
            # One ((span - 1) k, r + m) product, rows time-major so that each step's block is
            # contiguous (a strided one cost 2-5 us a step to add): the same bits as k stacked
            # products (checked: tests/test_motion.py, the partial-reset trajectories).
            noise = np.matmul(np.ascontiguousarray(e.transpose(1, 0, 2)).reshape(-1, w), E).reshape(span - 1, k, -1)
        else:
            noise = _apply(e, E).transpose(1, 0, 2)    # (span - 1, k, n + q)
        # [x, outputs] of one step, ping-pong: each step's outputs go straight into its ring
        # slot (no (span - 1, k, n + q) record: at large N its fresh pages cost more than the work).
        rows = np.empty((2, k, n + self._q))
        x = self._work[self._wa][idx, w:w + n]
        # A shared T: the step's own product (np.dot for one env, as in _make_views), called
        # directly -- span - 1 products at every reset, where per-call overhead is the cost.
        mul = np.dot if shared and k == 1 else np.matmul
        everyone = k == self.n_envs  # idx is arange(N) (reset's own order): whole ring slots
        ring, slots, now, q = self._ring, self._slots, self._now, self._q
        # Some envs (an autoreset): their outputs collect in a small record, written to the ring
        # in one scatter after the loop instead of one fancy-indexed write a step.
        record = None if everyone else np.empty((span - 1, k, q))
        for t, row_noise in enumerate(noise):
            row = rows[t & 1]
            if shared:
                mul(x, T, out=row)
            else:
                _apply(x, T, out=row)
            row += row_noise
            x = row[:, :n]
            if everyone:
                ring[(now + 1 + t) % slots] = row[:, n:]
            else:
                record[t] = row[:, n:]
        if record is not None:
            ring[((now + 1 + np.arange(span - 1)) % slots)[:, None], idx[None, :]] = record
        self._work[self._wa][idx, w:] = row

    def _write_block(self, idx: np.ndarray, e: np.ndarray, phase: int) -> None:
        """Store envs' block of normals e (k, _BLOCK, r + m), in draw order, as noise rows.

        Row j of the block is used ``j`` steps after ``phase``, so it is stored at
        physical row (phase + j) % _BLOCK: every env then reads the same row each step.
        """
        cut = _BLOCK - phase
        self._noise[idx, phase:] = e[:, :cut]
        self._noise[idx, :phase] = e[:, cut:]

    def _refill(self, phase: int, active: np.ndarray | None = None) -> None:
        """Draw the next block for every (active) env whose block is used up at this phase."""
        idx = np.flatnonzero(self._refill_phase == phase)
        if active is not None:
            idx = idx[active[idx]]
        if idx.size == 0:
            return
        r, m = self._r, self._m
        if phase == 0 and np.all(self._size[idx, 2] == r):
            # The common case (envs reset together, one model size): straight into place.
            for i in idx:
                self._rngs[i].standard_normal(out=self._noise[i])
            return
        e = np.zeros((idx.size, _BLOCK, r + m))
        for j, i in enumerate(idx):
            r_i = int(self._size[i, 2])
            # Each env draws for its own model only, so its stream ignores the padding.
            draw = self._rngs[i].standard_normal((_BLOCK, r_i + m))
            e[j, :, :r_i], e[j, :, r:] = draw[:, :r_i], draw[:, r_i:]
        self._write_block(idx, e, phase)

    # ------------------------------------------------------------ step
    def step(self, active: np.ndarray | None = None) -> None:
        """Advance every env by dt: truth (at now + max horizon), measurement, filter, forecast.

        ``active`` (bool (N,), optional; an addition to the contract for next-step
        autoreset): envs not active keep their state and draw nothing, so each env's
        random stream depends only on its own steps.
        """
        if active is None and self._all_ready:  # the common case first: one test
            self._advance()
            return
        if not self._all_ready:
            raise RuntimeError("reset every env (reset(rngs)) before step()")
        active = check_active(active, self.n_envs)
        idle = np.flatnonzero(~active)
        if idle.size == 0:
            self._advance()
            return
        # Step everyone (one code path), then put the idle envs back where they were. The
        # shared clocks (ring slot, noise phase) moved on, so their per-env buffers are
        # rotated by one to keep their own "now" and their next unused noise row.
        wa = self._wa  # the step writes the slot before now: the idle envs' window stays intact
        if self._adaptive:  # the step makes new arrays: these stay the idle envs' state
            kept_bank = (self._bank_x, self._bank_mean, self.forecast_std[idle].copy())
        self._advance(refill=False)
        if self._adaptive:
            self._bank_x[idle], self._bank_mean[idle] = kept_bank[0][idle], kept_bank[1][idle]
            self.forecast_std[idle] = kept_bank[2]
        self._work[self._wa][idle] = self._work[wa][idle]
        self._ring[:, idle] = np.roll(self._ring[:, idle], 1, axis=0)
        self._noise[idle] = np.roll(self._noise[idle], 1, axis=1)
        self._refill_phase[idle] = (self._refill_phase[idle] + 1) % _BLOCK
        self._regroup()
        if self._kalman:
            self._filt[self._fa][idle] = self._filt[1 - self._fa][idle]
        if self._refill_due[self._phase]:
            # Only envs that just used their last row: an idle env whose (shifted) block
            # starts at this phase has a fresh block, not a spent one.
            self._refill(self._phase, active)

    def _advance(self, refill: bool = True) -> None:
        """One step of every env: the hot path, a few numpy calls on precomputed views."""
        now = self._now
        a = self._wa
        b = self._wa = 1 - a
        # Truth: [e, x_lead] @ TE = [x_lead', outputs'] (noise, dynamics and outputs in one).
        np.copyto(self._w_e[a], self._noise_rows[self._phase])
        self._mul(self._w_in[a], self._TE, out=self._w_out[b])
        np.copyto(self._ring_lead[now], self._w_obs[b])  # the slot before now becomes now + max horizon
        now = self._now = now + 1 if now + 1 < self._slots else 0
        p = self._phase = self._phase + 1 if self._phase + 1 < _BLOCK else 0
        if refill and self._refill_due[p]:
            self._refill(p)
        if self._kalman:
            fa = self._fa
            fb = self._fa = 1 - fa
            # Filter: y(now) into [y, x_post]; one matmul gives [x_post(now), forecasts].
            np.copyto(self._f_y[fa], self._ring_y[now])
            self._mul(self._f_in[fa], self._K, out=self._f_out[fb])
        elif self._adaptive:
            self._step_bank(self._ring_y[now])

    def _regroup(self) -> None:
        """The noise phases at which some env's block runs out (a Python list: tested every step).

        The envs themselves are found when a phase is due (``_refill``): one comparison over N,
        where a dict of groups rebuilt at every reset cost ~1 ms at N = 1024 once the envs'
        phases spread (episodes that end at different steps)."""
        self._refill_due = (np.bincount(self._refill_phase, minlength=_BLOCK) > 0).tolist()


def _child(rng: np.random.Generator) -> np.random.Generator:
    """The estimate's generator, seeded by one integer from ``rng``: ``default_rng(seed)`` is
    ``Generator(PCG64(seed))`` (the same stream), built directly at half its cost (12 vs 23 us,
    paid at every reset)."""
    return np.random.Generator(np.random.PCG64(rng.integers(2**63)))


def _embed(a: np.ndarray, blocks: dict[int, tuple[Sequence[int], Sequence[int]]]) -> np.ndarray:
    """Zero-pad ``a`` block-wise: along each listed axis, consecutive blocks of the given
    sizes move to the start of blocks of the given capacities (sizes <= capacities).

    E.g. ``{1: ([n_i, q], [n, q])}`` turns columns [x (n_i), outputs] into [x (n), outputs].
    Returns ``a`` itself when nothing needs padding (a fixed sea).
    """
    if all(list(sizes) == list(caps) for sizes, caps in blocks.values()):
        return a
    shape = list(a.shape)
    axes = sorted(blocks)
    pieces = []
    for ax in axes:
        sizes, caps = blocks[ax]
        shape[ax] = int(sum(caps))
        src, dst = np.cumsum([0, *sizes]), np.cumsum([0, *caps])
        pieces.append([(slice(src[b], src[b] + sizes[b]), slice(dst[b], dst[b] + sizes[b]))
                       for b in range(len(sizes))])
    out = np.zeros(shape)
    for combo in itertools.product(*pieces):
        si, di = [slice(None)] * a.ndim, [slice(None)] * a.ndim
        for ax, (s_, d_) in zip(axes, combo):
            si[ax], di[ax] = s_, d_
        out[tuple(di)] = a[tuple(si)]
    return out


def _apply(x: np.ndarray, M: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``x @ M`` for a shared matrix M (r, c) or per-env matrices M (k, r, c).

    x: (k, r) or (k, t, r) rows per env; returns (k, c) or (k, t, c).
    """
    if M.ndim == 2:
        return np.matmul(x, M, out=out)
    if x.ndim == 2:
        res = np.matmul(x[:, None, :], M, out=None if out is None else out[:, None, :])
        return res[:, 0]
    return np.matmul(x, M, out=out)
