"""CraneTransfer-v0 with hook="semisub": the crane on the semi-submersible, judged on the
relative motion of deck spot and hook (ship and rig in one state space, one sea)."""

from __future__ import annotations

import time
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import ship_env  # noqa: F401  registers the ids
from ship_env.envs.crane import SEMISUB_CARGO_POINT
from ship_env.motion import DeckMotion, MotionConfig
from ship_env.vessels.relative import RelativeMotionModel

ENV = "CraneTransfer-v0"
SEMI = {"hook": "semisub"}


@pytest.fixture(scope="module")
def env() -> gym.Env:
    """One env in the default sea: builds (and caches) the joint model for the whole module."""
    return gym.make(ENV, **SEMI)


def test_defaults_follow_the_hook(env: gym.Env) -> None:
    cfg = env.unwrapped.config
    assert cfg.speed == 0.0 and cfg.point == SEMISUB_CARGO_POINT and cfg.hook_point == (0.0, -45.0)
    mc = env.unwrapped.task.motion.config
    assert (mc.hook_on, mc.rig_heading, mc.speed) == ("semisub", None, 0.0)
    fixed = gym.make(ENV).unwrapped.config
    assert fixed.speed == pytest.approx(4.72, abs=0.01) and fixed.point == (-50.0, -6.0)


def test_both_checkers_pass(env: gym.Env) -> None:
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*render_mode='human': no display")
        check_env(env.unwrapped)
        sb3_check_env(env.unwrapped, warn=True)


def test_quantities_are_deck_minus_hook(env: gym.Env) -> None:
    """The task's z, vz are the joint model's spot-minus-hook outputs; roll, pitch the ship's."""
    motion = env.unwrapped.task.motion
    vessel = motion.vessel_model(0)
    assert isinstance(vessel, RelativeMotionModel) and vessel.spot == SEMISUB_CARGO_POINT
    lin = vessel.linear
    w = np.linspace(0.2, 2.0, 40)
    H = lin.select_outputs(["point_z", "point_vz", "ship_spot_z", "rig_hook_z", "ship_spot_vz",
                            "rig_hook_vz"]).frequency_response(w)[:, :, 0]
    np.testing.assert_allclose(H[:, 0], H[:, 2] - H[:, 3], atol=1e-12)
    np.testing.assert_allclose(H[:, 1], H[:, 4] - H[:, 5], atol=1e-12)
    # The reduced model the truth and filter run is the same transfer function.
    names = ["point_z", "point_vz", "roll", "pitch", "ship_heave", "ship_pitch", "ship_roll"]
    model = motion.linear_model(0)
    assert model.output_names == tuple(names)
    np.testing.assert_allclose(model.frequency_response(w), lin.select_outputs(names).frequency_response(w),
                               atol=1e-9)
    # Stationary std: the relative one, not the ship's point alone (nor the hook's).
    std = lin.output_std(["point_z", "ship_spot_z", "rig_hook_z", "ship_roll", "ship_pitch"])
    np.testing.assert_allclose(motion.motion_std[0, [0, 2, 3]], std[[0, 3, 4]], rtol=1e-6)
    assert abs(std[0] - std[1]) > 0.01 and std[2] > 0.05
    # Simulated: the truth's z has the relative std (2000 steps x 8 envs, ~5 % sampling error).
    dm = DeckMotion(motion.config, 8)
    dm.reset([np.random.default_rng(i) for i in range(8)])
    z = np.empty((2000, 8))
    for k in range(2000):
        dm.step()
        z[k] = dm.true_now[:, 0]
    assert z.std() == pytest.approx(std[0], rel=0.1)


@pytest.mark.parametrize("kwargs, message", [
    ({"speed": 2.0}, "speed = 2.0"),
    ({"speed": (0.0, 3.0)}, "speed = (0.0, 3.0)"),
    ({"heading": (90.0, 180.0), "rig_heading": 120.0}, "rig_heading"),
    ({"rig_heading": 120.0, "hook": "fixed"}, "hook='semisub'"),
    ({"hook_point": (0.0, 500.0)}, "hook_point"),
])
def test_bad_keywords_raise_naming_them(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        gym.make(ENV, **{**SEMI, **kwargs})
    with pytest.raises(ValueError, match="speed"):
        MotionConfig(speed=1.0, hook_on="semisub")


def test_same_seed_same_trajectory_and_fast_resets(env: gym.Env) -> None:
    def rollout(e: gym.Env, seed: int) -> np.ndarray:
        obs = [e.reset(seed=seed)[0]]
        for _ in range(40):
            obs.append(e.step(0)[0])
        return np.array(obs)

    started = time.perf_counter()
    other = gym.make(ENV, **SEMI)                    # the joint model comes from the cache
    made = time.perf_counter() - started
    np.testing.assert_array_equal(rollout(env, 7), rollout(other, 7))
    assert not np.array_equal(rollout(env, 7), rollout(env, 8))
    started = time.perf_counter()
    for s in range(20):
        other.reset(seed=s)
    assert made < 0.2 and (time.perf_counter() - started) / 20 < 0.02


def test_vector_env_equals_sync_vector_env(env: gym.Env) -> None:
    n, seed = 3, 5
    kwargs = {"num_envs": n, "max_episode_steps": 60, **SEMI}
    mode = AutoresetMode.NEXT_STEP
    vec = gym.make_vec(ENV, vectorization_mode="vector_entry_point", autoreset_mode=mode, **kwargs)
    sync = gym.make_vec(ENV, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode}, **kwargs)
    np.testing.assert_allclose(vec.reset(seed=seed)[0], sync.reset(seed=seed)[0], rtol=0, atol=1e-6)
    acts = np.random.default_rng(2)
    for _ in range(100):
        a = (acts.random(n) < 0.05).astype(np.int64)
        r1, r2 = vec.step(a), sync.step(a)
        np.testing.assert_allclose(r1[0], r2[0], rtol=0, atol=1e-6)
        np.testing.assert_allclose(r1[1], r2[1], rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(r1[2], r2[2])
        np.testing.assert_array_equal(r1[3], r2[3])
