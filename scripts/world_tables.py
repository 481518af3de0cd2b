"""How honest the forecast std is, per world, and how far from the best: docs/tables/world_coverage.md, world_bound.md.

    python scripts/world_tables.py            # prints the tables and writes the files (~3 min)

For each world ("ideal", "realistic") and sea states 4-7, the landing env's motion core
(ShipLanding-v0's point and condition on the DD-963 from BEM data, 4.72 m/s,
waves 135 deg; the world's truth, filter and calibration) runs ``ENVS`` envs for
``STEPS`` steps from fixed seeds; at every step the forecast of each quantity at each
horizon is compared with the truth that follows. Reported: rms error (% of the rms
motion), and the fraction of outcomes inside the +-1 sd and +-2 sd intervals the agent
observes (68.3 % and 95.4 % if the std means what it says).

docs/tables/world_bound.md sets the realistic world's rms errors beside the bound: the
optimal linear predictor from the same sensors with the sea's exact directional
statistics known (``predictor="wiener"``, :func:`ship_env.motion.field.optimal_predictor`;
its theoretical error, which simulation reproduces: tests/test_wiener.py).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from ship_env.envs.config import TaskConfig  # noqa: E402
from ship_env.files import write_atomic  # noqa: E402
from ship_env.motion import WORLDS  # noqa: E402
from ship_env.motion.field import OPTIMAL_MEMORY_S, optimal_predictor  # noqa: E402
from ship_env.studies.worlds import forecast_quality  # noqa: E402
from ship_env.vessels.particulars import FLIGHT_DECK_SPOT  # noqa: E402

SEA_STATES = (4, 5, 6, 7)
ENVS = 16
STEPS = 1500
SEED = 2026
QUANTITIES = ("z", "vz", "roll", "pitch")
VESSEL = "dd963"
OUT = ROOT / "docs" / "tables" / "world_coverage.md"
#: README's compact table: per world and horizon, the coverage furthest from its target
#: over the four quantities and sea states 4-7.
HEADLINE = ROOT / "docs" / "tables" / "world_coverage_headline.md"
BOUND = ROOT / "docs" / "tables" / "world_bound.md"


def measure(world: str, sea_state: int) -> dict[str, np.ndarray]:
    """(H, 4) rms error % and coverages % of one world and sea state."""
    q = forecast_quality(world, sea_state, vessel=VESSEL, n_envs=ENVS, steps=STEPS, seed=SEED + sea_state)
    stack = lambda key: np.array([q[key][name] for name in QUANTITIES]).T  # noqa: E731
    return {"horizons": np.asarray(q["horizons_s"]), "error": stack("error_pct"), "one": stack("coverage_1sd"),
            "two": stack("coverage_2sd")}


def bound(sea_state: int) -> np.ndarray:
    """(H, 4) the realistic world's optimal predictor's rms error, % of the rms motion (theory)."""
    config = TaskConfig(world="realistic", sea_state=sea_state, vessel=VESSEL).motion_config(FLIGHT_DECK_SPOT)
    best = optimal_predictor(config)
    return 100.0 * best.error_std[1:] / best.target_std[None, :]


def bound_table(results: dict, bounds: dict, horizons: np.ndarray) -> str:
    """Per quantity and horizon: the realistic world's error beside the bound, per sea state."""
    lines = ["# The realistic world's forecasts against the optimal predictor", "",
             "`python scripts/world_tables.py` (this file: docs/tables/world_bound.md). ShipLanding-v0's motion core "
             "in the realistic world (the DD-963 from BEM data at the landing spot, 4.72 m/s, waves 135 deg, "
             "Mitsuyasu s_max = 10, hull vibration). rms forecast error, % of the rms motion: *filter*, the "
             f"world's predictor (sea estimated on line), measured over {ENVS} envs x {STEPS} steps; *bound*, the "
             "optimal linear predictor from the same sensors knowing the sea's exact directional statistics "
             f"({OPTIMAL_MEMORY_S:g} s of past; theory, which simulation reproduces).", ""]
    for q, name in enumerate(QUANTITIES):
        lines += [f"## {name}", "",
                  "| horizon (s) | " + " | ".join(f"SS{c} filter | SS{c} bound" for c in SEA_STATES) + " |",
                  "|---:|" + "---:|---:|" * len(SEA_STATES)]
        for h, horizon in enumerate(horizons):
            cells = [f"{results['realistic', c]['error'][h, q]:.0f} | {bounds[c][h, q]:.0f}" for c in SEA_STATES]
            lines.append(f"| {horizon:g} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def headline(results: dict, horizons: np.ndarray) -> str:
    """Per world and horizon: the worst +-1 sd and +-2 sd coverage over quantities and sea states."""
    out = ["| horizon (s) | " + " | ".join(f"{w}: +-1 sd | {w}: +-2 sd" for w in WORLDS) + " |",
           "|---:|" + "---|---|" * len(WORLDS)]
    for h, horizon in enumerate(horizons):
        cells = []
        for world in WORLDS:
            one = np.concatenate([results[world, c]["one"][h] for c in SEA_STATES])
            two = np.concatenate([results[world, c]["two"][h] for c in SEA_STATES])
            cells += [f"{one[np.argmax(np.abs(one - 68.3))]:.1f} %", f"{two[np.argmax(np.abs(two - 95.4))]:.1f} %"]
        out.append(f"| {horizon:g} | " + " | ".join(cells) + " |")
    out += ["", "The coverage furthest from its target (68.3 %, 95.4 %) over z, vz, roll and pitch at the landing "
            "spot and sea states 4-7; `python scripts/world_tables.py`, per quantity in docs/tables/world_coverage.md."]
    return "\n".join(out) + "\n"


def main() -> int:
    from tqdm import tqdm

    results = {}
    bounds = {}
    with tqdm(total=(len(WORLDS) + 1) * len(SEA_STATES), desc="world coverage", unit="sea") as bar:
        for world in WORLDS:
            for code in SEA_STATES:
                results[world, code] = measure(world, code)
                bar.update()
        for code in SEA_STATES:
            bounds[code] = bound(code)
            bar.update()
    horizons = results[WORLDS[0], SEA_STATES[0]]["horizons"]
    lines = ["# Forecast error and coverage of the forecast std, per world", "",
             "`python scripts/world_tables.py` (this file: docs/tables/world_coverage.md). ShipLanding-v0's "
             "motion core (the DD-963 from BEM data at the landing spot, 4.72 m/s, waves 135 deg), "
             f"{ENVS} envs x {STEPS} steps ({ENVS * STEPS * 0.1 / 60:.0f} min of sea) per world and sea state, "
             "seeds fixed. Coverage: outcomes inside the observed +-1 sd (+-2 sd) interval, "
             "68.3 % (95.4 %) when the std is honest; the worst over sea states 4-7 is shown.", ""]
    for q, name in enumerate(QUANTITIES):
        lines += [f"## {name}", "",
                  "| horizon (s) | " + " | ".join(f"{w}: error % (SS4-7) | {w}: +-1 sd | {w}: +-2 sd" for w in WORLDS)
                  + " |", "|---:|" + "---|---|---|" * len(WORLDS)]
        for h, horizon in enumerate(horizons):
            cells = []
            for world in WORLDS:
                rows = [results[world, c] for c in SEA_STATES]
                err = [r["error"][h, q] for r in rows]
                one = [r["one"][h, q] for r in rows]
                two = [r["two"][h, q] for r in rows]
                worst1 = max(one, key=lambda v: abs(v - 68.3))
                worst2 = max(two, key=lambda v: abs(v - 95.4))
                cells += [f"{min(err):.0f}-{max(err):.0f}", f"{worst1:.1f} %", f"{worst2:.1f} %"]
            lines.append(f"| {horizon:g} | " + " | ".join(cells) + " |")
        lines.append("")
    text = "\n".join(lines)
    write_atomic(OUT, text)
    write_atomic(HEADLINE, headline(results, horizons))
    write_atomic(BOUND, bound_table(results, bounds, horizons))
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
