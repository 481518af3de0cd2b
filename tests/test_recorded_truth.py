"""truth="recorded": measured motion replayed as the envs' truth (ship_env.motion.recorded)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import ship_env  # noqa: F401  (registers the envs)
from ship_env.envs.config import TaskConfig
from ship_env.motion import deck_motion
from ship_env.motion.recorded import RecordedMotion
from ship_env.records import write_record
from ship_env.vessels.particulars import FLIGHT_DECK_SPOT

STEPS = 4000  # 400 s: 237 s (3 filter time constants) before an episode, 120 s after, 10 s of horizon


def _simulated(path: Path, seed: int, steps: int = STEPS) -> tuple[Path, dict[str, np.ndarray]]:
    """A CSV of the ideal world's noisy heave, pitch, roll, and what that motion core forecast."""
    config = TaskConfig(world="ideal").motion_config(FLIGHT_DECK_SPOT)
    motion = deck_motion(config, 1)
    motion.reset([np.random.default_rng(seed)])
    measured, mean, std = [], [], []
    for _ in range(steps):
        measured.append(np.array(motion.measured_now[0]))
        mean.append(np.array(motion.forecast_mean[0]))
        std.append(np.array(motion.forecast_std[0]))
        motion.step()
    measured = np.array(measured)
    write_record(path, 0.1 * np.arange(steps), measured, ("heave", "pitch", "roll"))
    return path, {"measured": measured, "mean": np.array(mean), "std": np.array(std)}


def _config(record: Path, **kwargs) -> object:
    return TaskConfig(world="ideal", truth="recorded", record=str(record), **kwargs).motion_config(FLIGHT_DECK_SPOT)


def test_the_truth_is_the_record_and_steps_along_it(tmp_path: Path) -> None:
    path, sim = _simulated(tmp_path / "a.csv", 1)
    motion = RecordedMotion(_config(path), 2)
    motion.reset([np.random.default_rng(5), np.random.default_rng(6)])
    x, y = FLIGHT_DECK_SPOT
    heave, pitch, roll = sim["measured"].T
    z = heave - x * pitch + y * roll
    for _ in range(3):
        for i in range(2):
            t = motion.time_index[i]
            assert motion._warm <= t <= STEPS - 1300 and motion.warmup_s > 200
            np.testing.assert_array_equal(motion.measured_now[i], sim["measured"][t])
            np.testing.assert_allclose(motion.true_now[i], [z[t], (z[t + 1] - z[t - 1]) / 0.2, roll[t], pitch[t]],
                                       rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(motion.true_future[i, :, 0], z[t + np.array(motion._steps)], rtol=1e-12)
        before = motion.true_now.copy()
        motion.step(np.array([True, False]))
        np.testing.assert_array_equal(motion.previous_true[0], before[0])
        np.testing.assert_array_equal(motion.true_now[1], before[1])   # an idle env keeps its sample


def test_kalman_forecasts_are_the_vessel_filters(tmp_path: Path) -> None:
    """On a record of the ideal world the replayed filter forecasts what the motion core's did."""
    path, sim = _simulated(tmp_path / "a.csv", 2)
    motion = RecordedMotion(_config(path), 1)
    motion.reset([np.random.default_rng(0)])
    t = motion.time_index[0]
    scale = sim["std"][t]
    # The replayed filter started from zero at the record's start; the warm-up leaves 5 % of that.
    np.testing.assert_allclose(motion.forecast_mean[0] / scale, sim["mean"][t] / scale, atol=0.1)
    late = (motion._mean[0][-300:] - sim["mean"][-300:]) / sim["std"][-300:]
    assert np.sqrt(np.mean(late**2)) < 0.01                                  # ... and it keeps decaying
    np.testing.assert_allclose(motion.forecast_std[0], sim["std"][t], rtol=1e-6)


def test_seeded_offsets_over_a_folder(tmp_path: Path) -> None:
    _simulated(tmp_path / "a.csv", 3)
    _simulated(tmp_path / "b.csv", 4)
    (tmp_path / "notes.txt").write_text("not a record\n")
    config = _config(tmp_path, predictor="none")
    motion = RecordedMotion(config, 1)
    assert [Path(s).name for s in motion.sources] == ["a.csv", "b.csv"]
    seen = []
    for seed in range(12):
        motion.reset([np.random.default_rng(seed)])
        seen.append((int(motion.record_index[0]), int(motion.time_index[0])))
    again = RecordedMotion(config, 1)
    again.reset([np.random.default_rng(7)])
    assert (int(again.record_index[0]), int(again.time_index[0])) == seen[7]
    assert {r for r, _ in seen} == {0, 1} and len(set(seen)) == len(seen)
    assert np.all(motion.forecast_mean == 0)


@pytest.mark.parametrize("env_id", ["ShipLanding-v0", "CraneTransfer-v0"])
def test_both_envs_run_on_a_record(env_id: str, tmp_path: Path) -> None:
    path, _ = _simulated(tmp_path / "a.csv", 5)
    env = gym.make(env_id, truth="recorded", record=str(path))
    obs, _ = env.reset(seed=1)
    first = obs.copy()
    for _ in range(20):
        obs, reward, terminated, truncated, info = env.step(0)
        assert np.all(np.isfinite(obs))
    assert not np.array_equal(obs, first)
    obs2, _ = gym.make(env_id, truth="recorded", record=str(path)).reset(seed=1)
    np.testing.assert_array_equal(obs2, first)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"truth": "recorded"}, "needs record"),
    ({"record": "x.csv"}, "needs truth = 'recorded'"),
    ({"truth": "recorded", "record": "{tmp}/a.csv", "predictor": "adaptive"}, "not available with truth = 'recorded'"),
    ({"truth": "recorded", "record": "{tmp}/short.csv"}, "truth = 'recorded' needs >="),
    ({"truth": "recorded", "record": "{tmp}/nope.csv"}, "no such file or folder"),
    ({"truth": "recorded", "record": "{tmp}/empty"}, "holds no .csv"),
    ({"truth": "recorded", "record": "{tmp}/deg.csv"}, "degrees"),
])
def test_bad_records_are_refused(kwargs: dict, fragment: str, tmp_path: Path) -> None:
    write_record(tmp_path / "short.csv", 0.1 * np.arange(100), np.zeros((100, 3)), ("heave", "pitch", "roll"))
    write_record(tmp_path / "deg.csv", 0.1 * np.arange(100), np.full((100, 3), 5.0), ("heave", "pitch", "roll"))
    write_record(tmp_path / "a.csv", 0.1 * np.arange(100), np.zeros((100, 3)), ("heave", "pitch", "roll"))
    (tmp_path / "empty").mkdir()
    kwargs = {k: v.format(tmp=tmp_path) if isinstance(v, str) else v for k, v in kwargs.items()}
    with pytest.raises(ValueError, match=fragment.replace("(", r"\(")):
        gym.make("ShipLanding-v0", **kwargs)
