"""``ship-env train`` with random seas: --sea-states LOW-HIGH, --hs LOW,HIGH, --peak-period LOW,HIGH."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from agents.cli import main
from agents.cli.args import sea_kwargs
from agents.cli.main import build_parser
from ship_env.sea import SeaState


def _kwargs(*argv: str) -> dict:
    args = build_parser(["train"]).parse_args(["train", "--algo", "ppo", "--out", "unused", *argv])
    return sea_kwargs(args)


def test_sea_states_span_the_codes_hs_and_peak_periods() -> None:
    seas = [SeaState.from_code(code) for code in (4, 5, 6, 7)]
    assert _kwargs("--sea-states", "4-7") == {
        "hs": (min(s.hs for s in seas), max(s.hs for s in seas)),
        "peak_period": (min(s.peak_period for s in seas), max(s.peak_period for s in seas)),
    }
    five = SeaState.from_code(5)
    assert _kwargs("--sea-states", "5") == {"hs": five.hs, "peak_period": five.peak_period}  # one code: fixed


def test_hs_and_peak_period_ranges_and_overrides() -> None:
    assert _kwargs("--hs", "1,5", "--peak-period", "6,12") == {"hs": (1.0, 5.0), "peak_period": (6.0, 12.0)}
    assert _kwargs("--sea-states", "4-7", "--hs", "2,4")["hs"] == (2.0, 4.0)
    assert _kwargs("--sea-state", "6", "--hs", "2,4") == {"hs": (2.0, 4.0), "peak_period": 12.4}
    assert _kwargs("--hs", "2") == {"hs": 2.0, "peak_period": SeaState.from_code(5).peak_period}
    assert _kwargs() == {}


@pytest.mark.parametrize(("argv", "fragment"), [
    (["--sea-states", "7-4"], "--sea-states '7-4': the first sea state must not exceed the second"),
    (["--sea-states", "3-10"], "--sea-states must be a sea state 1..9"),
    (["--sea-states", "x"], "--sea-states must be a sea state 1..9"),
    (["--hs", "5,1"], "--hs '5,1': LOW must be below HIGH"),
    (["--hs", "0,3"], "--hs must be a number or LOW,HIGH in (0, 20] m, got '0,3'"),
    (["--hs", "1,,3"], "--hs '1,,3': entry 2 of 3 is empty"),
    (["--hs", "1,2,3"], "--hs takes one number or LOW,HIGH"),
    (["--peak-period", "1,5"], "--peak-period must be a number or LOW,HIGH in [2, 25] s, got '1,5'"),
    (["--peak-period", "nan"], "--peak-period must be a number or LOW,HIGH in [2, 25] s"),
    (["--sea-state", "5", "--sea-states", "4-7"], "give --sea-state (one sea) or --sea-states (random seas)"),
])
def test_bad_ranges_exit_2_with_one_line(argv: list[str], fragment: str, tmp_path: Path, capsys) -> None:
    assert main(["train", "--algo", "ppo", "--timesteps", "64", "--out", str(tmp_path / "run"), *argv]) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "run").exists()


def test_other_subcommands_keep_one_sea(capsys) -> None:
    assert main(["benchmark", "--hs", "1,5", "--episodes", "1"]) == 2
    assert "--hs must be a positive number" in capsys.readouterr().err


@pytest.mark.slow
def test_train_on_random_seas_records_the_ranges(tmp_path: Path, capsys) -> None:
    out = tmp_path / "ppo"
    assert main(["train", "--algo", "ppo", "--timesteps", "256", "--n-envs", "4", "--eval-freq", "10000",
                 "--sea-states", "4-7", "--seed", "1", "--out", str(out), "--json"]) == 0
    capsys.readouterr()
    config = json.loads((out / "config.json").read_text())
    assert config["env_kwargs"]["hs"] == [1.88, 7.5] and config["env_kwargs"]["peak_period"][1] == 15.0
    # evaluate needs one sea for such a model, and says so
    assert main(["evaluate", "--model", str(out / "model.zip"), "--episodes", "2"]) == 2
    assert "trained on random seas" in capsys.readouterr().err
    assert main(["evaluate", "--model", str(out / "model.zip"), "--episodes", "2", "--sea-state", "6", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["results"][0]["episodes"] == 2
