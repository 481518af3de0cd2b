"""Train the learned predictor (a GRU, Gaussian NLL) on simulated realistic-world records and save it.

Simulates training and validation records (ship_env.studies.learned_predictor:
random seas over sea states 4-7 at 135 deg and 4.72 m/s, the noisy heave, pitch and roll
at the CG as inputs, the landing spot's true z, vz, roll and pitch at the envs' horizons
as targets), trains with a fixed seed on one CPU thread, validates on held-out seeds
(random seas, and sea state 6 beside the optimal linear bound) and writes config.json
and weights.pt into --out as a set. Same seed, same machine and torch version: the same
weights. ``python scripts/train_learned_predictor.py`` runs the same with the same options.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from agents.cli.args import add_json_argument, emit_json, positive_float, positive_int

HELP = "train the learned (GRU) forecaster on simulated realistic-world records"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ship-env train-predictor``."""
    from ship_env.studies.learned_predictor import DEFAULT_PATH, TRAIN_SEED

    parser.add_argument("--out", type=Path, default=DEFAULT_PATH, metavar="DIR",
                        help="write config.json and weights.pt here (default: the committed predictor's directory)")
    parser.add_argument("--records", type=positive_int("--records"), default=256,
                        help="training records (default %(default)s)")
    parser.add_argument("--record-s", type=positive_float("--record-s"), default=300.0, metavar="S",
                        help="length of each record, s (default %(default)s)")
    parser.add_argument("--validation-records", type=positive_int("--validation-records"), default=32,
                        help="held-out random-sea records; half as many at sea state 6 (default %(default)s)")
    parser.add_argument("--iterations", type=positive_int("--iterations"), default=1500,
                        help="optimiser steps (default %(default)s)")
    parser.add_argument("--batch", type=positive_int("--batch"), default=48,
                        help="windows per step (default %(default)s)")
    parser.add_argument("--hidden", type=positive_int("--hidden"), default=64,
                        help="recurrent units (default %(default)s)")
    parser.add_argument("--layers", type=positive_int("--layers"), default=1, help="(default %(default)s)")
    parser.add_argument("--cell", choices=("gru", "lstm"), default="gru", help="(default %(default)s)")
    parser.add_argument("--learning-rate", type=positive_float("--learning-rate"), default=3e-3,
                        help="Adam's initial rate, cosine-decayed (default %(default)s)")
    parser.add_argument("--seed", type=int, default=TRAIN_SEED, help="(default %(default)s)")
    parser.add_argument("--no-bound", action="store_true", help="skip the optimal linear bound (~15 s)")
    add_json_argument(parser, help="print the validation as one JSON object on stdout and nothing else")


def table(validation: dict[str, Any]) -> str:
    """Markdown per validation set: horizon rows; per quantity rms error % (bound), +-1 sd coverage %, NLL."""
    lines = []
    for name, v in validation.items():
        names = list(v["error_pct"])
        bound = v.get("optimal_linear_bound", {}).get("error_pct")
        lines += [f"{name}: {v['records']} records x {v['steps']} steps; rms error % of rms motion"
                  + (" (optimal linear bound)" if bound else "") + " / +-1 sd coverage % / NLL", "",
                  "| horizon (s) | " + " | ".join(names) + " |", "|---:|" + "---|" * len(names)]
        for h, horizon in enumerate(v["horizons_s"]):
            cells = []
            for q in names:
                b = f" ({bound[q][h]:.0f})" if bound else ""
                cells.append(f"{v['error_pct'][q][h]:.0f}{b} / {v['coverage_1sd'][q][h]:.0f} / {v['nll'][q][h]:.2f}")
            lines.append(f"| {horizon:g} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """``ship-env train-predictor``: simulate, train, validate, save; print the validation tables."""
    from ship_env.extras import require_extra

    require_extra("rl", "train-predictor", modules=("torch",))
    from ship_env.studies.learned_predictor import train_and_validate

    quiet = bool(args.json)
    _, validation = train_and_validate(
        args.out, records=args.records, record_s=args.record_s, validation_records=args.validation_records,
        iterations=args.iterations, batch=args.batch, hidden=args.hidden, layers=args.layers, cell=args.cell,
        learning_rate=args.learning_rate, seed=args.seed, with_bound=not args.no_bound, progress=not quiet,
        log=(lambda text: None) if quiet else print)
    if quiet:
        emit_json({"out": str(args.out), "validation": validation})
    else:
        print(table({k: {kk: vv for kk, vv in v.items() if kk != "data"} for k, v in validation.items()}))
    return 0
