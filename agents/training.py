"""Train and load stable-baselines3 agents on the ship-env tasks.

``train`` builds the batched training env (ship_env.envs.sb3.make_sb3_vec_env), an
evaluation env on seeds disjoint from training's, and runs SB3 with periodic evaluation
(EvalCallback: best model and evaluations.npz), checkpoints (CheckpointCallback), a
progress bar on stderr and a fixed seed. The run's configuration is written beside the
model as config.json, so ``load_model`` and the benchmark rebuild the matching env.
"""

from __future__ import annotations

import json
import platform
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

from gymnasium.envs.registration import registry

import ship_env  # noqa: F401  registers the env ids
from agents.files import save_model_atomic, write_atomic
from ship_env.checks import check_choice
from ship_env.extras import MissingExtraError, require_extra
from ship_env.motion import PREDICTORS as ENV_PREDICTORS

__all__ = ["ALGOS", "DEFAULT_ENV", "ENVS", "HYPERPARAMS", "NORM_EPSILON", "PREDICTORS", "MissingExtraError",
           "TrainConfig", "fold_normalization", "load_model", "make_env", "train", "versions"]

#: The ship-env tasks: the ids ship_env registers with Gymnasium, in its order. Training,
#: the RL Zoo settings (agents.zoo) and the command line's --env offer these.
ENVS = tuple(env_id for env_id, spec in registry.items() if str(spec.entry_point).startswith("ship_env."))
DEFAULT_ENV = "ShipLanding-v0"
ALGOS = ("ppo", "dqn", "sac")
#: What a policy can be trained to observe: every env predictor but "adaptive". The adaptive
#: bank's forecasts have "kalman"'s layout, so a policy trained on "kalman" runs on them as
#: it is (``ship-env benchmark --predictor adaptive``); the benchmark's views are these.
PREDICTORS = tuple(p for p in ENV_PREDICTORS if p != "adaptive")

#: Hyperparameters per algorithm. Episodes last 5-600 steps and the reward (win/lose at
#: contact) arrives only at the end, so gamma stays high (0.99 over 0.1 s steps is a 10 s
#: horizon, the forecasts' reach) and PPO explores with an entropy bonus: a policy that
#: commits at once gets half its landings right and would otherwise settle there.
HYPERPARAMS: dict[str, dict[str, Any]] = {
    "ppo": {"n_steps": 64, "batch_size": 256, "n_epochs": 10, "learning_rate": 3e-4, "gamma": 0.99,
            "gae_lambda": 0.95, "ent_coef": 0.01, "clip_range": 0.2},
    "dqn": {"learning_rate": 5e-4, "buffer_size": 100_000, "learning_starts": 2_000, "batch_size": 128,
            "gamma": 0.99, "train_freq": 4, "target_update_interval": 1_000, "exploration_fraction": 0.3,
            "exploration_final_eps": 0.02},
    "sac": {"learning_rate": 3e-4, "buffer_size": 100_000, "learning_starts": 2_000, "batch_size": 256,
            "gamma": 0.99, "train_freq": 1},
}


@dataclass
class TrainConfig:
    """One training run (written as config.json beside the model)."""

    algo: str
    env: str = DEFAULT_ENV
    #: What the agent observes (the env's predictor): None the world's forecasts (the ideal
    #: world's Kalman filter, the realistic world's optimal predictors), or one of PREDICTORS.
    predictor: str | None = None
    timesteps: int = 100_000
    seed: int = 0
    n_envs: int = 32                     # batched envs: wide rollouts, few policy calls
    eval_freq: int = 10_000              # env steps between evaluations (all envs together)
    eval_episodes: int = 50
    checkpoint_freq: int = 50_000        # env steps between checkpoints
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparams: dict[str, Any] = field(default_factory=dict)
    #: Observation normalization (SB3 VecNormalize, running mean and std, PPO only): the
    #: saved model.zip and best_model.zip have it folded into their first layers, so they
    #: take the env's observations as they are (fold_normalization).
    normalize_obs: bool = False
    #: PPO on the Discrete(2) tasks: the untrained policy takes action 1 (commit / lift)
    #: with this probability per step (the action net's bias), so it holds 1/p steps on
    #: average while it explores; None: SB3's initialisation (p about 0.5, commits at once).
    commit_prior: float | None = None
    #: A saved model (zip) of the same algorithm and observation whose policy weights the
    #: run starts from (e.g. behaviour cloning of a rule agent), None: SB3's initialisation.
    init_policy: str | None = None
    notes: list[str] = field(default_factory=list)

    #: Evaluation episodes use seeds from here on: far from training's seed + i streams.
    EVAL_SEED_OFFSET = 1_000_000

    def validate(self) -> "TrainConfig":
        """Check the choices and fill in what they imply (SAC's continuous actions, the
        algorithm's hyperparameters); returns ``self``. ValueError names a bad choice."""
        check_choice("algo", self.algo, ALGOS)
        if self.predictor is not None:
            check_choice("predictor", self.predictor, PREDICTORS)
        continuous = bool(self.env_kwargs.get("continuous", False))
        if self.algo == "sac" and not continuous:
            if self.env != "ShipLanding-v0":
                raise ValueError(f"--algo sac needs continuous actions; {self.env} has only Discrete(2) "
                                 "(use ppo or dqn)")
            self.env_kwargs["continuous"] = True
            self.notes.append("sac needs a Box action space: set continuous=True (vertical-speed command)")
        if self.algo == "dqn" and continuous:
            raise ValueError("--algo dqn needs Discrete actions; drop continuous=True (or use sac/ppo)")
        if self.normalize_obs and self.algo != "ppo":
            raise ValueError(f"observation normalization is offered for ppo only, got algo {self.algo!r}")
        if self.commit_prior is not None:
            if self.algo != "ppo" or continuous:
                raise ValueError("commit_prior needs ppo on Discrete(2) actions (hold / commit)")
            if not 0.0 < float(self.commit_prior) < 1.0:
                raise ValueError(f"commit_prior must be a probability in (0, 1), got {self.commit_prior!r}")
        self.hyperparams = {**HYPERPARAMS[self.algo], **self.hyperparams}
        return self


def make_env(config: TrainConfig, n_envs: int, seed: int) -> Any:
    """The SB3 VecEnv (batched, VecMonitor) for a config."""
    from stable_baselines3.common.vec_env import VecMonitor

    from ship_env.envs.sb3 import make_sb3_vec_env

    kwargs = dict(config.env_kwargs) if config.predictor is None else {**config.env_kwargs,
                                                                       "predictor": config.predictor}
    return VecMonitor(make_sb3_vec_env(config.env, n_envs=n_envs, seed=seed, **kwargs))


#: VecNormalize's epsilon (obs = (x - mean) / sqrt(var + eps)), in the env's scaled units:
#: entries that hardly vary (a fixed sea's forecast std is constant) map to about 0 instead
#: of to float noise times 1e4, and folding them into a layer stays well conditioned.
NORM_EPSILON = 1e-2


def fold_normalization(model: Any, mean: Any, var: Any, epsilon: float = NORM_EPSILON) -> dict[str, Any]:
    """The state dict of ``model``'s policy with observation normalization folded in.

    A PPO MlpPolicy that saw ``(x - mean) / sqrt(var + epsilon)`` (VecNormalize without
    clipping) computes the same actions and values from raw ``x`` when each first linear
    layer ``W z + b`` becomes ``(W / s) x + (b - W (mean / s))``, s = sqrt(var + epsilon).
    Returns the new state dict (the model is not changed); load it with
    ``model.policy.load_state_dict``."""
    import torch

    policy = model.policy
    s = torch.as_tensor((var + epsilon) ** 0.5, dtype=torch.float32)
    m = torch.as_tensor(mean, dtype=torch.float32)
    state = {k: v.clone() for k, v in policy.state_dict().items()}
    nets = ["mlp_extractor.policy_net.0", "mlp_extractor.value_net.0"]
    for prefix in nets:
        if f"{prefix}.weight" not in state:
            raise ValueError(f"cannot fold the normalization: the policy has no {prefix} linear layer "
                             "(an MlpPolicy with a non-empty net_arch has)")
        w, b = state[f"{prefix}.weight"], state[f"{prefix}.bias"]
        state[f"{prefix}.weight"] = w / s
        state[f"{prefix}.bias"] = b - (w / s) @ m
    return state


def _save_folded(model: Any, venv: Any, path: Path) -> None:
    """Save ``model`` with ``venv``'s (a VecNormalize) running statistics folded in, atomically."""
    original = {k: v.clone() for k, v in model.policy.state_dict().items()}
    model.policy.load_state_dict(fold_normalization(model, venv.obs_rms.mean, venv.obs_rms.var, venv.epsilon))
    try:
        save_model_atomic(model, path)
    finally:
        model.policy.load_state_dict(original)


def _normalized(venv: Any, training: bool) -> Any:
    """``venv`` in VecNormalize (observations only, no clipping: foldable exactly)."""
    from stable_baselines3.common.vec_env import VecNormalize

    return VecNormalize(venv, training=training, norm_obs=True, norm_reward=False, clip_obs=float("inf"),
                        epsilon=NORM_EPSILON)


def _set_commit_prior(model: Any, probability: float) -> None:
    """Bias a Discrete(2) PPO policy's action net so that it takes action 1 with ``probability``
    (its weights are SB3's small orthogonal initialisation: the logits are about the bias)."""
    import math

    import torch

    bias = model.policy.action_net.bias
    if bias.shape != (2,):
        raise ValueError(f"commit_prior needs a policy with 2 actions, got {tuple(bias.shape)}")
    with torch.no_grad():
        bias.copy_(torch.tensor([0.0, math.log(probability / (1.0 - probability))]))


def _algorithms() -> dict[str, Any]:
    """algo name -> its SB3 class (imported on first use: torch is slow to load)."""
    from stable_baselines3 import DQN, PPO, SAC

    return {"ppo": PPO, "dqn": DQN, "sac": SAC}


def _progress_callback(bar_update: Callable[[int], Any]) -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    class Progress(BaseCallback):
        """Advances a progress bar by the env steps of each rollout step."""

        def _on_step(self) -> bool:
            bar_update(self.training_env.num_envs)
            return True

    return Progress()


def versions() -> dict[str, str]:
    import gymnasium
    import numpy
    import stable_baselines3
    import torch

    return {"python": platform.python_version(), "numpy": numpy.__version__, "gymnasium": gymnasium.__version__,
            "stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__}


def train(config: TrainConfig, out: Path, progress: Callable[[int], Any] | None = None,
          verbose: int = 0) -> Path:
    """Train; returns the path of the final model (out/model.zip). Also writes
    out/config.json, out/best_model.zip and out/evaluations.npz (EvalCallback) and
    out/checkpoints/ (with ``normalize_obs``: out/vecnormalize.pkl, and the checkpoints
    unfolded beside their statistics).

    Raises MissingExtraError (an ImportError, one line naming the ``rl`` extra) when
    stable-baselines3 or torch is not installed."""
    require_extra("rl", "train")
    import torch
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.utils import set_random_seed

    config.validate()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    # One thread: for these 64x64 MLPs torch's intra-op threads only contend (PPO ran 7x
    # slower with 2 threads than with 1 on a 2-core machine).
    torch.set_num_threads(1)
    set_random_seed(config.seed)
    record = {**asdict(config), "versions": versions(), "model": "model.zip"}
    write_atomic(out / "config.json", json.dumps(record, indent=2) + "\n")

    env = make_env(config, config.n_envs, config.seed)
    eval_env = make_env(config, min(config.eval_episodes, 16), config.seed + TrainConfig.EVAL_SEED_OFFSET)
    if config.normalize_obs:  # EvalCallback copies the training statistics to eval_env before each evaluation
        env, eval_env = _normalized(env, training=True), _normalized(eval_env, training=False)
    every = lambda steps: max(1, steps // config.n_envs)  # noqa: E731  callbacks count vector steps
    on_best = None
    if config.normalize_obs:
        from stable_baselines3.common.callbacks import BaseCallback

        class SaveFoldedBest(BaseCallback):
            """Re-saves best_model.zip with the statistics it was evaluated with folded in."""

            def _on_step(self) -> bool:
                _save_folded(self.model, env, out / "best_model.zip")
                return True

        on_best = SaveFoldedBest()
    callbacks = [
        EvalCallback(eval_env, n_eval_episodes=config.eval_episodes, eval_freq=every(config.eval_freq),
                     log_path=str(out), best_model_save_path=str(out), deterministic=True, verbose=verbose,
                     callback_on_new_best=on_best),
        CheckpointCallback(save_freq=every(config.checkpoint_freq), save_path=str(out / "checkpoints"),
                           name_prefix="model", save_vecnormalize=config.normalize_obs, verbose=verbose),
    ]
    if progress is not None:
        callbacks.append(_progress_callback(progress))
    cls = _algorithms()[config.algo]
    model = cls("MlpPolicy", env, seed=config.seed, verbose=verbose, device="cpu", **config.hyperparams)
    if config.commit_prior is not None:
        _set_commit_prior(model, float(config.commit_prior))
    if config.init_policy is not None:
        start = cls.load(str(config.init_policy), device="cpu")
        model.policy.load_state_dict(start.policy.state_dict())
    model.learn(total_timesteps=config.timesteps, callback=CallbackList(callbacks))
    path = out / "model.zip"
    if config.normalize_obs:
        _save_folded(model, env, path)
        env.save(str(out / "vecnormalize.pkl"))  # the statistics, for resuming; model.zip has them folded in
    else:
        save_model_atomic(model, path)
    env.close()
    eval_env.close()
    return path


def load_model(path: Path) -> tuple[Any, dict[str, Any] | None]:
    """An SB3 model from a zip and the config.json beside it (None if absent).

    Raises FileNotFoundError if there is no such file, then MissingExtraError (an
    ImportError, one line naming the ``rl`` extra) when stable-baselines3 or torch is not
    installed (``ship-env evaluate`` and ``benchmark --model`` load models here)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"model {path}: no such file")
    require_extra("rl", "loading a trained model")
    cfg_path = path.parent / "config.json"
    config = json.loads(cfg_path.read_text()) if cfg_path.exists() else None
    order = [config["algo"]] if config and config.get("algo") in ALGOS else []
    order += [a for a in ALGOS if a not in order]
    classes = _algorithms()
    last: Exception | None = None
    for algo in order:  # without config.json, try each algorithm's loader
        try:
            return classes[algo].load(str(path), device="cpu"), config
        except Exception as error:  # noqa: BLE001  SB3 raises various errors for a wrong class
            last = error
    raise ValueError(f"model {path}: not a ppo/dqn/sac SB3 model ({last})")
