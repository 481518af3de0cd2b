"""A generic twin-pontoon semi-submersible: heave, roll and pitch in waves (OTC 4388, sec. "semi-submersible").

The 1982 paper's outline: the hull is deep, so added mass and damping hardly depend on
frequency (evaluated once here), and the frequency dependence sits in the exciting
force, whose heave force and pitch/roll moments have *cancellation frequencies* where
the columns' Froude-Krylov force (the wave pressure at the column foot, acting on the
waterplane area it supports) balances the pontoons' inertia force, or where the forces
on members a wavelength apart cancel. The rational model keeps those zeros as pairs of
lightly damped zeros in the force filter. docs/model.md sec. 8 derives every formula;
docs/semisub.md shows the predictability.

Slender-member (Morison / Froude-Krylov) strip estimates, deep water, per unit wave
amplitude, k = w^2/g, E(x, y) = exp(-i k (x cos b + y sin b)) the wave phase at (x, y)
relative to G, members listed in :class:`SemiSubParticulars`::

    F3 = sum_columns rho g A_c e^{-k h} E  -  w^2 rho (1 + Ca) A_p e^{-k d} sum_pontoons int E dx
         + i w b e^{-k d} sum_pontoons int E dx                      (linearised drag)
    F4 = sum y F3-terms  -  (z_p - z_G) F2_FK,pontoons - sum_c int (z - z_G) f2_FK dz
    F5 = sum -x F3-terms +  (z_p - z_G) F1_FK,pontoons + sum_c int (z - z_G) f1_FK dz
         + column waterplane self-inertia slope terms

Horizontal forces enter the moments through their Froude-Krylov part only: surge and
sway are not modelled, and in long waves the rig surges/sways with the orbital motion,
where the members' horizontal diffraction (added-mass) force is balanced by the
surge-pitch / sway-roll added-mass coupling (docs/model.md sec. 8.3).

Why one module of about 750 lines: one hull, in the order docs/model.md sec. 8 derives
it (particulars, geometry, excitation, coefficients, the rational force fit, the model,
the sea filter); the later parts use the earlier ones' private geometry.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import scipy.optimize
import scipy.special

from ship_env.sea import SeaState, papers_sea_filter
from ship_env.sea.encounter import G as SEA_G
from ship_env.statespace import LinearModel
from ship_env.vessels.hydrodynamics import HEAVE, PITCH, ROLL, restoring_matrix
from ship_env.vessels.model import MOTION_NAMES, VesselModel, companion

#: Degrees of freedom of the rig models (decoupled about G for a doubly symmetric rig).
RIG_DOFS = (HEAVE, ROLL, PITCH)
_RESTORING_NAMES = {HEAVE: "C33", ROLL: "C44", PITCH: "C55"}
_GAUSS_PONTOON = 24  # Gauss-Legendre nodes along a pontoon: exact to k L ~ 20 (w ~ 2.4 rad/s)
_GAUSS_COLUMN = 8  # nodes over a column's draft
_SQRT_8_OVER_PI = math.sqrt(8.0 / math.pi)  # Borgman (1967): E[|u| u u] / E[u^2] for Gaussian u
_BAND = (0.05, 2.5)  # rad/s: where zeros are searched and the force fitted (the sea's energy)


@dataclass(frozen=True)
class SemiSubParticulars:
    """Geometry of a twin-pontoon, four-column rig (SI; circular members).

    Attributes
    ----------
    name
        label.
    pontoon_length
        L_p, m (each of two pontoons, along x).
    pontoon_diameter
        D_p, m (circular section).
    pontoon_spacing
        b_p, m, centreline to centreline (pontoons at y = +-b_p/2).
    column_diameter
        D_c, m (four columns, on the pontoons' centrelines).
    column_spacing
        l_c, m, fore-aft between column axes (columns at x = +-l_c/2).
    draft
        T, m, keel (pontoon bottom) to still waterline.
    kg
        KG, m, centre of gravity above keel.
    roll_gyradius, pitch_gyradius
        m (radii of gyration of the rig's mass about G).
    added_mass_coefficient
        Ca of a circular cylinder in cross-flow (DNV-RP-C205 App.
    D
        1.0).
    drag_coefficient
        Cd of the pontoons in vertical cross-flow (DNV-RP-C205 sec. 6.7).
    rho
        kg/m^3.
    g
        m/s^2.
    """

    name: str = "generic twin-pontoon semi-submersible"
    pontoon_length: float = 100.0
    pontoon_diameter: float = 10.0
    pontoon_spacing: float = 60.0
    column_diameter: float = 12.0
    column_spacing: float = 70.0
    draft: float = 20.0
    kg: float = 22.0
    roll_gyradius: float = 30.0
    pitch_gyradius: float = 30.0
    added_mass_coefficient: float = 1.0
    drag_coefficient: float = 1.0
    rho: float = 1025.0
    g: float = 9.81

    @property
    def length(self) -> float:
        """Overall length, m (the pontoons'): what deck-point checks need, as a ship's L."""
        return self.pontoon_length

    @property
    def beam(self) -> float:
        """Overall beam, m (pontoon centres' spacing plus one diameter)."""
        return self.pontoon_spacing + self.pontoon_diameter

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.name == "name":
                continue
            value = getattr(self, f.name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            lower_ok = value >= 0.0 if f.name in ("added_mass_coefficient", "drag_coefficient") else value > 0.0
            if not (ok and lower_ok):
                raise ValueError(f"{f.name} must be a finite positive number (SI), got {value!r}")
        if self.draft <= self.pontoon_diameter:
            raise ValueError(f"draft ({self.draft} m) must exceed pontoon_diameter ({self.pontoon_diameter} m): "
                             "the columns must pierce the surface")
        if self.column_spacing + self.column_diameter > self.pontoon_length:
            raise ValueError(f"column_spacing ({self.column_spacing} m) + column_diameter must fit on the "
                             f"pontoon_length ({self.pontoon_length} m)")
        if self.pontoon_spacing <= self.pontoon_diameter:
            raise ValueError(f"pontoon_spacing ({self.pontoon_spacing} m) must exceed pontoon_diameter")

    # ---------------------------------------------------------------- members
    @property
    def pontoon_depth(self) -> float:
        """d: depth of the pontoon axis below the still waterline, m."""
        return self.draft - 0.5 * self.pontoon_diameter

    @property
    def column_draft(self) -> float:
        """h: immersed length of a column (waterline to pontoon top), m."""
        return self.draft - self.pontoon_diameter

    @property
    def pontoon_area(self) -> float:
        """A_p: pontoon cross-section, m^2."""
        return math.pi * self.pontoon_diameter**2 / 4.0

    @property
    def column_area(self) -> float:
        """A_c: column waterplane area (one column), m^2."""
        return math.pi * self.column_diameter**2 / 4.0

    @property
    def columns(self) -> np.ndarray:
        """(4, 2) column axes (x, y) from G, m."""
        x, y = 0.5 * self.column_spacing, 0.5 * self.pontoon_spacing
        return np.array([[x, y], [-x, y], [x, -y], [-x, -y]])

    @property
    def pontoon_y(self) -> np.ndarray:
        """(2,) pontoon centreline offsets y, m."""
        return np.array([0.5, -0.5]) * self.pontoon_spacing

    # -------------------------------------------------------------- hydrostatics
    @property
    def volume(self) -> float:
        """nabla = 2 A_p L_p + 4 A_c h, m^3 (column feet sit on the pontoons)."""
        return 2 * self.pontoon_area * self.pontoon_length + 4 * self.column_area * self.column_draft

    @property
    def mass(self) -> float:
        """m = rho nabla, kg (freely floating; mooring pretension neglected)."""
        return self.rho * self.volume

    @property
    def z_b(self) -> float:
        """Centre of buoyancy, m above the still waterline (negative: below)."""
        vp = 2 * self.pontoon_area * self.pontoon_length
        vc = 4 * self.column_area * self.column_draft
        return (vp * -self.pontoon_depth + vc * -0.5 * self.column_draft) / self.volume

    @property
    def z_g(self) -> float:
        """Centre of gravity, m above the still waterline."""
        return self.kg - self.draft

    @property
    def waterplane_area(self) -> float:
        return 4 * self.column_area

    @property
    def column_self_inertia(self) -> float:
        """pi D_c^4 / 64: one column's waterplane second moment about its own axis, m^4."""
        return math.pi * self.column_diameter**4 / 64.0

    @property
    def waterplane_inertia_roll(self) -> float:
        """I_T = sum (I_c + A_c y_c^2), m^4 (about the x axis)."""
        return 4 * (self.column_self_inertia + self.column_area * (0.5 * self.pontoon_spacing) ** 2)

    @property
    def waterplane_inertia_pitch(self) -> float:
        """I_L = sum (I_c + A_c x_c^2), m^4 (about the y axis)."""
        return 4 * (self.column_self_inertia + self.column_area * (0.5 * self.column_spacing) ** 2)

    @property
    def gm_transverse(self) -> float:
        """GM_T = I_T / nabla - (z_G - z_B), m."""
        return self.waterplane_inertia_roll / self.volume - (self.z_g - self.z_b)

    @property
    def gm(self) -> float:
        """GM_T under the monohull name, so hydrodynamics.restoring_matrix applies, m."""
        return self.gm_transverse

    @property
    def gm_longitudinal(self) -> float:
        """GM_L = I_L / nabla - (z_G - z_B), m."""
        return self.waterplane_inertia_pitch / self.volume - (self.z_g - self.z_b)


#: The generic rig: round numbers typical of a GVA 4000-class twin-pontoon drilling
#: semi-submersible (no published particulars were available to us; see docs/model.md 8.1).
GENERIC_SEMISUB = SemiSubParticulars()


# ------------------------------------------------------------------ geometry
@dataclass(frozen=True)
class _Nodes:
    """Quadrature over the members, shared by the force and the drag linearisation."""

    px: np.ndarray  # (2 * n,) x of pontoon nodes, m
    py: np.ndarray  # (2 * n,) y of pontoon nodes, m
    pw: np.ndarray  # (2 * n,) weights (lengths), m; sum = 2 L_p
    cz: np.ndarray  # (m,) column node heights above the waterline, m (negative)
    cw: np.ndarray  # (m,) weights, m; sum = h


def _nodes(p: SemiSubParticulars) -> _Nodes:
    t, w = np.polynomial.legendre.leggauss(_GAUSS_PONTOON)
    x = 0.5 * p.pontoon_length * t
    wx = 0.5 * p.pontoon_length * w
    px = np.concatenate([x, x])
    py = np.repeat(p.pontoon_y, x.size)
    tz, wz = np.polynomial.legendre.leggauss(_GAUSS_COLUMN)
    cz = -0.5 * p.column_draft * (1.0 + tz)
    return _Nodes(px, py, np.concatenate([wx, wx]), cz, 0.5 * p.column_draft * wz)


def _check_heading(heading: float) -> float:
    ok = isinstance(heading, (int, float, np.integer, np.floating)) and not isinstance(heading, bool)
    if not (ok and math.isfinite(heading) and 0.0 <= heading < 360.0):
        raise ValueError(f"heading must be in [0, 360) deg (180 = waves from ahead, along the pontoons), "
                         f"got {heading!r}")
    return float(heading)


def _direction(heading: float) -> tuple[float, float]:
    b = math.radians(heading)
    snap = lambda c: 0.0 if abs(c) < 1e-12 else c  # noqa: E731 - beam/head seas exact
    return snap(math.cos(b)), snap(math.sin(b))


def excitation(p: SemiSubParticulars, omega: np.ndarray, heading: float, drag_per_length: float = 0.0,
               parts: Sequence[str] = ("potential", "drag")) -> np.ndarray:
    """Exact slender-member wave force per unit wave amplitude at G, shape (F, 6) complex.

    Columns HEAVE (N/m), ROLL and PITCH (N m/m) are filled (others zero), at wave
    frequencies omega (F,) rad/s, deep water, relative to the wave elevation at G.
    ``drag_per_length``: linearised pontoon drag b, N s/m per m of pontoon.
    ``parts``: "potential" (Froude-Krylov + Morison inertia), "drag" (b times the
    water's vertical velocity at the pontoon axis).
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    cb, sb = _direction(heading)
    k = omega**2 / SEA_G
    nd = _nodes(p)
    # rho g with the hull's g (so F3 -> C33 exactly in long waves); k with the sea layer's g.
    rho, g = p.rho, p.g
    d, h, zg = p.pontoon_depth, p.column_draft, p.z_g
    F = np.zeros((omega.size, 6), complex)
    E_p = np.exp(-1j * k[:, None] * (nd.px * cb + nd.py * sb))  # (F, nodes)
    decay_p = np.exp(-k * d)
    if "potential" in parts:
        cx, cy = p.columns[:, 0], p.columns[:, 1]
        E_c = np.exp(-1j * k[:, None] * (cx * cb + cy * sb))  # (F, 4)
        # Column: pressure at its foot on the waterplane area it supports (Gauss over its volume + waterplane).
        f_col = rho * g * p.column_area * np.exp(-k * h)[:, None] * E_c
        # Pontoon: vertical Morison inertia, rho (1 + Ca) A_p times the water's vertical acceleration -w^2 e^{-kd}.
        f_pon = -(omega**2 * rho * (1 + p.added_mass_coefficient) * p.pontoon_area * decay_p)[:, None] * E_p * nd.pw
        F[:, HEAVE] += f_col.sum(1) + f_pon.sum(1)
        F[:, ROLL] += f_col @ cy + f_pon @ nd.py
        F[:, PITCH] += -(f_col @ cx) - f_pon @ nd.px
        # Column waterplane self-inertia: the pressure gradient across the column foot (slope i k cb eta, e^{-kh}).
        slope = rho * g * p.column_self_inertia * np.exp(-k * h) * E_c.sum(1)
        F[:, PITCH] += 1j * k * cb * slope
        F[:, ROLL] += -1j * k * sb * slope
        # Horizontal Froude-Krylov forces (rho V times the horizontal acceleration i w^2 e^{kz}) times
        # their height above G: pitch M_y = (z - zG) F_x, roll M_x = -(z - zG) F_y.
        acc_p = (1j * omega**2 * rho * p.pontoon_area * decay_p)[:, None] * E_p * nd.pw  # (F, nodes)
        lever_p = -d - zg
        col_int = (np.exp(k[:, None] * nd.cz) * (nd.cz - zg) * nd.cw).sum(1)  # int (z - zG) e^{kz} dz
        acc_c = (1j * omega**2 * rho * p.column_area * col_int)[:, None] * E_c
        F[:, PITCH] += cb * (lever_p * acc_p.sum(1) + acc_c.sum(1))
        F[:, ROLL] += -sb * (lever_p * acc_p.sum(1) + acc_c.sum(1))
    if "drag" in parts and drag_per_length:
        # Linearised drag b (w_water - z_dot): here its excitation half, b times i w e^{-kd} at each node.
        f_drag = (1j * omega * drag_per_length * decay_p)[:, None] * E_p * nd.pw
        F[:, HEAVE] += f_drag.sum(1)
        F[:, ROLL] += f_drag @ nd.py
        F[:, PITCH] += -(f_drag @ nd.px)
    return F


# ------------------------------------------------------------------ coefficients
def _restoring(p: SemiSubParticulars) -> np.ndarray:
    """Hydrostatic C (6, 6) about G (N/m, N m/rad): the monohull formulas hold (C33 = rho g A_wp, ...)."""
    return restoring_matrix(p)  # duck-typed: needs rho, g, waterplane_area, volume, gm, gm_longitudinal


def _mass_and_added_mass(p: SemiSubParticulars) -> tuple[np.ndarray, np.ndarray]:
    """Rigid-body M and frequency-independent added mass A (6, 6) about G (kg, kg m^2).

    Strip estimates with the 2-D cross-flow coefficient Ca (circular section, deep:
    free-surface effects neglected as the 1982 paper argues):
    A33 = rho Ca V_p (pontoons; the column feet are covered, so columns add none);
    A44 = rho Ca [V_p (b_p/2)^2 + V_p (z_p - z_G)^2 + 4 A_c int (z - z_G)^2 dz];
    A55 = rho Ca [A_p 2 L_p^3/12 + 4 A_c int (z - z_G)^2 dz] (pontoon axial added mass ~ 0).
    """
    m = p.mass
    M = np.diag([m, m, m, m * p.roll_gyradius**2, m * p.pitch_gyradius**2, 0.0])
    ca, rho = p.added_mass_coefficient, p.rho
    vp = 2 * p.pontoon_area * p.pontoon_length
    zp = -p.pontoon_depth - p.z_g
    h, zg = p.column_draft, p.z_g
    col_z2 = ((0.0 - zg) ** 3 - (-h - zg) ** 3) / 3.0  # int_{-h}^{0} (z - zG)^2 dz, m^3
    A = np.zeros((6, 6))
    A[HEAVE, HEAVE] = rho * ca * vp
    A[ROLL, ROLL] = rho * ca * (vp * (0.5 * p.pontoon_spacing) ** 2 + vp * zp**2 + 4 * p.column_area * col_z2)
    A[PITCH, PITCH] = rho * ca * (p.pontoon_area * 2 * p.pontoon_length**3 / 12.0 + 4 * p.column_area * col_z2)
    return M, A


def _haskind_damping(p: SemiSubParticulars, omega: float, dof: int, n_headings: int = 72) -> float:
    """Radiation damping B_jj at omega from the Haskind relation (Newman 1977, eq. 6.174, deep water):

    B_jj = k / (8 pi rho g c_g) int_0^{2 pi} |X_j(beta)|^2 d beta,  c_g = g / (2 w),

    with the slender-member potential force X_j as the exciting force. Small: the
    resonances sit near the force's cancellation.
    """
    k = omega**2 / SEA_G
    cg = SEA_G / (2.0 * omega)
    headings = np.arange(n_headings) * 360.0 / n_headings
    X2 = np.mean([abs(excitation(p, np.array([omega]), h, parts=("potential",))[0, dof]) ** 2 for h in headings])
    return float(k / (8 * math.pi * p.rho * SEA_G * cg) * 2 * math.pi * X2)


@dataclass(frozen=True)
class SemiSubDynamics:
    """Frozen matrices behind a rig VesselModel (SI, about G, (6, 6); dofs HEAVE, ROLL, PITCH).

    mass, added_mass, restoring: M, A, C. radiation_damping: Haskind B at each natural
    frequency; viscous_damping: linearised pontoon drag; drag_per_length: b, N s/m per
    m (Borgman's stochastic linearisation at the sea state); rms_relative_velocity: its
    sigma, m/s. natural_frequency: dof -> rad/s. heading: deg.
    """

    particulars: SemiSubParticulars
    dofs: tuple[int, ...]
    heading: float
    mass: np.ndarray
    added_mass: np.ndarray
    restoring: np.ndarray
    radiation_damping: np.ndarray
    viscous_damping: np.ndarray
    drag_per_length: float
    rms_relative_velocity: float
    natural_frequency: Mapping[int, float]

    @property
    def damping(self) -> np.ndarray:
        return self.radiation_damping + self.viscous_damping

    def impedance(self, omega: np.ndarray) -> np.ndarray:
        """Diagonal of -w^2 (M + A) + i w B + C for HEAVE, ROLL, PITCH, shape (F, 6) complex (others 1)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        Z = np.ones((omega.size, 6), complex)
        for d in RIG_DOFS:
            Z[:, d] = (-omega**2 * (self.mass[d, d] + self.added_mass[d, d]) + 1j * omega * self.damping[d, d]
                       + self.restoring[d, d])
        return Z

    def exact_motions(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Exact motions per unit wave amplitude at G, (F, 6) complex, and the encounter (= wave) frequency (F,)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        F = excitation(self.particulars, omega, self.heading, self.drag_per_length)
        x = np.zeros_like(F)
        dofs = list(self.dofs)
        x[:, dofs] = F[:, dofs] / self.impedance(omega)[:, dofs]
        return x, omega


def _drag_linearisation(p: SemiSubParticulars, sea: SeaState, heading: float, M: np.ndarray, A: np.ndarray,
                        C: np.ndarray, B_rad: np.ndarray, tol: float = 1e-6,
                        max_iter: int = 200) -> tuple[float, float]:
    """Borgman's stochastic linearisation of the pontoons' vertical drag at this sea state.

    Drag per metre 1/2 rho Cd D_p |r| r on the relative vertical velocity r = w_water - z_dot
    (Morison) is replaced by b r with b = 1/2 rho Cd D_p sqrt(8/pi) sigma_r, sigma_r the rms
    of r over the pontoons (the mean of the nodes' variances) in the sea's spectrum; the
    motions depend on b, so iterate (damped fixed point). Returns (b N s/m^2, sigma_r m/s).
    """
    omega = np.linspace(0.02, 3.0, 600)
    S = np.asarray(sea.spectrum(omega), dtype=float)
    dw = np.gradient(omega)
    nd = _nodes(p)
    cb, sb = _direction(heading)
    k = omega**2 / SEA_G
    w_water = 1j * omega[:, None] * np.exp(-k * p.pontoon_depth)[:, None] * np.exp(
        -1j * k[:, None] * (nd.px * cb + nd.py * sb))
    F_pot = excitation(p, omega, heading, parts=("potential",))
    F_unit = excitation(p, omega, heading, drag_per_length=1.0, parts=("drag",))
    lever = {HEAVE: np.ones_like(nd.px), ROLL: nd.py, PITCH: -nd.px}
    Ib = {HEAVE: nd.pw.sum(), ROLL: (nd.pw * nd.py**2).sum(), PITCH: (nd.pw * nd.px**2).sum()}
    weight = nd.pw / nd.pw.sum()
    b = 0.5 * p.rho * p.drag_coefficient * p.pontoon_diameter * _SQRT_8_OVER_PI * 0.1  # start: sigma_r 0.1 m/s
    sigma = 0.1
    for _ in range(max_iter):
        z_dot = np.zeros_like(w_water)
        for d in RIG_DOFS:
            Z = -omega**2 * (M[d, d] + A[d, d]) + 1j * omega * (B_rad[d, d] + b * Ib[d]) + C[d, d]
            x = (F_pot[:, d] + b * F_unit[:, d]) / Z
            z_dot += (1j * omega * x)[:, None] * lever[d]
        var = ((np.abs(w_water - z_dot) ** 2 * weight).sum(1) * S * dw).sum()
        sigma = math.sqrt(var)
        b_new = 0.5 * p.rho * p.drag_coefficient * p.pontoon_diameter * _SQRT_8_OVER_PI * sigma
        if abs(b_new - b) <= tol * b_new:
            return b_new, sigma
        b = 0.5 * (b + b_new)  # damped: the undamped map overshoots near resonance
    return b, sigma


def rig_dynamics(sea: SeaState, heading: float = 180.0, dofs: Sequence[int] = RIG_DOFS,
                 particulars: SemiSubParticulars = GENERIC_SEMISUB) -> SemiSubDynamics:
    """Evaluate the rig's frequency-independent coefficients once for this sea and heading."""
    heading = _check_heading(heading)
    if not isinstance(sea, SeaState):
        raise TypeError(f"sea must be a SeaState, got {type(sea).__name__}")
    if not isinstance(particulars, SemiSubParticulars):
        raise TypeError(f"particulars must be SemiSubParticulars, got {type(particulars).__name__}")
    M, A = _mass_and_added_mass(particulars)
    C = _restoring(particulars)
    natural = {d: math.sqrt(C[d, d] / (M[d, d] + A[d, d])) for d in RIG_DOFS}
    B_rad = np.zeros((6, 6))
    for d in RIG_DOFS:
        B_rad[d, d] = _haskind_damping(particulars, natural[d], d)
    b, sigma = _drag_linearisation(particulars, sea, heading, M, A, C, B_rad)
    nd = _nodes(particulars)
    B_visc = np.zeros((6, 6))
    B_visc[HEAVE, HEAVE] = b * nd.pw.sum()
    B_visc[ROLL, ROLL] = b * (nd.pw * nd.py**2).sum()
    B_visc[PITCH, PITCH] = b * (nd.pw * nd.px**2).sum()
    return SemiSubDynamics(particulars, tuple(dofs), heading, M, A, C, B_rad, B_visc, b, sigma, natural)


# ------------------------------------------------------------- rational force
@dataclass(frozen=True)
class ForceFit:
    """Rational force of one dof: F(s) = C_jj xw(s) N(s) / D(s) (docs/model.md sec. 8.5).

    xw(s): 1 (heave), (cos b / g) s^2 AP(s) (pitch), -(sin b / g) s^2 AP(s) (roll), with the
    papers' all-pass AP(s) = (1 - s/w0)/(1 + s/w0) for the 90-degree slope phase.
    zeros: (frequency rad/s, damping ratio) pairs of N, at the exact force's
    cancellation frequencies in the band; poles: (frequency, damping) sections of D;
    N(0) = D(0) = 1, so F -> C_jj xw in long waves. rms_error: weighted relative fit error.
    """

    dof: int
    zeros: tuple[tuple[float, float], ...]
    poles: tuple[tuple[float, float], ...]
    numerator: np.ndarray  # highest power first, of C_jj xw N
    denominator: np.ndarray  # of D (times 1 + s/w0 if all-pass)
    rms_error: float


def _section(w: float, zeta: float) -> np.ndarray:
    """s^2/w^2 + 2 zeta s/w + 1, highest power first."""
    return np.array([1.0 / w**2, 2.0 * zeta / w, 1.0])


def _product(sections: Sequence[np.ndarray]) -> np.ndarray:
    out = np.array([1.0])
    for sec in sections:
        out = np.polymul(out, sec)
    return out


def cancellation_frequencies(F: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Frequencies (rad/s) where the real function F (F,) on the grid omega (F,) changes sign (refined linearly)."""
    idx = np.where(np.sign(F[:-1]) * np.sign(F[1:]) < 0)[0]
    return omega[idx] - F[idx] * (omega[idx + 1] - omega[idx]) / (F[idx + 1] - F[idx])


def _slope_factor(dof: int, heading: float) -> float:
    """Coefficient c of the wave-following motion xw = i k c (pitch: cos b, roll: -sin b; heave: none)."""
    cb, sb = _direction(heading)
    return {HEAVE: 1.0, PITCH: cb, ROLL: -sb}[dof]


def fit_force(dyn: SemiSubDynamics, sea: SeaState, dof: int, w0: float, n_grid: int = 500) -> ForceFit | None:
    """Least-squares rational force for ``dof`` (None when the heading gives it no excitation).

    The zeros are pinned at the exact potential force's cancellation frequencies below
    the band holding 99.5 % of the motion's variance (their damping is fitted, which
    absorbs the drag term); the poles are fitted, weighted by the motion's amplitude
    spectrum sqrt(S) |C xw / Z| so the error is what a motion forecast would see.
    """
    p = dyn.particulars
    c = _slope_factor(dof, dyn.heading)
    if c == 0.0:
        return None
    omega = np.linspace(*_BAND, n_grid)
    k = omega**2 / SEA_G
    Cjj = dyn.restoring[dof, dof]
    target = excitation(p, omega, dyn.heading, dyn.drag_per_length)[:, dof] / Cjj  # F / C_jj
    pot = excitation(p, omega, dyn.heading, parts=("potential",))[:, dof] / Cjj
    s = 1j * omega
    if dof == HEAVE:
        xw_num, xw_den, real_pot = np.array([1.0]), np.array([1.0]), pot.real
    else:
        xw_num = np.polymul([c / SEA_G, 0.0, 0.0], [-1.0 / w0, 1.0])
        xw_den = np.array([1.0 / w0, 1.0])
        real_pot = (pot / (1j * k * c)).real
    Z = dyn.impedance(omega)[:, dof]
    xw_exact = np.ones_like(omega) if dof == HEAVE else 1j * k * c
    weight = np.sqrt(np.asarray(sea.spectrum(omega), float)) * np.abs(Cjj * xw_exact / Z)
    motion_var = np.cumsum((weight * np.abs(target / xw_exact)) ** 2)
    w_top = omega[min(np.searchsorted(motion_var, 0.995 * motion_var[-1]), omega.size - 1)]
    zeros_w = [w for w in cancellation_frequencies(real_pot, omega) if w <= w_top]
    if not zeros_w:
        zeros_w = list(cancellation_frequencies(real_pot, omega)[:1])
    n_poles = len(zeros_w) + (1 if dof == HEAVE else 2)
    weight = weight / weight.max() + 0.03  # a floor keeps the long-wave end (swell) honest
    xw_rat = np.polyval(xw_num, s) / np.polyval(xw_den, s)

    # Zero damping from the notch's depth: near w_c, R = F/(C xw) ~ R'(w_c)(w - w_c) + i r_d (r_d the
    # drag part) and N(i w) ~ -2 (w - w_c)/w_c + 2 i zeta, so zeta = |r_d| / (|R'(w_c)| w_c).
    R = target / xw_exact
    slope = np.gradient(R.real, omega)
    zeros = []
    for wz in zeros_w:
        r_d, dr = np.interp(wz, omega, R.imag), np.interp(wz, omega, slope)
        zeros.append((float(wz), float(np.clip(abs(r_d) / max(abs(dr) * wz, 1e-12), 1e-4, 0.2))))

    def unpack(theta: np.ndarray) -> tuple[list, list]:
        return zeros, list(zip(np.exp(theta[0::2]), np.exp(theta[1::2])))

    def model(theta: np.ndarray) -> np.ndarray:
        zs, ps = unpack(theta)
        N = np.prod([np.polyval(_section(w, z), s) for w, z in zs], axis=0) if zs else 1.0
        D = np.prod([np.polyval(_section(w, z), s) for w, z in ps], axis=0)
        return xw_rat * N / D

    # Magnitude only: relative to the wave at G the exact force is not causal (the wave
    # reaches the upwave members first), so no rational force can match its phase; the
    # motion spectra need |F| only. The fit is minimum phase; its phase error is reported
    # (docs/model.md sec. 8.5).
    def residual(theta: np.ndarray) -> np.ndarray:
        return (np.abs(model(theta)) - np.abs(target)) * weight

    best = None
    for spread in (1.5, 2.5, 4.0):
        top = max(zeros_w[-1] if zeros_w else w0, w0)
        theta0 = []
        for j in range(n_poles):
            theta0 += [math.log(top * spread ** (j + 1) / spread), math.log(0.7)]
        lo = [math.log(0.05), math.log(0.15)] * n_poles  # zeta >= 0.15: no spurious force resonance
        hi = [math.log(50.0), math.log(5.0)] * n_poles
        theta0 = np.clip(theta0, lo, hi)
        sol = scipy.optimize.least_squares(residual, theta0, bounds=(lo, hi), x_scale=1.0, max_nfev=4000)
        if best is None or sol.cost < best.cost:
            best = sol
    zs, ps = unpack(best.x)
    num = np.polymul(Cjj * xw_num, _product([_section(w, z) for w, z in zs]))
    den = np.polymul(xw_den, _product([_section(w, z) for w, z in ps]))
    err = float(np.sqrt(np.sum(residual(best.x) ** 2) / np.sum((np.abs(target) * weight) ** 2)))
    return ForceFit(dof, tuple((float(w), float(z)) for w, z in zs), tuple((float(w), float(z)) for w, z in ps),
                    num, den, err)


# ------------------------------------------------------------------ the model
@dataclass(frozen=True, eq=False)
class RigModel(VesselModel):
    """A VesselModel of the semi-submersible (same API as the DD-963's; speed 0).

    Extra attributes: force_fits (ForceFit per excited dof), force_filter (LinearModel,
    input "wave_elevation" m, outputs "heave_force" N, "roll_moment", "pitch_moment" N m
    for the excited dofs: the rational force the response integrates).
    """

    force_fits: tuple = ()
    force_filter: LinearModel | None = None

    def _exact_motions(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.dynamics.exact_motions(omega)


_FORCE_NAMES = {HEAVE: "heave_force", ROLL: "roll_moment", PITCH: "pitch_moment"}
_DOF_BY_NAME = {"heave": HEAVE, "roll": ROLL, "pitch": PITCH}


def _response(dyn: SemiSubDynamics, fits: Sequence[ForceFit]) -> tuple[LinearModel, LinearModel]:
    """(force filter, response): wave_elevation -> forces; wave_elevation -> motions (decoupled oscillators)."""
    force = None
    for fit in fits:
        block = companion(fit.denominator, [fit.numerator], f"force_{_FORCE_NAMES[fit.dof]}")
        block = LinearModel(block.A, block.B, block.C, block.D, block.state_names, block.input_names,
                            (_FORCE_NAMES[fit.dof],))
        force = block if force is None else force.parallel_outputs(block)
    dofs = list(dyn.dofs)
    nd, nf = len(dofs), (0 if force is None else force.n_states)
    n = nf + 2 * nd
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    if force is not None:
        A[:nf, :nf], B[:nf] = force.A, force.B
    for i, d in enumerate(dofs):
        pos, vel = nf + i, nf + nd + i
        inertia = dyn.mass[d, d] + dyn.added_mass[d, d]
        A[pos, vel] = 1.0
        A[vel, pos] = -dyn.restoring[d, d] / inertia
        A[vel, vel] = -dyn.damping[d, d] / inertia
        if force is not None and _FORCE_NAMES[d] in force.output_names:
            row = force.output_index(_FORCE_NAMES[d])
            A[vel, :nf] = force.C[row] / inertia
            B[vel] = force.D[row] / inertia
    C = np.zeros((2 * nd, n))
    names = []
    for i, d in enumerate(dofs):
        for j, offset in enumerate((nf, nf + nd)):
            C[len(names), offset + i] = 1.0
            names.append(MOTION_NAMES[d][j])
    states = (force.state_names if force is not None else ()) + tuple(MOTION_NAMES[d][0] for d in dofs) + tuple(
        MOTION_NAMES[d][1] for d in dofs)
    response = LinearModel(A, B, C, None, states, ("wave_elevation",), tuple(names))
    return force, response


def _coefficients(dyn: SemiSubDynamics, fits: Sequence[ForceFit]) -> dict[str, tuple[float, str, str]]:
    p = dyn.particulars
    geo = "generic rig, round numbers typical of GVA 4000-class twin-pontoon semis (docs/model.md 8.1)"
    out: dict[str, tuple[float, str, str]] = {
        "L_p": (p.pontoon_length, "m", geo), "D_p": (p.pontoon_diameter, "m", geo),
        "b_p": (p.pontoon_spacing, "m", geo + "; pontoon centreline spacing"),
        "D_c": (p.column_diameter, "m", geo), "l_c": (p.column_spacing, "m", geo + "; fore-aft column spacing"),
        "T": (p.draft, "m", geo), "KG": (p.kg, "m", geo + " (operating, deck load included)"),
        "k44": (p.roll_gyradius, "m", geo), "k55": (p.pitch_gyradius, "m", geo),
        "Ca": (p.added_mass_coefficient, "-", "circular cylinder in cross-flow, DNV-RP-C205 (2010) App. D"),
        "Cd": (p.drag_coefficient, "-", "circular cylinder, post-critical rough, DNV-RP-C205 (2010) sec. 6.7 (0.65-1.05)"),
        "rho": (p.rho, "kg/m^3", "sea water"), "g": (p.g, "m/s^2", "hull; waves use 9.80665"),
        "d": (p.pontoon_depth, "m", "T - D_p/2, pontoon axis depth"),
        "h": (p.column_draft, "m", "T - D_p, immersed column length"),
        "nabla": (p.volume, "m^3", "2 A_p L_p + 4 A_c h"), "m": (p.mass, "kg", "rho nabla"),
        "z_B": (p.z_b, "m above WL", "volume centroid"), "z_G": (p.z_g, "m above WL", "KG - T"),
        "A_wp": (p.waterplane_area, "m^2", "4 A_c"),
        "GM_T": (p.gm_transverse, "m", "I_T/nabla - (z_G - z_B)"),
        "GM_L": (p.gm_longitudinal, "m", "I_L/nabla - (z_G - z_B)"),
        "b_drag": (dyn.drag_per_length, "N s/m^2", "1/2 rho Cd D_p sqrt(8/pi) sigma_r, Borgman 1967, at this sea"),
        "sigma_r": (dyn.rms_relative_velocity, "m/s", "rms relative vertical velocity at the pontoons, this sea"),
        "heading": (dyn.heading, "deg", "model input (180 = waves from ahead, along the pontoons)"),
    }
    labels = {HEAVE: "3", ROLL: "4", PITCH: "5"}
    unit_m = {HEAVE: "kg", ROLL: "kg m^2", PITCH: "kg m^2"}
    unit_b = {HEAVE: "N s/m", ROLL: "N m s", PITCH: "N m s"}
    unit_c = {HEAVE: "N/m", ROLL: "N m/rad", PITCH: "N m/rad"}
    for d in RIG_DOFS:
        j = labels[d]
        if d != HEAVE:
            out[f"I{j}{j}"] = (dyn.mass[d, d], unit_m[d], f"m k{j}{j}^2")
        out[f"A{j}{j}"] = (dyn.added_mass[d, d], unit_m[d], "strip estimate, Ca (docs/model.md 8.2)")
        out[f"C{j}{j}"] = (dyn.restoring[d, d], unit_c[d], "hydrostatics (docs/model.md 8.2)")
        out[f"B{j}{j}_rad"] = (dyn.radiation_damping[d, d], unit_b[d], "Haskind at the natural frequency (Newman 1977)")
        out[f"B{j}{j}_visc"] = (dyn.viscous_damping[d, d], unit_b[d], "b_drag times int (lever)^2 over the pontoons")
        out[f"w_n{j}"] = (dyn.natural_frequency[d], "rad/s", f"sqrt(C{j}{j} / (M + A{j}{j}))")
    for fit in fits:
        j = labels[fit.dof]
        for i, (w, z) in enumerate(fit.zeros):
            out[f"w_zero{j}_{i}"] = (w, "rad/s", "exact potential force's cancellation (pinned zero)")
            out[f"zeta_zero{j}_{i}"] = (z, "-", "from the notch depth (drag part)")
        for i, (w, z) in enumerate(fit.poles):
            out[f"w_pole{j}_{i}"] = (w, "rad/s", "least-squares magnitude fit")
            out[f"zeta_pole{j}_{i}"] = (z, "-", "least-squares magnitude fit")
        out[f"fit_error{j}"] = (fit.rms_error, "-", "weighted rms |F| error / rms |F|")
    return out


def _check_speed(speed: float) -> None:
    ok = isinstance(speed, (int, float, np.integer, np.floating)) and not isinstance(speed, bool)
    if not (ok and speed == 0.0):
        raise ValueError(f"speed must be 0.0 m/s for the moored semi-submersible (stationary), got {speed!r}")


def semisub_model(sea: SeaState, heading: float = 180.0, speed: float = 0.0, *,
                  motions: Sequence[str] = ("heave", "roll", "pitch"), sea_filter: LinearModel | None = None,
                  particulars: SemiSubParticulars = GENERIC_SEMISUB) -> RigModel:
    """The rig's motions ``motions`` (subset of heave, roll, pitch) in ``sea`` at ``heading`` (deg, [0, 360)).

    Input of ``.linear``: unit white noise "sea_noise"; outputs the motions (m, rad), their
    rates and "wave_elevation" (m, at G). ``speed`` must be 0 (the rig is moored).
    ``sea_filter`` overrides the default :func:`rig_sea_filter` (the papers' filter with
    its low-frequency tail cut).
    """
    _check_speed(speed)
    heading = _check_heading(heading)
    motions = tuple(motions)
    bad = [m for m in motions if m not in _DOF_BY_NAME]
    if bad or not motions or len(set(motions)) != len(motions):
        raise ValueError(f"motions must be distinct names from {list(_DOF_BY_NAME)}, got {list(motions)}")
    dofs = tuple(d for d in RIG_DOFS if MOTION_NAMES[d][0] in motions)
    dyn = rig_dynamics(sea, heading, dofs, particulars)
    if sea_filter is None:
        sea_filter = rig_sea_filter(sea)
    elif not isinstance(sea_filter, LinearModel) or "wave_elevation" not in sea_filter.output_names:
        raise ValueError("sea_filter must be a LinearModel with an output named 'wave_elevation'")
    sea_filter = sea_filter.select_outputs(["wave_elevation"])
    w0 = float(sea.modal_frequency)
    fits = tuple(f for f in (fit_force(dyn, sea, d, w0) for d in dofs) if f is not None)
    force, response = _response(dyn, fits)
    return RigModel(sea, 0.0, heading, particulars, sea_filter, response, sea_filter.series(response),
                    _coefficients(dyn, fits), dyn, force_fits=fits, force_filter=force)


def semisub_heave_pitch_model(sea: SeaState, heading: float = 180.0, speed: float = 0.0, *,
                              sea_filter: LinearModel | None = None,
                              particulars: SemiSubParticulars = GENERIC_SEMISUB) -> RigModel:
    """The rig's heave and pitch (the papers' heave-pitch group), default waves along the pontoons."""
    return semisub_model(sea, heading, speed, motions=("heave", "pitch"), sea_filter=sea_filter,
                         particulars=particulars)


# ------------------------------------------------------------- sea filter
HIGH_PASS_RATIO = 0.7  # Butterworth corner / modal frequency (docs/model.md 8.6)
HIGH_PASS_ORDER = 4  # second-order sections: s^8 more low-frequency roll-off


def rig_sea_filter(sea: SeaState) -> LinearModel:
    """The papers' sea filter with its low-frequency tail cut, for a stationary rig.

    Why: the papers' K s^2/(...)^3 has an w^4 low-frequency tail (0.17 m^2 s at 0.35 rad/s in
    sea state 5, where Bretschneider has 3e-8) that drives the rig's lightly damped
    heave/roll/pitch resonances below the wave band (heave std 2.7x too large; 1.25x after the cut). Cascading
    ``HIGH_PASS_ORDER`` Butterworth sections s^2/(s^2 + sqrt2 w_c s + w_c^2), w_c =
    ``HIGH_PASS_RATIO`` times the modal frequency, removes it; the papers' filter is
    built for a shifted peak period so the cascade's peak sits on the spectrum's, and
    the gain restores the variance m0. Input "sea_noise", output "wave_elevation" (m). 14 states.
    """
    wm = float(sea.modal_frequency)
    wc = HIGH_PASS_RATIO * wm
    a = np.array([[0.0, wc], [-wc, -math.sqrt(2.0) * wc]])
    sec = LinearModel(a, np.array([[0.0], [wc]]), np.array([[-1.0, -math.sqrt(2.0)]]), np.array([[1.0]]),
                      input_names=("u",), output_names=("y",))  # s^2/(s^2 + sqrt2 wc s + wc^2)
    grid = np.linspace(0.05 * wm, 4.0 * wm, 4000)
    scale = 1.0
    for _ in range(30):
        shifted = dataclasses.replace(sea, peak_period=sea.peak_period * scale) if scale != 1.0 else sea
        base = papers_sea_filter(shifted, 0.0, 180.0).select_outputs(["wave_elevation"])
        model = base
        for _ in range(HIGH_PASS_ORDER):
            model = model.series(sec, keep_outputs=False)
        gain2 = np.abs(model.frequency_response(grid)[:, 0, 0]) ** 2
        peak = grid[int(np.argmax(gain2))]
        if abs(peak / wm - 1.0) < 1e-3:
            break
        scale *= peak / wm
    var = float(model.output_std()[0] ** 2)
    gain = math.sqrt(sea.m0 / var)
    return LinearModel(model.A, model.B, model.C * gain, model.D * gain, model.state_names, model.input_names,
                       ("wave_elevation",))
