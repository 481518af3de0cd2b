"""Relative motion of a crane hook on the semi-submersible and a cargo spot on the ship's deck.

Both vessels sit in ONE sea (one sea filter, unit white noise "sea_noise"). The ship
keeps station alongside (speed 0: a moving ship sees another encounter frame, so a
speed other than 0 raises ValueError). The geometry is set by the crane: the hook at
(x, y) in rig axes hangs over the spot at (x, y) in ship axes, so the ship's centre of
gravity lies at hook - R(psi) spot in rig axes, psi = rig heading - ship heading (the
ship's bow direction in rig axes).

The wave at a point r (rig axes) is eta(G_rig) exp(-i k d.r), d = (cos b, sin b) the
rig-relative wave direction. The two vessels' G are a distance Delta = d.(G_ship - G_rig)
apart along the waves: the downwave one sees the wave later by the *dispersive* phase
k Delta = w^2 Delta / g (not a pure delay, and not rational). The model's wave reference
is the upwave vessel's G; the downwave vessel's wave input passes through a fitted
all-pass P(s) = prod (s^2 - 2 z w s + w^2)/(s^2 + 2 z w s + w^2), |P| = 1 exactly,
whose phase matches -k Delta over the band (least squares weighted by the spectrum;
docs/model.md sec. 9 gives its error).

Outputs: f"{name}_z", f"{name}_vz" = spot minus hook (deck relative to the hook, m and
m/s, positive when the deck rises towards the load), "roll", "pitch" (the ship's, the
deck's attitude), every ship output prefixed "ship_" and rig output prefixed "rig_",
and "wave_elevation" (at the reference point).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import scipy.optimize

from ship_env.sea import SeaState
from ship_env.sea.encounter import G as SEA_G
from ship_env.statespace import LinearModel
from ship_env.vessels.dd963 import six_dof_model
from ship_env.vessels.model import VesselModel
from ship_env.vessels.semisub import GENERIC_SEMISUB, RigModel, SemiSubParticulars, rig_sea_filter, semisub_model

#: Defaults: the hook 45 m to starboard of the rig's G (15 m outboard of the starboard
#: pontoon's axis), over a spot 5 m to port of the ship's G (3.4 m inside the DD-963's
#: port deck edge): the ship lies alongside the rig's starboard side, parallel to it.
DEFAULT_HOOK = (0.0, -45.0)
DEFAULT_SPOT = (0.0, 5.0)
_MIN_DELAY = 1e-6  # m: below this no all-pass is needed


@dataclass(frozen=True)
class DelayFit:
    """All-pass approximation of the dispersive wave lag exp(-i w^2 delta / g).

    delta: m (>= 0). sections: (w, zeta) of each second-order all-pass section.
    rms_phase_error: rad, weighted by the wave spectrum over the band. band: rad/s.
    """

    delta: float
    sections: tuple[tuple[float, float], ...]
    rms_phase_error: float
    band: tuple[float, float]

    def response(self, omega: np.ndarray) -> np.ndarray:
        """P(i w) at frequencies omega (F,) rad/s, complex (F,)."""
        s = 1j * np.atleast_1d(np.asarray(omega, float))
        out = np.ones_like(s)
        for w, z in self.sections:
            out = out * (s * s - 2 * z * w * s + w * w) / (s * s + 2 * z * w * s + w * w)
        return out

    def model(self) -> LinearModel:
        """The all-pass as a LinearModel, input and output "wave_elevation" (2 states per section)."""
        model = None
        for i, (w, z) in enumerate(self.sections):
            # (s^2 - 2zws + w^2)/(s^2 + 2zws + w^2) = 1 - 4 z w s / (s^2 + 2 z w s + w^2)
            A = np.array([[0.0, w], [-w, -2 * z * w]])
            sec = LinearModel(A, np.array([[0.0], [w]]), np.array([[0.0, -4 * z]]), np.array([[1.0]]),
                              (f"delay_{i}_0", f"delay_{i}_1"), ("wave_elevation",), ("wave_elevation",))
            model = sec if model is None else model.series(sec, keep_outputs=False)
        return model


@functools.lru_cache(maxsize=64)
def fit_delay(delta: float, sea: SeaState, energy: float = 0.995) -> DelayFit:
    """Fit an all-pass to exp(-i k delta), k = w^2/g, over the band holding ``energy`` of the sea's variance."""
    if not (math.isfinite(delta) and delta >= 0.0):
        raise ValueError(f"delta must be a finite distance >= 0 m, got {delta!r}")
    omega = np.linspace(0.02, 4.0, 4000)
    S = np.asarray(sea.spectrum(omega), float)
    cum = np.cumsum(S) / np.sum(S)
    lo = float(omega[np.searchsorted(cum, (1 - energy) / 2)])
    hi = float(omega[np.searchsorted(cum, 1 - (1 - energy) / 2)])
    band = (lo, hi)
    if delta < _MIN_DELAY:
        return DelayFit(0.0, (), 0.0, band)
    w = np.linspace(lo, hi, 240)  # the phase varies smoothly: a coarse grid fits as well, 100x faster
    weight = np.sqrt(np.asarray(sea.spectrum(w), float) / S.max())
    target = np.exp(-1j * w**2 * delta / SEA_G)
    # A lightly damped section adds a 2 pi step of lag at its frequency; start with the steps where
    # the target lag w^2 delta/g passes 2 pi (j - 1/2), enough of them to cover the band's top.
    n = int(math.ceil(hi**2 * delta / SEA_G / (2 * math.pi) + 0.5))
    starts = [math.sqrt(2 * math.pi * (j - 0.5) * SEA_G / delta) for j in range(1, n + 1)]

    def response(theta: np.ndarray) -> np.ndarray:
        fit = DelayFit(delta, tuple(zip(np.exp(theta[0::2]), np.exp(theta[1::2]))), 0.0, band)
        return fit.response(w)

    def residual(theta: np.ndarray) -> np.ndarray:
        r = (response(theta) - target) * weight
        return np.concatenate([r.real, r.imag])

    best = None
    spread = list(np.linspace(lo, hi, n))  # the other start: sections spread evenly over the band
    for freqs, zeta0 in ((starts, 0.4), (spread, 0.3)):
        theta0 = [v for wj in freqs for v in (math.log(wj), math.log(zeta0))]
        sol = scipy.optimize.least_squares(residual, theta0, bounds=([math.log(0.01), math.log(0.01)] * n,
                                                                     [math.log(20.0), math.log(5.0)] * n),
                                           x_scale="jac", max_nfev=40 * n)
        if best is None or sol.cost < best.cost:
            best = sol
    phase = np.angle(response(best.x) / target)
    err = float(np.sqrt(np.sum(weight**2 * phase**2) / np.sum(weight**2)))
    return DelayFit(delta, tuple((float(a), float(b)) for a, b in zip(np.exp(best.x[0::2]), np.exp(best.x[1::2]))),
                    err, band)


def _renamed(model: LinearModel, prefix: str) -> LinearModel:
    names = tuple(n if n == "wave_elevation" else prefix + n for n in model.output_names)
    states = tuple(prefix + n for n in model.state_names)
    return LinearModel(model.A, model.B, model.C, model.D, states, model.input_names, names)


@dataclass(frozen=True, eq=False)
class RelativeMotionModel:
    """Ship and rig in one sea: the relative vertical motion of a deck spot and a crane hook.

    Same duck type as :class:`~ship_env.vessels.VesselModel` for the simulators:
    ``.linear`` (input "sea_noise"), ``.sea``, ``.speed`` (0), ``.heading`` (the ship's,
    deg), ``.motion_rao``, ``.rational_rao``, ``.particulars`` (the ship's).

    Attributes
    ----------
    ship, rig
        the two VesselModels (deck point "spot" and "hook" added).
    rig_heading
        wave heading relative to the rig, deg.
    hook
        (x, y) m, rig axes from the rig's G;
    spot
        (x, y) m, ship axes from the ship's G.
    ship_position
        (x, y) m of the ship's G in rig axes.
    delay
        the all-pass fit;
    lagged
        "ship" or "rig" (the downwave vessel) or None.
    name
        prefix of the relative outputs.
    """

    sea: SeaState
    speed: float
    heading: float
    rig_heading: float
    ship: VesselModel
    rig: RigModel
    hook: tuple[float, float]
    spot: tuple[float, float]
    ship_position: tuple[float, float]
    delay: DelayFit
    lagged: str | None
    sea_filter: LinearModel
    response: LinearModel
    linear: LinearModel
    name: str
    coefficients: Mapping[str, tuple[float, str, str]] = field(default_factory=dict)

    @property
    def particulars(self):
        return self.ship.particulars

    @property
    def motion_names(self) -> tuple[str, ...]:
        return self.response.output_names

    def encounter_frequency(self, omega: np.ndarray) -> np.ndarray:
        """Encounter = wave frequency (both vessels stationary), rad/s."""
        return np.asarray(omega, dtype=float)

    def _phases(self, omega: np.ndarray) -> dict[str, np.ndarray]:
        """Exact wave at each vessel's G relative to the reference point, (F,) complex."""
        k = omega**2 / SEA_G
        lag = np.exp(-1j * k * self.delay.delta)
        one = np.ones_like(lag)
        return {"ship": lag if self.lagged == "ship" else one, "rig": lag if self.lagged == "rig" else one}

    def motion_rao(self, omega: np.ndarray, outputs: Sequence[str]) -> np.ndarray:
        """Exact complex response per unit wave amplitude at the reference point, (F, k), wave frequencies omega (F,)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        if omega.ndim != 1 or not np.all(np.isfinite(omega)) or np.any(omega < 0):
            raise ValueError("omega must be a 1-D array of finite wave frequencies >= 0 rad/s")
        phase = self._phases(omega)
        cols: dict[str, np.ndarray] = {"wave_elevation": np.ones(omega.size, complex)}
        for who, vessel in (("ship", self.ship), ("rig", self.rig)):
            names = [n for n in vessel.response.output_names]
            H = vessel.motion_rao(omega, names) * phase[who][:, None]
            for i, n in enumerate(names):
                cols[f"{who}_{n}"] = H[:, i]
        cols[f"{self.name}_z"] = cols["ship_spot_z"] - cols["rig_hook_z"]
        cols[f"{self.name}_vz"] = cols["ship_spot_vz"] - cols["rig_hook_vz"]
        cols["roll"], cols["pitch"] = cols["ship_roll"], cols["ship_pitch"]
        missing = [o for o in outputs if o not in cols]
        if missing:
            raise ValueError(f"unknown outputs {missing}; available: {sorted(cols)}")
        return np.stack([cols[o] for o in outputs], axis=1) if len(outputs) else np.zeros((omega.size, 0), complex)

    def rational_rao(self, omega_e: np.ndarray, outputs: Sequence[str]) -> np.ndarray:
        """The rational response model's complex RAO at frequencies omega_e (F,), shape (F, k)."""
        sel = self.response.select_outputs(list(outputs))
        return sel.frequency_response(np.atleast_1d(np.asarray(omega_e, float)))[:, :, 0]


def _point(label: str, value: object) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in value)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise ValueError(f"{label} must be an (x, y) pair of finite metres, got {value!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"{label} must be an (x, y) pair of finite metres, got {value!r}")
    return x, y


def relative_motion_model(sea: SeaState, heading: float = 180.0, *, ship_heading: float | None = None,
                          hook: tuple[float, float] = DEFAULT_HOOK, spot: tuple[float, float] = DEFAULT_SPOT,
                          ship_speed: float = 0.0, name: str = "relative",
                          rig: SemiSubParticulars = GENERIC_SEMISUB) -> RelativeMotionModel:
    """The DD-963 alongside the semi-submersible in ``sea``; relative motion of ``spot`` and ``hook``.

    Parameters
    ----------
    sea
        the sea both vessels see.
    heading
        wave heading relative to the rig, deg [0, 360) (180: waves from ahead of the rig).
    ship_heading
        wave heading relative to the ship, deg; default = ``heading`` (ship parallel to the rig).
    hook
        (x, y) m in rig axes from the rig's G (x forward, y to port).
    spot
        (x, y) m in ship axes from the ship's G; the hook hangs over it.
    ship_speed
        must be 0.0 m/s (station keeping alongside).
    name
        prefix of the relative outputs f"{name}_z", f"{name}_vz" (spot minus hook).
    rig
        the rig's particulars.

    Raises
    ------
    ValueError
        a non-zero ship_speed, bad points, headings or name.
    """
    if not (isinstance(ship_speed, (int, float)) and not isinstance(ship_speed, bool) and ship_speed == 0.0):
        raise ValueError(f"ship_speed must be 0.0 m/s (station keeping alongside the rig: a moving ship's "
                         f"encounter frame differs from the rig's), got {ship_speed!r}")
    hook, spot = _point("hook", hook), _point("spot", spot)
    if not isinstance(name, str) or not name.isidentifier() or name in ("ship", "rig"):
        raise ValueError(f"name must be an identifier other than 'ship'/'rig', got {name!r}")
    ship_heading = heading if ship_heading is None else ship_heading
    sea_filter = rig_sea_filter(sea) if isinstance(sea, SeaState) else None
    rig_model = semisub_model(sea, heading, sea_filter=sea_filter, particulars=rig).with_deck_point(*hook, "hook")
    ship_model = six_dof_model(sea, 0.0, ship_heading, sea_filter=sea_filter, minimal=True).with_deck_point(
        *spot, "spot")
    # Ship's bow direction in rig axes: the wave direction is b_r in rig axes and b_s in ship axes.
    psi = math.radians(rig_model.heading - ship_model.heading)
    c, s = math.cos(psi), math.sin(psi)
    gx, gy = hook[0] - (c * spot[0] - s * spot[1]), hook[1] - (s * spot[0] + c * spot[1])
    b = math.radians(rig_model.heading)
    along = math.cos(b) * gx + math.sin(b) * gy  # > 0: the ship is downwave of the rig
    along = 0.0 if abs(along) < _MIN_DELAY else along
    lagged = None if along == 0.0 else ("ship" if along > 0 else "rig")
    delay = fit_delay(abs(along), sea)
    parts = {"ship": _renamed(ship_model.response, "ship_"), "rig": _renamed(rig_model.response, "rig_")}
    if lagged is not None:
        parts[lagged] = delay.model().series(parts[lagged], keep_outputs=False)
    combined = parts["ship"].parallel_outputs(parts["rig"])
    rel_rows = [combined.C[combined.output_index("ship_spot_z")] - combined.C[combined.output_index("rig_hook_z")],
                combined.C[combined.output_index("ship_spot_vz")] - combined.C[combined.output_index("rig_hook_vz")]]
    rel_d = [combined.D[combined.output_index("ship_spot_z")] - combined.D[combined.output_index("rig_hook_z")],
             combined.D[combined.output_index("ship_spot_vz")] - combined.D[combined.output_index("rig_hook_vz")]]
    attitude = [combined.output_index("ship_roll"), combined.output_index("ship_pitch")]
    response = combined.with_outputs(np.vstack([rel_rows, combined.C[attitude]]),
                                     [f"{name}_z", f"{name}_vz", "roll", "pitch"],
                                     np.vstack([rel_d, combined.D[attitude]]))
    coefficients = {
        "ship_x": (gx, "m", "ship's G in rig axes: hook - R(psi) spot"),
        "ship_y": (gy, "m", "ship's G in rig axes: hook - R(psi) spot"),
        "psi": (math.degrees(psi), "deg", "ship's bow direction in rig axes: rig heading - ship heading"),
        "delta": (abs(along), "m", "distance between the two G along the waves"),
        "delay_phase_rms": (delay.rms_phase_error, "rad", "all-pass phase error, spectrum-weighted over the band"),
        "delay_sections": (float(len(delay.sections)), "-", "second-order all-pass sections"),
    }
    return RelativeMotionModel(sea, 0.0, ship_model.heading, rig_model.heading, ship_model, rig_model, hook, spot,
                               (gx, gy), delay, lagged, sea_filter, response, sea_filter.series(response), name,
                               coefficients)
