"""Readers for the hydrodynamic data users have: the MSS ``.mat`` vessel, and the plain file.

Each reader returns a :class:`~ship_env.vessels.database.HydroDatabase` in the project's
conventions (x forward, y to port, z up; heading 180 = head seas, 90 = beam seas from
starboard; time factor e^{+i w t}; reference point midships, centreline, calm waterline).
:func:`read_vessel` picks the reader from the file's suffix.

The MSS vessel structure
------------------------
The Marine Systems Simulator (T. I. Fossen, MIT licence) stores ShipX/VERES results as a
MATLAB struct ``vessel`` (``../shared/data/vessels/README.md`` lists its fields). Its
axes are x forward, y *starboard*, z *down*; so heave is positive down, pitch positive
bow *up* and yaw positive bow to starboard, while roll (starboard down) agrees with
ours. The conversion is ``T = diag(1, -1, -1, 1, -1, -1)`` on every force and motion
vector (``T A T`` on matrices). Its wave direction beta is measured from x towards
starboard (0 following seas, 90 deg waves travelling to starboard, i.e. from port):
our heading is ``(360 - beta) mod 360``. Checked on the S-175 data: at beta = 90 deg
the long-wave sway force leads the elevation by +90 deg in MSS's +y (starboard), the
direction the waves travel; heave's phase is 180 deg (z down); pitch/k -> 1 at
beta = 180 deg with the bow-up phase +90 deg of the wave slope. The MSS phases follow
``amp cos(w t + phase)``, the same e^{+i w t} convention as ours. Only the speed slots
that hold data are read; the reference point is MSS's CO (at Lpp/2 on the waterline),
``main.CG`` is measured from the keel (z) and from CO (x).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ship_env.vessels.database import HydroDatabase, read_plain, rigid_body_inertia

__all__ = ["read_mss", "read_vessel"]

#: MSS (x fwd, y starboard, z down; pitch bow up, yaw to starboard) -> ours, per DOF.
MSS_TO_OURS = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])

_MSS_FIELDS = ("main", "A", "B", "C", "freqs", "headings", "velocities", "forceRAO")
_MSS_MAIN = ("m", "rho", "g", "CG", "T", "k44", "k55", "k66")


def _mss_field(struct: Any, name: str, where: str) -> Any:
    if not hasattr(struct, name):
        raise ValueError(f"{where}: the MSS vessel structure has no field {name!r} "
                         f"(expected the fields {', '.join(_MSS_FIELDS)})")
    return getattr(struct, name)


def read_mss(path: str | os.PathLike, speed_index: int = 0, name: str | None = None) -> HydroDatabase:
    """The MSS ``vessel`` structure of a ``.mat`` file as a HydroDatabase.

    Parameters
    ----------
    path
        a MATLAB file with one struct ``vessel`` (e.g. MSS's ``s175.mat``).
    speed_index
        which of ``vessel.velocities`` to read (0: zero speed, the data the project's
        encounter-frequency treatment starts from).
    name
        label; default from the file name.

    Raises
    ------
    ValueError
        A missing field (named), arrays of the wrong shape, or a speed slot without data.
    """
    import scipy.io

    path = Path(path)
    where = str(path)
    try:
        data = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False)
    except (OSError, ValueError, NotImplementedError, scipy.io.matlab.MatReadError) as error:
        raise ValueError(f"{where}: not a readable MATLAB .mat file ({error})") from None
    if "vessel" not in data:
        raise ValueError(f"{where}: no struct named 'vessel' (found {sorted(k for k in data if not k.startswith('__'))})")
    vessel = data["vessel"]
    for field_name in _MSS_FIELDS:
        _mss_field(vessel, field_name, where)
    main = vessel.main
    for field_name in _MSS_MAIN:
        _mss_field(main, field_name, f"{where}: vessel.main")

    freqs = np.atleast_1d(np.asarray(vessel.freqs, dtype=float))
    beta = np.degrees(np.atleast_1d(np.asarray(vessel.headings, dtype=float)))
    speeds = np.atleast_1d(np.asarray(vessel.velocities, dtype=float))
    F, Hd = freqs.size, beta.size
    if not (isinstance(speed_index, int) and 0 <= speed_index < speeds.size):
        raise ValueError(f"speed_index = {speed_index!r} is outside the valid range [0, {speeds.size - 1}] "
                         f"(velocities {speeds.tolist()} m/s)")
    A = np.asarray(vessel.A, dtype=float)
    B = np.asarray(vessel.B, dtype=float)
    C = np.asarray(vessel.C, dtype=float)
    for label, M in (("A", A), ("B", B), ("C", C)):
        if M.ndim != 4 or M.shape[:3] != (6, 6, F) or M.shape[3] <= speed_index:
            raise ValueError(f"{where}: vessel.{label} has shape {M.shape}, expected (6, 6, {F}, speeds)")
    force = vessel.forceRAO
    amp, phase = _mss_field(force, "amp", f"{where}: vessel.forceRAO"), _mss_field(force, "phase", f"{where}: vessel.forceRAO")
    excitation = np.empty((F, Hd, 6), complex)
    for dof in range(6):
        a, p = np.asarray(amp[dof], dtype=float), np.asarray(phase[dof], dtype=float)
        if a.shape[:2] != (F, Hd) or a.shape != p.shape:
            raise ValueError(f"{where}: vessel.forceRAO.amp[{dof}] has shape {a.shape}, expected ({F}, {Hd}, speeds)")
        excitation[:, :, dof] = a[:, :, speed_index] * np.exp(1j * p[:, :, speed_index])
    if not np.any(excitation) or not np.any(A[:, :, :, speed_index]):
        raise ValueError(f"{where}: speed slot {speed_index} ({speeds[speed_index]:g} m/s) holds no data")

    T = MSS_TO_OURS
    added_mass = np.einsum("i,ijf,j->fij", T, A[:, :, :, speed_index], T)
    damping = np.einsum("i,ijf,j->fij", T, B[:, :, :, speed_index], T)
    stiffness = T[:, None] * C[:, :, 0, speed_index] * T[None, :]
    excitation = excitation * T
    headings = np.mod(np.round(360.0 - beta, 6), 360.0)  # the file stores radians: 10.000000000000057 deg
    order = np.argsort(headings)
    excitation = excitation[:, order]
    headings = headings[order]

    draft = float(main.T)
    cg_mss = np.asarray(main.CG, dtype=float)             # x from CO (fwd), y, z from the keel (up)
    cog = np.array([cg_mss[0], -cg_mss[1], cg_mss[2] - draft])
    mass = float(main.m)
    inertia = rigid_body_inertia(mass, cog, (float(main.k44), float(main.k55), float(main.k66)))
    particulars = {key: _plain(getattr(main, key)) for key in main._fieldnames if key != "name"}
    return HydroDatabase(
        name=name or path.stem,
        source=f"MSS vessel structure {path.name} (ShipX/VERES strip theory; Marine Systems Simulator, "
               f"T. I. Fossen, MIT licence), speed slot {speed_index} ({speeds[speed_index]:g} m/s)",
        rho=float(main.rho), g=float(main.g), mass=mass, cog=cog, inertia=inertia,
        hydrostatic_stiffness=stiffness, frequencies=freqs, headings_deg=headings,
        added_mass=added_mass, radiation_damping=damping, excitation=excitation,
        speed=float(speeds[speed_index]), metadata={"mss_main": particulars},
    )


def _plain(value: Any) -> Any:
    """A MATLAB value as JSON-able Python (arrays to lists, numpy scalars to floats)."""
    a = np.asarray(value)
    if a.dtype.kind in "fiu":
        return a.tolist() if a.ndim else float(a)
    return str(value)


def read_vessel(path: str | os.PathLike, **options: Any) -> HydroDatabase:
    """Read any supported vessel file, by suffix: ``.json`` (the plain format), ``.mat`` (MSS).

    Raises
    ------
    ValueError
        For a suffix no reader knows (the message lists the known ones).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".json":
        return read_plain(path)
    if suffix == ".mat":
        return read_mss(path, **options)
    raise ValueError(f"vessel file {str(path)!r}: unknown format {suffix or '(no suffix)'!r}; "
                     "valid: .json (plain format, docs/vessel-format.md), .mat (MSS vessel structure)")
