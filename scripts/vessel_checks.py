"""The vessel presets against independent numbers: docs/tables/vessel_checks.md.

    python scripts/vessel_checks.py            # prints the tables and writes the file

1. DD-963 (BEM data) at zero speed, head seas: heave RAO and pitch RAO / k against an
   independent boundary-element computation of a Wigley hull with the DD-963's main
   dimensions (Capytaine 3.0, mesh converged within 1 %; the numbers of issue 10).
2. Sea state 5 (Bretschneider, Hs 3.048 m, modal frequency 0.72 rad/s) standard deviations
   from the wave-frequency integral over 0.24-1.6 rad/s, at the papers' heave-pitch case
   (6.4 m/s, head seas), the envs' case (4.72 m/s, 135 deg) and at rest, for each vessel
   preset, beside the forward-speed BEM values of issue 16 (Capytaine's approximate
   forward-speed solution on the same hull; roll with 7.5 % critical damping added).
3. The rational model's fit errors and state counts at the same cases.
4. docs/img/dd963_forward_speed_rao.png: the DD-963's heave, pitch and roll RAOs at 6.4 m/s
   head seas and 4.72 m/s, 135 deg: ours (zero-speed data at the encounter frequency)
   against the forward-speed BEM databases (dd963_wigley_u6.4, _u4.72: Capytaine's
   forward_speed solution on the 1600-panel mesh).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from ship_env.files import write_atomic  # noqa: E402
from ship_env.sea import SeaState  # noqa: E402
from ship_env.vessels.dd963 import six_dof_model  # noqa: E402
from ship_env.vessels.presets import data_vessel  # noqa: E402

#: Issue 10: zero speed, head seas, the independent BEM computation.
BEM_ZERO_SPEED = {0.2: (0.99, 1.01), 0.4: (0.84, 0.92), 0.6: (0.34, 0.53), 0.72: (0.10, 0.21),
                  0.9: (0.07, 0.06), 1.1: (0.03, 0.02)}
#: Issue 16 (sea state 5, 0.24-1.6 rad/s): (speed, heading) -> heave m, pitch deg, roll deg (None: not given).
BEM_SS5 = {(0.0, 180.0): (0.13, 0.43, None), (6.4, 180.0): (0.20, 0.59, None), (4.72, 135.0): (0.30, 0.76, 1.32)}
BAND = (0.24, 1.6)


def _std(vessel_model, names: list[str], sea: SeaState) -> np.ndarray:
    w = np.linspace(*BAND, 4000)
    H = vessel_model.motion_rao(w, names)
    return np.sqrt(np.trapezoid(np.abs(H) ** 2 * sea.spectrum(w)[:, None], w, axis=0))


def main() -> int:
    out = ["# Vessel presets against independent numbers", "",
           "`python scripts/vessel_checks.py` (this file: docs/tables/vessel_checks.md)", "",
           "## DD-963 (BEM data), zero speed, head seas: ours / the independent BEM computation", "",
           "| wave freq. (rad/s) | heave RAO | pitch RAO / k |", "|---:|---|---|"]
    dd963 = data_vessel("dd963")
    w = np.array(sorted(BEM_ZERO_SPEED))
    x = dd963.exact_rao(w, 0.0, 180.0)
    k = w**2 / 9.80665
    for i, wi in enumerate(w):
        heave, pitch = BEM_ZERO_SPEED[float(wi)]
        out.append(f"| {wi:g} | {abs(x[i, 2]):.3f} / {heave:.2f} | {abs(x[i, 4]) / k[i]:.3f} / {pitch:.2f} |")
    sea = SeaState.from_code(5)
    out += ["", "## Sea state 5, std over 0.24-1.6 rad/s: heave m, pitch deg, roll deg "
            "(forward-speed BEM of the same hull in brackets)", "",
            "| speed, heading | dd963 | s175 | dd963-papers (exact response) |", "|---|---|---|---|"]
    for (speed, heading), bem in BEM_SS5.items():
        cells = []
        for name in ("dd963", "s175", "dd963-papers"):
            if name == "dd963-papers":
                model = six_dof_model(sea, speed, heading)
            else:
                model = data_vessel(name).model(sea, speed, heading)
            heave, pitch, roll = _std(model, ["heave", "pitch", "roll"], sea)
            cells.append(f"{heave:.3f} / {math.degrees(pitch):.2f} / {math.degrees(roll):.2f}")
        ref = " / ".join("-" if v is None else f"{v:g}" for v in bem)
        out.append(f"| {speed:g} m/s, {heading:g} deg | {cells[0]} [{ref}] | {cells[1]} | {cells[2]} |")
    out += ["", "## The rational model: fit error (spectrum-weighted rms over 0.25-1.6 rad/s, %) and states", "",
            "| vessel | speed, heading | heave | pitch | roll | states (sea + response) |", "|---|---|---:|---:|---:|---:|"]
    for name in ("dd963", "s175"):
        for speed, heading in BEM_SS5:
            model = data_vessel(name).model(sea, speed, heading)
            errors = [f"{100 * model.fits[m].error:.1f}" if model.fits[m].significant else "-"
                      for m in ("heave", "pitch", "roll")]
            out.append(f"| {name} | {speed:g} m/s, {heading:g} deg | " + " | ".join(errors)
                       + f" | {model.linear.n_states} |")
    text = "\n".join(out) + "\n"
    write_atomic(ROOT / "docs" / "tables" / "vessel_checks.md", text)
    forward_speed_figure(dd963, ROOT / "docs" / "img" / "dd963_forward_speed_rao.png")
    sys.stdout.write(text)
    return 0


def forward_speed_figure(vessel, path: Path) -> None:
    """Ours against the forward-speed BEM databases, |RAO| per metre of wave amplitude."""
    import io

    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from ship_env.vessels.database import packaged

    cases = (("dd963_wigley_u6.4", 6.4, 180.0), ("dd963_wigley_u4.72", 4.72, 135.0))
    figure = Figure(figsize=(10, 6.5), layout="constrained")
    axes = figure.subplots(len(cases), 3, squeeze=False)
    for row, (name, speed, heading) in enumerate(cases):
        bem = packaged(name)
        w = bem.frequencies[(bem.frequencies >= 0.2) & (bem.frequencies <= 1.6)]
        theirs = bem.motion_rao(heading, roll_damping=0.075, point=bem.cog)[np.isin(bem.frequencies, w)]
        ours = vessel.exact_rao(w, speed, heading)
        k = w**2 / 9.80665
        for col, (dof, label, scale) in enumerate(((2, "heave (m/m)", np.ones_like(w)),
                                                   (4, "pitch / k", 1.0 / k), (3, "roll / k", 1.0 / k))):
            ax = axes[row, col]
            ax.plot(w, np.abs(ours[:, dof]) * scale, label="ours (zero-speed data at w_e)")
            ax.plot(w, np.abs(theirs[:, dof]) * scale, "--", label="forward-speed BEM")
            ax.set_title(f"{label}, {speed:g} m/s, {heading:g} deg", fontsize=9)
            ax.set_xlabel("wave frequency (rad/s)")
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    write_atomic(path, buffer.getvalue())


if __name__ == "__main__":
    sys.exit(main())
