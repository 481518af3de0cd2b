"""Added mass, damping and restoring for a monohull, in this project's axes.

Axes (DESIGN.md sec. 3): x forward, y to port, z up, origin at the centre of gravity G;
degrees of freedom, index 0..5: surge, sway, heave, roll (starboard down +), pitch
(bow down +), yaw (bow to port +). All three rotations are right-handed about x, y, z.

Radiation coefficients come from the ITTC S-175 container ship's ShipX strip-theory
data (MSS toolbox, MIT licence; ``ship_env/data/s175.mat``), zero-speed slot, made
non-dimensional with rho nabla and L and re-dimensionalised for the target hull at the
same non-dimensional frequency w sqrt(L/g) (Froude similarity). The hulls differ
(S-175: Cb 0.569, L/B 6.9; DD-963: Cb 0.461, L/B 9.6): docs/model.md discusses the
error. Forward speed enters through the Salvesen-Tuck-Faltinsen (1970) corrections.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import resources

import numpy as np
import scipy.io

from ship_env.vessels.particulars import ShipParticulars

SURGE, SWAY, HEAVE, ROLL, PITCH, YAW = range(6)
DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
# Translations scale with L^0, rotations with L^1 (per index of a coefficient).
_LENGTH_POWER = np.array([0, 0, 0, 1, 1, 1])
# MSS axes (x fwd, y starboard, z down) -> ours (x fwd, y port, z up): sway, heave flip;
# roll about x is the same rotation; pitch (MSS bow up +) and yaw (MSS bow to starboard +) flip.
_MSS_TO_OURS = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])


@dataclass(frozen=True)
class ReferenceHydrodynamics:
    """Non-dimensional zero-speed radiation coefficients of a reference hull, our axes.

    Attributes
    ----------
    name
        the reference hull.
    frequency
        non-dimensional frequency w sqrt(L/g), shape (F,), increasing, first 0.
    added_mass
        A_ij / (rho nabla L^(n_i + n_j)), shape (F, 6, 6).
    damping
        B_ij / (rho nabla sqrt(g/L) L^(n_i + n_j)), shape (F, 6, 6).
    length, volume
        the reference hull's L (m) and nabla (m^3), for the record.
    """

    name: str
    frequency: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    length: float
    volume: float

    def at(self, frequency_nd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linear interpolation at non-dimensional frequencies (F,) -> (A_nd, B_nd), each (F, 6, 6).

        Held constant above the data's last frequency (the wave band ends well below it).
        """
        x = np.clip(np.abs(np.asarray(frequency_nd, dtype=float)), 0.0, self.frequency[-1])
        idx = np.clip(np.searchsorted(self.frequency, x, side="right") - 1, 0, self.frequency.size - 2)
        x0, x1 = self.frequency[idx], self.frequency[idx + 1]
        t = ((x - x0) / (x1 - x0))[:, None, None]
        A = (1 - t) * self.added_mass[idx] + t * self.added_mass[idx + 1]
        B = (1 - t) * self.damping[idx] + t * self.damping[idx + 1]
        return A, B


@functools.lru_cache(maxsize=1)
def s175_reference() -> ReferenceHydrodynamics:
    """The S-175's ShipX zero-speed A and B, converted to our axes and made non-dimensional.

    A point at w = 0 is prepended: added mass held at the first data value (0.105 rad/s)
    and damping 0, because radiation damping vanishes at zero frequency; between 0 and the
    first point damping therefore rises linearly, as ShipX's own first two points do.
    """
    with resources.files("ship_env").joinpath("data/s175.mat").open("rb") as fh:
        vessel = scipy.io.loadmat(fh, squeeze_me=True, struct_as_record=False)["vessel"]
    main = vessel.main
    L, rho, g, nabla = float(main.Lpp), float(main.rho), float(main.g), float(main.nabla)
    w = np.asarray(vessel.freqs, dtype=float)
    flip = _MSS_TO_OURS[:, None] * _MSS_TO_OURS[None, :]
    scale_L = float(L) ** (_LENGTH_POWER[:, None] + _LENGTH_POWER[None, :])
    A = np.moveaxis(np.asarray(vessel.A, dtype=float)[:, :, :, 0], 2, 0) * flip / (rho * nabla * scale_L)
    B = np.moveaxis(np.asarray(vessel.B, dtype=float)[:, :, :, 0], 2, 0) * flip / (
        rho * nabla * np.sqrt(g / L) * scale_L
    )
    freq = np.concatenate([[0.0], w * np.sqrt(L / g)])
    A = np.concatenate([A[:1], A])
    B = np.concatenate([np.zeros((1, 6, 6)), B])
    return ReferenceHydrodynamics("ITTC S-175 (ShipX via MSS)", freq, A, B, L, nabla)


def zero_speed_coefficients(
    ship: ShipParticulars, omega_e: np.ndarray, reference: ReferenceHydrodynamics | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Zero-speed added mass (F, 6, 6) and damping (F, 6, 6) of ``ship`` at encounter frequencies (F,) rad/s.

    About the point O at midships, centreline, still waterline (the reference data's
    origin: the S-175's G lies 0.05 m above its waterline, so its origin is taken as
    the waterline). Units: kg, kg m, kg m^2 and N s/m, N s, N m s.
    """
    ref = s175_reference() if reference is None else reference
    L, g = ship.length, ship.g
    A_nd, B_nd = ref.at(np.atleast_1d(omega_e) * np.sqrt(L / g))
    scale_L = L ** (_LENGTH_POWER[:, None] + _LENGTH_POWER[None, :])
    rn = ship.rho * ship.volume
    return A_nd * rn * scale_L, B_nd * rn * np.sqrt(g / L) * scale_L


def speed_corrected_impedance(
    A0: np.ndarray, B0: np.ndarray, omega_e: np.ndarray, speed: float
) -> tuple[np.ndarray, np.ndarray]:
    """Salvesen-Tuck-Faltinsen (1970) forward-speed corrections, as (A, B) each (F, 6, 6).

    Superscript-o quantities are zero-speed at the same encounter frequency we (F,):

        A35 = A35o - U/we^2 B33o    B35 = B35o + U A33o
        A53 = A53o + U/we^2 B33o    B53 = B53o - U A33o
        A55 = A55o + U^2/we^2 A33o  B55 = B55o + U^2/we^2 B33o
        A26 = A26o + U/we^2 B22o    B26 = B26o - U A22o
        A62 = A62o - U/we^2 B22o    B62 = B62o + U A22o
        A66 = A66o + U^2/we^2 A22o  B66 = B66o + U^2/we^2 B22o
        A46 = A46o + U/we^2 B24o    B46 = B46o - U A24o
        A64 = A64o - U/we^2 B24o    B64 = B64o + U A24o

    (STF 1970 eqs. for the no-transom case; the 1981 paper's appendix for heave-pitch.)
    The signs hold in our axes and in MSS's alike, since the axis flips change both
    sides of each relation together; ShipX's own speed slots follow them to 0.5 %.
    Coefficients are about a point on the waterline at midships. Near we = 0 the
    U/we^2 terms grow like 1/we (B0 ~ we there) but the impedance -we^2 A + i we B the
    models use stays finite.
    """
    we = np.maximum(np.abs(np.atleast_1d(omega_e).astype(float)), 1e-9)
    A, B = A0.copy(), B0.copy()
    U = float(speed)
    if U == 0.0:
        return A, B
    inv = U / we**2
    # (i, j, source, sign): A_ij += sign U/we^2 B0_src, A_ji -= ..., B_ij -= sign U A0_src, B_ji += ...
    for i, j, src, sign in ((HEAVE, PITCH, (HEAVE, HEAVE), -1.0), (SWAY, YAW, (SWAY, SWAY), 1.0),
                            (ROLL, YAW, (SWAY, ROLL), 1.0)):
        A[:, i, j] += sign * inv * B0[:, src[0], src[1]]
        A[:, j, i] -= sign * inv * B0[:, src[0], src[1]]
        B[:, i, j] -= sign * U * A0[:, src[0], src[1]]
        B[:, j, i] += sign * U * A0[:, src[0], src[1]]
    for rot, trans in ((PITCH, HEAVE), (YAW, SWAY)):
        A[:, rot, rot] += U * inv * A0[:, trans, trans]
        B[:, rot, rot] += U * inv * B0[:, trans, trans]
    return A, B


def transfer_to(point: tuple[float, float, float], M: np.ndarray) -> np.ndarray:
    """Move (..., 6, 6) coefficients from origin O to the point r = (x, y, z) - O (m): H' M H.

    Motions at O in terms of motions at the new point P (small angles):
    surge_O = surge_P - z pitch + y yaw, sway_O = sway_P + z roll - x yaw,
    heave_O = heave_P - y roll + x pitch (rotations unchanged).
    """
    x, y, z = point
    H = np.eye(6)
    H[SURGE, PITCH], H[SURGE, YAW] = -z, y
    H[SWAY, ROLL], H[SWAY, YAW] = z, -x
    H[HEAVE, ROLL], H[HEAVE, PITCH] = -y, x
    return np.einsum("ji,...jk,kl->...il", H, M, H)


def radiation_coefficients(
    ship: ShipParticulars, omega_e: np.ndarray, speed: float
) -> tuple[np.ndarray, np.ndarray]:
    """Speed-corrected added mass and potential damping about G, each (F, 6, 6), at encounter frequencies (F,)."""
    A0, B0 = zero_speed_coefficients(ship, omega_e)
    A, B = speed_corrected_impedance(A0, B0, omega_e, speed)
    G = (ship.lcg, 0.0, ship.vcg_above_waterline)
    return transfer_to(G, A), transfer_to(G, B)


def restoring_matrix(ship: ShipParticulars) -> np.ndarray:
    """Hydrostatic restoring C (6, 6) about G: C33 = rho g A_wp, C44 = rho g nabla GM,
    C55 = rho g nabla GM_L; C35 = C53 = -rho g A_wp x_F = 0 with the centre of flotation
    taken at G (the papers give no LCF)."""
    C = np.zeros((6, 6))
    rg = ship.rho * ship.g
    C[HEAVE, HEAVE] = rg * ship.waterplane_area
    C[ROLL, ROLL] = rg * ship.volume * ship.gm
    C[PITCH, PITCH] = rg * ship.volume * ship.gm_longitudinal
    return C


def rigid_body_mass(ship: ShipParticulars, roll_inertia: float) -> np.ndarray:
    """Rigid-body mass matrix (6, 6) about G: diag(m, m, m, I44, m k55^2, m k66^2), kg and kg m^2."""
    m = ship.mass
    return np.diag([m, m, m, roll_inertia, m * ship.pitch_gyradius**2, m * ship.yaw_gyradius**2])
