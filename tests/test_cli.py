"""The ``ship-env`` command line (agents.cli): every subcommand's --help, exit status 2 and
one line on stderr for bad arguments, the --json payloads and the files --out writes, and
train -> evaluate -> benchmark on a tiny budget (slow)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from agents.cli import main
from agents.cli.main import SUBCOMMANDS

CRANE = "CraneTransfer-v0"


# --------------------------------------------------------------------------- help and errors

def test_every_subcommand_has_help(capsys) -> None:
    for name in SUBCOMMANDS:
        with pytest.raises(SystemExit) as stop:
            main([name, "--help"])
        assert stop.value.code == 0
        assert "usage" in capsys.readouterr().out


def test_console_script_reports_without_traceback() -> None:
    proc = subprocess.run([sys.executable, "-m", "agents.cli", "predictability", "--peak-period", "abc"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "--peak-period" in proc.stderr


@pytest.mark.parametrize("argv, fragment", [
    (["no-such-command"], "invalid choice"),
    (["predictability", "--group", "surge"], "--group"),
    (["predictability", "--hs", "-1"], "--hs"),
    (["predictability", "--measure", "roll"], "measure"),
    (["predictability", "--records", "0"], "--records"),
    (["predictability", "--speed", "40"], "speed"),
    (["export-model", "--out", "model.txt"], "--out"),
    (["sensitivity", "--measure", "full-state"], "full-state"),
    (["sensitivity", "--measure", "foo"], "'foo' is not an output"),
    (["sensitivity", "--noise", "0"], "--noise"),
    (["sensitivity", "--group", "surge"], "--group"),
    (["sensitivity", "--records", "4"], "--adaptive only"),
    (["sensitivity", "--hs", "-1"], "--hs"),
    (["sensitivity", "--adaptive", "--duration", "10"], "duration_s"),
    (["sensitivity", "--adaptive", "--swell-hs", "1"], "--swell-hs"),
    (["benchmark", "--episodes", "0"], "--episodes"),
    (["benchmark", "--agents", "foo"], "unknown agent"),
    (["benchmark", "--agents", "predictive:k=-1", "--sea-states", "5", "--episodes", "1", "--no-plots"], "k = -1"),
    (["benchmark", "--sea-states", "5,x"], "--sea-states"),
    (["benchmark", "--sea-state", "5", "--sea-states", "4,5"], "not both"),
    (["benchmark", "--model", "nofile"], "NAME=FILE"),
    (["benchmark", "--model", "m=/nonexistent.zip"], "no such file"),
    (["benchmark", "--env", "Pendulum-v1"], "--env"),
    (["benchmark", "--nominal-sea-state", "5"], "needs --predictor adaptive"),
    (["benchmark", "--env", CRANE, "--episodes", "1", "--no-plots", "--hook", "semisub", "--speed", "3"],
     "speeds must be 0"),
    (["benchmark", "--env", CRANE, "--episodes", "1", "--no-plots", "--hook", "semisub", "--env", "ShipLanding-v0"],
     "CraneTransfer-v0 only"),
    (["train", "--algo", "a2c", "--out", "x"], "--algo"),
    (["train", "--algo", "dqn", "--continuous", "--out", "x"], "dqn needs Discrete"),
    (["train", "--algo", "sac", "--env", CRANE, "--out", "x"], "continuous"),
    (["evaluate", "--model", "/nonexistent.zip"], "no such file"),
])
def test_bad_arguments_exit_2_with_one_line(argv: list[str], fragment: str, capsys) -> None:
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.endswith("\n") and captured.err.count("\n") == 1, captured.err
    assert fragment in captured.err and "Traceback" not in captured.err


# --------------------------------------------------------------------------- predictability, export-model

def test_predictability_json_keys(capsys) -> None:
    assert main(["predictability", "--records", "2", "--duration", "20", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert {"horizons_s", "theory_pct", "monte_carlo_pct", "model"} <= set(payload)
    assert set(payload["theory_pct"]) == {"heave", "pitch"}
    assert len(payload["theory_pct"]["heave"]) == len(payload["horizons_s"])
    assert payload["model"]["states"] == 15 and payload["model"]["dt"] == 0.1
    fit = payload["model"]["sea_filter_fit"]  # the papers' filter matches Hs and the peak
    assert abs(fit["hs_error"]) < 0.005 and abs(fit["peak_error"]) < 0.01
    assert fit["hs_target"] == pytest.approx(3.048, rel=1e-6)


def test_predictability_writes_plot_table_and_json(tmp_path: Path, capsys) -> None:
    out = tmp_path / "pred"
    assert main(["predictability", "--group", "sway-roll-yaw", "--measure", "sway,roll,yaw", "--records", "2",
                 "--duration", "20", "--noise-sweep", "1,7", "--out", str(out)]) == 0
    assert (out / "predictability.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    payload = json.loads((out / "predictability.json").read_text())
    assert set(payload["theory_pct"]) == {"sway", "roll", "yaw"}
    assert [row["noise"] for row in payload["noise_sweep"]] == [1.0, 7.0]
    assert "| T (s) |" in capsys.readouterr().out


@pytest.mark.parametrize("group, motions", [("semisub", ["heave", "pitch"]),
                                            ("relative", ["relative_z", "ship_spot_z", "rig_hook_z"])])
def test_predictability_semisub_and_relative_groups(group: str, motions: list[str], capsys) -> None:
    code = main(["predictability", "--group", group, "--json", "--records", "2", "--duration", "30",
                 "--horizon", "4"])
    assert code == 0
    payload = json.loads(capsys.readouterr().out)
    for key in ("group", "measure", "horizons_s", "theory_pct", "monte_carlo_pct", "model", "theory_curve"):
        assert key in payload
    assert payload["group"] == group and sorted(payload["theory_pct"]) == sorted(motions)
    assert payload["model"]["speed"] == 0.0


def test_export_model_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "hp.npz"
    assert main(["export-model", "--group", "heave-pitch", "--measure", "heave,pitch", "--out", str(path)]) == 0
    data = np.load(path)
    A, B, C = data["A"], data["B"], data["C"]
    names = list(data["output_names"])
    assert {"wave_elevation", "heave", "pitch"} <= set(names)
    assert A.shape == (15, 15) and B.shape == (15, 1) and C.shape[1] == 15
    assert data["H"].shape == (2, 15) and data["R"].shape == (2, 2) and float(data["dt"]) == 0.1
    # Anyone's own check: the wave elevation's stationary variance from (A, B, C) is Hs^2 / 16.
    from scipy.linalg import solve_continuous_lyapunov

    P = solve_continuous_lyapunov(A, -B @ B.T)
    row = C[names.index("wave_elevation")]
    assert 4 * np.sqrt(row @ P @ row) == pytest.approx(float(data["hs"]), rel=1e-3)


# --------------------------------------------------------------------------- sensitivity

def test_sensitivity_json_is_the_study_payload(capsys) -> None:
    """--json prints the default study's payload (its keys: tests/test_sensitivity.py)."""
    from ship_env.studies import sensitivity as study

    assert main(["sensitivity", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload == json.loads(json.dumps(study.sensitivity().to_json()))


@pytest.mark.slow
def test_sensitivity_writes_plots(tmp_path: Path, capsys) -> None:
    from ship_env.studies import sensitivity as study

    assert main(["sensitivity", "--out", str(tmp_path)]) == 0
    for parameter in study.PARAMETERS:
        assert (tmp_path / f"sensitivity_{parameter}.png").stat().st_size > 1000
    assert "modal_frequency" in (tmp_path / "sensitivity.md").read_text()


# --------------------------------------------------------------------------- benchmark

def test_benchmark_json(tmp_path: Path, capsys) -> None:
    code = main(["benchmark", "--sea-states", "5", "--episodes", "4", "--agents", "immediate,predictive",
                 "--out", str(tmp_path), "--no-plots", "--json"])
    out = capsys.readouterr().out
    assert code == 0
    payload = json.loads(out)  # exactly one JSON object on stdout
    assert [r["agent"] for r in payload["results"]] == ["immediate", "predictive"]
    assert payload["results"][0]["sea"]["hs"] == 3.048


def test_benchmark_adaptive_predictor(tmp_path: Path, capsys) -> None:
    code = main(["benchmark", "--sea-states", "6", "--episodes", "3", "--agents", "predictive",
                 "--predictor", "adaptive", "--nominal-sea-state", "5", "--out", str(tmp_path), "--no-plots", "--json"])
    payload = json.loads(capsys.readouterr().out)
    assert code == 0 and payload["config"]["predictor"] == "adaptive"
    assert payload["config"]["env_kwargs"]["nominal_sea"] == 5


def test_benchmark_crane_on_the_semisub(tmp_path: Path, capsys) -> None:
    code = main(["benchmark", "--env", CRANE, "--hook", "semisub", "--sea-states", "5", "--episodes", "3",
                 "--agents", "non-predictive,predictive", "--out", str(tmp_path), "--no-plots", "--json"])
    captured = capsys.readouterr()
    assert code == 0 and "speed 0" in captured.err
    payload = json.loads(captured.out)
    assert {"env", "config", "results"} <= set(payload)
    assert payload["config"]["env_kwargs"] == {"hook": "semisub"}
    assert [r["agent"] for r in payload["results"]] == ["non-predictive", "predictive"]
    assert all(r["sea"]["speed"] == 0.0 and r["episodes"] == 3 for r in payload["results"])


# --------------------------------------------------------------------------- train, evaluate (slow)

@pytest.mark.slow
def test_train_evaluate_benchmark_tiny(tmp_path: Path, capsys) -> None:
    out = tmp_path / "ppo"
    assert main(["train", "--algo", "ppo", "--timesteps", "512", "--n-envs", "4", "--eval-freq", "256",
                 "--eval-episodes", "2", "--checkpoint-freq", "256", "--seed", "3", "--out", str(out), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    config = json.loads((out / "config.json").read_text())
    assert config["algo"] == "ppo" and config["predictor"] == "kalman" and config["seed"] == 3
    assert (out / "model.zip").exists() and (out / "evaluations.npz").exists() and list((out / "checkpoints").iterdir())
    assert payload["model"].endswith("model.zip")
    assert main(["evaluate", "--model", str(out / "model.zip"), "--episodes", "4", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["results"]
    assert rows[0]["agent"] == "ppo" and rows[0]["episodes"] == 4
    assert main(["benchmark", "--sea-states", "5", "--episodes", "3", "--agents", "immediate", "--model",
                 f"mine={out / 'model.zip'}", "--out", str(tmp_path / "b"), "--no-plots", "--json"]) == 0
    assert [r["agent"] for r in json.loads(capsys.readouterr().out)["results"]] == ["immediate", "mine"]


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["dqn", "sac"])
def test_train_dqn_and_sac(algo: str, tmp_path: Path, capsys) -> None:
    out = tmp_path / algo
    assert main(["train", "--algo", algo, "--timesteps", "256", "--n-envs", "2", "--eval-freq", "10000",
                 "--out", str(out), "--json"]) == 0
    config = json.loads((out / "config.json").read_text())
    err = capsys.readouterr().err
    if algo == "sac":  # set automatically, and said
        assert config["env_kwargs"]["continuous"] is True and "continuous=True" in err
    assert main(["evaluate", "--model", str(out / "model.zip"), "--episodes", "2", "--json"]) == 0
