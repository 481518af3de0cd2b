"""The ``ship-env`` command line (agents.cli): every subcommand's --help and --version, exit
status 2 and one line on stderr for bad arguments (sea states, empty list entries, output
locations checked before any work, a missing rl extra), the --json payloads and the files
--out writes, and train -> evaluate -> benchmark on a tiny budget (slow). Interrupts,
umask and the atomic output sets: tests/test_outputs.py."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from agents.cli import main
from agents.cli.main import SUBCOMMANDS, build_parser

CRANE = "CraneTransfer-v0"


# --------------------------------------------------------------------------- help and errors

def test_every_subcommand_has_help(capsys) -> None:
    for name in SUBCOMMANDS:
        with pytest.raises(SystemExit) as stop:
            main([name, "--help"])
        assert stop.value.code == 0
        assert "usage" in capsys.readouterr().out


def test_version(capsys) -> None:
    import ship_env

    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0 and capsys.readouterr().out == f"ship-env {ship_env.__version__}\n"


def test_version_in_a_child(child_env) -> None:
    import ship_env

    proc = subprocess.run([sys.executable, "-m", "agents.cli", "--version"], capture_output=True, text=True,
                          env=child_env)
    assert (proc.returncode, proc.stdout, proc.stderr) == (0, f"ship-env {ship_env.__version__}\n", "")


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
    # Sea states: the calm 0 has no waves to model, so the command line takes 1..9.
    (["predictability", "--sea-state", "0"], "--sea-state must be a sea state 1..9 (0, a calm sea, has no waves"),
    (["predictability", "--sea-state", "12"], "--sea-state must be a sea state 1..9"),
    (["export-model", "--sea-state", "0", "--out", "m.npz"], "--sea-state must be a sea state 1..9"),
    (["sensitivity", "--sea-state", "-1"], "--sea-state must be a sea state 1..9"),
    (["train", "--algo", "ppo", "--sea-state", "0", "--out", "x"], "--sea-state must be a sea state 1..9"),
    (["benchmark", "--sea-state", "10"], "--sea-state must be a sea state 1..9"),
    (["benchmark", "--sea-states", "4,0"], "--sea-states must be a sea state 1..9"),
    (["benchmark", "--nominal-sea-state", "0", "--predictor", "adaptive"], "--nominal-sea-state must be a sea state"),
    (["benchmark", "--nominal-sea-state", "12", "--predictor", "adaptive"], "--nominal-sea-state must be a sea state"),
    # Empty entries of a list are refused, naming the option and the entry.
    (["benchmark", "--sea-states", "4,,5"], "--sea-states '4,,5': entry 2 of 3 is empty"),
    (["benchmark", "--sea-states", "4,5,"], "--sea-states '4,5,': entry 3 of 3 is empty"),
    (["benchmark", "--headings", ",90"], "--headings ',90': entry 1 of 2 is empty"),
    (["benchmark", "--speeds", ""], "--speeds '': the list is empty"),
    (["benchmark", "--agents", "immediate,,oracle"], "--agents 'immediate,,oracle': entry 2 of 3 is empty"),
    (["benchmark", "--agents", "oracle;;predictive:k=2"], "--agents 'oracle;;predictive:k=2': entry 2 of 3"),
    (["benchmark", "--agents", "predictive:k=2,,pad_s=1"], "predictive's parameters have an empty entry"),
    (["predictability", "--noise-sweep", "1,,2", "--measure", "heave"], "--noise-sweep '1,,2': entry 2 of 3 is empty"),
    (["predictability", "--noise-sweep", "", "--measure", "heave"], "--noise-sweep '': the list is empty"),
    (["predictability", "--measure", "heave,,pitch"], "--measure 'heave,,pitch': entry 2 of 3 is empty"),
    (["export-model", "--measure", "heave,", "--out", "m.npz"], "--measure 'heave,': entry 2 of 2 is empty"),
    (["sensitivity", "--measure", " ,heave"], "--measure ' ,heave': entry 1 of 2 is empty"),
])
def test_bad_arguments_exit_2_with_one_line(argv: list[str], fragment: str, capsys) -> None:
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.endswith("\n") and captured.err.count("\n") == 1, captured.err
    assert fragment in captured.err and "Traceback" not in captured.err


def test_sea_state_messages_name_sea_state() -> None:
    """The Python argument is still ``code``; the message names what users call it."""
    from ship_env.sea import SeaState

    with pytest.raises(ValueError, match=r"^sea_state = 12 is not a sea state; valid sea states: integers 1\.\.9 "
                                         r"\(and 0 for a calm sea, which has no waves to model\)$"):
        SeaState.from_code(code=12)
    assert SeaState.from_code(code=0).is_calm


# A location for output that cannot be used, per kind; {tmp} is the test's directory,
# which holds a regular file 'file'.
UNUSABLE = {
    "existing file": ("{tmp}/file", "is an existing file"),
    "under a file": ("{tmp}/file/out", "{tmp}/file is a file, not a directory"),
    "in /proc": ("/proc/ship-env-out", "cannot write in /proc"),
}
# Each command that writes, with enough work that running it would take seconds.
WRITERS = {
    "benchmark": ["benchmark", "--episodes", "200", "--out"],
    "predictability": ["predictability", "--records", "200", "--out"],
    "sensitivity": ["sensitivity", "--out"],
    "sensitivity --adaptive": ["sensitivity", "--adaptive", "--out"],
    "train": ["train", "--algo", "ppo", "--timesteps", "100000", "--out"],
}


@pytest.mark.parametrize("kind", UNUSABLE)
@pytest.mark.parametrize("command", WRITERS)
def test_unusable_out_exits_2_before_any_work(command: str, kind: str, tmp_path: Path, capsys) -> None:
    (tmp_path / "file").write_text("someone's file\n")
    path, fragment = (text.format(tmp=tmp_path) for text in UNUSABLE[kind])
    build_parser([WRITERS[command][0]])  # its imports, so that the clock measures the run only
    started = time.perf_counter()
    assert main([*WRITERS[command], path]) == 2
    assert time.perf_counter() - started < 1.0  # the check comes before the work
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"ship-env: error: --out {path}: ") and fragment in err, err
    assert (tmp_path / "file").read_text() == "someone's file\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


@pytest.mark.parametrize("kind", ["existing directory", "under a file", "in /proc"])
def test_export_model_unusable_out_exits_2(kind: str, tmp_path: Path, capsys) -> None:
    (tmp_path / "file").write_text("x")
    (tmp_path / "dir.npz").mkdir()
    path = {"existing directory": tmp_path / "dir.npz", "under a file": tmp_path / "file" / "m.npz",
            "in /proc": Path("/proc/m.npz")}[kind]
    assert main(["export-model", "--out", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"ship-env: error: --out {path}: "), err


def test_missing_rl_extra_exits_2_with_its_message(monkeypatch, tmp_path: Path, capsys) -> None:
    """In-process (tests/test_packaging.py runs the commands without the extra installed)."""
    from agents import training

    def train(*args, **kwargs):
        raise training.MissingExtraError('train needs the rl extra: pip install "ship-motion-gym[rl]"')

    monkeypatch.setattr(training, "train", train)
    assert main(["train", "--algo", "ppo", "--out", str(tmp_path / "run")]) == 2
    assert capsys.readouterr().err == 'ship-env: error: train needs the rl extra: pip install "ship-motion-gym[rl]"\n'
    assert list(tmp_path.iterdir()) == []  # the run's temporary directory is gone too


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
    assert config["algo"] == "ppo" and config["predictor"] is None and config["seed"] == 3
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
