"""Training data, training and validation of the learned predictor (predictors.learned) in the realistic world.

Records are simulated by the realistic world's motion core (:class:`ship_env.motion.field.WaveFieldMotion`
with ``predictor="none"``: no filter is built): the inputs are the noisy measurements
``motion.measured_now`` (heave m, pitch rad, roll rad at the CG, hull vibration included),
the targets the landing spot's true ``motion.true_now`` (z m, vz m/s, roll rad, pitch rad)
gathered over time, so the target of horizon h after sample t is the truth at t + h.
Training seas are random: Hs and peak period drawn uniformly per record over sea states
4-7 (Bales 1983: Hs 1.88-7.5 m, Tp 8.8-15 s), short-crested, at one heading and speed
(the envs' defaults: 135 deg, 4.72 m/s); the validation uses other seeds, on the same
random seas and on the fixed sea state 6, where the optimal linear predictor
(``ship_env.motion.field.optimal_predictor``) gives the bound.

``python scripts/train_learned_predictor.py`` runs :func:`train_and_validate` and saves
the result in :data:`DEFAULT_PATH`.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from predictors.learned import LearnedModel, LearnedPredictor, score, train_network
from ship_env.sea.state import SEA_STATE_TABLE

__all__ = ["DEFAULT_PATH", "SEA_STATES", "TRAIN_SEED", "VALIDATION_SEED", "bound", "load_default", "sea_keywords",
           "simulate_records", "train_and_validate", "validate"]

#: Where the trained predictor lives (config.json + weights.pt).
DEFAULT_PATH = Path(__file__).resolve().parents[1] / "data" / "predictors" / "gru-realistic"
#: Seeds of the training and the validation records (record i uses default_rng([seed, i])).
TRAIN_SEED = 12
VALIDATION_SEED = 1012
#: Sea states the training seas span (their Hs and Tp as the range ends).
SEA_STATES = (4, 7)
#: Records simulated per motion core at once.
_CHUNK = 32


def sea_keywords(sea_state: int | None = None) -> dict[str, Any]:
    """The TaskConfig sea keywords: a fixed sea state, or the range over SEA_STATES."""
    if sea_state is not None:
        return {"sea_state": int(sea_state)}
    (hs0, tp0, _), (hs1, tp1, _) = SEA_STATE_TABLE[SEA_STATES[0]], SEA_STATE_TABLE[SEA_STATES[1]]
    return {"hs": (float(hs0), float(hs1)), "peak_period": (float(tp0), float(tp1))}


def simulate_records(n_records: int, steps: int, seed: int, *, sea_state: int | None = None,
                     progress: Callable[[int], Any] | None = None,
                     **env_kwargs: Any) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """Simulate realistic-world records: measured (R, T, 3) and the spot's true (R, T, 4).

    Record i runs from ``numpy.random.default_rng([seed, i])`` (its sea, phases, noise);
    ``sea_state`` None draws the sea over :data:`SEA_STATES`. ``env_kwargs`` go to the
    TaskConfig (e.g. ``heading``). Returns inputs, targets and a JSON-ready description.
    """
    from ship_env.envs.config import TaskConfig
    from ship_env.motion import deck_motion
    from ship_env.vessels.particulars import FLIGHT_DECK_SPOT

    config = TaskConfig(world="realistic", predictor="none", **sea_keywords(sea_state), **env_kwargs)
    motion_config = config.motion_config(FLIGHT_DECK_SPOT)
    m = len(motion_config.measured)
    inputs, targets = np.empty((n_records, steps, m)), np.empty((n_records, steps, 4))
    seas = np.empty((n_records, 4))
    for start in range(0, n_records, _CHUNK):
        idx = np.arange(start, min(start + _CHUNK, n_records))
        motion = deck_motion(motion_config, len(idx))
        motion.reset([np.random.default_rng([seed, int(i)]) for i in idx])
        seas[idx] = motion.sea_params
        for t in range(steps):
            inputs[idx, t] = motion.measured_now
            targets[idx, t] = motion.true_now
            motion.step()
        if progress is not None:
            progress(len(idx))
    info = {"world": "realistic", "motion_core": type(motion).__name__, "vessel": config.vessel,
            "point": list(FLIGHT_DECK_SPOT), "measured": list(motion_config.measured),
            "quantities": ["z", "vz", "roll", "pitch"], "sea": sea_keywords(sea_state),
            "heading": float(motion_config.heading), "speed": float(motion_config.speed),
            "spreading": str(config.spreading), "vibration": bool(config.vibration), "dt": float(config.dt),
            "records": int(n_records), "steps": int(steps), "seed": int(seed),
            "seeds": f"numpy.random.default_rng([{seed}, i]) for i in 0..{n_records - 1}",
            "hs_range_drawn": [float(seas[:, 0].min()), float(seas[:, 0].max())],
            "peak_period_range_drawn": [float(seas[:, 1].min()), float(seas[:, 1].max())],
            **{k: v for k, v in env_kwargs.items() if isinstance(v, (int, float, str))}}
    return inputs, targets, info


def _aligned(targets: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """(T, H, k) truth at t + steps (NaN past the end) from targets (T, k)."""
    T = len(targets)
    padded = np.concatenate([targets, np.full((int(steps.max()), targets.shape[1]), np.nan)])
    return padded[np.arange(T)[:, None] + steps[None, :]]


def validate(model: LearnedModel, inputs: np.ndarray, targets: np.ndarray) -> dict[str, Any]:
    """Run the predictor over each whole record (R, T, m) from a fresh start; scores per horizon.

    Returns JSON-ready lists over the horizons per output: ``error_pct`` (rms error % of
    the rms truth), ``nll`` (mean Gaussian NLL in units of the output scales),
    ``coverage_1sd`` (% inside +-1 sd), and ``samples`` scored.
    """
    predictor = LearnedPredictor(model)
    steps = np.asarray(model.spec.horizon_steps)
    forecasts = [predictor.run(record) for record in inputs]
    truths = [_aligned(t, steps) for t in targets]
    s = score(forecasts, truths, np.asarray(model.spec.output_scale))
    names = model.spec.outputs
    return {"horizons_s": list(model.spec.horizons), "records": int(len(inputs)), "steps": int(inputs.shape[1]),
            "samples": int(s.count.min()),
            "error_pct": {q: s.error_pct[:, j].round(2).tolist() for j, q in enumerate(names)},
            "nll": {q: s.nll[:, j].round(4).tolist() for j, q in enumerate(names)},
            "coverage_1sd": {q: (100 * s.coverage_1sd[:, j]).round(1).tolist() for j, q in enumerate(names)}}


def bound(sea_state: int = 6, **env_kwargs: Any) -> dict[str, Any]:
    """The optimal linear predictor's error % of the rms motion per horizon (fixed sea)."""
    from ship_env.envs.config import TaskConfig
    from ship_env.motion.field import optimal_predictor
    from ship_env.vessels.particulars import FLIGHT_DECK_SPOT

    config = TaskConfig(world="realistic", predictor="none", sea_state=sea_state, **env_kwargs)
    wiener = optimal_predictor(config.motion_config(FLIGHT_DECK_SPOT))
    pct = 100.0 * wiener.error_std[1:] / wiener.target_std[None, :]   # row 0 is the estimate now
    return {"sea_state": sea_state, "horizons_s": list(config.horizons),
            "error_pct": {q: pct[:, j].round(2).tolist() for j, q in enumerate(("z", "vz", "roll", "pitch"))}}


def train_and_validate(out: Path | str | None = DEFAULT_PATH, *, records: int = 256, record_s: float = 300.0,
                       validation_records: int = 32, hidden: int = 64, layers: int = 1, cell: str = "gru",
                       iterations: int = 1500, batch: int = 48, warmup_s: float = 20.0, window_s: float = 40.0,
                       learning_rate: float = 3e-3, gap_rate: float = 0.01, seed: int = TRAIN_SEED,
                       with_bound: bool = True, progress: bool = True,
                       log: Callable[[str], Any] = print) -> tuple[LearnedModel, dict[str, Any]]:
    """Simulate, train, validate (random seas and sea state 6) and save into ``out`` (None: no file).

    Training records ``default_rng([seed, i])``, validation ``default_rng([VALIDATION_SEED,
    i])`` (random seas) and ``default_rng([VALIDATION_SEED + 1, i])`` (sea state 6); the
    network, window and gap draws from ``seed``. Returns the model and its validation dict
    (also in the saved config).
    """
    import torch

    from ship_env.envs.config import DEFAULT_HORIZONS

    torch.set_num_threads(1)
    clock = time.perf_counter()
    dt = 0.1
    horizons = tuple(DEFAULT_HORIZONS)
    longest = int(round(horizons[-1] / dt))
    steps = int(round(record_s / dt)) + longest
    log(f"simulating {records} training records of {record_s:g} s ...")
    inputs, targets, data = simulate_records(records, steps, seed)
    log(f"  {time.perf_counter() - clock:.0f} s; simulating {validation_records} + {validation_records // 2} "
        "validation records ...")
    v_random = simulate_records(validation_records, steps, VALIDATION_SEED)
    v_fixed = simulate_records(validation_records // 2, steps, VALIDATION_SEED + 1, sea_state=6)
    simulated = time.perf_counter() - clock
    log(f"  {simulated:.0f} s; training ({iterations} iterations of {batch} windows) ...")
    model = train_network(inputs, targets, dt=dt, channels=data["measured"], outputs=data["quantities"],
                          horizons=horizons, cell=cell, hidden=hidden, layers=layers,
                          warmup_steps=int(round(warmup_s / dt)), window_steps=int(round(window_s / dt)),
                          batch=batch, iterations=iterations, learning_rate=learning_rate, gap_rate=gap_rate,
                          seed=seed, progress=progress, record={"data": data})
    trained = time.perf_counter() - clock - simulated
    log(f"  {trained:.0f} s; validating ...")
    validation = {"random_seas": {**validate(model, *v_random[:2]), "data": v_random[2]},
                  "sea_state_6": {**validate(model, *v_fixed[:2]), "data": v_fixed[2]}}
    if with_bound:
        validation["sea_state_6"]["optimal_linear_bound"] = bound(6)
    model.record["validation"] = validation
    model.record["wall_time_s"] = {"simulation": round(simulated, 1), "training": round(trained, 1),
                                   "total": round(time.perf_counter() - clock, 1)}
    model.record["command"] = {"run": "python scripts/train_learned_predictor.py (or ship-env train-predictor)",
                               "arguments": {"records": records, "record_s": record_s,
                                             "validation_records": validation_records, "hidden": hidden,
                                             "layers": layers, "cell": cell, "iterations": iterations,
                                             "batch": batch, "warmup_s": warmup_s, "window_s": window_s,
                                             "learning_rate": learning_rate, "gap_rate": gap_rate, "seed": seed}}
    if out is not None:
        from ship_env.files import atomic_directory

        with atomic_directory(out, owned=("config.json", "weights.pt"), name="--out") as tmp:
            model.save(tmp)
        log(f"saved {out}")
    return model, validation


def load_default(**kwargs: Any) -> LearnedPredictor:
    """The committed learned predictor (:data:`DEFAULT_PATH`); keywords as LearnedPredictor.load."""
    return LearnedPredictor.load(DEFAULT_PATH, **kwargs)
