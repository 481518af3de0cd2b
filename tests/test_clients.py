"""The envs through clients no one here wrote: TorchRL, Gymnasium's SyncVectorEnv,
stable-baselines3's Monitor and EvalCallback, and the "module:id" form RLlib's remote
env runners need (RL Zoo's train and enjoy: tests/test_agents.py).

Each test drives the client's own code, not a copy of what we think it does: TorchRL's
GymEnv/GymWrapper and check_env_specs, SyncVectorEnv's info layout key by key, SB3's
Monitor and EvalCallback reading ``is_success``.
"""

from __future__ import annotations

import subprocess

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import ship_env  # noqa: F401  registers the ids
from ship_env.envs.gym import TimeoutInfo

ENV_IDS = ("ShipLanding-v0", "CraneTransfer-v0")


# --------------------------------------------------------------------------- unknown keywords

@pytest.mark.parametrize("vector", [False, True], ids=["env", "vector"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_unknown_keyword_has_pythons_wording(env_id: str, vector: bool) -> None:
    """TorchRL's GymEnv passes frameskip=1 and retries without it only when the TypeError
    says "got an unexpected keyword argument 'frameskip'"; the valid keywords stay listed."""
    with pytest.raises(TypeError) as caught:
        if vector:
            gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", frameskip=1)
        else:
            gym.make(env_id, frameskip=1)
    message = str(caught.value)
    assert "got an unexpected keyword argument 'frameskip'" in message
    assert "valid keywords" in message and "'predictor'" in message and "'render_mode'" in message
    assert ("'num_envs'" in message) == vector  # the vector env's own keywords are listed too


def test_several_unknown_keywords_are_all_named() -> None:
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'aa' \(also unknown: 'bb', 'cc'\)"):
        gym.make("ShipLanding-v0", cc=1, aa=2, bb=3)


# --------------------------------------------------------------------------- TorchRL

def _threshold_policy(td):
    """Env i commits once its time_waited observation (index 3, s / 60) reaches i x 0.02:
    a fixed policy, so two rollouts can be compared step by step."""
    import torch

    obs = td["observation"]
    threshold = 0.02 * torch.arange(obs.shape[0], dtype=obs.dtype) if obs.ndim > 1 else obs.new_zeros(())
    td["action"] = torch.nn.functional.one_hot((obs[..., 3] >= threshold).long(), 2)
    return td


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_torchrl_gym_env(env_id: str) -> None:
    """torchrl.envs.GymEnv(id): built (frameskip retried away), specs consistent, a rollout."""
    pytest.importorskip("torchrl")
    from torchrl.envs import GymEnv
    from torchrl.envs.utils import check_env_specs

    env = GymEnv(env_id)
    check_env_specs(env)
    env.set_seed(0)
    rollout = env.rollout(400, policy=_threshold_policy)
    assert rollout["next", "done"].any()  # a commitment ends the episode well within 400 steps (a lift: 5 m at the API 2C speed)
    assert rollout["observation"].shape[-1] == env.observation_spec["observation"].shape[-1]


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_torchrl_vector_env(env_id: str) -> None:
    """Our VectorEnv in TorchRL's GymWrapper, in both modes TorchRL takes: same-step autoreset
    (TorchRL swaps final_obs in from the info) and disabled (TorchRL resets by reset_mask).
    The two rollouts of a fixed policy agree step by step, over several episode ends."""
    pytest.importorskip("torchrl")
    import torch
    from torchrl.envs import GymWrapper
    from torchrl.envs.utils import check_env_specs

    def make(mode: AutoresetMode) -> GymWrapper:
        return GymWrapper(gym.make_vec(env_id, num_envs=4, vectorization_mode="vector_entry_point",
                                       autoreset_mode=mode, max_episode_steps=80))

    rollouts = {}
    for mode in (AutoresetMode.SAME_STEP, AutoresetMode.DISABLED):
        check_env_specs(make(mode))
        # A fresh env for the rollout: after check_env_specs' random steps, TorchRL (0.15) may
        # start a same-step rollout from an observation it cached before set_seed's reset.
        env = make(mode)
        assert env.batch_size == torch.Size([4])
        env.set_seed(3)
        rollouts[mode] = env.rollout(240, policy=_threshold_policy, break_when_any_done=False)
    same, disabled = rollouts[AutoresetMode.SAME_STEP], rollouts[AutoresetMode.DISABLED]
    assert int(same["next", "done"].sum()) >= 8
    assert same["next", "truncated"].any() and same["next", "terminated"].any()
    for key in ("observation", ("next", "observation"), ("next", "reward"), ("next", "terminated"),
                ("next", "truncated")):
        torch.testing.assert_close(same[key], disabled[key], rtol=0, atol=1e-5)
    # Same-step mode reads the info too: the episode's sea is there on every step.
    torch.testing.assert_close(same["next", "hs"], torch.full((4, 240), 3.048, dtype=torch.float64))


# --------------------------------------------------------------------------- SyncVectorEnv's info layout

def _assert_same_info(ours: dict, theirs: dict, where: str) -> None:
    """Same keys and masks; equal values where the masks say they count (recursing into
    final_info; final_obs compared per env)."""
    assert sorted(ours) == sorted(theirs), f"{where}: keys {sorted(ours)} != {sorted(theirs)}"
    for key, value in theirs.items():
        mine = ours[key]
        if isinstance(value, dict):
            _assert_same_info(mine, value, f"{where}.{key}")
        elif key.startswith("_"):
            np.testing.assert_array_equal(mine, value, err_msg=f"{where}: mask {key}")
        else:
            mask = theirs[f"_{key}"]
            assert mine.shape == value.shape, f"{where}: {key} shape"
            for i in np.flatnonzero(mask):
                if key == "final_obs":
                    np.testing.assert_allclose(mine[i], value[i], rtol=0, atol=1e-6, err_msg=f"{where}: {key}[{i}]")
                elif isinstance(value[i], (float, np.floating)):
                    np.testing.assert_allclose(mine[i], value[i], rtol=1e-9, atol=1e-9, err_msg=f"{where}: {key}[{i}]")
                else:
                    assert mine[i] == value[i], f"{where}: {key}[{i}] = {mine[i]!r}, SyncVectorEnv {value[i]!r}"
            if value.dtype != object:
                assert mine.dtype.kind == value.dtype.kind, f"{where}: {key} dtype {mine.dtype} vs {value.dtype}"


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_vector_info_laid_out_as_sync_vector_env(env_id: str, mode: AutoresetMode) -> None:
    """Key by key against SyncVectorEnv of single envs (wrapped in TimeoutInfo, which the
    vector env does itself), same seeds and actions, over terminations and truncations:
    with a same-step reset the reset's info at the top level for the envs that ended,
    their last step's under final_info, every '_key' mask as Gymnasium sets it."""
    n, seed = 4, 11
    kwargs = {"num_envs": n, "max_episode_steps": 70, "hs": (1.0, 5.0)}  # per-episode seas: resets show
    ours = gym.make_vec(env_id, vectorization_mode="vector_entry_point", autoreset_mode=mode, **kwargs)
    sync = gym.make_vec(env_id, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode},
                        wrappers=[TimeoutInfo], **kwargs)
    _assert_same_info(ours.reset(seed=seed)[1], sync.reset(seed=seed)[1], "reset")
    rng = np.random.default_rng(5)
    ends = {"terminated": 0, "truncated": 0, "steps with an end and a step": 0}
    for t in range(240):
        actions = (rng.random(n) < 0.04).astype(np.int64)  # a landing's descent takes ~50 steps
        mine, theirs = ours.step(actions), sync.step(actions)
        np.testing.assert_array_equal(mine[2], theirs[2])
        np.testing.assert_array_equal(mine[3], theirs[3])
        _assert_same_info(mine[4], theirs[4], f"step {t}")
        done = mine[2] | mine[3]
        ends["terminated"] += int(mine[2].sum())
        ends["truncated"] += int(mine[3].sum())
        ends["steps with an end and a step"] += int(done.any() and not done.all())
    assert ends["terminated"] >= 3 and ends["truncated"] >= 3 and ends["steps with an end and a step"] >= 3, ends


# --------------------------------------------------------------------------- stable-baselines3

@pytest.mark.parametrize("env_id", ENV_IDS)
def test_terminating_step_carries_is_success(env_id: str) -> None:
    """The plain gym.make env: the step that ends an episode has is_success (SB3's key) = success."""
    env = gym.make(env_id, sea_state=7)  # a rough sea: some of the immediate commitments fail
    outcomes = set()
    for seed in range(12):
        env.reset(seed=seed)
        terminated = truncated = False
        while not (terminated or truncated):
            _, _, terminated, truncated, info = env.step(1)
        assert terminated and info["is_success"] is info["success"]
        outcomes.add(info["is_success"])
    assert outcomes == {True, False}


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_monitor_records_is_success(env_id: str) -> None:
    """SB3's Monitor with info_keywords=("is_success",) (it raises KeyError if an episode's
    last info lacks the key): on terminations, and on truncations through TimeoutInfo."""
    from stable_baselines3.common.monitor import Monitor

    env = Monitor(TimeoutInfo(gym.make(env_id, max_episode_steps=5)), info_keywords=("is_success",))
    env.reset(seed=0)
    for _ in range(5):  # holding: truncated at the waiting limit
        _, _, terminated, truncated, info = env.step(0)
    assert truncated and not terminated
    assert info["episode"]["is_success"] is False and info["failure_reason"] == "timeout"
    env = Monitor(gym.make(env_id), info_keywords=("is_success",))
    env.reset(seed=0)
    terminated = False
    while not terminated:
        _, _, terminated, _, info = env.step(1)
    assert info["episode"]["is_success"] is info["success"]


@pytest.mark.slow
def test_sb3_eval_callback_logs_success_rate(tmp_path) -> None:
    """EvalCallback on plain gym.make envs saves a success per evaluation episode: with
    TimeoutInfo a timed-out episode counts (as a failure) instead of being dropped."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.env_util import make_vec_env

    train_env = make_vec_env("ShipLanding-v0", n_envs=1, seed=0)
    # Two steps to the waiting limit: every evaluation episode times out, held or committed.
    eval_env = make_vec_env("ShipLanding-v0", n_envs=1, seed=100, env_kwargs={"max_episode_steps": 2},
                            wrapper_class=TimeoutInfo)
    callback = EvalCallback(eval_env, n_eval_episodes=3, eval_freq=32, log_path=str(tmp_path), verbose=0)
    PPO("MlpPolicy", train_env, n_steps=32, batch_size=32, n_epochs=1, seed=0, device="cpu").learn(64, callback)
    data = np.load(tmp_path / "evaluations.npz")
    assert data["successes"].shape == (2, 3) and not data["successes"].any()


# --------------------------------------------------------------------------- RLlib's "module:id"

def test_module_colon_id_imports_the_package_itself(python, child_env) -> None:
    """RLlib's remote env runners never ran ``import ship_env``: a bare id is unknown there
    (NameNotFound), "ship_env:ShipLanding-v0" makes Gymnasium import it (as README says)."""
    code = (
        "import gymnasium as gym, sys\n"
        "try:\n"
        "    gym.make('ShipLanding-v0')\n"
        "except gym.error.NameNotFound as error:\n"
        "    print('bare id:', type(error).__name__)\n"
        "assert 'ship_env' not in sys.modules\n"
        "env = gym.make('ship_env:ShipLanding-v0')\n"
        "obs, info = env.reset(seed=0)\n"
        "venv = gym.make_vec('ship_env:CraneTransfer-v0', num_envs=2, vectorization_mode='vector_entry_point')\n"
        "print('module:id:', obs.shape, venv.reset(seed=0)[0].shape)\n"
    )
    done = subprocess.run([python, "-c", code], env=child_env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "bare id: NameNotFound" in done.stdout and "module:id: (87,) (2, 88)" in done.stdout


# --------------------------------------------------------------------------- seeds

@pytest.mark.parametrize("seed, error, words", [
    ("a", TypeError, ("seed = 'a'", "wrong type (str)", "an int >= 0, None, or a sequence")),
    (1.5, TypeError, ("seed = 1.5", "wrong type (float)")),
    (True, TypeError, ("seed = True", "wrong type (bool)")),
    ([0, "x", 2], TypeError, ("seed[1] = 'x'", "wrong type (str)")),
    (-1, ValueError, ("seed = -1", "valid range [0, inf)")),
    ([0, 1], ValueError, ("num_envs = 3 entries, got 2",)),
])
def test_vector_reset_names_a_bad_seed(seed, error, words) -> None:
    venv = gym.make_vec("ShipLanding-v0", num_envs=3, vectorization_mode="vector_entry_point")
    with pytest.raises(error) as caught:
        venv.reset(seed=seed)
    for word in words:
        assert word in str(caught.value)


def test_vector_reset_takes_ints_none_and_sequences() -> None:
    venv = gym.make_vec("ShipLanding-v0", num_envs=3, vectorization_mode="vector_entry_point")
    first, _ = venv.reset(seed=4)
    for seed in ([4, 5, 6], (4, 5, 6), np.array([4, 5, 6]), np.int64(4)):
        np.testing.assert_array_equal(venv.reset(seed=seed)[0], first)
    again, _ = venv.reset(seed=[None, 5, None])  # None keeps an env's generator
    np.testing.assert_array_equal(again[1], first[1])


def test_single_env_reset_names_a_bad_seed() -> None:
    env = gym.make("ShipLanding-v0")
    with pytest.raises(TypeError, match=r"seed = 'a' has the wrong type \(str\); valid: an int >= 0 or None"):
        env.reset(seed="a")
