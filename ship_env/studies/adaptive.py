"""The adaptive predictor's study: a filter bank that estimates the sea's modal frequency on line.

Constant seas off the nominal (-30 %, +30 % in modal frequency) and a sea whose modal
frequency drifts over an hour: the bank's estimate, its convergence time, and its 5 s
forecast error against the nominal and the matched designs (``ship-env sensitivity
--adaptive``). The bank itself is :mod:`ship_env.motion.bank`, shared with the envs.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np
import scipy.linalg

from predictors import KalmanPredictor
from ship_env.motion.bank import HORIZONS_S, FilterSetup, adaptive_predictor, make_setup, with_modal_frequency
from ship_env.sea import SeaState
from ship_env.vessels.catalog import build_model

ADAPTIVE_OFFSETS = (-0.3, 0.3)  # true modal frequency / nominal - 1 of the constant seas
DRIFT_RANGE = (-0.2, 0.2)  # the drifting sea's modal frequency goes from (1 - 0.2) to (1 + 0.2) nominal
DRIFT_DURATION_S = 3600.0
DRIFT_SEGMENT_S = 30.0  # piecewise-constant truth: 0.3 % steps in the modal frequency
ROLLING_S = 120.0  # s: window of the time-resolved error curves
SCORE_HORIZON_S = 5.0  # s: the horizon the adaptive study scores
CONVERGED_WITHIN = 0.10  # estimate within +-10 % of the truth counts as converged (sea-only penalty small there)
STUDY_OUTPUT_EVERY_S = 10.0


def simulate_sea(setup: FilterSetup, modal_frequencies: Sequence[float], segment_steps: int, n_records: int,
                 rng: np.random.Generator, sea: SeaState | None = None, speed: float | None = None,
                 heading: float | None = None) -> dict[str, np.ndarray]:
    """Records of a sea whose modal frequency is piecewise constant (one value per segment).

    Each segment is the model family's state-space truth for that modal frequency (every
    other sea parameter nominal), exactly discretized. At a segment boundary the state
    vector is handed over unchanged: the models share one structure (sea filter in scaled
    companion form, the same ship states), so for the 0.3 % steps of a slow drift the
    outputs stay continuous to well under 1 % of their rms, and the process is stationary
    within each segment. The first segment starts from its stationary distribution.
    Measurements get the sensor noise of ``setup`` (white + 12 rad/s vibration).

    Returns ``motions`` (N, T, k) true forecast outputs, ``measured`` (N, T, m) noisy
    measurements, ``true_std`` (T, k) each step's stationary rms of the motions and
    ``modal_frequency`` (T,) rad/s; T = len(modal_frequencies) * segment_steps.
    """
    sea = SeaState.papers() if sea is None else sea
    measurement = setup.measurement()
    measurement.reset(rng, n_records)
    T = len(modal_frequencies) * int(segment_steps)
    motions = np.empty((n_records, T, len(setup.motions)))
    measured = np.empty((n_records, T, len(setup.measured)))
    true_std = np.empty((T, len(setup.motions)))
    x = None
    for i, wm in enumerate(modal_frequencies):
        model = build_model(setup.group, with_modal_frequency(sea, wm), speed, heading).linear
        disc = model.discretize(setup.dt)
        L = disc.noise_factor
        if x is None:
            S = scipy.linalg.cholesky(model.stationary_covariance() + 1e-15 * np.eye(model.n_states), lower=True)
            x = rng.standard_normal((n_records, model.n_states)) @ S.T
        C_mot, C_meas = model.output_matrix(setup.motions), model.output_matrix(setup.measured)
        sl = slice(i * segment_steps, (i + 1) * segment_steps)
        true_std[sl] = model.output_std(setup.motions)
        for t in range(sl.start, sl.stop):
            motions[:, t] = x @ C_mot.T
            measured[:, t] = measurement.measure(x @ C_meas.T, rng)
            x = x @ disc.Ad.T + rng.standard_normal((n_records, L.shape[1])) @ L.T
    return {"motions": motions, "measured": measured, "true_std": true_std,
            "modal_frequency": np.repeat(np.asarray(modal_frequencies, float), segment_steps)}


def _rolling_error_pct(truth: np.ndarray, forecast: np.ndarray, lag: int, true_std: np.ndarray,
                       window: int) -> np.ndarray:
    """(T, k) trailing-window rms error of forecasts made at t for t + lag, % of the true rms at t + lag.

    Averaged over records; NaN until the window is full (and for the last ``lag`` steps).
    """
    N, T, k = truth.shape
    sq = np.full((T, k), np.nan)
    e = truth[:, lag:] - forecast[:, :T - lag]
    sq[:T - lag] = np.mean(e**2, axis=0) / true_std[lag:] ** 2
    c = np.nancumsum(np.nan_to_num(sq), axis=0)
    out = np.full((T, k), np.nan)
    out[window:] = (c[window:] - c[:-window]) / window
    out[T - lag:] = np.nan
    return 100.0 * np.sqrt(out)


def run_methods(setup: FilterSetup, adaptive, nominal: KalmanPredictor, matched: KalmanPredictor | None,
                 record: dict[str, np.ndarray]) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Forecasts at SCORE_HORIZON_S (N, T, k) per method, and modal-frequency estimates (N, T)."""
    y = record["measured"]
    N, T, _ = y.shape
    h = setup.horizons.index(SCORE_HORIZON_S)
    up = adaptive.with_weighting("upcrossing")
    mm = adaptive.with_weighting("mmae")
    kalmans = {"nominal": nominal} if matched is None else {"nominal": nominal, "matched": matched}
    forecasts = {name: np.empty((N, T, len(setup.motions))) for name in (*kalmans, "mmae", "upcrossing")}
    estimates = {name: np.empty((N, T)) for name in ("mmae", "upcrossing")}
    states = {name: p.initial_state(N) for name, p in kalmans.items()}
    xa = adaptive.initial_state(N)
    for t in range(T):
        for name, p in kalmans.items():
            states[name] = p.step(states[name], y[:, t])
            forecasts[name][:, t] = p.forecaster.mean(states[name])[:, h]
        xa = adaptive.step(xa, y[:, t])
        for name, p in (("mmae", mm), ("upcrossing", up)):
            forecasts[name][:, t] = p.forecast(xa)[0][:, h]
            estimates[name][:, t] = p.modal_frequency(xa)
    return forecasts, estimates


def _converged_time(t: np.ndarray, estimate: np.ndarray, truth: np.ndarray, tol: float) -> float | None:
    """First time (s) after which the median-over-records estimate stays within tol of the truth."""
    median = np.nanmedian(estimate, axis=0)
    bad = ~(np.abs(median / truth - 1.0) <= tol)
    if bad[-1]:
        return None
    last_bad = np.flatnonzero(bad)
    return float(t[last_bad[-1] + 1]) if last_bad.size else float(t[0])


def _summarise(setup: FilterSetup, record: dict, forecasts: dict, estimates: dict, window: int, every: int,
               settle_s: float | None = None) -> dict:
    lag = int(round(SCORE_HORIZON_S / setup.dt))
    t = np.arange(record["measured"].shape[1]) * setup.dt
    truth_w = record["modal_frequency"]
    curves = {name: _rolling_error_pct(record["motions"], f, lag, record["true_std"], window)
              for name, f in forecasts.items()}
    out = {"time_s": [float(v) for v in t[::every]],
           "true_modal_frequency": [float(v) for v in truth_w[::every]],
           "estimate_median": {}, "estimate_p10": {}, "estimate_p90": {},
           "rolling_error_pct": {name: {m: [None if not np.isfinite(v) else float(v) for v in c[::every, i]]
                                        for i, m in enumerate(setup.motions)} for name, c in curves.items()},
           "summary": {}}
    for name, est in estimates.items():
        out["estimate_median"][name] = [float(v) for v in np.nanmedian(est, axis=0)[::every]]
        out["estimate_p10"][name] = [float(v) for v in np.nanpercentile(est, 10, axis=0)[::every]]
        out["estimate_p90"][name] = [float(v) for v in np.nanpercentile(est, 90, axis=0)[::every]]
        settled = slice(int(len(t) // 2), None) if settle_s is None else slice(int(settle_s / setup.dt), None)
        rel = est[:, settled] / truth_w[settled] - 1.0
        out["summary"][name] = {
            "converged_s": _converged_time(t, est, truth_w, CONVERGED_WITHIN),
            "bias_pct": float(100 * np.nanmean(rel)),
            "scatter_pct": float(100 * np.nanstd(rel)),
        }
    # Whole-record-half errors (exact averages, not rolling): the second half of the record.
    half = slice(len(t) // 2, len(t) - lag)
    for name, f in forecasts.items():
        e = (record["motions"][:, half.start + lag:half.stop + lag] - f[:, half]) / record["true_std"][None, half.start + lag:half.stop + lag]
        out["summary"].setdefault(name, {})["second_half_error_pct"] = {
            m: float(100 * np.sqrt(np.mean(e[..., i] ** 2))) for i, m in enumerate(setup.motions)}
    return out


def _step_cost_us(adaptive, nominal: KalmanPredictor, m: int, n_envs: int = 64, repeats: int = 200) -> dict:
    """Wall time per environment-step (filter step + forecast), microseconds, batch of n_envs."""
    import time

    rng = np.random.default_rng(0)
    y = rng.standard_normal((n_envs, m))
    cost = {}
    for name, p in (("kalman", nominal), ("adaptive", adaptive)):
        x = p.initial_state(n_envs)
        start = time.perf_counter()
        for _ in range(repeats):
            x = p.step(x, y)
            p.forecast(x)
        cost[name] = 1e6 * (time.perf_counter() - start) / (repeats * n_envs)
    est = adaptive.upcrossing
    s = est.initial_state(n_envs)
    start = time.perf_counter()
    for _ in range(repeats):
        s = est.step(s, y[:, 0])
    cost["upcrossing_estimator_only"] = 1e6 * (time.perf_counter() - start) / (repeats * n_envs)
    return cost


def adaptive_study(group: str = "heave-pitch", sea: SeaState | None = None, speed: float | None = None,
                   heading: float | None = None, measured: Sequence[str] | None = None, noise: float = 1.0,
                   duration_s: float = 1200.0, n_records: int = 8, seed: int = 0,
                   offsets: Sequence[float] = ADAPTIVE_OFFSETS, drift: tuple[float, float] | None = DRIFT_RANGE,
                   drift_duration_s: float = DRIFT_DURATION_S, progress: Callable[[int], object] | None = None) -> dict:
    """On-line modal-frequency estimation and the adaptive predictor on constant-offset and drifting seas.

    For each offset a sea whose modal frequency is (1 + offset) times the nominal, held for
    ``duration_s``; then (``drift``) a sea drifting linearly from (1 + drift[0]) to
    (1 + drift[1]) times nominal over ``drift_duration_s`` (piecewise constant,
    ``DRIFT_SEGMENT_S`` segments, see :func:`simulate_sea`). Methods on the same records:
    the nominal filter, the matched filter (constant seas), the MMAE bank and the bank
    weighted by the up-crossing estimate. All draws from ``default_rng(seed)``.
    """
    setup = make_setup(group, measured, noise, HORIZONS_S)
    sea = SeaState.papers() if sea is None else sea
    if not (np.isfinite(duration_s) and duration_s >= 4 * ROLLING_S):
        raise ValueError(f"duration_s must be >= {4 * ROLLING_S} s, got {duration_s!r}")
    if not (isinstance(n_records, (int, np.integer)) and n_records >= 1):
        raise ValueError(f"n_records must be a positive integer, got {n_records!r}")
    rng = np.random.default_rng(seed)
    adaptive = adaptive_predictor(group, sea, speed, heading, setup.measured, noise, HORIZONS_S)
    nominal = setup.predictor(build_model(group, sea, speed, heading).linear)
    window, every = int(ROLLING_S / setup.dt), int(STUDY_OUTPUT_EVERY_S / setup.dt)
    channel = setup.measured[adaptive.upcrossing_channel]
    cal_grid = np.exp(adaptive.upcrossing._log_wm)
    payload = {
        "group": group, "measure": ",".join(setup.measured), "horizon_s": SCORE_HORIZON_S,
        "nominal_modal_frequency": sea.modal_frequency,
        "bank_modal_frequencies": [float(v) for v in adaptive.grid],
        "upcrossing": {"channel": channel, "window_s": adaptive.upcrossing.window_s,
                       "lowpass_frequency": adaptive.upcrossing.lowpass_frequency,
                       "calibration_modal_frequency": [float(v) for v in cal_grid],
                       "calibration_period_s": [float(v) for v in adaptive.upcrossing._tz],
                       "wave_spectrum_tz_s": [float(0.710 * 2 * math.pi / w) for w in cal_grid]},
        "mmae": {"hop_probability": adaptive.hop_probability, "likelihood_scale": adaptive.likelihood_scale},
        "records": int(n_records), "duration_s": float(duration_s), "seed": int(seed),
        "constant": [], "drift": None,
    }
    for offset in offsets:
        wm = sea.modal_frequency * (1.0 + float(offset))
        steps = int(round(duration_s / setup.dt))
        record = simulate_sea(setup, [wm], steps, n_records, rng, sea, speed, heading)
        matched = setup.predictor(build_model(group, with_modal_frequency(sea, wm), speed, heading).linear)
        forecasts, estimates = run_methods(setup, adaptive, nominal, matched, record)
        summary = _summarise(setup, record, forecasts, estimates, window, every)
        summary["offset"] = float(offset)
        payload["constant"].append(summary)
        if progress is not None:
            progress(1)
    if drift is not None:
        n_seg = int(round(drift_duration_s / DRIFT_SEGMENT_S))
        wms = sea.modal_frequency * (1.0 + np.linspace(drift[0], drift[1], n_seg))
        record = simulate_sea(setup, wms, int(round(DRIFT_SEGMENT_S / setup.dt)), n_records, rng, sea, speed, heading)
        forecasts, estimates = run_methods(setup, adaptive, nominal, None, record)
        summary = _summarise(setup, record, forecasts, estimates, window, every, settle_s=600.0)
        summary["range"] = [float(v) for v in drift]
        payload["drift"] = summary
        if progress is not None:
            progress(1)
    payload["cost_us_per_env_step"] = _step_cost_us(adaptive, nominal, len(setup.measured))
    return payload


def adaptive_markdown(payload: dict) -> str:
    """Summary tables of :func:`adaptive_study`."""
    up = payload["upcrossing"]
    lines = [f"### Adaptive predictor, {payload['group']}, measure: {payload['measure']}", "",
             f"Bank of {len(payload['bank_modal_frequencies'])} designs, "
             f"{payload['bank_modal_frequencies'][0]:.3f}-{payload['bank_modal_frequencies'][-1]:.3f} rad/s; "
             f"up-crossings of low-passed {up['channel']} ({up['lowpass_frequency']:g} rad/s) over "
             f"{up['window_s']:g} s; {payload['records']} records; errors at {payload['horizon_s']:g} s, "
             "% of the true rms motion.", "",
             "| sea | method | estimate within 10 % after (s) | bias (%) | scatter (%) | "
             + " | ".join(f"{m} error (%)" for m in next(iter(payload["constant"]))["summary"]["nominal"]
                          ["second_half_error_pct"]) + " |",
             "|---|---|---:|---:|---:|" + "---:|" * len(next(iter(payload["constant"]))["summary"]["nominal"]
                                                     ["second_half_error_pct"])]
    blocks = [(f"constant {100 * c['offset']:+.0f} %", c) for c in payload["constant"]]
    if payload.get("drift"):
        d = payload["drift"]
        blocks.append((f"drift {100 * d['range'][0]:+.0f} to {100 * d['range'][1]:+.0f} % in "
                       f"{d['time_s'][-1] + STUDY_OUTPUT_EVERY_S:.0f} s", d))
    for label, block in blocks:
        for name, row in block["summary"].items():
            conv = row.get("converged_s")
            cells = [label, name,
                     "-" if "bias_pct" not in row else ("never" if conv is None else f"{conv:.0f}"),
                     f"{row['bias_pct']:+.1f}" if "bias_pct" in row else "-",
                     f"{row['scatter_pct']:.1f}" if "scatter_pct" in row else "-"]
            cells += [f"{v:.1f}" for v in row["second_half_error_pct"].values()]
            lines.append("| " + " | ".join(cells) + " |")
    cost = payload["cost_us_per_env_step"]
    lines += ["", "Errors and bias over the second half of each record (drift: bias after 600 s). Cost per "
              f"environment-step (filter step + forecast, batch 64): Kalman {cost['kalman']:.2f} us, adaptive bank "
              f"{cost['adaptive']:.2f} us, up-crossing estimator alone {cost['upcrossing_estimator_only']:.2f} us.",
              "", "Up-crossing calibration (response in encounter frequency vs the wave spectrum's 0.710 Tp):", "",
              "| modal frequency (rad/s) | Tz of low-passed " + up["channel"] + " (s) | wave Tz = 0.710 Tp (s) |",
              "|---:|---:|---:|"]
    for w, tz, tw in zip(up["calibration_modal_frequency"], up["calibration_period_s"], up["wave_spectrum_tz_s"]):
        lines.append(f"| {w:.3f} | {tz:.2f} | {tw:.2f} |")
    return "\n".join(lines) + "\n"


def adaptive_plots(payload: dict) -> dict:
    """{name: Figure}: estimate vs truth and rolling error per sea (constant offsets and drift)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    blocks = [(f"constant_{100 * c['offset']:+.0f}".replace("+", "plus").replace("-", "minus"), c)
              for c in payload["constant"]]
    if payload.get("drift"):
        blocks.append(("drift", payload["drift"]))
    figures = {}
    for name, block in blocks:
        figure = Figure(figsize=(7.2, 5.6))
        top, bottom = figure.subplots(2, 1, sharex=True)
        t = np.array(block["time_s"])
        top.plot(t, block["true_modal_frequency"], "k-", lw=1.5, label="truth")
        for j, method in enumerate(block["estimate_median"]):
            top.plot(t, block["estimate_median"][method], color=f"C{j}", label=f"{method} (median)")
            top.fill_between(t, block["estimate_p10"][method], block["estimate_p90"][method], color=f"C{j}",
                             alpha=0.2, lw=0)
        top.axhline(payload["nominal_modal_frequency"], color="0.6", ls="--", lw=0.8, label="nominal design")
        top.set_ylabel("modal frequency (rad/s)")
        top.legend(fontsize=7, loc="best")
        top.grid(True, lw=0.4, alpha=0.6)
        motion = next(iter(block["rolling_error_pct"]["nominal"]))
        for j, method in enumerate(block["rolling_error_pct"]):
            values = np.array([np.nan if v is None else v for v in block["rolling_error_pct"][method][motion]])
            bottom.plot(t, values, color=f"C{j + 2}", label=method)
        bottom.set_ylabel(f"{motion} error at {payload['horizon_s']:g} s\n(% of true rms, {ROLLING_S:g} s window)",
                          fontsize=8)
        bottom.set_xlabel("time (s)")
        bottom.set_ylim(0, 200)
        bottom.legend(fontsize=7, loc="upper right")
        bottom.grid(True, lw=0.4, alpha=0.6)
        figure.suptitle(f"{payload['group']}: on-line modal frequency, {name.replace('_', ' ')} "
                        f"(10-90 % band over {payload['records']} records)", fontsize=9)
        figure.tight_layout()
        figures[name] = figure
    return figures
