"""Evaluate a trained model on its own env (rebuilt from config.json beside the model).

Episodes are reset with seeds --seed + e (e = 0 .. --episodes - 1), the benchmark's
convention, so the numbers compare with `ship-env benchmark` on the same sea. Prints the
success rate with its 95 % Wilson interval, the waiting time and the failure reasons.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.cli.args import (
    add_env_argument, add_json_argument, add_sea_arguments, emit_json, positive_int, progress_bar, sea_kwargs,
)

HELP = "success rate of a trained model on its env (seeds SEED + e)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ship-env evaluate``."""
    parser.add_argument("--model", type=Path, required=True, metavar="FILE", help="an SB3 model zip")
    parser.add_argument("--episodes", type=positive_int("--episodes"), default=100, help="episodes (default 100)")
    add_env_argument(parser, from_model=True)
    parser.add_argument("--seed", type=int, default=0, help="episode e is reset with seed SEED + e (default 0)")
    add_sea_arguments(parser)
    add_json_argument(parser)


def run(args: argparse.Namespace) -> int:
    """``ship-env evaluate``: the model's success rate on its env (or --env), printed or --json."""
    from agents import benchmark as bench
    from agents.training import DEFAULT_ENV, TrainConfig, load_model

    if not args.model.exists():
        raise FileNotFoundError(f"--model {args.model}: no such file")
    _, config = load_model(args.model)
    config = config or {}
    env_id = args.env or config.get("env", DEFAULT_ENV)
    env_kwargs = {**config.get("env_kwargs", {}), **sea_kwargs(args)}
    predictor = config.get("predictor", TrainConfig.predictor)
    ranged = [k for k in ("hs", "peak_period", "heading", "speed") if isinstance(env_kwargs.get(k), (list, tuple))]
    if ranged:
        raise ValueError(f"the model was trained on random seas ({', '.join(f'{k} {env_kwargs[k]}' for k in ranged)}); "
                         "evaluate it on one sea: give --sea-state, or --hs and --peak-period (and --heading, "
                         "--speed for those ranges), or use `ship-env benchmark --model` on a grid")
    probe = bench.make_vector_env(env_id, 1, env_kwargs, predictor)
    cfg = probe.unwrapped.config
    sea = bench.Sea(float(cfg.hs), float(cfg.peak_period), float(cfg.heading), float(cfg.speed))
    probe.close()
    env_kwargs = {k: v for k, v in env_kwargs.items() if k not in sea.env_kwargs()}  # the Sea carries those
    name = args.model.stem if args.model.stem != "model" else args.model.parent.name
    with progress_bar(f"evaluate {name}", total=args.episodes, unit="episode") as bar:
        result = bench.run_benchmark(env_id, [sea], agents=(), models={name: args.model}, episodes=args.episodes,
                                     seed=args.seed, env_kwargs=env_kwargs, progress=bar.update,
                                     predictor=predictor)
    if args.json:
        emit_json(result.to_json())
    else:
        shown = predictor if predictor is not None else "of the world"
        header = f"## {name} on {env_id} (predictor {shown}), seeds {args.seed}..{args.seed + args.episodes - 1}"
        sys.stdout.write(bench.markdown_summary(result.summaries, result.seas, header))
    return 0
