"""Sensitivity study (ship_env.studies.sensitivity): payload, theory, Monte Carlo
(``ship-env sensitivity``: tests/test_cli.py)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from ship_env.motion import bank
from ship_env.studies import sensitivity as study
from ship_env.vessels import catalog
from ship_env.sea import SeaState


@pytest.fixture(scope="module")
def payload() -> dict:
    """The default study's payload as ``ship-env sensitivity --json`` prints it (one run
    shared by the module's tests; tests/test_cli.py checks the command prints this)."""
    return json.loads(json.dumps(study.sensitivity().to_json()))


def test_payload_keys(payload) -> None:
    out = payload
    assert out["horizons_s"] == [2.0, 5.0, 10.0]
    assert {c["parameter"] for c in out["cases"]} == {"modal_frequency", "hs", "heading", "spectrum"}
    for case in out["cases"]:
        assert set(case) >= {"parameter", "mismatch", "rms_error_pct"}
        assert set(case["rms_error_pct"]) == {"heave", "pitch"}
        assert all(len(v) == 3 for v in case["rms_error_pct"].values())
        if case["parameter"] == "spectrum":
            assert case["mismatch"] in ("single-peak-design", "double-peak-design")
        else:
            assert isinstance(case["mismatch"], float)
    modal = sorted(c["mismatch"] for c in out["cases"] if c["parameter"] == "modal_frequency")
    assert modal[0] == pytest.approx(-0.4) and modal[-1] == pytest.approx(0.4)
    hs = sorted(c["mismatch"] for c in out["cases"] if c["parameter"] == "hs")
    assert hs[0] == pytest.approx(-0.5) and hs[-1] == pytest.approx(1.0)
    assert max(abs(c["mismatch"]) for c in out["cases"] if c["parameter"] == "heading") == 45.0


def test_matched_design_has_no_penalty(payload) -> None:
    zero = [c for c in payload["cases"] if c["mismatch"] in (0.0, "double-peak-design")]
    assert len(zero) == 4  # modal, hs, heading at 0 and the double-peak design
    for case in zero:
        for motion, values in case["rms_error_pct"].items():
            np.testing.assert_allclose(values, case["matched_error_pct"][motion], rtol=1e-9)
    # Every mismatch costs something: the matched design is optimal on its own sea.
    for case in payload["cases"]:
        for motion, values in case["rms_error_pct"].items():
            assert np.all(np.asarray(values) >= np.asarray(case["matched_error_pct"][motion]) - 1e-6)


def _worst_at_5s(payload: dict, parameter: str, key: str, mismatches=None) -> dict[str, float]:
    rows = [c for c in payload["cases"] if c["parameter"] == parameter
            and (mismatches is None or c["mismatch"] in mismatches)]
    return {m: max(r[key][m][1] for r in rows) for m in rows[0][key]}


@pytest.mark.parametrize("key", ["rms_error_pct", "sea_only_error_pct"])
def test_modal_frequency_error_hurts_more_than_hs_error(payload, key) -> None:
    """The papers' main finding holds for the full-model truth and for the sea-only truth (measured)."""
    modal = _worst_at_5s(payload, "modal_frequency", key, (-0.4, 0.4))
    hs = _worst_at_5s(payload, "hs", key, (-0.5, 1.0))
    for motion in modal:
        assert modal[motion] > hs[motion] + 10.0, (motion, modal[motion], hs[motion])


def test_modal_error_within_20_percent_costs_little_on_the_sea_only_truth(payload) -> None:
    """Papers: modal errors beyond about +-20 % hurt. Measured on the sea-only truth (design's ship, true
    sea filter): heave at 2 s loses < 15 points within +-20 % -- under a third of what the full-model truth
    loses, whose ship coefficients move with the sea -- and the +-40 % penalty is over twice the +-20 % one."""
    rows = {c["mismatch"]: c for c in payload["cases"] if c["parameter"] == "modal_frequency"}
    base = rows[0.0]["matched_error_pct"]["heave"][0]
    sea_only = {m: rows[m]["sea_only_error_pct"]["heave"][0] - base for m in rows}
    full = {m: rows[m]["rms_error_pct"]["heave"][0] - base for m in rows}
    for edge in (-0.2, 0.2):
        assert sea_only[edge] < 15.0 and sea_only[edge] < full[edge] / 3
        assert sea_only[2 * edge] > 2 * max(sea_only[edge], 1.0)


def test_swell_must_be_modelled(payload) -> None:
    rows = {c["mismatch"]: c for c in payload["cases"] if c["parameter"] == "spectrum"}
    for motion in ("heave", "pitch"):
        single = rows["single-peak-design"]["rms_error_pct"][motion][1]
        double = rows["double-peak-design"]["rms_error_pct"][motion][1]
        assert single > double + 5.0


def test_mismatched_theory_agrees_with_monte_carlo() -> None:
    """Design on sea state 5, truth 20 % lower modal frequency: exact theory vs simulation (white noise)."""
    setup = bank.make_setup("heave-pitch")
    nominal = SeaState.from_code(5)
    truth = catalog.build_model("heave-pitch", replace(nominal, peak_period=nominal.peak_period / 0.8)).linear
    design = catalog.build_model("heave-pitch", nominal).linear
    theory = setup.error_pct(setup.predictor(design), truth)
    simulated = study.monte_carlo_mismatch(setup, design, truth, n_records=24, duration_s=600.0, seed=3)
    np.testing.assert_allclose(simulated, theory, rtol=0.05)


def test_sway_roll_yaw_runs_and_skips_seas_without_motion() -> None:
    result = study.sensitivity("sway-roll-yaw", parameters=["heading"])
    # 135 + 45 = head seas: no lateral motion, so no percentage of it.
    assert any("180" in note for note in result.notes)
    assert all(c["true_sea"]["heading"] != 180.0 for c in result.cases)


@pytest.mark.parametrize("kwargs, word", [
    ({"modal_mismatch": [-1.5]}, "modal_mismatch"),
    ({"hs_mismatch": []}, "hs_mismatch"),
    ({"measured": ["foo"]}, "measure"),
    ({"measured": []}, "measure"),
    ({"noise": 0.0}, "noise"),
    ({"parameters": ["colour"]}, "parameters"),
    ({"group": "surge"}, "group"),
    ({"modal_mismatch": [4.0]}, "modal_frequency mismatch"),
])
def test_bad_arguments_name_the_parameter(kwargs, word) -> None:
    with pytest.raises(ValueError, match=word):
        study.sensitivity(**kwargs)


def test_plots(payload) -> None:
    for parameter in study.PARAMETERS:
        assert study.plot(payload, parameter).axes
    assert "modal_frequency" in study.markdown_table(payload)
