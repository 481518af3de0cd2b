"""The learned predictor (predictors.learned): known optimum on an AR(2), interface contract, files, errors."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from predictors.learned import (  # noqa: E402
    LearnedModel,
    LearnedPredictor,
    LearnedSpec,
    _torch,
    gap_inputs,
    score,
    train_network,
)

PHI = (1.6, -0.8)      # AR(2): complex roots of modulus 0.894, a damped oscillation of period ~12 steps
SIGMA = 0.5
HORIZONS = (1.0, 3.0)  # steps (dt = 1)


def ar2(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """AR(2) samples (..., T) with innovation std SIGMA, started near stationarity (200 steps dropped)."""
    e = rng.standard_normal(shape[:-1] + (shape[-1] + 200,)) * SIGMA
    x = np.zeros_like(e)
    for t in range(2, e.shape[-1]):
        x[..., t] = PHI[0] * x[..., t - 1] + PHI[1] * x[..., t - 2] + e[..., t]
    return x[..., 200:]


def ar2_optimum(x: np.ndarray, steps: int) -> tuple[np.ndarray, float]:
    """The optimal s-step forecast of every x[t] (t >= 1) and its error std (psi weights)."""
    a, b = x[1:].copy(), x[:-1].copy()                  # y_t, y_{t-1}
    for _ in range(steps):
        a, b = PHI[0] * a + PHI[1] * b, a
    psi = [1.0, PHI[0]]
    while len(psi) < steps:
        psi.append(PHI[0] * psi[-1] + PHI[1] * psi[-2])
    return a, SIGMA * float(np.sqrt(np.sum(np.square(psi[:steps]))))


@pytest.fixture(scope="module")
def ar_model() -> LearnedModel:
    """A tiny GRU (8 units) trained 250 iterations on 64 AR(2) records of 300 steps (~10 s)."""
    torch.set_num_threads(1)
    x = ar2(np.random.default_rng(3), (64, 300))[..., None]
    return train_network(x, x, dt=1.0, channels=["y"], outputs=["y"], horizons=HORIZONS, hidden=8,
                         warmup_steps=10, window_steps=60, batch=64, iterations=250, learning_rate=1e-2, seed=0)


def test_ar2_mean_and_std_approach_the_optimum(ar_model: LearnedModel) -> None:
    """One- and three-step forecasts against the AR(2)'s optimum on 4000 fresh samples.

    Tolerances: the mean's rms distance from the optimal forecast < 0.25 of the optimal
    error std (it adds < 6 % to the error variance; a net trained this briefly lands at
    0.1-0.15), the error variance within 12 % of the optimum's (4 standard errors of a
    variance from ~4000 correlated samples is ~9 %, plus the fit's own excess), and the
    median predicted std within 10 % of the optimal std (the std is learned with the mean
    from 16 k scored windows per iteration; it settles within a few %).
    """
    y = ar2(np.random.default_rng(99), (4001,))
    f = LearnedPredictor(ar_model).run(y[:, None])
    warm = ar_model.spec.warmup_steps
    for j, h in enumerate(HORIZONS):
        s = int(h)
        best, best_std = ar2_optimum(y, s)                       # forecasts of y[t + s] issued at t >= 1
        mean, std = f.mean[1:, j, 0], f.std[1:, j, 0]
        ok = np.arange(1, len(y)) >= warm
        ok[len(ok) - s:] = False
        truth = np.concatenate([y[1 + s:], np.full(s, np.nan)])      # y[t + s] for t = 1, 2, ...
        distance = np.sqrt(np.mean((mean[ok] - best[ok]) ** 2)) / best_std
        ratio = np.mean((truth[ok] - mean[ok]) ** 2) / best_std**2
        assert distance < 0.25, (h, distance)
        assert abs(ratio - 1.0) < 0.12, (h, ratio)
        assert abs(np.median(std[ok]) / best_std - 1.0) < 0.10, (h, np.median(std[ok]), best_std)


def untrained(hidden: int = 6, warmup: int = 5, cell: str = "gru") -> LearnedModel:
    """A small untrained model of two channels and two outputs (fixed torch seed)."""
    torch.manual_seed(1)
    spec = LearnedSpec(dt=0.5, channels=("a", "b"), outputs=("p", "q"), horizons=(0.5, 1.0, 2.5),
                       input_mean=(0.1, -0.2), input_scale=(2.0, 0.5), output_mean=(0.0, 1.0),
                       output_scale=(1.5, 3.0), cell=cell, hidden=hidden, warmup_steps=warmup)
    return LearnedModel(spec)


@pytest.mark.parametrize("cell", ["gru", "lstm"])
def test_run_equals_stepwise_updates_with_gaps(cell: str) -> None:
    model = untrained(cell=cell)
    record = np.random.default_rng(0).standard_normal((40, 2))
    record[12:15, 0] = np.nan        # a gap in one channel
    record[20] = np.nan              # a whole missing sample
    p = LearnedPredictor(model)
    batch = p.run(record)
    assert batch.mean.shape == batch.std.shape == (40, 3, 2)
    q = LearnedPredictor(model)
    for t, row in enumerate(record):
        q.update(row)
        f = q.forecast()
        np.testing.assert_allclose(f.mean, batch.mean[t], rtol=1e-5, atol=1e-6, equal_nan=True)
        np.testing.assert_allclose(f.std, batch.std[t], rtol=1e-5, atol=1e-6, equal_nan=True)
    # n samples in one update: the same state as n single updates
    r = LearnedPredictor(model)
    r.update(record[:25])
    r.update(record[25:])
    assert r.steps_seen == 40
    np.testing.assert_allclose(r.forecast().mean, batch.mean[-1], rtol=1e-5, atol=1e-6)
    # run leaves the state where it ended: one more sample continues the record
    p.update([0.3, 0.3])
    q.update([0.3, 0.3])
    np.testing.assert_allclose(p.forecast().mean, q.forecast().mean, rtol=1e-5, atol=1e-6)


def test_nan_before_warmup_then_finite_positive_std() -> None:
    p = LearnedPredictor(untrained(warmup=5))
    assert np.all(np.isnan(p.forecast().mean))
    f = p.run(np.ones((8, 2)))
    assert np.all(np.isnan(f.mean[:4])) and np.all(np.isnan(f.std[:4]))
    assert np.all(np.isfinite(f.mean[4:])) and np.all(f.std[4:] > 0)
    p.reset()
    p.update(np.ones((4, 2)))
    assert np.all(np.isnan(p.forecast().std))
    p.update([1.0, 1.0])
    assert np.all(np.isfinite(p.forecast().std))


def test_horizon_and_output_subsets_select_columns() -> None:
    model = untrained()
    record = np.random.default_rng(1).standard_normal((10, 2))
    full = LearnedPredictor(model).run(record)
    part = LearnedPredictor(model, horizons=[2.5, 0.5], outputs=["q"]).run(record)
    np.testing.assert_array_equal(part.mean, full.mean[:, [2, 0]][:, :, [1]])
    np.testing.assert_array_equal(part.std, full.std[:, [2, 0]][:, :, [1]])


def test_gap_inputs_hold_the_last_value_and_flag() -> None:
    y = np.array([[1.0, np.nan], [np.nan, 4.0], [3.0, np.nan], [np.nan, np.nan]])
    x, held = gap_inputs(y, np.array([1.0, 0.0]), np.array([2.0, 4.0]))
    np.testing.assert_array_equal(x[:, :2], [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 1.0]])
    np.testing.assert_array_equal(x[:, 2:], np.isnan(y).astype(float))
    np.testing.assert_array_equal(held, [1.0, 1.0])
    x2, _ = gap_inputs(y[:1], np.array([1.0, 0.0]), np.array([2.0, 4.0]), held=np.array([5.0, 6.0]))
    np.testing.assert_array_equal(x2[0, :2], [0.0, 6.0])


def test_save_load_round_trip_gives_identical_forecasts(tmp_path) -> None:
    model = untrained()
    model.record = {"data": {"what": "test"}}
    model.save(tmp_path / "m")
    config = json.loads((tmp_path / "m" / "config.json").read_text())
    assert config["spec"]["hidden"] == 6 and config["torch_version"] == torch.__version__
    assert config["data"] == {"what": "test"}
    loaded = LearnedPredictor.load(tmp_path / "m", dt=0.5, channels=["a", "b"], horizons=[1.0])
    record = np.random.default_rng(2).standard_normal((12, 2))
    np.testing.assert_array_equal(loaded.run(record).mean, LearnedPredictor(model, horizons=[1.0]).run(record).mean)
    assert loaded.model.record["data"] == {"what": "test"}


def test_training_repeats_exactly_with_its_seed() -> None:
    x = ar2(np.random.default_rng(5), (8, 60))[..., None]
    kw = dict(dt=1.0, channels=["y"], outputs=["y"], horizons=[1.0], hidden=4, warmup_steps=5,
              window_steps=20, batch=4, iterations=4, gap_rate=0.05, gap_length=3.0)
    a, b = train_network(x, x, seed=7, **kw), train_network(x, x, seed=7, **kw)
    c = train_network(x, x, seed=8, **kw)
    for (name, pa), pb, pc in zip(a.network.state_dict().items(), b.network.state_dict().values(),
                                  c.network.state_dict().values()):
        assert torch.equal(pa, pb), name
    assert not all(torch.equal(pa, pc) for pa, pc in zip(a.network.state_dict().values(),
                                                          c.network.state_dict().values()))
    assert a.record["training"]["seed"] == 7


def test_load_errors_name_the_problem(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="config.json is missing"):
        LearnedPredictor.load(tmp_path / "nothing")
    untrained().save(tmp_path / "m")
    with pytest.raises(ValueError, match=r"dt = 0.1 s does not match .* dt = 0.5 s"):
        LearnedPredictor.load(tmp_path / "m", dt=0.1)
    with pytest.raises(ValueError, match=r"channels = \['b', 'a'\] do not match .* \['a', 'b'\]"):
        LearnedPredictor.load(tmp_path / "m", channels=["b", "a"])
    with pytest.raises(ValueError, match=r"horizons \[1.5\] s are not among the model's trained horizons"):
        LearnedPredictor.load(tmp_path / "m", horizons=[1.5])
    with pytest.raises(ValueError, match=r"outputs \['z'\] are not among the model's outputs \['p', 'q'\]"):
        LearnedPredictor.load(tmp_path / "m", outputs=["z"])
    with pytest.raises(TypeError, match="dt must be a real number"):
        LearnedPredictor.load(tmp_path / "m", dt="0.5")
    path = tmp_path / "m" / "config.json"
    config = json.loads(path.read_text())
    config["spec"]["hidden"] = 7
    path.write_text(json.dumps(config))
    with pytest.raises(ValueError, match="weights do not match the config's architecture"):
        LearnedPredictor.load(tmp_path / "m")
    config["spec"]["cell"] = "rnn"
    path.write_text(json.dumps(config))
    with pytest.raises(ValueError, match=r"bad spec .*cell = 'rnn' is not valid"):
        LearnedPredictor.load(tmp_path / "m")
    path.write_text("{not json")
    with pytest.raises(ValueError, match="not readable JSON"):
        LearnedPredictor.load(tmp_path / "m")
    path.write_text(json.dumps({"format": "something else"}))
    with pytest.raises(ValueError, match="not a 'ship-env learned predictor' config"):
        LearnedPredictor.load(tmp_path / "m")


def test_training_argument_errors() -> None:
    x = np.zeros((2, 50, 1))
    kw = dict(dt=1.0, channels=["y"], outputs=["y"], horizons=[1.0], hidden=2, warmup_steps=5, window_steps=10)
    with pytest.raises(ValueError, match=r"iterations = 0 is outside the valid range \[1, inf\)"):
        train_network(x, x, iterations=0, **kw)
    with pytest.raises(ValueError, match=r"learning_rate = 2.0 is outside the valid range \(0, 1\]"):
        train_network(x, x, learning_rate=2.0, **kw)
    with pytest.raises(TypeError, match="seed must be an integer"):
        train_network(x, x, seed=1.5, **kw)
    with pytest.raises(ValueError, match=r"inputs must have shape \(R, T, 1\)"):
        train_network(np.zeros((2, 50, 3)), x, **kw)
    with pytest.raises(ValueError, match="same \\(R, T\\)"):
        train_network(x, np.zeros((2, 40, 1)), **kw)
    with pytest.raises(ValueError, match="targets must be finite"):
        train_network(x, np.full((2, 50, 1), np.nan), **kw)
    with pytest.raises(ValueError, match="too short"):
        train_network(x, x, **{**kw, "window_steps": 50})
    with pytest.raises(ValueError, match=r"horizons must be multiples of dt"):
        train_network(x, x, **{**kw, "horizons": [1.5]})
    with pytest.raises(ValueError, match=r"hidden = 0 is outside the valid range"):
        train_network(x, x, **{**kw, "hidden": 0})
    with pytest.raises(ValueError, match="input_scale must be positive"):
        LearnedSpec(dt=1.0, channels=("y",), outputs=("y",), horizons=(1.0,), input_mean=(0.0,),
                    input_scale=(0.0,), output_mean=(0.0,), output_scale=(1.0,))
    with pytest.raises(TypeError, match="model must be a LearnedModel"):
        LearnedPredictor("model.pt")
    with pytest.raises(ValueError, match=r"record must have shape \(T, 2\)"):
        LearnedPredictor(untrained()).run(np.zeros((5, 3)))


def test_score_against_known_errors() -> None:
    from predictors.interface import Forecast

    mean = np.zeros((4, 1, 1))
    truth = np.array([1.0, -1.0, 3.0, np.nan]).reshape(4, 1, 1)
    s = score([Forecast(mean, np.full_like(mean, 2.0))], [truth], np.array([2.0]))
    assert s.count[0, 0] == 3
    np.testing.assert_allclose(s.rms_error[0, 0], np.sqrt(11 / 3))
    np.testing.assert_allclose(s.coverage_1sd[0, 0], 2 / 3)
    np.testing.assert_allclose(s.nll[0, 0], np.mean([0.125, 0.125, 1.125]) + 0.5 * np.log(2 * np.pi))


def test_missing_torch_names_the_rl_extra(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "torch", None)
    with pytest.raises(ImportError, match=r"rl extra"):
        _torch()


def test_committed_predictor_loads_and_forecasts_the_envs_quantities() -> None:
    from ship_env.envs.config import DEFAULT_HORIZONS
    from ship_env.studies.learned_predictor import DEFAULT_PATH, load_default, simulate_records

    if not (DEFAULT_PATH / "weights.pt").is_file():
        pytest.skip("no committed weights (python scripts/train_learned_predictor.py makes them)")
    p = load_default(dt=0.1, channels=["heave", "pitch", "roll"], horizons=DEFAULT_HORIZONS)
    assert p.outputs == ("z", "vz", "roll", "pitch")
    config = json.loads((DEFAULT_PATH / "config.json").read_text())
    assert config["data"]["world"] == "realistic" and "validation" in config
    inputs, targets, _ = simulate_records(2, 400, seed=77, sea_state=6)
    f = p.run(inputs[0])
    assert np.all(np.isfinite(f.mean[p.warmup_steps - 1:])) and np.all(f.std[p.warmup_steps - 1:] > 0)
    # Trained, not constant: the 0.5 s z forecast follows the true z 0.5 s later.
    t = np.arange(p.warmup_steps, 400 - 5)
    assert np.corrcoef(f.mean[t, 0, 0], targets[0, t + 5, 0])[0, 1] > 0.8


def test_training_command_is_reproducible(tmp_path, capsys, repo_root) -> None:
    """scripts/train_learned_predictor.py (= ship-env train-predictor) twice, tiny settings: the
    same weights, a loadable directory, the validation in the config and on stdout."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("train_script", repo_root / "scripts" / "train_learned_predictor.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    tiny = ["--records", "3", "--record-s", "60", "--validation-records", "2", "--iterations", "2", "--batch", "2",
            "--hidden", "4", "--no-bound", "--json"]
    outputs = []
    for run in ("a", "b"):
        assert script.main(["--out", str(tmp_path / run), *tiny]) == 0
        outputs.append(json.loads(capsys.readouterr().out))
    assert outputs[0]["validation"] == outputs[1]["validation"]
    a, b = (LearnedModel.load(tmp_path / run) for run in ("a", "b"))
    for pa, pb in zip(a.network.state_dict().values(), b.network.state_dict().values()):
        assert torch.equal(pa, pb)
    config = json.loads((tmp_path / "a" / "config.json").read_text())
    assert config["data"]["records"] == 3 and config["data"]["sea"] == {"hs": [1.88, 7.5], "peak_period": [8.8, 15.0]}
    assert set(config["validation"]) == {"random_seas", "sea_state_6"}
    assert config["validation"]["sea_state_6"]["data"]["seed"] != config["data"]["seed"]
    with pytest.raises(SystemExit):
        script.main(["--out", str(tmp_path / "c"), "--iterations", "0"])
    assert "--iterations must be a positive whole number" in capsys.readouterr().err


def test_committed_predictor_widens_its_std_in_a_gap() -> None:
    """A 3 s gap in every channel: the std at its end is wider than without the gap at every
    horizon, and several times wider at 0.5 s, where the held value is most stale (the
    network reads the gap flags; trained with 1 % of samples in gaps of mean 1 s)."""
    from ship_env.studies.learned_predictor import DEFAULT_PATH, load_default, simulate_records

    if not (DEFAULT_PATH / "weights.pt").is_file():
        pytest.skip("no committed weights (python scripts/train_learned_predictor.py makes them)")
    p = load_default()
    inputs, _, _ = simulate_records(4, 700, seed=4242, sea_state=6)
    gapped = inputs.copy()
    gapped[:, 600:630] = np.nan
    plain = np.mean([p.run(x).std[629] for x in inputs], axis=0)
    wide = np.mean([p.run(x).std[629] for x in gapped], axis=0)
    assert np.all(wide > plain)
    assert np.all(wide[0] > 3.0 * plain[0])
