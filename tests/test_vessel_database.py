"""Hydrodynamic databases: the plain JSON file, its checks, the exact RAO, the DD-963 data.

The tests marked ``bem`` need Capytaine (``pip install .[bem]``) and are skipped without
it; they solve a coarse box barge (a few seconds) against closed forms.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

from ship_env.vessels.database import (
    MIRROR_SIGNS,
    HydroDatabase,
    packaged,
    packaged_names,
    point_motion,
    read_plain,
    rigid_body_inertia,
)


# ----------------------------------------------------------------------- a toy vessel
def _toy(**overrides) -> HydroDatabase:
    """A small synthetic vessel (3 frequencies, 2 headings) with every optional array."""
    rng = np.random.default_rng(7)
    m, cog = 2.0e6, np.array([0.5, 0.0, 1.0])
    F, H = 3, 2
    A = np.tile(np.diag([1e5, 8e5, 2e6, 3e6, 4e9, 4e9]), (F, 1, 1)).astype(float)
    A[:, 2, 4] = A[:, 4, 2] = 1e6
    C = np.zeros((6, 6))
    C[2, 2], C[3, 3], C[4, 4] = 1.2e7, m * 9.81 * 1.2, 8e9
    FK = rng.normal(size=(F, H, 6)) + 1j * rng.normal(size=(F, H, 6))
    DF = rng.normal(size=(F, H, 6)) + 1j * rng.normal(size=(F, H, 6))
    kwargs = dict(
        name="toy", source="made up for the tests", rho=1025.0, g=9.81, mass=m, cog=cog,
        inertia=rigid_body_inertia(m, cog, (4.0, 25.0, 25.0)), hydrostatic_stiffness=C,
        frequencies=[0.3, 0.6, 0.9], headings_deg=[90.0, 180.0], added_mass=A,
        radiation_damping=0.1 * A, excitation=(FK + DF) * 1e6, froude_krylov=FK * 1e6,
        diffraction=DF * 1e6, rao=FK, metadata={"length": 100.0, "note": "toy"})
    kwargs.update(overrides)
    return HydroDatabase(**kwargs)


def _write(tmp_path, data) -> str:
    path = tmp_path / "vessel.json"
    path.write_text(json.dumps(data))
    return path


ARRAYS = ("cog", "inertia", "hydrostatic_stiffness", "frequencies", "headings_deg", "added_mass",
          "radiation_damping", "excitation", "froude_krylov", "diffraction", "rao")


def test_round_trip_is_exact(tmp_path):
    db = _toy()
    path = db.write_json(tmp_path / "toy.json")
    back = read_plain(path)
    for key in ARRAYS:
        assert np.array_equal(getattr(back, key), getattr(db, key)), key
    for key in ("name", "source", "rho", "g", "mass", "speed", "water_depth", "metadata"):
        assert getattr(back, key) == getattr(db, key), key
    assert [p.name for p in tmp_path.iterdir()] == ["toy.json"]  # no temp file left behind
    # The file is the documented plain format.
    data = json.loads(path.read_text())
    assert data["format"] == "ship-env-hydrodynamics" and data["version"] == 1
    assert data["time_convention"] == "exp(+i omega t)"
    assert set(data["excitation"]) == {"re", "im"}


def test_rounded_file_is_close_and_overwrites(tmp_path):
    db = _toy()
    path = tmp_path / "toy.json"
    path.write_text("old")
    db.write_json(path, significant_digits=6)
    back = HydroDatabase.read_json(path)
    for key in ARRAYS:
        a, b = getattr(back, key), getattr(db, key)
        assert np.allclose(a, b, rtol=1e-5, atol=0), key


def test_arrays_are_read_only():
    db = _toy()
    with pytest.raises(ValueError):
        db.added_mass[0, 0, 0] = 1.0


@pytest.mark.parametrize("key", ["name", "mass", "cog", "inertia", "hydrostatic_stiffness", "frequencies",
                                 "headings_deg", "added_mass", "radiation_damping", "excitation"])
def test_missing_key_is_named(tmp_path, key):
    data = _toy().to_dict()
    del data[key]
    with pytest.raises(ValueError, match=f"missing key '{key}'"):
        read_plain(_write(tmp_path, data))


@pytest.mark.parametrize(("key", "bad", "message"), [
    ("added_mass", lambda d: d["added_mass"][:2], r"added_mass has shape \(2, 6, 6\), expected \(F, 6, 6\) = \(3, 6, 6\)"),
    ("hydrostatic_stiffness", lambda d: [r[:5] for r in d["hydrostatic_stiffness"]], r"hydrostatic_stiffness has shape \(6, 5\)"),
    ("cog", lambda d: d["cog"][:2], r"cog has shape \(2,\), expected \(3,\)"),
    ("excitation", lambda d: {"re": d["excitation"]["re"], "im": d["excitation"]["im"][:1]}, r"'excitation': 're' has shape"),
    ("excitation", lambda d: {"re": d["excitation"]["re"]}, r"key 'excitation' must be an object"),
    ("frequencies", lambda d: [0.3, 0.9, 0.6], r"frequencies must be strictly increasing, but frequencies\[1\] = 0.9"),
    ("frequencies", lambda d: [-0.3, 0.6, 0.9], r"frequencies must be > 0"),
    ("headings_deg", lambda d: [180.0, 90.0], r"headings_deg must be strictly increasing"),
    ("headings_deg", lambda d: [90.0, 400.0], r"headings_deg must lie in \[0, 360\)"),
    ("mass", lambda d: -1.0, r"mass = -1.0 must be > 0"),
    ("time_convention", lambda d: "exp(-i omega t)", r"'time_convention' must be 'exp\(\+i omega t\)'"),
    ("format", lambda d: "wamit", r"'format' must be 'ship-env-hydrodynamics'"),
    ("version", lambda d: 2, r"'version' must be 1"),
])
def test_bad_values_are_named(tmp_path, key, bad, message):
    data = _toy().to_dict()
    data[key] = bad(data)
    with pytest.raises(ValueError, match=message):
        read_plain(_write(tmp_path, data))


@pytest.mark.parametrize("key", ["frequencies", "added_mass", "excitation", "inertia"])
def test_non_finite_is_named(tmp_path, key):
    data = _toy().to_dict()
    target = data[key]["re"] if key == "excitation" else data[key]
    while isinstance(target[0], list):
        target = target[0]
    target[0] = float("nan")
    path = tmp_path / "nan.json"
    path.write_text(json.dumps(data))  # Python writes NaN; the reader must refuse it
    with pytest.raises(ValueError, match=f"{key} must be finite"):
        read_plain(path)


def test_file_name_in_errors_and_invalid_json(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text("{not json")
    with pytest.raises(ValueError, match="broken.json: not valid JSON"):
        read_plain(path)
    data = _toy().to_dict()
    del data["excitation"]
    with pytest.raises(ValueError, match="vessel.json: missing key 'excitation'"):
        read_plain(_write(tmp_path, data))


def test_constructor_checks():
    with pytest.raises(TypeError, match="name must be a string"):
        _toy(name=3)
    with pytest.raises(TypeError, match="rho must be a real number"):
        _toy(rho="1025")
    with pytest.raises(TypeError, match="added_mass must be an array of real numbers"):
        _toy(added_mass=_toy().added_mass * 1j)
    M = _toy().inertia.copy()
    M[3, 4] += 1e6
    with pytest.raises(ValueError, match="inertia must be symmetric"):
        _toy(inertia=M)
    # The mass matrix about G is not the one about the reference point: refused, by name.
    about_g = rigid_body_inertia(2.0e6, [0, 0, 0], (4.0, 25.0, 25.0))
    with pytest.raises(ValueError, match="inertia must be about the reference point"):
        _toy(inertia=about_g)
    with pytest.raises(ValueError, match="inertia\\[0:3, 0:3\\] must be mass"):
        _toy(mass=1.0e6)
    M = -_toy().inertia
    with pytest.raises(ValueError, match="inertia must be positive definite"):
        _toy(inertia=M)
    with pytest.raises(ValueError, match="excitation must equal froude_krylov \\+ diffraction"):
        _toy(excitation=_toy().excitation * 1.1)
    with pytest.raises(TypeError, match="metadata must be a mapping"):
        _toy(metadata=[1, 2])


def test_mirror_headings_and_untabulated():
    db = _toy()
    f90 = db.excitation_for(90.0)
    assert np.array_equal(db.excitation_for(270.0), f90 * MIRROR_SIGNS)
    assert np.array_equal(db.excitation_for(-90.0), f90 * MIRROR_SIGNS)
    assert np.array_equal(db.excitation_for(450.0), f90)
    with pytest.raises(ValueError, match="heading 135.0 deg is not in the table"):
        db.excitation_for(135.0)
    off = _toy(cog=[0.5, 0.2, 1.0], inertia=rigid_body_inertia(2.0e6, [0.5, 0.2, 1.0], (4.0, 25.0, 25.0)))
    with pytest.raises(ValueError, match="mirror needs G on the centreline"):
        off.excitation_for(270.0)


def test_referred_to_moves_everything_consistently():
    db = _toy()
    at_g = db.referred_to(db.cog)
    assert np.allclose(at_g.cog, 0.0)
    # About G the mass matrix is block diagonal: m I and I_G.
    expected = np.diag([2e6, 2e6, 2e6, 2e6 * 16, 2e6 * 625, 2e6 * 625])
    assert np.allclose(at_g.inertia, expected, rtol=0, atol=1e-6 * expected.max())
    back = at_g.referred_to(-db.cog)
    for key in ("inertia", "added_mass", "excitation", "rao", "hydrostatic_stiffness"):
        assert np.allclose(getattr(back, key), getattr(db, key), rtol=1e-12, atol=1e-9), key
    # The response is the same motion either way: the point's motion with the phase moved.
    k = db.frequencies**2 / db.g
    phase = np.exp(1j * k * db.cog[0] * math.cos(math.pi))[:, None]
    assert np.allclose(point_motion(db.motion_rao(180.0), db.cog) * phase, at_g.motion_rao(180.0), rtol=1e-9)
    assert np.allclose(db.motion_rao(180.0, point=db.cog), point_motion(db.motion_rao(180.0), db.cog))


def test_motion_rao_solves_the_equations():
    db = _toy()
    x = db.motion_rao(90.0, roll_damping=0.1)
    Bx = np.zeros((6, 6))
    Bx[3, 3] = 0.1 * db.roll_critical_damping()
    for n, w in enumerate(db.frequencies):
        Z = -w**2 * (db.inertia + db.added_mass[n]) + 1j * w * (db.radiation_damping[n] + Bx) + db.hydrostatic_stiffness
        assert np.allclose(Z @ x[n], db.excitation_for(90.0)[n], rtol=1e-10, atol=1e-6)
    with pytest.raises(ValueError, match="roll_damping = -0.1 must be >= 0"):
        db.motion_rao(90.0, roll_damping=-0.1)
    # At speed: solved at the encounter frequency, A and B interpolated there.
    moving = _toy(speed=5.0)
    assert np.allclose(moving.motion_rao(90.0), db.motion_rao(90.0), rtol=1e-9)  # beam seas: w_e = w
    head = moving.motion_rao(180.0)
    w = db.frequencies
    we = w + w**2 / db.g * 5.0
    for n in range(w.size):
        A = np.array([np.interp(we[n], w, db.added_mass[:, i, j]) for i in range(6) for j in range(6)]).reshape(6, 6)
        B = np.array([np.interp(we[n], w, db.radiation_damping[:, i, j]) for i in range(6) for j in range(6)]).reshape(6, 6)
        Z = -we[n] ** 2 * (db.inertia + A) + 1j * we[n] * B + db.hydrostatic_stiffness
        assert np.allclose(Z @ head[n], db.excitation_for(180.0)[n], rtol=1e-10, atol=1e-6)
    with pytest.raises(ValueError, match="encounter frequency is not positive from w = 0.9"):
        _toy(speed=15.0, headings_deg=[0.0, 180.0]).motion_rao(0.0)
    with pytest.raises(ValueError, match="surge has no positive restoring"):
        db.natural_frequency("surge")


# ----------------------------------------------------------------------- the DD-963
@pytest.fixture(scope="module")
def dd963():
    return packaged("dd963_wigley")


def test_dd963_package_data_loads(dd963):
    assert "dd963_wigley" in packaged_names()
    assert dd963.speed == 0.0 and dd963.water_depth is None
    assert dd963.frequencies[0] <= 0.1 + 1e-9 and dd963.frequencies[-1] >= 2.0 - 1e-9
    assert np.max(np.diff(dd963.frequencies)) <= 0.05 + 1e-9
    assert np.allclose(dd963.headings_deg, np.arange(0, 181, 15))
    assert dd963.froude_krylov is not None and dd963.diffraction is not None
    assert "Capytaine" in dd963.source
    L, B, T = (dd963.metadata["hull"][k] for k in ("length", "beam", "draft"))
    assert (L, B, T) == pytest.approx((161.2, 16.76, 5.49), abs=0.05)
    # Mass is the displaced mass of the Wigley hull (Cb 4/9).
    assert dd963.mass == pytest.approx(dd963.rho * 4 / 9 * L * B * T, rel=0.01)
    with pytest.raises(ValueError, match="no packaged vessel database 'nope'"):
        packaged("nope")


def test_dd963_long_wave_limits(dd963):
    w = dd963.frequencies
    i = int(np.argmin(np.abs(w - 0.2)))
    rao = dd963.motion_rao(180.0, roll_damping=0.075)
    heave, pitch = rao[i, 2], rao[i, 4] / (w[i] ** 2 / dd963.g)
    assert 0.9 <= abs(heave) <= 1.1
    assert abs(np.degrees(np.angle(heave))) < 15.0
    assert 0.85 <= abs(pitch) <= 1.15
    assert abs(np.degrees(np.angle(pitch)) + 90.0) < 15.0  # pitch follows the slope: -i k
    # The heave force tends to rho g Awp, in phase (the first frequency, 0.1 rad/s).
    f3 = dd963.excitation_for(180.0)[0, 2] / (dd963.rho * dd963.g * dd963.metadata["waterplane_area"])
    assert abs(f3) == pytest.approx(1.0, abs=0.03) and abs(np.angle(f3)) < math.radians(2)


def test_dd963_symmetries(dd963):
    for key in ("added_mass", "radiation_damping"):
        K = getattr(dd963, key)
        scale = np.sqrt(np.abs(np.einsum("fii->fi", K))[:, :, None] * np.abs(np.einsum("fii->fi", K))[:, None, :])
        asym = np.abs(K - K.transpose(0, 2, 1)) / np.maximum(scale, 1e-300)
        assert asym.max() < 0.02, key
    # Head and following seas excite no sway, roll or yaw; beam seas no surge or pitch (the
    # hull is symmetric both ways). Not exactly zero: Capytaine mirrors a panel by reversing
    # its vertices, which splits a warped quadrilateral along its other diagonal.
    for b in (0.0, 180.0):
        F = np.abs(dd963.excitation_for(b)).max(axis=0)
        assert F[1] < 1e-3 * F[0] and F[3] < 1e-3 * F[4] and F[5] < 1e-3 * F[4]
    F = np.abs(dd963.excitation_for(90.0)).max(axis=0)
    assert F[0] < 1e-3 * F[1] and F[4] < 1e-2 * F[3]
    # The mirror gives the other side: heading 270 (beam seas from port) rolls the other way.
    assert np.allclose(dd963.excitation_for(270.0)[:, 3], -dd963.excitation_for(90.0)[:, 3])


def test_dd963_heave_decays_in_short_waves(dd963):
    w = dd963.frequencies
    rao = dd963.motion_rao(180.0, roll_damping=0.075)
    assert np.all(np.abs(rao[w > 1.0, 2]) < 0.2)
    assert np.all(np.abs(rao[w > 1.2, 2]) < 0.05)  # no heave resonance near 1.2 rad/s


def test_dd963_natural_periods(dd963):
    from ship_env.vessels.particulars import DD963

    roll = 2 * math.pi / dd963.natural_frequency("roll")
    assert roll == pytest.approx(DD963.roll_period, abs=0.05)  # the roll radius was chosen for it
    assert dd963.metadata["gm_transverse"] == pytest.approx(DD963.gm, rel=1e-4)
    for dof in ("heave", "pitch"):
        assert 4.5 < 2 * math.pi / dd963.natural_frequency(dof) < 6.5
    # 7.5 % roll damping tames the beam-sea roll peak.
    k = dd963.frequencies**2 / dd963.g
    bare = np.abs(dd963.motion_rao(90.0)[:, 3]) / k
    damped = np.abs(dd963.motion_rao(90.0, roll_damping=0.075)[:, 3]) / k
    assert damped.max() < 0.5 * bare.max() and 1.0 < damped.max() < 15.0


@pytest.mark.parametrize(("name", "speed"), [("dd963_wigley_u4.72", 4.72), ("dd963_wigley_u6.4", 6.4)])
def test_dd963_forward_speed_files(name, speed):
    db = packaged(name)
    assert db.speed == speed and db.headings_deg.tolist() == [135.0, 180.0]
    w, k = db.frequencies, db.frequencies**2 / db.g
    rao = db.motion_rao(180.0, roll_damping=0.075)
    i = int(np.argmin(np.abs(w - 0.2)))
    assert 0.9 <= abs(rao[i, 2]) <= 1.1 and abs(np.degrees(np.angle(rao[i, 2]))) < 15
    assert 0.85 <= abs(rao[i, 4]) / k[i] <= 1.15 and abs(np.degrees(np.angle(rao[i, 4])) + 90) < 15
    assert np.all(np.abs(rao[w > 1.0, 2]) < 0.2)
    # The same ship as the zero-speed file: its roll radius of gyration.
    assert db.metadata["radii_of_gyration"][0] == pytest.approx(packaged().metadata["radii_of_gyration"][0])


# ----------------------------------------------------------------------- BEM (optional)
def test_missing_capytaine_says_how_to_install(monkeypatch):
    from ship_env.vessels import bem

    monkeypatch.setitem(sys.modules, "capytaine", None)
    with pytest.raises(ImportError, match=r"pip install \.\[bem\]"):
        bem.require_capytaine()


@pytest.fixture(scope="module")
def barge():
    pytest.importorskip("capytaine")
    from ship_env.vessels import bem

    hull = bem.box_barge(40.0, 10.0, 2.0, panel_size=1.0)
    db = bem.compute_database(hull, [0.05, 0.5, 1.0], [90.0, 180.0], vcg=0.5, roll_gyradius=3.5)
    return hull, db


@pytest.mark.bem
def test_bem_box_hydrostatics_closed_form(barge):
    hull, db = barge
    L, B, T, rho, g = 40.0, 10.0, 2.0, db.rho, db.g
    V = L * B * T
    assert db.mass == pytest.approx(rho * V, rel=1e-9)
    assert db.hydrostatic_stiffness[2, 2] == pytest.approx(rho * g * L * B, rel=1e-6)
    gm = -T / 2 + B**2 / (12 * T) - 0.5  # KB + BM - KG, from the waterline
    # Capytaine integrates y^2 over the waterplane at panel centres: 1 % low on 1 m panels.
    assert db.hydrostatic_stiffness[3, 3] == pytest.approx(rho * g * V * gm, rel=0.02)
    assert db.hydrostatic_stiffness[3, 3] == pytest.approx(rho * g * V * db.metadata["gm_transverse"], rel=1e-9)
    assert db.hydrostatic_stiffness[4, 4] == pytest.approx(rho * g * (B * L**3 / 12 + V * (-T / 2 - 0.5)), rel=0.02)
    assert db.cog.tolist() == [0.0, 0.0, 0.5]


@pytest.mark.bem
def test_bem_box_long_wave_excitation_and_phase(barge):
    _, db = barge
    L, B, T, rho, g = 40.0, 10.0, 2.0, db.rho, db.g
    k = db.frequencies[0] ** 2 / g
    F = db.excitation_for(180.0)[0]
    assert abs(F[2]) == pytest.approx(rho * g * L * B, rel=0.01)  # heave force -> rho g Awp ...
    assert abs(np.angle(F[2])) < math.radians(1)                # ... in phase with the elevation
    # Head-sea Froude-Krylov pitch moment -> -i rho g k (I_L + V z_B): the time convention's sign.
    fk5 = db.froude_krylov[0, 1, 4] / (rho * g * k * (B * L**3 / 12 - L * B * T * T / 2))
    assert fk5 == pytest.approx(-1j, abs=0.01)
    assert abs(np.degrees(np.angle(F[4])) + 90) < 2
    # Beam seas (from starboard, waves travelling to +y): roll moment -i k rho g (I_T + V z_B) in long waves.
    fk4 = db.froude_krylov[0, 0, 3] / (rho * g * k * (L * B**3 / 12 - L * B * T * T / 2))
    assert fk4 == pytest.approx(-1j, abs=0.03)
    rao = db.motion_rao(180.0)
    assert abs(rao[0, 2]) == pytest.approx(1.0, abs=0.01)


@pytest.mark.bem
def test_bem_box_radiation_symmetric_and_damping_positive(barge):
    _, db = barge
    for K in (db.added_mass, db.radiation_damping):
        scale = np.abs(K).max(axis=(1, 2))[:, None, None]
        assert np.abs(K - K.transpose(0, 2, 1)).max() <= (1e-3 * scale).max()
    assert np.all(np.einsum("fii->fi", db.radiation_damping)[1:] > -1e-6 * np.abs(db.radiation_damping).max())
    assert np.all(np.einsum("fii->fi", db.added_mass)[:, :5] > 0)


@pytest.mark.bem
def test_bem_mesh_convergence_and_mesh_file(tmp_path):
    pytest.importorskip("capytaine")
    from ship_env.vessels import bem

    coarse = bem.box_barge(40.0, 10.0, 2.0, panel_size=2.0)
    fine = bem.box_barge(40.0, 10.0, 2.0, panel_size=1.0)
    report = bem.mesh_convergence(coarse, fine, [0.5, 1.0], band=(0.4, 1.1), vcg=0.0)
    assert report["fine_panels"] > report["coarse_panels"]
    for key in ("A33", "B33", "F3"):
        assert 0 <= report[key] < 0.05, key
    # A GDF file of the fine quarter mesh (ISX = ISY = 1) gives the same hull.
    quarter = fine.mesh.half.half
    verts = quarter.vertices[np.asarray(quarter.faces)]
    lines = ["barge", "1.0 9.81", "1 1", str(len(verts))] + [" ".join(f"{c:.6f}" for c in p) for p in verts.reshape(-1, 3)]
    path = tmp_path / "barge.gdf"
    path.write_text("\n".join(lines) + "\n")
    hull = bem.mesh_hull(path)
    assert hull.nb_faces == fine.nb_faces
    assert (hull.length, hull.beam, hull.draft) == pytest.approx((40.0, 10.0, 2.0))
    db = bem.compute_database(hull, [0.5], [180.0], vcg=0.0)
    assert db.hydrostatic_stiffness[2, 2] == pytest.approx(db.rho * db.g * 400.0, rel=1e-6)
    with pytest.raises(FileNotFoundError):
        bem.mesh_hull(tmp_path / "missing.gdf")


@pytest.mark.bem
def test_bem_wigley_geometry_and_arguments():
    pytest.importorskip("capytaine")
    from ship_env.vessels import bem

    L, B, T = 100.0, 10.0, 4.0
    for cb in (None, 0.5):
        hull = bem.wigley_hull(L, B, T, panels_length=30, panels_depth=8, block_coefficient=cb)
        expected = 4 / 9 if cb is None else cb
        assert hull.info["block_coefficient"] == pytest.approx(expected)
        assert float(hull.mesh.disp_volume) == pytest.approx(expected * L * B * T, rel=0.01)
    with pytest.raises(ValueError, match="block_coefficient must be below 2/3"):
        bem.wigley_hull(L, B, T, block_coefficient=0.7)
    with pytest.raises(TypeError, match="exactly one of vcg"):
        bem.compute_database(hull, [0.5], [180.0])
    with pytest.raises(ValueError, match="frequencies must be positive"):
        bem.compute_database(hull, [0.5, 0.4], [180.0], vcg=0.0)


@pytest.mark.bem
def test_bem_forward_speed_bookkeeping():
    pytest.importorskip("capytaine")
    from ship_env.vessels import bem

    hull = bem.box_barge(40.0, 10.0, 2.0, panel_size=2.0)
    still = bem.compute_database(hull, [0.5, 1.0], [180.0], vcg=0.0)
    slow = bem.compute_database(hull, [0.5, 1.0], [180.0], vcg=0.0, speed=1e-4)
    # A vanishing speed gives the zero-speed data back (same frequencies, same conjugation).
    for key in ("added_mass", "radiation_damping", "excitation"):
        a, b = getattr(slow, key), getattr(still, key)
        assert np.allclose(a, b, rtol=1e-3, atol=1e-3 * np.abs(b).max()), key
    assert slow.speed == 1e-4 and "forward speed" in slow.source
    moving = bem.compute_database(hull, [0.5, 1.0], [180.0], vcg=0.0, speed=3.0)
    # Heave-heave radiation has no m-term and, fore-aft symmetric, no net U d(phi)/dx pressure.
    assert np.allclose(moving.added_mass[:, 2, 2], still.added_mass[:, 2, 2], rtol=1e-6)
    # Pitch-heave coupling gets the U/w terms (as in strip theory): A35 != A53 at speed.
    A = moving.added_mass
    assert np.all(np.abs(A[:, 2, 4] - A[:, 4, 2]) > 1e-2 * np.sqrt(A[:, 2, 2] * A[:, 4, 4]))
    rao = moving.motion_rao(180.0)
    assert rao.shape == (2, 6) and np.all(np.isfinite(rao))
