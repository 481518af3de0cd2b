"""``ship-env predict`` and ship_env.studies.recorded: a predictor over a recorded CSV, errors, quiescence."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from agents.cli import main
from ship_env.records import write_record
from ship_env.studies import recorded


def _simulated_csv(path: Path, steps: int, seed: int = 7) -> Path:
    """A record of the ideal world's noisy heave, pitch, roll (with a 2 s gap in heave)."""
    from ship_env.studies.forecasting import simulate

    records = simulate("ideal", 1, steps, seed)
    values = records.measured[0].copy()
    values[100:120, 0] = np.nan
    write_record(path, 0.1 * np.arange(steps), values, ("heave", "pitch", "roll"))
    return path


def test_json_keys_and_out_files(tmp_path: Path, capsys) -> None:
    source = _simulated_csv(tmp_path / "run.csv", 600)
    out = tmp_path / "out"
    assert main(["predict", "--input", str(source), "--predictor", "kalman", "--horizons", "0.5,2,5",
                 "--out", str(out), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["predictor"] == "kalman" and payload["horizons_s"] == [0.5, 2.0, 5.0]
    assert payload["channels"] == ["z", "pitch", "roll"] and payload["moved_to_point"]
    for key in ("rms_error_pct", "persistence_rms_error_pct"):
        assert set(payload[key]) == {"z", "pitch", "roll"}
        assert all(len(v) == 3 and all(isinstance(x, float) for x in v) for v in payload[key].values())
    # The model's filter beats holding the last value at 2 s (a test that could fail).
    assert payload["rms_error_pct"]["z"][1] < 0.5 * payload["persistence_rms_error_pct"]["z"][1]
    assert json.loads((out / "results.json").read_text()) == payload
    rows = list(csv.reader((out / "forecasts.csv").open()))
    assert rows[0][:3] == ["time", "z_mean_0.5s", "z_std_0.5s"] and rows[0][-2:] == ["quiescence_probability",
                                                                                        "quiescent_observed"]
    assert len(rows) == 601
    p = np.array([float(r[-2]) for r in rows[1:] if r[-2]])
    assert len(p) > 500 and np.all((p >= 0) & (p <= 1))
    assert "| 2 |" in (out / "error.md").read_text() and (out / "predict.png").stat().st_size > 1000


def test_persistence_row_is_persistence(tmp_path: Path, capsys) -> None:
    """predict --predictor persistence scores the same numbers as its persistence column."""
    source = _simulated_csv(tmp_path / "run.csv", 400)
    assert main(["predict", "--input", str(source), "--predictor", "persistence", "--horizons", "0.5,1", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["rms_error_pct"] == payload["persistence_rms_error_pct"]
    assert payload["rms_error_pct"]["z"][0] > 10.0   # noisy, moving: persistence is not exact


def test_a_record_without_the_ship_channels_is_forecast_as_it_is(tmp_path: Path, capsys) -> None:
    t = 0.1 * np.arange(800)
    write_record(tmp_path / "s.csv", t, np.sin(0.7 * t)[:, None], ["wave"])
    assert main(["predict", "--input", str(tmp_path / "s.csv"), "--predictor", "sinusoid", "--horizons", "1,5",
                 "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["channels"] == ["wave"] and not payload["moved_to_point"]
    assert max(payload["rms_error_pct"]["wave"]) < 1e-3          # a clean sinusoid is extrapolated exactly


def test_quiescence_probability() -> None:
    mean = np.zeros((3, 2))
    sure, observed = recorded.quiescence(mean, np.full((3, 2), 1e-9), np.array([[0.1, 0.2], [0.1, 0.9], [0.1, np.nan]]),
                                         0.5)
    np.testing.assert_allclose(sure, 1.0)
    np.testing.assert_array_equal(observed[:2], [1.0, 0.0])
    assert np.isnan(observed[2])
    one_sd, _ = recorded.quiescence(mean, np.array([[0.5, 0.25]] * 3), np.zeros((3, 2)), 0.5)
    np.testing.assert_allclose(one_sd, 0.682689492, rtol=1e-8)   # the wider forecast decides: +-1 sd


def _degrees_csv(path: Path) -> Path:
    write_record(path, 0.1 * np.arange(100), np.column_stack([np.zeros(100), np.full(100, 5.0), np.zeros(100)]),
                 ("heave", "pitch", "roll"))
    return path


@pytest.mark.parametrize("case, fragment", [
    ("missing", "cannot read the record"),
    ("degrees", "degrees"),
    ("text", "not a number"),
    ("short", "needs more than 300 s before its first forecast"),
    ("heave only", "predictor kalman needs the channels heave, pitch, roll"),
    ("vessel without kalman", "--vessel: only --predictor kalman uses a vessel model"),
    ("horizons", "multiples of the record's dt"),
    ("predictor", "invalid choice: 'oracle'"),
])
def test_bad_input_exits_2_with_one_line(case: str, fragment: str, tmp_path: Path, capsys) -> None:
    t = 0.1 * np.arange(200)
    good = tmp_path / "good.csv"
    write_record(good, t, np.column_stack([np.sin(t), 0.01 * np.sin(t), 0.01 * np.cos(t)]), ("heave", "pitch", "roll"))
    text = tmp_path / "text.csv"
    text.write_text("time,heave\n0,1\n0.1,abc\n")
    heave = tmp_path / "heave.csv"
    write_record(heave, t, np.sin(t)[:, None], ["heave"])
    argv = {
        "missing": ["--input", str(tmp_path / "nope.csv"), "--predictor", "persistence"],
        "degrees": ["--input", str(_degrees_csv(tmp_path / "deg.csv")), "--predictor", "persistence"],
        "text": ["--input", str(text), "--predictor", "persistence"],
        "short": ["--input", str(good), "--predictor", "autoregressive"],
        "heave only": ["--input", str(heave), "--predictor", "kalman"],
        "vessel without kalman": ["--input", str(good), "--predictor", "persistence", "--vessel", "dd963"],
        "horizons": ["--input", str(good), "--predictor", "persistence", "--horizons", "0.25"],
        "predictor": ["--input", str(good), "--predictor", "oracle"],
    }[case]
    assert main(["predict", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err, err


def test_unusable_out_exits_2_and_writes_nothing(tmp_path: Path, capsys) -> None:
    source = _simulated_csv(tmp_path / "run.csv", 200)
    (tmp_path / "file").write_text("someone's file\n")
    assert main(["predict", "--input", str(source), "--predictor", "persistence", "--out", str(tmp_path / "file")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err and "existing file" in err, err
    assert (tmp_path / "file").read_text() == "someone's file\n"
