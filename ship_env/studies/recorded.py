"""A predictor run over a recorded motion CSV: forecasts, their error against what followed, quiescence.

:func:`predict_record` takes a :class:`ship_env.records.MotionRecord` and a predictor
name, and returns every forecast, the rms error per channel and horizon against the
record's own later samples (next to persistence's on the same samples), and a
quiescent-period indicator over time.

**Channels.** A record with ``heave``, ``pitch`` and ``roll`` is moved to the task
point first, as :mod:`ship_env.studies.forecasting` does: the predictors see ``(z,
pitch, roll)``, ``z = heave - x pitch + y roll`` (m). A record without all three is
forecast as it is, channel by channel. ``kalman`` (a ship model's steady-state filter,
:class:`predictors.statespace.KalmanAdapter`) needs the three: it is fed heave, pitch
and roll and forecasts z, pitch, roll at the point from the vessel's model in the given
sea (the ideal world's matched filter for that sea). It starts from a zero state at the
record's start, and that start is in its scores: it decays over a few of the filter's
slowest time constants (79 s for the DD-963 in sea state 5), so score long records.

**Errors** are against the record's own future: a measurement, noise included, so they
are what an operator can check, not the error against the true motion (the benchmark
has that). Each is the rms over the samples where the forecast, persistence's forecast
and the later sample all exist, as % of the channel's rms about its record mean.

**Quiescence indicator.** At each sample, the forecast probability that the point's
vertical motion stays inside ``|z| < limit`` at every forecast horizon up to
``window`` s: ``min_h P(|z(t + h)| < limit)`` under the forecast's Gaussian mean and
std. The minimum over horizons is an upper bound on the probability of the joint event
(the band held at all of them), and the tightest one the per-horizon forecasts give
without their error correlations; it is a bound, said as such. It is reported with what
followed: whether the recorded z did stay inside the band at those horizons. We chose z
and a band over an energy index because a landing or a lift is decided by the deck's
excursion over the next seconds, and a band probability says that in the limit's own
units; the vertical velocity has no measured channel here, so it is not in the band.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ship_env.vessels.particulars import FLIGHT_DECK_SPOT

__all__ = ["PREDICT_NAMES", "predict_record", "kalman_record_predictor", "markdown_table", "plot", "forecast_csv",
           "quiescence"]

#: Predictor names ``ship-env predict`` takes: the record predictors and a ship model's filter.
PREDICT_NAMES = ("persistence", "sinusoid", "autoregressive", "identified-kalman", "kalman")
#: The channels that, together, are moved to the task point.
SHIP_CHANNELS = ("heave", "pitch", "roll")


def kalman_record_predictor(dt: float, horizons: Sequence[float], point: tuple[float, float], *,
                            vessel: str | None = None, sea_state: int | None = None, hs: float | None = None,
                            peak_period: float | None = None, heading: float | None = None,
                            speed: float | None = None) -> Any:
    """A :class:`~predictors.statespace.KalmanAdapter` on the vessel's model in this sea.

    Fed ``(heave, pitch, roll)`` (m, rad, rad); forecasts ``(z, pitch, roll)`` at
    ``point`` (x fwd, y port, m) for ``horizons`` s, with the sensors' default noise. The
    model and noise are the ideal world's matched filter (:func:`ship_env.motion.recorded.model_filter`).
    """
    import dataclasses

    from predictors import KalmanAdapter
    from ship_env.envs.config import TaskConfig
    from ship_env.motion.designs import point_names
    from ship_env.motion.recorded import model_filter

    kwargs = {k: v for k, v in dict(vessel=vessel, sea_state=sea_state, hs=hs, peak_period=peak_period,
                                    heading=heading, speed=speed).items() if v is not None}
    task = TaskConfig(world="ideal", horizons=tuple(float(h) for h in horizons), **kwargs)
    config = dataclasses.replace(task.motion_config(FLIGHT_DECK_SPOT), point=tuple(point), dt=float(dt))
    if tuple(config.measured) != SHIP_CHANNELS:
        raise ValueError(f"kalman needs the vessel's measured channels {list(SHIP_CHANNELS)}, it has "
                         f"{list(config.measured)}")
    z_name, _, roll_name, pitch_name = point_names()
    predictor = model_filter(config, (z_name, pitch_name, roll_name))
    return KalmanAdapter(predictor, SHIP_CHANNELS, ("z", "pitch", "roll"))


def _fed(record: Any, point: tuple[float, float]) -> tuple[np.ndarray, tuple[str, ...], bool]:
    """(T, m) samples the predictors see, their names, and whether they were moved to the point."""
    from ship_env.studies.forecasting import point_channels

    if all(c in record.channels for c in SHIP_CHANNELS):
        heave, pitch, roll = (record.column(c) for c in SHIP_CHANNELS)
        return point_channels(heave, pitch, roll, point), ("z", "pitch", "roll"), True
    return record.values, tuple(record.channels), False


def _future(samples: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """(T, H, m): samples[t + s] for each horizon's steps s, NaN past the end."""
    T = len(samples)
    padded = np.concatenate([samples, np.full((int(steps.max()), samples.shape[1]), np.nan)])
    return padded[np.arange(T)[:, None] + steps[None, :]]


def quiescence(mean: np.ndarray, std: np.ndarray, later: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """Indicator (T,) ``min_h P(|z(t+h)| < limit)`` from mean, std (T, H') and what followed (T,).

    Returns the probability (NaN where a forecast is missing) and the observed outcome
    (1.0 if every later sample ``later`` (T, H') was inside the band, 0.0 if one was not,
    NaN past the record's end). A zero std counts as a sure forecast.
    """
    from scipy.special import ndtr

    s = np.where(std > 0, std, np.finfo(float).tiny)
    p = ndtr((limit - mean) / s) - ndtr((-limit - mean) / s)
    p = np.where(np.isfinite(mean) & np.isfinite(std), p, np.nan)
    probability = np.min(p, axis=1)
    probability[np.any(np.isnan(p), axis=1)] = np.nan
    inside = np.abs(later) < limit
    observed = np.where(np.all(inside, axis=1), 1.0, 0.0)
    observed[np.any(np.isnan(later), axis=1) & np.all(inside | np.isnan(later), axis=1)] = np.nan
    return probability, observed


def predict_record(record: Any, predictor: str, *, horizons: Sequence[float] = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0,
                                                                                 7.0, 8.0, 10.0),
                   point: tuple[float, float] = FLIGHT_DECK_SPOT, quiet_limit: float = 0.5, quiet_window: float = 5.0,
                   **kalman_kwargs: Any) -> dict[str, Any]:
    """Run ``predictor`` over ``record`` (module docstring); JSON-ready summary plus arrays.

    Parameters
    ----------
    record : a :class:`ship_env.records.MotionRecord`.
    predictor : one of :data:`PREDICT_NAMES`.
    horizons : (H,) s, multiples of the record's dt.
    point : task point (x fwd, y port), m from the CG.
    quiet_limit : band of the quiescence indicator, m (|z| below it).
    quiet_window : the indicator's horizons go up to this, s (at least the first horizon).
    kalman_kwargs : vessel and sea keywords of :func:`kalman_record_predictor`.

    Returns
    -------
    dict: ``predictor``, ``source``, ``dt``, ``samples``, ``channels``, ``horizons_s``,
    ``rms_error_pct`` and ``persistence_rms_error_pct`` (channel -> list over horizons,
    None where nothing could be scored), ``scored_samples`` (list over horizons),
    ``point`` and ``moved_to_point``, ``quiescence`` (``limit_m``, ``window_s``, ``channel``,
    ``mean_probability``, ``observed_fraction``, ``brier_score``), and under ``"_arrays"``
    (not JSON): ``time`` (T,), ``mean``, ``std`` (T, H, k), ``probability``, ``observed`` (T,).
    """
    from ship_env.studies.forecasting import needed_warmup, record_predictor

    if predictor not in PREDICT_NAMES:
        raise ValueError(f"unknown predictor {predictor!r}; choose from {', '.join(PREDICT_NAMES)}")
    if not (np.isfinite(quiet_limit) and quiet_limit > 0):
        raise ValueError(f"quiet_limit must be a positive number of metres, got {quiet_limit!r}")
    dt = float(record.dt)
    horizons = np.asarray(horizons, dtype=float)
    if horizons.ndim != 1 or len(horizons) == 0:
        raise ValueError("horizons must be a non-empty list of seconds")
    steps = np.round(horizons / dt).astype(int)
    if np.any(np.abs(horizons / dt - steps) > 1e-6) or np.any(steps <= 0) or np.any(np.diff(steps) <= 0):
        raise ValueError(f"horizons must be positive, increasing multiples of the record's dt = {dt:g} s, "
                         f"got {horizons.tolist()}")
    fed, channels, moved = _fed(record, tuple(point))
    if predictor == "kalman":
        if not moved:
            raise ValueError(f"predictor kalman needs the channels {', '.join(SHIP_CHANNELS)}; the record has "
                             f"{', '.join(record.channels)}")
        model = kalman_record_predictor(dt, horizons, tuple(point), **kalman_kwargs)
        forecast = model.run(np.stack([record.column(c) for c in SHIP_CHANNELS], axis=-1))
        source = "KalmanAdapter: the vessel model's steady-state filter in the given sea"
    else:
        model = record_predictor(predictor, dt, channels, horizons, channels)
        needs = needed_warmup(model)
        if len(fed) * dt <= needs:
            raise ValueError(f"the record is {len(fed) * dt:g} s long; {predictor} needs more than {needs:g} s "
                             "before its first forecast")
        forecast = model.run(fed)
        source = type(model).__name__
    persistence = record_predictor("persistence", dt, channels, horizons, channels).run(fed)
    later = _future(fed, steps)                                                      # (T, H, k)
    err, base = later - forecast.mean, later - persistence.mean
    scored = np.isfinite(err) & np.isfinite(base)
    count = scored.sum(axis=0)                                                      # (H, k)
    rms_motion = np.sqrt(np.nanmean((fed - np.nanmean(fed, axis=0)) ** 2, axis=0))  # (k,)

    def pct(e: np.ndarray) -> np.ndarray:
        sq = np.where(scored, e, 0.0) ** 2
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(count > 0, 100.0 * np.sqrt(sq.sum(axis=0) / np.maximum(count, 1)) / rms_motion, np.nan)

    error, persistence_error = pct(err), pct(base)
    # Quiescence on z (or the first channel of a record not moved to the point).
    q = 0
    window = max(float(quiet_window), float(horizons[0]))
    use = horizons <= window + 1e-9
    probability, observed = quiescence(forecast.mean[:, use, q], forecast.std[:, use, q], later[:, use, q],
                                       float(quiet_limit))
    both = np.isfinite(probability) & np.isfinite(observed)
    payload = {
        "predictor": predictor, "source": source, "input": record.source, "dt": dt, "samples": int(len(fed)),
        "gap_fraction": round(float(record.gap_fraction), 4),
        "channels": list(channels), "moved_to_point": moved, "point": [float(v) for v in point],
        "horizons_s": [float(h) for h in horizons],
        "rms_error_pct": {c: _list(error[:, j]) for j, c in enumerate(channels)},
        "persistence_rms_error_pct": {c: _list(persistence_error[:, j]) for j, c in enumerate(channels)},
        "scored_samples": [int(v) for v in count.min(axis=1)],
        "quiescence": {
            "channel": channels[q], "limit_m": float(quiet_limit), "window_s": window,
            "horizons_s": [float(h) for h in horizons[use]],
            "mean_probability": _float(np.mean(probability[both])) if both.any() else None,
            "observed_fraction": _float(np.mean(observed[both])) if both.any() else None,
            "brier_score": _float(np.mean((probability[both] - observed[both]) ** 2)) if both.any() else None,
        },
        "_arrays": {"time": record.time, "mean": forecast.mean, "std": forecast.std, "probability": probability,
                    "observed": observed, "fed": fed},
    }
    return payload


def _float(v: float) -> float | None:
    return None if not np.isfinite(v) else round(float(v), 4)


def _list(a: np.ndarray) -> list[float | None]:
    return [None if not np.isfinite(v) else round(float(v), 2) for v in a]


def forecast_csv(payload: dict[str, Any]) -> str:
    """The forecasts as CSV text: ``time`` (s, issue time), then per channel and horizon
    ``{channel}_mean_{h}s`` and ``{channel}_std_{h}s``, then ``quiescence_probability`` and
    ``quiescent_observed``; empty cells where there is no forecast."""
    import csv
    import io

    a = payload["_arrays"]
    channels, horizons = payload["channels"], payload["horizons_s"]
    header = ["time"]
    for c in channels:
        for h in horizons:
            header += [f"{c}_mean_{h:g}s", f"{c}_std_{h:g}s"]
    header += ["quiescence_probability", "quiescent_observed"]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    cell = lambda v: "" if not np.isfinite(v) else f"{v:.6g}"  # noqa: E731
    for t in range(len(a["time"])):
        row = [f"{a['time'][t]:.6g}"]
        for j in range(len(channels)):
            for i in range(len(horizons)):
                row += [cell(a["mean"][t, i, j]), cell(a["std"][t, i, j])]
        row += [cell(a["probability"][t]), cell(a["observed"][t])]
        writer.writerow(row)
    return out.getvalue()


def markdown_table(payload: dict[str, Any]) -> str:
    """Error vs horizon: the predictor's and persistence's rms error % per channel."""
    channels = payload["channels"]
    q = payload["quiescence"]
    lines = [f"{payload['predictor']} on {payload['input'] or 'the record'} ({payload['samples']} samples at "
             f"{payload['dt']:g} s); rms error % of each channel's rms against the record's own later samples "
             "(persistence in brackets)", "",
             "| horizon (s) | " + " | ".join(channels) + " |", "|---:|" + "---:|" * len(channels)]
    for i, h in enumerate(payload["horizons_s"]):
        cells = []
        for c in channels:
            e, p = payload["rms_error_pct"][c][i], payload["persistence_rms_error_pct"][c][i]
            cells.append("-" if e is None else f"{e:.1f} ({p:.1f})")
        lines.append(f"| {h:g} | " + " | ".join(cells) + " |")
    if q["mean_probability"] is not None:
        lines += ["", f"Quiescence (|{q['channel']}| < {q['limit_m']:g} m at every horizon up to {q['window_s']:g} s): "
                      f"mean forecast probability {q['mean_probability']:.2f}, observed {q['observed_fraction']:.2f}, "
                      f"Brier score {q['brier_score']:.3f}"]
    return "\n".join(lines) + "\n"


def plot(payload: dict[str, Any]) -> Any:
    """Figure: error vs horizon (predictor and persistence) and the quiescence indicator over time."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    a = payload["_arrays"]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7))
    for j, c in enumerate(payload["channels"]):
        y = [np.nan if v is None else v for v in payload["rms_error_pct"][c]]
        yp = [np.nan if v is None else v for v in payload["persistence_rms_error_pct"][c]]
        line, = top.plot(payload["horizons_s"], y, marker="o", ms=3, label=f"{c}: {payload['predictor']}")
        top.plot(payload["horizons_s"], yp, ls=":", color=line.get_color(), label=f"{c}: persistence")
    top.set_xlabel("forecast horizon (s)")
    top.set_ylabel("rms error (% of rms)")
    top.grid(alpha=0.3)
    top.legend(fontsize=7, ncol=2)
    q = payload["quiescence"]
    t = a["time"] - a["time"][0]
    bottom.plot(t, a["fed"][:, 0], lw=0.6, color="0.4", label=f"{q['channel']} (recorded)")
    bottom.axhline(q["limit_m"], color="0.6", ls="--", lw=0.8)
    bottom.axhline(-q["limit_m"], color="0.6", ls="--", lw=0.8)
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel(f"{q['channel']} (m)" if payload["moved_to_point"] else q["channel"])
    twin = bottom.twinx()
    twin.plot(t, a["probability"], color="C2", lw=0.8, label="quiescence probability")
    twin.set_ylim(-0.02, 1.02)
    twin.set_ylabel(f"P(|{q['channel']}| < {q['limit_m']:g} for {q['window_s']:g} s)")
    fig.tight_layout()
    return fig
