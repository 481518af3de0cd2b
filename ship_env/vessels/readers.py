"""Readers for the hydrodynamic data users have: the plain file, a Capytaine dataset, the MSS ``.mat`` vessel.

Each reader returns a :class:`~ship_env.vessels.database.HydroDatabase` in the project's
conventions (x forward, y to port, z up; heading 180 = head seas, 90 = beam seas from
starboard; time factor e^{+i w t}; reference point midships, centreline, calm waterline).
:func:`read_vessel` picks the reader from the file's suffix: ``.json``
(:func:`~ship_env.vessels.database.read_plain`), ``.nc`` (:func:`read_capytaine`),
``.mat`` (:func:`read_mss`).

The Capytaine dataset
---------------------
Capytaine (Apache-2.0) returns its results as an xarray Dataset
(``cpt.BEMSolver().fill_dataset``, ``cpt.assemble_dataset``); ``cpt.export_dataset("x.nc", ds)``
writes it as NetCDF, every complex variable split along a dimension ``complex`` = ["re", "im"]
(``cpt.io.xarray.separate_complex_values``; ``ds.to_netcdf`` after it is the same).
:func:`read_capytaine` reads either, with xarray (Capytaine's own dependency, so the
``bem`` extra) and the NetCDF engines it has (scipy for NetCDF-3, h5netcdf for NetCDF-4).
The conversion, as checked in Capytaine 3.0's source (``io/xarray.py``,
``bem/airy_waves.py``, ``bodies/hydrostatics.py``) and tested against
:func:`ship_env.vessels.bem.compute_database` on the same hull:

* Axes: Capytaine's x, y, z (z up, the free surface at z = 0) are taken as ours, so the
  mesh must have its bow toward +x (y is then to port). The reference point is the
  dataset's origin on the free surface, assumed to be midships on the centreline;
  ``reference_point=(x, y)`` says where midships is otherwise.
* DOFs: ``influenced_dof`` / ``radiating_dof`` named Surge, Sway, Heave, Roll, Pitch, Yaw
  (any case; a one-body Multibody's ``NAME__Heave`` too) are our 0..5; Capytaine's
  rotations are right-handed about x, y, z, as ours. All six are needed, others refused.
* Rotation centre: Capytaine's rotations, moments and matrices are about the coordinate
  ``rotation_center`` (the origin when absent); they are moved from there to the
  reference point with :meth:`~ship_env.vessels.database.HydroDatabase.referred_to`. The
  excitation's phase is relative to the elevation at the origin already (Capytaine's
  incident wave is e^{i k (x cos beta + y sin beta)} in absolute coordinates).
* Frequencies: the coordinate ``omega`` (or from ``freq``, ``period``, ``wavenumber`` or
  ``wavelength``, whichever the dataset is indexed by), sorted; the limits w = 0 and
  w = inf that Capytaine can hold are dropped (the file format has no place for them).
* Headings: ``wave_direction`` beta (rad) is the direction the waves travel to, as our
  heading: heading = degrees(beta) mod 360.
* Time: Capytaine's e^{-i w t} becomes our e^{+i w t} by conjugating the excitation
  (``excitation_force``, or ``Froude_Krylov_force`` + ``diffraction_force``, which are
  kept as the parts); A and B are real and unchanged.
* Mass and restoring: ``inertia_matrix`` and ``hydrostatic_stiffness`` about the
  rotation centre, as Capytaine writes them when the body has ``mass`` and
  ``center_of_mass`` (or had ``inertia_matrix`` and ``hydrostatic_stiffness`` set). When
  the dataset lacks them, pass ``mass``, ``cog`` and ``radii_of_gyration`` and/or
  ``hydrostatic_stiffness`` (in the dataset's own coordinates and about its rotation
  centre, as Capytaine's ``compute_hydrostatic_stiffness`` gives it).
* ``rho``, ``g`` and ``water_depth`` (inf: deep water) from their coordinates; zero
  speed only (``forward_speed`` 0): at speed Capytaine's A and B belong to an encounter
  frequency per heading, which the file format does not hold (make such data with
  :func:`ship_env.vessels.bem.compute_database`).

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

import dataclasses
import os
from pathlib import Path
from typing import Any

import numpy as np

from ship_env.checks import check_positive
from ship_env.extras import MissingExtraError
from ship_env.vessels.database import HydroDatabase, read_plain, rigid_body_inertia, wavenumber

__all__ = ["CAPYTAINE_DOFS", "read_capytaine", "read_mss", "read_vessel"]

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


def _finite(value: Any) -> Any:
    """``value`` with non-finite floats as text ('inf', 'nan'): the plain file is strict JSON."""
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return str(value) if isinstance(value, float) and not np.isfinite(value) else value


def _plain(value: Any) -> Any:
    """A MATLAB value as JSON-able Python (arrays to lists, numpy scalars to floats)."""
    a = np.asarray(value)
    if a.dtype.kind in "fiu":
        return a.tolist() if a.ndim else float(a)
    return str(value)


# ------------------------------------------------------------------------- Capytaine
#: Capytaine's rigid-body DOF names in our DOF order (surge, sway, heave, roll, pitch, yaw).
CAPYTAINE_DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
#: The coordinates a Capytaine dataset can be indexed by in frequency (``omega`` first).
_FREQUENCY_COORDS = ("omega", "freq", "period", "wavenumber", "wavelength")
_BEM_INSTALL = 'pip install ".[bem]"'
#: Which xarray engines read which NetCDF flavour, in order of preference.
_NETCDF_ENGINES = {"NetCDF-3": ("scipy", "netcdf4"), "NetCDF-4 (HDF5)": ("h5netcdf", "netcdf4")}


def _require_xarray() -> Any:
    """xarray, or MissingExtraError naming the bem extra."""
    try:
        import xarray  # noqa: PLC0415 (optional: Capytaine's dependency)
    except ImportError as error:
        raise MissingExtraError("reading a Capytaine dataset needs xarray, which comes with the bem extra "
                                f"(Capytaine): {_BEM_INSTALL}") from error
    return xarray


def _open_netcdf(xr: Any, path: Path) -> Any:
    """The dataset of a NetCDF file, loaded into memory (the file is closed)."""
    if not path.is_file():
        raise FileNotFoundError(f"Capytaine dataset {path}: no such file")
    with open(path, "rb") as handle:
        head = handle.read(8)
    if head.startswith(b"\x89HDF"):
        kind = "NetCDF-4 (HDF5)"
    elif head.startswith(b"CDF"):
        kind = "NetCDF-3"
    else:
        raise ValueError(f"{path}: not a NetCDF file (it starts with {head!r}); expected a Capytaine dataset "
                         "written by cpt.export_dataset(path, ds)")
    available = xr.backends.list_engines()
    engine = next((e for e in _NETCDF_ENGINES[kind] if e in available), None)
    if engine is None:
        raise MissingExtraError(f"{path} is a {kind} file; reading it needs the Python package "
                                f"{' or '.join(_NETCDF_ENGINES[kind])}: {_BEM_INSTALL}")
    try:
        with xr.open_dataset(path, engine=engine) as ds:
            return ds.load()
    except (OSError, ValueError, TypeError, KeyError) as error:
        raise ValueError(f"{path}: not a readable NetCDF file ({type(error).__name__}: {error})") from None


def _merge_complex(ds: Any, where: str) -> Any:
    """Variables split along ``complex`` = ["re", "im"] (Capytaine's NetCDF export) made complex again."""
    if "complex" not in ds.dims:
        return ds
    labels = [str(v) for v in ds["complex"].values] if "complex" in ds.coords else ["re", "im"]
    if labels != ["re", "im"]:
        raise ValueError(f"{where}: dimension 'complex' must hold ['re', 'im'] "
                         f"(as cpt.io.xarray.separate_complex_values writes it), got {labels}")
    merged = {}
    for var in ds.data_vars:
        da = ds[var]
        if "complex" in da.dims:
            merged[var] = da.isel(complex=0, drop=True) + 1j * da.isel(complex=1, drop=True)
    return ds.drop_vars([*merged, *(["complex"] if "complex" in ds.coords else [])]).assign(merged)


def _scalar(ds: Any, key: str, where: str, default: float | None = None) -> float:
    """A coordinate (or variable) that must hold one number: rho, g, water_depth, forward_speed."""
    if key not in ds.variables:
        if default is None:
            raise ValueError(f"{where}: no coordinate {key!r} (Capytaine writes it; expected one number)")
        return default
    values = np.asarray(ds[key].values, dtype=float).ravel()
    if values.size != 1:
        raise ValueError(f"{where}: {key!r} holds {values.size} values {values.tolist()}, expected one; "
                         f"select one first (ds.sel({key}=...)) and pass the dataset")
    return float(values[0])


def _table(ds: Any, var: str, dims: tuple[str, ...], where: str) -> Any:
    """Variable ``var`` with exactly ``dims`` (others of size 1 dropped), in that order."""
    da = ds[var]
    for dim in [d for d in da.dims if d not in dims]:
        if da.sizes[dim] != 1:
            raise ValueError(f"{where}: variable {var!r} has {da.sizes[dim]} values along {dim!r}; expected the "
                             f"dimensions {list(dims)} (select one: ds.sel({dim}=...))")
        da = da.isel({dim: 0}, drop=True)
    missing = [d for d in dims if d not in da.dims]
    if missing:
        raise ValueError(f"{where}: variable {var!r} has dimensions {list(da.dims)}, expected {list(dims)} "
                         f"(missing {missing})")
    return da.transpose(*dims)


def _dof_order(ds: Any, coord: str, where: str) -> list[int]:
    """Positions along ``coord`` of surge .. yaw (our order), from Capytaine's DOF names."""
    if coord not in ds.coords:
        raise ValueError(f"{where}: no coordinate {coord!r} (expected the DOF names {list(CAPYTAINE_DOFS)})")
    names = [str(n) for n in np.atleast_1d(ds[coord].values)]
    bases = [n.rsplit("__", 1)[-1].lower() for n in names]  # a one-body Multibody: 'hull__Heave'
    if len({n.rsplit("__", 1)[0] for n in names if "__" in n}) > 1:
        raise ValueError(f"{where}: {coord!r} holds the DOFs of more than one body ({names}); "
                         "a vessel is one rigid body")
    wanted = [d.lower() for d in CAPYTAINE_DOFS]
    missing = [d for d, low in zip(CAPYTAINE_DOFS, wanted) if low not in bases]
    extra = [n for n, low in zip(names, bases) if low not in wanted]
    if missing or extra or len(set(bases)) != len(bases):
        raise ValueError(f"{where}: {coord!r} must hold the six rigid-body DOFs {list(CAPYTAINE_DOFS)} once each, "
                         f"got {names}" + (f" (missing {missing})" if missing else "")
                         + (f" (not rigid-body DOFs: {extra})" if extra else ""))
    return [bases.index(low) for low in wanted]


def _frequency_axis(ds: Any, where: str, g: float, depth: float | None) -> tuple[Any, str, np.ndarray]:
    """(dataset, the frequency dimension's name, w in rad/s along it)."""
    dims = [c for c in _FREQUENCY_COORDS if c in ds.dims]
    if not dims:
        scalar = [c for c in _FREQUENCY_COORDS if c in ds.coords and ds[c].ndim == 0]
        if not scalar:
            raise ValueError(f"{where}: no frequency coordinate; expected a dimension 'omega' "
                             f"(or one of {list(_FREQUENCY_COORDS[1:])})")
        ds = ds.expand_dims(scalar[0])
        dims = [scalar[0]]
    if len(dims) > 1:
        raise ValueError(f"{where}: indexed by more than one frequency coordinate {dims}; expected one")
    dim = dims[0]
    if "omega" in ds.coords and ds["omega"].dims == (dim,):
        w = np.asarray(ds["omega"].values, dtype=float)
    else:
        x = np.asarray(ds[dim].values, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            if dim == "freq":
                w = 2 * np.pi * x
            elif dim == "period":
                w = 2 * np.pi / x
            else:
                k = x if dim == "wavenumber" else 2 * np.pi / x
                w = np.sqrt(g * k * (1.0 if depth is None else np.tanh(k * depth)))
    return ds, dim, w


def _capytaine_inertia(ds: Any, order: tuple[list[int], list[int]], rc: np.ndarray, where: str, mass: Any,
                       cog: Any, radii: Any) -> tuple[np.ndarray, str]:
    """The inertia matrix about the rotation centre: given (mass, cog, radii) or the dataset's."""
    given = {"mass": mass, "cog": cog, "radii_of_gyration": radii}
    if any(v is not None for v in given.values()):
        missing = [k for k, v in given.items() if v is None]
        if missing:
            raise ValueError(f"give mass, cog and radii_of_gyration together (missing {missing})")
        m = check_positive("mass", mass)
        c = np.asarray(cog, dtype=float)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise ValueError(f"cog must be (x, y, z), m in the dataset's coordinates, got {cog!r}")
        r = np.asarray(radii, dtype=float)
        if r.shape != (3,) or not np.all(np.isfinite(r)) or np.any(r <= 0):
            raise ValueError(f"radii_of_gyration must be three positive numbers (k44, k55, k66), m, got {radii!r}")
        return rigid_body_inertia(m, c - rc, r), "given (mass, cog, radii_of_gyration)"
    if "inertia_matrix" not in ds.variables:
        raise ValueError(f"{where}: no variable 'inertia_matrix'; give the Capytaine body a mass and "
                         "center_of_mass (or an inertia_matrix) before solving, or pass mass, cog and "
                         "radii_of_gyration to read_capytaine")
    M = np.asarray(_table(ds, "inertia_matrix", ("influenced_dof", "radiating_dof"), where).values, dtype=float)
    return M[np.ix_(*order)], "the dataset's inertia_matrix"


def read_capytaine(source: Any, *, reference_point: Any = (0.0, 0.0), mass: float | None = None,
                   cog: Any = None, radii_of_gyration: Any = None, hydrostatic_stiffness: Any = None,
                   main_dimensions: Any = None, name: str | None = None) -> HydroDatabase:
    """A Capytaine dataset (a NetCDF file or an xarray Dataset) as a HydroDatabase.

    The conversion (axes, DOF names, rotation centre, frequencies, headings, the time
    convention) is in this module's docstring, "The Capytaine dataset".

    Parameters
    ----------
    source
        a NetCDF file written by ``cpt.export_dataset(path, ds)`` (or by ``ds.to_netcdf``
        after ``cpt.io.xarray.separate_complex_values``), or the Dataset itself. Needed:
        ``added_mass``, ``radiation_damping`` and ``excitation_force`` (or
        ``Froude_Krylov_force`` and ``diffraction_force``), on the six rigid-body DOFs,
        a frequency and a ``wave_direction`` coordinate; ``inertia_matrix`` and
        ``hydrostatic_stiffness`` unless given below.
    reference_point
        (x, y), m: where midships on the centreline is in the dataset's coordinates
        (default the origin). The data are referred to it, on the free surface z = 0.
    mass, cog, radii_of_gyration
        the body's mass (kg), centre of gravity (x, y, z in the dataset's coordinates, m)
        and radii of gyration about G (k44, k55, k66, m): the inertia, when the dataset
        has no ``inertia_matrix`` (or to replace it). Give all three or none.
    hydrostatic_stiffness
        (6, 6), about the dataset's rotation centre, DOFs surge .. yaw: when the dataset
        has none (or to replace it).
    main_dimensions
        optional (length, beam, draft), m, stored in the metadata as ``main_dimensions``
        (a preset-style vessel needs them; the dataset holds only the draught).
    name
        label; default the dataset's body name, else the file's stem.

    Raises
    ------
    MissingExtraError
        Without xarray, or without a NetCDF engine for the file's flavour (the message
        names ``pip install ".[bem]"``).
    FileNotFoundError
        For a missing file.
    ValueError
        A variable or coordinate missing or of the wrong dimensions (named, with what was
        expected), DOFs other than the six rigid-body ones, forward speed, or data that
        :class:`~ship_env.vessels.database.HydroDatabase` refuses (named with the file).
    """
    xr = _require_xarray()
    if isinstance(source, xr.Dataset):
        ds, where, stem = source, "Capytaine dataset", None
    elif isinstance(source, (str, os.PathLike)):
        path = Path(source)
        ds, where, stem = _open_netcdf(xr, path), str(path), path.stem
    else:
        raise TypeError(f"source must be a NetCDF file path or an xarray.Dataset, got {type(source).__name__}")
    ds = _merge_complex(ds, where)
    point = np.asarray(reference_point, dtype=float)
    if point.shape != (2,) or not np.all(np.isfinite(point)):
        raise ValueError(f"reference_point must be (x, y), m in the dataset's coordinates, got {reference_point!r}")

    rho, g = _scalar(ds, "rho", where), _scalar(ds, "g", where)
    depth = _scalar(ds, "water_depth", where, default=np.inf)
    depth = None if np.isinf(depth) else depth
    speed = _scalar(ds, "forward_speed", where, default=0.0)
    if speed != 0.0:
        raise ValueError(f"{where}: forward_speed = {speed:g} m/s; read_capytaine reads zero-speed datasets only "
                         "(forward_speed 0): at speed A and B belong to an encounter frequency per heading; "
                         "use ship_env.vessels.bem.compute_database(speed=...)")
    for var in ("added_mass", "radiation_damping"):
        if var not in ds.data_vars:
            raise ValueError(f"{where}: no variable {var!r} (expected the radiation results, dimensions "
                             "omega, influenced_dof, radiating_dof)")
    parts = [v for v in ("Froude_Krylov_force", "diffraction_force") if v in ds.data_vars]
    if "excitation_force" not in ds.data_vars and len(parts) < 2:
        absent = [v for v in ("Froude_Krylov_force", "diffraction_force") if v not in parts]
        raise ValueError(f"{where}: no variable 'excitation_force', nor {' and '.join(absent)} to sum "
                         "(expected the diffraction results, dimensions omega, wave_direction, influenced_dof)")
    if "wave_direction" in ds.coords and ds["wave_direction"].ndim == 0:
        ds = ds.expand_dims("wave_direction")
    if "wave_direction" not in ds.dims:
        raise ValueError(f"{where}: no coordinate 'wave_direction' (rad) for the excitation")

    ds, fdim, w = _frequency_axis(ds, where, g, depth)
    keep = np.flatnonzero(np.isfinite(w) & (w > 0))
    dropped = sorted(float(x) for x in w[~(np.isfinite(w) & (w > 0))])
    if keep.size == 0:
        raise ValueError(f"{where}: no finite positive frequency (omega = {w.tolist()})")
    keep = keep[np.argsort(w[keep])]
    w = w[keep]
    beta = np.asarray(ds["wave_direction"].values, dtype=float)
    headings = np.mod(np.round(np.degrees(beta), 9), 360.0)
    hkeep = np.argsort(headings, kind="stable")
    if np.any(np.diff(headings[hkeep]) == 0):
        raise ValueError(f"{where}: wave_direction {beta.tolist()} rad repeats a heading (modulo 2 pi)")
    headings = headings[hkeep]
    infl, rad = _dof_order(ds, "influenced_dof", where), _dof_order(ds, "radiating_dof", where)

    def matrices(var: str) -> np.ndarray:
        table = np.asarray(_table(ds, var, (fdim, "influenced_dof", "radiating_dof"), where).values)
        if np.iscomplexobj(table):
            raise ValueError(f"{where}: variable {var!r} is complex, expected real numbers")
        return table[keep][:, infl][:, :, rad].astype(float)

    def forces(var: str) -> np.ndarray:
        table = np.asarray(_table(ds, var, (fdim, "wave_direction", "influenced_dof"), where).values)
        return np.conj(table[keep][:, hkeep][:, :, infl].astype(complex))   # e^{-i w t} -> e^{+i w t}

    A, B = matrices("added_mass"), matrices("radiation_damping")
    FK = forces("Froude_Krylov_force") if len(parts) == 2 else None
    DF = forces("diffraction_force") if len(parts) == 2 else None
    # With the parts, the excitation is their sum (Capytaine's excitation_force is that sum too).
    X = forces("excitation_force") if FK is None else FK + DF

    rc = np.zeros(3)
    if "rotation_center" in ds.variables:
        rc = np.asarray(ds["rotation_center"].values, dtype=float).ravel()
        if rc.shape != (3,) or not np.all(np.isfinite(rc)):
            raise ValueError(f"{where}: rotation_center must be (x, y, z), got {rc.tolist()}")
    M, inertia_from = _capytaine_inertia(ds, (infl, rad), rc, where, mass, cog, radii_of_gyration)
    if hydrostatic_stiffness is not None:
        C = np.asarray(hydrostatic_stiffness, dtype=float)
        if C.shape != (6, 6):
            raise ValueError(f"hydrostatic_stiffness must be a (6, 6) matrix, got shape {C.shape}")
    elif "hydrostatic_stiffness" in ds.variables:
        C = np.asarray(_table(ds, "hydrostatic_stiffness", ("influenced_dof", "radiating_dof"), where).values,
                       dtype=float)[np.ix_(infl, rad)]
    else:
        raise ValueError(f"{where}: no variable 'hydrostatic_stiffness'; set body.hydrostatic_stiffness = "
                         "body.compute_hydrostatic_stiffness() before solving, or pass hydrostatic_stiffness "
                         "(6, 6, about the rotation centre) to read_capytaine")
    m = float(M[0, 0])
    if not m > 0:
        raise ValueError(f"{where}: inertia_matrix[Surge, Surge] = {m:g}: the mass must be positive")
    S = M[3:6, 0:3] / m                                   # m S(G - rc): G from the matrix itself
    cog_rc = np.array([S[2, 1], S[0, 2], S[1, 0]])

    # Phase relative to the elevation at the rotation centre, then everything moved to the
    # reference point by referred_to (which turns the phase reference with it).
    k = wavenumber(w, g, depth)
    b = np.radians(headings)
    shift = np.exp(1j * np.outer(k, rc[0] * np.cos(b) + rc[1] * np.sin(b)))[:, :, None]
    at = lambda F: None if F is None else F * shift  # noqa: E731
    version = str(ds.attrs.get("capytaine_version", "?"))
    body = ds["body"].values if "body" in ds.variables else None
    body = str(body) if body is not None and np.ndim(body) == 0 else None
    target = np.array([point[0], point[1], 0.0])
    metadata: dict[str, Any] = {
        "capytaine": {key: _finite(_plain(value)) for key, value in ds.attrs.items()},
        "rotation_center": rc.tolist(),
        "reference_point_in_dataset": target.tolist(),
        "inertia_from": inertia_from,
    }
    for key in ("center_of_buoyancy", "center_of_mass", "draught", "disp_mass"):
        if key in ds.variables:
            metadata[key] = _finite(_plain(np.asarray(ds[key].values, dtype=float)))
    if dropped:  # 0 and inf (as text: the file is strict JSON)
        metadata["dropped_frequencies"] = [x if np.isfinite(x) else str(x) for x in dropped]
    if main_dimensions is not None:
        dims = np.asarray(main_dimensions, dtype=float)
        if dims.shape != (3,) or not np.all(np.isfinite(dims)) or np.any(dims <= 0):
            raise ValueError(f"main_dimensions must be (length, beam, draft), three positive numbers in m, "
                             f"got {main_dimensions!r}")
        metadata["main_dimensions"] = dict(zip(("length", "beam", "draft"), dims.tolist()))
    source_text = (f"Capytaine {version} dataset{f' {Path(where).name}' if stem else ''} (linear potential flow, "
                   f"{'deep water' if depth is None else f'depth {depth:g} m'}), read by "
                   f"ship_env.vessels.readers.read_capytaine: excitation conjugated to e^{{+i w t}}, "
                   f"referred from the rotation centre {rc.tolist()} to the reference point {target.tolist()}")
    common = dict(name=name or body or stem or "Capytaine dataset", source=source_text, rho=rho, g=g, mass=m,
                  cog=cog_rc, inertia=M, hydrostatic_stiffness=C, frequencies=w, headings_deg=headings,
                  added_mass=A, radiation_damping=B, water_depth=depth, metadata=metadata)
    try:
        db = HydroDatabase(excitation=at(X), froude_krylov=at(FK), diffraction=at(DF), **common)
        if not np.any(target != rc):
            return db
        if FK is None:
            return db.referred_to(target - rc)
        # The parts are moved one by one and summed after: a DOF in which they cancel at the
        # new point (yaw of a symmetric hull) would otherwise differ from their sum by round-off
        # far above HydroDatabase's check, which is relative to that DOF's own parts.
        fk, df = (HydroDatabase(excitation=at(F), **common).referred_to(target - rc) for F in (FK, DF))
        return dataclasses.replace(fk, excitation=fk.excitation + df.excitation,
                                   froude_krylov=fk.excitation, diffraction=df.excitation)
    except (TypeError, ValueError) as error:
        raise type(error)(f"{where}: {error}") from None


def read_vessel(path: str | os.PathLike, **options: Any) -> HydroDatabase:
    """Read any supported vessel file, by suffix: ``.json`` (the plain format), ``.nc``
    (a Capytaine dataset, :func:`read_capytaine`), ``.mat`` (MSS, :func:`read_mss`).

    ``options`` go to the reader (``read_capytaine``'s or ``read_mss``'s keywords).

    Raises
    ------
    ValueError
        For a suffix no reader knows (the message lists the known ones).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".json":
        return read_plain(path)
    if suffix == ".nc":
        return read_capytaine(path, **options)
    if suffix == ".mat":
        return read_mss(path, **options)
    raise ValueError(f"vessel file {str(path)!r}: unknown format {suffix or '(no suffix)'!r}; "
                     "valid: .json (plain format, docs/vessel-format.md), .nc (Capytaine dataset), "
                     ".mat (MSS vessel structure)")
