"""Train the learned predictor (a GRU, Gaussian NLL) on simulated realistic-world records and save it.

    nice -n 5 python scripts/train_learned_predictor.py                 # ship_env/data/predictors/gru-realistic/
    python scripts/train_learned_predictor.py --out /tmp/gru --iterations 50 --records 16   # a quick try

The same as ``ship-env train-predictor`` (agents/cli/train_predictor.py, which has the
options and says what is simulated, trained and validated): config.json + weights.pt
written atomically into --out, the validation tables printed.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from agents.cli import train_predictor  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=train_predictor.__doc__.split("\n")[0])
    train_predictor.add_arguments(parser)
    return train_predictor.run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
