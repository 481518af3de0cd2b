"""What the motion core simulates, measures and forecasts: :class:`MotionConfig`, :class:`SeaRange`.

The one home of the motion layer's choices (``PREDICTORS``, ``TRUTHS``,
``FILTER_DESIGNS``, ``HOOKS``) and defaults (``DEFAULT_HORIZONS``, ``DEFAULT_SPEED``,
``DEFAULT_HEADING``); the envs build their configs from these.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ship_env.checks import check_bounds, check_choice, check_point, check_positive, check_range, check_real
from ship_env.sea import SeaState, Spreading
from ship_env.sea.state import GAMMA_RANGE, HS_RANGE, PEAK_PERIOD_RANGE
from ship_env.vessels.dd963 import SPEED_RANGE
from ship_env.vessels.particulars import FLIGHT_DECK_SPOT
from ship_env.vessels.presets import check_vessel

__all__ = ["SeaRange", "MotionConfig", "world_settings"]

PREDICTORS = ("kalman", "none", "oracle", "adaptive", "wiener")
TRUTHS = ("state-space", "spectral", "recorded")
FILTER_DESIGNS = ("true", "nominal", "estimated")
#: Where the task point's motion is measured from: "fixed" (earth-fixed: the deck's own
#: motion) or "semisub" (a crane hook on the semi-submersible alongside: deck minus hook).
HOOKS = ("fixed", "semisub")
#: Forecast horizons, s, of the envs and MotionConfig (0.5 s steps up to 10 s).
DEFAULT_HORIZONS: tuple[float, ...] = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0)
#: The papers' sway-roll-yaw case (OTC 4388 appendix): 15.5 ft/s, waves 45 deg off the bow.
DEFAULT_SPEED = 15.5 * 0.3048  # m/s (4.72)
DEFAULT_HEADING = 135.0  # deg
#: Valid wave headings, deg, relative to the ship (180 head seas).
HEADING_RANGE = (0.0, 360.0)
#: The worlds an env can run in (:func:`world_settings`).
WORLDS = ("ideal", "realistic")
#: Tolerance, in steps, for a horizon to count as a multiple of dt.
_HORIZON_TOL = 1e-9

@dataclass(frozen=True)
class SeaRange:
    """Random seas, one per episode: each parameter uniform on its (low, high) range.

    Attributes
    ----------
    hs
        significant wave height range, m, inside (0, 20].
    peak_period
        peak period range, s, inside [2, 25].
    heading
        wave heading range, deg, inside [0, 360] (180 = head seas).
    speed
        ship speed range, m/s, inside [0, 12].
    resolution
        grid (hs m, peak_period s, heading deg, speed m/s) the draws are
        rounded to, so that seas repeat and their models come from the cache. The
        defaults are well inside the predictor's tolerance (the papers find modal
        frequency errors up to +-20 % harmless; 0.1 s of 8.7 s is 1 %).

    gamma
        JONSWAP peak-enhancement range, inside [1, 10]; None = Bretschneider (the
        papers' spectrum; JONSWAP with gamma 1 is the same shape). Spectral truth only.
    swell_hs, swell_peak_period, swell_heading
        ranges of a swell added to every sea (m, s, deg relative to the ship; its own
        direction): all three or none. Spectral truth only.

    Drawn values are rounded to ``resolution`` (gamma to 0.1, the swell's to the wind
    sea's steps).
    """

    hs: tuple[float, float] = (1.0, 5.0)
    peak_period: tuple[float, float] = (6.0, 12.0)
    heading: tuple[float, float] = (90.0, 180.0)
    speed: tuple[float, float] = (0.0, 8.0)
    resolution: tuple[float, float, float, float] = (0.1, 0.1, 5.0, 0.25)
    gamma: tuple[float, float] | None = None
    swell_hs: tuple[float, float] | None = None
    swell_peak_period: tuple[float, float] | None = None
    swell_heading: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "hs", check_bounds("SeaRange.hs", self.hs, 0.0, HS_RANGE[1]))
        if self.hs[0] <= 0.0:
            raise ValueError(f"SeaRange.hs = {self.hs!r}: the low bound must be > 0 m (a calm sea has no model)")
        set_(self, "peak_period", check_bounds("SeaRange.peak_period", self.peak_period, *PEAK_PERIOD_RANGE))
        set_(self, "heading", check_bounds("SeaRange.heading", self.heading, *HEADING_RANGE))
        set_(self, "speed", check_bounds("SeaRange.speed", self.speed, *SPEED_RANGE))
        res = tuple(float(r) for r in self.resolution)
        if len(res) != 4 or not all(np.isfinite(r) and r > 0 for r in res):
            raise ValueError(f"SeaRange.resolution = {self.resolution!r} must be 4 numbers > 0 "
                             "(hs m, peak_period s, heading deg, speed m/s)")
        set_(self, "resolution", res)
        if self.gamma is not None:
            set_(self, "gamma", check_bounds("SeaRange.gamma", self.gamma, *GAMMA_RANGE))
        swell = (self.swell_hs, self.swell_peak_period, self.swell_heading)
        if any(v is not None for v in swell) and any(v is None for v in swell):
            raise ValueError(f"SeaRange: swell_hs, swell_peak_period and swell_heading go together, got {swell!r}")
        if self.swell_hs is not None:
            set_(self, "swell_hs", check_bounds("SeaRange.swell_hs", self.swell_hs, 0.0, HS_RANGE[1]))
            if self.swell_hs[0] <= 0.0:
                raise ValueError(f"SeaRange.swell_hs = {self.swell_hs!r}: the low bound must be > 0 m")
            set_(self, "swell_peak_period",
                 check_bounds("SeaRange.swell_peak_period", self.swell_peak_period, *PEAK_PERIOD_RANGE))
            set_(self, "swell_heading", check_bounds("SeaRange.swell_heading", self.swell_heading, *HEADING_RANGE))

    @property
    def varies_shape(self) -> bool:
        """True when the draws include a JONSWAP gamma or a swell (spectral truth only)."""
        return self.gamma is not None or self.swell_hs is not None

    def draw(self, rng: np.random.Generator) -> tuple[float, float, float, float]:
        """One sea (hs m, peak_period s, heading deg, speed m/s) from ``rng.random(4)``."""
        u = rng.random(4)
        bounds = (self.hs, self.peak_period, self.heading, self.speed)
        out = []
        for (lo, hi), res, ui in zip(bounds, self.resolution, u):
            v = round(round((lo + ui * (hi - lo)) / res) * res, 9)
            # Rounding may step just past a bound: the bound itself is then the grid point.
            out.append(min(max(v, lo), hi))
        out[2] %= 360.0  # the vessel layer takes headings in [0, 360)
        return out[0], out[1], out[2], out[3]

    def draw_sea(self, rng: np.random.Generator) -> tuple[float, ...]:
        """One sea with its shape: :meth:`draw`'s four values, then JONSWAP gamma (1 =
        Bretschneider), swell Hs m, swell peak period s, swell heading deg (NaN without
        swell). Draws ``random(4)``, then ``random(1)`` with a gamma range, then
        ``random(3)`` with a swell."""
        hs, tp, heading, speed = self.draw(rng)
        gamma, swell = 1.0, (np.nan, np.nan, np.nan)
        if self.gamma is not None:
            lo, hi = self.gamma
            gamma = min(max(round(round((lo + rng.random() * (hi - lo)) / 0.1) * 0.1, 9), lo), hi)
        if self.swell_hs is not None:
            u = rng.random(3)
            res = (self.resolution[0], self.resolution[1], self.resolution[2])
            vals = []
            for (lo, hi), r, ui in zip((self.swell_hs, self.swell_peak_period, self.swell_heading), res, u):
                vals.append(min(max(round(round((lo + ui * (hi - lo)) / r) * r, 9), lo), hi))
            vals[2] %= 360.0
            swell = tuple(vals)
        return (hs, tp, heading, speed, gamma, *swell)


@dataclass(frozen=True)
class MotionConfig:
    """What to simulate, measure and forecast. All validated at construction.

    Attributes
    ----------
    sea
        the fixed sea (default sea state 5, the papers' sea). Ignored with ``sea_range``.
    sea_range
        a random sea per episode (overrides ``sea``, ``heading``, ``speed``).
    heading
        wave heading, deg (180 head seas, 90 beam seas, 0 following).
    speed
        ship speed, m/s.
    point
        task point (x forward, y to port), m from the centre of gravity; its
        vertical motion is z - x pitch + y roll. Default: the DD-963's flight-deck
        spot, ``vessels.particulars.FLIGHT_DECK_SPOT`` (50 m aft of the CG, the
        landing env's spot too).
    dt
        step, s, in (0, 1].
    horizons
        forecast times, s: positive, strictly increasing, multiples of dt.
    predictor
        "kalman" (filter forecasts), "none" (zeros), "oracle" (the truth) or
        "wiener" (spectral truth): the optimal linear predictor from the last 40 s of the
        same sensors for the design sea's exact directional statistics (finite-memory
        Wiener-Kolmogorov, :mod:`predictors.wiener`): with ``filter_design="true"`` (a
        fixed sea) the bound no predictor beats; "nominal" for ``nominal_sea``;
        "estimated" a bank of them over Hs and modal frequency weighted on line
        (:func:`ship_env.motion.field.optimal_bank`), the realistic world's predictor;
        "adaptive": a bank of steady-state filters designed around ``nominal_sea`` over
        modal frequencies (:func:`ship_env.motion.bank.bank_predictor`), weighted on line by their
        innovation likelihoods (MMAE); it starts each episode from the nominal filter's
        converged estimate and all weight on the nominal design. Needs a state-space
        truth and a fixed heading and speed (the bank is built for them).
    filter_design
        "true" (filter built for the episode's sea) or "nominal"
        (built for ``nominal_sea`` at the episode's heading and speed, which the
        ship knows; the sea itself is what the operator cannot know).
    nominal_sea
        design sea for "nominal" (default sea state 5).
    truth
        "state-space" (the model is the truth) or "spectral" (random-phase
        components from the true spectrum; the filter still uses the model), or
        "recorded": measured motion replayed from ``record``
        (:class:`ship_env.motion.recorded.RecordedMotion`).
    measured
        measured output channels of the vessel model.
    noise_scale
        factor on the sensor noise std (0 = perfect sensors), >= 0.
    hook_on
        "fixed" (QUANTITIES are the point's own motion) or "semisub": a crane
        hook on the generic semi-submersible alongside, both vessels in one state
        space driven by the same sea (vessels.relative); z and vz become the point
        minus the hook, roll and pitch stay the ship's. The ship keeps station
        (speed 0, a sea_range's speed (0, 0)). Measured channels are the ship's
        ("heave" = its heave at the CG); "rig_"-prefixed names are the rig's.
    hook_point
        (x fwd, y to port) m of the hook from the rig's centre of gravity,
        rig axes (hook_on="semisub" only).
    rig_heading
        wave heading relative to the rig, deg, [0, 360); None = ``heading``
        (the two vessels parallel). With a sea_range's heading range it must be
        None: one fixed rig heading would turn the mooring with every sea.
    vessel
        a preset name or a vessel file (:mod:`ship_env.vessels.presets`: "dd963" from
        BEM data, "dd963-papers" the papers' model, "s175", "semisub") or a path.
    spreading
        directional spreading of a short-crested sea (:class:`ship_env.sea.Spreading`),
        or None for long-crested waves. Spectral truth only.
    swell_spreading
        the swell's spreading (None: the swell is long-crested).
    swell_heading
        a fixed sea's swell direction relative to the ship, deg; None = ``heading``.
    calibrate
        scale the forecast std on line by the forecasts' realised errors
        (:mod:`ship_env.motion.field`). Spectral truth only.
    vibration
        the sensors see the hull vibration as the coloured process it is (spectral
        truth only); otherwise as white noise of the same variance, as the filter assumes.
    record
        with ``truth="recorded"``: a motion CSV or a folder of them (docs/records.md).

    ``filter_design="estimated"`` (spectral truth) is the bank of ``predictor="adaptive"``
    over Hs and modal frequency: the sea estimated on line.
    """

    sea: SeaState | None = None
    sea_range: SeaRange | None = None
    heading: float = DEFAULT_HEADING
    speed: float = DEFAULT_SPEED
    point: tuple[float, float] = FLIGHT_DECK_SPOT
    dt: float = 0.1
    horizons: tuple[float, ...] = DEFAULT_HORIZONS
    predictor: str = "kalman"
    filter_design: str = "true"
    nominal_sea: SeaState | None = None
    truth: str = "state-space"
    measured: tuple[str, ...] = ("heave", "pitch", "roll")
    noise_scale: float = 1.0
    hook_on: str = "fixed"
    hook_point: tuple[float, float] = (0.0, -45.0)
    rig_heading: float | None = None
    vessel: str = "dd963-papers"
    spreading: Spreading | None = None
    swell_spreading: Spreading | None = None
    swell_heading: float | None = None
    calibrate: bool = False
    vibration: bool = False
    record: str | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "vessel", check_vessel(self.vessel))
        set_(self, "sea", SeaState.papers() if self.sea is None else self.sea)
        set_(self, "nominal_sea", SeaState.papers() if self.nominal_sea is None else self.nominal_sea)
        for name in ("sea", "nominal_sea"):
            if not isinstance(getattr(self, name), SeaState):
                raise TypeError(f"{name} must be a SeaState, got {type(getattr(self, name)).__name__}")
        if self.sea_range is not None and not isinstance(self.sea_range, SeaRange):
            raise TypeError(f"sea_range must be a SeaRange or None, got {type(self.sea_range).__name__}")
        check_choice("predictor", self.predictor, PREDICTORS)
        check_choice("truth", self.truth, TRUTHS)
        check_choice("filter_design", self.filter_design, FILTER_DESIGNS)
        self._check_world_parts()
        set_(self, "dt", check_range("dt", self.dt, 0.0, 1.0, low_open=True))
        set_(self, "heading", check_real("heading", self.heading))
        set_(self, "speed", check_real("speed", self.speed))
        set_(self, "noise_scale", check_positive("noise_scale", self.noise_scale, allow_zero=True))
        set_(self, "point", check_point("point", self.point))
        set_(self, "horizons", tuple(float(h) for h in np.atleast_1d(np.asarray(self.horizons, float))))
        self.horizon_steps  # validates
        measured = (self.measured,) if isinstance(self.measured, str) else tuple(self.measured)
        if not measured or len(set(measured)) != len(measured) or not all(isinstance(c, str) for c in measured):
            raise ValueError(f"measured must be distinct output names, got {self.measured!r}")
        set_(self, "measured", measured)
        self._check_hook()
        self._check_record()

    def _check_record(self) -> None:
        """truth "recorded" and ``record`` go together; what the replay supports."""
        if self.truth != "recorded":
            if self.record is not None:
                raise ValueError(f"record = {self.record!r} needs truth = 'recorded'")
            return
        if self.record is None:
            raise ValueError("truth = 'recorded' needs record: a motion CSV or a folder of them")
        object.__setattr__(self, "record", str(self.record))
        if self.predictor not in ("kalman", "none", "oracle"):
            raise ValueError(f"predictor = {self.predictor!r} is not available with truth = 'recorded': use "
                             "'kalman', 'oracle' or 'none'")
        if self.sea_range is not None or self.hook_on != "fixed":
            raise ValueError("truth = 'recorded' replays one ship's record: it takes a fixed sea (the filter's "
                             "design sea) and hook_on = 'fixed'")

    def _check_world_parts(self) -> None:
        """The realistic world's parts need the spectral truth; types checked."""
        set_ = object.__setattr__
        for name in ("spreading", "swell_spreading"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, Spreading):
                raise TypeError(f"{name} must be a Spreading or None, got {type(value).__name__}")
        for name in ("calibrate", "vibration"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise TypeError(f"{name} must be True or False, got {getattr(self, name)!r}")
            set_(self, name, bool(getattr(self, name)))
        if self.swell_heading is not None:
            set_(self, "swell_heading", check_real("swell_heading", self.swell_heading) % 360.0)
        if self.truth == "spectral":
            return
        if self.predictor == "wiener":
            raise ValueError("predictor = 'wiener' needs truth = 'spectral': on the state-space truth the "
                             "filter for the true sea (predictor='kalman', filter_design='true') is optimal")
        needs = [name for name in ("spreading", "swell_spreading", "calibrate", "vibration") if getattr(self, name)]
        if self.sea_range is not None and self.sea_range.varies_shape:
            needs.append("sea_range.gamma/swell")
        if self.filter_design == "estimated":
            needs.append("filter_design='estimated'")
        if needs:
            raise ValueError(f"{', '.join(needs)} need truth = 'spectral' (the state-space truth is the filter's "
                             "own long-crested model; predictor='adaptive' is its estimated sea)")

    def _check_hook(self) -> None:
        """Validate hook_on, hook_point, rig_heading and the station keeping it needs."""
        set_ = object.__setattr__
        check_choice("hook_on", self.hook_on, HOOKS)
        set_(self, "hook_point", check_point("hook_point", self.hook_point))
        if self.rig_heading is not None:
            rig = check_real("rig_heading", self.rig_heading)
            if not 0.0 <= rig < 360.0:
                raise ValueError(f"rig_heading = {self.rig_heading!r} deg is outside the valid range [0, 360)")
            set_(self, "rig_heading", rig)
        if self.hook_on == "fixed":
            return
        if self.vessel != "dd963-papers":
            raise ValueError(f"vessel = {self.vessel!r} is not valid with hook_on = 'semisub': the ship-rig model "
                             "is built on the papers' DD-963; use vessel='dd963-papers'")
        # The joint model puts both hulls in one encounter frame: the rig's (zero speed).
        speeds = self.sea_range.speed if self.sea_range is not None else (self.speed, self.speed)
        if speeds != (0.0, 0.0):
            what = f"sea_range.speed = {self.sea_range.speed!r}" if self.sea_range is not None \
                else f"speed = {self.speed!r} m/s"
            raise ValueError(f"{what} is not valid with hook_on = 'semisub': the ship keeps station alongside "
                             "the rig, so the speed must be 0 (valid range [0, 0] m/s)")
        if self.sea_range is not None and self.rig_heading is not None \
                and self.sea_range.heading[0] != self.sea_range.heading[1]:
            raise ValueError(f"rig_heading = {self.rig_heading!r} needs a fixed heading, got sea_range.heading = "
                             f"{self.sea_range.heading!r}; use rig_heading=None (vessels parallel)")

    @property
    def model_measured(self) -> tuple[str, ...]:
        """The measured channels' output names in the vessel model.

        The relative model prefixes every ship output with "ship_" (the rig's with
        "rig_"); users name the ship's sensors as on a lone ship ("heave" at its CG).
        """
        if self.hook_on == "fixed":
            return self.measured
        return tuple(c if c.startswith(("ship_", "rig_")) else "ship_" + c for c in self.measured)

    @property
    def horizon_steps(self) -> tuple[int, ...]:
        """The horizons in steps of dt (validated: positive, increasing, multiples of dt)."""
        h = np.asarray(self.horizons, dtype=float)
        if h.size == 0 or not np.all(np.isfinite(h)) or np.any(h <= 0) or np.any(np.diff(h) <= 0):
            raise ValueError(f"horizons = {self.horizons!r} must be positive and strictly increasing (s)")
        steps = np.rint(h / self.dt)
        bad = np.abs(h / self.dt - steps) > _HORIZON_TOL * np.maximum(steps, 1.0)
        if np.any(bad):
            raise ValueError(f"horizons {h[bad].tolist()} s are not multiples of dt = {self.dt} s "
                             f"(within {_HORIZON_TOL:g} steps)")
        return tuple(int(s) for s in steps)


def world_settings(world: str) -> dict[str, object]:
    """The MotionConfig fields a world sets (explicit keywords override them).

    "ideal": the filter's model is the truth (state-space, long-crested), the filter is
    designed for the true sea, the sensor noise is the white noise it assumes -- the
    papers' world, where forecasts are as good as the model says.

    "realistic": the truth is a short-crested wave field (Mitsuyasu spreading with
    s_max = 10, Goda's value for wind seas; the swell's 25) through the vessel's exact
    response; the ship estimates the sea on line (a bank of optimal linear predictors over
    Hs and modal frequency around the nominal sea, each knowing its sea's directional
    statistics: predictor "wiener"), calibrates its forecast std on line, and its sensors
    see the hull vibration as the coloured process it is.
    """
    if world not in WORLDS:
        raise ValueError(f"world = {world!r} is not valid; choose one of {list(WORLDS)}")
    if world == "ideal":
        return {"truth": "state-space", "predictor": "kalman", "filter_design": "true", "spreading": None,
                "swell_spreading": None, "calibrate": False, "vibration": False}
    return {"truth": "spectral", "predictor": "wiener", "filter_design": "estimated",
            "spreading": Spreading("mitsuyasu", 10.0),
            "swell_spreading": Spreading("mitsuyasu", 25.0), "calibrate": True, "vibration": True}
