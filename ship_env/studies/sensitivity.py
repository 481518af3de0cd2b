"""Sensitivity of the Kalman predictor to errors in the sea it was designed for (OTC 4388).

A filter is designed for a nominal sea (sea state 5, the papers' case for the
group) and run on true seas that differ from it in one parameter at a time:

* ``modal_frequency``: the true modal frequency is (1 + mismatch) times the nominal;
* ``hs``: the true significant wave height is (1 + mismatch) times the nominal;
* ``heading``: the true heading is the nominal plus ``mismatch`` degrees;
* ``spectrum``: the true sea is double-peaked (swell plus the nominal wind sea); the
  filter is designed either with a single six-state peak fitted to the whole sea
  (``single-peak-design``, the papers' case) or with both peaks
  (``double-peak-design``, which is then the matched design).

The main number is exact: :func:`predictors.mismatched_error_pct` solves the joint
stationary covariance of the true state and the mismatched filter's estimate, so
no Monte Carlo noise hides small effects. Every error is a percentage of the
*true* sea's rms motion (a filter designed for Hs = 3 m that sees Hs = 6 m is
judged against 6 m seas). Each row also carries the matched design's error on the
same true sea, so the *penalty* of the mismatch is the difference, and a
"sea-only" error: the truth keeps the design's ship model and only its sea filter
(spectrum in the encounter frame) is the true sea's. The vessel layer evaluates
added mass, damping and the pitch all-pass at the sea's dominant frequency, so a
true sea with another modal frequency is also a different *rational ship*; the
sea-only number isolates the spectrum, which is what the papers varied.

The second half of the module builds what :mod:`predictors.modal` and
:mod:`predictors.adaptive` need as plain arrays: the calibration between the
zero up-crossing period of a measured motion and the modal frequency, and a grid
of filter designs over modal frequencies.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np

from ship_env.motion.bank import HORIZONS_S, FilterSetup, make_setup
from ship_env.sea import SeaState
from ship_env.simulate import SpectralTruth, StateSpaceTruth
from ship_env.statespace import LinearModel
from ship_env.studies.predictability import ErrorAccumulator
from ship_env.vessels.catalog import DT, PAPERS_VESSEL, build_model, group_vessel
MODAL_MISMATCH = (-0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4)
HS_MISMATCH = (-0.5, -0.25, 0.0, 0.25, 0.5, 1.0)
HEADING_MISMATCH_DEG = (-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0)
# A long, steep swell under the wind sea (JONSWAP, gamma 3.3): 14 s is a typical North
# Atlantic swell period, far enough from the 8.7 s wind sea to form a second peak.
SWELL_HS = 2.0  # m
SWELL_PEAK_PERIOD = 14.0  # s
SPECTRUM_LABELS = ("single-peak-design", "double-peak-design")
PARAMETERS = ("modal_frequency", "hs", "heading", "spectrum")
# A true sea whose rms motion is below this fraction of the nominal's has (almost) no such
# motion -- e.g. sway in head seas -- and a percentage of it means nothing.
_NEGLIGIBLE_MOTION = 1e-3
# Monte Carlo: the mismatched filter starts from the design's start-up gains, which are not
# the right ones for another sea; skip several of its slowest time constants.
MISMATCH_TRANSIENT_S = 300.0


# ------------------------------------------------------------- the study
@dataclass
class SensitivityResult:
    """Rows of the study; ``to_json`` gives the documented payload."""

    group: str
    measured: tuple[str, ...]
    horizons_s: list[float]
    cases: list[dict]
    model: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return {
            "group": self.group,
            "measure": ",".join(self.measured),
            "horizons_s": self.horizons_s,
            "cases": self.cases,
            "model": self.model,
            "notes": self.notes,
        }


def _check_mismatch(name: str, values: Sequence[float], low: float) -> tuple[float, ...]:
    out = tuple(float(v) for v in values)
    if not out or not all(np.isfinite(v) and v > low for v in out):
        raise ValueError(f"{name} must be a non-empty list of finite numbers > {low}, got {list(values)}")
    return out


def _true_sea(sea: SeaState, parameter: str, mismatch: float) -> SeaState:
    """The nominal sea with one parameter off; ValueError names the mismatch if the sea is invalid."""
    try:
        if parameter == "modal_frequency":
            return replace(sea, peak_period=sea.peak_period / (1.0 + mismatch))
        return replace(sea, hs=sea.hs * (1.0 + mismatch))
    except ValueError as error:
        raise ValueError(f"{parameter} mismatch {mismatch:+g} gives an invalid sea: {error}") from None


def sensitivity(
    group: str = "heave-pitch",
    sea: SeaState | None = None,
    speed: float | None = None,
    heading: float | None = None,
    measured: Sequence[str] | None = None,
    noise: float = 1.0,
    horizons: Sequence[float] = HORIZONS_S,
    modal_mismatch: Sequence[float] = MODAL_MISMATCH,
    hs_mismatch: Sequence[float] = HS_MISMATCH,
    heading_mismatch_deg: Sequence[float] = HEADING_MISMATCH_DEG,
    swell_hs: float = SWELL_HS,
    swell_peak_period: float = SWELL_PEAK_PERIOD,
    parameters: Sequence[str] = PARAMETERS,
    dt: float = DT,
    progress: Callable[[int], object] | None = None,
    vessel: str = PAPERS_VESSEL,
) -> SensitivityResult:
    """rms forecast error of a filter designed for ``sea`` on true seas with one parameter off.

    Parameters
    ----------
    group
        "heave-pitch" or "sway-roll-yaw".
    sea
        nominal (design) sea; default sea state 5 (Hs 3.048 m, modal frequency 0.72 rad/s).
        It must be single-peaked: the swell of the spectrum case is added here.
    speed, heading
        m/s and deg; default the papers' case for the group.
    measured
        measured channels (default the group's motions);
    noise
        scale of the default
        sensor noise (> 0).
    horizons
        forecast times, s (positive multiples of dt).
    modal_mismatch, hs_mismatch
        relative errors of the true sea (fractions, > -1).
    heading_mismatch_deg
        true heading minus nominal, deg.
    swell_hs, swell_peak_period
        the swell (m, s; JONSWAP) of the double-peaked true sea.
    parameters
        which of ``PARAMETERS`` to run.
    progress
        optional callable(int) advanced by one per case.

    Returns rows ``{"parameter", "mismatch", "rms_error_pct": {motion: [per horizon]},
    "matched_error_pct": {...}, "sea_only_error_pct": {...}, "true_sea": {...}}``; a true sea without the motion at all
    (e.g. sway in head seas) or outside the models' validity is skipped with a note.
    """
    setup = make_setup(group, measured, noise, horizons, dt)
    sea = SeaState.papers() if sea is None else sea
    if sea.has_swell:
        raise ValueError("sea: the nominal sea must be single-peaked (the spectrum case adds the swell)")
    unknown = [p for p in parameters if p not in PARAMETERS]
    if unknown or not parameters:
        raise ValueError(f"parameters must be a non-empty subset of {list(PARAMETERS)}, got {list(parameters)}")
    modal_mismatch = _check_mismatch("modal_mismatch", modal_mismatch, -1.0)
    hs_mismatch = _check_mismatch("hs_mismatch", hs_mismatch, -1.0)
    heading_mismatch_deg = _check_mismatch("heading_mismatch_deg", heading_mismatch_deg, -180.0)
    nominal = build_model(group, sea, speed, heading, vessel=vessel)
    for name in setup.measured:
        if name not in nominal.linear.output_names:
            raise ValueError(f"measure: {name!r} is not an output of the {group} model; "
                             f"choose from {list(nominal.linear.output_names)}")
    nominal_std = nominal.linear.output_std(setup.motions)
    design = setup.predictor(nominal.linear)
    result = SensitivityResult(group, setup.measured, list(setup.horizons), [], model={
        "vessel": vessel,
        "hs": sea.hs, "peak_period": sea.peak_period, "modal_frequency": sea.modal_frequency,
        "heading": nominal.heading, "speed": nominal.speed, "noise": setup.noise, "dt": setup.dt,
        "states": nominal.linear.n_states, "swell_hs": swell_hs, "swell_peak_period": swell_peak_period,
        "method": "exact mismatched-filter covariance (predictors.mismatched_error_pct)",
    })

    def tick() -> None:
        if progress is not None:
            progress(1)

    def add(parameter: str, mismatch, true_sea: SeaState, true_heading: float, truth, design_pred) -> None:
        true_std = truth.linear.output_std(setup.motions)
        if np.any(true_std < _NEGLIGIBLE_MOTION * nominal_std):
            faint = [m for m, s, s0 in zip(setup.motions, true_std, nominal_std) if s < _NEGLIGIBLE_MOTION * s0]
            result.notes.append(f"{parameter} {mismatch}: skipped, the true sea (heading {true_heading:g} deg) "
                                f"excites almost no {', '.join(faint)}")
            return
        err = setup.error_pct(design_pred, truth.linear)
        matched = setup.error_pct(setup.predictor(truth.linear), truth.linear)
        if parameter == "spectrum":
            sea_only = err  # design and truth share the ship built for the double-peaked sea
        else:
            ship = group_vessel(group, sea, nominal.speed, nominal.heading, vessel=vessel, filter_sea=true_sea,
                          filter_heading=true_heading)
            sea_only = setup.error_pct(design_pred, ship.linear)

        def table(values: np.ndarray) -> dict[str, list[float]]:
            return {m: [float(v) for v in values[:, i]] for i, m in enumerate(setup.motions)}

        result.cases.append({
            "parameter": parameter,
            "mismatch": mismatch,
            "rms_error_pct": table(err),
            "matched_error_pct": table(matched),
            "sea_only_error_pct": table(sea_only),
            "true_sea": {"hs": true_sea.hs, "peak_period": true_sea.peak_period,
                         "modal_frequency": true_sea.modal_frequency, "heading": true_heading,
                         "swell_hs": true_sea.swell_hs, "swell_peak_period": true_sea.swell_peak_period},
        })

    for parameter, values in (("modal_frequency", modal_mismatch), ("hs", hs_mismatch)):
        if parameter not in parameters:
            continue
        for mismatch in values:
            true_sea = _true_sea(sea, parameter, mismatch)
            add(parameter, mismatch, true_sea, nominal.heading,
                build_model(group, true_sea, nominal.speed, nominal.heading, vessel=vessel), design)
            tick()
    if "heading" in parameters:
        for offset in heading_mismatch_deg:
            true_heading = (nominal.heading + offset) % 360.0
            try:
                truth = build_model(group, sea, nominal.speed, true_heading, vessel=vessel)
            except ValueError as error:
                # e.g. following seas whose encounter map folds: no papers' filter exists there.
                result.notes.append(f"heading {offset:+g}: skipped ({str(error).splitlines()[0]})")
                tick()
                continue
            add("heading", offset, sea, true_heading, truth, design)
            tick()
    if "spectrum" in parameters:
        try:
            double = replace(sea, swell_hs=float(swell_hs), swell_peak_period=float(swell_peak_period))
        except ValueError as error:
            raise ValueError(f"swell: {error}") from None
        truth = build_model(group, double, nominal.speed, nominal.heading, vessel=vessel)
        for label, single in zip(SPECTRUM_LABELS, (True, False)):
            designed = group_vessel(group, double, nominal.speed, nominal.heading, single_peak=single, vessel=vessel)
            add("spectrum", label, double, nominal.heading, truth, setup.predictor(designed.linear))
            tick()
    return result


def n_cases(parameters: Sequence[str] = PARAMETERS, modal_mismatch: Sequence[float] = MODAL_MISMATCH,
            hs_mismatch: Sequence[float] = HS_MISMATCH,
            heading_mismatch_deg: Sequence[float] = HEADING_MISMATCH_DEG) -> int:
    """Number of cases (progress-bar total)."""
    sizes = {"modal_frequency": len(modal_mismatch), "hs": len(hs_mismatch),
             "heading": len(heading_mismatch_deg), "spectrum": len(SPECTRUM_LABELS)}
    return sum(sizes[p] for p in parameters)


# ------------------------------------------------------- Monte Carlo check
def monte_carlo_mismatch(setup: FilterSetup, design_model, truth, n_records: int = 32,
                         duration_s: float = 600.0, seed: int = 0, white_noise: bool = True) -> np.ndarray:
    """(H, k) simulated rms error (% of the simulated truth's rms) of a design on another sea.

    The check of :meth:`FilterSetup.error_pct`: ``truth`` is a LinearModel, simulated by
    :class:`StateSpaceTruth`, or a VesselModel, simulated by :class:`SpectralTruth` (wave
    components from its true spectrum through its *exact* frequency-dependent response: the
    real ship, free of the rational model's sea-dependent coefficients). Measurements get
    white noise of covariance R (the theory's assumption; ``white_noise=False`` uses the
    12 rad/s vibration model instead). The filter
    starts at zero with the design's start-up gains; the first ``MISMATCH_TRANSIENT_S`` s are
    not scored. All draws come from ``numpy.random.default_rng(seed)``.
    """
    rng = np.random.default_rng(seed)
    predictor = setup.predictor(design_model, startup=True)
    measurement = setup.measurement()
    R_std = np.sqrt(np.diag(measurement.noise_covariance(setup.dt)))
    if isinstance(truth, LinearModel):
        truth = StateSpaceTruth(truth, setup.dt, n_records)
    else:
        truth = SpectralTruth(truth, setup.dt, n_records)
    truth.reset(rng)
    if not white_noise:
        measurement.reset(rng, n_records)
    steps = np.rint(np.asarray(setup.horizons) / setup.dt).astype(int)
    skip = int(round(MISMATCH_TRANSIENT_S / setup.dt))
    total = skip + int(round(duration_s / setup.dt)) + int(steps.max()) + 1
    errors = ErrorAccumulator(steps, n_records, len(setup.motions))
    x_hat = predictor.initial_state(n_records)
    for k in range(total):
        if k:
            truth.step(rng)
        clean = truth.outputs(setup.measured)
        if white_noise:
            y = clean + R_std * rng.standard_normal(clean.shape)
        else:
            y = measurement.measure(clean, rng)
        x_hat = predictor.step(x_hat, y, steps_since_reset=k)
        errors.add(k, truth.outputs(setup.motions), predictor.forecaster.mean(x_hat), score=k >= skip)
    return errors.error_pct()


# --------------------------------------------------------------- reporting
def _rows(payload: dict, parameter: str) -> list[dict]:
    return [c for c in payload["cases"] if c["parameter"] == parameter]


def _mismatch_label(parameter: str, mismatch) -> str:
    if parameter == "heading":
        return f"{mismatch:+g} deg"
    if parameter == "spectrum":
        return str(mismatch)
    return f"{100 * mismatch:+.0f} %"


def markdown_table(payload: dict) -> str:
    """One table per parameter: rows = mismatch, cells = error % (matched design's in brackets)."""
    motions = list(payload["cases"][0]["rms_error_pct"]) if payload["cases"] else []
    horizons = payload["horizons_s"]
    m = payload["model"]
    lines = [f"### Sensitivity, {payload['group']}, measure: {payload['measure']}", "",
             f"Nominal sea: Hs {m['hs']:.3f} m, modal frequency {m['modal_frequency']:.3f} rad/s "
             f"(Tp {m['peak_period']:.2f} s), heading {m['heading']:g} deg, speed {m['speed']:.2f} m/s, "
             f"noise scale {m['noise']:g}. rms error as % of the TRUE sea's rms motion: full-model truth / "
             "sea-only truth (design's ship, true sea filter), in brackets a filter designed for the true sea.",
             ""]
    head = " | ".join(f"{mo} {h:g} s" for mo in motions for h in horizons)
    for parameter in PARAMETERS:
        rows = _rows(payload, parameter)
        if not rows:
            continue
        lines += [f"**{parameter}**", "", f"| mismatch | {head} |", "|---|" + "---:|" * (len(motions) * len(horizons))]
        for row in rows:
            cells = [f"{row['rms_error_pct'][mo][i]:.1f} / {row['sea_only_error_pct'][mo][i]:.1f} "
                     f"({row['matched_error_pct'][mo][i]:.1f})"
                     for mo in motions for i in range(len(horizons))]
            lines.append(f"| {_mismatch_label(parameter, row['mismatch'])} | " + " | ".join(cells) + " |")
        lines.append("")
    for note in payload.get("notes", []):
        lines.append(f"- {note}")
    return "\n".join(lines) + "\n"


def plot(payload: dict, parameter: str):
    """Papers' style: rms error (% of rms motion) against the mismatch, one panel per motion.

    Solid lines: the nominal design; dotted: the same on the sea-only truth (design's ship,
    true sea filter); dashed: a design for the true sea (the floor); one colour per horizon. The spectrum case is drawn as grouped bars.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    rows = _rows(payload, parameter)
    if not rows:
        raise ValueError(f"parameter {parameter!r} has no cases in this payload")
    motions = list(rows[0]["rms_error_pct"])
    horizons = payload["horizons_s"]
    figure = Figure(figsize=(3.3 * len(motions), 3.6))
    axes = figure.subplots(1, len(motions), squeeze=False)[0]
    for ax, motion in zip(axes, motions):
        if parameter == "spectrum":
            width = 0.8 / len(rows)
            for j, row in enumerate(rows):
                xs = np.arange(len(horizons)) + (j - (len(rows) - 1) / 2) * width
                ax.bar(xs, row["rms_error_pct"][motion], width, label=row["mismatch"], color=f"C{j + 3}")
            ax.set_xticks(np.arange(len(horizons)), [f"T = {h:g} s" for h in horizons])
        else:
            x = np.array([r["mismatch"] for r in rows], float) * (1.0 if parameter == "heading" else 100.0)
            for i, h in enumerate(horizons):
                ax.plot(x, [r["rms_error_pct"][motion][i] for r in rows], "o-", color=f"C{i}", ms=3.5,
                        label=f"T = {h:g} s")
                ax.plot(x, [r["matched_error_pct"][motion][i] for r in rows], "--", color=f"C{i}", lw=0.9)
                ax.plot(x, [r["sea_only_error_pct"][motion][i] for r in rows], ":", color=f"C{i}", lw=1.2)
            ax.set_xlabel({"modal_frequency": "true modal frequency / design - 1 (%)",
                           "hs": "Hs error (%)", "heading": "heading error (deg)"}[parameter], fontsize=8)
            if parameter == "modal_frequency":
                for edge in (-20, 20):
                    ax.axvline(edge, color="0.7", lw=0.7, ls=":")
        ax.axhline(100.0, color="0.6", lw=0.8, ls="--")
        ax.set_ylim(0, 200 if parameter != "spectrum" else 125)
        ax.set_title(motion, fontsize=9)
        ax.grid(True, lw=0.4, alpha=0.6)
    axes[0].set_ylabel("rms prediction error (% of true rms motion)", fontsize=8)
    axes[0].legend(fontsize=7, loc="upper left")
    figure.suptitle(f"{payload['group']}, measured {payload['measure']}: {parameter} mismatch\n"
                    "solid: nominal design; dotted: same, sea-only truth; dashed: matched design", fontsize=8)
    figure.tight_layout()
    return figure
