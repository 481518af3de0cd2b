"""Every predictor on the same records, both worlds: docs/tables/forecast_*.md and docs/img/forecast_*.png.

    python scripts/forecast_tables.py          # ~20 min on 2 cores; prints the tables

Each table is ``ship-env forecast-benchmark --world WORLD [--sea-state 6]`` with its
defaults (8 records x 300 s scored after a 300 s warm-up, seed 0): the landing env's
task point, the DD-963 from BEM data at 4.72 m/s in waves 135 deg off the bow. Sea
state 5 is the filters' nominal sea (so kalman-nominal is kalman-matched there); sea
state 6 shows the nominal design on a sea it was not designed for. When the learned
predictor's committed weights exist (``ship_env/data/predictors/gru-realistic``,
``ship_env.studies.learned_predictor.DEFAULT_PATH``), it joins every table as the row
``learned`` (``--learned DIR`` of the command).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from agents.files import save_figure_atomic  # noqa: E402
from ship_env.files import write_atomic  # noqa: E402
from ship_env.studies.forecasting import forecast_benchmark, markdown_table, plot  # noqa: E402

CASES = (("ideal", 5), ("realistic", 5), ("ideal", 6), ("realistic", 6))
#: The learned predictor's committed weights (a row of every table once they exist).
LEARNED = ROOT / "ship_env" / "data" / "predictors" / "gru-realistic"


def main() -> None:
    """Run every case and write its table (and JSON) and plot."""
    only = sys.argv[1:]
    for world, sea_state in CASES:
        name = f"forecast_{world}_ss{sea_state}"
        if only and name not in only:
            continue
        payload = forecast_benchmark(world, sea_state=sea_state, learned=LEARNED if LEARNED.is_dir() else None)
        table = markdown_table(payload)
        write_atomic(ROOT / "docs" / "tables" / f"{name}.md", table)
        write_atomic(ROOT / "results" / "forecasting" / f"{name}.json", json.dumps(payload, indent=2) + "\n")
        save_figure_atomic(plot(payload), ROOT / "docs" / "img" / f"{name}.png", dpi=110)
        print(table, flush=True)


if __name__ == "__main__":
    main()
