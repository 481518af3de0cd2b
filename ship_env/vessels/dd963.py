"""The papers' DD-963 destroyer: heave-pitch, sway-roll-yaw and six-dof models.

Each builder returns a :class:`VesselModel` for a sea, speed and heading; docs/model.md
lists every coefficient with its source. Defaults are the papers' cases (OTC 4388
appendix): heave-pitch at 21 ft/s = 6.4 m/s in head seas (180 deg here, "0 deg" in
the papers), sway-roll-yaw at 15.5 ft/s = 4.7 m/s, 45 deg off the bow (135 deg here).
"""

from __future__ import annotations

import math

import numpy as np

from ship_env.sea import SeaState, encounter_frequency, papers_sea_filter
from ship_env.statespace import LinearModel
from ship_env.vessels.hydrodynamics import HEAVE, PITCH, ROLL, SWAY, YAW, radiation_coefficients, restoring_matrix, rigid_body_mass
from ship_env.vessels.model import HEAVE_PITCH, SWAY_ROLL_YAW, ZETA, ShipDynamics, VesselModel, build_response
from ship_env.vessels.particulars import DD963, FT, ShipParticulars

SPEED_RANGE = (0.0, 12.0)  # m/s: 0 to 23 kn, below the DD-963's ~32 kn but where strip theory holds (Fn < 0.3)
ROLL_DAMPING_RATIO = 0.075  # equivalent linear, fraction of critical (Himeno 1981: 0.05-0.10 with bilge keels)
SWAY_PERIOD = 100.0  # s, course-keeping (track) spring, far below the wave band
YAW_PERIOD = 80.0  # s, autopilot/helmsman heading loop, far below the wave band
# Force low-pass corner w_a = sqrt(CORNER_CONSTANT g / (L|cos b| + B|sin b|)). The scanned eq. 11
# is garbled ("2w g"); read as 2 pi g the corner sits at lambda = L and the S-175 check
# (docs/model.md sec. 5) overpredicts ShipX heave/pitch RAO peaks 1.4-4.6x; 2 g (lambda = pi L)
# puts |F| = C33/2 where ShipX has it and brings the peaks within 4-60 %.
CORNER_CONSTANT = 2.0
MIN_ENCOUNTER = 0.05  # rad/s: below this the frozen-frequency model is meaningless

_SRC_PAPERS = "Triantafyllou & Bodson 1982 (OTC 4388) appendix"
_SRC_S175 = "S-175 ShipX (MSS, s175.mat), Froude-scaled at w_e sqrt(L/g), STF speed correction, moved to G"


def _check_inputs(sea: SeaState, speed: float, heading: float) -> tuple[float, float]:
    if not isinstance(sea, SeaState):
        raise TypeError(f"sea must be a SeaState, got {type(sea).__name__}")
    for name, value, lo, hi, closed in (("speed", speed, *SPEED_RANGE, True), ("heading", heading, 0.0, 360.0, False)):
        ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
        ok = ok and math.isfinite(value) and lo <= value and (value <= hi if closed else value < hi)
        if not ok:
            bracket = "]" if closed else ")"
            unit = "m/s" if name == "speed" else "deg (180 = head seas)"
            raise ValueError(f"{name} must be in [{lo}, {hi}{bracket} {unit}, got {value!r}")
    return float(speed), float(heading)


def _dominant_wave_frequency(sea: SeaState) -> float:
    """Wave frequency (rad/s) of the spectrum's highest peak (the swell's if it dominates)."""
    omega = np.linspace(0.05, 4.0, 15_801)
    S = np.asarray(sea.spectrum(omega), dtype=float)
    if not np.any(S > 0):
        raise ValueError("sea has no wave energy (calm): a vessel model needs hs > 0")
    return float(omega[int(np.argmax(S))])


def _dynamics(ship: ShipParticulars, sea: SeaState, speed: float, heading: float,
              dofs: tuple[int, ...], minimal: bool,
              course_keeping: tuple[float, float] | None = (SWAY_PERIOD, YAW_PERIOD)) -> tuple[ShipDynamics, dict]:
    b = math.radians(heading)
    w_p = _dominant_wave_frequency(sea)
    w_pe = float(encounter_frequency(w_p, speed, heading))
    corner = math.sqrt(CORNER_CONSTANT * ship.g / (ship.length * abs(math.cos(b)) + ship.beam * abs(math.sin(b))))
    # Map the corner with the modal frequency's ratio rather than as a wave frequency of its own
    # (the papers' eq. 11): the energy sits in the low-pass's roll-off, where only x = w/w_a matters,
    # so LP_e(i w_pe) = LP(i w_p) exactly (amplitude and phase) at the modal frequency.
    corner_e = corner * w_pe / w_p
    for label, value in (("dominant encounter frequency", w_pe), ("force corner in encounter frequency", corner_e)):
        if value < MIN_ENCOUNTER:
            raise ValueError(
                f"{label} is {value:.3f} rad/s at speed = {speed} m/s, heading = {heading} deg: the ship "
                f"nearly rides with the waves (needs >= {MIN_ENCOUNTER} rad/s); use a lower speed or "
                "another heading"
            )
    A, B = (m[0] for m in radiation_coefficients(ship, np.array([w_pe]), speed))
    C = restoring_matrix(ship)
    # Roll: the IMO period fixes I44 + A44 (empirical for the whole ship); A44 at that frequency.
    w_roll = 2 * math.pi / ship.roll_period
    A44_roll = float(radiation_coefficients(ship, np.array([w_roll]), speed)[0][0, ROLL, ROLL])
    virtual_roll = C[ROLL, ROLL] / w_roll**2
    I44 = virtual_roll - A44_roll
    roll_damping = 2 * ROLL_DAMPING_RATIO * math.sqrt(C[ROLL, ROLL] * virtual_roll)
    M = rigid_body_mass(ship, I44)
    K = np.zeros((6, 6))
    if course_keeping is not None:
        for dof, period in zip((SWAY, YAW), course_keeping):
            K[dof, dof] = (M[dof, dof] + A[dof, dof]) * (2 * math.pi / period) ** 2
    dyn = ShipDynamics(ship, dofs, speed, heading, M, C, K, roll_damping, A, B, w_p, w_pe, corner, corner_e,
                       (w_p / w_pe) ** 2, minimal)
    extra = {"I44": I44, "A44_roll": A44_roll, "w_roll": w_roll}
    return dyn, extra


def _coefficients(dyn: ShipDynamics, extra: dict) -> dict[str, tuple[float, str, str]]:
    p = dyn.particulars
    ft = f"papers' value in ft x {FT} m/ft"
    out: dict[str, tuple[float, str, str]] = {
        "L": (p.length, "m", f"{_SRC_PAPERS}: 529 ft; {ft}"),
        "B": (p.beam, "m", f"{_SRC_PAPERS}: 55 ft; {ft}"),
        "T": (p.draft, "m", f"{_SRC_PAPERS}: 18 ft; {ft}"),
        "Cb": (p.block_coefficient, "-", f"{_SRC_PAPERS}"),
        "GM": (p.gm, "m", f"{_SRC_PAPERS}: 4.16 ft; {ft}"),
        "LCG": (p.lcg, "m (+ fwd of midships)", f"{_SRC_PAPERS}: 1.07 ft aft; {ft}"),
        "rho": (p.rho, "kg/m^3", "sea water, ITTC 7.5-02-01-03 (15 C, 3.5 % salinity: 1025.9; rounded)"),
        "g": (p.g, "m/s^2", "standard value used by the hull model"),
        "nabla": (p.volume, "m^3", "Cb L B T"),
        "m": (p.mass, "kg", "rho nabla (the papers' 6,800 long tons = 6.909e6 kg is 1.4 % less)"),
        "Cwp": (p.waterplane_coefficient, "-", "(1 + 2 Cb)/3, Schneekluth & Bertram 1998 (S-175 check: 0.713 vs 0.709)"),
        "A_wp": (p.waterplane_area, "m^2", "Cwp L B"),
        "I_L": (p.waterplane_inertia_longitudinal, "m^4", "(0.350 Cwp^2 - 0.405 Cwp + 0.146) B L^3, D'Arcangelo via Parsons 2003"),
        "I_T": (p.waterplane_inertia_transverse, "m^4", "(0.1216 Cwp - 0.0410) L B^3, D'Arcangelo via Parsons 2003"),
        "KB": (p.kb, "m", "Morrish: T (5/6 - Cb/(3 Cwp)), Parsons 2003"),
        "BM_T": (p.bm_transverse, "m", "I_T / nabla"),
        "KG": (p.kg, "m", "KB + BM_T - GM"),
        "BM_L": (p.bm_longitudinal, "m", "I_L / nabla"),
        "GM_L": (p.gm_longitudinal, "m", "BM_L - (KG - KB)"),
        "T_roll": (p.roll_period, "s", "IMO IS Code 2008 Part A 2.3.4: 2 C B / sqrt(GM)"),
        "C_roll": (p.imo_roll_coefficient, "-", "IMO: 0.373 + 0.023 B/T - 0.043 L/100"),
        "k55": (p.pitch_gyradius, "m", "0.25 L (Lloyd 1989 'Seakeeping', typical 0.24-0.26 L)"),
        "k66": (p.yaw_gyradius, "m", "0.25 L (Lloyd 1989, as pitch)"),
        "I44": (dyn.mass[ROLL, ROLL], "kg m^2", "C44 (T_roll/2 pi)^2 - A44(w_roll): IMO period sets the virtual inertia"),
        "I55": (dyn.mass[PITCH, PITCH], "kg m^2", "m k55^2"),
        "I66": (dyn.mass[YAW, YAW], "kg m^2", "m k66^2"),
        "C33": (dyn.restoring[HEAVE, HEAVE], "N/m", "rho g A_wp"),
        "C44": (dyn.restoring[ROLL, ROLL], "N m/rad", "rho g nabla GM"),
        "C55": (dyn.restoring[PITCH, PITCH], "N m/rad", "rho g nabla GM_L"),
        "C35": (0.0, "N/rad", "-rho g A_wp x_F with the centre of flotation taken at G (no LCF given)"),
        "U": (dyn.speed, "m/s", "model input"),
        "heading": (dyn.heading, "deg", "model input (180 = head seas)"),
        "w_dominant": (dyn.omega_dominant, "rad/s", "wave frequency of the sea spectrum's peak"),
        "w_dominant_e": (dyn.omega_dominant_e, "rad/s", "its encounter frequency; all-pass w0 and A, B frozen here"),
        "w_a": (dyn.corner, "rad/s", "sqrt(2 g / (L|cos b| + B|sin b|)), papers eq. 11 form, constant fitted to S-175 ShipX"),
        "w_a_e": (dyn.corner_e, "rad/s", "w_a w_dominant_e / w_dominant (LP exact at the modal frequency; eq. 11 maps w_a itself)"),
        "zeta_force": (ZETA, "-", "papers eq. 10"),
        "slope_gain": (dyn.slope_gain, "-", "(w0/w0e)^2: makes s^2 -> -w^2 exact at the modal frequency"),
        "zeta_roll": (ROLL_DAMPING_RATIO, "-", "equivalent linear roll damping (Himeno 1981; ITTC 7.5-02-07-04.5)"),
        "B44": (dyn.roll_damping, "N m s/rad", "2 zeta_roll sqrt(C44 (I44 + A44)), replaces potential B44"),
        "w_roll": (extra["w_roll"], "rad/s", "2 pi / T_roll"),
        "A44_roll": (extra["A44_roll"], "kg m^2", f"A44 at w_roll; {_SRC_S175}"),
        "K22": (dyn.springs[SWAY, SWAY], "N/m", "(m + A22) (2 pi/T_sway)^2, course-keeping (modelling choice)"),
        "K66": (dyn.springs[YAW, YAW], "N m/rad", "(I66 + A66) (2 pi/T_yaw)^2, autopilot (modelling choice)"),
    }
    names = {SWAY: "2", HEAVE: "3", ROLL: "4", PITCH: "5", YAW: "6"}
    for i in dyn.dofs:
        for j in dyn.dofs:
            unit_A = ["kg", "kg m", "kg m^2"][(i in (ROLL, PITCH, YAW)) + (j in (ROLL, PITCH, YAW))]
            unit_B = ["N s/m", "N s", "N m s"][(i in (ROLL, PITCH, YAW)) + (j in (ROLL, PITCH, YAW))]
            out[f"A{names[i]}{names[j]}"] = (float(dyn.A[i, j]), unit_A, f"{_SRC_S175}, at w_dominant_e")
            if (i, j) != (ROLL, ROLL):
                out[f"B{names[i]}{names[j]}"] = (float(dyn.B[i, j]), unit_B, f"{_SRC_S175}, at w_dominant_e")
    return out


def _build(ship: ShipParticulars, sea: SeaState, speed: float, heading: float, dofs: tuple[int, ...],
           sea_filter: LinearModel | None, minimal: bool,
           course_keeping: tuple[float, float] | None = (SWAY_PERIOD, YAW_PERIOD)) -> VesselModel:
    speed, heading = _check_inputs(sea, speed, heading)
    if sea_filter is None:
        sea_filter = papers_sea_filter(sea, speed, heading)
    elif not isinstance(sea_filter, LinearModel) or "wave_elevation" not in sea_filter.output_names:
        raise ValueError("sea_filter must be a LinearModel with an output named 'wave_elevation'")
    sea_filter = sea_filter.select_outputs(["wave_elevation"])
    if course_keeping is not None:
        course_keeping = tuple(course_keeping)
        if len(course_keeping) != 2 or not all(isinstance(t, (int, float)) and math.isfinite(t) and t >= 20.0
                                                 for t in course_keeping):
            raise ValueError(
                f"course_keeping must be None or (sway period, yaw period) in s, each >= 20 s "
                f"(well below the wave band), got {course_keeping!r}"
            )
    dyn, extra = _dynamics(ship, sea, speed, heading, dofs, minimal, course_keeping)
    response, _ = build_response(dyn)
    return VesselModel(sea, speed, heading, ship, sea_filter, response, sea_filter.series(response),
                       _coefficients(dyn, extra), dyn)


def heave_pitch_model(sea: SeaState, speed: float = 6.4, heading: float = 180.0, *,
                      sea_filter: LinearModel | None = None, minimal: bool = False,
                      ship: ShipParticulars = DD963) -> VesselModel:
    """DD-963 heave and pitch in ``sea`` at ``speed`` (m/s, [0, 12]) and ``heading`` (deg, [0, 360)).

    15 states: 6 sea, 5 wave force (low-pass 2, all-pass x low-pass 3), 4 ship
    (13 with ``minimal=True``, which shares the low-pass poles; same transfer function).
    ``sea_filter`` overrides the papers' filter (e.g. one designed for another sea).
    """
    return _build(ship, sea, speed, heading, HEAVE_PITCH, sea_filter, minimal)


def sway_roll_yaw_model(sea: SeaState, speed: float = 4.7, heading: float = 135.0, *,
                        sea_filter: LinearModel | None = None, minimal: bool = False,
                        course_keeping: tuple[float, float] | None = (SWAY_PERIOD, YAW_PERIOD),
                        ship: ShipParticulars = DD963) -> VesselModel:
    """DD-963 sway, roll and yaw; defaults are the papers' 15.5 ft/s at 45 deg off the bow.

    19 states: 6 sea, 7 force (all-pass x low-pass 3, low-pass^2 4), 6 ship (17 minimal).
    ``course_keeping``: (sway, yaw) natural periods in s of the weak course-keeping springs;
    None removes them (for exact-response studies only: the rational model then has poles
    at s = 0 and no stationary covariance).
    """
    return _build(ship, sea, speed, heading, SWAY_ROLL_YAW, sea_filter, minimal, course_keeping)


def six_dof_model(sea: SeaState, speed: float = 6.4, heading: float = 180.0, *,
                  sea_filter: LinearModel | None = None, minimal: bool = False,
                  course_keeping: tuple[float, float] | None = (SWAY_PERIOD, YAW_PERIOD),
                  ship: ShipParticulars = DD963) -> VesselModel:
    """DD-963 heave, pitch, sway, roll and yaw driven by ONE sea filter (the environments use this).

    25 states: 6 sea, 9 force (low-pass 2, all-pass x low-pass 3, low-pass^2 4), 10 ship
    (21 minimal). Surge is not modelled (small for a slender ship). ``course_keeping`` as
    for :func:`sway_roll_yaw_model`.
    """
    return _build(ship, sea, speed, heading, HEAVE_PITCH + SWAY_ROLL_YAW, sea_filter, minimal, course_keeping)
