"""Benchmark touchdown / lift timing agents over a grid of seas on common random numbers.

Every agent (rule agents immediate, non-predictive, energy-index, predictive, oracle, plus
trained models given with --model NAME=FILE) runs the same episodes: episode e of every sea is
reset with seed --seed + e. Reports per agent and sea the success rate with its 95 %
Wilson interval, mean and 90th-percentile waiting time, the closing speed at contact and
the failure reasons; writes results.csv (one row per episode), summary.md, summary.json
and plots (success rate against sea state, waiting time, an example timeline).
Rule agents take parameters as NAME:key=value,... (e.g. predictive:k=2,pad_s=0.5).
--predictor adaptive gives the forecasting agents realistic, imperfect knowledge of the sea
(a bank of filters around --nominal-sea-state, learnt on line) instead of the filter matched
to each sea (kalman, the default); the seas (same seeds) are the same either way.
CraneTransfer-v0 --hook semisub puts the crane on the semi-submersible (relative motion of
deck and hook); the ship then keeps station, so the grid's speed is 0.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from agents.cli.args import (
    add_env_argument, add_json_argument, add_out_argument, add_sea_arguments, add_vessel_argument, add_world_argument,
    check_vessel_arg, world_of, emit_json, number_list, output_directory, positive_int, progress_bar, sea_state, sea_state_list, split_list,
)

HELP = "success rate of predictive vs non-predictive timing over a grid of seas"

#: The default grid (sea states 4-7), and --quick's 200 episodes per agent and sea (about
#: a minute per env on 2 cores); 200 is also the default without --quick.
QUICK = {"sea_states": (4, 5, 6, 7), "episodes": 200}

#: The files of a benchmark's --out (agents.benchmark.write_outputs): replaced as a set;
#: other files in the directory are kept.
OWNED = ("results.csv", "summary.md", "summary.json", "success_rate.png", "waiting_time.png", "example_timeline.png")


def _model(text: str) -> tuple[str, Path]:
    """argparse type of --model: NAME=FILE -> (name, path)."""
    name, eq, path = text.partition("=")
    if not eq or not name.strip() or not path.strip():
        raise argparse.ArgumentTypeError(f"--model must be NAME=FILE, got {text!r}")
    return name.strip(), Path(path.strip())


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ship-env benchmark``."""
    from agents.benchmark import VIEW_PREDICTORS
    from ship_env.motion import HOOKS

    add_env_argument(parser)
    parser.add_argument("--episodes", type=positive_int("--episodes"), default=None,
                        help="episodes per agent and sea (default 200, also with --quick)")
    parser.add_argument("--sea-states", type=sea_state_list("--sea-states"), default=None, metavar="C1,C2,...",
                        help="sea-state codes of the grid (default 4,5,6,7)")
    parser.add_argument("--headings", type=number_list("--headings"), default=None, metavar="D1,D2,...",
                        help="wave headings of the grid, deg (default: --heading or 135)")
    parser.add_argument("--speeds", type=number_list("--speeds"), default=None, metavar="U1,U2,...",
                        help="ship speeds of the grid, m/s (default: --speed or 4.72)")
    add_sea_arguments(parser)
    add_vessel_argument(parser, None)
    add_world_argument(parser)
    parser.add_argument("--hook", choices=HOOKS, default=None,
                        help="CraneTransfer-v0 only: the crane's hook 'fixed' (default) or on the semi-submersible "
                             "('semisub': judged on deck-minus-hook motion; speeds must be 0, the default then)")
    parser.add_argument("--predictor", choices=VIEW_PREDICTORS, default=None,
                        help="the env's forecasts (default: the world's, 'kalman' in the ideal world, 'wiener' in "
                             "the realistic): 'kalman' (the filter designed for each sea; in the realistic world the "
                             "bank of Kalman filters), 'adaptive' (a bank around --nominal-sea-state, weights learnt "
                             "on line) or 'wiener' (realistic world: the optimal linear predictors, sea estimated)")
    parser.add_argument("--nominal-sea-state", type=sea_state("--nominal-sea-state"), default=None,
                        metavar="CODE", help="with --predictor adaptive: the sea the bank is designed around "
                                             "(sea-state code 1-9, default 5)")
    from agents.rules import RULE_AGENTS

    parser.add_argument("--agents", default=None, metavar="A1,A2,...",
                        help=f"rule agents ({', '.join(RULE_AGENTS)}), optionally with parameters "
                             "NAME:key=value (use ';' between agents when parameters have commas); default "
                             "immediate,non-predictive,predictive,oracle")
    parser.add_argument("--model", type=_model, action="append", default=[], metavar="NAME=FILE",
                        help="a trained SB3 model (zip) to benchmark too; repeatable")
    parser.add_argument("--seed", type=int, default=0, help="episode e is reset with seed SEED + e (default 0)")
    parser.add_argument("--slots", type=positive_int("--slots"), default=100,
                        help="parallel envs per agent in the vector env (default 100)")
    add_out_argument(parser, "results.csv, summary.md, summary.json and plots", " (default results/benchmark-ENV)")
    parser.add_argument("--no-plots", action="store_true", help="skip the plots")
    parser.add_argument("--quick", action="store_true",
                        help="sea states 4-7, 200 episodes per agent and sea (about a minute per env on 2 cores)")
    add_json_argument(parser)


def _agents(text: str | None) -> list[str]:
    """--agents: the rule agents' texts (default agents.benchmark.DEFAULT_AGENTS)."""
    from agents.benchmark import DEFAULT_AGENTS

    if text is None:
        return list(DEFAULT_AGENTS)
    sep = ";" if ";" in text or ":" in text else ","
    agents = split_list("--agents", text, "agents (NAME or NAME:key=value,...)", sep)
    for agent in agents:
        name, colon, params = agent.partition(":")
        if colon and not all(part.strip() for part in params.split(",")):
            raise ValueError(f"--agents {text!r}: {name.strip()}'s parameters have an empty entry; give "
                             "key=value pairs separated by single ','")
    return agents


def _hook_kwargs(args: argparse.Namespace) -> dict[str, str]:
    """The env keywords --hook implies ({} without it); checks the env and the speeds first."""
    if args.hook is None:
        return {}
    if args.env != "CraneTransfer-v0":
        raise ValueError(f"--hook applies to CraneTransfer-v0 only, got --env {args.env}")
    if args.hook == "semisub":
        given = args.speeds or ([args.speed] if args.speed is not None else [])
        if any(u != 0.0 for u in given):
            raise ValueError(f"--hook semisub: the ship keeps station alongside the rig, so speeds must be 0 m/s "
                             f"(valid range [0, 0]), got {given}")
        if not given:
            # Said on stderr: --json keeps stdout to one JSON object.
            sys.stderr.write("note: --hook semisub: ship speed 0 m/s for the whole grid (station keeping)\n")
    return {"hook": args.hook}


def run(args: argparse.Namespace) -> int:
    """``ship-env benchmark``: run the grid, write the files, print the summary (or --json)."""
    from agents import benchmark as bench
    from ship_env.envs.config import DEFAULT_SEA_STATE
    from ship_env.motion import DEFAULT_HEADING, DEFAULT_SPEED

    if args.sea_state is not None and args.sea_states is not None:
        raise ValueError("give --sea-state or --sea-states, not both")
    for flag, single, many in (("heading", args.heading, args.headings), ("speed", args.speed, args.speeds)):
        if single is not None and many is not None:
            raise ValueError(f"give --{flag} or --{flag}s, not both")
    codes = args.sea_states or ([args.sea_state] if args.sea_state is not None else None)
    if codes is None:
        codes = list(QUICK["sea_states"])
    episodes = args.episodes or QUICK["episodes"]
    headings = args.headings or [DEFAULT_HEADING if args.heading is None else args.heading]
    env_kwargs = _hook_kwargs(args)
    hook = f" hook={env_kwargs['hook']}," if env_kwargs else ""
    if args.vessel is not None:
        env_kwargs["vessel"] = check_vessel_arg(args.vessel)
        hook += f" vessel={env_kwargs['vessel']},"
    if args.world is not None:
        env_kwargs["world"] = args.world
    hook += f" world {world_of(env_kwargs)},"
    if args.nominal_sea_state is not None and args.predictor != "adaptive":
        raise ValueError("--nominal-sea-state needs --predictor adaptive")
    if args.predictor == "adaptive":
        env_kwargs["nominal_sea"] = DEFAULT_SEA_STATE if args.nominal_sea_state is None else args.nominal_sea_state
    default_speed = 0.0 if env_kwargs.get("hook") == "semisub" else DEFAULT_SPEED
    speeds = args.speeds or [default_speed if args.speed is None else args.speed]
    seas = bench.sea_grid(codes, headings, speeds, hs=args.hs, peak_period=args.peak_period)
    agents = _agents(args.agents)
    models = dict(args.model)
    for name, path in models.items():
        if not path.exists():
            raise FileNotFoundError(f"--model {name}={path}: no such file")

    out = args.out if args.out is not None else Path("results") / f"benchmark-{args.env}"
    n_total = episodes * len(seas) * (len(agents) + len(models))
    with output_directory(out, OWNED) as tmp:  # checks --out now, replaces it as a whole at the end
        started = time.perf_counter()
        with progress_bar(f"benchmark {args.env}", total=n_total, unit="episode") as bar:
            result = bench.run_benchmark(args.env, seas, agents, models, episodes=episodes, seed=args.seed,
                                         slots=args.slots, env_kwargs=env_kwargs, progress=bar.update,
                                         predictor=args.predictor)
        elapsed = time.perf_counter() - started
        result.config["elapsed_s"] = round(elapsed, 1)
        command = "ship-env benchmark " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["benchmark"] else None
        if args.predictor == "adaptive":
            hook += f" predictor adaptive (nominal sea state {env_kwargs['nominal_sea']}),"
        elif args.predictor is not None:
            hook += f" predictor {args.predictor},"
        header = (f"## {args.env}:{hook} {episodes} episodes per agent and sea, seeds {args.seed}.."
                  f"{args.seed + episodes - 1} (common to every agent), {elapsed:.0f} s")
        example = None
        if not args.no_plots:
            middle = seas[len(seas) // 2]
            rule = next((a for a in agents if a.split(":")[0] == "predictive"), None)
            if rule is not None:
                example = bench.example_timeline(args.env, middle, rule, seed=args.seed, env_kwargs=env_kwargs,
                                                 predictor=args.predictor)
        written = [out / path.relative_to(tmp)
                   for path in bench.write_outputs(result, tmp, example,
                                                   header + (f"\n\n`{command}`" if command else ""),
                                                   plots=not args.no_plots)]
    if args.json:
        emit_json(result.to_json())
    else:
        sys.stdout.write(bench.markdown_summary(result.summaries, result.seas, header))
        sys.stdout.write(f"\nwrote {', '.join(str(p) for p in written)}\n")
    return 0
