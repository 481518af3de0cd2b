"""Rule-based agents that time a touchdown or a lift: the floor, the operator, the predictor, the ceiling.

Every agent has stable-baselines3's ``predict(obs, state=None, episode_start=None,
deterministic=True) -> (actions, state)``, batched over observations of shape (N, D) and
accepting a single observation of shape (D,), so the benchmark runs rule agents and
trained models through the same code.

- ``immediate``: commits at once (the floor).
- ``non-predictive``: commits when the motion measured *now* at the task point is within
  the limits, what an operator without a predictor does. The deck's vertical velocity is
  not measured, so it is estimated by a least-squares slope over the last ``window_s`` of
  measured displacement (the agent's recurrent ``state``).
- ``energy-index``: the operators' quiescent-period aid without a predictor: an energy
  index of the recent measured motion (kinetic + potential energy of the deck's vertical
  motion, roll and pitch over their energy at the task's limits, in the spirit of
  Ferrier's Energy Index / the US Navy's Landing Period Designator); commits in a lull
  with the index below a threshold (lift: also past a crest).
- ``predictive``: a quiescent-period rule on the Kalman forecasts: commit when the deck
  is predicted to stay within the limits, with a margin of ``k`` standard deviations,
  over the whole window in which contact (touchdown, set-down) or re-contact (lift)
  can happen.
- ``oracle``: the same rule on the true future (forecast std = 0); the benchmark hands it
  an observation whose forecast blocks hold the truth (the env's ``predictor="oracle"``
  layout).

How the envs judge (ship_env/envs/contact.py, landing.py, crane.py): after a commitment the
body moves at a constant speed (landing: ``descent_rate`` down; crane: the episode's
hoist speed, observed). Contact is the first time the gap body - deck closes; there the
closing speed ``deck_vz - body_vz`` must not exceed ``max_relative_velocity`` and, where
limited, |roll| and |pitch| of the deck must not exceed theirs. A lift fails if the deck
catches the rising load before it reaches ``lift_height``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, ClassVar

import numpy as np

from ship_env.checks import check_positive, check_range, check_real

#: Order of the forecast quantities (ship_env.motion.DeckMotion.QUANTITIES).
Z, VZ, ROLL, PITCH = range(4)


# --------------------------------------------------------------------------- what an agent knows

@dataclass(frozen=True)
class TaskSpec:
    """What a rule agent needs to know about its env, read from ``env.unwrapped``.

    ``slices``/``scale`` describe the observation the agent receives (name -> slice into
    the (D,) vector; SI value = obs * scale). Distances m, speeds m/s, angles rad, times s.
    """

    env_id: str
    kind: str                                  # "descent" (landing, set-down) or "lift"
    slices: dict[str, slice]
    scale: np.ndarray                          # (D,)
    horizons: tuple[float, ...]                # s
    dt: float                                  # s
    point: tuple[float, float]                 # task point (x fwd, y to port) from the CG, m
    measured: tuple[str, ...]                  # measured channels, in observation order
    max_relative_velocity: float               # m/s
    max_roll: float | None                     # rad
    max_pitch: float | None                    # rad
    descent_rate: float | None = None          # m/s (landing); None: read "hoist_speed" from obs
    lift_height: float | None = None           # m (lift)
    continuous: bool = False                   # Box action space (landing's continuous=True)
    time_limit_s: float | None = None          # s: the episode's truncation (the waiting limit); None: none

    @property
    def obs_dim(self) -> int:
        return int(self.scale.shape[0])

    @property
    def has_forecasts(self) -> bool:
        return "forecast_mean" in self.slices

    @classmethod
    def from_env(cls, env: Any) -> "TaskSpec":
        """Read the spec from a ship-env single or vector env (any wrappers)."""
        u = env.unwrapped
        cfg, task = u.config, u.task
        env_id = type(task).env_id
        operation = getattr(cfg, "operation", None)
        kind = "lift" if operation == "lift" else "descent"
        descent_rate = getattr(cfg, "descent_rate", None) if operation is None else None
        steps = getattr(u, "max_episode_steps", None)
        if steps is None and getattr(env, "spec", None) is not None:
            steps = env.spec.max_episode_steps
        return cls(
            env_id=env_id, kind=kind, slices=dict(u.observation_layout), scale=np.asarray(u.observation_scale, float),
            horizons=tuple(cfg.horizons), dt=float(cfg.dt), point=tuple(task.point), measured=tuple(cfg.measured),
            max_relative_velocity=task.limits.max_relative_velocity, max_roll=task.limits.max_roll,
            max_pitch=task.limits.max_pitch, descent_rate=descent_rate,
            lift_height=getattr(cfg, "lift_height", None) if kind == "lift" else None,
            continuous=bool(getattr(cfg, "continuous", False)),
            time_limit_s=None if steps is None else float(steps) * float(cfg.dt),
        )

    def without_forecasts(self) -> "TaskSpec":
        """The spec of the same env with ``predictor="none"``: the forecast blocks dropped.

        The env puts the forecast blocks last (ship_env.envs.observation.motion_entries), so the
        other blocks keep their slices; checked here rather than assumed."""
        if not self.has_forecasts:
            return self
        keep = {k: s for k, s in self.slices.items() if not k.startswith("forecast")}
        end = max(s.stop for s in keep.values())
        if min(self.slices["forecast_mean"].start, self.slices["forecast_std"].start) != end:
            raise ValueError(f"{self.env_id}: forecast blocks are not the last observation blocks")
        return replace(self, slices=keep, scale=self.scale[:end].copy())

    # -- reading observations (SI units)
    def value(self, obs: np.ndarray, name: str) -> np.ndarray:
        """(N, k) SI values of block ``name`` from (N, D) observations."""
        s = self.slices[name]
        return obs[:, s] * self.scale[s]

    def forecasts(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forecast mean and std, each (N, H, 4): z m, vz m/s, roll rad, pitch rad."""
        n, h = obs.shape[0], len(self.horizons)
        return (self.value(obs, "forecast_mean").reshape(n, h, 4),
                self.value(obs, "forecast_std").reshape(n, h, 4))

    def body_speed(self, obs: np.ndarray) -> np.ndarray:
        """(N,) speed of the body after commitment, m/s (> 0): descent rate or hoist speed."""
        if self.descent_rate is not None:
            return np.full(obs.shape[0], float(self.descent_rate))
        return self.value(obs, "hoist_speed")[:, 0]

    def measured_point_z(self, obs: np.ndarray) -> np.ndarray:
        """(N,) task-point vertical displacement from the measured channels, m (noisy).

        z - x*pitch + y*roll (DESIGN.md 3); channels not measured count as zero."""
        meas = self.value(obs, "measured")
        ch = {c: meas[:, j] for j, c in enumerate(self.measured)}
        if "heave" not in ch:
            raise ValueError(f"{self.env_id}: the non-predictive agent needs 'heave' among the measured channels")
        zero = np.zeros(obs.shape[0])
        x, y = self.point
        return ch["heave"] - x * ch.get("pitch", zero) + y * ch.get("roll", zero)

    def measured_angles(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N,) measured roll and pitch, rad (zeros if not measured)."""
        meas = self.value(obs, "measured")
        ch = {c: meas[:, j] for j, c in enumerate(self.measured)}
        zero = np.zeros(obs.shape[0])
        return ch.get("roll", zero), ch.get("pitch", zero)


# --------------------------------------------------------------------------- the SB3 interface

class RuleAgent:
    """Base class: SB3's ``predict`` over a batch; subclasses define ``decide``."""

    name: ClassVar[str] = ""
    #: The observation the agent must get: "kalman" (forecasts), "oracle" (true future), "none".
    view: ClassVar[str] = "none"
    #: False for agents that ignore the observation (they accept any layout).
    reads_obs: ClassVar[bool] = True

    def __init__(self, spec: TaskSpec) -> None:
        if spec.continuous:
            raise ValueError(f"agent {self.name!r} needs the Discrete(2) action space; "
                             f"{spec.env_id} was built with continuous=True")
        if self.view != "none" and not spec.has_forecasts:
            raise ValueError(f"agent {self.name!r} needs forecasts in the observation "
                             f"({spec.env_id} was built with predictor='none')")
        self.spec = spec if self.view != "none" else spec.without_forecasts()
        #: Observation sizes accepted: the agent's own layout and, for agents that ignore the
        #: forecasts, the full one too (its forecast blocks, last, are cut off unread).
        self.full_dim = spec.obs_dim

    def decide(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        """(N, D) observations -> (N,) bool commit decisions and the new state."""
        raise NotImplementedError

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Actions (N,) int64 (0 hold, 1 commit) for observations (N, D); a (D,) observation
        gives a 0-d action, as SB3 does. ``deterministic`` is accepted and ignored (rules are)."""
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        if single:
            obs = obs[None, :]
        if obs.ndim == 2 and self.reads_obs and obs.shape[1] == self.full_dim != self.spec.obs_dim:
            obs = obs[:, :self.spec.obs_dim]  # view "none" given the full observation: forecasts dropped
        if obs.ndim != 2 or (self.reads_obs and obs.shape[1] != self.spec.obs_dim):
            raise ValueError(f"agent {self.name!r}: observation shape {np.shape(observation)} does not match "
                             f"({self.spec.obs_dim},) or (N, {self.spec.obs_dim}) for {self.spec.env_id}")
        n = obs.shape[0]
        start = np.ones(n, bool) if episode_start is None else np.asarray(episode_start, bool).reshape(n)
        commit, state = self.decide(obs, state, start)
        actions = commit.astype(np.int64)
        return (actions[0] if single else actions), state

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.spec.env_id})"


class ImmediateAgent(RuleAgent):
    """Commits at the first step: the floor every timing rule must beat."""

    name = "immediate"
    reads_obs = False

    def decide(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        return np.ones(obs.shape[0], bool), state


class NonPredictiveAgent(RuleAgent):
    """Commits when the motion measured now is within the limits (no forecasts).

    Descent: estimated deck vz + body speed <= ``velocity_fraction`` x the closing-speed
    limit and |measured roll|, |pitch| <= ``angle_fraction`` x their limits. Lift: the deck
    is moving away from the hook (estimated vz < hoist speed). vz is the least-squares
    slope of the measured point displacement over the last ``window_s`` (m/s): a slope
    over about two periods of the 12 rad/s hull vibration averages most of it out, at the
    price of a lag of window_s / 2. ``state``: (N, W) past displacements, NaN = none yet.
    """

    name = "non-predictive"
    view = "none"

    def __init__(self, spec: TaskSpec, window_s: float = 1.0, velocity_fraction: float = 1.0,
                 angle_fraction: float = 1.0) -> None:
        super().__init__(spec)
        check_range("window_s", window_s, 2 * spec.dt, math.inf)  # at least two time steps
        self.samples = int(round(window_s / spec.dt)) + 1
        self.velocity_fraction = float(velocity_fraction)
        self.angle_fraction = float(angle_fraction)

    def initial_state(self, n: int) -> np.ndarray:
        return np.full((n, self.samples), np.nan)

    def estimate_velocity(self, history: np.ndarray) -> np.ndarray:
        """(N,) LS slope (m/s) of (N, W) displacement samples dt apart, oldest first; NaN
        until two samples exist."""
        t = (np.arange(self.samples) - (self.samples - 1)) * self.spec.dt
        ok = np.isfinite(history)
        cnt = ok.sum(axis=1)
        tw = np.where(ok, t, 0.0)
        zw = np.where(ok, history, 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            tm, zm = tw.sum(1) / cnt, zw.sum(1) / cnt
            dt_ = np.where(ok, t - tm[:, None], 0.0)
            slope = (dt_ * (zw - zm[:, None])).sum(1) / (dt_**2).sum(1)
        return np.where(cnt >= 2, slope, np.nan)

    def decide(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        n, spec = obs.shape[0], self.spec
        hist = self.initial_state(n) if state is None or np.shape(state) != (n, self.samples) else np.array(state)
        hist[episode_start] = np.nan
        hist = np.roll(hist, -1, axis=1)
        hist[:, -1] = spec.measured_point_z(obs)
        vz = self.estimate_velocity(hist)
        speed = spec.body_speed(obs)
        known = np.isfinite(vz)
        if spec.kind == "lift":
            ok = known & (vz < speed)
        else:
            ok = known & (vz + speed <= self.velocity_fraction * spec.max_relative_velocity)
            roll, pitch = spec.measured_angles(obs)
            if spec.max_roll is not None:
                ok &= np.abs(roll) <= self.angle_fraction * spec.max_roll
            if spec.max_pitch is not None:
                ok &= np.abs(pitch) <= self.angle_fraction * spec.max_pitch
        return ok, hist


class EnergyIndexAgent(RuleAgent):
    """An energy index of the recent measured motion: the operator's quiescent-period aid.

    What helicopter crews use today without a predictor: the US Navy's Landing Period
    Designator (LPD) lights green when an Energy Index (EI), computed from the ship motion
    measured over the last seconds and weighed against the aircraft's deck limits, shows
    a quiescent period (B. Ferrier, G. A. Ouellette, J. Duncan, "The Use of Manned Flight
    Simulation and an Active Quiescent Ship Motion Monitor to Better Define NATOPS/SHOL All
    Weather Shipboard Helicopter Deck Safety Limits"; reviewed by B. W. Sherman, "The
    Examination and Evaluation of Dynamic Ship Quiescence Prediction and Detection
    Methods for Application in the Ship-Helicopter Dynamic Interface", MS thesis,
    Virginia Tech, 2007). Those sources describe the EI as an energy-like sum of the
    motions normalised by the deck limits; they do not give its formula or weights, so
    the index below is ours, in that spirit (docs/benchmark.md, "The energy-index agent").

    Per motion q (the task point's vertical motion z; roll and pitch where the task
    limits them), from present and past measurements only (never the forecasts):

    - x_q: the measured value minus its mean over the last ``window_s`` (the least-squares
      line over the last ``rate_window_s`` gives the value and the rate xdot_q, as the
      non-predictive agent's velocity; this averages the 12 rad/s hull vibration out);
    - omega_q^2 = mean(xdot_q^2) / mean(x_q^2) over ``window_s``: the motion's mean
      frequency, rad/s (the operator knows the ship's periods; we estimate them);
    - E_q = potential + kinetic energy over the energy at the limit:
      E_z = (xdot_z^2 + omega_z^2 x_z^2) / V^2 with V the deck velocity the task allows
      (m/s: closing-speed limit - descent rate; lift: the hoisting speed, below which the
      deck cannot catch the rising load), and E_angle = (x^2 + xdot^2 / omega^2) / limit^2.
      sqrt(E_q) is the amplitude of an oscillation with the motion's present position,
      rate and frequency, over the limit: E_q < 1 means that if the motion keeps its
      present energy it stays within the limit at every phase.

    EI = weight_z E_z + weight_roll E_roll + weight_pitch E_pitch (dimensionless),
    averaged over the last ``smooth_s`` (0: the present value). The agent commits when
    ``window_s`` of measurements are in hand, EI <= ``threshold`` (1: one term at the
    energy of its limit), and EI <= ``lull`` x its mean over the last ``window_s`` (a lull: the motion
    quieter than it has just been). Lift: also when the deck is moving away from the load
    (estimated vz < hoisting speed, the non-predictive agent's rule), which, because the
    agent waits, first holds just past a crest.

    Defaults tuned on seeds 100000-100199 of sea states 4-7, not the benchmark's 0-199
    (docs/benchmark.md). ``state``: a dict of (N, ...) histories (NaN = none yet), reset
    per episode.

    Parameters
    ----------
    spec
        The env's :class:`TaskSpec` (heave must be measured).
    threshold
        EI limit, dimensionless, in (0, inf] (inf: not used). None: 2.5 for descents
        (landing, set-down), inf for lifts (no finite threshold helped a lift in tuning).
    lull
        Largest EI over its mean over the last ``window_s``, in (0, inf] (inf: not used).
    window_s
        History for the frequencies, levels and the lull, s, in [1, 50]; the agent holds
        until it has that much.
    rate_window_s
        Least-squares window of the values and rates, s, in [2 dt, window_s / 2].
    smooth_s
        Running mean of the EI, s, in [0, window_s] (0: the present value; smoothing only
        delayed the index in tuning).
    weight_z, weight_roll, weight_pitch
        The terms' weights, each in [0, 100]; the angles count only where the task limits
        and measures them.
    """

    name = "energy-index"
    view = "none"
    #: Default thresholds by task kind (tuned; see the docstring).
    DEFAULT_THRESHOLD = {"descent": 2.5, "lift": math.inf}

    def __init__(self, spec: TaskSpec, threshold: float | None = None, lull: float = 0.7, window_s: float = 10.0,
                 rate_window_s: float = 1.0, smooth_s: float = 0.0, weight_z: float = 1.0,
                 weight_roll: float = 1.0, weight_pitch: float = 1.0) -> None:
        super().__init__(spec)
        if "heave" not in spec.measured:
            raise ValueError(f"agent {self.name!r} needs 'heave' among the measured channels of {spec.env_id}, "
                             f"got {spec.measured}")
        dt = spec.dt
        self.threshold = _check_open_to_inf("threshold", self.DEFAULT_THRESHOLD[spec.kind]
                                            if threshold is None else threshold)
        self.lull = _check_open_to_inf("lull", lull)
        window_s = check_range("window_s", window_s, 1.0, 50.0)
        rate_window_s = check_range("rate_window_s", rate_window_s, 2 * dt, window_s / 2)
        smooth_s = check_range("smooth_s", smooth_s, 0.0, window_s)
        self.rate_samples = int(round(rate_window_s / dt)) + 1
        self.window = int(round(window_s / dt)) + 1
        self.smooth = int(round(smooth_s / dt)) + 1
        names, limits = ["z"], [math.nan]
        weights = [check_range("weight_z", weight_z, 0.0, 100.0)]
        for q, lim, w in (("roll", spec.max_roll, weight_roll), ("pitch", spec.max_pitch, weight_pitch)):
            w = check_range(f"weight_{q}", w, 0.0, 100.0)
            if spec.kind == "descent" and lim is not None and q in spec.measured and w > 0:
                names.append(q)
                limits.append(lim)
                weights.append(w)
        self.quantities = tuple(names)                     # "z" first, then the judged angles
        self.limits = np.asarray(limits)                   # rad (nan for z)
        self.weights = np.asarray(weights)
        t = (np.arange(self.rate_samples) - (self.rate_samples - 1) / 2) * dt
        self._t = t / float((t**2).sum())                  # LS slope weights, centred window

    def initial_state(self, n: int) -> dict[str, np.ndarray]:
        q = len(self.quantities)
        return {"raw": np.full((n, q, self.rate_samples), np.nan),   # measured values
                "value": np.full((n, q, self.window), np.nan),       # LS-smoothed values
                "rate": np.full((n, q, self.window), np.nan),        # LS rates, per s
                "ei": np.full((n, self.window), np.nan),
                "steps": np.zeros(n, dtype=np.int64)}

    def allowed_velocity(self, obs: np.ndarray) -> np.ndarray:
        """(N,) deck vertical velocity the task allows, m/s (V in the docstring)."""
        speed = self.spec.body_speed(obs)
        if self.spec.kind == "lift":
            return speed
        return np.maximum(self.spec.max_relative_velocity - speed, 1e-9)

    def measurements(self, obs: np.ndarray) -> np.ndarray:
        """(N, Q) the measured task-point z (m) and the judged angles (rad), now."""
        roll, pitch = self.spec.measured_angles(obs)
        values = {"z": self.spec.measured_point_z(obs), "roll": roll, "pitch": pitch}
        return np.stack([values[q] for q in self.quantities], axis=1)

    def index(self, value: np.ndarray, rate: np.ndarray, allowed_velocity: np.ndarray) -> np.ndarray:
        """(N,) EI from (N, Q, W) histories of values and rates (latest last; NaN = none)
        and the (N,) allowed deck velocity V, m/s. See the class docstring."""
        dev = value - _nanmean(value, axis=2)[..., None]
        ms_x = _nanmean(dev**2, axis=2)                      # mean square of x_q
        ms_v = _nanmean(rate**2, axis=2)                     # mean square of xdot_q
        x, v = dev[..., -1], rate[..., -1]
        # omega^2 = ms_v / ms_x, written so that a motionless record gives 0, not 0/0.
        with np.errstate(invalid="ignore", divide="ignore"):
            w2x2 = np.where(ms_x > 0, x**2 * ms_v / ms_x, 0.0)        # omega^2 x^2
            v2_w2 = np.where(ms_v > 0, v**2 * ms_x / ms_v, 0.0)       # xdot^2 / omega^2
        terms = (x**2 + v2_w2) / self.limits**2                       # angles; column 0 replaced
        terms[:, 0] = (v[:, 0] ** 2 + w2x2[:, 0]) / allowed_velocity**2
        return terms @ self.weights

    def decide(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        n = obs.shape[0]
        fresh = not isinstance(state, dict) or state["steps"].shape != (n,)
        st = self.initial_state(n) if fresh else {k: v.copy() for k, v in state.items()}
        for key, arr in st.items():
            arr[episode_start] = 0 if key == "steps" else np.nan
        st["raw"] = np.roll(st["raw"], -1, axis=2)
        st["raw"][..., -1] = self.measurements(obs)
        st["steps"] += 1
        fitted = (st["steps"] >= self.rate_samples)[:, None]             # the LS window is full
        raw = st["raw"]
        for key, new in (("value", raw.mean(axis=2)), ("rate", raw @ self._t)):
            st[key] = np.roll(st[key], -1, axis=2)
            st[key][..., -1] = np.where(fitted, new, np.nan)
        allowed = self.allowed_velocity(obs)
        st["ei"] = np.roll(st["ei"], -1, axis=1)
        st["ei"][:, -1] = np.where(fitted[:, 0], self.index(st["value"], st["rate"], allowed), np.nan)
        ready = st["steps"] >= self.window + self.rate_samples - 1         # window_s of fitted values
        ei = st["ei"][:, -self.smooth:].mean(axis=1) if self.smooth > 1 else st["ei"][:, -1]
        with np.errstate(invalid="ignore"):
            ok = ready & (ei <= self.threshold)
            if math.isfinite(self.lull):
                ok &= ei <= self.lull * _nanmean(st["ei"], axis=1)
        if self.spec.kind == "lift":
            ok &= st["rate"][:, 0, -1] < self.spec.body_speed(obs)
        return ok, st


def _nanmean(a: np.ndarray, axis: int) -> np.ndarray:
    """np.nanmean without its warning for all-NaN slices (they give NaN here too)."""
    ok = np.isfinite(a)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(ok, a, 0.0).sum(axis=axis) / ok.sum(axis=axis)


def _check_open_to_inf(name: str, value: Any) -> float:
    """``value`` as a float in (0, inf] (inf allowed: the criterion is off)."""
    x = check_real(name, value) if not (isinstance(value, float) and value == math.inf) else math.inf
    if not x > 0:
        raise ValueError(f"{name} = {value!r} is outside the valid range (0, inf]")
    return x


class PredictiveAgent(RuleAgent):
    """Quiescent-period rule on the forecasts: commit when the deck is predicted to stay
    within the limits, k standard deviations inside, over the window the task needs.

    The forecasts at the env's horizons are interpolated onto a grid of step dt (a
    not-a-knot cubic spline for the means, linear for the stds) and, beyond the last
    horizon, replaced by climatology (mean 0, std of the last horizon: the forecast has
    almost relaxed to the stationary distribution there).

    Descent (landing, set-down): the body at height h (observed) falls at speed r, so it
    meets a deck at z after (h - z) / r. With z(t) in mu_z(t) +- k sigma_z(t), contact
    happens between t_early (first t with h - r t <= mu_z + k sigma_z) and t_late (first
    t with h - r t <= mu_z - k sigma_z); the window is [t_early - dt - pad_s, t_late + pad_s].
    Safe when, everywhere in it, mu_vz + k sigma_vz + r <= velocity_fraction x limit (the
    env judges the closing speed deck_vz - body_vz) and |mu_angle| + k sigma_angle <= limit.

    Lift: the load leaves the deck at z0 (the forecast mean extrapolated to now) and rises
    at the hoist speed v to lift_height. Safe when, for every t from the first horizon to
    the clearing time, mu_z(t) + k sigma_z(t) + clearance <= z0 + v t, and the deck's mean
    vz until the first horizon is below v (it moves away from the load at lift-off).

    The deadline (``relax_s``): a timeout fails as surely as a hard contact, so when the
    forecasts are uncertain (long horizons, seas the model only approximates) waiting for
    a window safe at k sigma can cost more than it saves. Over the last ``relax_s`` before
    the latest commitment that still makes contact (or clears) within the episode's time
    limit, the margin shrinks linearly from k to 0 (the forecast mean's own window):
    k_eff = k min(1, (time_limit - time_waited - time_needed) / relax_s), time_needed the
    mean time to contact (h - mu_z) / r or to clear. ``relax_s = 0``, or an env without a
    time limit, keeps k throughout.
    """

    name = "predictive"
    view = "kalman"

    def __init__(self, spec: TaskSpec, k: float = 1.0, pad_s: float = 0.3, velocity_fraction: float = 1.0,
                 clearance: float = 0.0, max_window_s: float = 40.0, relax_s: float = 20.0) -> None:
        super().__init__(spec)
        for label, value in (("k", k), ("pad_s", pad_s), ("clearance", clearance), ("relax_s", relax_s)):
            check_positive(label, value, allow_zero=True)
        self.relax_s = float(relax_s)
        check_range("velocity_fraction", velocity_fraction, 0.0, 10.0, low_open=True)
        self.k, self.pad_s = float(k), float(pad_s)
        self.velocity_fraction, self.clearance = float(velocity_fraction), float(clearance)
        dt = spec.dt
        self.t = np.arange(int(round(max_window_s / dt)) + 1) * dt        # (G,) s from now
        self.mean_w, self.std_w, self.beyond = _interpolation_weights(np.asarray(spec.horizons), self.t)

    def on_grid(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forecast mean and std on the time grid ``self.t``, each (N, G, 4)."""
        mean, std = self.forecasts(obs)
        mu = np.einsum("gh,nhq->ngq", self.mean_w, mean)
        sd = np.einsum("gh,nhq->ngq", self.std_w, std)
        mu[:, self.beyond] = 0.0  # climatology beyond the last horizon
        return mu, sd

    def forecasts(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.spec.forecasts(obs)

    def decide(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        if self.spec.kind == "lift":
            return self.safe_lift(obs), state
        return self.safe_descent(obs), state

    def contact_window(self, height: np.ndarray, speed: np.ndarray, mu_z: np.ndarray,
                       sd_z: np.ndarray, k: np.ndarray | float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(N, G) bool mask of grid times at which contact is plausible, and (N,) whether
        the latest plausible contact lies on the grid. height, speed (N,); mu_z, sd_z (N, G);
        k the margin in stds (default self.k; (N, 1) per env)."""
        k = self.k if k is None else k
        body = height[:, None] - speed[:, None] * self.t[None, :]
        early = body <= mu_z + k * sd_z
        late = body <= mu_z - k * sd_z
        g = self.t.size
        i_early = np.where(early.any(1), early.argmax(1), g)
        i_late = np.where(late.any(1), late.argmax(1), g - 1)
        # Contact lies between the last grid time before a crossing and the first one after:
        # both belong to the window, else a fast-changing vz is judged up to dt late.
        pad = int(round(self.pad_s / self.spec.dt))
        idx = np.arange(g)[None, :]
        window = (idx >= (i_early - 1 - pad)[:, None]) & (idx <= (i_late + pad)[:, None])
        return window, late.any(1)

    def margin(self, obs: np.ndarray, time_needed: np.ndarray) -> np.ndarray:
        """(N, 1) the margin in stds: k, shrinking to 0 over the last relax_s before the deadline."""
        k = np.full((obs.shape[0], 1), self.k)
        limit = self.spec.time_limit_s
        if self.relax_s == 0.0 or limit is None or "time_waited" not in self.spec.slices:
            return k
        left = limit - self.spec.value(obs, "time_waited")[:, 0] - time_needed
        return k * np.clip(left / self.relax_s, 0.0, 1.0)[:, None]

    def safe_descent(self, obs: np.ndarray) -> np.ndarray:
        spec = self.spec
        mu, sd = self.on_grid(obs)
        height = spec.value(obs, "height")[:, 0]
        speed = spec.body_speed(obs)
        k = self.margin(obs, np.maximum(height - mu[:, 0, Z], 0.0) / np.maximum(speed, 1e-9))
        window, bounded = self.contact_window(height, speed, mu[..., Z], sd[..., Z], k)
        closing = mu[..., VZ] + k * sd[..., VZ] + speed[:, None]
        bad = closing > self.velocity_fraction * spec.max_relative_velocity
        for q, limit in ((ROLL, spec.max_roll), (PITCH, spec.max_pitch)):
            if limit is not None:
                bad |= np.abs(mu[..., q]) + k * sd[..., q] > limit
        return bounded & ~(bad & window).any(axis=1)

    def safe_lift(self, obs: np.ndarray) -> np.ndarray:
        spec = self.spec
        mu, sd = self.on_grid(obs)
        v = spec.body_speed(obs)
        z0 = mu[:, 0, Z]                                               # the filter's estimate now
        load = z0[:, None] + v[:, None] * self.t[None, :]
        clear_time = (spec.lift_height - z0) / np.maximum(v, 1e-9)    # (N,) s until lift_height
        k = self.margin(obs, np.maximum(clear_time, 0.0))
        first = spec.horizons[0]
        judged = (self.t[None, :] >= first - 1e-9) & (self.t[None, :] <= clear_time[:, None] + spec.dt)
        caught = mu[..., Z] + k * sd[..., Z] + self.clearance > load
        early = self.t[None, :] < first - 1e-9
        closing = (mu[..., VZ] >= v[:, None]) & early
        return ~(caught & judged).any(axis=1) & ~closing.any(axis=1)


class OracleAgent(PredictiveAgent):
    """The predictive rule on the true future: the ceiling of any forecast-based timing.

    Its observation's forecast blocks must hold the true future (std 0), as an env with
    ``predictor="oracle"`` provides, or as the benchmark builds from the same episode."""

    name = "oracle"
    view = "oracle"

    def __init__(self, spec: TaskSpec, k: float = 0.0, pad_s: float = 0.0, **kwargs: Any) -> None:
        super().__init__(spec, k=k, pad_s=pad_s, **kwargs)


def _interpolation_weights(horizons: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Linear maps from values at the horizons (H,) to a time grid (G,): (G, H) spline
    weights for means, (G, H) linear weights for stds (held flat outside the horizons),
    and the (G,) mask of grid times beyond the last horizon.

    Interpolation is linear in the data, so applying the spline to the identity gives the
    weights once; every step is then one small matmul instead of a spline fit per env."""
    from scipy.interpolate import CubicSpline

    eye = np.eye(horizons.size)
    inside = t <= horizons[-1] + 1e-9
    mean_w = np.zeros((t.size, horizons.size))
    if horizons.size >= 4:
        mean_w[inside] = CubicSpline(horizons, eye, axis=0, bc_type="not-a-knot")(t[inside])
    else:
        mean_w[inside] = np.stack([np.interp(t[inside], horizons, e) for e in eye], axis=1)
    std_w = np.stack([np.interp(t, horizons, e) for e in eye], axis=1)
    return mean_w, std_w, ~inside


# --------------------------------------------------------------------------- registry

RULE_AGENTS: dict[str, type[RuleAgent]] = {
    cls.name: cls for cls in (ImmediateAgent, NonPredictiveAgent, EnergyIndexAgent, PredictiveAgent, OracleAgent)
}


def parse_agent_spec(text: str) -> tuple[str, dict[str, float]]:
    """'predictive' or 'predictive:k=1.5,pad_s=0.5' -> (name, params)."""
    name, _, rest = text.partition(":")
    name = name.strip()
    params: dict[str, float] = {}
    for item in filter(None, (p.strip() for p in rest.split(","))):
        key, eq, value = item.partition("=")
        try:
            if not eq:
                raise ValueError
            params[key.strip()] = float(value)
        except ValueError:
            raise ValueError(f"agent {text!r}: parameters must be key=number pairs, got {item!r}") from None
    return name, params


def make_rule_agent(name: str, spec: TaskSpec, **params: float) -> RuleAgent:
    """A rule agent by name ('immediate', 'non-predictive', 'energy-index', 'predictive', 'oracle')."""
    if name not in RULE_AGENTS:
        raise ValueError(f"unknown agent {name!r}; rule agents: {sorted(RULE_AGENTS)}")
    try:
        return RULE_AGENTS[name](spec, **params)
    except TypeError as error:
        raise ValueError(f"agent {name!r}: {error}") from None


__all__ = ["TaskSpec", "RuleAgent", "ImmediateAgent", "NonPredictiveAgent", "EnergyIndexAgent", "PredictiveAgent",
           "OracleAgent", "RULE_AGENTS", "make_rule_agent", "parse_agent_spec"]
