"""Every forecaster of the deck's motion on the same simulated records, against the bound.

Simulates --envs records from a world's motion core (a fixed sea; default the landing
env's: sea state 5, the flight-deck spot) and scores, on the same noisy measurements,
the record predictors (persistence, sinusoid, autoregressive, identified Kalman), the
Kalman predictor matched, nominal and with the sea estimated on line, and the bound
(the optimal linear predictor from the same measurements; in the ideal world the
matched Kalman filter is it). Prints, per predictor, the rms error of the task point's
z (% of the rms motion) and the +-1 sd coverage at each horizon, against the TRUE
future; --json one object with ``horizons_s`` and ``rows`` (per predictor and channel
z, roll, pitch: ``rms_error_pct``, ``coverage_1sd``, ``coverage_2sd``,
``gap_to_bound_pct``, ``gap_se_pct`` over the horizons). ship_env.studies.forecasting
says how.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from agents.cli.args import (
    add_json_argument, add_out_argument, add_sea_arguments, add_vessel_argument, check_vessel_arg, emit_json,
    number_list, output_directory, positive_int, progress_bar, split_list,
)

HELP = "rms error and coverage vs horizon of every predictor on the same records, and the bound"

#: The files of --out, replaced as a set (other files in the directory are kept).
OWNED = ("results.json", "table.md", "forecast_error.png")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ship-env forecast-benchmark``."""
    parser.add_argument("--world", choices=("ideal", "realistic"), default="ideal",
                        help="'ideal' (the filter's model is the truth) or 'realistic' (short-crested wave field, "
                             "coloured vibration; docs/worlds.md); default ideal")
    add_vessel_argument(parser, None)
    add_sea_arguments(parser)
    parser.add_argument("--horizons", type=number_list("--horizons"), default=None, metavar="S1,S2,...",
                        help="forecast horizons, s, multiples of 0.1 (default the envs': 0.5,1,2,...,8,10)")
    parser.add_argument("--envs", type=positive_int("--envs"), default=8,
                        help="independent records (default 8)")
    parser.add_argument("--steps", type=positive_int("--steps"), default=3000,
                        help="scored samples per record, 0.1 s each (default 3000: 300 s)")
    parser.add_argument("--warmup", type=float, default=300.0, metavar="S",
                        help="s of each record before scoring starts, where the data-driven predictors fit their "
                             "first models (default 300: the autoregressive window)")
    parser.add_argument("--predictors", default=None, metavar="NAME,...",
                        help="only these rows (the bound always runs): kalman-matched, kalman-nominal, "
                             "kalman-estimated, persistence, sinusoid, autoregressive, identified-kalman")
    parser.add_argument("--learned", type=Path, default=None, metavar="DIR",
                        help="add the row 'learned': a trained predictors.learned model's directory (weights.pt, "
                             "config.json; torch needed)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the records (default 0)")
    add_out_argument(parser, "results.json, table.md and forecast_error.png")
    add_json_argument(parser)


def run(args: argparse.Namespace) -> int:
    """``ship-env forecast-benchmark``: the table (or --json) and the --out files."""
    import math

    from ship_env.studies import forecasting as study

    vessel = check_vessel_arg(args.vessel) if args.vessel is not None else None
    if not (math.isfinite(args.warmup) and args.warmup >= 0):
        raise ValueError(f"--warmup must be a number of seconds >= 0, got {args.warmup:g}")
    names = None
    if args.predictors is not None:
        names = split_list("--predictors", args.predictors, "predictor names")
        known = study.CORE_ROWS + study.available_record_predictors()
        bad = [n for n in names if n not in known]
        if bad:
            raise ValueError(f"--predictors: unknown predictor {bad[0]!r}; choose from {', '.join(known)}")
    one_sea = args.hs is not None or args.peak_period is not None
    sea = {"sea_state": None if one_sea else args.sea_state, "hs": args.hs, "peak_period": args.peak_period,
           "heading": args.heading, "speed": args.speed}
    if args.horizons is not None:
        _check_horizons(args.horizons)
    n_core = 4 if names is None else 1 + sum(n in names for n in study.CORE_ROWS if n != "bound")
    n_record = len(study.available_record_predictors()) if names is None else sum(
        n in names for n in study.available_record_predictors()) + (args.learned is not None)
    warm = int(round(args.warmup / 0.1))
    total = (n_core * 1 + n_record * args.envs) * (warm + args.steps)
    with output_directory(args.out, OWNED) as tmp:  # checks --out now, replaces it as a whole at the end
        with progress_bar(f"forecast benchmark ({args.world})", total=total, unit="sample") as bar:
            payload = study.forecast_benchmark(
                args.world, vessel=vessel, horizons=args.horizons, n_envs=args.envs, steps=args.steps,
                warmup=args.warmup, seed=args.seed, predictors=names, learned=args.learned,
                progress=lambda k: bar.update(k), **sea)
        if tmp is not None:
            from agents.files import save_figure_atomic, write_atomic

            write_atomic(tmp / "results.json", json.dumps(payload, indent=2, allow_nan=False) + "\n")
            write_atomic(tmp / "table.md", study.markdown_table(payload))
            save_figure_atomic(study.plot(payload), tmp / "forecast_error.png", dpi=120)
    if args.json:
        emit_json(payload)
    else:
        sys.stdout.write(study.markdown_table(payload))
        if args.out is not None:
            sys.stdout.write(f"\nwrote {args.out / 'results.json'}, table.md, forecast_error.png\n")
    return 0


def _check_horizons(horizons: list[float]) -> None:
    """--horizons: > 0, increasing, multiples of the envs' 0.1 s (ValueError naming the option)."""
    import math

    if any(not (math.isfinite(h) and h > 0) for h in horizons) or any(b <= a for a, b in zip(horizons, horizons[1:])):
        raise ValueError(f"--horizons must be positive and strictly increasing, got {horizons}")
    if any(abs(h / 0.1 - round(h / 0.1)) > 1e-6 for h in horizons):
        raise ValueError(f"--horizons must be multiples of 0.1 s, got {horizons}")
