"""Train a stable-baselines3 agent (PPO, DQN or SAC) on a ship-env task.

Periodic evaluation on seeds disjoint from training's (EvalCallback: best_model.zip,
evaluations.npz), checkpoints (checkpoints/), a progress bar on stderr, a fixed seed,
and the run's configuration in config.json beside model.zip (all in --out, which is
replaced as a whole when training ends: an interrupted run leaves the previous one). SAC needs
continuous actions: on ShipLanding-v0 it sets continuous=True itself (and says so);
DQN needs the Discrete(2) default. Random seas: ``--sea-states 4-7`` (or ``--hs LOW,HIGH``,
``--peak-period LOW,HIGH``) gives each env its own Hs and peak period, drawn uniformly
every episode (the envs' ``(low, high)`` keywords; config.json records the ranges).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from agents.cli.args import (
    add_env_argument, add_json_argument, add_sea_arguments, add_vessel_argument, add_world_argument,
    check_vessel_arg, emit_json, output_directory, positive_int, progress_bar, sea_kwargs,
)

HELP = "train PPO / DQN / SAC on ShipLanding-v0 or CraneTransfer-v0"

#: What a run writes to --out (agents.training.train, SB3's callbacks), replaced as a set;
#: other files in the directory are kept.
OWNED = ("config.json", "model.zip", "best_model.zip", "evaluations.npz", "checkpoints", "vecnormalize.pkl")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ship-env train`` (defaults: agents.training.TrainConfig's)."""
    from agents.training import ALGOS, PREDICTORS, TrainConfig

    default = TrainConfig(algo=ALGOS[0])
    parser.add_argument("--algo", choices=ALGOS, required=True, help="SB3 algorithm")
    add_env_argument(parser)
    parser.add_argument("--predictor", choices=PREDICTORS, default=default.predictor,
                        help="what the agent observes: the world's forecasts (default: the Kalman filter in the "
                             "ideal world, the optimal predictors in the realistic), 'kalman' or 'wiener' "
                             "forecasts, none, or the true future")
    parser.add_argument("--timesteps", type=positive_int("--timesteps"), default=default.timesteps,
                        help=f"training env steps (default {default.timesteps})")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="run directory")
    parser.add_argument("--seed", type=int, default=default.seed,
                        help=f"seed of the model and the training envs (default {default.seed})")
    parser.add_argument("--n-envs", type=positive_int("--n-envs"), default=default.n_envs,
                        help=f"parallel training envs (default {default.n_envs})")
    parser.add_argument("--eval-freq", type=positive_int("--eval-freq"), default=default.eval_freq,
                        help=f"env steps between evaluations (default {default.eval_freq})")
    parser.add_argument("--eval-episodes", type=positive_int("--eval-episodes"), default=default.eval_episodes,
                        help=f"episodes per evaluation (default {default.eval_episodes})")
    parser.add_argument("--checkpoint-freq", type=positive_int("--checkpoint-freq"), default=default.checkpoint_freq,
                        help=f"env steps between checkpoints (default {default.checkpoint_freq})")
    parser.add_argument("--normalize-obs", action=argparse.BooleanOptionalAction, default=default.normalize_obs,
                        help="ppo: normalize observations by their running mean and std (SB3 VecNormalize), folded "
                             f"into the saved models' first layers (default {'on' if default.normalize_obs else 'off'})")
    parser.add_argument("--continuous", action="store_true",
                        help="ShipLanding-v0 with a vertical-speed command (Box) instead of hold/commit")
    add_sea_arguments(parser, ranges=True)
    add_vessel_argument(parser, None)
    add_world_argument(parser)
    add_json_argument(parser)


def run(args: argparse.Namespace) -> int:
    """``ship-env train``: train, then print the run's summary (JSON, also without --json)."""
    from agents.training import TrainConfig, train

    env_kwargs = sea_kwargs(args)
    if args.vessel is not None:
        env_kwargs["vessel"] = check_vessel_arg(args.vessel)
    if args.world is not None:
        env_kwargs["world"] = args.world
    if args.continuous:
        env_kwargs["continuous"] = True
    config = TrainConfig(algo=args.algo, env=args.env, predictor=args.predictor, timesteps=args.timesteps,
                         seed=args.seed, n_envs=args.n_envs, eval_freq=args.eval_freq,
                         eval_episodes=args.eval_episodes, checkpoint_freq=args.checkpoint_freq,
                         env_kwargs=env_kwargs, normalize_obs=args.normalize_obs).validate()
    for note in config.notes:
        print(f"ship-env train: note: {note}", file=sys.stderr)
    started = time.perf_counter()
    with output_directory(args.out, OWNED) as tmp:  # checks --out now, replaces it as a whole at the end
        with progress_bar(f"train {args.algo} {args.env} ({args.predictor or 'forecasts'})", total=args.timesteps,
                          unit="step") as bar:
            path = args.out / train(config, tmp, progress=bar.update).relative_to(tmp)
    elapsed = time.perf_counter() - started
    payload = {"model": str(path), "config": str(args.out / "config.json"), "elapsed_s": round(elapsed, 1),
               "timesteps": args.timesteps, "notes": config.notes}
    evals = args.out / "evaluations.npz"
    if evals.exists():
        import numpy as np

        data = np.load(evals)
        payload["evaluations"] = [{"timesteps": int(t), "mean_reward": float(np.mean(r)),
                                   "success_rate": float(np.mean(s)) if "successes" in data else None}
                                  for t, r, s in zip(data["timesteps"], data["results"],
                                                     data["successes"] if "successes" in data
                                                     else [[0]] * len(data["timesteps"]))]
    if args.json:
        emit_json(payload)
    else:
        sys.stdout.write(json.dumps(payload, indent=2) + "\n")
    return 0
