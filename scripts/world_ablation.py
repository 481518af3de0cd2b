"""What each part of the realistic world costs the forecasts: docs/tables/world_ablation.md.

    python scripts/world_ablation.py            # prints the table and writes the file (~20 min)

ShipLanding-v0 in sea state 6 (the envs' condition, 4.72 m/s, waves 135 deg), the
non-predictive, predictive and oracle rule agents on common seeds, in the realistic
world with one part at a time set back to the ideal world's, then the ideal world
itself. The gap closed is (predictive - non-predictive) / (oracle - non-predictive).
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from agents import benchmark as bench  # noqa: E402
from ship_env.files import write_atomic  # noqa: E402

SEA_STATE = 6
EPISODES = 40
AGENTS = ("non-predictive", "predictive", "oracle")
OUT = ROOT / "docs" / "tables" / "world_ablation.md"
#: (label, env keywords): the realistic world, one part back to ideal at a time, the ideal world.
VARIANTS = (
    ("realistic world", {"world": "realistic"}),
    ("... the bound: the true sea known (filter_design='true')", {"world": "realistic", "filter_design": "true",
                                                                   "calibrate": False}),
    ("... the Kalman bank instead (predictor='kalman')", {"world": "realistic", "predictor": "kalman"}),
    ("... long-crested (spreading='long-crested')", {"world": "realistic", "spreading": "long-crested"}),
    ("... std not calibrated (calibrate=False)", {"world": "realistic", "calibrate": False}),
    ("ideal world", {"world": "ideal"}),
)


def main() -> int:
    from tqdm import tqdm

    seas = bench.sea_grid((SEA_STATE,))
    lines = ["| world | non-predictive | predictive | oracle | gap closed |", "|---|---:|---:|---:|---:|"]
    with tqdm(total=len(VARIANTS) * EPISODES * len(AGENTS), desc="world ablation", unit="episode") as bar:
        for label, kwargs in VARIANTS:
            result = bench.run_benchmark("ShipLanding-v0", seas, AGENTS, episodes=EPISODES, seed=0,
                                         env_kwargs=kwargs, progress=bar.update)
            rate = {s.agent: s.success_rate for s in result.summaries}
            base, pred, best = (rate[a] for a in AGENTS)
            gap = f"{100 * (pred - base) / (best - base):.0f} %" if best > base else "-"
            lines.append(f"| {label} | {100 * base:.1f} % | {100 * pred:.1f} % | {100 * best:.1f} % | {gap} |")
    text = ("`python scripts/world_ablation.py` (this file: docs/tables/world_ablation.md): ShipLanding-v0, "
            f"sea state {SEA_STATE}, 4.72 m/s, waves 135 deg, {EPISODES} episodes per agent on seeds "
            f"0..{EPISODES - 1}.\n\n" + "\n".join(lines) + "\n")
    write_atomic(OUT, text)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
