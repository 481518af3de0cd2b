"""RL Zoo (rl_zoo3) hyperparameters for the ship-env tasks.

rl_zoo3 looks a custom env's hyperparameters up in its ``--conf-file``: a YAML file, a
Python file, or (what we use) an importable module with a ``hyperparams`` dict keyed by
env id. One module per algorithm, built from agents.training.HYPERPARAMS so that
``ship-env train`` and the Zoo train with the same settings::

    python -m rl_zoo3.train --algo ppo --env ShipLanding-v0 --gym-packages ship_env \\
        --conf-file agents.zoo.ppo -n 200000 --seed 0 --num-threads 1 -f logs/
"""

from __future__ import annotations

from typing import Any

from agents.training import ENVS, HYPERPARAMS


def hyperparams_for(algo: str, n_timesteps: float = 2e5) -> dict[str, dict[str, Any]]:
    """env id -> rl_zoo3 hyperparameters (n_envs, n_timesteps, policy and the algo's kwargs)."""
    common = {"policy": "MlpPolicy", "n_timesteps": float(n_timesteps),
              # rl_zoo3 wraps each env in a DummyVecEnv of single envs: fewer than
              # ship-env train's 32 batched envs keep its Python loop affordable.
              "n_envs": 8 if algo == "ppo" else 1,
              # Outside TimeLimit: a timed-out episode's info says is_success False, so the
              # Zoo's success rates (EvalCallback, enjoy) count timeouts as failures.
              "env_wrapper": "ship_env.envs.gym.TimeoutInfo"}
    out = {}
    for env in ENVS:
        params = dict(HYPERPARAMS[algo])
        if algo == "ppo":
            params["n_steps"] = 256  # 8 envs x 256 = the same 2048-step rollout as ship-env train
        out[env] = {**common, **params}
    # SAC needs the landing's continuous variant; the crane has none.
    if algo == "sac":
        out = {"ShipLanding-v0": {**out["ShipLanding-v0"], "env_kwargs": {"continuous": True}}}
    return out
