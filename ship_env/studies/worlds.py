"""How good, and how honest, the envs' forecasts are in a world: error and coverage per horizon.

:func:`forecast_quality` runs an env's motion core (the landing env's task point and
condition unless told otherwise) for ``n_envs`` x ``steps`` from fixed seeds and
compares, at every step, each quantity's forecast at each horizon with the truth that
follows: rms error as % of the rms motion, and the fractions inside the +-1 sd and +-2 sd
intervals the agent observes (68.3 % and 95.4 % when the std is honest). ``ship-env
predictability --world`` and ``scripts/world_tables.py`` (README's coverage table) use it.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from ship_env.checks import check_count
from ship_env.motion import DeckMotion, deck_motion
from ship_env.vessels.particulars import FLIGHT_DECK_SPOT

__all__ = ["forecast_quality", "markdown_table"]


def forecast_quality(world: str, sea_state: int | None = None, *, hs: float | None = None,
                     peak_period: float | None = None, heading: float | None = None, speed: float | None = None,
                     vessel: str | None = None, n_envs: int = 16, steps: int = 1500, seed: int = 0,
                     progress: Callable[[int], Any] | None = None, **env_kwargs: Any) -> dict[str, Any]:
    """Forecast error and coverage per horizon and quantity in ``world`` (JSON-ready).

    The sea and ship keywords are the envs' (None: the env's default); ``steps`` at the
    envs' dt (0.1 s). Returns ``world``, ``vessel``, ``sea`` (hs m, peak_period s,
    heading deg, speed m/s), ``horizons_s``, ``quantities`` and, per quantity, lists over
    the horizons: ``error_pct``, ``coverage_1sd``, ``coverage_2sd`` (%). Further keywords
    go to the env's config as they are (e.g. ``predictor="wiener"``, ``calibrate=False``).
    """
    from ship_env.envs.config import TaskConfig

    n_envs = check_count("n_envs", n_envs)
    steps = check_count("steps", steps)
    kwargs = {k: v for k, v in dict(world=world, sea_state=sea_state, hs=hs, peak_period=peak_period,
                                    vessel=vessel).items() if v is not None}
    if heading is not None:
        kwargs["heading"] = heading
    if speed is not None:
        kwargs["speed"] = speed
    config = TaskConfig(**kwargs, **env_kwargs)
    motion = deck_motion(config.motion_config(FLIGHT_DECK_SPOT), n_envs)
    motion.reset([np.random.default_rng([seed, i]) for i in range(n_envs)])
    sq = in1 = in2 = 0.0
    power = 0.0
    for step in range(steps):
        err = motion.true_future - motion.forecast_mean
        std = motion.forecast_std
        sq = sq + (err**2).mean(axis=0)
        in1 = in1 + (np.abs(err) < std).mean(axis=0)
        in2 = in2 + (np.abs(err) < 2.0 * std).mean(axis=0)
        power = power + (np.asarray(motion.true_now) ** 2).mean(axis=0)
        motion.step()
        if progress is not None and (step + 1) % 100 == 0:
            progress(100)
    error = 100.0 * np.sqrt(sq / power)
    names = DeckMotion.QUANTITIES
    hs0, tp0, heading0, speed0 = (float(v) for v in motion.sea_params[0])
    return {"world": config.world, "vessel": config.vessel, "predictor": config.predictor,
            "filter_design": config.filter_design, "truth": config.truth,
            "sea": {"hs": hs0, "peak_period": tp0, "heading": heading0, "speed": speed0},
            "envs": n_envs, "steps": steps, "seed": seed, "horizons_s": list(config.horizons),
            "quantities": list(names),
            "error_pct": {q: error[:, j].round(2).tolist() for j, q in enumerate(names)},
            "coverage_1sd": {q: (100.0 * in1[:, j] / steps).round(2).tolist() for j, q in enumerate(names)},
            "coverage_2sd": {q: (100.0 * in2[:, j] / steps).round(2).tolist() for j, q in enumerate(names)}}


def markdown_table(payload: dict[str, Any]) -> str:
    """One table: horizon rows, per quantity its error % and the two coverages."""
    names = payload["quantities"]
    sea = payload["sea"]
    lines = [f"world {payload['world']}, vessel {payload['vessel']}, Hs {sea['hs']:g} m, Tp {sea['peak_period']:g} s, "
             f"heading {sea['heading']:g} deg, {sea['speed']:g} m/s; {payload['envs']} envs x {payload['steps']} "
             "steps; error % of rms motion / coverage of +-1 sd / +-2 sd (honest: 68.3 / 95.4 %)", "",
             "| horizon (s) | " + " | ".join(names) + " |", "|---:|" + "---|" * len(names)]
    for h, horizon in enumerate(payload["horizons_s"]):
        cells = [f"{payload['error_pct'][q][h]:.0f} % / {payload['coverage_1sd'][q][h]:.0f} / "
                 f"{payload['coverage_2sd'][q][h]:.0f}" for q in names]
        lines.append(f"| {horizon:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
