"""Rule agents: decision logic on hand-made observations, the SB3 predict interface."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import ship_env  # noqa: F401
from agents.rules import (
    ImmediateAgent, NonPredictiveAgent, OracleAgent, PredictiveAgent, TaskSpec, make_rule_agent, parse_agent_spec,
)

H = 10  # default horizons (0.5, 1, 2, ..., 8, 10 s)


@pytest.fixture(scope="module")
def landing() -> TaskSpec:
    env = gym.make("ShipLanding-v0")
    yield TaskSpec.from_env(env)
    env.close()


@pytest.fixture(scope="module")
def crane() -> TaskSpec:
    env = gym.make("CraneTransfer-v0")
    yield TaskSpec.from_env(env)
    env.close()


def make_obs(spec: TaskSpec, height: float = 5.0, mean: np.ndarray | None = None, std: np.ndarray | None = None,
             measured: dict[str, float] | None = None, hoist: float = 0.27) -> np.ndarray:
    """An observation built from SI values: forecast mean/std (H, 4), measured channels."""
    si = np.zeros(spec.obs_dim)
    si[spec.slices["height"]] = height
    if "hoist_speed" in spec.slices:
        si[spec.slices["hoist_speed"]] = hoist
    for j, ch in enumerate(spec.measured):
        si[spec.slices["measured"].start + j] = (measured or {}).get(ch, 0.0)
    if spec.has_forecasts:
        si[spec.slices["forecast_mean"]] = (np.zeros((H, 4)) if mean is None else mean).ravel()
        si[spec.slices["forecast_std"]] = (np.full((H, 4), 0.01) if std is None else std).ravel()
    return (si / spec.scale).astype(np.float32)


def horizon_index(spec: TaskSpec, *hs: float) -> list[int]:
    return [spec.horizons.index(h) for h in hs]


def test_spec_reads_the_env(landing: TaskSpec, crane: TaskSpec) -> None:
    assert landing.kind == "descent" and landing.descent_rate == 1.0
    assert landing.max_relative_velocity == pytest.approx(2.0, abs=0.01)
    assert landing.max_roll == pytest.approx(math.radians(3.0))
    assert crane.kind == "lift" and crane.lift_height == 5.0 and crane.descent_rate is None
    assert landing.without_forecasts().obs_dim == 7


def test_immediate_commits_single_and_batched(landing: TaskSpec) -> None:
    agent = ImmediateAgent(landing)
    obs = make_obs(landing)
    action, state = agent.predict(obs)
    assert np.ndim(action) == 0 and int(action) == 1 and state is None
    actions, _ = agent.predict(np.stack([obs] * 3))
    assert actions.shape == (3,) and actions.dtype == np.int64 and (actions == 1).all()


def test_predict_rejects_wrong_shape(landing: TaskSpec) -> None:
    with pytest.raises(ValueError, match="observation shape"):
        PredictiveAgent(landing).predict(np.zeros(5))


def test_predictive_commits_on_a_quiet_forecast(landing: TaskSpec) -> None:
    assert int(PredictiveAgent(landing).predict(make_obs(landing))[0]) == 1


def test_predictive_holds_when_deck_rises_at_contact(landing: TaskSpec) -> None:
    # Flat deck at 0: contact after 5 s at 1 m/s. A deck rising at 1.5 m/s around then
    # gives a 2.5 m/s closing speed (limit 2.0).
    mean = np.zeros((H, 4))
    mean[horizon_index(landing, 4.0, 5.0, 6.0), 1] = 1.5
    assert int(PredictiveAgent(landing).predict(make_obs(landing, mean=mean))[0]) == 0


def test_predictive_ignores_motion_outside_the_contact_window(landing: TaskSpec) -> None:
    mean = np.zeros((H, 4))
    mean[horizon_index(landing, 10.0), 1] = 1.5  # long after touchdown
    assert int(PredictiveAgent(landing).predict(make_obs(landing, mean=mean))[0]) == 1


def test_predictive_contact_time_follows_the_deck(landing: TaskSpec) -> None:
    # Deck at +2 m from 2 s on: contact at about 3 s, where it rises fast; at 5 s it is quiet.
    mean = np.zeros((H, 4))
    mean[1:, 0] = 2.0
    mean[horizon_index(landing, 3.0), 1] = 1.8
    assert int(PredictiveAgent(landing).predict(make_obs(landing, mean=mean))[0]) == 0
    mean[horizon_index(landing, 3.0), 1] = 0.0
    mean[horizon_index(landing, 5.0), 1] = 1.8
    assert int(PredictiveAgent(landing).predict(make_obs(landing, mean=mean))[0]) == 1


def test_predictive_checks_deck_angles(landing: TaskSpec) -> None:
    mean = np.zeros((H, 4))
    mean[horizon_index(landing, 4.0, 5.0, 6.0), 2] = math.radians(4.0)  # roll over the 3 deg limit
    assert int(PredictiveAgent(landing).predict(make_obs(landing, mean=mean))[0]) == 0


def test_margin_of_k_standard_deviations(landing: TaskSpec) -> None:
    mean = np.zeros((H, 4))
    mean[:, 1] = 0.7               # closing 1.7 m/s: inside the 2.0 limit on the mean
    std = np.full((H, 4), 0.01)
    std[:, 1] = 0.5                # but 1.7 + 1 x 0.5 is not
    obs = make_obs(landing, mean=mean, std=std)
    assert int(PredictiveAgent(landing, k=1.0).predict(obs)[0]) == 0
    assert int(PredictiveAgent(landing, k=0.5).predict(obs)[0]) == 1
    assert int(OracleAgent(landing).predict(obs)[0]) == 1  # k = 0: the truth has no spread


def test_predictive_lift(crane: TaskSpec) -> None:
    t = np.asarray(crane.horizons)
    # Deck at a crest, then falling away: the load (0.27 m/s) is never caught.
    falling = np.zeros((H, 4))
    falling[:, 0] = 1.0 * np.cos(2 * np.pi * t / 9.0)
    falling[:, 1] = -1.0 * 2 * np.pi / 9.0 * np.sin(2 * np.pi * t / 9.0)
    std = np.full((H, 4), 0.05)
    assert int(PredictiveAgent(crane).predict(make_obs(crane, mean=falling, std=std))[0]) == 1
    # Deck in a trough, about to rise: it catches the load.
    rising = -falling
    assert int(PredictiveAgent(crane).predict(make_obs(crane, mean=rising, std=std))[0]) == 0


def test_non_predictive_estimates_velocity_with_state(landing: TaskSpec) -> None:
    agent = NonPredictiveAgent(landing, window_s=1.0)
    state, start = None, np.array([True])
    actions = []
    for step in range(15):  # heave rising at 1.5 m/s: closing 2.5 m/s > 2.0
        obs = make_obs(landing.without_forecasts(), measured={"heave": 1.5 * step * landing.dt})
        action, state = agent.predict(obs[None], state, start)
        start = np.array([False])
        actions.append(int(action[0]))
    assert actions == [0] * 15  # first step: no velocity yet; then too fast
    est = agent.estimate_velocity(state)
    assert est[0] == pytest.approx(1.5, rel=1e-6)  # float32 observations
    # A new episode forgets the history; a still deck is then within limits.
    for step in range(3):
        obs = make_obs(landing.without_forecasts(), measured={"heave": 0.3})
        action, state = agent.predict(obs[None], state, np.array([step == 0]))
    assert int(action[0]) == 1


def test_non_predictive_uses_measured_angles(landing: TaskSpec) -> None:
    agent = NonPredictiveAgent(landing)
    obs = make_obs(landing.without_forecasts(), measured={"roll": math.radians(5.0)})
    state = None
    for start in (True, False, False):
        action, state = agent.predict(obs[None], state, np.array([start]))
    assert int(action[0]) == 0


def test_agent_specs_and_errors(landing: TaskSpec) -> None:
    assert parse_agent_spec("predictive:k=2,pad_s=0.5") == ("predictive", {"k": 2.0, "pad_s": 0.5})
    assert make_rule_agent("predictive", landing, k=2.0).k == 2.0
    with pytest.raises(ValueError, match="unknown agent"):
        make_rule_agent("clairvoyant", landing)
    with pytest.raises(ValueError, match="key=number"):
        parse_agent_spec("predictive:k")
    with pytest.raises(ValueError, match="k = -1"):
        PredictiveAgent(landing, k=-1.0)
    with pytest.raises(ValueError, match="needs forecasts"):
        PredictiveAgent(landing.without_forecasts())


# --------------------------------------------------------------------------- training (slow)

@pytest.mark.slow
def test_rl_zoo_trains_on_our_env(tmp_path, python, child_env) -> None:
    """The documented RL Zoo commands, on a tiny budget: train, then rl_zoo3.enjoy replays
    the model and prints a success rate (from is_success); the model runs in the benchmark."""
    import subprocess

    cmd = [python, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "ShipLanding-v0", "--gym-packages",
           "ship_env", "--conf-file", "agents.zoo.ppo", "-n", "2048", "--seed", "0", "--num-threads", "1",
           "--eval-freq", "-1", "-f", str(tmp_path / "logs")]
    done = subprocess.run(cmd, cwd=tmp_path, env=child_env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    model = tmp_path / "logs" / "ppo" / "ShipLanding-v0_1" / "ShipLanding-v0.zip"
    assert model.exists()
    enjoy = [python, "-m", "rl_zoo3.enjoy", "--algo", "ppo", "--env", "ShipLanding-v0", "--gym-packages",
             "ship_env", "-f", str(tmp_path / "logs"), "--exp-id", "1", "--no-render", "-n", "300", "--seed", "0"]
    done = subprocess.run(enjoy, cwd=tmp_path, env=child_env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Success rate:" in done.stdout and "Episodes" in done.stdout, done.stdout[-1000:]
    from agents import benchmark as bench

    result = bench.run_benchmark("ShipLanding-v0", bench.sea_grid((5,)), agents=(), models={"zoo": model},
                                 episodes=2, seed=0)
    assert result.summaries[0].agent == "zoo" and result.summaries[0].episodes == 2
