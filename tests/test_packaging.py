"""The front door: what the distribution declares, and what its core install runs.

The core install (no extras) must run the envs, the predictors, ``ship-env
predictability`` and the rule-agent benchmark; training and loading models need the
``rl`` extra and say so in one line. Nothing is uninstalled to test that: child
processes get a ``sitecustomize`` on PYTHONPATH whose meta-path finder makes ``import
torch`` and ``import stable_baselines3`` fail, as they would without the extra.
"""

from __future__ import annotations

import importlib.metadata
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import ship_env
from agents.training import MissingExtraError

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
PROJECT = PYPROJECT["project"]

#: The rl extra's modules, made unimportable in the child processes.
BLOCKED = ("torch", "stable_baselines3")
BLOCKER = f'''\
import sys

class _NoExtra:
    """Meta-path finder: the rl extra's modules are not installed."""
    BLOCKED = {BLOCKED!r}

    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in self.BLOCKED:
            raise ModuleNotFoundError(f"No module named {{name!r}} (blocked by the test)", name=name)
        return None

sys.meta_path.insert(0, _NoExtra())
'''


@pytest.fixture
def core_env(tmp_path, child_env) -> dict[str, str]:
    """Child-process environment in which torch and stable_baselines3 cannot be imported."""
    folder = tmp_path / "no_rl_extra"
    folder.mkdir()
    (folder / "sitecustomize.py").write_text(BLOCKER)
    return {**child_env, "PYTHONPATH": f"{folder}:{child_env['PYTHONPATH']}"}


def _run(args: list[str], env: dict[str, str], cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(args, env=env, cwd=cwd, capture_output=True, text=True, timeout=timeout)


# --------------------------------------------------------------------------- the core install

CORE_LIBRARY = f'''
import sys
try:
    import torch
except ModuleNotFoundError:
    pass
else:
    raise SystemExit("the blocker is not active")

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

import ship_env
import predictors
from agents import benchmark, rules, training, zoo

for env_id in ("ShipLanding-v0", "CraneTransfer-v0"):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    venv = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    venv.step(np.zeros(3, dtype=np.int64))
loaded = sorted(m for m in sys.modules if m.partition(".")[0] in {BLOCKED!r})
assert not loaded, loaded
print("core ok")
'''


@pytest.mark.slow
def test_core_library_runs_without_the_rl_extra(python, core_env, tmp_path) -> None:
    """import ship_env, the env checker on both envs, the vector envs, and every agents
    module the benchmark and the CLI's study commands import: none needs torch or SB3."""
    done = _run([python, "-c", CORE_LIBRARY], core_env, tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "core ok" in done.stdout


@pytest.mark.slow
def test_core_commands_run_without_the_rl_extra(python, core_env, tmp_path) -> None:
    """ship-env benchmark (rule agents) and ship-env predictability --json, tiny settings."""
    bench = _run([python, "-m", "agents.cli", "benchmark", "--episodes", "2", "--sea-states", "5", "--no-plots",
                  "--json", "--out", str(tmp_path / "bench")], core_env, tmp_path)
    assert bench.returncode == 0, bench.stderr[-3000:]
    results = json.loads(bench.stdout)["results"]
    assert {row["agent"] for row in results} == {"immediate", "non-predictive", "predictive", "oracle"}
    pred = _run([python, "-m", "agents.cli", "predictability", "--records", "2", "--duration", "60", "--json",
                 "--out", str(tmp_path / "pred")], core_env, tmp_path)
    assert pred.returncode == 0, pred.stderr[-3000:]
    assert "heave" in json.loads(pred.stdout)["theory_pct"]


LIBRARY_ERRORS = '''
from pathlib import Path
from agents.training import MissingExtraError, TrainConfig, load_model, train

def one_line(call):
    try:
        call()
    except MissingExtraError as error:
        message = str(error)
        assert "\\n" not in message and isinstance(error, ImportError), message
        print(message)
    else:
        raise SystemExit("no MissingExtraError")

model = Path("model.zip")
model.write_bytes(b"not read: the extra is checked first")
one_line(lambda: train(TrainConfig(algo="ppo", timesteps=64), Path("run")))
one_line(lambda: load_model(model))
def import_adapter():
    import ship_env.envs.sb3
one_line(import_adapter)
'''


@pytest.mark.slow
def test_missing_extra_error_names_the_extra(python, core_env, tmp_path) -> None:
    """train(), load_model() (evaluate, benchmark --model) and the SB3 adapter raise
    MissingExtraError: an ImportError whose one-line message says what to install."""
    done = _run([python, "-c", LIBRARY_ERRORS], core_env, tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.splitlines()
    assert [line.split(" needs ")[0] for line in lines] == ["train", "loading a trained model", "ship_env.envs.sb3"]
    for line in lines:
        assert f'the rl extra (stable_baselines3, torch): pip install "{ship_env.DISTRIBUTION}[rl]"' in line


# Whether agents/cli/main.py reports MissingExtraError as a one-line error (exit 2) yet:
# that catch is the command-line engineer's change; until it lands this test is an
# expected failure, and a strict one, so it starts counting the moment main.py has it.
_CLI_CATCHES = "MissingExtraError" in (ROOT / "agents" / "cli" / "main.py").read_text()


@pytest.mark.slow
@pytest.mark.xfail(not _CLI_CATCHES, strict=True,
                   reason="needs agents/cli/main.py to catch MissingExtraError (one line, exit 2)")
def test_rl_commands_exit_2_naming_the_extra(python, core_env, tmp_path) -> None:
    """ship-env train / evaluate / benchmark --model without the extra: exit status 2 and
    exactly one stderr line naming the rl extra, no traceback."""
    model = tmp_path / "model.zip"
    model.write_bytes(b"never read")
    commands = [
        ["train", "--algo", "ppo", "--timesteps", "64", "--out", str(tmp_path / "run")],
        ["evaluate", "--model", str(model), "--episodes", "1"],
        ["benchmark", "--model", f"m={model}", "--episodes", "1", "--sea-states", "5", "--no-plots",
         "--out", str(tmp_path / "bench")],
    ]
    for command in commands:
        done = _run([python, "-m", "agents.cli", *command], core_env, tmp_path)
        lines = done.stderr.strip().splitlines()
        assert done.returncode == 2 and len(lines) == 1, (command, done.returncode, done.stderr[-2000:])
        assert "rl extra" in lines[0] and f'pip install "{ship_env.DISTRIBUTION}[rl]"' in lines[0], lines[0]


# --------------------------------------------------------------------------- what the distribution declares

def test_distribution_name_and_version_in_one_place() -> None:
    """pyproject.toml's name is ship_env.DISTRIBUTION (not PyPI's unrelated ship-env), its
    version is what the installed metadata and ship_env.__version__ say."""
    assert PROJECT["name"] == ship_env.DISTRIBUTION == "ship-motion-gym"
    assert importlib.metadata.version(ship_env.DISTRIBUTION) == PROJECT["version"] == ship_env.__version__
    assert PROJECT["scripts"]["ship-env"] == "agents.cli:main"  # the command keeps its name


def test_version_from_a_source_tree_without_metadata(python, child_env, tmp_path) -> None:
    """Running from a checkout that was never installed: __version__ from pyproject.toml."""
    folder = tmp_path / "no_metadata"
    folder.mkdir()
    (folder / "sitecustomize.py").write_text(
        "import importlib.metadata as m\n"
        "_real = m.version\n"
        "def version(name):\n"
        "    if name == 'ship-motion-gym':\n"
        "        raise m.PackageNotFoundError(name)\n"
        "    return _real(name)\n"
        "m.version = version\n")
    env = {**child_env, "PYTHONPATH": f"{folder}:{child_env['PYTHONPATH']}"}
    code = ("import importlib.metadata as m, ship_env\n"
            "try:\n    m.version('ship-motion-gym')\nexcept m.PackageNotFoundError:\n    print(ship_env.__version__)\n")
    done = _run([python, "-c", code], env, tmp_path, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == PROJECT["version"]


def test_extras_split_core_from_rl() -> None:
    """torch and stable-baselines3 only in the rl extra; make install installs dev and rl (and bem)."""
    def names(requirements: list[str]) -> set[str]:
        return {r.split(";")[0].split("[")[0].split("<")[0].split(">")[0].split("=")[0].strip().lower()
                for r in requirements}

    core = names(PROJECT["dependencies"])
    extras = PROJECT["optional-dependencies"]
    assert not core & {"torch", "stable-baselines3"}, core
    assert {"torch", "stable-baselines3"} <= names(extras["rl"])
    assert {"rl-zoo3", "requests", "torchrl"} <= names(extras["dev"])
    makefile = (ROOT / "Makefile").read_text()
    assert 'pip install -q -e ".[dev,rl,bem]"' in makefile and "TORCH_SPEC ?= torch==2.13.0" in makefile
    # The installed metadata says the same (Requires-Dist with the extra markers).
    requires = importlib.metadata.requires(ship_env.DISTRIBUTION) or []
    for name in ("torch", "stable-baselines3"):
        assert all('extra == "rl"' in r for r in requires if names([r]) == {name}), requires


def test_licence_file_matches_the_declared_licence() -> None:
    """MIT in pyproject (an SPDX expression, so no licence classifier beside it) and in
    LICENSE, with the project's copyright holder and the shipped MSS data's notice."""
    text = (ROOT / "LICENSE").read_text()
    assert PROJECT["license"] == "MIT" and PROJECT["license-files"] == ["LICENSE"]
    assert text.startswith("MIT License\n\nCopyright (c) ") and "the ship-env authors" in text.splitlines()[2]
    assert "Permission is hereby granted, free of charge" in text
    assert "ship_env/data/s175.mat" in text and "Copyright (c) 2004 Thor I. Fossen" in text
    assert not [c for c in PROJECT["classifiers"] if c.startswith("License ::")]
    metadata = importlib.metadata.metadata(ship_env.DISTRIBUTION)
    assert metadata["License-Expression"] == "MIT" and "LICENSE" in metadata.get_all("License-File")
    assert f"Programming Language :: Python :: {sys.version_info.major}.{sys.version_info.minor}" \
        in PROJECT["classifiers"]


def test_missing_extra_error_is_an_import_error() -> None:
    assert issubclass(MissingExtraError, ImportError)
    from ship_env.extras import require_extra

    with pytest.raises(ValueError, match=r"extra = 'gpu' is not valid; choose one of \['rl'\]"):
        require_extra("gpu", "anything")
    with pytest.raises(MissingExtraError, match=r'^x needs the rl extra .*\[rl\]" \(no module \'no_such_module\'\)$'):
        require_extra("rl", "x", modules=("no_such_module",))
