"""Every forecaster of the deck's motion on the same records, scored against the true future.

:func:`forecast_benchmark` simulates ``n_envs`` records of ``warmup + steps`` samples
from a world's motion core (a fixed sea; default the landing env's: sea state 5, the
flight-deck spot of ShipLanding-v0, its heading and speed), each env from its own
seeded generator, and scores on the last ``steps`` samples of each:

- the **record predictors** (:mod:`predictors.interface`: persistence, sinusoid,
  autoregressive, identified Kalman; and a trained learned one, given its directory),
  each run on the noisy measured channels alone;
- the motion core's own **Kalman predictor** in its variants: ``kalman-matched`` (the
  filter designed for the episode's sea, ``filter_design="true"``), ``kalman-nominal``
  (designed for the nominal sea, sea state 5) and ``kalman-estimated`` (the sea
  estimated on line: the realistic world's bank, ``filter_design="estimated"``; in the
  ideal world the bank over modal frequencies, ``predictor="adaptive"``);
- the **bound**: the optimal linear predictor of the true process from the same noisy
  measurements. In the realistic world the motion core's ``predictor="wiener", filter_design="true"``
  (:func:`ship_env.motion.field.optimal_predictor`, 40 s of past); in the ideal world
  the truth *is* the filter's model and its sensor noise is white, so the matched
  steady-state Kalman filter is the optimal linear predictor: the ``bound`` row there is
  ``kalman-matched``'s numbers, and says so in its ``source``.

The records are the same for every row: the motion core's truth and sensor draws come
from the env's generator alone and do not depend on the predictor setting
(:func:`forecast_benchmark` checks that every setting measured the same samples and
raises if not).

**What the record predictors see.** The measured channels (heave m, pitch rad, roll
rad at the centre of gravity, noisy) are mapped to the task point before they are
handed over: ``z = heave - x pitch + y roll`` (the point's vertical motion, m, the
motion core's own definition), with pitch and roll kept, so each predictor sees
``(z, pitch, roll)``. The map is invertible (no information lost, and a VAR's noise
covariance stays regular, as it would not with a fourth, collinear z channel), and it
lets every predictor forecast z itself with its own std: forecasting heave, pitch and
roll and combining would need the cross-covariance of the three forecast errors, which
the record interface does not give.

**Scores** (per row, quantity and horizon): rms error of the forecast issued at t for
t + h against the **true** z, roll, pitch at t + h (not the noisy measurement), as %
of the rms true motion over the same samples; and the fractions of the true values
inside the forecast's +-1 sd and +-2 sd intervals (68.3 / 95.4 % when the std is
honest). ``gap_to_bound_pct`` is a row's rms error minus the bound's (points of the
rms motion); ``gap_se_pct`` its standard error from the spread of the per-env gaps
(envs are independent; samples within an env are not).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ship_env.checks import check_count
from ship_env.vessels.particulars import FLIGHT_DECK_SPOT

__all__ = ["CORE_ROWS", "OUTPUTS", "RECORD_CHANNELS", "RECORD_PREDICTORS", "Records", "forecast_benchmark",
           "markdown_table", "plot", "point_channels", "record_predictor", "simulate"]

#: Channels the record predictors are fed: the point's z (m) and pitch, roll (rad).
RECORD_CHANNELS = ("z", "pitch", "roll")
#: Quantities scored, in this order (a subset of ship_env.motion.DeckMotion.QUANTITIES).
OUTPUTS = ("z", "roll", "pitch")
#: Motion-core rows and the row names: the Kalman variants, the realistic world's own
#: predictor (optimal linear predictors, the sea estimated; realistic world only) and the bound.
CORE_ROWS = ("kalman-matched", "kalman-nominal", "kalman-estimated", "wiener-estimated", "bound")
#: Default warm-up, s: the autoregressive predictor's fitted window (300 s); the
#: identified Kalman identifies its model from the first 180 s of it.
DEFAULT_WARMUP_S = 300.0


def _persistence(dt: float, channels: Sequence[str], horizons: np.ndarray, outputs: Sequence[str]) -> Any:
    from predictors import Persistence

    return Persistence(dt, channels, horizons, outputs)


def _sinusoid(dt: float, channels: Sequence[str], horizons: np.ndarray, outputs: Sequence[str]) -> Any:
    from predictors import Sinusoid

    return Sinusoid(dt, channels, horizons, outputs)


def _autoregressive(dt: float, channels: Sequence[str], horizons: np.ndarray, outputs: Sequence[str]) -> Any:
    from predictors import Autoregressive

    return Autoregressive(dt, channels, horizons, outputs)


def _identified_kalman(dt: float, channels: Sequence[str], horizons: np.ndarray, outputs: Sequence[str]) -> Any:
    from predictors import IdentifiedKalman

    return IdentifiedKalman(dt, channels, horizons, outputs)


#: Record predictor name -> factory ``(dt s, channels, horizons (H,) s, outputs) -> Predictor``,
#: each with its documented defaults (docs/predictors.md). A trained learned predictor
#: (:class:`predictors.learned.LearnedPredictor`) joins as the row ``learned`` when
#: :func:`forecast_benchmark` is given its directory (``learned=``).
RECORD_PREDICTORS: dict[str, Callable[..., Any]] = {
    "persistence": _persistence,
    "sinusoid": _sinusoid,
    "autoregressive": _autoregressive,
    "identified-kalman": _identified_kalman,
}


def record_predictor(name: str, dt: float, channels: Sequence[str], horizons: Sequence[float] | np.ndarray,
                     outputs: Sequence[str] | None = None) -> Any:
    """A fresh record predictor by name (:data:`RECORD_PREDICTORS`)."""
    horizons = np.asarray(horizons, dtype=float)
    outputs = tuple(channels) if outputs is None else tuple(outputs)
    if name not in RECORD_PREDICTORS:
        raise ValueError(f"unknown record predictor {name!r}; choose from {', '.join(RECORD_PREDICTORS)}")
    return RECORD_PREDICTORS[name](dt, tuple(channels), horizons, outputs)


def available_record_predictors() -> tuple[str, ...]:
    """The record predictors' names (the learned one is added by giving its directory)."""
    return tuple(RECORD_PREDICTORS)


def _learned(path: Any, dt: float, horizons: np.ndarray) -> Any:
    """The trained learned predictor in directory ``path``, for these dt and horizons."""
    from predictors.learned import LearnedPredictor

    return LearnedPredictor.load(path, dt=dt, horizons=horizons, outputs=OUTPUTS)


def point_channels(heave: np.ndarray, pitch: np.ndarray, roll: np.ndarray,
                   point: tuple[float, float]) -> np.ndarray:
    """(..., 3) the measured channels moved to the task point: ``[z, pitch, roll]``.

    ``z = heave - x pitch + y roll`` (m; x forward, y to port, m from the CG; pitch, roll
    rad), the motion core's definition of the point's vertical motion.
    """
    x, y = point
    return np.stack([heave - x * pitch + y * roll, pitch, roll], axis=-1)


def _core_settings(world: str) -> dict[str, tuple[dict[str, Any], str]]:
    """Row name -> (env keywords, what the row is) of the motion-core rows in ``world``."""
    if world == "ideal":
        return {
            "kalman-matched": ({"predictor": "kalman", "filter_design": "true"},
                               "steady-state Kalman filter designed for the episode's sea"),
            "kalman-nominal": ({"predictor": "kalman", "filter_design": "nominal"},
                               "steady-state Kalman filter designed for the nominal sea (sea state 5)"),
            "kalman-estimated": ({"predictor": "adaptive"},
                                 "bank of Kalman filters over modal frequency around the nominal sea, "
                                 "weighted on line (MMAE)"),
        }
    return {
        "kalman-matched": ({"predictor": "kalman", "filter_design": "true"},
                           "Kalman filter designed for the episode's sea (the realistic world's filter model)"),
        "kalman-nominal": ({"predictor": "kalman", "filter_design": "nominal"},
                           "Kalman filter designed for the nominal sea (sea state 5)"),
        "kalman-estimated": ({"predictor": "kalman", "filter_design": "estimated"},
                             "bank of three-sector Kalman filters over Hs and modal frequency, the sea estimated "
                             "on line"),
        "wiener-estimated": ({"predictor": "wiener", "filter_design": "estimated"},
                             "the world's predictor: optimal linear predictors of 7 x 11 seas (Hs x modal "
                             "frequency) weighted on line, the sea estimated"),
        "bound": ({"predictor": "wiener", "filter_design": "true", "calibrate": False},
                  "optimal linear predictor from the same noisy measurements (40 s of past), the sea's "
                  "exact statistics known"),
    }


@dataclass
class Records:
    """What one motion-core setting measured and forecast, N envs x T samples.

    Attributes
    ----------
    measured : (N, T, m) noisy measured channels (heave m, pitch rad, roll rad).
    true_now : (N, T, 3) true OUTPUTS at each sample (m, rad, rad).
    true_future : (N, T, H, 3) true OUTPUTS at t + horizons.
    mean, std : (N, T, H, 3) the core's forecasts of OUTPUTS issued at t, and their std.
    point : (x, y) of the task point, m.
    config : the env config that ran (ship_env.envs.config.TaskConfig).
    """

    measured: np.ndarray
    true_now: np.ndarray
    true_future: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    point: tuple[float, float]
    config: Any


def simulate(world: str, n_envs: int, steps: int, seed: int, *, progress: Callable[[int], Any] | None = None,
             **env_kwargs: Any) -> Records:
    """Run one motion-core setting for ``steps`` samples of ``n_envs`` envs (env i: rng [seed, i]).

    ``env_kwargs`` are the envs' keywords (sea, vessel, horizons, predictor,
    filter_design, ...); the motion core is the landing env's (its task point).
    ``progress(k)`` is called every 100 samples.
    """
    from ship_env.envs.config import TaskConfig
    from ship_env.motion import DeckMotion, deck_motion

    n_envs = check_count("n_envs", n_envs)
    steps = check_count("steps", steps)
    config = TaskConfig(world=world, **env_kwargs)
    motion_config = config.motion_config(FLIGHT_DECK_SPOT)
    motion = deck_motion(motion_config, n_envs)
    motion.reset([np.random.default_rng([seed, i]) for i in range(n_envs)])
    columns = [DeckMotion.QUANTITIES.index(q) for q in OUTPUTS]
    H = len(motion_config.horizons)
    measured = np.empty((steps, n_envs, len(motion_config.measured)))
    true_now = np.empty((steps, n_envs, len(OUTPUTS)))
    true_future = np.empty((steps, n_envs, H, len(OUTPUTS)))
    mean, std = np.empty_like(true_future), np.empty_like(true_future)
    for t in range(steps):
        measured[t] = motion.measured_now
        true_now[t] = np.asarray(motion.true_now)[:, columns]
        true_future[t] = motion.true_future[:, :, columns]
        mean[t] = np.asarray(motion.forecast_mean)[:, :, columns]
        std[t] = np.asarray(motion.forecast_std)[:, :, columns]
        motion.step()
        if progress is not None and (t + 1) % 100 == 0:
            progress(100)
    if tuple(motion_config.measured[:3]) != ("heave", "pitch", "roll"):
        raise ValueError(f"the benchmark needs measured channels heave, pitch, roll; the motion core measures "
                         f"{list(motion_config.measured)}")
    swap = lambda a: np.ascontiguousarray(np.swapaxes(a, 0, 1))  # noqa: E731  (T, N, ...) -> (N, T, ...)
    return Records(swap(measured), swap(true_now), swap(true_future), swap(mean), swap(std),
                   tuple(motion_config.point), config)


class _Score:
    """Sums of squared errors and interval hits per env, horizon and output."""

    def __init__(self, n_envs: int, n_horizons: int) -> None:
        shape = (n_envs, n_horizons, len(OUTPUTS))
        self.sq = np.zeros(shape)
        self.in1 = np.zeros(shape)
        self.in2 = np.zeros(shape)
        self.count = np.zeros(shape)

    def add(self, env: int, mean: np.ndarray, std: np.ndarray, truth: np.ndarray) -> None:
        """Forecasts and truth (T, H, k) of one env; NaN forecasts (not made yet) are not scored."""
        err = truth - mean
        ok = np.isfinite(err)
        e = np.where(ok, err, 0.0)
        s = np.where(np.isfinite(std), std, 0.0)
        self.sq[env] += (e**2).sum(axis=0)
        self.in1[env] += (ok & (np.abs(e) < s)).sum(axis=0)
        self.in2[env] += (ok & (np.abs(e) < 2.0 * s)).sum(axis=0)
        self.count[env] += ok.sum(axis=0)


def forecast_benchmark(world: str = "ideal", *, sea_state: int | None = None, hs: float | None = None,
                       peak_period: float | None = None, heading: float | None = None, speed: float | None = None,
                       vessel: str | None = None, horizons: Sequence[float] | None = None, n_envs: int = 8,
                       steps: int = 3000, warmup: float = DEFAULT_WARMUP_S, seed: int = 0,
                       predictors: Sequence[str] | None = None, learned: Any = None,
                       progress: Callable[[int], Any] | None = None) -> dict[str, Any]:
    """Score every predictor on the same simulated records (module docstring); JSON-ready.

    Parameters
    ----------
    world : "ideal" or "realistic".
    sea_state, hs, peak_period, heading, speed, vessel : the envs' sea and ship keywords
        (None: the env's default: sea state 5, 135 deg, 4.72 m/s, dd963).
    horizons : forecast horizons, s (multiples of 0.1); None: the envs' (0.5 .. 10 s).
    n_envs, steps : records and scored samples per record (0.1 s each).
    warmup : s of each record before scoring starts (the data-driven predictors fit
        their first models there; every row is scored on the same later samples).
    predictors : the rows to run (names of :data:`CORE_ROWS` and of the record
        predictors); None: all. ``bound`` is always run (the gaps are to it).
    learned : a trained :class:`predictors.learned.LearnedPredictor`'s directory: adds the
        row ``learned``, fed the channels it was trained on (among heave, pitch, roll and
        the point's z), scored on the same samples.
    progress : called with a number of samples simulated or predicted, for a bar.

    Returns
    -------
    dict with ``world``, ``vessel``, ``sea`` (hs m, peak_period s, heading deg, speed
    m/s), ``envs``, ``steps``, ``warmup_s``, ``seed``, ``horizons_s``, ``quantities``,
    ``measured_identical`` (True: checked) and ``rows``: per predictor and quantity
    ``predictor``, ``world``, ``vessel``, ``channel``, ``kind`` ("kalman", "wiener", "bound",
    "data-driven"), ``source``, lists over the horizons ``rms_error_pct``,
    ``coverage_1sd``, ``coverage_2sd`` (%), ``gap_to_bound_pct`` and ``gap_se_pct``
    (points of the rms motion).
    """
    from ship_env.envs.config import TaskConfig

    n_envs = check_count("n_envs", n_envs)
    steps = check_count("steps", steps)
    if not (np.isfinite(warmup) and warmup >= 0):
        raise ValueError(f"warmup must be a number of seconds >= 0, got {warmup!r}")
    settings = _core_settings(world) if world in ("ideal", "realistic") else None
    if settings is None:
        raise ValueError(f"world must be 'ideal' or 'realistic', got {world!r}")
    record_names = available_record_predictors()
    known = CORE_ROWS + record_names
    wanted = list(known) if predictors is None else list(predictors)
    unknown = [p for p in wanted if p not in known]
    if unknown:
        raise ValueError(f"unknown predictor {unknown[0]!r}; choose from {', '.join(known)}")
    kwargs = {k: v for k, v in dict(sea_state=sea_state, hs=hs, peak_period=peak_period, heading=heading,
                                    speed=speed, vessel=vessel).items() if v is not None}
    if horizons is not None:
        kwargs["horizons"] = tuple(float(h) for h in horizons)
    base = TaskConfig(world=world, **kwargs)          # checks every keyword before any work
    dt = float(base.dt)
    warm = int(round(warmup / dt))
    total = warm + steps
    horizons_s = np.asarray(base.horizons, dtype=float)
    H = len(horizons_s)

    for name in (n for n in record_names if n in wanted):
        needs = needed_warmup(record_predictor(name, dt, RECORD_CHANNELS, horizons_s, OUTPUTS))
        if warm * dt + 1e-9 < needs:
            raise ValueError(f"warmup = {warmup:g} s is shorter than the {needs:g} s {name} needs before its "
                             "first forecast: every row is scored on the same samples")

    learned_predictor = None
    if learned is not None:
        learned_predictor = _learned(learned, dt, horizons_s)
        missing = [c for c in learned_predictor.channels if c not in ("heave", "pitch", "roll", "z")]
        if missing:
            raise ValueError(f"learned predictor {learned}: trained on channels {missing} the benchmark does not "
                             "measure (it has heave, pitch, roll and the point's z)")
        if warm < learned_predictor.warmup_steps:
            raise ValueError(f"warmup = {warmup:g} s is shorter than the learned predictor's "
                             f"{learned_predictor.warmup_steps * dt:g} s warm-up")

    # The motion-core rows: the bound first (every gap is to it), then the Kalman variants.
    core_order = ["bound"] + [name for name in CORE_ROWS if name != "bound" and name in wanted and name in settings]
    if world == "ideal":
        core_order = ["kalman-matched"] + [n for n in core_order if n not in ("bound", "kalman-matched")]
    scores: dict[str, _Score] = {}
    sources: dict[str, str] = {}
    reference: Records | None = None
    identical = True
    for name in core_order:
        env_kwargs, source = settings[name]
        records = simulate(world, n_envs, total, seed, progress=progress, **kwargs, **env_kwargs)
        if reference is None:
            reference = records
        elif not (np.array_equal(records.measured, reference.measured)
                  and np.array_equal(records.true_future, reference.true_future)):
            identical = False
            raise RuntimeError(f"the {name} setting measured different samples from the same seeds: the rows "
                               "would not be on the same records")
        score = _Score(n_envs, H)
        for i in range(n_envs):
            score.add(i, records.mean[i, warm:], records.std[i, warm:], records.true_future[i, warm:])
        scores[name], sources[name] = score, source
    assert reference is not None
    if world == "ideal":
        scores["bound"] = scores["kalman-matched"]
        sources["bound"] = ("kalman-matched: in the ideal world the truth is the filter's model and the sensor "
                            "noise white, so the matched steady-state Kalman filter is the optimal linear predictor")

    # The record predictors, each on the same measured samples moved to the task point.
    heave, pitch, roll = (reference.measured[..., j] for j in range(3))
    fed = point_channels(heave, pitch, roll, reference.point)                      # (N, T, 3)
    for name in (n for n in record_names if n in wanted):
        score = _Score(n_envs, H)
        for i in range(n_envs):
            predictor = record_predictor(name, dt, RECORD_CHANNELS, horizons_s, OUTPUTS)
            forecast = predictor.run(fed[i])
            if not np.all(np.isfinite(forecast.mean[warm:])):
                raise ValueError(f"{name} made no forecast at some scored samples: lengthen warmup "
                                 f"(now {warmup:g} s) so that every row is scored on the same samples")
            score.add(i, forecast.mean[warm:], forecast.std[warm:], reference.true_future[i, warm:])
            if progress is not None:
                progress(total)
        scores[name], sources[name] = score, f"predictors: {type(predictor).__name__} on the noisy (z, pitch, roll)"

    if learned_predictor is not None:
        available = {"heave": heave, "pitch": pitch, "roll": roll, "z": fed[..., 0]}
        inputs = np.stack([available[c] for c in learned_predictor.channels], axis=-1)
        score = _Score(n_envs, H)
        for i in range(n_envs):
            forecast = learned_predictor.run(inputs[i])
            score.add(i, forecast.mean[warm:], forecast.std[warm:], reference.true_future[i, warm:])
            if progress is not None:
                progress(total)
        scores["learned"] = score
        sources["learned"] = f"predictors: LearnedPredictor from {learned} on the noisy {list(learned_predictor.channels)}"
        record_names = record_names + ("learned",)
        wanted.append("learned")

    power = (reference.true_now[:, warm:] ** 2).mean(axis=1)                       # (N, k)
    bound = scores["bound"]
    bound_env = 100.0 * np.sqrt(bound.sq / np.maximum(bound.count, 1) / power[:, None, :])
    order = [n for n in ("bound",) + CORE_ROWS + record_names if n in scores and (n in wanted or n == "bound")]
    order = list(dict.fromkeys(order))
    rows = []
    for name in order:
        score = scores[name]
        count = np.maximum(score.count.sum(axis=0), 1)
        rms = 100.0 * np.sqrt(score.sq.sum(axis=0) / count / power.mean(axis=0)[None, :])    # (H, k)
        per_env = 100.0 * np.sqrt(score.sq / np.maximum(score.count, 1) / power[:, None, :])
        gap_env = per_env - bound_env
        gap_se = gap_env.std(axis=0, ddof=1) / np.sqrt(n_envs) if n_envs > 1 else np.full(gap_env.shape[1:], np.nan)
        bound_rms = 100.0 * np.sqrt(bound.sq.sum(axis=0) / np.maximum(bound.count.sum(axis=0), 1)
                                    / power.mean(axis=0)[None, :])
        kind = "bound" if name == "bound" else ("kalman" if name.startswith("kalman") else
                                                ("wiener" if name.startswith("wiener") else "data-driven"))
        for j, channel in enumerate(OUTPUTS):
            rows.append({
                "predictor": name, "world": world, "vessel": base.vessel, "channel": channel, "kind": kind,
                "source": sources[name],
                "rms_error_pct": _list(rms[:, j]),
                "coverage_1sd": _list(100.0 * score.in1.sum(axis=0)[:, j] / count[:, j]),
                "coverage_2sd": _list(100.0 * score.in2.sum(axis=0)[:, j] / count[:, j]),
                "gap_to_bound_pct": _list(rms[:, j] - bound_rms[:, j]),
                "gap_se_pct": _list(gap_se[:, j]),
            })
    sea = base.motion_config(FLIGHT_DECK_SPOT)
    return {"world": world, "vessel": base.vessel,
            "sea": {"hs": float(sea.sea.hs) if sea.sea is not None else None,
                    "peak_period": float(sea.sea.peak_period) if sea.sea is not None else None,
                    "heading": float(sea.heading), "speed": float(sea.speed)},
            "envs": n_envs, "steps": steps, "warmup_s": warm * dt, "seed": seed,
            "horizons_s": [float(h) for h in horizons_s], "quantities": list(OUTPUTS),
            "measured_identical": identical, "rows": rows}


def needed_warmup(predictor: Any) -> float:
    """s of record a predictor takes before its first forecast (its window, or identification)."""
    return max(float(getattr(predictor, "window", 0.0)), float(getattr(predictor, "identify_seconds", 0.0)))


def _list(a: np.ndarray) -> list[float | None]:
    """Rounded floats, None for NaN (JSON has no NaN)."""
    return [None if not np.isfinite(v) else round(float(v), 2) for v in a]


def markdown_table(payload: dict[str, Any], channel: str = "z") -> str:
    """One table: a row per predictor, a column per horizon, ``error % (coverage +-1 sd)``."""
    sea = payload["sea"]
    horizons = payload["horizons_s"]
    lines = [f"world {payload['world']}, vessel {payload['vessel']}, Hs {sea['hs']:g} m, Tp {sea['peak_period']:g} s, "
             f"heading {sea['heading']:g} deg, {sea['speed']:g} m/s; {payload['envs']} records x "
             f"{payload['steps'] / 10:g} s scored after {payload['warmup_s']:g} s; the task point's {channel}: rms "
             "error % of the rms motion (coverage % of +-1 sd; honest 68)", "",
             "| predictor | " + " | ".join(f"{h:g} s" for h in horizons) + " |",
             "|---|" + "---:|" * len(horizons)]
    rows = [row for row in payload["rows"] if row["channel"] == channel]
    # The best row per horizon, the bound apart (ties at the rounding all bold).
    best = [min((r["rms_error_pct"][h] for r in rows if r["kind"] != "bound" and r["rms_error_pct"][h] is not None),
                default=None) for h in range(len(horizons))]
    for row in rows:
        cells = []
        for h, (e, c) in enumerate(zip(row["rms_error_pct"], row["coverage_1sd"])):
            text = "-" if e is None else f"{e:.0f} ({c:.0f})"
            bold = row["kind"] != "bound" and e is not None and best[h] is not None and round(e) == round(best[h])
            cells.append(f"**{text}**" if bold else text)
        lines.append(f"| {row['predictor']} | " + " | ".join(cells) + " |")
    lines += ["", "Bold: the lowest error at that horizon, the bound apart. " + _bound_note(payload)]
    return "\n".join(lines) + "\n"


def _bound_note(payload: dict[str, Any]) -> str:
    """What the bound row is, in this world."""
    if payload["world"] == "ideal":
        return ("The bound is the matched Kalman filter: in the ideal world the truth is its model and the "
                "sensor noise white, so no linear predictor from the same measurements does better.")
    return ("The bound is the optimal linear predictor from the same noisy measurements (40 s of past), the "
            "sea's exact directional statistics known (predictor='wiener', filter_design='true').")


def plot(payload: dict[str, Any], channel: str = "z") -> Any:
    """Figure: rms error % against horizon, one line per predictor (the bound dashed)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for row in payload["rows"]:
        if row["channel"] != channel:
            continue
        y = [np.nan if v is None else v for v in row["rms_error_pct"]]
        style = dict(color="k", ls="--", lw=2) if row["predictor"] == "bound" else {}
        ax.plot(payload["horizons_s"], y, marker="o", ms=3, label=row["predictor"], **style)
    ax.set_xlabel("forecast horizon (s)")
    ax.set_ylabel(f"rms error of {channel} (% of rms motion)")
    ax.set_title(f"{payload['world']} world, {payload['vessel']}: forecasts on the same records")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
