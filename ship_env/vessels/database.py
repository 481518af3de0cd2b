"""A vessel's hydrodynamic data, its plain JSON file, and the exact motion response.

A vessel is its hydrodynamic data on a frequency grid (DESIGN.md, "Vessels are data"):
mass and inertia, hydrostatic stiffness, frequency-dependent added mass A(w) and
radiation damping B(w), and the wave excitation per heading. :class:`HydroDatabase`
holds them, checks them on construction, writes and reads the plain file format of
``docs/vessel-format.md`` and solves the exact zero-speed response
(:meth:`HydroDatabase.motion_rao`). This module needs only numpy: the BEM generator that
makes such data lives in :mod:`ship_env.vessels.bem` and is optional.

Conventions (the file's, and everything here):

* SI units; frequencies w in rad/s; headings in degrees.
* Axes x forward, y to port, z up (right-handed). The **reference point** (origin) of
  all the data is at midships, on the centreline, in the calm waterline; ``cog`` gives
  the centre of gravity G in those axes. The project's motion models refer motions to
  G: :meth:`HydroDatabase.referred_to` moves every matrix and force to another point
  (``db.referred_to(db.cog)``), and ``motion_rao(point=...)`` gives a point's motion.
* Degrees of freedom, index 0..5: surge, sway, heave (up +), roll (right-handed about x:
  starboard down +), pitch (right-handed about y to port: bow down +), yaw (about z:
  bow to port +). Rotations in rad, moments in N m.
* Wave heading b in degrees relative to the ship: 180 = head seas, 90 = beam seas from
  starboard, 0 = following seas; the waves travel in the direction (cos b, sin b).
* Complex amplitudes use the time factor e^{+i w t}: a wave whose elevation at the
  reference point is Re(e^{i w t}) (unit amplitude) gives the force Re(F e^{i w t}) and
  the motion Re(X e^{i w t}). The elevation elsewhere is Re(e^{i (w t - k (x cos b + y sin b))}).
  So in long head seas pitch follows the wave slope: X5 -> -i k (a 90 deg lag).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from ship_env.files import write_atomic

__all__ = [
    "DOF_NAMES",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "MIRROR_SIGNS",
    "TIME_CONVENTION",
    "HydroDatabase",
    "packaged",
    "packaged_names",
    "point_motion",
    "read_plain",
    "rigid_body_inertia",
    "wavenumber",
]

DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
FORMAT_NAME = "ship-env-hydrodynamics"
FORMAT_VERSION = 1
TIME_CONVENTION = "exp(+i omega t)"
#: Port-starboard mirror (y -> -y) of a force or motion vector: sway, roll and yaw change sign.
#: For a symmetric vessel, excitation(360 - b) = MIRROR_SIGNS * excitation(b).
MIRROR_SIGNS = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])

_HEADING_TOL = 1e-6  # deg: a heading "is in the table" within this


def _skew(p: np.ndarray) -> np.ndarray:
    """The matrix S with S @ a = p x a."""
    x, y, z = p
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _transfer(p: np.ndarray) -> np.ndarray:
    """T (6, 6) with x_P = T x_O: the motion of point P (at p from O) from O's motion."""
    T = np.eye(6)
    T[0:3, 3:6] = -_skew(p)  # u_P = u_O + theta x p = u_O - p x theta
    return T


def rigid_body_inertia(mass: float, cog: Any, radii_of_gyration: Any) -> np.ndarray:
    """Rigid-body mass matrix (6, 6) about the reference point, kg and kg m^2.

    Parameters
    ----------
    mass
        kg.
    cog
        centre of gravity (x, y, z), m from the reference point.
    radii_of_gyration
        (k44, k55, k66), m, about axes through G parallel to x, y, z (no products of
        inertia about G).

    Returns
    -------
    numpy.ndarray
        ``[[m I, -m S(r)], [m S(r), I_G - m S(r)^2]]``, S(r) the cross-product matrix
        of r = cog: the inertia seen at the reference point, coupling translations and
        rotations when G is not there.
    """
    m = float(mass)
    r = np.asarray(cog, dtype=float).reshape(3)
    k = np.asarray(radii_of_gyration, dtype=float).reshape(3)
    S = _skew(r)
    M = np.zeros((6, 6))
    M[0:3, 0:3] = m * np.eye(3)
    M[0:3, 3:6] = -m * S
    M[3:6, 0:3] = m * S
    M[3:6, 3:6] = np.diag(m * k**2) - m * S @ S
    return M


def wavenumber(frequencies: Any, g: float, water_depth: float | None = None) -> np.ndarray:
    """Wave number k (rad/m) of frequencies w (rad/s): w^2 = g k tanh(k h); deep water when h is None."""
    w = np.asarray(frequencies, dtype=float)
    k = w**2 / g
    if water_depth is None:
        return k
    h = float(water_depth)
    for _ in range(50):  # Newton on f(k) = g k tanh(k h) - w^2, from the deep-water guess
        t = np.tanh(k * h)
        f = g * k * t - w**2
        df = g * t + g * k * h * (1.0 - t**2)
        k = k - f / df
    return k


def point_motion(rao: Any, point: Any) -> np.ndarray:
    """Six-DOF motion (..., 6) at ``point`` from the motion (..., 6) at the reference point.

    Translations become u + theta x p (the vertical one z - x pitch + y roll); rotations
    are the same everywhere. The phase reference does not change.
    """
    x = np.asarray(rao)
    p = np.asarray(point, dtype=float).reshape(3)
    return x @ _transfer(p).T


# ---------------------------------------------------------------------------- checks
def _text(name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, got {value!r} ({type(value).__name__})")
    return value


def _number(name: str, value: Any, *, positive: bool = False, allow_zero: bool = False) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} = {value!r} must be finite")
    if positive and not (x > 0 or (allow_zero and x == 0)):
        raise ValueError(f"{name} = {value!r} must be {'>= 0' if allow_zero else '> 0'}")
    return x


def _array(name: str, value: Any, shape: tuple[int | str, ...], *, complex_: bool = False,
           sizes: dict[str, int] | None = None) -> np.ndarray:
    """``value`` as a finite float (or complex) array of ``shape``; letters in shape are
    sizes fixed by ``sizes`` (F, Hd), so errors say e.g. "(F, Hd, 6) = (40, 13, 6)"."""
    if value is None:
        raise TypeError(f"{name} is required, expected an array of shape {shape}")
    kind = "complex" if complex_ else "real"
    try:
        raw = np.asarray(value)
        if not complex_ and np.iscomplexobj(raw):
            raise TypeError("it holds complex numbers")
        a = np.array(raw, dtype=complex if complex_ else float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be an array of {kind} numbers of shape {shape}: {exc}") from None
    sizes = sizes or {}
    expected = tuple(sizes.get(s) if isinstance(s, str) else s for s in shape)  # None: any size
    if a.ndim != len(shape) or any(e is not None and n != e for n, e in zip(a.shape, expected)):
        label = "(" + ", ".join(str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        if any(isinstance(s, str) for s in shape) and None not in expected:
            label += f" = {expected}"
        raise ValueError(f"{name} has shape {a.shape}, expected {label}")
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise ValueError(f"{name} must be finite, found {a[tuple(bad)]} at index {tuple(int(i) for i in bad)}")
    a.setflags(write=False)
    return a


def _increasing(name: str, a: np.ndarray) -> None:
    if a.size and np.any(np.diff(a) <= 0):
        i = int(np.argmax(np.diff(a) <= 0))
        raise ValueError(f"{name} must be strictly increasing, but {name}[{i}] = {a[i]:g} "
                         f"is followed by {name}[{i + 1}] = {a[i + 1]:g}")


def _close(a: np.ndarray, b: np.ndarray, scale: float, rtol: float) -> bool:
    return bool(np.all(np.abs(a - b) <= rtol * scale))


# ---------------------------------------------------------------------------- database
@dataclass(frozen=True, eq=False)
class HydroDatabase:
    """Hydrodynamic data of one vessel at one speed, in the project's conventions.

    Every array is about the reference point (midships, centreline, calm waterline)
    in axes x forward, y to port, z up; see the module docstring and
    ``docs/vessel-format.md`` for every unit and sign.

    Attributes
    ----------
    name
        label, e.g. ``"DD-963 (Wigley hull)"``.
    source
        free text: which code, mesh, settings and date made the data.
    rho, g
        water density (kg/m^3) and gravity (m/s^2) the data were computed with.
    mass
        kg.
    cog
        centre of gravity (x, y, z), m from the reference point, shape (3,).
    inertia
        rigid-body mass matrix (6, 6) **about the reference point** (kg, kg m, kg m^2):
        translational block ``mass * I``, coupling block ``-mass * S(cog)`` (S the
        cross-product matrix), see :func:`rigid_body_inertia`. Symmetric positive definite.
    hydrostatic_stiffness
        C (6, 6) about the reference point (N/m, N/rad, N m/rad), including the gravity
        terms of the mass at ``cog``. Need not be symmetric (C46, C56 when G is not above B).
    frequencies
        wave frequencies w (F,), rad/s, positive and strictly increasing. At forward
        speed, ``added_mass`` and ``radiation_damping`` are tabulated at encounter
        frequencies equal to these values, the excitation at wave frequencies.
    headings_deg
        wave headings (Hd,), degrees, strictly increasing, in [0, 360). A
        port-starboard symmetric vessel needs only 0..180 (see :meth:`excitation_for`).
    added_mass
        A(w) (F, 6, 6), kg, kg m, kg m^2.
    radiation_damping
        B(w) (F, 6, 6), N s/m, N s, N m s.
    excitation
        wave excitation force and moment (F, Hd, 6), complex, per metre of wave amplitude
        (N/m, N m/m), phase relative to the wave elevation at the reference point,
        time factor e^{+i w t}.
    froude_krylov, diffraction
        optional parts of ``excitation`` (incident-wave pressure and diffracted wave),
        same shape; when both are given their sum must equal ``excitation``.
    speed
        forward speed, m/s (0.0 for zero-speed data).
    water_depth
        m, or None for deep water.
    rao
        optional motion RAO (F, Hd, 6) at the reference point from the data's source
        (m/m for translations, rad/m for rotations), same phase convention.
    metadata
        optional JSON-able facts about the hull (main dimensions, hydrostatics, the
        radii of gyration used, ...): information, never needed to use the data.
    """

    name: str
    source: str
    rho: float
    g: float
    mass: float
    cog: np.ndarray
    inertia: np.ndarray
    hydrostatic_stiffness: np.ndarray
    frequencies: np.ndarray
    headings_deg: np.ndarray
    added_mass: np.ndarray
    radiation_damping: np.ndarray
    excitation: np.ndarray
    froude_krylov: np.ndarray | None = None
    diffraction: np.ndarray | None = None
    speed: float = 0.0
    water_depth: float | None = None
    rao: np.ndarray | None = None
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        put = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 (frozen dataclass)
        put("name", _text("name", self.name))
        put("source", _text("source", self.source))
        put("rho", _number("rho", self.rho, positive=True))
        put("g", _number("g", self.g, positive=True))
        put("mass", _number("mass", self.mass, positive=True))
        put("speed", _number("speed", self.speed, positive=True, allow_zero=True))
        if self.water_depth is not None:
            put("water_depth", _number("water_depth", self.water_depth, positive=True))
        put("cog", _array("cog", self.cog, (3,)))

        freqs = _array("frequencies", self.frequencies, ("F",))
        if freqs.size == 0:
            raise ValueError("frequencies must hold at least one frequency, got an empty array")
        if np.any(freqs <= 0):
            raise ValueError(f"frequencies must be > 0 rad/s, got {freqs[freqs <= 0][0]:g}")
        _increasing("frequencies", freqs)
        put("frequencies", freqs)
        heads = _array("headings_deg", self.headings_deg, ("Hd",))
        if heads.size == 0:
            raise ValueError("headings_deg must hold at least one heading, got an empty array")
        if np.any((heads < 0) | (heads >= 360)):
            raise ValueError(f"headings_deg must lie in [0, 360) degrees, got {heads[(heads < 0) | (heads >= 360)][0]:g}")
        _increasing("headings_deg", heads)
        put("headings_deg", heads)
        sizes = {"F": freqs.size, "Hd": heads.size}

        M = _array("inertia", self.inertia, (6, 6))
        scale = float(np.max(np.abs(M)))
        if not _close(M, M.T, scale, 1e-9):
            raise ValueError("inertia must be symmetric (a rigid-body mass matrix)")
        try:
            np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            raise ValueError("inertia must be positive definite (a rigid-body mass matrix)") from None
        if not _close(M[0:3, 0:3], self.mass * np.eye(3), self.mass, 1e-6):
            raise ValueError(f"inertia[0:3, 0:3] must be mass * identity with mass = {self.mass:g} kg, "
                             f"got diagonal {np.diag(M)[:3]}")
        lever = max(1.0, float(np.max(np.abs(self.cog))))
        if not _close(M[0:3, 3:6], -self.mass * _skew(self.cog), self.mass * lever, 1e-5):
            raise ValueError("inertia must be about the reference point: its block [0:3, 3:6] must be "
                             "-mass * S(cog) (S the cross-product matrix; see rigid_body_inertia), got "
                             f"{M[0:3, 3:6].tolist()} for cog = {self.cog.tolist()}")
        put("inertia", M)
        put("hydrostatic_stiffness", _array("hydrostatic_stiffness", self.hydrostatic_stiffness, (6, 6)))
        put("added_mass", _array("added_mass", self.added_mass, ("F", 6, 6), sizes=sizes))
        put("radiation_damping", _array("radiation_damping", self.radiation_damping, ("F", 6, 6), sizes=sizes))
        shape = ("F", "Hd", 6)
        put("excitation", _array("excitation", self.excitation, shape, complex_=True, sizes=sizes))
        for key in ("froude_krylov", "diffraction", "rao"):
            value = getattr(self, key)
            if value is not None:
                put(key, _array(key, value, shape, complex_=True, sizes=sizes))
        if self.froude_krylov is not None and self.diffraction is not None:
            total = self.froude_krylov + self.diffraction
            scale = np.maximum(np.max(np.abs(self.froude_krylov), axis=(0, 1)),
                               np.max(np.abs(self.diffraction), axis=(0, 1)))
            if np.any(np.abs(total - self.excitation) > 1e-5 * scale + 1e-300):
                raise ValueError("excitation must equal froude_krylov + diffraction (within 1e-5 of each "
                                 "DOF's largest part)")
        if not isinstance(self.metadata, Mapping):
            raise TypeError(f"metadata must be a mapping (JSON object), got {type(self.metadata).__name__}")
        put("metadata", dict(self.metadata))

    # ------------------------------------------------------------------ lookups
    def excitation_for(self, heading_deg: float) -> np.ndarray:
        """Excitation (F, 6) at one heading, from the table or its port-starboard mirror.

        Headings are taken modulo 360. A heading in the table is returned as it is; one
        that is not, but whose mirror 360 - b is, is mirrored: F(360 - b) =
        MIRROR_SIGNS * F(b) (sway, roll and yaw change sign), valid for a vessel symmetric
        about its centreline with G on it (``cog[1] == 0``). No interpolation across
        headings: the phase varies too fast with heading in short waves.

        Raises
        ------
        ValueError
            If neither the heading nor its mirror is tabulated, or mirroring is needed for
            a vessel whose G is off the centreline.
        """
        return self._per_heading("excitation", heading_deg)

    def _per_heading(self, key: str, heading_deg: float) -> np.ndarray:
        b = _number("heading_deg", heading_deg) % 360.0
        table = getattr(self, key)
        hit = np.flatnonzero(np.abs(self.headings_deg - b) < _HEADING_TOL)
        if hit.size:
            return np.array(table[:, hit[0], :])
        mirror = (360.0 - b) % 360.0
        hit = np.flatnonzero(np.abs(self.headings_deg - mirror) < _HEADING_TOL)
        if hit.size:
            if self.cog[1] != 0.0:
                raise ValueError(f"heading {b:g} deg is not tabulated and the port-starboard mirror needs "
                                 f"G on the centreline (cog[1] = {self.cog[1]:g} m)")
            return np.array(table[:, hit[0], :]) * MIRROR_SIGNS
        raise ValueError(f"heading {heading_deg!r} deg is not in the table (nor its mirror {mirror:g}); "
                         f"tabulated headings_deg: {self.headings_deg.tolist()}")

    # --------------------------------------------------------------- transforms
    def referred_to(self, point: Any) -> HydroDatabase:
        """The same data with the reference point moved to ``point`` (m, current axes).

        Motions transform as x_P = T x_O (u_P = u_O + theta x p), forces as F_P = T^{-T} F_O
        (moments about P), matrices as K_P = T^{-T} K_O T^{-1}; the phase reference moves
        with the point (excitation per unit elevation at P: factor e^{+i k p.d}, d the
        wave direction). ``db.referred_to(db.cog)`` gives the data about G.
        """
        p = _array("point", point, (3,))
        T = _transfer(p)
        Ti = np.linalg.inv(T)
        mat = lambda K: Ti.T @ K @ Ti  # noqa: E731
        k = wavenumber(self.frequencies, self.g, self.water_depth)
        b = np.radians(self.headings_deg)
        phase = np.exp(1j * np.outer(k, p[0] * np.cos(b) + p[1] * np.sin(b)))[:, :, None]  # (F, Hd, 1)
        force = lambda F: None if F is None else (F @ Ti) * phase  # noqa: E731  (Ti.T @ F per row)
        moved = {f.name: getattr(self, f.name) for f in fields(self)}
        moved.update(
            cog=self.cog - p,
            inertia=mat(self.inertia),
            hydrostatic_stiffness=mat(self.hydrostatic_stiffness),
            added_mass=mat(self.added_mass),
            radiation_damping=mat(self.radiation_damping),
            excitation=force(self.excitation),
            froude_krylov=force(self.froude_krylov),
            diffraction=force(self.diffraction),
            rao=None if self.rao is None else (self.rao @ T.T) * phase,
        )
        return HydroDatabase(**moved)

    # ------------------------------------------------------------ natural modes
    def natural_frequency(self, dof: int | str) -> float:
        """Uncoupled natural frequency (rad/s) of heave, roll or pitch about G.

        Solves w = sqrt(C_ii / (M_ii + A_ii(w))) with A interpolated on the grid (held at
        its end values outside), the matrices referred to G. Raises ValueError for a DOF
        without restoring (surge, sway, yaw) or if C_ii <= 0 (unstable).
        """
        i = self._dof(dof)
        at_g = self.referred_to(self.cog)
        C = at_g.hydrostatic_stiffness[i, i]
        if C <= 0:
            raise ValueError(f"{DOF_NAMES[i]} has no positive restoring (C{i + 1}{i + 1} = {C:g}): "
                             "no natural frequency")
        M = at_g.inertia[i, i]
        A = at_g.added_mass[:, i, i]
        w = math.sqrt(C / M)
        for _ in range(200):
            w_new = math.sqrt(C / (M + float(np.interp(w, self.frequencies, A))))
            if abs(w_new - w) < 1e-10:
                break
            w = 0.5 * (w + w_new)
        return w_new

    def roll_critical_damping(self) -> float:
        """Critical roll damping 2 sqrt(C44 (I44 + A44(w_roll))) about G, N m s/rad."""
        w = self.natural_frequency("roll")
        at_g = self.referred_to(self.cog)
        A = float(np.interp(w, self.frequencies, at_g.added_mass[:, 3, 3]))
        return 2.0 * math.sqrt(at_g.hydrostatic_stiffness[3, 3] * (at_g.inertia[3, 3] + A))

    @staticmethod
    def _dof(dof: int | str) -> int:
        if isinstance(dof, str):
            if dof not in DOF_NAMES:
                raise ValueError(f"dof = {dof!r} is not valid; choose one of {list(DOF_NAMES)}")
            return DOF_NAMES.index(dof)
        if isinstance(dof, (bool, np.bool_)) or not isinstance(dof, (int, np.integer)) or not 0 <= dof < 6:
            raise ValueError(f"dof = {dof!r} must be a DOF name or an index 0..5")
        return int(dof)

    # ------------------------------------------------------------------ response
    def motion_rao(self, heading_deg: float, *, roll_damping: float = 0.0,
                   extra_damping: Any = None, point: Any = None) -> np.ndarray:
        """Exact motion RAO (F, 6), complex, at the data's wave frequencies.

        Solves (-w^2 (M + A(w)) + i w (B(w) + B_extra) + C) x = F(w, heading) at each
        frequency, about the reference point (time factor e^{+i w t}, per metre of wave
        amplitude, phase relative to the elevation at the reference point).

        At forward speed (``speed`` > 0) the same equations are solved at the encounter
        frequency w_e = w - k U cos(heading), with A and B interpolated at w_e (linearly;
        held at the table's end values outside it) and the excitation of wave frequency w:
        the response in axes moving with the ship, time factor e^{+i w_e t}.

        Parameters
        ----------
        heading_deg
            wave heading, degrees (tabulated, or the mirror of a tabulated one).
        roll_damping
            extra linear roll damping as a fraction of critical
            (:meth:`roll_critical_damping`, about G): potential flow has almost no roll
            damping, real ships have viscous and bilge-keel damping (the DD-963 studies
            use 0.075). Added as a pure roll moment, the same about any point.
        extra_damping
            optional further damping matrix (6, 6) about the reference point, added to B.
        point
            optional (x, y, z) from the reference point: the RAO of that point's motion
            (translations u + theta x p), e.g. ``db.cog``; default the reference point.

        Raises
        ------
        ValueError
            For an untabulated heading, a negative ``roll_damping``, or (at speed) a
            frequency whose encounter frequency is not positive (following seas at or
            past the speed of the waves).
        """
        zeta = _number("roll_damping", roll_damping, positive=True, allow_zero=True)
        F = self.excitation_for(heading_deg)
        w = self.frequencies
        if self.speed == 0.0:
            we, A, B = w, self.added_mass, self.radiation_damping.copy()
        else:
            k = wavenumber(w, self.g, self.water_depth)
            we = w - k * self.speed * math.cos(math.radians(float(heading_deg)))
            if np.any(we <= 0):
                bad = w[we <= 0][0]
                raise ValueError(f"at speed {self.speed:g} m/s and heading {heading_deg:g} deg the encounter "
                                 f"frequency is not positive from w = {bad:g} rad/s (waves overtaken or "
                                 "riding with the ship): not supported")
            A, B = self._at_encounter(self.added_mass, we), self._at_encounter(self.radiation_damping, we)
        if extra_damping is not None:
            B = B + _array("extra_damping", extra_damping, (6, 6))
        if zeta:
            B[:, 3, 3] += zeta * self.roll_critical_damping()
        s = we[:, None, None]
        Z = -s**2 * (self.inertia + A) + 1j * s * B + self.hydrostatic_stiffness
        x = np.linalg.solve(Z, F[:, :, None])[:, :, 0]
        return x if point is None else point_motion(x, point)

    def _at_encounter(self, table: np.ndarray, we: np.ndarray) -> np.ndarray:
        """``table`` (F, 6, 6) interpolated linearly at frequencies ``we``, held at the ends."""
        f = self.frequencies
        if f.size == 1:
            return np.repeat(table, we.size, axis=0)
        x = np.clip(we, f[0], f[-1])
        i = np.clip(np.searchsorted(f, x, side="right") - 1, 0, f.size - 2)
        t = ((x - f[i]) / (f[i + 1] - f[i]))[:, None, None]
        return (1.0 - t) * table[i] + t * table[i + 1]

    # ------------------------------------------------------------------- the file
    def to_dict(self, significant_digits: int | None = None) -> dict[str, Any]:
        """The plain-format JSON object (docs/vessel-format.md); numbers rounded to
        ``significant_digits`` when given, else exact (Python's shortest round-trip form)."""
        if significant_digits is not None and not (isinstance(significant_digits, int) and significant_digits >= 1):
            raise ValueError(f"significant_digits must be a positive int or None, got {significant_digits!r}")
        fmt = (lambda v: float(v)) if significant_digits is None else (  # noqa: E731
            lambda v: float(f"{v:.{significant_digits}g}"))
        real = lambda a: np.vectorize(fmt, otypes=[float])(np.asarray(a, float)).tolist()  # noqa: E731
        cplx = lambda a: {"re": real(a.real), "im": real(a.imag)}  # noqa: E731
        out: dict[str, Any] = {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "name": self.name,
            "source": self.source,
            "units": "SI: kg, m, s, N, rad; frequencies rad/s; headings degrees",
            "axes": "x forward, y to port, z up; origin midships, centreline, calm waterline",
            "dofs": list(DOF_NAMES),
            "time_convention": TIME_CONVENTION,
            "rho": self.rho,
            "g": self.g,
            "water_depth": self.water_depth,
            "speed": self.speed,
            "mass": fmt(self.mass),
            "cog": real(self.cog),
            "inertia": real(self.inertia),
            "hydrostatic_stiffness": real(self.hydrostatic_stiffness),
            "frequencies": real(self.frequencies),
            "headings_deg": real(self.headings_deg),
            "added_mass": real(self.added_mass),
            "radiation_damping": real(self.radiation_damping),
            "excitation": cplx(self.excitation),
        }
        for key in ("froude_krylov", "diffraction", "rao"):
            value = getattr(self, key)
            if value is not None:
                out[key] = cplx(value)
        out["metadata"] = self.metadata
        return out

    def write_json(self, path: str | os.PathLike, *, significant_digits: int | None = None) -> Path:
        """Write the plain JSON file atomically (:func:`ship_env.files.write_atomic`: a temp
        file in the same folder, then os.replace), numbers rounded to ``significant_digits``
        when given; returns the path."""
        path = Path(path)
        text = json.dumps(self.to_dict(significant_digits), separators=(",", ":"), allow_nan=False)
        write_atomic(path, (text + "\n").encode("utf-8"))
        return path

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, where: str = "data") -> HydroDatabase:
        """A database from the plain-format JSON object; errors name the key and ``where``."""
        if not isinstance(data, Mapping):
            raise TypeError(f"{where}: expected a JSON object, got {type(data).__name__}")
        fmt = data.get("format")
        if fmt != FORMAT_NAME:
            raise ValueError(f"{where}: key 'format' must be {FORMAT_NAME!r}, got {fmt!r}")
        if data.get("version") != FORMAT_VERSION:
            raise ValueError(f"{where}: key 'version' must be {FORMAT_VERSION}, got {data.get('version')!r}")
        if data.get("time_convention") != TIME_CONVENTION:
            raise ValueError(f"{where}: key 'time_convention' must be {TIME_CONVENTION!r} (conjugate "
                             f"exp(-i omega t) data first), got {data.get('time_convention')!r}")
        required = ("name", "source", "rho", "g", "mass", "cog", "inertia", "hydrostatic_stiffness",
                    "frequencies", "headings_deg", "added_mass", "radiation_damping", "excitation")
        for key in required:
            if key not in data:
                raise ValueError(f"{where}: missing key {key!r} (docs/vessel-format.md lists every key)")

        def cplx(key: str) -> np.ndarray | None:
            v = data.get(key)
            if v is None:
                return None
            if not isinstance(v, Mapping) or "re" not in v or "im" not in v:
                raise ValueError(f"{where}: key {key!r} must be an object {{\"re\": [...], \"im\": [...]}}")
            try:
                re, im = np.array(v["re"], dtype=float), np.array(v["im"], dtype=float)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{where}: key {key!r}: {exc}") from None
            if re.shape != im.shape:
                raise ValueError(f"{where}: key {key!r}: 're' has shape {re.shape}, 'im' {im.shape}")
            return re + 1j * im

        def real(key: str) -> Any:
            v = data[key]
            try:
                return np.array(v, dtype=float)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{where}: key {key!r} must be an array of numbers: {exc}") from None

        kwargs: dict[str, Any] = {k: data[k] for k in ("name", "source", "rho", "g", "mass")}
        for key in ("cog", "inertia", "hydrostatic_stiffness", "frequencies", "headings_deg",
                    "added_mass", "radiation_damping"):
            kwargs[key] = real(key)
        for key in ("excitation", "froude_krylov", "diffraction", "rao"):
            kwargs[key] = cplx(key)
        kwargs["speed"] = data.get("speed", 0.0)
        kwargs["water_depth"] = data.get("water_depth")
        kwargs["metadata"] = data.get("metadata") or {}
        try:
            return cls(**kwargs)
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{where}: {exc}") from None

    @classmethod
    def read_json(cls, path: str | os.PathLike) -> HydroDatabase:
        """Read a plain JSON file (docs/vessel-format.md); errors name the file and the key."""
        path = Path(path)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}: not valid JSON: {exc}") from None
        return cls.from_dict(data, where=str(path))


def read_plain(path: str | os.PathLike) -> HydroDatabase:
    """Read a vessel's plain JSON file: :meth:`HydroDatabase.read_json`."""
    return HydroDatabase.read_json(path)


def _data_dir() -> Path:
    return Path(__file__).resolve().parent / "data"


def packaged_names() -> list[str]:
    """Names of the databases shipped in ``ship_env/vessels/data`` (file stems)."""
    return sorted(p.stem for p in _data_dir().glob("*.json"))


def packaged(name: str = "dd963_wigley") -> HydroDatabase:
    """A database shipped with the package, by name: ``packaged("dd963_wigley")`` is the
    DD-963's zero-speed Wigley-hull data made by scripts/make_dd963_database.py."""
    names = packaged_names()
    if not isinstance(name, str) or name not in names:
        raise ValueError(f"no packaged vessel database {name!r}; choose one of {names}")
    return HydroDatabase.read_json(_data_dir() / f"{name}.json")
