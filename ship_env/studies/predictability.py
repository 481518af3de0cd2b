"""The papers' predictability study: rms forecast error (% of rms motion) against prediction time.

Two cases, as in Triantafyllou & Bodson (1982):

* perfect knowledge of the state (their Figs. 2-3): the error covariance of the
  optimal predictor starting from the exact state is
  ``P(T) = int_0^T e^{As} B B' e^{A's} ds``;
* a few noisy measurements (their Figs. 4-6): a steady-state Kalman filter
  estimates the state from the measured channels, and the forecast starts from
  the estimate, ``P(T) = e^{AT} P_post e^{A'T} + int_0^T ...``.

Each case is computed twice: from the error covariance (theory) and by Monte
Carlo over simulated records (state-space truth, or spectral truth with many
wave components through the exact response). The two agree when the model is
right; with spectral truth the gap measures what the rational approximation
costs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from predictors import Forecaster, KalmanPredictor, theoretical_error_pct
from ship_env.sea import SeaState, encounter_frequency_band, encounter_spectrum, report_fit
from ship_env.simulate import MeasurementModel, SpectralTruth, StateSpaceTruth
from ship_env.vessels.catalog import DT, GROUPS, PAPERS_VESSEL, build_model

#: Horizons, s, of the printed error curves: 0 to 10 s every 0.5 s (the papers' Figs. 2-6 axis).
CURVE_HORIZONS_S = tuple(np.round(np.arange(0.0, 10.0 + 1e-9, 0.5), 10))
FULL_STATE = "full-state"
FILTER_TRANSIENT_S = 60.0  # s skipped before scoring (the paper starts predicting at t = 40 s)
# Noise scale of the papers' "large noise" case (OTC 4388 Figs. 4-6), relative to
# MeasurementModel's default sensor levels (the 1981 paper's hull vibration, 0.15 m
# amplitude near 12 rad/s, plus small white noise). The paper does not state its
# level, only its effect: heave predictable about 2 s with heave and pitch measured.
# So the level was chosen by sweeping the scale (`ship-env predictability --measure
# heave,pitch --noise-sweep ...`) and taking the first round value where our heave
# horizon (error passes 50 %) drops to about 2 s: 7 (heave noise std 0.82 m, about the
# rms heave itself). Roll is then still predictable about 11 s, as the paper finds.
LARGE_NOISE = 7.0


@dataclass
class PredictabilityResult:
    """Error curves of one study, aligned with ``horizons_s``."""

    group: str
    measured: tuple[str, ...] | None  # None: perfect knowledge of the state
    horizons_s: list[float]
    theory_pct: dict[str, list[float]]
    monte_carlo_pct: dict[str, list[float]]
    model: dict = field(default_factory=dict)
    # The theory on a fine grid (every dt), for plotting: the curves have steps and kinks
    # (narrow-band motions lose predictability in half-period jumps) that 0.5 s misses.
    theory_curve: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {
            "group": self.group,
            "measure": FULL_STATE if self.measured is None else ",".join(self.measured),
            "horizons_s": self.horizons_s,
            "theory_pct": self.theory_pct,
            "monte_carlo_pct": self.monte_carlo_pct,
            "model": self.model,
            "theory_curve": self.theory_curve,
        }


def whitened(measurement: MeasurementModel, dt: float) -> MeasurementModel:
    """The same channels with white noise of the same per-sample variance and no vibration.

    The filter treats the 12 rad/s hull vibration as white (as the papers did). It is not:
    its power sits far above the wave band, where the filter's low-pass character rejects it
    better than white noise of the same variance, so with vibration the real error at short
    horizons is *below* the Riccati (white-noise) error. This variant, whose noise is what
    the filter assumes, isolates that effect and makes theory and Monte Carlo comparable.
    """
    std = np.sqrt(np.diag(measurement.noise_covariance(dt)))
    return MeasurementModel(channels=measurement.channels, white_std=list(std), vibration_amplitude=0.0, dt=dt)


def sea_filter_report(vessel) -> dict:
    """How well the vessel's shaping filter matches the encounter spectrum it stands for.

    Returns ``{"hs_target", "hs_fit", "peak_frequency_target", "peak_frequency_fit",
    "hs_error", "peak_error", "spectrum_error"}`` (m, rad/s, relative errors).
    """
    low, high = encounter_frequency_band(vessel.sea, vessel.speed, vessel.heading)
    omega_e = np.linspace(low, high, 4000)
    target = encounter_spectrum(omega_e, vessel.sea, vessel.speed, vessel.heading)
    report = report_fit(vessel.sea_filter, omega_e, target, target_m0=vessel.sea.m0)
    return {name: float(getattr(report, name)) for name in (
        "hs_target", "hs_fit", "peak_frequency_target", "peak_frequency_fit", "hs_error", "peak_error",
        "spectrum_error")}


def monte_carlo_steps(duration_s: float, dt: float, horizons: Sequence[float], filtered: bool) -> int:
    """Number of simulated steps of one Monte Carlo run (transient + scored record + longest horizon)."""
    skip = int(round(FILTER_TRANSIENT_S / dt)) if filtered else 0
    return skip + int(round(duration_s / dt)) + int(round(max(horizons) / dt)) + 1


def predictability(
    group: str = "heave-pitch",
    sea: SeaState | None = None,
    speed: float | None = None,
    heading: float | None = None,
    measured: Sequence[str] | None = None,
    noise: float = 1.0,
    horizons: Sequence[float] = CURVE_HORIZONS_S,
    dt: float = DT,
    spectral_truth: bool = False,
    white_noise: bool = False,
    n_records: int = 64,
    duration_s: float = 600.0,
    seed: int = 0,
    progress=None,
    vessel: str = PAPERS_VESSEL,
) -> PredictabilityResult:
    """Theory and Monte Carlo error curves for one group and sea.

    Parameters
    ----------
    group
        "heave-pitch", "sway-roll-yaw", "semisub" or "relative" (see GROUPS).
    sea
        the sea (default sea state 5: Hs 3.048 m, modal frequency 0.72 rad/s).
    speed, heading
        m/s and deg (defaults: the papers' case for the group).
    measured
        channels measured by the filter; None for perfect state knowledge.
    noise
        measurement-noise scale (1 = MeasurementModel's default levels).
    horizons
        prediction times, s (multiples of dt).
    dt
        sampling step, s.
    spectral_truth
        Monte Carlo truth from wave components through the exact response.
    white_noise
        replace the narrow-band hull vibration by white noise of the same
        variance (what the filter assumes, so theory and Monte Carlo then agree).
    n_records, duration_s
        Monte Carlo size (records x seconds each).
    seed
        seeds the Monte Carlo's numpy Generator.
    progress
        optional callable(int) advanced by the number of simulated steps.
    vessel
        "dd963-papers" (the papers' model, default) or a data vessel ("dd963", "s175",
        a file; groups heave-pitch and sway-roll-yaw): see ship_env.vessels.presets.
    """
    sea = SeaState.papers() if sea is None else sea
    vessel_name = vessel
    vessel = build_model(group, sea, speed, heading, vessel=vessel_name)
    motions = GROUPS[group]
    if noise < 0 or not np.isfinite(noise):
        raise ValueError(f"noise must be a finite number >= 0, got {noise!r}")
    horizons = np.asarray(horizons, dtype=float)
    steps = np.rint(horizons / dt).astype(int)
    if np.any(np.abs(steps * dt - horizons) > 1e-9) or np.any(horizons < 0):
        raise ValueError(f"horizons must be non-negative multiples of dt={dt} s, got {horizons.tolist()}")

    model = vessel.linear
    BBt = model.B @ model.B.T
    C_out = model.output_matrix(motions)

    if measured is None:
        # Perfect state knowledge (Figs. 2-3): the forecast starts from the exact state.
        P_est = None
        if spectral_truth:
            # Spectral truth has no "true state" to start from: the closest thing is a
            # filter that measures every output of the model with the default noise.
            measurement = MeasurementModel(channels=model.output_names, dt=dt).scaled(noise)
        else:
            measurement = None
    else:
        measured = tuple(measured)
        unknown = [name for name in measured if name not in model.output_names]
        if unknown:
            raise ValueError(
                f"measure: {unknown} are not outputs of the {group} model; choose from {list(model.output_names)}"
            )
        measurement = MeasurementModel(channels=measured, dt=dt).scaled(noise)
    if measurement is not None and white_noise:
        measurement = whitened(measurement, dt)

    if measurement is None:
        forecaster = Forecaster(model.A, BBt, C_out, horizons, np.zeros_like(model.A))
        kalman = None
    else:
        H = model.output_matrix(measurement.channels)
        # startup=True: exact time-varying gains after the cold start, so the scored record
        # after the skipped transient is steady-state (the filter's slowest mode can take a minute).
        kalman = KalmanPredictor(model.A, BBt, H, measurement.noise_covariance(dt), dt, C_out, horizons,
                                 startup=True)
        forecaster = kalman.forecaster
        if measured is not None:
            P_est = kalman.filter.P_post
    fine = np.round(np.arange(0.0, horizons.max() + dt / 2, dt), 10)
    theory = theoretical_error_pct(model.A, BBt, C_out, horizons, P_est=P_est)
    theory_fine = theoretical_error_pct(model.A, BBt, C_out, fine, P_est=P_est)

    rng = np.random.default_rng(seed)
    truth = SpectralTruth(vessel, dt, n_records) if spectral_truth else StateSpaceTruth(model, dt, n_records)
    truth.reset(rng)
    if measurement is not None:
        measurement.reset(rng, n_records)
    # Skip the filter's transient before scoring (the paper starts predicting at t = 40 s).
    skip = int(round(FILTER_TRANSIENT_S / dt)) if kalman is not None else 0
    errors = ErrorAccumulator(steps, n_records, len(motions))
    x_hat = np.zeros((n_records, model.n_states))
    for k in range(monte_carlo_steps(duration_s, dt, horizons, filtered=kalman is not None)):
        if k:
            truth.step(rng)
        now = truth.outputs(motions)
        if kalman is None:
            x_hat = truth.state
        else:
            y = measurement.measure(truth.outputs(measurement.channels), rng)
            x_hat = kalman.step(x_hat, y, steps_since_reset=k)
        errors.add(k, now, forecaster.mean(x_hat), score=k >= skip)
        if progress is not None:
            progress(1)
    monte = errors.error_pct()

    return PredictabilityResult(
        group=group,
        measured=None if measured is None else tuple(measured),
        horizons_s=[float(h) for h in horizons],
        theory_pct={name: [float(v) for v in theory[:, i]] for i, name in enumerate(motions)},
        monte_carlo_pct={name: [float(v) for v in monte[:, i]] for i, name in enumerate(motions)},
        theory_curve={
            "horizons_s": [float(h) for h in fine],
            "pct": {name: [float(v) for v in theory_fine[:, i]] for i, name in enumerate(motions)},
        },
        model={
            "vessel": vessel_name,
            "states": model.n_states,
            "dt": dt,
            "hs": sea.hs,
            "peak_period": sea.peak_period,
            "modal_frequency": sea.modal_frequency,
            "heading": vessel.heading,
            "speed": vessel.speed,
            "noise": noise if measured is not None else None,
            "truth": "spectral" if spectral_truth else "state-space",
            "measurement_noise": None if measurement is None else ("white" if white_noise else "white+vibration"),
            "sea_filter_fit": sea_filter_report(vessel),
            "monte_carlo_records": n_records,
            "monte_carlo_duration_s": duration_s,
        },
    )


class ErrorAccumulator:
    """Streaming rms forecast error per horizon, so long records need no (T, H) arrays.

    A forecast made at step k for horizon h is kept in a ring buffer until step
    k + steps[h], when the truth it predicted arrives.
    """

    def __init__(self, steps: np.ndarray, n_records: int, n_outputs: int) -> None:
        self.steps = steps
        self.length = int(steps.max()) + 1
        self.ring = np.zeros((self.length, n_records, len(steps), n_outputs))
        self.scored = np.zeros(self.length, dtype=bool)
        self.squared_error = np.zeros((len(steps), n_outputs))
        self.count = np.zeros(len(steps))
        self.truth_sum = np.zeros(n_outputs)
        self.truth_square = np.zeros(n_outputs)
        self.truth_count = 0

    def add(self, k: int, truth_now: np.ndarray, forecast_now: np.ndarray, score: bool) -> None:
        """truth_now (N, k) at step k; forecast_now (N, H, k) made at step k."""
        self.ring[k % self.length] = forecast_now
        self.scored[k % self.length] = score
        for h, lag in enumerate(self.steps):
            made = k - lag
            if made < 0 or not self.scored[made % self.length]:
                continue
            diff = truth_now - self.ring[made % self.length][:, h]
            self.squared_error[h] += np.einsum("nk,nk->k", diff, diff)
            self.count[h] += truth_now.shape[0]
        if score:
            self.truth_sum += truth_now.sum(axis=0)
            self.truth_square += np.einsum("nk,nk->k", truth_now, truth_now)
            self.truth_count += truth_now.shape[0]

    def error_pct(self) -> np.ndarray:
        """(H, k) rms error as % of the truth's rms about its mean."""
        mean = self.truth_sum / self.truth_count
        variance = self.truth_square / self.truth_count - mean**2
        return 100.0 * np.sqrt(self.squared_error / self.count[:, None] / variance[None, :])


def noise_sweep(
    group: str,
    sea: SeaState,
    speed: float | None,
    heading: float | None,
    measured: Sequence[str],
    noises: Sequence[float],
    horizons: Sequence[float],
    dt: float = DT,
    threshold_pct: float = 50.0,
    vessel: str = PAPERS_VESSEL,
) -> list[dict]:
    """Predictable horizon (s) of each motion against the noise scale, from the error covariance.

    Returns rows ``{"noise": scale, "heave_noise_std_m": ..., "horizon_s": {motion: seconds}}``.
    """
    from predictors import predictable_horizon

    model = build_model(group, sea, speed, heading, vessel=vessel).linear
    motions = GROUPS[group]
    BBt = model.B @ model.B.T
    C_out = model.output_matrix(motions)
    H = model.output_matrix(measured)
    rows = []
    for scale in noises:
        measurement = MeasurementModel(channels=tuple(measured), dt=dt).scaled(scale)
        R = measurement.noise_covariance(dt)
        kalman = KalmanPredictor(model.A, BBt, H, R, dt, C_out, horizons)
        curve = theoretical_error_pct(model.A, BBt, C_out, horizons, P_est=kalman.filter.P_post)
        rows.append({
            "noise": float(scale),
            "noise_std": {name: float(np.sqrt(R[i, i])) for i, name in enumerate(measured)},
            "horizon_s": {
                name: float(predictable_horizon(horizons, curve[:, i], threshold_pct))
                for i, name in enumerate(motions)
            },
        })
    return rows


def markdown_table(payload: dict, every: float = 1.0) -> str:
    """The curves as a Markdown table (theory / Monte Carlo per motion), one row per `every` seconds."""
    horizons = payload["horizons_s"]
    motions = list(payload["theory_pct"])
    lines = [
        f"### {payload['group']}, measure: {payload['measure']}, truth: {payload['model']['truth']}",
        "",
        f"Sea: Hs {payload['model']['hs']:.2f} m, peak period {payload['model']['peak_period']:.2f} s, "
        f"heading {payload['model']['heading']:.0f} deg, speed {payload['model']['speed']:.2f} m/s; "
        f"{payload['model']['states']} states, dt {payload['model']['dt']} s. "
        "rms error as % of rms motion, theory / Monte Carlo.",
        "",
        _fit_line(payload["model"].get("sea_filter_fit")),
        "",
        "| T (s) | " + " | ".join(motions) + " |",
        "|---:|" + "---:|" * len(motions),
    ]
    for i, horizon in enumerate(horizons):
        if abs(horizon / every - round(horizon / every)) > 1e-9:
            continue
        cells = [f"{payload['theory_pct'][m][i]:.1f} / {payload['monte_carlo_pct'][m][i]:.1f}" for m in motions]
        lines.append(f"| {horizon:g} | " + " | ".join(cells) + " |")
    if "noise_sweep" in payload:
        lines += ["", "Predictable horizon (error passes 50 %), s, against the noise scale:", "",
                  "| noise scale | " + " | ".join(f"{c} noise std" for c in payload["noise_sweep"][0]["noise_std"])
                  + " | " + " | ".join(motions) + " |",
                  "|---:|" + "---:|" * (len(payload["noise_sweep"][0]["noise_std"]) + len(motions))]
        for row in payload["noise_sweep"]:
            stds = " | ".join(f"{v:.3g}" for v in row["noise_std"].values())
            hor = " | ".join(f"{row['horizon_s'][m]:.1f}" for m in motions)
            lines.append(f"| {row['noise']:g} | {stds} | {hor} |")
    return "\n".join(lines) + "\n"


def _fit_line(fit: dict | None) -> str:
    if not fit:
        return ""
    return (f"Sea filter against the encounter spectrum: Hs {fit['hs_fit']:.3f} m (target {fit['hs_target']:.3f}, "
            f"{100 * fit['hs_error']:+.2f} %), peak {fit['peak_frequency_fit']:.3f} rad/s "
            f"(target {fit['peak_frequency_target']:.3f}, {100 * fit['peak_error']:+.2f} %).")


def plot(payload: dict):
    """The papers' style: rms error (% of rms motion) against prediction time, one line per motion."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6.4, 4.2))
    axes = figure.subplots()
    horizons = payload["horizons_s"]
    for index, motion in enumerate(payload["theory_pct"]):
        color = f"C{index}"
        curve = payload.get("theory_curve") or {"horizons_s": horizons, "pct": payload["theory_pct"]}
        axes.plot(curve["horizons_s"], curve["pct"][motion], color=color, label=f"{motion} (theory)")
        axes.plot(horizons, payload["monte_carlo_pct"][motion], "o", color=color, markersize=3.5,
                  label=f"{motion} (Monte Carlo)")
    axes.axhline(100.0, color="0.6", linewidth=0.8, linestyle="--")
    axes.set_xlabel("prediction time T (s)")
    axes.set_ylabel("rms prediction error (% of rms motion)")
    axes.set_xlim(0, max(horizons))
    axes.set_ylim(0, 125)
    model = payload["model"]
    axes.set_title(
        f"{payload['group']}, {payload['measure']}: Hs {model['hs']:.2f} m, "
        f"Tp {model['peak_period']:.2f} s, {model['heading']:.0f} deg, {model['speed']:.1f} m/s",
        fontsize=9,
    )
    axes.grid(True, linewidth=0.4, alpha=0.6)
    axes.legend(fontsize=8, loc="lower right")
    figure.tight_layout()
    return figure
