"""ship_env.studies.forecasting and ``ship-env forecast-benchmark``: same records, scores, the bound, errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from agents.cli import main
from ship_env.studies import forecasting as study

HORIZONS = (0.5, 2.0, 5.0)


def test_measured_records_do_not_depend_on_the_predictor_setting() -> None:
    """The truth and the sensor draws come from the env's generator only: every row sees the same samples."""
    settings = [{"predictor": "kalman", "filter_design": "true"}, {"predictor": "kalman", "filter_design": "nominal"},
                {"predictor": "none"}]
    runs = [study.simulate("ideal", 2, 150, 3, horizons=HORIZONS, **s) for s in settings]
    for other in runs[1:]:
        assert np.array_equal(other.measured, runs[0].measured)
        assert np.array_equal(other.true_future, runs[0].true_future)
    # ... and they are records, not constants: a different seed draws different ones.
    assert not np.array_equal(study.simulate("ideal", 2, 150, 4, horizons=HORIZONS).measured, runs[0].measured)
    # The forecasts do differ between settings (the check above is not vacuous).
    assert not np.array_equal(runs[0].mean, runs[2].mean)


@pytest.mark.slow
def test_the_adaptive_bank_sees_the_same_records() -> None:
    """The ideal world's kalman-estimated row (the bank over modal frequencies; its first build is slow)."""
    kalman = study.simulate("ideal", 2, 100, 3, predictor="kalman", filter_design="true")
    adaptive = study.simulate("ideal", 2, 100, 3, predictor="adaptive")
    assert np.array_equal(kalman.measured, adaptive.measured)
    assert np.array_equal(kalman.true_future, adaptive.true_future)
    assert not np.array_equal(kalman.mean, adaptive.mean)


@pytest.mark.slow
def test_realistic_records_do_not_depend_on_the_predictor_setting() -> None:
    kalman = study.simulate("realistic", 2, 100, 1, horizons=HORIZONS, predictor="kalman", filter_design="true")
    optimal = study.simulate("realistic", 2, 100, 1, horizons=HORIZONS, predictor="wiener", filter_design="true",
                             calibrate=False)
    assert np.array_equal(kalman.measured, optimal.measured)
    assert np.array_equal(kalman.true_future, optimal.true_future)


def test_point_channels_are_the_motion_cores_z() -> None:
    """z = heave - x pitch + y roll is the core's own task-point z (checked on its truth without noise)."""
    from ship_env.envs.config import TaskConfig
    from ship_env.motion import deck_motion
    from ship_env.vessels.particulars import FLIGHT_DECK_SPOT
    import dataclasses

    config = dataclasses.replace(TaskConfig(world="ideal").motion_config(FLIGHT_DECK_SPOT), noise_scale=0.0)
    motion = deck_motion(config, 2)
    motion.reset([np.random.default_rng([0, i]) for i in range(2)])
    for _ in range(30):
        y = np.asarray(motion.measured_now)
        fed = study.point_channels(y[:, 0], y[:, 1], y[:, 2], config.point)
        true = np.asarray(motion.true_now)
        np.testing.assert_allclose(fed[:, 0], true[:, 0], atol=1e-12 * np.abs(true[:, 0]).max())
        motion.step()


def test_scores_are_the_errors_against_the_true_future() -> None:
    """The persistence row recomputed by hand from the same records."""
    from predictors import Persistence

    payload = study.forecast_benchmark("ideal", horizons=HORIZONS, n_envs=2, steps=200, warmup=5.0, seed=2,
                                       predictors=["persistence"])
    records = study.simulate("ideal", 2, 250, 2, horizons=HORIZONS, predictor="kalman", filter_design="true")
    fed = study.point_channels(*(records.measured[..., j] for j in range(3)), records.point)
    sq = np.zeros((len(HORIZONS), 3))
    inside = np.zeros((len(HORIZONS), 3))
    for i in range(2):
        forecast = Persistence(0.1, study.RECORD_CHANNELS, HORIZONS, study.OUTPUTS).run(fed[i])
        err = records.true_future[i, 50:] - forecast.mean[50:]
        sq += (err**2).sum(axis=0)
        inside += (np.abs(err) < forecast.std[50:]).sum(axis=0)
    power = (records.true_now[:, 50:] ** 2).mean(axis=1).mean(axis=0)
    expected = 100.0 * np.sqrt(sq / 400 / power)
    rows = {(r["predictor"], r["channel"]): r for r in payload["rows"]}
    for j, channel in enumerate(study.OUTPUTS):
        np.testing.assert_allclose(rows["persistence", channel]["rms_error_pct"], expected[:, j], atol=0.006)
        np.testing.assert_allclose(rows["persistence", channel]["coverage_1sd"], 100.0 * inside[:, j] / 400,
                                   atol=0.006)


def test_no_predictor_beats_the_bound_beyond_sampling_error() -> None:
    payload = study.forecast_benchmark("ideal", horizons=HORIZONS, n_envs=4, steps=600, warmup=180.0, seed=5,
                                       predictors=["kalman-nominal", "persistence", "identified-kalman"])
    rows = [r for r in payload["rows"] if r["predictor"] != "bound"]
    assert {r["predictor"] for r in rows} == {"kalman-nominal", "persistence", "identified-kalman"}
    for row in rows:
        gap = np.array(row["gap_to_bound_pct"])
        se = np.array(row["gap_se_pct"])
        assert np.all(gap >= -3.0 * se - 0.05), (row["predictor"], row["channel"], gap, se)
    # The bound is a real line to be measured against: persistence is far above it at 2 s.
    z = {r["predictor"]: r for r in payload["rows"] if r["channel"] == "z"}
    assert z["persistence"]["rms_error_pct"][1] > 3 * z["bound"]["rms_error_pct"][1]
    assert payload["rows"][0]["source"].startswith("kalman-matched")


def test_cli_json_keys_and_out_files(tmp_path: Path, capsys) -> None:
    out = tmp_path / "fb"
    code = main(["forecast-benchmark", "--envs", "2", "--steps", "100", "--warmup", "30", "--horizons", "0.5,2",
                 "--predictors", "persistence,sinusoid", "--out", str(out), "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    payload = json.loads(captured.out)
    assert payload["horizons_s"] == [0.5, 2.0]
    assert {r["predictor"] for r in payload["rows"]} == {"bound", "persistence", "sinusoid"}
    for row in payload["rows"]:
        assert {"predictor", "world", "vessel", "channel", "rms_error_pct", "coverage_1sd", "coverage_2sd"} <= set(row)
        assert row["world"] == "ideal" and row["channel"] in ("z", "roll", "pitch")
        for key in ("rms_error_pct", "coverage_1sd", "coverage_2sd"):
            assert len(row[key]) == 2 and all(isinstance(v, float) for v in row[key])
        assert all(c1 <= c2 for c1, c2 in zip(row["coverage_1sd"], row["coverage_2sd"]))
    assert json.loads((out / "results.json").read_text()) == payload
    assert "| persistence |" in (out / "table.md").read_text()
    assert (out / "forecast_error.png").stat().st_size > 1000


@pytest.mark.parametrize("argv, fragment", [
    (["--predictors", "oracle"], "--predictors: unknown predictor 'oracle'"),
    (["--predictors", "persistence,,sinusoid"], "entry 2 of 3 is empty"),
    (["--horizons", "0.55"], "--horizons must be multiples of 0.1 s"),
    (["--horizons", "2,1"], "--horizons must be positive and strictly increasing"),
    (["--envs", "0"], "--envs must be a positive whole number"),
    (["--warmup", "-1"], "--warmup must be a number of seconds >= 0"),
    (["--world", "stormy"], "invalid choice: 'stormy'"),
    (["--vessel", "no-such-ship"], "--vessel"),
    (["--warmup", "10", "--predictors", "identified-kalman", "--steps", "10"], "shorter than the 180 s"),
])
def test_cli_bad_input_exits_2_with_one_line(argv: list[str], fragment: str, capsys) -> None:
    assert main(["forecast-benchmark", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err, err


@pytest.mark.slow
def test_a_trained_learned_predictor_joins_as_a_row(tmp_path: Path) -> None:
    """The hook for predictors.learned: a (barely) trained GRU, fed the channels it was trained on."""
    pytest.importorskip("torch")
    from predictors.learned import train_network

    records = study.simulate("ideal", 2, 400, 9, horizons=HORIZONS)
    model = train_network(records.measured, records.true_now, dt=0.1, channels=("heave", "pitch", "roll"),
                          outputs=study.OUTPUTS, horizons=HORIZONS, hidden=4, warmup_steps=20, window_steps=40,
                          batch=2, iterations=2, seed=0)
    model.save(tmp_path / "gru")
    payload = study.forecast_benchmark("ideal", horizons=HORIZONS, n_envs=2, steps=100, warmup=5.0, seed=1,
                                       predictors=["persistence"], learned=tmp_path / "gru")
    rows = {(r["predictor"], r["channel"]): r for r in payload["rows"]}
    assert set(rows) == {(p, c) for p in ("bound", "persistence", "learned") for c in study.OUTPUTS}
    assert all(np.isfinite(rows["learned", "z"]["rms_error_pct"]))
    with pytest.raises(ValueError, match="warm-up"):
        study.forecast_benchmark("ideal", horizons=HORIZONS, n_envs=1, steps=10, warmup=1.0,
                                 predictors=["persistence"], learned=tmp_path / "gru")


def test_unusable_out_exits_2_before_any_work(tmp_path: Path, capsys) -> None:
    import time

    (tmp_path / "file").write_text("someone's file\n")
    started = time.perf_counter()
    assert main(["forecast-benchmark", "--envs", "64", "--out", str(tmp_path / "file")]) == 2
    assert time.perf_counter() - started < 2.0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err and "existing file" in err, err
    assert (tmp_path / "file").read_text() == "someone's file\n"


@pytest.mark.slow
def test_no_predictor_beats_the_realistic_bound_beyond_sampling_error() -> None:
    """The realistic world's bound is predictor='wiener' for the true sea: a different computation from every row."""
    payload = study.forecast_benchmark("realistic", horizons=HORIZONS, n_envs=3, steps=600, warmup=180.0, seed=8,
                                       predictors=["kalman-matched", "persistence", "identified-kalman"])
    assert payload["rows"][0]["predictor"] == "bound" and "optimal" in payload["rows"][0]["source"]
    for row in payload["rows"][3:]:
        gap, se = np.array(row["gap_to_bound_pct"]), np.array(row["gap_se_pct"])
        assert np.all(gap >= -3.0 * se - 0.05), (row["predictor"], row["channel"], gap, se)
        assert np.any(gap > 0.5)    # and the bound is below them, not level by construction
