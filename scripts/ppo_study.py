"""PPO with and without forecasts, per training seed, against the rule agents (issue 11).

    python scripts/ppo_study.py                       # everything: train what is missing, evaluate, write tables
    python scripts/ppo_study.py --worlds ideal --variants base,norm
    python scripts/ppo_study.py --quick               # smoke test: tiny budgets, tables in --out only

PPO (the project's settings, agents/training.py) trained with Kalman forecasts and
without (``predictor`` "kalman" / "none"), training seeds 0, 1, 2, the same budget, in

* the ideal world, sea state 5 (the papers' sea, 135 deg, 4.72 m/s), evaluated there;
* the realistic world with random seas (each env draws Hs and peak period uniformly in
  sea states 4-7's span every episode: 1.88-7.5 m, 8.7-15 s), evaluated in the realistic
  world on the quick grid's sea states 4, 5, 6 and 7.

Every model and the rule agents (``immediate``, ``non-predictive``, ``energy-index``, ``predictive``)
run on the same evaluation episodes (agents.benchmark.run_benchmark: episode e has seed
e, disjoint from training's seeds and EvalCallback's 1,000,000+). Variants (``--variants``,
VARIANTS below) change one setting at a time: observation normalization, budget,
entropy bonus, rollout length, network size.

Runs live in ``--out`` (default results/ppo_study/WORLD/VARIANT-PREDICTOR-sSEED/), one
directory per training run as ``ship-env train`` writes it, plus ``timing.json`` and one
``eval_*.json`` per evaluation: a run or evaluation whose inputs are unchanged is reused,
so the study can be extended a variant at a time. Tables (docs/tables/ppo_WORLD.md,
docs/tables/ppo_summary.md, docs/tables/ppo_curves.md) are written atomically.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from agents import benchmark as bench  # noqa: E402
from agents.training import TrainConfig, train  # noqa: E402
from ship_env.files import atomic_directory, write_atomic  # noqa: E402
from ship_env.sea import SeaState  # noqa: E402

ENV = "ShipLanding-v0"
RULES = ("immediate", "non-predictive", "energy-index", "predictive")
PREDICTORS = ("kalman", "none")
SEEDS = (0, 1, 2)
TIMESTEPS = 1_000_000
EPISODES = 500
EVAL_SEED = 0
OWNED = ("config.json", "model.zip", "best_model.zip", "evaluations.npz", "checkpoints", "vecnormalize.pkl")


@dataclass(frozen=True)
class World:
    """Where a study's agents are trained and evaluated."""

    name: str
    env_kwargs: dict[str, Any]           # training env's keywords (the sea: fixed or (low, high) ranges)
    eval_codes: tuple[int, ...]          # sea states of the evaluation grid
    description: str
    timesteps: int = TIMESTEPS           # training budget per run, env steps
    eval_freq: int = 100_000             # env steps between EvalCallback's evaluations
    eval_episodes: int = 100             # EvalCallback's episodes per evaluation
    episodes: int = EPISODES             # evaluation episodes per agent and sea


def _span(codes: tuple[int, ...]) -> dict[str, tuple[float, float]]:
    """Hs (m) and peak period (s) from the smallest to the largest of these sea states'."""
    seas = [SeaState.from_code(c) for c in codes]
    return {"hs": (min(s.hs for s in seas), max(s.hs for s in seas)),
            "peak_period": (min(s.peak_period for s in seas), max(s.peak_period for s in seas))}


_SS5 = SeaState.from_code(5)
WORLDS = {
    "ideal": World("ideal", {"world": "ideal", "hs": _SS5.hs, "peak_period": _SS5.peak_period}, (5,),
                   "ideal world, trained and evaluated in sea state 5"),
    # Every reset in the realistic world runs a minute of past record through the filter
    # bank (ship_env.motion.field.WARMUP_S): with episodes of about 60 steps, a training
    # step costs some 3 ms of CPU there against the ideal world's 0.1 ms, so its budget
    # and its evaluation are smaller (the same for both predictors and every seed).
    "realistic": World("realistic", {"world": "realistic", **_span((4, 5, 6, 7))}, (4, 5, 6, 7),
                       "realistic world, trained on random seas (Hs and Tp uniform over sea states 4-7's span, "
                       "one sea per env and episode), evaluated in sea states 4-7",
                       timesteps=100_000, eval_freq=25_000, eval_episodes=50, episodes=100),
}


@dataclass(frozen=True)
class Variant:
    """One training setting, changed from the project's (agents/training.py) defaults."""

    description: str
    hyperparams: dict[str, Any] = field(default_factory=dict)
    normalize_obs: bool | None = None    # None: TrainConfig's default
    commit_prior: float | None = None    # TrainConfig.commit_prior
    timesteps_factor: int = 1
    seeds: tuple[int, ...] = SEEDS
    clone: bool = False                  # no PPO: the policy network fitted to the predictive rule's actions
    init_from: str | None = None         # PPO starts from this variant's model of the same world and seed


VARIANTS = {
    "base": Variant("the project's settings (agents/training.py HYPERPARAMS, TrainConfig)"),
    "norm": Variant("observation normalization on (VecNormalize, folded into the saved model)",
                    normalize_obs=True),
    "raw": Variant("observation normalization off", normalize_obs=False),
    "2m": Variant("2x the budget (2 M steps in the ideal world)", timesteps_factor=2, seeds=(0,)),
    "3m": Variant("3x the budget (3 M steps in the ideal world)", timesteps_factor=3, seeds=(0,)),
    "hold": Variant("the untrained policy commits with probability 0.02 per step (holds 5 s on average) instead "
                    "of 0.5", commit_prior=0.02),
    "gamma999": Variant("discount 0.999 instead of 0.99 (a 100 s horizon: waiting 1 s costs 1 % of the return "
                        "instead of 10 %)", {"gamma": 0.999}),
    "ent0": Variant("no entropy bonus (ent_coef 0)", {"ent_coef": 0.0}),
    "ent03": Variant("entropy bonus 0.03", {"ent_coef": 0.03}),
    "nsteps256": Variant("rollouts of 256 steps per env (n_steps 256, batch 1024)",
                         {"n_steps": 256, "batch_size": 1024}),
    "big": Variant("larger networks (256, 256)", {"policy_kwargs": {"net_arch": [256, 256]}}),
    "bc": Variant("no RL: PPO's policy network fitted by behaviour cloning to the predictive rule's actions "
                  "(200,000 samples from the training envs, 10 epochs): can the network represent the rule?",
                  clone=True),
}
VARIANTS["bcppo"] = Variant("PPO (the project's settings) started from the behaviour clone ('bc') of the same seed",
                            init_from="bc")
VARIANTS["base+1m"] = Variant("the base run trained 1 M steps more from its final model (2 M in all; a fresh "
                              "rollout buffer, the learning rate is constant)", init_from="base", seeds=(0,))
#: Behaviour cloning: samples (env steps of the rule in the training envs) and epochs.
CLONE_SAMPLES = 200_000
CLONE_EPOCHS = 10


# --------------------------------------------------------------------------- training

def run_config(world: World, variant: Variant, predictor: str, seed: int, timesteps: int | None = None,
               quick: bool = False) -> TrainConfig:
    """The TrainConfig of one run (validated); ``timesteps`` None: the world's budget."""
    default = TrainConfig(algo="ppo")
    budget = world.timesteps if timesteps is None else timesteps
    eval_freq = max(budget // 10, 64) if quick else world.eval_freq
    config = TrainConfig(
        algo="ppo", env=ENV, predictor=predictor, timesteps=budget * variant.timesteps_factor, seed=seed,
        n_envs=4 if quick else default.n_envs, eval_freq=eval_freq,
        eval_episodes=4 if quick else world.eval_episodes,
        checkpoint_freq=max(budget // 2, 64) if quick else default.checkpoint_freq,
        env_kwargs=dict(world.env_kwargs), hyperparams=json.loads(json.dumps(variant.hyperparams)),
        normalize_obs=default.normalize_obs if variant.normalize_obs is None else variant.normalize_obs,
        commit_prior=variant.commit_prior if variant.commit_prior is not None else default.commit_prior)
    return config.validate()


def _comparable(record: dict[str, Any]) -> dict[str, Any]:
    keys = ("algo", "env", "predictor", "timesteps", "seed", "n_envs", "eval_freq", "eval_episodes",
            "env_kwargs", "hyperparams")
    out = {k: record.get(k) for k in keys}
    out["normalize_obs"] = bool(record.get("normalize_obs", False))
    out["commit_prior"] = record.get("commit_prior")
    out["init_policy"] = record.get("init_policy")
    return json.loads(json.dumps(out))


def ensure_trained(run: Path, config: TrainConfig, log: list[str]) -> float | None:
    """Train ``run`` unless it holds a finished run of the same configuration; returns the
    training wall time, s (None if unknown)."""
    wanted = _comparable(asdict(config))
    saved = run / "config.json"
    if (run / "model.zip").exists() and saved.exists() and _comparable(json.loads(saved.read_text())) == wanted:
        timing = run / "timing.json"
        return json.loads(timing.read_text()).get("train_s") if timing.exists() else None
    from agents.cli.args import progress_bar

    started = time.perf_counter()
    with atomic_directory(run, owned=OWNED, name="run") as tmp:
        with progress_bar(f"train {run.parent.name}/{run.name}", total=config.timesteps, unit="step") as bar:
            train(config, tmp, progress=bar.update)
    elapsed = time.perf_counter() - started
    write_atomic(run / "timing.json", json.dumps({"train_s": round(elapsed, 1)}) + "\n")
    log.append(f"trained {run} in {elapsed:.0f} s")
    return elapsed


def ensure_cloned(run: Path, config: TrainConfig, samples: int, epochs: int, log: list[str]) -> float | None:
    """Fit PPO's MlpPolicy (the project's hyperparameters, seeded) to the predictive rule's
    actions on the training envs' observations by cross-entropy; saved as ``run`` with a
    config.json like a trained run's. Before the commit the state does not depend on the
    policy (the sea does not care), so cloning on the rule's own episodes covers what the
    clone meets. Returns the wall time, s (None if reused)."""
    import torch
    from stable_baselines3 import PPO

    from agents.cli.args import progress_bar
    from agents.files import save_model_atomic
    from agents.rules import TaskSpec, make_rule_agent
    from agents.training import make_env, versions

    record = {**asdict(config), "timesteps": 0, "clone": {"agent": "predictive", "samples": samples, "epochs": epochs}}
    wanted = json.loads(json.dumps(record))
    saved = run / "config.json"
    if (run / "model.zip").exists() and saved.exists():
        have = json.loads(saved.read_text())
        if all(have.get(k) == v for k, v in wanted.items() if k != "notes"):  # notes: what the fit said
            timing = run / "timing.json"
            return json.loads(timing.read_text()).get("train_s") if timing.exists() else None
    started = time.perf_counter()
    torch.set_num_threads(1)
    torch.manual_seed(config.seed)
    probe = bench.make_vector_env(ENV, 1, config.env_kwargs, config.predictor)
    rule = make_rule_agent("predictive", TaskSpec.from_env(probe))
    probe.close()
    env = make_env(config, config.n_envs, config.seed)
    obs_rows, act_rows = [], []
    obs = env.reset()
    with progress_bar(f"clone {run.name}: samples", total=samples, unit="step") as bar:
        for _ in range(-(-samples // config.n_envs)):
            action, _ = rule.predict(obs)
            obs_rows.append(np.array(obs, dtype=np.float32))
            act_rows.append(np.asarray(action, dtype=np.int64))
            obs, _, _, _ = env.step(action)
            bar.update(config.n_envs)
    X = torch.as_tensor(np.concatenate(obs_rows))
    y = torch.as_tensor(np.concatenate(act_rows))
    model = PPO("MlpPolicy", env, seed=config.seed, device="cpu", **config.hyperparams)
    optimizer = torch.optim.Adam(model.policy.parameters(), lr=1e-3)
    generator = torch.Generator().manual_seed(config.seed)
    losses = []
    with progress_bar(f"clone {run.name}: epochs", total=epochs, unit="epoch") as bar:
        for _ in range(epochs):
            order = torch.randperm(len(y), generator=generator)
            total = 0.0
            for start in range(0, len(y), 1024):
                idx = order[start:start + 1024]
                loss = -model.policy.get_distribution(X[idx]).log_prob(y[idx]).mean()
                optimizer.zero_grad()
                loss.backward()
                optimizer.step()
                total += float(loss.detach()) * len(idx)
            losses.append(total / len(y))
            bar.update(1)
    env.close()
    with atomic_directory(run, owned=("config.json", "model.zip"), name="run") as tmp:
        save_model_atomic(model, tmp / "model.zip")
        record.update(versions=versions(), model="model.zip", notes=[f"cross-entropy per epoch: {losses}",
                      f"rule commits in {float(y.float().mean()):.3f} of the samples"])
        write_atomic(tmp / "config.json", json.dumps(record, indent=2) + "\n")
    elapsed = time.perf_counter() - started
    write_atomic(run / "timing.json", json.dumps({"train_s": round(elapsed, 1)}) + "\n")
    log.append(f"cloned {run} in {elapsed:.0f} s (cross-entropy {losses[0]:.3f} -> {losses[-1]:.3f})")
    return elapsed


# --------------------------------------------------------------------------- evaluation

def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


def evaluate(cache: Path, world: World, episodes: int, models: dict[str, Path] | None = None,
             agents: tuple[str, ...] = (), slots: int = 100) -> list[dict[str, Any]]:
    """Benchmark rows (agents.benchmark.json_rows) of rule ``agents`` or ``models`` in the
    world's evaluation grid, episodes seeds EVAL_SEED..; cached in ``cache`` (a JSON file)
    while the inputs (and the models' bytes) are the same."""
    from agents.cli.args import progress_bar

    models = dict(models or {})
    key = {"world": world.name, "codes": list(world.eval_codes), "episodes": episodes, "seed": EVAL_SEED,
           "agents": list(agents), "models": {k: _digest(v) for k, v in models.items()}}
    if cache.exists():
        saved = json.loads(cache.read_text())
        if saved.get("key") == key:
            return saved["rows"]
    seas = bench.sea_grid(world.eval_codes)
    total = episodes * len(seas) * (len(agents) + len(models))
    started = time.perf_counter()
    with progress_bar(f"evaluate {cache.stem}", total=total, unit="episode") as bar:
        result = bench.run_benchmark(ENV, seas, agents=agents, models=models, episodes=episodes, seed=EVAL_SEED,
                                     slots=slots, env_kwargs={"world": world.env_kwargs["world"]},
                                     progress=bar.update)
    rows = bench.json_rows(result.summaries)
    for row, summary in zip(rows, result.summaries):
        row["successes"] = summary.successes
        row["code"] = world.eval_codes[summary.cell]
    write_atomic(cache, json.dumps({"key": key, "rows": rows, "eval_s": round(time.perf_counter() - started, 1)},
                                   allow_nan=False) + "\n")
    return rows


# --------------------------------------------------------------------------- tables

def _pct(rate: float) -> str:
    return f"{100 * rate:.1f}"


def _cell(successes: int, n: int) -> str:
    lo, hi = bench.wilson_interval(successes, n)
    return f"{_pct(successes / n)} [{_pct(lo)}, {_pct(hi)}]"


def _by_code(rows: list[dict[str, Any]], agent: str) -> dict[int, tuple[int, int, float]]:
    """Evaluation sea state -> (successes, episodes, mean wait s) of one agent."""
    return {r["code"]: (r["successes"], r["episodes"], r["mean_wait_s"]) for r in rows if r["agent"] == agent}


def _mean_wait(counts: dict[int, tuple[int, int, float]]) -> str:
    """The mean wait over every evaluation episode, s."""
    n = sum(c[1] for c in counts.values())
    return f"{sum(c[1] * c[2] for c in counts.values()) / n:.2f}" if n else "-"


def world_table(world: World, rules: list[dict[str, Any]], runs: list[dict[str, Any]], episodes: int,
                command: str) -> str:
    """The per-seed table of one world: rule agents, then every (variant, predictor)'s seeds and their mean."""
    codes = world.eval_codes
    pooled = len(codes) > 1
    head = ["agent", "training seed"] + [f"SS{c}" for c in codes] + (["SS" + "-".join(map(str, codes[::len(codes) - 1]))
                                                                       + " pooled"] if pooled else [])
    head += ["mean wait s", "train min"]
    lines = [f"{world.description}; {episodes} evaluation episodes per agent and sea (seeds {EVAL_SEED}.."
             f"{EVAL_SEED + episodes - 1}, common to every agent). Success rate %, [95 % Wilson interval]; "
             "mean rows: the mean of the seeds' rates (seed sd in brackets).", "",
             f"`{command}`", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def row(name: str, seed: str, counts: dict[int, tuple[int, int]], minutes: str) -> str:
        cells = [_cell(*counts[c][:2]) if c in counts else "-" for c in codes]
        if pooled and all(c in counts for c in codes):
            cells.append(_cell(sum(counts[c][0] for c in codes), sum(counts[c][1] for c in codes)))
        elif pooled:
            cells.append("-")
        return "| " + " | ".join([name, seed, *cells, _mean_wait(counts), minutes]) + " |"

    for agent in RULES:
        lines.append(row(agent, "-", _by_code(rules, agent), "-"))
    groups: dict[str, list[dict[str, Any]]] = {}
    for run in runs:
        groups.setdefault(run["label"], []).append(run)
    for label, members in groups.items():
        for run in members:
            minutes = "-" if run["train_s"] is None else f"{run['train_s'] / 60:.1f}"
            lines.append(row(label, str(run["seed"]), run["counts"], minutes))
        if len(members) > 1:
            cells = []
            for c in list(codes) + (["pooled"] if pooled else []):
                rates = [(sum(r["counts"][k][0] for k in codes) / sum(r["counts"][k][1] for k in codes))
                         if c == "pooled" else r["counts"][c][0] / r["counts"][c][1] for r in members]
                cells.append(f"**{_pct(float(np.mean(rates)))}** ({100 * float(np.std(rates, ddof=1)):.1f})")
            lines.append("| " + " | ".join([f"{label} mean", f"{len(members)} seeds", *cells, "", ""]) + " |")
    return "\n".join(lines) + "\n"


def summary_table(per_world: dict[str, tuple[list[dict], list[dict], int]]) -> str:
    """One line per (world, variant, predictor): the seeds' mean success (pooled over the
    evaluation seas), its seed sd, each seed's, and the rules' for reference."""
    lines = ["Success rate %, pooled over the world's evaluation seas (ideal: SS5; realistic: SS4-7), the same "
             "evaluation episodes for every agent; PPO rows: the mean over training seeds (sd between seeds), "
             "and each seed's.", "",
             "| world | episodes per sea | agent | seeds | mean (sd) | per seed | mean wait s |",
             "|---|---|---|---|---|---|---|"]
    for name, (rules, runs, episodes) in per_world.items():
        codes = WORLDS[name].eval_codes
        pooled = lambda counts: sum(counts[c][0] for c in codes) / sum(counts[c][1] for c in codes)  # noqa: E731
        for agent in RULES:
            counts = _by_code(rules, agent)
            lines.append(f"| {name} | {episodes} | {agent} | - | {_pct(pooled(counts))} | - | {_mean_wait(counts)} |")
        groups: dict[str, list[dict]] = {}
        for run in runs:
            groups.setdefault(run["label"], []).append(run)
        for label, members in groups.items():
            rates = [pooled(r["counts"]) for r in members]
            sd = f" ({100 * float(np.std(rates, ddof=1)):.1f})" if len(rates) > 1 else ""
            seeds = ", ".join(str(r["seed"]) for r in members)
            each = " / ".join(_pct(x) for x in rates)
            wait = float(np.mean([float(_mean_wait(r["counts"])) for r in members]))
            lines.append(f"| {name} | {episodes} | {label} | {seeds} | **{_pct(float(np.mean(rates)))}**{sd} | {each} "
                         f"| {wait:.2f} |")
    return "\n".join(lines) + "\n"


def curves_table(per_world: dict[str, tuple[list[dict], list[dict], int]]) -> str:
    """EvalCallback's success rate during training (seeds 1,000,000+), the mean over a
    (variant, predictor)'s seeds at a few budgets."""
    marks = (25_000, 50_000, 100_000, 200_000, 300_000, 500_000, 700_000, 1_000_000, 2_000_000, 3_000_000)
    lines = ["EvalCallback success rate % during training in the training world and seas (the mean over the "
             "seeds; ideal 100 episodes per evaluation, realistic 50; seeds 1,000,000+, disjoint from the "
             "evaluation's).", "",
             "| world | agent | " + " | ".join(f"{m / 1e6:g}M" for m in marks) + " |",
             "|---|---|" + "---|" * len(marks)]
    for name, (_, runs, _) in per_world.items():
        groups: dict[str, list[dict]] = {}
        for run in runs:
            groups.setdefault(run["label"], []).append(run)
        for label, members in groups.items():
            cells = []
            for mark in marks:  # a mark no run reached stays empty
                values = [r["curve"][mark] for r in members if mark in r["curve"]]
                cells.append(f"{100 * float(np.mean(values)):.0f}" if len(values) == len(members) else "")
            if any(cells):  # clones have no curve
                lines.append(f"| {name} | {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _curve(run: Path) -> dict[int, float]:
    """EvalCallback's success rate at each evaluation, keyed by the nearest 100k steps."""
    path = run / "evaluations.npz"
    if not path.exists():
        return {}
    data = np.load(path)
    if "successes" not in data:
        return {}
    return {int(round(t / 25_000) * 25_000): float(np.mean(s)) for t, s in zip(data["timesteps"], data["successes"])}


# --------------------------------------------------------------------------- main

def _list(text: str, choices: Any, name: str) -> list[str]:
    items = [t.strip() for t in text.split(",")]
    bad = [t for t in items if t not in choices]
    if bad or not all(items):
        raise SystemExit(f"ppo_study: {name} {text!r}: choose from {', '.join(choices)}")
    return items


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--worlds", default="ideal,realistic", help="comma list of ideal, realistic")
    parser.add_argument("--variants", default="base", help=f"comma list of {', '.join(VARIANTS)} (default base)")
    parser.add_argument("--predictors", default="kalman,none", help="comma list of kalman, none")
    parser.add_argument("--seeds", default=None, help="training seeds (default: each variant's, 0,1,2)")
    parser.add_argument("--timesteps", type=int, default=None,
                        help="budget per run (default: the world's, ideal 1,000,000, realistic 100,000)")
    parser.add_argument("--episodes", type=int, default=None,
                        help="evaluation episodes per agent and sea (default: the world's, ideal 500, realistic 100)")
    parser.add_argument("--out", type=Path, default=None, help="runs and evaluations (default results/ppo_study)")
    parser.add_argument("--tables", type=Path, default=None, help="where to write ppo_*.md (default docs/tables; "
                                                                  "--quick: OUT/tables)")
    parser.add_argument("--no-tables", action="store_true", help="train and evaluate only")
    parser.add_argument("--existing", action="store_true",
                        help="train nothing: tabulate the runs already in --out (skipping the missing ones)")
    parser.add_argument("--quick", action="store_true", help="smoke test: 1,024 steps, seed 0, 8 episodes, SS5 only")
    args = parser.parse_args(argv)

    worlds = _list(args.worlds, WORLDS, "--worlds")
    variants = _list(args.variants, VARIANTS, "--variants")
    predictors = _list(args.predictors, PREDICTORS, "--predictors")
    timesteps = args.timesteps or (1_024 if args.quick else None)
    out = args.out or (ROOT / "results" / ("ppo_study_quick" if args.quick else "ppo_study"))
    tables = args.tables or (out / "tables" if args.quick else ROOT / "docs" / "tables")
    log: list[str] = []
    skipped = 0  # --existing: runs not trained
    per_world: dict[str, tuple[list[dict], list[dict], int]] = {}
    for name in worlds:
        world = WORLDS[name]
        if args.quick:
            world = World(world.name, world.env_kwargs, (5,), world.description + " (quick: SS5 only)")
        episodes = args.episodes or (8 if args.quick else world.episodes)
        runs = []
        for variant_name in variants:
            variant = VARIANTS[variant_name]
            seeds = [int(s) for s in args.seeds.split(",")] if args.seeds else ([0] if args.quick else variant.seeds)
            for predictor in predictors:
                if variant.clone and predictor != "kalman":
                    continue  # the predictive rule reads the forecasts
                for seed in seeds:
                    run = out / name / f"{variant_name}-{predictor}-s{seed}"
                    if args.existing and not (run / "model.zip").exists():
                        skipped += 1
                        continue
                    config = run_config(world, variant, predictor, seed, timesteps, quick=args.quick)
                    if variant.init_from is not None:
                        start = out / name / f"{variant.init_from}-{predictor}-s{seed}"
                        first = VARIANTS[variant.init_from]
                        base = run_config(world, first, predictor, seed, timesteps, quick=args.quick)
                        if first.clone:
                            ensure_cloned(start, base, 2_048 if args.quick else CLONE_SAMPLES,
                                          1 if args.quick else CLONE_EPOCHS, log)
                        else:
                            ensure_trained(start, base, log)
                        config.init_policy = str((start / "model.zip").resolve())
                    if variant.clone:
                        train_s = ensure_cloned(run, config, 2_048 if args.quick else CLONE_SAMPLES,
                                                1 if args.quick else CLONE_EPOCHS, log)
                    else:
                        train_s = ensure_trained(run, config, log)
                    rows = evaluate(run / f"eval_{name}_{episodes}.json", world, episodes, {"ppo": run / "model.zip"})
                    label = f"{'clone' if variant.clone else 'ppo'} {variant_name}, " \
                            f"{'forecasts' if predictor == 'kalman' else 'no forecasts'}"
                    if variant.timesteps_factor != 1:
                        label += f" ({config.timesteps / 1e6:g} M steps)"
                    if variant.init_from == "base":
                        label += f" ({2 * config.timesteps / 1e6:g} M steps in all)"
                    runs.append({"label": label, "seed": seed, "counts": _by_code(rows, "ppo"), "train_s": train_s,
                                 "curve": _curve(run)})
        rules = evaluate(out / name / f"rules_{episodes}.json", world, episodes, agents=RULES)
        per_world[name] = (rules, runs, episodes)
        if not args.no_tables:
            command = "python scripts/ppo_study.py " + " ".join(sys.argv[1:] if argv is None else argv)
            write_atomic(tables / f"ppo_{name}.md", world_table(world, rules, runs, episodes, command.strip()))
    if not args.no_tables:
        write_atomic(tables / "ppo_summary.md", summary_table(per_world))
        write_atomic(tables / "ppo_curves.md", curves_table(per_world))
        sys.stdout.write(summary_table(per_world))
        sys.stdout.write(f"\nwrote {', '.join(str(tables / f'ppo_{n}.md') for n in [*worlds, 'summary', 'curves'])}\n")
    if skipped:
        log.append(f"skipped {skipped} runs not trained yet (--existing)")
    for line in log:
        print(line, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
