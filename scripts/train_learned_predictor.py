"""Train the learned predictor (a GRU, Gaussian NLL) on simulated realistic-world records and save it.

    nice -n 5 python scripts/train_learned_predictor.py                 # ship_env/data/predictors/gru-realistic/
    python scripts/train_learned_predictor.py --out /tmp/gru --iterations 50 --records 16   # a quick try

Simulates the training and validation records (ship_env.studies.learned_predictor:
random seas over sea states 4-7, the landing spot's true z, vz, roll, pitch as targets,
the noisy heave, pitch, roll at the CG as inputs), trains with a fixed seed on one CPU
thread, validates on held-out seeds (random seas, and sea state 6 beside the optimal
linear bound) and writes config.json + weights.pt atomically into --out. Prints the
validation table. Same seed, same machine and torch version: the same weights.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from ship_env.studies.learned_predictor import DEFAULT_PATH, TRAIN_SEED, train_and_validate  # noqa: E402


def table(validation: dict) -> str:
    """Markdown: per horizon, z / vz / roll / pitch rms error % (and the bound at sea state 6), coverage."""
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_PATH, help="output directory (default %(default)s)")
    parser.add_argument("--records", type=int, default=128, help="training records (default %(default)s)")
    parser.add_argument("--record-s", type=float, default=300.0, help="record length, s (default %(default)s)")
    parser.add_argument("--validation-records", type=int, default=32, help="(default %(default)s)")
    parser.add_argument("--iterations", type=int, default=500, help="(default %(default)s)")
    parser.add_argument("--batch", type=int, default=48, help="windows per iteration (default %(default)s)")
    parser.add_argument("--hidden", type=int, default=64, help="recurrent units (default %(default)s)")
    parser.add_argument("--layers", type=int, default=1, help="(default %(default)s)")
    parser.add_argument("--cell", choices=("gru", "lstm"), default="gru")
    parser.add_argument("--learning-rate", type=float, default=3e-3, help="(default %(default)s)")
    parser.add_argument("--seed", type=int, default=TRAIN_SEED, help="(default %(default)s)")
    parser.add_argument("--no-bound", action="store_true", help="skip the optimal linear bound (~15 s)")
    a = parser.parse_args(argv)
    _, validation = train_and_validate(
        a.out, records=a.records, record_s=a.record_s, validation_records=a.validation_records,
        iterations=a.iterations, batch=a.batch, hidden=a.hidden, layers=a.layers, cell=a.cell,
        learning_rate=a.learning_rate, seed=a.seed, with_bound=not a.no_bound)
    print(table({k: {kk: vv for kk, vv in v.items() if kk != "data"} for k, v in validation.items()}))
    print(json.dumps({k: v["error_pct"]["z"] for k, v in validation.items()}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
