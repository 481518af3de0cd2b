"""The papers' predictability curves (OTC 4388 Figs. 2-6); ``ship-env predictability`` and
``export-model`` are tested in tests/test_cli.py."""

from __future__ import annotations

import numpy as np
import pytest

from predictors import predictable_horizon
from ship_env.studies import predictability as study
from ship_env.sea import SeaState

SEA5 = SeaState.from_code(5)


def _at(result, motion, horizon, kind="theory_pct"):
    return getattr(result, kind)[motion][result.horizons_s.index(horizon)]


@pytest.fixture(scope="module")
def heave_pitch_full():
    return study.predictability("heave-pitch", SEA5, n_records=32, duration_s=400.0, seed=1)


@pytest.fixture(scope="module")
def lateral_full():
    return study.predictability("sway-roll-yaw", SEA5, n_records=32, duration_s=400.0, seed=2)


def test_perfect_knowledge_heave_pitch_near_papers_fig2(heave_pitch_full):
    # The paper: 25 % for heave and 20 % for pitch at 5 s. Our rebuilt model gives
    # 29.5 % and 18.6 %; assert "close" as within 7 points, both ways.
    assert abs(_at(heave_pitch_full, "heave", 5.0) - 25.0) < 7.0
    assert abs(_at(heave_pitch_full, "pitch", 5.0) - 20.0) < 7.0


def test_error_starts_at_zero_and_tends_to_100_percent(heave_pitch_full):
    for motion in ("heave", "pitch"):
        curve = np.array(heave_pitch_full.theory_pct[motion])
        assert curve[0] == pytest.approx(0.0, abs=1e-6)
        assert np.all(np.diff(curve) >= -1e-9), "perfect-knowledge error cannot fall with T"
    long = study.predictability("heave-pitch", SEA5, horizons=[0.0, 60.0, 120.0], n_records=2, duration_s=5.0)
    assert long.theory_pct["heave"][-1] == pytest.approx(100.0, abs=2.0)


def test_roll_more_predictable_than_sway_and_yaw_to_10s(lateral_full):
    roll = np.array(lateral_full.theory_pct["roll"])
    for other in ("sway", "yaw"):
        curve = np.array(lateral_full.theory_pct[other])
        late = np.array(lateral_full.horizons_s) >= 3.0
        assert np.all(roll[late] < curve[late]), other
    assert _at(lateral_full, "roll", 10.0) < 50.0


def test_monte_carlo_agrees_with_theory(heave_pitch_full, lateral_full):
    # 32 records x 400 s of a ~0.1 rad/s-wide process: the rms estimate has a few
    # percent relative standard error; allow 10 % relative, 1.5 points absolute.
    for result in (heave_pitch_full, lateral_full):
        for motion in result.theory_pct:
            theory = np.array(result.theory_pct[motion])
            monte = np.array(result.monte_carlo_pct[motion])
            np.testing.assert_array_less(np.abs(monte - theory), 1.5 + 0.10 * theory)


@pytest.mark.slow
def test_monte_carlo_with_white_measurement_noise_agrees_with_riccati_theory():
    result = study.predictability("heave-pitch", SEA5, measured=("heave", "pitch"), noise=study.LARGE_NOISE,
                                  white_noise=True, n_records=32, duration_s=400.0, seed=3)
    for motion in ("heave", "pitch"):
        theory = np.array(result.theory_pct[motion])
        monte = np.array(result.monte_carlo_pct[motion])
        np.testing.assert_array_less(np.abs(monte - theory), 1.5 + 0.10 * theory)


@pytest.mark.slow
def test_out_of_band_vibration_is_rejected_better_than_the_white_noise_theory_assumes():
    # The filter treats the 12 rad/s vibration as white; its power is far above the wave
    # band, so the filter rejects it better than white noise of the same variance.
    kwargs = dict(measured=("heave", "pitch"), noise=study.LARGE_NOISE, n_records=32, duration_s=400.0, seed=3)
    coloured = study.predictability("heave-pitch", SEA5, **kwargs)
    white = study.predictability("heave-pitch", SEA5, white_noise=True, **kwargs)
    assert coloured.theory_pct == white.theory_pct
    assert _at(coloured, "heave", 0.0, "monte_carlo_pct") < 0.9 * _at(white, "heave", 0.0, "monte_carlo_pct")
    # far ahead the measurement noise no longer matters
    assert _at(coloured, "heave", 10.0, "monte_carlo_pct") == pytest.approx(
        _at(white, "heave", 10.0, "monte_carlo_pct"), rel=0.1)


def test_noise_shortens_the_heave_horizon_and_large_noise_is_about_two_seconds():
    horizons = np.round(np.arange(0, 30.0001, 0.1), 10)
    rows = study.noise_sweep("heave-pitch", SEA5, None, None, ("heave", "pitch"),
                             [0.1, 1.0, 3.0, study.LARGE_NOISE], horizons)
    heave = [row["horizon_s"]["heave"] for row in rows]
    assert all(b <= a for a, b in zip(heave, heave[1:]))
    assert 1.5 <= heave[-1] <= 2.5  # the paper's Fig. 4: about 2 s
    lateral = study.noise_sweep("sway-roll-yaw", SEA5, None, None, ("sway", "roll", "yaw"),
                                [study.LARGE_NOISE], horizons)[0]["horizon_s"]
    assert lateral["roll"] >= 8.0  # the paper's Fig. 5: roll still good 10 s ahead
    assert lateral["roll"] > 3 * max(lateral["sway"], 1.0)


def test_spectral_truth_runs_and_stays_near_theory():
    result = study.predictability("heave-pitch", SEA5, measured=("heave", "pitch"), noise=1.0,
                                  spectral_truth=True, n_records=8, duration_s=200.0, seed=4)
    assert result.model["truth"] == "spectral"
    monte = np.array(result.monte_carlo_pct["heave"])
    assert np.all(np.isfinite(monte)) and monte[0] < 40.0
    # The rational model only approximates the exact response: the gap is bounded, not zero.
    assert predictable_horizon(result.horizons_s, monte) > 1.0


def test_bad_measure_channel_names_the_choices():
    with pytest.raises(ValueError, match="measure"):
        study.predictability("heave-pitch", SEA5, measured=("roll",), n_records=1, duration_s=1.0)
    with pytest.raises(ValueError, match="group"):
        study.predictability("surge", SEA5)
