"""Optional: hydrodynamic databases from a boundary-element (BEM) computation with Capytaine.

Capytaine (Apache-2.0; a rewrite of Nemoh) solves the linear potential-flow radiation
and diffraction problems of a hull mesh. It is needed only to *make* databases; reading
and using them needs only :mod:`ship_env.vessels.database`. Install it with
``pip install .[bem]``; every function here imports it on call and says so if it is
missing.

Hulls (:class:`Hull`): :func:`wigley_hull` (y = B/2 (1 - |2x/L|^p)(1 - (z/T)^2); p = 2 is
the classic Wigley form, Cb = 4/9, and ``block_coefficient`` picks p for another Cb),
:func:`box_barge`, and :func:`mesh_hull` for any mesh file Capytaine reads (or a
Capytaine mesh). :func:`compute_database` solves 6 radiation problems per frequency and
one diffraction problem per frequency and heading and returns a
:class:`~ship_env.vessels.database.HydroDatabase`; :func:`mesh_convergence` compares two
resolutions.

Conventions, as checked in Capytaine 3.0's source (``bem/airy_waves.py``,
``bem/problems_and_results.py``, ``bodies/bodies.py``, ``io/wamit.py``):

* Capytaine's axes are x, y, z up with rotation DOFs right-handed about x, y, z through
  a rotation centre; with the bow at +x and the rotation centre at our reference point
  (midships, centreline, waterline) they are ours: roll starboard down +, pitch bow
  down +. Its A_ij, B_ij are the force on ``influenced_dof`` i from motion of
  ``radiating_dof`` j, as ours.
* ``wave_direction`` beta (rad) is the direction the waves travel to: the incident
  elevation is e^{i k (x cos beta + y sin beta)}, so beta = radians(heading) in our
  convention (180 deg: waves travel toward -x, head seas).
* Capytaine's time factor is e^{-i w t} (pressure = i w rho phi; its WAMIT export
  conjugates forces for WAMIT's e^{+i w t}); ours is e^{+i w t}, so excitation forces are
  conjugated on import. A and B are real and need no change. The long-wave limits
  (heave force -> rho g Awp in phase, head-sea pitch moment -> -i rho g I_L k) are
  checked in tests/test_vessel_database.py and scripts/make_dd963_database.py.
* Forward speed (Capytaine's ``forward_speed``): the zero-speed free-surface Green
  function at the *encounter* frequency w_e = w - k U cos beta, the radiation boundary
  condition with the uniform-flow m-terms (-U d(dof)/dx . n), the pressure
  i w_e rho phi + rho U d(phi)/dx, and the incident wave (Froude-Krylov and the diffraction
  boundary condition) at the wave frequency. It is a simplified forward-speed method,
  not a forward-speed Green function; see scripts/make_dd963_database.py.
"""

from __future__ import annotations

import datetime as _dt
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ship_env.vessels.database import DOF_NAMES, HydroDatabase, rigid_body_inertia

__all__ = [
    "Hull",
    "box_barge",
    "compare_databases",
    "compute_database",
    "mesh_convergence",
    "mesh_hull",
    "require_capytaine",
    "wigley_hull",
]

_CPT_DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")


def require_capytaine() -> Any:
    """Import and return capytaine, or raise ImportError saying how to install it."""
    try:
        import capytaine  # noqa: PLC0415 (optional dependency, imported on call)
    except ImportError as exc:
        raise ImportError(
            "ship_env.vessels.bem needs Capytaine, the BEM solver: pip install .[bem] "
            "(or pip install 'capytaine>=3.0'); reading databases does not need it") from exc
    major = int(str(capytaine.__version__).split(".")[0])
    if major < 3:
        raise ImportError(f"ship_env.vessels.bem needs capytaine >= 3.0, found {capytaine.__version__}: "
                          "pip install .[bem]")
    return capytaine


@dataclass(frozen=True, eq=False)
class Hull:
    """A hull below the calm waterline, ready for Capytaine.

    Attributes
    ----------
    name
        short label.
    description
        what the mesh is (shape, panels), copied into the database's ``source``.
    length, beam, draft
        main dimensions, m (for a mesh file: its bounding box below the waterline).
    mesh
        the Capytaine mesh, x forward, y to port, z up, origin midships on the
        centreline in the waterline; symmetric meshes (ReflectionSymmetricMesh) where the
        shape allows, which Capytaine solves faster.
    info
        facts for the database's metadata (shape parameters, panel counts).
    """

    name: str
    description: str
    length: float
    beam: float
    draft: float
    mesh: Any
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def nb_faces(self) -> int:
        """Number of panels of the whole hull."""
        return int(self.mesh.nb_faces)


def _positive(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(float(value)) or float(value) <= 0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return float(value)


def _count(name: str, value: Any, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _quarter_to_full(cpt: Any, vertices: np.ndarray, faces: np.ndarray, name: str) -> Any:
    """A mesh of the quarter x >= 0, y >= 0 mirrored about x = 0 and y = 0.

    auto_check is off: Capytaine flags every quadrilateral of a curved hull as
    "non-coplanar" (tolerance 1e-8 m); the panels are flat to well under 1 mm here.
    """
    quarter = cpt.Mesh(vertices, faces, auto_check=False, name=f"{name} quarter")
    half = cpt.ReflectionSymmetricMesh(quarter, plane="yOz")
    return cpt.ReflectionSymmetricMesh(half, plane="xOz", name=name)


def _grid_faces(n_i: int, n_j: int, offset: int = 0, flip: bool = False) -> list[list[int]]:
    idx = lambda i, j: offset + i * (n_j + 1) + j  # noqa: E731
    out = []
    for i in range(n_i):
        for j in range(n_j):
            f = [idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)]
            out.append(f[::-1] if flip else f)
    return out


def wigley_hull(length: float, beam: float, draft: float, *, panels_length: int = 40,
                panels_depth: int = 10, block_coefficient: float | None = None,
                name: str = "Wigley hull") -> Hull:
    """A Wigley-type hull y = B/2 (1 - |2x/L|^p) (1 - (z/T)^2), -T <= z <= 0.

    p = 2 (the default) is the classic Wigley hull: block coefficient Cb = 4/9 = 0.444,
    waterplane coefficient 2/3, KB = 5T/8, BM_T = (3/35) B^2/T. Given ``block_coefficient``,
    p is chosen so that Cb = (2/3) p/(p + 1) (fuller ends for larger p; Cb < 2/3).

    The panels are flat-ish quadrilaterals on the curved surface. Capytaine mirrors a
    panel by reversing its vertex order, which splits a warped quadrilateral along the
    other diagonal, so the mirrored halves differ by the warp (O(h^2)): on the DD-963's
    60 x 14 mesh, head-sea sway, roll and yaw excitation are 1e-6-2e-4 of surge and pitch
    instead of 0, and C45 is 2e-4 of sqrt(C44 C55).

    Parameters
    ----------
    length, beam, draft
        L, B, T, m.
    panels_length
        panels along the half length (the whole hull has 4 panels_length panels_depth).
    panels_depth
        panels from waterline to keel on each side.
    block_coefficient
        optional Cb in (0, 2/3); default the classic Wigley (p = 2).
    """
    cpt = require_capytaine()
    L, B, T = _positive("length", length), _positive("beam", beam), _positive("draft", draft)
    nx, nz = _count("panels_length", panels_length, 2), _count("panels_depth", panels_depth, 2)
    if block_coefficient is None:
        p = 2.0
    else:
        cb = _positive("block_coefficient", block_coefficient)
        if not cb < 2.0 / 3.0:
            raise ValueError(f"block_coefficient must be below 2/3 for this hull form, got {cb!r}")
        r = 1.5 * cb  # p / (p + 1)
        p = r / (1.0 - r)
    xi = np.linspace(0.0, 1.0, nx + 1)
    # Panels finer toward the keel and the waterline's ends, where the shape curves most.
    zeta = -np.sin(0.5 * np.pi * np.linspace(0.0, 1.0, nz + 1))
    X, Z = np.meshgrid(xi, zeta, indexing="ij")
    Y = 0.5 * B * (1.0 - X**p) * (1.0 - Z**2)
    vertices = np.column_stack([0.5 * L * X.ravel(), Y.ravel(), T * Z.ravel()])
    mesh = _quarter_to_full(cpt, vertices, np.array(_grid_faces(nx, nz)), name)
    cb = (2.0 / 3.0) * p / (p + 1.0)
    desc = (f"{name}: Wigley form y = B/2 (1 - |2x/L|^{p:.4g})(1 - (z/T)^2), L {L:g} m, B {B:g} m, "
            f"T {T:g} m, Cb {cb:.4f}; {mesh.nb_faces} panels ({nx} x {nz} per quarter, "
            "port-starboard and fore-aft symmetry)")
    return Hull(name, desc, L, B, T, mesh,
                {"kind": "wigley", "waterline_exponent": p, "block_coefficient": cb,
                 "panels_length": nx, "panels_depth": nz, "panels": int(mesh.nb_faces)})


def box_barge(length: float, beam: float, draft: float, *, panel_size: float | None = None,
              name: str = "box barge") -> Hull:
    """A rectangular barge L x B x T below the waterline (bottom, sides and ends).

    ``panel_size`` (m) is the target panel edge; default min(B, T)/4.
    """
    cpt = require_capytaine()
    L, B, T = _positive("length", length), _positive("beam", beam), _positive("draft", draft)
    h = min(B, T) / 4.0 if panel_size is None else _positive("panel_size", panel_size)
    nx, ny, nz = (max(1, math.ceil(s / h)) for s in (L / 2, B / 2, T))
    xs, ys, zs = np.linspace(0, L / 2, nx + 1), np.linspace(0, B / 2, ny + 1), np.linspace(-T, 0, nz + 1)
    verts, faces = [], []

    def patch(P: np.ndarray, n_i: int, n_j: int, outward: np.ndarray) -> None:
        offset = sum(len(v) for v in verts)
        f = _grid_faces(n_i, n_j, offset)
        a, b, c = P.reshape(-1, 3)[[f[0][0] - offset, f[0][1] - offset, f[0][3] - offset]]
        flip = np.dot(np.cross(b - a, c - a), outward) < 0
        verts.append(P.reshape(-1, 3))
        faces.extend(_grid_faces(n_i, n_j, offset, flip=flip))

    Xb, Yb = np.meshgrid(xs, ys, indexing="ij")
    patch(np.stack([Xb, Yb, np.full_like(Xb, -T)], -1), nx, ny, np.array([0, 0, -1.0]))
    Xs, Zs = np.meshgrid(xs, zs, indexing="ij")
    patch(np.stack([Xs, np.full_like(Xs, B / 2), Zs], -1), nx, nz, np.array([0, 1.0, 0]))
    Ye, Ze = np.meshgrid(ys, zs, indexing="ij")
    patch(np.stack([np.full_like(Ye, L / 2), Ye, Ze], -1), ny, nz, np.array([1.0, 0, 0]))
    mesh = _quarter_to_full(cpt, np.vstack(verts), np.array(faces), name)
    desc = (f"{name}: box L {L:g} m, B {B:g} m, T {T:g} m; {mesh.nb_faces} panels "
            f"(edge about {h:.3g} m, port-starboard and fore-aft symmetry)")
    return Hull(name, desc, L, B, T, mesh,
                {"kind": "box", "panel_size": h, "panels": int(mesh.nb_faces)})


def mesh_hull(mesh: Any, *, name: str | None = None, file_format: str | None = None) -> Hull:
    """A hull from a mesh file Capytaine reads (GDF, DAT, MAR, STL, MSH, ... by extension
    or ``file_format``) or from a Capytaine mesh; clipped to its part below z = 0.

    The mesh must already be in the project's axes (x forward, y to port, z up, origin
    midships on the centreline in the waterline); no symmetry is assumed.
    """
    cpt = require_capytaine()
    if isinstance(mesh, (str, Path)):
        path = Path(mesh)
        if not path.exists():
            raise FileNotFoundError(f"mesh file {path} does not exist")
        loaded = cpt.load_mesh(str(path), file_format=file_format)
        label = name or path.stem
        where = f"mesh file {path.name}"
    else:
        loaded = mesh
        label = name or getattr(mesh, "name", None) or "mesh"
        where = "mesh"
    immersed = loaded.immersed_part()
    if immersed.nb_faces == 0:
        raise ValueError(f"{where} has no panels below the waterline z = 0")
    v = np.asarray(immersed.vertices)
    L, B, T = float(np.ptp(v[:, 0])), float(np.ptp(v[:, 1])), float(-v[:, 2].min())
    desc = f"{label}: {where}, {immersed.nb_faces} panels below the waterline, bounding box L {L:.4g} m, B {B:.4g} m, T {T:.4g} m"
    return Hull(label, desc, L, B, T, immersed, {"kind": "mesh", "panels": int(immersed.nb_faces)})


# ------------------------------------------------------------------------- the solve
def _body(cpt: Any, hull: Hull, cog: np.ndarray | None, mass: float | None, lid: bool) -> Any:
    lid_mesh = hull.mesh.generate_lid(z=0.0) if lid else None
    if lid_mesh is not None and lid_mesh.nb_faces == 0:
        lid_mesh = None
    return cpt.FloatingBody(mesh=hull.mesh, lid_mesh=lid_mesh,
                            dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)),
                            center_of_mass=cog, mass=mass, name=hull.name)


def _clear_capytaine_caches() -> None:
    """Free the matrices Capytaine 3.0 keeps by mistake.

    ``NestedBlockCirculantMatrix.to_BlockCirculantMatrix`` (the doubly symmetric meshes'
    influence matrices) is an ``functools.lru_cache`` of 128 entries on a method, so it keeps
    every frequency's matrices alive: about 100 MB per frequency for the DD-963's 2100
    panels, 600 MB for 4600 (the first run of the DD-963 database died of it at 24 GB).
    """
    try:
        from capytaine.tools.block_circulant_matrices import NestedBlockCirculantMatrix  # noqa: PLC0415
    except ImportError:  # another Capytaine layout: nothing to clear
        return
    cached = getattr(NestedBlockCirculantMatrix.to_BlockCirculantMatrix, "cache_clear", None)
    if cached is not None:
        cached()


def _solve(cpt: Any, groups: list[list], progress: bool) -> list:
    """Solve the problems, one group (one frequency) at a time, freeing caches between groups."""
    import logging  # noqa: PLC0415

    solver = cpt.BEMSolver()
    # Capytaine logs a warning per problem when short waves approach the panel size; we
    # check resolution by mesh_convergence instead, so keep the log to errors.
    logger = logging.getLogger("capytaine")
    level = logger.level
    logger.setLevel(logging.ERROR)
    results: list = []
    try:
        for n, group in enumerate(groups):
            results += solver.solve_all(group, progress_bar=False, keep_details=False)
            _clear_capytaine_caches()
            if progress:
                print(f"  BEM: group {n + 1}/{len(groups)} solved", flush=True)
    finally:
        logger.setLevel(level)
    return results


def compute_database(hull: Hull, frequencies: Any, headings_deg: Any, *, vcg: float | None = None,
                     gm: float | None = None, lcg: float | None = None,
                     roll_gyradius: float | None = None, pitch_gyradius: float | None = None,
                     yaw_gyradius: float | None = None, speed: float = 0.0, rho: float = 1025.0,
                     g: float = 9.81, lid: bool = True, name: str | None = None,
                     progress: bool = False, note: str = "") -> HydroDatabase:
    """Solve radiation (6 DOF) and diffraction problems of ``hull`` and return its database.

    Mass is the displaced mass rho * volume (the hull floats at its draft); G is at
    (lcg, 0, vcg); the inertia about G is diag(m k44^2, m k55^2, m k66^2). The database is
    referred to the reference point (midships, centreline, waterline), as the file
    format says. Hydrostatic stiffness from Capytaine (including the gravity terms of G).

    Parameters
    ----------
    hull
        from :func:`wigley_hull`, :func:`box_barge` or :func:`mesh_hull`.
    frequencies
        wave frequencies, rad/s, positive and increasing.
    headings_deg
        wave headings, degrees, increasing, in [0, 360) (0..180 suffice for a symmetric hull).
    vcg, gm
        height of G above the waterline (m), or the transverse metacentric height GM (m),
        from which vcg = z_B + BM_T - GM; give exactly one.
    lcg
        x of G, m forward of midships; default the centre of buoyancy's (level trim:
        another value leaves a trimming moment, C46 and C56 nonzero).
    roll_gyradius, pitch_gyradius, yaw_gyradius
        radii of gyration about G, m; defaults 0.40 B, 0.25 L, 0.25 L.
    speed
        forward speed, m/s (Capytaine's forward_speed; see the module docstring). At
        speed, A and B are computed at encounter frequencies equal to ``frequencies``
        and the excitation at wave frequencies ``frequencies``; encounter frequencies
        near zero (following seas) are refused by the solver.
    rho, g
        water density and gravity.
    lid
        add a lid on the inner free surface to remove irregular frequencies (default True).
    name
        the database's name (default the hull's).
    progress
        print a line per solved frequency (and heading, at speed).
    note
        appended to the database's ``source`` text.

    Raises
    ------
    ImportError
        Without Capytaine.
    TypeError, ValueError
        On bad arguments, or if Capytaine fails on a problem (the message names it).
    """
    cpt = require_capytaine()
    if not isinstance(hull, Hull):
        raise TypeError(f"hull must be a Hull (wigley_hull, box_barge, mesh_hull), got {type(hull).__name__}")
    w = np.asarray(frequencies, dtype=float).ravel()
    heads = np.asarray(headings_deg, dtype=float).ravel()
    if w.size == 0 or np.any(~np.isfinite(w)) or np.any(w <= 0) or np.any(np.diff(w) <= 0):
        raise ValueError("frequencies must be positive, finite and strictly increasing (rad/s)")
    if heads.size == 0 or np.any(~np.isfinite(heads)) or np.any(np.diff(heads) <= 0) \
            or np.any((heads < 0) | (heads >= 360)):
        raise ValueError("headings_deg must be finite, strictly increasing and in [0, 360)")
    if (vcg is None) == (gm is None):
        raise TypeError("give exactly one of vcg (height of G above the waterline, m) and gm (GM, m)")
    U = float(speed)
    if not math.isfinite(U) or U < 0:
        raise ValueError(f"speed must be >= 0 m/s, got {speed!r}")
    rho, g = _positive("rho", rho), _positive("g", g)

    probe = _body(cpt, hull, None, None, lid=False)
    volume = float(probe.disp_volume)
    if not volume > 0:
        raise ValueError(f"{hull.name}: displaced volume {volume:g} m^3 is not positive (normals inward?)")
    cob = np.asarray(probe.center_of_buoyancy, dtype=float)
    bm_t = float(probe.transversal_metacentric_radius)
    bm_l = float(probe.longitudinal_metacentric_radius)
    awp = float(probe.waterplane_area)
    zg = float(vcg) if vcg is not None else float(cob[2] + bm_t - float(gm))
    xg = float(cob[0]) if lcg is None else float(lcg)
    if lcg is None and abs(xg) < 1e-9 * hull.length:
        xg = 0.0  # a symmetric hull's LCB, up to rounding
    cog = np.array([xg, 0.0, zg])
    mass = rho * volume
    k44 = 0.40 * hull.beam if roll_gyradius is None else _positive("roll_gyradius", roll_gyradius)
    k55 = 0.25 * hull.length if pitch_gyradius is None else _positive("pitch_gyradius", pitch_gyradius)
    k66 = 0.25 * hull.length if yaw_gyradius is None else _positive("yaw_gyradius", yaw_gyradius)

    body = _body(cpt, hull, cog, mass, lid)
    C = np.asarray(body.compute_hydrostatic_stiffness(rho=rho, g=g)
                   .sel(influenced_dof=list(_CPT_DOFS), radiating_dof=list(_CPT_DOFS)).values, dtype=float)
    M = rigid_body_inertia(mass, cog, (k44, k55, k66))

    start = time.perf_counter()
    beta = np.radians(heads)
    groups: list[list] = []
    for omega in w:
        # At speed, wave_direction pi/2 makes Capytaine's encounter frequency equal omega.
        groups.append([cpt.RadiationProblem(body=body, omega=float(omega), radiating_dof=dof, rho=rho, g=g,
                                            forward_speed=U, wave_direction=0.5 * np.pi)
                       for dof in _CPT_DOFS])
        diffraction = [cpt.DiffractionProblem(body=body, omega=float(omega), wave_direction=float(b),
                                              rho=rho, g=g, forward_speed=U) for b in beta]
        if U == 0.0:
            groups[-1] += diffraction  # one Green-function matrix per frequency
        else:
            groups += [[pb] for pb in diffraction]  # one per frequency and heading (encounter frequency)
    results = _solve(cpt, groups, progress)
    elapsed = time.perf_counter() - start

    F, H = w.size, heads.size
    A = np.zeros((F, 6, 6))
    Bd = np.zeros((F, 6, 6))
    FK = np.zeros((F, H, 6), dtype=complex)
    DF = np.zeros((F, H, 6), dtype=complex)
    from capytaine.bem.airy_waves import froude_krylov_force  # noqa: PLC0415

    iw = {float(x): i for i, x in enumerate(w)}
    ib = {float(x): i for i, x in enumerate(beta)}
    for r in results:
        exc = getattr(r, "exception", None)
        if exc is not None:
            raise ValueError(f"Capytaine failed on {r.problem}: {exc}")
        i = iw[float(r.omega)]
        if hasattr(r, "radiating_dof"):
            j = _CPT_DOFS.index(r.radiating_dof)
            for k, dof in enumerate(_CPT_DOFS):
                A[i, k, j] = r.added_mass[dof]
                Bd[i, k, j] = r.radiation_damping[dof]
        else:
            h = ib[float(r.wave_direction)]
            fk = froude_krylov_force(r.problem)
            for k, dof in enumerate(_CPT_DOFS):
                # Capytaine's e^{-i w t} -> our e^{+i w t}: conjugate.
                DF[i, h, k] = np.conj(complex(r.forces[dof]))
                FK[i, h, k] = np.conj(complex(fk[dof]))

    gm_t = float(cob[2] + bm_t - zg)
    metadata = {
        "hull": hull.info | {"length": hull.length, "beam": hull.beam, "draft": hull.draft},
        "volume": volume, "waterplane_area": awp, "center_of_buoyancy": cob.tolist(),
        "bm_transverse": bm_t, "bm_longitudinal": bm_l, "gm_transverse": gm_t,
        "gm_longitudinal": float(cob[2] + bm_l - zg),
        "radii_of_gyration": [k44, k55, k66],
        "lid": bool(body.lid_mesh is not None),
        "lid_panels": int(body.lid_mesh.nb_faces) if body.lid_mesh is not None else 0,
        "solver": f"capytaine {cpt.__version__}, BEMSolver default (Delhommeau Green function, indirect method)",
        "solve_seconds": round(elapsed, 1),
        "dofs": list(DOF_NAMES),
    }
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d")
    source = (f"Capytaine {cpt.__version__} BEM (linear potential flow, infinite depth"
              f"{', lid against irregular frequencies' if metadata['lid'] else ''}"
              f"{f', forward speed {U:g} m/s' if U else ''}); {hull.description}; computed {stamp}"
              + (f"; {note}" if note else ""))
    return HydroDatabase(
        name=name or hull.name, source=source, rho=rho, g=g, mass=mass, cog=cog, inertia=M,
        hydrostatic_stiffness=C, frequencies=w, headings_deg=heads, added_mass=A,
        radiation_damping=Bd, excitation=FK + DF, froude_krylov=FK, diffraction=DF, speed=U,
        water_depth=None, metadata=metadata)


# ------------------------------------------------------------------- convergence
def compare_databases(coarse: HydroDatabase, fine: HydroDatabase, *, band: tuple[float, float] = (0.2, 1.4),
                      heading_deg: float = 180.0) -> dict[str, Any]:
    """Largest differences of A33, B33 and |F3| (at ``heading_deg``) between two databases
    over their common frequencies in ``band``.

    Each difference is max_w |coarse - fine| / max_w |fine| over the band (relative to the
    band's largest value, so that B33's and F3's near-zero ends do not blow up), and
    ``pointwise`` gives max_w |coarse - fine| / |fine| as well.
    """
    lo, hi = band
    common = np.intersect1d(np.round(coarse.frequencies, 9), np.round(fine.frequencies, 9))
    common = common[(common >= lo - 1e-9) & (common <= hi + 1e-9)]
    if common.size == 0:
        raise ValueError(f"the databases share no frequency in the band {band} rad/s")
    ic = np.searchsorted(np.round(coarse.frequencies, 9), common)
    jf = np.searchsorted(np.round(fine.frequencies, 9), common)
    pairs = {
        "A33": (coarse.added_mass[ic, 2, 2], fine.added_mass[jf, 2, 2]),
        "B33": (coarse.radiation_damping[ic, 2, 2], fine.radiation_damping[jf, 2, 2]),
        "F3": (np.abs(coarse.excitation_for(heading_deg)[ic, 2]), np.abs(fine.excitation_for(heading_deg)[jf, 2])),
    }
    out: dict[str, Any] = {"frequencies": common.tolist(), "band": list(band), "heading_deg": heading_deg}
    for key, (c, f) in pairs.items():
        diff = np.abs(c - f)
        out[key] = float(diff.max() / np.abs(f).max())
        with np.errstate(divide="ignore", invalid="ignore"):
            out[f"{key}_pointwise"] = float(np.nanmax(diff / np.abs(f)))
    return out


def mesh_convergence(coarse: Hull, fine: Hull, frequencies: Any, *, heading_deg: float = 180.0,
                     band: tuple[float, float] = (0.2, 1.4), **kwargs: Any) -> dict[str, Any]:
    """Compute both hulls at ``frequencies`` (one heading) and :func:`compare_databases` them.

    ``kwargs`` go to :func:`compute_database` (vcg or gm, radii, ...). The report adds the
    panel counts (``coarse_panels``, ``fine_panels``).
    """
    dbs = [compute_database(h, frequencies, [heading_deg], **kwargs) for h in (coarse, fine)]
    report = compare_databases(dbs[0], dbs[1], band=band, heading_deg=heading_deg)
    report["coarse_panels"], report["fine_panels"] = coarse.nb_faces, fine.nb_faces
    return report
