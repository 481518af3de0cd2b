"""Readers of users' vessel data: the MSS vessel structure (S-175), Capytaine datasets
(NetCDF as Capytaine writes it, or the Dataset itself) and the suffix dispatch."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from ship_env.extras import MissingExtraError
from ship_env.vessels.database import rigid_body_inertia
from ship_env.vessels.readers import MSS_TO_OURS, read_capytaine, read_mss, read_vessel

# The MSS S-175 file the package ships (ship_env/data, the same bytes as shared/data/vessels).
S175 = Path(__file__).resolve().parent.parent / "ship_env" / "data" / "s175.mat"


@pytest.fixture(scope="module")
def s175():
    return read_mss(S175)


def test_s175_particulars_and_axes(s175) -> None:
    assert s175.mass == pytest.approx(2.461e7, rel=1e-3)
    assert s175.cog[2] == pytest.approx(9.55 - 9.5, abs=1e-3)      # KG - T: G 5 cm above the waterline
    assert s175.headings_deg[0] == 0.0 and s175.headings_deg[-1] == 350.0
    # Hydrostatics: C44 = rho g V GM_T (0.996 m), positive in any axes.
    C44 = 1025 * 9.81 * 24009.385 * 0.996
    assert s175.hydrostatic_stiffness[3, 3] == pytest.approx(C44, rel=2e-3)
    assert s175.hydrostatic_stiffness[2, 2] > 0


def test_s175_long_wave_limits_in_our_conventions(s175) -> None:
    """Heave follows long waves in phase (MSS: 180 deg, z down); pitch follows the slope, bow down = -i k."""
    w, k = s175.frequencies, s175.frequencies**2 / s175.g
    j = np.searchsorted(w, 0.2)
    head = s175.motion_rao(180.0)
    assert abs(head[j, 2]) == pytest.approx(1.0, abs=0.03)
    assert abs(np.angle(head[j, 2], deg=True)) < 5.0
    assert abs(head[j, 4]) / k[j] == pytest.approx(1.0, abs=0.1)
    assert np.angle(head[j, 4], deg=True) == pytest.approx(-90.0, abs=25.0)
    # Beam seas from starboard (our 90 deg) push the ship to port (+y): sway follows the
    # orbital displacement, a quarter period behind the elevation (-90 deg), towards +y.
    beam = s175.motion_rao(90.0)
    assert abs(beam[j, 1]) == pytest.approx(1.0, abs=0.05)
    assert np.angle(beam[j, 1], deg=True) == pytest.approx(-90.0, abs=10.0)


def test_s175_response_matches_shipx_own_rao(s175) -> None:
    """The RAO solved from A, B, C, F agrees with ShipX's own motion RAO, which is given at G.

    Measured: heave within 0.7-0.9 % of its peak (head, bow and 60 deg seas); pitch within
    6-8 %, the difference an almost constant 0.0015 rad/m below 0.5 rad/s (ShipX's pitch
    lags ours by up to 19 deg at 0.2 rad/s). Not the surge coupling (a heave-pitch-only
    solve gives the same); the cause is not yet found, so pitch is held to 10 %.
    """
    mss = scipy.io.loadmat(S175, squeeze_me=True, struct_as_record=False)["vessel"]
    band = (s175.frequencies >= 0.2) & (s175.frequencies <= 1.0)
    for beta_mss in (180, 150, 120):
        ours = s175.motion_rao((360.0 - beta_mss) % 360.0, point=s175.cog)
        j = beta_mss // 10
        for dof, tol in ((2, 0.02), (4, 0.10)):
            ref = mss.motionRAO.amp[dof][:, j, 0] * np.exp(1j * mss.motionRAO.phase[dof][:, j, 0]) * MSS_TO_OURS[dof]
            scale = np.abs(ref[band]).max()
            assert np.abs(ours[band, dof] - ref[band]).max() < tol * scale, (beta_mss, dof)


def test_bad_files_name_what_is_wrong(tmp_path: Path) -> None:
    bad = tmp_path / "v.mat"
    bad.write_text("not a mat file")
    with pytest.raises(ValueError, match="not a readable MATLAB"):
        read_mss(bad)
    scipy.io.savemat(tmp_path / "other.mat", {"ship": np.zeros(3)})
    with pytest.raises(ValueError, match="no struct named 'vessel'"):
        read_mss(tmp_path / "other.mat")
    scipy.io.savemat(tmp_path / "partial.mat", {"vessel": {"main": {"m": 1.0}, "A": np.zeros(3)}})
    with pytest.raises(ValueError, match="no field 'B'"):
        read_mss(tmp_path / "partial.mat")
    with pytest.raises(ValueError, match=r"unknown format '\.csv'.*\.json.*\.mat"):
        read_vessel(tmp_path / "v.csv")


def test_speed_slot_is_checked(s175) -> None:
    with pytest.raises(ValueError, match="speed_index"):
        read_mss(S175, speed_index=9)
    assert read_vessel(S175).speed == 0.0


# --------------------------------------------------------------------------- Capytaine datasets
# A 20 x 8 x 2 m box barge, G 0.5 m above the waterline, as bem.compute_database makes it:
# the dataset of the same body through Capytaine's own fill_dataset must read back as the
# same database (same conventions), to round-off.
BOX = dict(length=20.0, beam=8.0, draft=2.0)
BOX_FREQUENCIES = [0.1, 0.6, 1.2]
BOX_HEADINGS = [90.0, 180.0]
BOX_VCG = 0.5


def _compare(db, ref, rtol: float = 1e-10) -> None:
    np.testing.assert_allclose(db.frequencies, ref.frequencies, rtol=1e-12)
    np.testing.assert_allclose(db.headings_deg, ref.headings_deg, rtol=1e-12)
    assert db.mass == pytest.approx(ref.mass, rel=1e-12) and (db.rho, db.g) == (ref.rho, ref.g)
    np.testing.assert_allclose(db.cog, ref.cog, atol=1e-10)
    for key in ("inertia", "hydrostatic_stiffness", "added_mass", "radiation_damping", "excitation",
                "froude_krylov", "diffraction"):
        a, b = getattr(db, key), getattr(ref, key)
        assert np.max(np.abs(a - b)) <= rtol * np.max(np.abs(b)), key


@pytest.fixture(scope="module")
def box():
    """(hull, reference database from bem.compute_database, Capytaine dataset builder)."""
    cpt = pytest.importorskip("capytaine")
    import logging

    import xarray as xr

    from ship_env.vessels import bem

    logging.getLogger("capytaine").setLevel(logging.ERROR)
    hull = bem.box_barge(**BOX, panel_size=1.0)
    ref = bem.compute_database(hull, BOX_FREQUENCIES, BOX_HEADINGS, vcg=BOX_VCG)
    cache = {}

    def dataset(rotation_center=(0.0, 0.0, 0.0), inertia=True):
        key = (tuple(rotation_center), inertia)
        if key not in cache:
            rc = np.asarray(rotation_center, dtype=float)
            body = cpt.FloatingBody(mesh=hull.mesh, lid_mesh=hull.mesh.generate_lid(z=0.0),
                                    dofs=cpt.rigid_body_dofs(rotation_center=rc), center_of_mass=ref.cog,
                                    mass=ref.mass, name=hull.name)
            # The same inertia as compute_database's (radii 0.40 B, 0.25 L, 0.25 L), about rc.
            body.inertia_matrix = body.add_dofs_labels_to_matrix(
                rigid_body_inertia(ref.mass, ref.cog - rc, ref.metadata["radii_of_gyration"]))
            body.hydrostatic_stiffness = body.compute_hydrostatic_stiffness(rho=ref.rho, g=ref.g)
            matrix = xr.Dataset(coords={"omega": BOX_FREQUENCIES, "wave_direction": np.radians(BOX_HEADINGS),
                                        "radiating_dof": list(body.dofs), "rho": ref.rho, "g": ref.g})
            cache[key] = cpt.BEMSolver().fill_dataset(matrix, body, progress_bar=False)
        return cache[key]

    return hull, ref, dataset


def _export(ds, path: Path, engine: str | None = None) -> Path:
    """As Capytaine writes it (cpt.export_dataset: the default engine), or to_netcdf with ``engine``."""
    import capytaine as cpt

    if engine is None:
        cpt.export_dataset(str(path), ds)
    else:
        out = cpt.io.xarray.separate_complex_values(ds)
        for coord in ("radiating_dof", "influenced_dof"):
            out[coord] = out[coord].astype(str)
        out.to_netcdf(path, engine=engine)
    return path


@pytest.mark.bem
@pytest.mark.parametrize("engine", [None, "scipy", "h5netcdf"])
def test_capytaine_netcdf_reads_as_compute_database(box, engine, tmp_path: Path) -> None:
    """export_dataset (or to_netcdf as NetCDF-3 or -4) -> read_capytaine == compute_database, to round-off."""
    if engine == "h5netcdf":
        pytest.importorskip("h5netcdf")
    _, ref, dataset = box
    path = _export(dataset(), tmp_path / "box.nc", engine)
    db = read_capytaine(path)
    _compare(db, ref, rtol=1e-12)
    assert db.name == "box barge" and db.speed == 0.0 and db.water_depth is None
    assert "conjugated" in db.source and db.metadata["rotation_center"] == [0.0, 0.0, 0.0]
    # read_vessel dispatches .nc; the in-memory Dataset reads the same.
    _compare(read_vessel(path), ref, rtol=1e-12)
    _compare(read_capytaine(dataset()), ref, rtol=1e-12)


@pytest.mark.bem
def test_capytaine_long_wave_limits(box, tmp_path: Path) -> None:
    """Long waves: heave force -> rho g Awp in phase with the elevation, heave RAO -> 1 (e^{+i w t})."""
    _, ref, dataset = box
    db = read_capytaine(_export(dataset(), tmp_path / "box.nc"))
    awp = BOX["length"] * BOX["beam"]
    for heading in BOX_HEADINGS:
        F3 = db.excitation_for(heading)[0, 2]
        assert abs(F3) == pytest.approx(db.rho * db.g * awp, rel=0.02)
        assert abs(np.angle(F3, deg=True)) < 1.0
        heave = db.motion_rao(heading)[0, 2]
        assert abs(heave) == pytest.approx(1.0, abs=0.01) and abs(np.angle(heave, deg=True)) < 1.0
    # Head seas: pitch follows the slope, -i k (bow down when the slope rises toward the bow).
    k = BOX_FREQUENCIES[0] ** 2 / db.g
    pitch = db.motion_rao(180.0)[0, 4] / k
    assert abs(pitch) == pytest.approx(1.0, abs=0.05) and np.angle(pitch, deg=True) == pytest.approx(-90.0, abs=3)


@pytest.mark.bem
def test_capytaine_rotation_centre_and_reference_point(box, tmp_path: Path) -> None:
    """Data about another rotation centre are moved to the reference point: the same database."""
    _, ref, dataset = box
    path = _export(dataset(rotation_center=(3.0, 1.0, 0.5)), tmp_path / "box_rc.nc")
    db = read_capytaine(path)
    _compare(db, ref, rtol=1e-10)
    assert db.metadata["rotation_center"] == [3.0, 1.0, 0.5]
    # Midships elsewhere in the dataset's coordinates: the data about that point.
    moved = read_capytaine(path, reference_point=(2.0, 0.0))
    _compare(moved, ref.referred_to([2.0, 0.0, 0.0]), rtol=1e-10)


@pytest.mark.bem
def test_capytaine_inertia_and_stiffness_can_be_given(box, tmp_path: Path) -> None:
    _, ref, dataset = box
    path = _export(dataset().drop_vars(["inertia_matrix", "hydrostatic_stiffness"]), tmp_path / "bare.nc")
    with pytest.raises(ValueError, match=r"bare\.nc: no variable 'inertia_matrix'.*mass, cog and radii_of_gyration"):
        read_capytaine(path)
    given = dict(mass=ref.mass, cog=ref.cog, radii_of_gyration=ref.metadata["radii_of_gyration"])
    with pytest.raises(ValueError, match="no variable 'hydrostatic_stiffness'"):
        read_capytaine(path, **given)
    with pytest.raises(ValueError, match=r"together \(missing \['radii_of_gyration'\]\)"):
        read_capytaine(path, mass=ref.mass, cog=ref.cog)
    db = read_capytaine(path, **given, hydrostatic_stiffness=ref.hydrostatic_stiffness,
                        main_dimensions=(20.0, 8.0, 2.0))
    _compare(db, ref, rtol=1e-12)
    assert db.metadata["main_dimensions"] == {"length": 20.0, "beam": 8.0, "draft": 2.0}


@pytest.mark.bem
def test_capytaine_bad_datasets_name_what_is_wrong(box, tmp_path: Path) -> None:
    _, _, dataset = box
    ds = dataset()
    cases = [
        (ds.drop_vars("radiation_damping"), r"no variable 'radiation_damping'"),
        (ds.drop_vars(["excitation_force", "diffraction_force"]), r"no variable 'excitation_force', nor diffraction_force"),
        (ds.sel(radiating_dof=["Surge", "Heave", "Pitch"]), r"'radiating_dof' must hold the six.*missing \['Sway', 'Roll', 'Yaw'\]"),
        (ds.drop_vars("rho"), r"no coordinate 'rho'"),
        (ds.assign_coords(forward_speed=2.0), r"forward_speed = 2 m/s.*zero-speed"),
    ]
    for n, (bad, message) in enumerate(cases):
        with pytest.raises(ValueError, match=rf"bad{n}\.nc: " + message):
            read_capytaine(_export(bad, tmp_path / f"bad{n}.nc"))
    # Only the excitation's parts: their sum is the excitation.
    db = read_capytaine(_export(ds.drop_vars("excitation_force"), tmp_path / "parts.nc"))
    np.testing.assert_array_equal(db.excitation, db.froude_krylov + db.diffraction)
    # Capytaine's w = 0 and w = inf limits are dropped (and said so); the file stays strict JSON.
    limits = read_capytaine(ds.assign_coords(omega=[0.0, 0.6, np.inf]))
    assert limits.frequencies.tolist() == [0.6] and limits.metadata["dropped_frequencies"] == [0.0, "inf"]
    limits.write_json(tmp_path / "limits.json")
    assert read_vessel(tmp_path / "limits.json").frequencies.tolist() == [0.6]
    # Frequencies as periods (Capytaine's other frequency coordinates) read the same.
    by_period = ds.swap_dims({"omega": "period"}).drop_vars("omega")
    np.testing.assert_allclose(read_capytaine(by_period).frequencies, BOX_FREQUENCIES, rtol=1e-12)


def test_capytaine_file_errors(tmp_path: Path, monkeypatch) -> None:
    xr = pytest.importorskip("xarray")
    text = tmp_path / "notes.nc"
    text.write_text("not netcdf")
    with pytest.raises(ValueError, match=r"notes\.nc: not a NetCDF file"):
        read_capytaine(text)
    with pytest.raises(FileNotFoundError, match="no such file"):
        read_capytaine(tmp_path / "absent.nc")
    with pytest.raises(TypeError, match="source must be a NetCDF file path or an xarray.Dataset"):
        read_capytaine(3.0)
    # A NetCDF-4 (HDF5) file on a machine without an engine for it: the extra is named.
    hdf = tmp_path / "v4.nc"
    hdf.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(64))
    monkeypatch.setattr(xr.backends, "list_engines", lambda: {"scipy": None})
    with pytest.raises(MissingExtraError, match=r'NetCDF-4 \(HDF5\) file; reading it needs .*h5netcdf.*pip install "\.\[bem\]"'):
        read_capytaine(hdf)


def test_capytaine_without_xarray_names_the_extra(monkeypatch, tmp_path: Path) -> None:
    monkeypatch.setitem(sys.modules, "xarray", None)   # import xarray -> ImportError
    with pytest.raises(MissingExtraError, match=r'needs xarray.*bem extra.*pip install "\.\[bem\]"'):
        read_vessel(tmp_path / "box.nc")
