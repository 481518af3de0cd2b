"""Run a predictor over a recorded motion CSV and score it against what actually followed.

Reads --input (docs/records.md: a ``time`` column in s and channels such as heave m,
pitch rad, roll rad), resamples it to --dt, moves heave, pitch and roll to the task
point (z = heave - x pitch + y roll) and runs --predictor over it: persistence,
sinusoid, autoregressive, identified-kalman (data-driven, from the record alone) or
kalman (the --vessel model's filter in the given sea). Writes to --out the forecasts
(forecasts.csv), the rms error per channel and horizon against the record's own later
samples next to persistence's (error.md, results.json), a plot (predict.png) and a
quiescent-period indicator over time (in forecasts.csv: the forecast probability that
abs(z) stays under --quiet-limit at every horizon up to --quiet-window s, and whether it
did). --json prints one object: ``horizons_s``, ``channels``, ``rms_error_pct`` and
``persistence_rms_error_pct`` (channel -> list over the horizons), ``predictor``, ...
ship_env.studies.recorded says how.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from agents.cli.args import (
    add_json_argument, add_out_argument, add_sea_arguments, add_vessel_argument, check_vessel_arg, emit_json,
    number_list, output_directory, positive_float,
)

HELP = "run a predictor over a recorded motion CSV: forecasts, error vs horizon, quiescence"

#: The files of --out, replaced as a set (other files in the directory are kept).
OWNED = ("forecasts.csv", "error.md", "results.json", "predict.png")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ship-env predict``."""
    from ship_env.studies.recorded import PREDICT_NAMES

    parser.add_argument("--input", type=Path, required=True, metavar="FILE.csv",
                        help="the recorded motion (docs/records.md)")
    parser.add_argument("--predictor", required=True, choices=PREDICT_NAMES,
                        help="which predictor: data-driven from the record alone, or kalman (the --vessel model)")
    add_vessel_argument(parser, None)
    add_sea_arguments(parser)
    parser.add_argument("--horizons", type=number_list("--horizons"), default=None, metavar="S1,S2,...",
                        help="forecast horizons, s, multiples of --dt (default 0.5,1,2,3,4,5,6,7,8,10)")
    parser.add_argument("--dt", type=positive_float("--dt"), default=0.1, metavar="S",
                        help="resample the record to this interval, s (default 0.1)")
    parser.add_argument("--point", type=number_list("--point"), default=None, metavar="X,Y",
                        help="task point, m from the CG (x forward, y to port; default the flight-deck spot -50,0)")
    parser.add_argument("--quiet-limit", type=positive_float("--quiet-limit"), default=0.5, metavar="M",
                        help="quiescence band: abs(z) below this, m (default 0.5)")
    parser.add_argument("--quiet-window", type=positive_float("--quiet-window"), default=5.0, metavar="S",
                        help="the band must hold at every horizon up to this, s (default 5)")
    add_out_argument(parser, "forecasts.csv, error.md, results.json and predict.png")
    add_json_argument(parser)


def run(args: argparse.Namespace) -> int:
    """``ship-env predict``: the error table (or --json) and the --out files."""
    from ship_env.records import read_record
    from ship_env.studies import recorded
    from ship_env.vessels.particulars import FLIGHT_DECK_SPOT

    vessel = check_vessel_arg(args.vessel) if args.vessel is not None else None
    point = FLIGHT_DECK_SPOT if args.point is None else tuple(args.point)
    if len(point) != 2:
        raise ValueError(f"--point takes two numbers X,Y (m), got {args.point}")
    horizons = args.horizons if args.horizons is not None else (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0)
    kalman = {}
    if args.predictor == "kalman":
        one_sea = args.hs is not None or args.peak_period is not None
        kalman = {"vessel": vessel, "sea_state": None if one_sea else args.sea_state, "hs": args.hs,
                  "peak_period": args.peak_period, "heading": args.heading, "speed": args.speed}
    else:
        given = [flag for flag, value in (("--vessel", args.vessel), ("--sea-state", args.sea_state), ("--hs", args.hs),
                                          ("--peak-period", args.peak_period), ("--heading", args.heading),
                                          ("--speed", args.speed)) if value is not None]
        if given:
            raise ValueError(f"{', '.join(given)}: only --predictor kalman uses a vessel model and a sea")
    with output_directory(args.out, OWNED) as tmp:  # checks --out now, replaces it as a whole at the end
        record = read_record(args.input, dt=args.dt)
        payload = recorded.predict_record(record, args.predictor, horizons=horizons, point=point,
                                          quiet_limit=args.quiet_limit, quiet_window=args.quiet_window, **kalman)
        if tmp is not None:
            from agents.files import save_figure_atomic, write_atomic

            write_atomic(tmp / "forecasts.csv", recorded.forecast_csv(payload))
            write_atomic(tmp / "error.md", recorded.markdown_table(payload))
            write_atomic(tmp / "results.json", json.dumps(_public(payload), indent=2, allow_nan=False) + "\n")
            save_figure_atomic(recorded.plot(payload), tmp / "predict.png", dpi=120)
    if args.json:
        emit_json(_public(payload))
    else:
        sys.stdout.write(recorded.markdown_table(payload))
        if args.out is not None:
            sys.stdout.write(f"\nwrote {args.out / 'forecasts.csv'}, error.md, results.json, predict.png\n")
    return 0


def _public(payload: dict) -> dict:
    """The JSON part of predict_record's result (its arrays left out)."""
    return {k: v for k, v in payload.items() if not k.startswith("_")}
