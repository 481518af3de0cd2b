"""scripts/ppo_study.py's quick mode, and the observation normalization it studies
(agents.training.fold_normalization: VecNormalize folded into the saved policy)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from agents.cli import main

ROOT = Path(__file__).resolve().parent.parent

pytest.importorskip("stable_baselines3")


class _BoxEnv(gym.Env):
    """A 7-number observation, two actions: enough to build a PPO MlpPolicy."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (7,), np.float32)
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(7, np.float32), {}

    def step(self, action):
        return np.zeros(7, np.float32), 0.0, True, False, {}


def test_folded_policy_equals_normalized_policy_on_raw_observations() -> None:
    import torch
    from stable_baselines3 import PPO

    from agents.training import NORM_EPSILON, fold_normalization

    torch.manual_seed(0)
    model = PPO("MlpPolicy", _BoxEnv(), seed=0, device="cpu", n_steps=8, batch_size=8)
    rng = np.random.default_rng(0)
    mean, var = rng.normal(0, 3, 7), rng.uniform(0, 4, 7)
    var[2] = 0.0  # a constant entry (a fixed sea's forecast std)
    raw = rng.normal(mean, np.sqrt(var + 0.1), (64, 7)).astype(np.float32)
    normalized = ((raw - mean) / np.sqrt(var + NORM_EPSILON)).astype(np.float32)
    with torch.no_grad():
        want_logits = model.policy.get_distribution(torch.as_tensor(normalized)).distribution.logits
        want_values = model.policy.predict_values(torch.as_tensor(normalized))
        model.policy.load_state_dict(fold_normalization(model, mean, var))
        got_logits = model.policy.get_distribution(torch.as_tensor(raw)).distribution.logits
        got_values = model.policy.predict_values(torch.as_tensor(raw))
    np.testing.assert_allclose(got_logits.numpy(), want_logits.numpy(), atol=1e-4)
    np.testing.assert_allclose(got_values.numpy(), want_values.numpy(), atol=1e-4)


def test_commit_prior_sets_the_untrained_policys_commit_probability() -> None:
    import torch
    from stable_baselines3 import PPO

    from agents.training import TrainConfig, _set_commit_prior

    model = PPO("MlpPolicy", _BoxEnv(), seed=0, device="cpu", n_steps=8, batch_size=8)
    _set_commit_prior(model, 0.02)
    obs = torch.as_tensor(np.random.default_rng(1).normal(0, 1, (32, 7)).astype(np.float32))
    with torch.no_grad():
        p = model.policy.get_distribution(obs).distribution.probs[:, 1].numpy()
    np.testing.assert_allclose(p, 0.02, rtol=0.05)  # the weights' small initialisation moves it a little
    for bad, fragment in ((1.5, "a probability in (0, 1)"), (0.0, "a probability in (0, 1)")):
        with pytest.raises(ValueError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
            TrainConfig(algo="ppo", commit_prior=bad).validate()
    with pytest.raises(ValueError, match="needs ppo on Discrete"):
        TrainConfig(algo="sac", commit_prior=0.1).validate()


def test_normalize_obs_is_for_ppo_only(tmp_path: Path, capsys) -> None:
    assert main(["train", "--algo", "dqn", "--normalize-obs", "--timesteps", "64", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "observation normalization is offered for ppo only" in err and err.count("\n") == 1


def _study():
    spec = importlib.util.spec_from_file_location("ppo_study", ROOT / "scripts" / "ppo_study.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["ppo_study"] = module
    spec.loader.exec_module(module)
    return module


def test_study_worlds_and_variants_are_consistent() -> None:
    study = _study()
    from ship_env.envs.config import TaskConfig

    for world in study.WORLDS.values():
        TaskConfig(**world.env_kwargs)  # valid env keywords
    real = study.WORLDS["realistic"].env_kwargs
    assert real["hs"] == (1.88, 7.5) and real["peak_period"][1] == 15.0 and real["world"] == "realistic"
    for name, variant in study.VARIANTS.items():  # every variant makes a valid config
        config = study.run_config(study.WORLDS["ideal"], variant, "kalman", 0, 1_000, quick=True)
        assert config.timesteps == 1_000 * variant.timesteps_factor, name


@pytest.mark.slow
def test_quick_mode_trains_evaluates_and_writes_tables(tmp_path: Path) -> None:
    study = _study()
    out = tmp_path / "study"
    assert study.main(["--quick", "--worlds", "ideal", "--variants", "norm", "--out", str(out)]) == 0
    table = (out / "tables" / "ppo_ideal.md").read_text()
    assert "| predictive | - |" in table and "| ppo norm, forecasts | 0 |" in table
    assert "ppo norm, no forecasts" in (out / "tables" / "ppo_summary.md").read_text()
    for predictor in ("kalman", "none"):
        run = out / "ideal" / f"norm-{predictor}-s0"
        assert (run / "model.zip").exists() and (run / "vecnormalize.pkl").exists()
        assert (run / "eval_ideal_8.json").exists()
    stamp = (out / "ideal" / "norm-kalman-s0" / "model.zip").stat().st_mtime_ns
    assert study.main(["--quick", "--worlds", "ideal", "--variants", "norm", "--out", str(out)]) == 0
    assert (out / "ideal" / "norm-kalman-s0" / "model.zip").stat().st_mtime_ns == stamp  # reused, not retrained
