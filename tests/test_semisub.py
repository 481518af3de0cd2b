"""Semi-submersible and ship-rig relative motion: long-wave limits, cancellation frequencies,
stability, deck-point / relative-output consistency, bad inputs (the predictability CLI on these
groups: tests/test_cli.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.special

from ship_env.sea import SeaState
from ship_env.sea.encounter import G
from ship_env.vessels.hydrodynamics import HEAVE, PITCH
from ship_env.vessels.relative import fit_delay, relative_motion_model
from ship_env.vessels.semisub import (
    GENERIC_SEMISUB,
    SemiSubParticulars,
    cancellation_frequencies,
    excitation,
    semisub_heave_pitch_model,
    semisub_model,
)

SEA = SeaState.from_code(5)
LONG = np.array([0.02, 0.05])  # rad/s: wavelengths 150 and 25 km


@pytest.fixture(scope="module")
def rig():
    return semisub_heave_pitch_model(SEA)


@pytest.fixture(scope="module")
def rig3():
    return semisub_model(SEA, 135.0)


@pytest.fixture(scope="module")
def rel():
    return relative_motion_model(SEA, 135.0)


def _closed_form_cancellation(p: SemiSubParticulars) -> float:
    """Compact-rig heave cancellation: A_wp e^{-kh} = k (1 + Ca) V_p e^{-kd}  ->  Lambert W (docs/model.md 8.4)."""
    a = p.pontoon_depth - p.column_draft
    q = p.waterplane_area / ((1 + p.added_mass_coefficient) * 2 * p.pontoon_area * p.pontoon_length)
    k = -scipy.special.lambertw(-q * a).real / a
    return math.sqrt(G * k)


def test_long_wave_limits(rig, rig3):
    k = LONG**2 / G
    H = rig.motion_rao(LONG, ["heave", "pitch"])
    np.testing.assert_allclose(np.abs(H[:, 0]), 1.0, atol=2e-3)
    np.testing.assert_allclose(np.abs(H[:, 1]) / k, 1.0, atol=5e-3)  # head seas: |slope| = k
    beam = semisub_model(SEA, 90.0, motions=("heave", "roll"))
    very_long = np.array([0.01, 0.02])  # roll resonates at 0.17 rad/s: (0.05/0.17)^2 still shows
    R = beam.motion_rao(very_long, ["roll"])[:, 0]
    np.testing.assert_allclose(np.abs(R) / (very_long**2 / G), 1.0, atol=1e-2)
    # The rational model rides the wave too (N(0) = D(0) = 1).
    Hr = rig.rational_rao(very_long, ["heave", "pitch"])
    np.testing.assert_allclose(np.abs(Hr[:, 0]), 1.0, atol=1e-2)
    # (the fitted poles shift the O(w^2) approach: 0.992 at 0.01 rad/s, 0.969 at 0.02)
    np.testing.assert_allclose(np.abs(Hr[:, 1]) / (very_long**2 / G), 1.0, atol=4e-2)


def test_heave_cancellation_frequency_closed_form_exact_and_rational(rig):
    p = GENERIC_SEMISUB
    w = np.linspace(0.2, 0.6, 4001)
    F = excitation(p, w, 180.0, parts=("potential",))[:, HEAVE].real
    w_exact = cancellation_frequencies(F, w)[0]
    w_closed = _closed_form_cancellation(p)
    assert w_exact == pytest.approx(w_closed, rel=0.04)  # spatial phase across the rig shifts it 2.6 %
    # the rational force's notch
    Fr = np.abs(rig.force_filter.select_outputs(["heave_force"]).frequency_response(w)[:, 0, 0])
    w_notch = w[np.argmin(Fr)]
    assert w_notch == pytest.approx(w_exact, rel=0.02)
    assert Fr.min() < 0.05 * rig.dynamics.restoring[HEAVE, HEAVE]
    # the exact potential force vanishes there; the exact heave RAO has its notch there
    # (not exactly zero: the linearised drag's excitation b w_water remains)
    assert abs(np.interp(w_exact, w, F)) < 1e-6 * rig.dynamics.restoring[HEAVE, HEAVE]
    sel = (w > 0.36) & (w < 0.45)  # above the 0.351 rad/s heave resonance
    heave = np.abs(rig.motion_rao(w[sel], ["heave"])[:, 0])
    assert w[sel][np.argmin(heave)] == pytest.approx(w_exact, rel=0.03)
    assert heave.min() < 0.15


def test_pitch_cancellation_and_beam_sea_pontoon_spacing_zero(rig):
    w = np.linspace(0.2, 1.0, 8001)
    k = w**2 / G
    M5 = excitation(GENERIC_SEMISUB, w, 180.0, parts=("potential",))[:, PITCH] / (-1j * k)
    zeros5 = cancellation_frequencies(M5.real, w)
    pinned = [z for z, _ in rig.force_fits[1].zeros]
    np.testing.assert_allclose(pinned[: len(zeros5)], zeros5[: len(pinned)], rtol=2e-3)
    # beam seas: the two pontoons (and their columns) a spacing b_p apart cancel at k b_p = pi
    F3 = excitation(GENERIC_SEMISUB, w, 90.0, parts=("potential",))[:, HEAVE].real
    w_spacing = math.sqrt(G * math.pi / GENERIC_SEMISUB.pontoon_spacing)
    assert np.min(np.abs(cancellation_frequencies(F3, w) - w_spacing)) < 1e-3 * w_spacing


def test_stability_states_and_natural_periods(rig, rig3, rel):
    for model in (rig, rig3, rel):
        assert model.linear.is_stable()
        assert model.linear.B.shape[1] == 1 and model.linear.input_names == ("sea_noise",)
    dyn = rig3.dynamics
    periods = {d: 2 * math.pi / w for d, w in dyn.natural_frequency.items()}
    assert 15.0 < periods[HEAVE] < 25.0 and periods[PITCH] > 20.0  # below the wave band, as semis are built


def test_rational_matches_exact_rao_in_band(rig):
    w = np.linspace(0.45, 0.85, 9)  # the energetic band; beyond, |RAO| < 0.04 and the fit is looser
    exact = np.abs(rig.motion_rao(w, ["heave", "pitch"]))
    rational = np.abs(rig.rational_rao(w, ["heave", "pitch"]))
    for j in range(2):  # within 30 % or 2 % of the band's largest value (the notches)
        np.testing.assert_allclose(rational[:, j], exact[:, j], rtol=0.3, atol=0.02 * exact[:, j].max())


def test_rig_deck_point_consistency(rig3):
    hooked = rig3.with_deck_point(20.0, -45.0, "hook")
    lin = hooked.linear
    row = lin.C[lin.output_index("hook_z")]
    expected = (lin.C[lin.output_index("heave")] - 20.0 * lin.C[lin.output_index("pitch")]
                - 45.0 * lin.C[lin.output_index("roll")])
    np.testing.assert_allclose(row, expected)
    w = np.array([0.5, 0.7])
    H = hooked.motion_rao(w, ["hook_z", "heave", "roll", "pitch"])
    np.testing.assert_allclose(H[:, 0], H[:, 1] - 20.0 * H[:, 3] - 45.0 * H[:, 2])


def test_relative_is_spot_minus_hook(rel):
    lin = rel.linear
    for suffix in ("z", "vz"):
        row = lin.C[lin.output_index(f"relative_{suffix}")]
        np.testing.assert_allclose(row, lin.C[lin.output_index(f"ship_spot_{suffix}")]
                                   - lin.C[lin.output_index(f"rig_hook_{suffix}")])
    w = np.linspace(0.4, 1.0, 7)
    for model_rao in (rel.motion_rao, rel.rational_rao):
        H = model_rao(w, ["relative_z", "ship_spot_z", "rig_hook_z", "roll", "ship_roll"])
        np.testing.assert_allclose(H[:, 0], H[:, 1] - H[:, 2], atol=1e-12)
        np.testing.assert_allclose(H[:, 3], H[:, 4])
    # the rational model's relative motion against the exact one's (Bretschneider), rms
    w = np.linspace(0.05, 3.0, 4000)
    S = SEA.spectrum(w)
    exact = math.sqrt(np.trapezoid(np.abs(rel.motion_rao(w, ["relative_z"])[:, 0]) ** 2 * S, w))
    assert rel.linear.output_std(["relative_z"])[0] == pytest.approx(exact, rel=0.25)


def test_delay_allpass_accuracy_in_band():
    fit = fit_delay(35.0, SEA)
    w = np.linspace(*fit.band, 200)
    np.testing.assert_allclose(np.abs(fit.response(w)), 1.0, atol=1e-12)  # an all-pass
    assert fit.rms_phase_error < 0.1  # rad, spectrum-weighted
    lin = fit.model()
    np.testing.assert_allclose(lin.frequency_response(w)[:, 0, 0], fit.response(w), atol=1e-9)


@pytest.mark.parametrize("call, fragment", [
    (lambda: semisub_heave_pitch_model(SEA, speed=2.0), "speed"),
    (lambda: semisub_heave_pitch_model(SEA, heading=400.0), "heading"),
    (lambda: semisub_model(SEA, motions=("heave", "surge")), "motions"),
    (lambda: SemiSubParticulars(draft=8.0), "draft"),
    (lambda: SemiSubParticulars(pontoon_length=-1.0), "pontoon_length"),
    (lambda: relative_motion_model(SEA, ship_speed=3.0), "ship_speed"),
    (lambda: relative_motion_model(SEA, hook=(1.0,)), "hook"),
    (lambda: relative_motion_model(SEA, spot=(0.0, float("nan"))), "spot"),
    (lambda: fit_delay(-1.0, SEA), "delta"),
])
def test_bad_inputs_name_the_parameter(call, fragment):
    with pytest.raises(ValueError, match=fragment):
        call()
