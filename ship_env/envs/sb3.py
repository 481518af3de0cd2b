"""stable-baselines3 adapter: train SB3 agents on ship-env's batched vector environments.

SB3's VecEnv API differs from Gymnasium's VectorEnv: ``reset()`` returns observations
only, ``step`` returns ``(obs, rewards, dones, infos)`` with ``infos`` a list of one
dict per env, and an env that ends is reset at once, its last observation in
``infos[i]["terminal_observation"]``. Gymnasium's *same-step* autoreset mode matches
those semantics exactly, so the adapter needs a vector env in that mode and only
reshapes its outputs.

Example::

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    from ship_env.envs.sb3 import make_sb3_vec_env

    venv = VecMonitor(make_sb3_vec_env("ShipLanding-v0", n_envs=8, seed=0))
    PPO("MlpPolicy", venv).learn(50_000)
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from ship_env.extras import require_extra

# The adapter subclasses SB3's VecEnv, so SB3 must be there when this module loads: without
# the rl extra, importing it raises MissingExtraError (one line naming the extra).
require_extra("rl", "ship_env.envs.sb3", ("stable_baselines3",))
from stable_baselines3.common.vec_env.base_vec_env import (  # noqa: E402
    VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn,
)

__all__ = ["SB3VecEnv", "make_sb3_vec_env"]


class SB3VecEnv(VecEnv):
    """A Gymnasium VectorEnv in same-step autoreset mode, seen through SB3's VecEnv API.

    Seeding follows SB3: ``seed(s)`` makes the next ``reset()`` seed env i with s + i,
    as DummyVecEnv does (and as the vector env does for ``reset(seed=s)``), so the two
    give the same episodes. Each env's end-of-episode info ("success",
    "relative_velocity", ...) lands in its ``infos[i]`` on the step it ends, with
    ``is_success`` (SB3's success-rate key) and ``TimeLimit.truncated``. A truncated
    episode (the waiting limit) carries success False and failure_reason "timeout", so
    ``is_success`` is False there and EvalCallback's success rate counts timeouts.
    """

    def __init__(self, venv: VectorEnv) -> None:
        if not isinstance(venv, VectorEnv):
            raise TypeError(f"venv must be a gymnasium VectorEnv, got {type(venv).__name__}")
        mode = venv.metadata.get("autoreset_mode")
        if mode != AutoresetMode.SAME_STEP:
            raise ValueError(f"venv's autoreset_mode is {mode!r}; SB3 needs AutoresetMode.SAME_STEP "
                             "(e.g. gymnasium.make_vec(..., autoreset_mode=AutoresetMode.SAME_STEP))")
        self.venv = venv
        self._actions: np.ndarray | None = None
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)

    # -- the VecEnv protocol
    def reset(self) -> VecEnvObs:
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        options = self._options[0] if any(self._options) else None
        obs, info = self.venv.reset(seed=seeds, options=options)
        self.reset_infos = _unbatch(info, self.num_envs)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        final_obs = info.pop("final_obs", None)
        final_info = info.pop("final_info", {})
        info.pop("_final_obs", None)
        info.pop("_final_info", None)
        # Same-step layout: the top level holds the reset's info for the envs that ended
        # (SB3 keeps that in reset_infos, as DummyVecEnv does), their last step's under final_info.
        infos = _unbatch(info, self.num_envs)
        ends = _unbatch(final_info, self.num_envs)
        for i in np.flatnonzero(dones):  # only the envs that ended (SB3 wants per-env dicts)
            self.reset_infos[i] = infos[i]
            infos[i] = ends[i]
            infos[i]["terminal_observation"] = final_obs[i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            if "success" in ends[i]:
                infos[i]["is_success"] = bool(ends[i]["success"])
        for i in np.flatnonzero(~dones):
            infos[i]["TimeLimit.truncated"] = False
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        # One batched env holds every sub-env: its attributes are shared by all of them.
        value = getattr(self.venv, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        if indices is not None and len(list(self._get_indices(indices))) != self.num_envs:
            raise ValueError("set_attr: the sub-envs share one batched state; set an attribute for all or none")
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        # Called once on the batch; every index gets that result.
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]  # the batch has no per-env wrappers

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            return [None for _ in range(self.num_envs)]
        return list(self.venv.render())


def _unbatch(info: dict[str, Any], n: int) -> list[dict[str, Any]]:
    """Gymnasium's vector info (key -> (N,) values, '_key' -> mask) -> one dict per env."""
    out: list[dict[str, Any]] = [{} for _ in range(n)]
    for key, values in info.items():
        if key.startswith("_"):
            continue
        mask = info.get(f"_{key}", np.ones(n, dtype=bool))
        if isinstance(values, dict):  # nested info: unbatch it too
            for i, sub in enumerate(_unbatch(values, n)):
                if mask[i]:
                    out[i][key] = sub
            continue
        values = np.asarray(values)
        rows: Iterable[int] = np.flatnonzero(mask)
        for i in rows:
            v = values[i]
            out[i][key] = v.item() if isinstance(v, np.generic) else v
    return out


def make_sb3_vec_env(env_id: str, n_envs: int = 1, seed: int | None = None, **kwargs: Any) -> SB3VecEnv:
    """The env id's batched vector env (vector_entry_point, same-step autoreset) for SB3.

    ``kwargs`` go to the environment (e.g. ``predictor="none"``, ``max_episode_steps``)."""
    venv = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point",
                        autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
    adapter = SB3VecEnv(venv)
    if seed is not None:
        adapter.seed(seed)
    return adapter
