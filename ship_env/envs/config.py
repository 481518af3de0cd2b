"""The keywords every task takes: :class:`TaskConfig`, validated once, at construction.

The sea, prediction and reward keywords shared by ShipLanding-v0 and CraneTransfer-v0
(each env's config subclasses :class:`TaskConfig` with its own task keywords), the
horizon check (:func:`check_horizons`) and the defaults that belong to the envs
(:data:`DEFAULT_SEA_STATE`, :data:`MAX_HORIZON`, :data:`POINT_HALF_LENGTH`,
:data:`POINT_HALF_BEAM`). The motion layer's choices and defaults (``PREDICTORS``,
``DEFAULT_HORIZONS``, ``DEFAULT_SPEED``, ...) come from :mod:`ship_env.motion`, the
sea's valid ranges from :mod:`ship_env.sea.state`, the ship's speeds from
:mod:`ship_env.vessels.dd963`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ship_env.checks import check_choice, check_fixed_or_range, check_range
from ship_env.envs.contact import ContactLimits
from ship_env.envs.observation import CHANNEL_SCALES
from ship_env.motion import MotionConfig, SeaRange
from ship_env.motion.config import (
    DEFAULT_HEADING, DEFAULT_HORIZONS, DEFAULT_SPEED, FILTER_DESIGNS, HEADING_RANGE, PREDICTORS, TRUTHS, WORLDS,
    world_settings,
)
from ship_env.sea import SeaState, Spreading
from ship_env.sea.spectra import SHAPES
from ship_env.sea.state import GAMMA_RANGE, HS_RANGE, PEAK_PERIOD_RANGE
from ship_env.vessels.dd963 import SPEED_RANGE
from ship_env.vessels.presets import check_vessel

__all__ = ["ARGUMENTS_HEADER", "DEFAULT_SEA_STATE", "DEFAULT_VESSEL", "default_world", "MAX_HORIZON", "POINT_HALF_BEAM", "POINT_HALF_LENGTH",
           "TASK_ARGUMENT_ROWS", "TaskConfig", "check_horizons"]

#: The papers' sea: sea state 5 (Hs 10 ft, modal frequency 0.72 rad/s).
DEFAULT_SEA_STATE = 5
#: Longest forecast horizon accepted, s: far beyond any useful forecast, only guards against typos.
MAX_HORIZON = 60.0
#: The envs' vessel: the DD-963 from hydrodynamic data (BEM), the ship users train for;
#: "dd963-papers" reproduces the papers' model (ship_env.vessels.presets).
DEFAULT_VESSEL = "dd963"
#: Bounds of a task point's |x| and |y| from the CG, m: they only catch typos.
POINT_HALF_LENGTH = 100.0
POINT_HALF_BEAM = 30.0

#: The head of the env docstrings' Arguments table (indented as the docstrings are).
ARGUMENTS_HEADER = """\
    | keyword | default | unit | meaning |
    |---------|---------|------|---------|"""
#: Its rows for TaskConfig's sea, prediction and reward keywords, the same in every env
#: (``speed`` and the contact limits have per-env defaults: each env writes those rows).
TASK_ARGUMENT_ROWS = """\
    | `vessel` | "dd963" ("dd963-papers" with the crane's hook="semisub") | - | the ship: "dd963" (from a BEM database of a hull with the DD-963's main dimensions), "dd963-papers" (the papers' model, moves 2-19x too much in short waves), "s175" (ITTC S-175 container ship, ShipX data), "semisub", or a .json/.mat vessel file (docs/vessel-format.md) |
    | `sea_state` | None (= 5) | - | sea-state code 1-9 instead of `hs` and `peak_period`; the default, code 5, is the papers' sea (Hs 3.048 m, Tp 8.727 s) |
    | `hs` | 3.048 | m | significant wave height, in (0, 20]: a number, or a (low, high) range drawn uniformly per episode |
    | `peak_period` | 8.727 | s | spectral peak period, in [2, 25]: a number or a (low, high) range |
    | `heading` | 135 | deg | wave heading relative to the ship, in [0, 360) (180 = head seas, 90 = beam seas from starboard): a number or a (low, high) range |
    | `spectrum` | "bretschneider" | - | or "jonswap" (fixed seas; random seas take a `gamma` range) |
    | `gamma` | 3.3 | - | JONSWAP peak enhancement in [1, 10] with spectrum "jonswap"; a (low, high) range draws one per episode (spectral truth) |
    | `swell_hs` | None | m | a swell added to the wind sea, in (0, 20]: a number or a (low, high) range; needs `swell_peak_period` and, for a range, `swell_heading` |
    | `swell_peak_period` | None | s | the swell's peak period, in [2, 25] (JONSWAP, gamma 3.3): a number or a range |
    | `swell_heading` | None (= `heading`) | deg | the swell's direction relative to the ship, in [0, 360): a number or a range (spectral truth) |
    | `world` | "ideal" | - | "ideal": the filter's model is the truth (today's papers' world); "realistic": a short-crested wave field through the vessel's exact response, the sea estimated on line, the forecast std calibrated on line, the hull vibration in the sensors. Sets `truth`, `filter_design`, `spreading`, `calibrate` and `vibration`, which explicit keywords override |
    | `spreading` | None (the world's: Mitsuyasu s_max 10 in "realistic") | - | directional spreading: a number s_max of the Mitsuyasu cos-2s spreading (> 0), "long-crested", or a `ship_env.sea.Spreading` (spectral truth) |
    | `calibrate` | None (the world's) | - | scale the forecast std on line by the forecasts' realised errors (spectral truth) |
    | `vibration` | None (the world's) | - | the sensors see the 12 rad/s hull vibration as a coloured process (else as white noise of its variance; spectral truth) |
    | `predictor` | None (the world's: ideal "kalman", realistic "wiener") | - | "kalman": the Kalman filter of `filter_design`'s sea; "wiener" (realistic world): the optimal linear predictor from the last 40 s of measurements for `filter_design`'s sea, its directional statistics known ("estimated": a bank over Hs and modal frequency; "true": the bound no predictor beats); "adaptive": a bank of filters around `nominal_sea` (below); "oracle": the true future; "none": no forecast blocks |
    | `horizons` | (0.5, 1, 2, 3, 4, 5, 6, 7, 8, 10) | s | forecast horizons: strictly increasing, whole multiples of `dt`, at most 60 s |
    | `filter_design` | None (the world's: "true" ideal, "estimated" realistic) | - | "true": the filter is designed for the episode's sea; "nominal": for `nominal_sea`; "estimated": the sea estimated on line by a bank of designs over Hs and modal frequency around `nominal_sea` (spectral truth) (kalman only) |
    | `nominal_sea` | None (= sea state 5) | - | the design sea of "nominal" and "adaptive": a SeaState or a code 1-9 |
    | `truth` | None (the world's) | - | the simulated truth: "state-space" (the model) or "spectral" (random-phase components of the true spectrum through the exact response); or "recorded": measured motion replayed from `record` (episodes start at seeded random offsets; predictor "kalman" (the vessel's filter for the given sea), "oracle" or "none") |
    | `measured` | ("heave", "pitch", "roll") | - | measured channels at the CG; also "heave_velocity", "sway", "sway_velocity", "pitch_rate", "roll_rate", "yaw", "yaw_rate" |
    | `noise_scale` | 1.0 | - | factor on the sensor noise standard deviations, in [0, 100] (0 = perfect sensors) |
    | `dt` | 0.1 | s | time step, in (0, 1] |
    | `time_cost` | 0.02 | 1/s | reward lost per second of waiting |
    | `success_reward` | 1.0 | - | reward at a safe end |
    | `failure_penalty` | 1.0 | - | penalty at a failed end |
    | `excess_penalty` | 1.0 | - | further penalty per unit of `excess` |
    | `record` | None | - | with `truth="recorded"`: a motion CSV or a folder of them (docs/records.md: time s, heave m, pitch rad, roll rad) |"""


def default_world(vessel: str, hook: str = "fixed") -> str:
    """The world an env runs in when none is given: "ideal", for now.

    Users train agents for the real sea, so "realistic" is where the default belongs; it
    moves there when the realistic world's first env and resets cost what the ideal
    world's do (docs/worlds.md says what they cost today). The papers' model
    ("dd963-papers") and the crane's semisub hook (built on it) stay "ideal" even then:
    that is where the papers are reproduced.
    """
    return "ideal"


def check_horizons(value: Any, dt: float) -> tuple[float, ...]:
    """Forecast horizons, s: positive, strictly increasing, whole multiples of dt (the truth's step).

    Parameters
    ----------
    value
        A sequence of horizons, s, each in (0, :data:`MAX_HORIZON`].
    dt
        The step, s.

    Returns
    -------
    tuple of float
        The horizons.

    Raises
    ------
    TypeError
        If ``value`` is not a sequence of numbers.
    ValueError
        If it is empty, a horizon is out of range or not a multiple of dt, or they do
        not increase.
    """
    try:
        hz = tuple(float(h) for h in value)
    except TypeError:
        raise TypeError(f"horizons must be a sequence of seconds, got {value!r}") from None
    if not hz:
        raise ValueError("horizons must not be empty")
    for h in hz:
        if not (np.isfinite(h) and 0.0 < h <= MAX_HORIZON):
            raise ValueError(f"horizons = {value!r}: each horizon must lie in (0, {MAX_HORIZON}] s, got {h}")
        if abs(h / dt - round(h / dt)) > 1e-6:
            raise ValueError(f"horizons = {value!r}: {h} s is not a whole multiple of dt = {dt} s")
    if any(b <= a for a, b in zip(hz, hz[1:])):
        raise ValueError(f"horizons = {value!r} must be strictly increasing")
    return hz


@dataclass(frozen=True)
class TaskConfig:
    """Keywords every task takes, validated and normalised at construction.

    See the env docstrings (their Arguments tables) for meanings, units and defaults.
    ``hs``, ``peak_period``, ``heading`` and ``speed`` are each a number (fixed) or a
    ``(low, high)`` pair (drawn uniformly per episode); ``sea_state`` replaces hs and
    peak_period. The contact limits are redeclared by each task with its own defaults
    and sources.

    Raises
    ------
    TypeError, ValueError
        Naming the keyword, the value received and what is valid.
    """

    hs: float | tuple[float, float] | None = None
    peak_period: float | tuple[float, float] | None = None
    sea_state: int | None = None
    heading: float | tuple[float, float] = DEFAULT_HEADING
    speed: float | tuple[float, float] = DEFAULT_SPEED
    spectrum: str = "bretschneider"
    gamma: float | tuple[float, float] = 3.3
    swell_hs: float | tuple[float, float] | None = None
    swell_peak_period: float | tuple[float, float] | None = None
    swell_heading: float | tuple[float, float] | None = None
    world: str | None = None
    spreading: Any = None
    calibrate: bool | None = None
    vibration: bool | None = None
    predictor: str | None = None
    horizons: tuple[float, ...] = DEFAULT_HORIZONS
    filter_design: str | None = None
    nominal_sea: SeaState | int | None = None
    truth: str | None = None
    measured: tuple[str, ...] = ("heave", "pitch", "roll")
    noise_scale: float = 1.0
    dt: float = 0.1
    time_cost: float = 0.02
    success_reward: float = 1.0
    failure_penalty: float = 1.0
    excess_penalty: float = 1.0
    max_relative_velocity: float = 1.0
    max_roll_deg: float | None = None
    max_pitch_deg: float | None = None
    vessel: str | None = None
    record: str | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__  # frozen: normalise every field once, here
        set_(self, "vessel", check_vessel(DEFAULT_VESSEL if self.vessel is None else self.vessel))
        if self.sea_state is not None and (self.hs is not None or self.peak_period is not None):
            raise ValueError(
                f"give either sea_state (got {self.sea_state!r}) or hs/peak_period "
                f"(got hs={self.hs!r}, peak_period={self.peak_period!r}), not both"
            )
        code = DEFAULT_SEA_STATE if self.sea_state is None else self.sea_state
        preset = SeaState.from_code(code)  # raises ValueError naming the code
        if preset.is_calm:
            raise ValueError(f"sea_state = {code!r} is a calm sea: nothing to forecast; use a code of 1..9")
        hs = preset.hs if self.hs is None else self.hs
        tp = preset.peak_period if self.peak_period is None else self.peak_period
        set_(self, "hs", check_fixed_or_range("hs", hs, *HS_RANGE, low_open=True))
        set_(self, "peak_period", check_fixed_or_range("peak_period", tp, *PEAK_PERIOD_RANGE))
        set_(self, "heading", check_fixed_or_range("heading", self.heading, *HEADING_RANGE))
        if not isinstance(self.heading, tuple) and self.heading >= HEADING_RANGE[1]:
            raise ValueError(f"heading = {self.heading!r} deg is outside [0, 360)")
        set_(self, "speed", check_fixed_or_range("speed", self.speed, *SPEED_RANGE))
        check_choice("spectrum", self.spectrum, SHAPES)
        if self.spectrum != "bretschneider" and self.random_sea:
            raise ValueError(f"spectrum = {self.spectrum!r} needs a fixed sea: random seas (ranges of hs, "
                             "peak_period, heading or speed) are Bretschneider, or JONSWAP with a gamma range")
        set_(self, "gamma", check_fixed_or_range("gamma", self.gamma, *GAMMA_RANGE))
        self._resolve_swell()
        self._resolve_world()
        set_(self, "dt", check_range("dt", self.dt, 0.0, 1.0, low_open=True))
        set_(self, "horizons", check_horizons(self.horizons, self.dt))
        if isinstance(self.nominal_sea, (int, np.integer)) and not isinstance(self.nominal_sea, bool):
            set_(self, "nominal_sea", SeaState.from_code(int(self.nominal_sea)))
        elif self.nominal_sea is not None and not isinstance(self.nominal_sea, SeaState):
            raise TypeError(f"nominal_sea must be a SeaState, a sea-state code 1..9 or None, got {self.nominal_sea!r}")
        if isinstance(self.measured, str) or not all(isinstance(c, str) for c in self.measured):
            raise TypeError(f"measured must be a sequence of channel names, got {self.measured!r}")
        set_(self, "measured", tuple(self.measured))
        for ch in self.measured:
            check_choice("measured channel", ch, tuple(CHANNEL_SCALES))
        if not self.measured:
            raise ValueError("measured must name at least one channel (the filter needs a measurement)")
        set_(self, "noise_scale", check_range("noise_scale", self.noise_scale, 0.0, 100.0))
        for name in ("time_cost", "success_reward", "failure_penalty", "excess_penalty"):
            set_(self, name, check_range(name, getattr(self, name), 0.0, 1e6))
        self.limits()  # validates the limits, naming their keywords

    def _resolve_swell(self) -> None:
        set_ = object.__setattr__
        given = {k: getattr(self, k) for k in ("swell_hs", "swell_peak_period", "swell_heading")}
        if given["swell_hs"] is None and given["swell_peak_period"] is None:
            if given["swell_heading"] is not None:
                raise ValueError(f"swell_heading = {given['swell_heading']!r} needs swell_hs and swell_peak_period")
            return
        if given["swell_hs"] is None or given["swell_peak_period"] is None:
            raise ValueError("swell_hs and swell_peak_period go together: give both or neither (got "
                             f"swell_hs={given['swell_hs']!r}, swell_peak_period={given['swell_peak_period']!r})")
        set_(self, "swell_hs", check_fixed_or_range("swell_hs", self.swell_hs, *HS_RANGE, low_open=True))
        set_(self, "swell_peak_period", check_fixed_or_range("swell_peak_period", self.swell_peak_period,
                                                             *PEAK_PERIOD_RANGE))
        if self.swell_heading is not None:
            set_(self, "swell_heading", check_fixed_or_range("swell_heading", self.swell_heading, *HEADING_RANGE))

    def _resolve_world(self) -> None:
        """The world's settings for the keywords left None; explicit ones override them."""
        set_ = object.__setattr__
        world = default_world(self.vessel, getattr(self, "hook", "fixed")) if self.world is None else self.world
        check_choice("world", world, WORLDS)
        set_(self, "world", world)
        preset = world_settings(world)
        truth = preset["truth"] if self.truth is None else self.truth
        check_choice("truth", truth, TRUTHS)
        set_(self, "truth", truth)
        predictor = self.predictor
        if predictor is None:  # the world's forecasts: "wiener" runs on the wave field only
            predictor = preset["predictor"] if truth == "spectral" or preset["truth"] == truth else "kalman"
        check_choice("predictor", predictor, PREDICTORS)
        set_(self, "predictor", predictor)
        design = self.filter_design
        if design is None:
            # A world's filter needs its truth: the estimated sea runs on the wave field only.
            design = preset["filter_design"] if truth == "spectral" or preset["truth"] == truth else "true"
            if design == "estimated" and truth != "spectral":
                design = "true"
        check_choice("filter_design", design, FILTER_DESIGNS)
        set_(self, "filter_design", design)
        spectral = truth == "spectral"
        for name in ("calibrate", "vibration"):
            value = getattr(self, name)
            if value is None:
                value = bool(preset[name]) and spectral
            elif not isinstance(value, (bool, np.bool_)):
                raise TypeError(f"{name} must be True, False or None, got {value!r}")
            set_(self, name, bool(value))
        spreading = self.spreading
        if spreading is None:
            spreading = preset["spreading"] if spectral else None
        elif isinstance(spreading, str):
            if spreading != "long-crested":
                raise ValueError(f"spreading = {spreading!r}: give a number s_max > 0 (Mitsuyasu), "
                                 "'long-crested' or a Spreading")
            spreading = None
        elif not isinstance(spreading, Spreading):
            s_max = check_range("spreading", spreading, 0.0, 1000.0, low_open=True)
            spreading = Spreading("mitsuyasu", s_max)
        set_(self, "spreading", spreading)

    def limits(self) -> ContactLimits:
        """The contact limits (angles converted from the ``*_deg`` keywords to rad)."""
        return ContactLimits.from_user(self.max_relative_velocity, self.max_roll_deg, self.max_pitch_deg)

    @property
    def random_sea(self) -> bool:
        """True when any of hs, peak_period, heading, speed is a (low, high) range."""
        return any(isinstance(getattr(self, k), tuple) for k in ("hs", "peak_period", "heading", "speed"))

    def motion_config(self, point: tuple[float, float]) -> MotionConfig:
        """The DeckMotion configuration for this task's point.

        Parameters
        ----------
        point
            (x forward, y to port) from the CG, m.

        Returns
        -------
        MotionConfig
            A random sea (``sea_range``) when any sea keyword is a range, else the fixed sea.
        """
        swell = self.swell_hs is not None
        if self.random_sea:
            as_range = lambda v: v if isinstance(v, tuple) else (v, v)  # noqa: E731  fixed = degenerate range
            swell_heading = self.heading if self.swell_heading is None else self.swell_heading
            sea_range = SeaRange(hs=as_range(self.hs), peak_period=as_range(self.peak_period),
                                 heading=as_range(self.heading), speed=as_range(self.speed),
                                 gamma=as_range(self.gamma) if isinstance(self.gamma, tuple) else None,
                                 swell_hs=as_range(self.swell_hs) if swell else None,
                                 swell_peak_period=as_range(self.swell_peak_period) if swell else None,
                                 swell_heading=as_range(swell_heading) if swell else None)
            sea = None
            heading = float(np.mean(sea_range.heading))
            speed = float(np.mean(sea_range.speed))
            swell_heading = None
        else:
            sea_range = None
            kwargs = {"swell_hs": self.swell_hs, "swell_peak_period": self.swell_peak_period} if swell else {}
            sea = SeaState(hs=self.hs, peak_period=self.peak_period, shape=self.spectrum, gamma=self.gamma, **kwargs)
            heading, speed = self.heading, self.speed
            swell_heading = self.swell_heading
        spectral = self.truth == "spectral"
        return MotionConfig(
            sea=sea, sea_range=sea_range, heading=heading, speed=speed, point=point, dt=self.dt,
            horizons=self.horizons, predictor=self.predictor, filter_design=self.filter_design,
            nominal_sea=self.nominal_sea, truth=self.truth, measured=self.measured,
            noise_scale=self.noise_scale, vessel=self.vessel, spreading=self.spreading,
            swell_spreading=world_settings("realistic")["swell_spreading"] if spectral and self.spreading else None,
            swell_heading=swell_heading, calibrate=self.calibrate, vibration=self.vibration,
            record=None if self.record is None else str(self.record),
        )

    @classmethod
    def keywords(cls) -> tuple[str, ...]:
        """The keyword names this config accepts, in declaration order."""
        return tuple(f.name for f in fields(cls))

    @classmethod
    def from_kwargs(cls, env_id: str, kwargs: Mapping[str, Any], also: Sequence[str] = ()) -> "TaskConfig":
        """Build the config, naming the env and the valid keywords when one is unknown.

        Parameters
        ----------
        env_id
            The Gymnasium id, for the error message.
        kwargs
            The env's keywords.
        also
            The constructor's own keywords (``render_mode``, ...), listed among the valid ones.

        Returns
        -------
        TaskConfig
            An instance of ``cls``.

        Raises
        ------
        TypeError
            If a keyword is unknown. The message has Python's own wording, ``got an
            unexpected keyword argument 'NAME'`` (clients such as TorchRL's GymEnv retry
            without a keyword only on that wording), then lists the valid keywords.
        """
        valid = set(cls.keywords()) | set(also)
        unknown = sorted(set(kwargs) - valid)
        if unknown:
            more = f" (also unknown: {', '.join(map(repr, unknown[1:]))})" if len(unknown) > 1 else ""
            raise TypeError(f"{env_id}: got an unexpected keyword argument {unknown[0]!r}{more}; "
                            f"valid keywords: {sorted(valid)}")
        return cls(**kwargs)
