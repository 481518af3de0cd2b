"""Vessel response to waves: rational state-space model and exact frequency response.

Equations of motion about G (axes in :mod:`.hydrodynamics`), for the degrees of
freedom q of a group (heave-pitch, sway-roll-yaw or both):

    [M + A] q'' + B q' + (C + K) q = F(t)

A, B: speed-corrected added mass and damping (STF 1970); in the rational model they are
frozen at the dominant encounter frequency, in :meth:`VesselModel.motion_rao` they are
evaluated at each encounter frequency. C: hydrostatics; K: the weak course-keeping
springs on sway and yaw. Roll damping is an equivalent linear viscous value.

Wave excitation (docs/model.md sec. 4 derives it). In very long waves the ship rides
the wave: it takes the "wave-following" motion x_w per unit wave amplitude at G,

    z_w = 1, theta_w = i k cos(b), y_w = -i sin(b), phi_w = -i k sin(b),
    psi_w = -k sin(b) cos(b),                                   k = w^2 / g,

and the force is the part of [M + A] s^2 + B s + C acting on x_w that does not
belong to a resonant mode, times a low-pass for the spatial averaging over the hull:

    F3 = LP * C33 z_w                                   (papers, eq. 10)
    F5 = LP * [C55 theta_w + (A53 s^2 + B53 s) z_w]      (papers, eq. 12 + coupling)
    F2 = LP * [(m + A22) s^2 + B22 s] y_w + LP2 * (A26 s^2 + B26 s) psi_w
    F4 = LP * [C44 phi_w + (A42 s^2 + B42 s) y_w] + LP2 * (A46 s^2 + B46 s) psi_w
    F6 = LP * (A62 s^2 + B62 s) y_w + LP2 * [(I66 + A66) s^2 + B66 s] psi_w

so that motions tend to x_w as w -> 0 (heave -> 1, pitch -> slope, ...), while heave,
pitch and roll keep their resonances. The exact response uses these with the exact
x_w; the rational model replaces the 90-degree factors -i by the papers' all-pass
AP(s) = (1 - s/w0)/(1 + s/w0) (AP(i w0) = -i), k = w^2/g by -s^2/g (exact at zero speed;
at speed times (w0/w0e)^2 so it is exact at the modal frequency), and the low-pass
LP(i w) = 1/(1 + 2 zeta i w/wa - (w/wa)^2) in wave frequency by the same low-pass in
encounter frequency with the corner mapped, wa_e = wa - wa^2 U cos(b)/g (1981 paper,
eq. 11). LP2 = LP^2 on the yaw-field terms keeps them proper (they carry s^4).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from ship_env.sea import SeaState, encounter_frequency
from ship_env.sea.encounter import G as SEA_G
from ship_env.statespace import LinearModel
from ship_env.vessels.hydrodynamics import HEAVE, PITCH, ROLL, SWAY, YAW, radiation_coefficients
from ship_env.vessels.particulars import ShipParticulars

ZETA = 0.707  # damping of the force low-pass (papers, eq. 10: "optimal response of a second order system")

#: Output names of each degree of freedom: (position, velocity).
MOTION_NAMES = {
    SWAY: ("sway", "sway_velocity"),
    HEAVE: ("heave", "heave_velocity"),
    ROLL: ("roll", "roll_rate"),
    PITCH: ("pitch", "pitch_rate"),
    YAW: ("yaw", "yaw_rate"),
}
HEAVE_PITCH = (HEAVE, PITCH)
SWAY_ROLL_YAW = (SWAY, ROLL, YAW)


# --------------------------------------------------------------- excitation terms
@dataclass(frozen=True)
class _Term:
    """One excitation term: force row ``row`` from wave-following motion ``col``.

    kind "restoring": C[row, col] x_w; "dynamic": ((M + A)[row, col] s^2 + B[row, col] s) x_w;
    "radiation": the same without M (for couplings, where M is zero about G anyway).
    spatial: "lp" or "lp2", the spatial-averaging low-pass.
    """

    row: int
    col: int
    kind: str
    spatial: str


_TERMS = (
    _Term(HEAVE, HEAVE, "restoring", "lp"),
    _Term(PITCH, PITCH, "restoring", "lp"),
    _Term(PITCH, HEAVE, "radiation", "lp"),
    _Term(SWAY, SWAY, "dynamic", "lp"),
    _Term(ROLL, SWAY, "dynamic", "lp"),
    _Term(YAW, SWAY, "dynamic", "lp"),
    _Term(ROLL, ROLL, "restoring", "lp"),
    _Term(YAW, YAW, "dynamic", "lp2"),
    _Term(SWAY, YAW, "dynamic", "lp2"),
    _Term(ROLL, YAW, "dynamic", "lp2"),
)


def _wave_following_exact(omega: np.ndarray, heading: float) -> np.ndarray:
    """x_w per unit wave amplitude at G, exact, shape (F, 6) complex (surge column 0)."""
    b = math.radians(heading)
    cb, sb = _snap(math.cos(b)), _snap(math.sin(b))
    k = omega**2 / SEA_G
    x = np.zeros((omega.size, 6), complex)
    x[:, HEAVE] = 1.0
    x[:, PITCH] = 1j * k * cb
    x[:, SWAY] = -1j * sb
    x[:, ROLL] = -1j * k * sb
    x[:, YAW] = -k * sb * cb
    return x


def _snap(c: float) -> float:
    # cos(90 deg) is 6e-17: make beam and head seas exact so "no pitch in beam seas" holds exactly.
    return 0.0 if abs(c) < 1e-12 else c


def _wave_following_rational(heading: float, slope_gain: float) -> dict[int, tuple[float, bool, int]]:
    """x_w as rational factors: dof -> (coefficient, has all-pass, power of s).

    -i -> AP(s); k = w^2/g -> -s^2/g * slope_gain (slope_gain = (w0/w0e)^2 at speed).
    So theta_w = i k cos b -> (cos b / g) slope_gain s^2 AP (since i w^2 = AP(s) s^2 at w0).
    """
    b = math.radians(heading)
    cb, sb = _snap(math.cos(b)), _snap(math.sin(b))
    kg = slope_gain / SEA_G
    return {
        HEAVE: (1.0, False, 0),
        PITCH: (cb * kg, True, 2),
        SWAY: (sb, True, 0),
        ROLL: (-sb * kg, True, 2),
        YAW: (sb * cb * kg, False, 2),
    }


# ------------------------------------------------------------ rational filters
def _poly_lp(wa: float) -> np.ndarray:
    """Denominator of LP, highest power first: s^2/wa^2 + 2 zeta s/wa + 1."""
    return np.array([1.0 / wa**2, 2.0 * ZETA / wa, 1.0])


def _filter_polys(kind: str, wa: float, w0: float) -> tuple[np.ndarray, np.ndarray]:
    """(numerator, denominator) of a spatial filter, optionally times the all-pass."""
    lp = _poly_lp(wa)
    if kind == "lp":
        return np.array([1.0]), lp
    if kind == "aplp":
        return np.array([-1.0 / w0, 1.0]), np.polymul(lp, [1.0 / w0, 1.0])
    if kind == "lp2":
        return np.array([1.0]), np.polymul(lp, lp)
    raise ValueError(kind)


def companion(den: np.ndarray, outputs: Sequence[np.ndarray], prefix: str) -> LinearModel:
    """Controllable-canonical SISO-in, multi-out realization of num_i(s)/den(s).

    States are xi, xi', ..., xi^(n-1) with xi = u / den(s); numerators of degree <= n
    (n = deg den) use xi^(n) = (u - sum a_k xi^(k)) / lead, so biproper outputs get D.
    """
    den = np.trim_zeros(np.asarray(den, float), "f")
    n = den.size - 1
    a = den[::-1] / den[0]  # ascending, monic
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1] = -a[:n]
    Bm = np.zeros((n, 1))
    Bm[-1, 0] = 1.0 / den[0]
    rows, Ds = [], []
    for num in outputs:
        c = np.zeros(n + 1)
        num = np.trim_zeros(np.asarray(num, float), "f")
        if num.size - 1 > n:
            raise ValueError("improper excitation term")  # never: the terms are built proper
        c[: num.size] = num[::-1]
        rows.append(c[:n] - c[n] * a[:n])
        Ds.append(c[n] / den[0])
    return LinearModel(A, Bm, np.array(rows), np.array(Ds)[:, None],
                       tuple(f"{prefix}_{i}" for i in range(n)), ("wave_elevation",),
                       tuple(f"{prefix}_out{i}" for i in range(len(outputs))))


# ------------------------------------------------------------------ the model
@dataclass(frozen=True)
class ShipDynamics:
    """Frozen matrices and settings behind a VesselModel (SI, about G, shape (6, 6)).

    dofs: the group's degree-of-freedom indices. mass: rigid-body M. restoring: C
    (hydrostatic only). springs: K, course-keeping (sway, yaw). roll_damping: B44 used
    instead of the potential value, N m s. A, B: added mass and damping at the
    dominant encounter frequency, speed corrected. omega_dominant: wave frequency of the
    spectrum's peak, rad/s; omega_dominant_e its encounter frequency; corner, corner_e:
    the force low-pass corner in wave and encounter frequency, rad/s; slope_gain
    (w0/w0e)^2.
    """

    particulars: ShipParticulars
    dofs: tuple[int, ...]
    speed: float
    heading: float
    mass: np.ndarray
    restoring: np.ndarray
    springs: np.ndarray
    roll_damping: float
    A: np.ndarray
    B: np.ndarray
    omega_dominant: float
    omega_dominant_e: float
    corner: float
    corner_e: float
    slope_gain: float
    minimal: bool = False

    def damping_matrix(self, B: np.ndarray) -> np.ndarray:
        """B with the roll diagonal replaced by the equivalent linear roll damping."""
        B = np.array(B, dtype=float, copy=True)
        B[..., ROLL, ROLL] = self.roll_damping
        return B

    def terms(self) -> list[_Term]:
        return [t for t in _TERMS if t.row in self.dofs and t.col in self.dofs]


def _term_coefficients(dyn: ShipDynamics, term: _Term, A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s^0, s^1, s^2) coefficients of a term's operator on x_w, broadcast over leading axes of A, B."""
    i, j = term.row, term.col
    if term.kind == "restoring":
        c0 = np.broadcast_to(dyn.restoring[i, j], A.shape[:-2]).astype(float)
        return c0, np.zeros_like(c0), np.zeros_like(c0)
    Bd = dyn.damping_matrix(B)
    inertia = dyn.mass[i, j] if term.kind == "dynamic" else 0.0
    return np.zeros(A.shape[:-2]), Bd[..., i, j], inertia + A[..., i, j]


def build_response(dyn: ShipDynamics) -> tuple[LinearModel, dict[str, int]]:
    """Rational force + ship model: input wave_elevation (m), outputs motions (m, rad, m/s, rad/s)."""
    xw = _wave_following_rational(dyn.heading, dyn.slope_gain)
    w0, wa = dyn.omega_dominant_e, dyn.corner_e
    # Collect the signals s^p * filter(s) * eta that the terms need, with their weights per force row.
    signals: dict[tuple[str, int], np.ndarray] = {}
    for term in dyn.terms():
        coef, has_ap, p = xw[term.col]
        if coef == 0.0:
            continue
        kind = ("ap" if has_ap else "") + term.spatial
        c0, c1, c2 = _term_coefficients(dyn, term, dyn.A[None], dyn.B[None])
        for power, value in ((0, c0[0]), (1, c1[0]), (2, c2[0])):
            if value != 0.0:
                vec = signals.setdefault((kind, p + power), np.zeros(6))
                vec[term.row] += coef * value
    kinds = sorted({k for k, _ in signals})
    blocks: list[tuple[np.ndarray, list[tuple[str, int]], str]] = []
    if dyn.minimal and kinds:
        den = np.array([1.0])
        for k in kinds:
            den = _lcm(den, _filter_polys(k, wa, w0)[1], wa, w0)
        blocks.append((den, [key for key in signals], "wave_force"))
    else:
        for k in kinds:
            blocks.append((_filter_polys(k, wa, w0)[1], [key for key in signals if key[0] == k], f"force_{k}"))
    # Realize each block and stack (parallel, same input).
    force = None
    weights = []
    for den, keys, prefix in blocks:
        nums = []
        for kind, p in keys:
            num, kden = _filter_polys(kind, wa, w0)
            quotient, rem = np.polydiv(den, kden)
            if np.max(np.abs(rem)) > 1e-9 * np.max(np.abs(den)):
                raise AssertionError("block denominator is not a multiple of the filter's")
            nums.append(np.polymul(np.polymul(num, quotient), np.r_[1.0, np.zeros(p)]))
            weights.append(signals[(kind, p)])
        block = companion(den, nums, prefix)
        force = block if force is None else force.parallel_outputs(block)
    dofs = dyn.dofs
    n_f = 0 if force is None else force.n_states
    nd = len(dofs)
    W = np.array(weights).T if weights else np.zeros((6, 0))  # (6, n_signals): force = W @ signals
    Fc = W[list(dofs)] @ force.C if force is not None else np.zeros((nd, 0))
    Fd = W[list(dofs)] @ force.D if force is not None else np.zeros((nd, 1))
    idx = np.ix_(dofs, dofs)
    M = dyn.mass[idx] + dyn.A[idx]
    Bd = dyn.damping_matrix(dyn.B)[idx]
    K = dyn.restoring[idx] + dyn.springs[idx]
    Minv = np.linalg.inv(M)
    n = n_f + 2 * nd
    A = np.zeros((n, n))
    Bin = np.zeros((n, 1))
    if force is not None:
        A[:n_f, :n_f] = force.A
        Bin[:n_f] = force.B
    pos, vel = slice(n_f, n_f + nd), slice(n_f + nd, n)
    A[pos, vel] = np.eye(nd)
    A[vel, :n_f] = Minv @ Fc
    A[vel, pos] = -Minv @ K
    A[vel, vel] = -Minv @ Bd
    Bin[vel] = Minv @ Fd
    names_out, rows = [], []
    for k, d in enumerate(dofs):
        for m, offset in enumerate((n_f, n_f + nd)):
            row = np.zeros(n)
            row[offset + k] = 1.0
            rows.append(row)
            names_out.append(MOTION_NAMES[d][m])
    states = (force.state_names if force is not None else ()) + tuple(MOTION_NAMES[d][0] for d in dofs) + tuple(
        MOTION_NAMES[d][1] for d in dofs)
    model = LinearModel(A, Bin, np.array(rows), None, states, ("wave_elevation",), tuple(names_out))
    return model, {name: i for i, name in enumerate(names_out)}


def _lcm(p: np.ndarray, q: np.ndarray, wa: float, w0: float) -> np.ndarray:
    """Least common multiple of two filter denominators built from LP and (1 + s/w0) factors."""
    lp, ap = _poly_lp(wa), np.array([1.0 / w0, 1.0])

    def count(poly: np.ndarray, factor: np.ndarray) -> int:
        c = 0
        while poly.size > 1:
            quo, rem = np.polydiv(poly, factor)
            if np.max(np.abs(rem)) > 1e-9 * np.max(np.abs(poly)):
                break
            poly, c = quo, c + 1
        return c

    out = np.array([1.0])
    for factor in (lp, ap):
        for _ in range(max(count(p, factor), count(q, factor))):
            out = np.polymul(out, factor)
    return out


# ------------------------------------------------------------- exact response
def exact_response(dyn: ShipDynamics, omega: np.ndarray) -> np.ndarray:
    """Complex motions per unit wave amplitude at G, shape (F, 6), at wave frequencies omega (F,).

    Response to eta(t) = Re(a e^{i we t}) at G with the *signed* encounter frequency we
    (negative when the ship overtakes the waves): x(t) = Re(a H e^{i we t}), a real
    system's H(i we), so H(-i w) = conj(H(i w)) and a simulator may fold we < 0 onto |we|
    by conjugating H.
    """
    omega = np.asarray(omega, dtype=float)
    we = np.asarray(encounter_frequency(omega, dyn.speed, dyn.heading), dtype=float)
    A, B = radiation_coefficients(dyn.particulars, we, dyn.speed)
    Bd = dyn.damping_matrix(B)
    s = 1j * we[:, None, None]
    dofs = list(dyn.dofs)
    idx = np.ix_(dofs, dofs)
    Z = (s**2 * (dyn.mass + A) + s * Bd + dyn.restoring + dyn.springs)[:, idx[0], idx[1]]
    xw = _wave_following_exact(omega, dyn.heading)
    lp = 1.0 / (1.0 + 2j * ZETA * omega / dyn.corner - (omega / dyn.corner) ** 2)
    spatial = {"lp": lp, "lp2": lp * lp}
    F = np.zeros((omega.size, 6), complex)
    s1 = 1j * we
    for term in dyn.terms():
        c0, c1, c2 = _term_coefficients(dyn, term, A, B)
        F[:, term.row] += spatial[term.spatial] * (c0 + c1 * s1 + c2 * s1**2) * xw[:, term.col]
    x = np.zeros((omega.size, 6), complex)
    x[:, dofs] = np.linalg.solve(Z, F[:, dofs, None])[..., 0]
    return x, we


@dataclass(frozen=True, eq=False)
class VesselModel:
    """A vessel in a sea: rational state-space model plus its exact frequency response.

    Attributes
    ----------
    sea
        the sea the forces and coefficients were built for (SeaState).
    speed
        ship speed, m/s.
    heading
        wave heading, deg (180 head seas).
    particulars
        the ship (ShipParticulars).
    sea_filter
        LinearModel, input "sea_noise" (unit white noise), output "wave_elevation" (m).
    response
        LinearModel, input "wave_elevation" (m), outputs the motions
        ("heave" m, "heave_velocity" m/s, "pitch" rad, "pitch_rate" rad/s, and/or
        "sway", "sway_velocity", "roll", "roll_rate", "yaw", "yaw_rate") and deck points.
    linear
        sea_filter.series(response): input "sea_noise", outputs those of
        response followed by "wave_elevation".
    coefficients
        name -> (value, unit, source) for every model coefficient.
    dynamics
        the frozen matrices behind both models (ShipDynamics).
    deck_points
        name -> (x, y), m from G (x forward, y to port).
    """

    sea: SeaState
    speed: float
    heading: float
    particulars: ShipParticulars
    sea_filter: LinearModel
    response: LinearModel
    linear: LinearModel
    coefficients: Mapping[str, tuple[float, str, str]]
    dynamics: ShipDynamics
    deck_points: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def motion_names(self) -> tuple[str, ...]:
        """Motion outputs of the response model (deck points included)."""
        return self.response.output_names

    def with_deck_point(self, x: float, y: float, name: str) -> "VesselModel":
        """A copy with outputs f"{name}_z" (m) and f"{name}_vz" (m/s): z - x pitch + y roll and its rate.

        Parameters
        ----------
        x
            distance forward of G, m.
        y
            distance to port of G, m.
        name
            output prefix.

        Raises
        ------
        ValueError
            non-finite x or y, a name already used, or a point that needs a
            group the model lacks (heave always; pitch if x != 0; roll if y != 0).
        """
        for label, value in (("x", x), ("y", y)):
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"{label} must be a finite number of metres, got {value!r}")
        if not isinstance(name, str) or not name.isidentifier():
            raise ValueError(f"name must be an identifier-like string, got {name!r}")
        if f"{name}_z" in self.response.output_names or name in self.deck_points:
            raise ValueError(f"name {name!r} is already used by an output")
        needs = [("heave", True), ("pitch", x != 0.0), ("roll", y != 0.0)]
        for motion, needed in needs:
            if needed and motion not in self.response.output_names:
                raise ValueError(
                    f"deck point ({x}, {y}) needs {motion!r}, which this model lacks "
                    f"(outputs {list(self.response.output_names)}); use a model with that group "
                    "(six_dof_model has all)"
                )
        C = self.response.C
        weights = {"heave": 1.0, "pitch": -float(x), "roll": float(y)}
        rows = []
        for suffix in ("", "_velocity"):
            row = np.zeros(self.response.n_states)
            for motion, w in weights.items():
                if w != 0.0:
                    out = motion + suffix if motion == "heave" else motion + ("_rate" if suffix else "")
                    row += w * C[self.response.output_index(out)]
            rows.append(row)
        response = self.response.with_outputs(np.array(rows), [f"{name}_z", f"{name}_vz"])
        points = dict(self.deck_points)
        points[name] = (float(x), float(y))
        return dataclasses.replace(self, response=response, linear=self.sea_filter.series(response),
                                   deck_points=points)

    def encounter_frequency(self, omega: np.ndarray) -> np.ndarray:
        """Signed encounter frequency (rad/s) of wave frequencies omega (rad/s), same shape."""
        return encounter_frequency(omega, self.speed, self.heading)

    def motion_rao(self, omega: np.ndarray, outputs: Sequence[str]) -> np.ndarray:
        """Exact complex response per unit wave amplitude, shape (F, k), at WAVE frequencies omega (F,) rad/s.

        For wave elevation Re(a e^{i we t}) at G, output y is Re(a H e^{i we t}) with the
        signed encounter frequency we (computed inside; see :meth:`encounter_frequency`).
        Where we < 0 (the ship overtakes the waves) the same signal is Re(a conj(H)
        e^{i |we| t}). Same equations as the rational model but with k = w^2/g exact, the
        90-degree factors exact, the low-pass at the wave frequency and A, B at each
        encounter frequency. "wave_elevation" gives 1; velocities are i we times positions.
        """
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        if omega.ndim != 1 or not np.all(np.isfinite(omega)) or np.any(omega < 0):
            raise ValueError("omega must be a 1-D array of finite wave frequencies >= 0 rad/s")
        outputs = list(outputs)
        x, we = self._exact_motions(omega)
        iwe = 1j * we
        cols = {}
        for d, (pos, vel) in MOTION_NAMES.items():
            if d in self.dynamics.dofs:
                cols[pos] = x[:, d]
                cols[vel] = iwe * x[:, d]
        cols["wave_elevation"] = np.ones(omega.size, complex)
        for name, (px, py) in self.deck_points.items():
            z = x[:, HEAVE] - px * x[:, PITCH] + py * x[:, ROLL]
            cols[f"{name}_z"], cols[f"{name}_vz"] = z, iwe * z
        missing = [o for o in outputs if o not in cols]
        if missing:
            raise ValueError(f"unknown outputs {missing}; available: {sorted(cols)}")
        return np.stack([cols[o] for o in outputs], axis=1) if outputs else np.zeros((omega.size, 0), complex)

    def _exact_motions(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Exact motions (F, 6) per unit wave amplitude at G and signed encounter frequencies (F,).

        The one place motion_rao asks the hull model; other hull types (the semi-submersible)
        override it and inherit the deck-point and output logic.
        """
        return exact_response(self.dynamics, omega)

    def rational_rao(self, omega_e: np.ndarray, outputs: Sequence[str]) -> np.ndarray:
        """The rational response model's complex RAO at encounter frequencies omega_e (F,), shape (F, k)."""
        sel = self.response.select_outputs(list(outputs))
        return sel.frequency_response(np.atleast_1d(np.asarray(omega_e, float)))[:, :, 0]
