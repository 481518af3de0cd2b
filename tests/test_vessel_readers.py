"""Readers of users' vessel data: the MSS vessel structure (S-175) and the suffix dispatch."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.io

from ship_env.vessels.readers import MSS_TO_OURS, read_mss, read_vessel

S175 = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "vessels" / "s175.mat"
needs_s175 = pytest.mark.skipif(not S175.exists(), reason=f"{S175} (the MSS S-175 data in shared/) is absent")


@pytest.fixture(scope="module")
def s175():
    return read_mss(S175)


@needs_s175
def test_s175_particulars_and_axes(s175) -> None:
    assert s175.mass == pytest.approx(2.461e7, rel=1e-3)
    assert s175.cog[2] == pytest.approx(9.55 - 9.5, abs=1e-3)      # KG - T: G 5 cm above the waterline
    assert s175.headings_deg[0] == 0.0 and s175.headings_deg[-1] == 350.0
    # Hydrostatics: C44 = rho g V GM_T (0.996 m), positive in any axes.
    C44 = 1025 * 9.81 * 24009.385 * 0.996
    assert s175.hydrostatic_stiffness[3, 3] == pytest.approx(C44, rel=2e-3)
    assert s175.hydrostatic_stiffness[2, 2] > 0


@needs_s175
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


@needs_s175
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


@needs_s175
def test_speed_slot_is_checked(s175) -> None:
    with pytest.raises(ValueError, match="speed_index"):
        read_mss(S175, speed_index=9)
    assert read_vessel(S175).speed == 0.0
