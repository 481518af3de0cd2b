"""Make the DD-963 hydrodynamic database with Capytaine: ship_env/vessels/data/dd963_wigley.json.

Usage (needs ``pip install .[bem]``; about 7 minutes on one core)::

    OMP_NUM_THREADS=1 nice python scripts/make_dd963_database.py            # zero speed
    OMP_NUM_THREADS=1 nice python scripts/make_dd963_database.py --speed 4.72 --speed 6.4   # + 2 x 16 min

The hull
    A Wigley hull y = B/2 (1 - (2x/L)^2)(1 - (z/T)^2) with the DD-963's main dimensions
    (ship_env/vessels/particulars.py: L 161.2 m, B 16.76 m, T 5.49 m). Its block
    coefficient is 4/9 = 0.444 against the ship's 0.461 (displacement 3.6 % low) and its
    waterplane is finer at the ends than a destroyer's; it is a stand-in with the right
    size and slenderness, not the real lines (which are not public). Mass is the displaced
    mass rho V, so the hull floats at its draft.
Centre of gravity and inertia
    GM = 4.16 ft = 1.268 m as the papers give it, so G is KB + BM_T - GM above the keel on
    this hull: 1.07 m above the waterline (KG 6.55 m; particulars.py's regression KG for the
    real hull, 6.09 m, would give this Wigley a GM of 1.73 m instead). LCG at the centre of
    buoyancy, midships (the papers' 0.33 m aft would leave the Wigley hull, whose LCB is
    at midships, with an unbalanced trimming moment). Pitch and yaw radii of gyration
    0.25 L (particulars.py). The roll radius is chosen so that the uncoupled roll period
    about G, with the BEM's added inertia, is the IMO estimate particulars.py uses,
    2 C B / sqrt(GM) = 11.13 s, as ship_env/vessels/dd963.py does for the papers' model
    (--roll-gyradius overrides it; the generic default 0.40 B gives 12.7 s).
The computation
    Capytaine 3.0, infinite depth, a lid on the inner free surface against irregular
    frequencies (without it B33 is 16 % off at 1.8 rad/s), port-starboard and fore-aft
    symmetry. 78 frequencies 0.100-2.000 rad/s every 0.025 rad/s plus 0.72 (the papers'
    modal frequency), headings 0-180 every 15 deg. The data are about the reference point
    (midships, centreline, waterline), time factor e^{+i w t}: docs/vessel-format.md.
    Headings 195-345: the port-starboard mirror, db.excitation_for(b) (F(360 - b) =
    diag(1, -1, 1, -1, 1, -1) F(b)).

Report of the run that made the committed file (mesh 60 x 14 per quarter: 3360 hull
panels plus 1320 lid panels; 6.1 min on one core, 1 GB; the file is 0.40 MB)::

    long waves (0.1 rad/s): F3 / (rho g Awp) = 0.981 at +0.1 deg; head-sea F5 / (rho g I_L k) = 0.997 at -90.0 deg
    long waves (0.2 rad/s, head seas): heave RAO 0.990 at +0.0 deg; pitch RAO / k 0.996 at -90.0 deg
    natural periods (uncoupled, about G): heave 5.24 s, pitch 5.23 s, roll 11.13 s (k44 = 0.343 B, GM 1.268 m)
    beam seas, 7.5 % roll damping: roll RAO peak 4.96 k at 0.550 rad/s (coupled with sway, period 11.42 s)
    mesh convergence against 40 x 10 (1600 panels), 0.2-1.4 rad/s, head seas:
        A33 0.25 %, B33 0.26 %, |F3| 0.03 % of the band's largest value (pointwise 0.25, 0.28, 5.56 %)
    above 1.0 rad/s, head seas: largest heave RAO 0.046, largest pitch RAO / k 0.023

    head seas, zero speed    heave RAO           pitch RAO / k
    w (rad/s)              here   earlier       here   earlier
    0.20                  0.990    0.99        0.996    1.01
    0.40                  0.836    0.84        0.902    0.92
    0.60                  0.335    0.34        0.527    0.53
    0.72                  0.100    0.10        0.209    0.21
    0.90                  0.070    0.07        0.056    0.06
    1.10                  0.033    0.03        0.020    0.02
    largest relative difference where the earlier value is >= 0.1: 2.0 %

F3 / (rho g Awp) is 0.981, not 1, at 0.1 rad/s because the hull's heave added mass is
four times its mass at low frequency (F3 ~ rho g Awp - w^2 A33 there); it is 0.998 at
0.05 rad/s on the box barge of the tests. The pointwise |F3| difference, 5.6 %, is at
1.4 rad/s, where |F3| has fallen to 0.5 % of its long-wave value (the waves cancel along
the hull). Agreement with the earlier computation is within 2 % everywhere it is >= 0.1.
(The run prints these lines; update them here when the database is regenerated.)

Forward speed (``--speed U``, one file per speed, dd963_wigley_u<U>.json). Capytaine 3.0
supports ``forward_speed`` with a simplified method: the zero-speed free-surface Green
function at the encounter frequency w_e = |w - k U cos b|, the radiation boundary
condition with the uniform-flow m-terms (-U d(dof)/dx . n), the pressure
i w_e rho phi + rho U d(phi)/dx (Bernoulli in the moving frame), and the incident wave
(its Froude-Krylov pressure and the diffraction boundary condition) at the wave
frequency w. It is not a forward-speed Green function; its A and B are not symmetric
(A35 != A53, as in strip theory). Radiation at speed depends only on w_e: the file holds
A and B at encounter frequencies equal to ``frequencies`` and the excitation at wave
frequencies ``frequencies``; HydroDatabase.motion_rao interpolates A and B at each
w_e (held at the 2.0 rad/s end value beyond it: at 6.4 m/s in head seas that is
w > 1.15 rad/s, where the motions are below 2 % of the wave).

Each diffraction problem at speed has its own encounter frequency, so its own
Green-function matrix (with its gradient, about 12 s on the 1600-panel mesh): all 13
headings would take about 1.8 h per speed on 1600 panels and 7 h on the 3360 of the
zero-speed file. The committed forward-speed files therefore have the papers' headings
only, 135 deg (sway-roll-yaw at 15.5 ft/s) and 180 deg (heave-pitch at 21 ft/s), 39
frequencies 0.1-2.0 rad/s every 0.05, on the 1600-panel check mesh (0.3 % from the
production mesh at zero speed), and the zero-speed file's roll radius: 16 min per speed
on a shared machine. The runs printed (7.5 % roll damping)::

    speed 4.72 m/s                          speed 6.4 m/s
    heading  w     w_e  heave pitch/k roll/k | w_e  heave pitch/k roll/k
    135     0.20  0.21  0.997  0.710  0.741 | 0.22  0.997  0.712  0.682
    135     0.40  0.45  0.931  0.723  2.163 | 0.47  0.937  0.742  2.532
    135     0.60  0.72  0.708  0.633  1.969 | 0.77  0.762  0.659  1.580
    135     0.90  1.18  0.183  0.118  0.305 | 1.27  0.152  0.101  0.253
    135     1.10  1.51  0.041  0.034  0.062 | 1.66  0.025  0.024  0.047
    180     0.20  0.22  0.992  1.003  0.009 | 0.23  0.993  1.006  0.009
    180     0.40  0.48  0.854  0.991  0.023 | 0.50  0.861  1.032  0.032
    180     0.60  0.77  0.455  0.662  0.005 | 0.83  0.528  0.707  0.004
    180     0.90  1.29  0.144  0.096  0.000 | 1.43  0.109  0.073  0.000
    180     1.10  1.68  0.017  0.010  0.000 | 1.89  0.011  0.007  0.000

(The head-sea roll, up to 0.03 k near the roll resonance, is the mesh's mirror
asymmetry of warped panels, see bem.wigley_hull, amplified by the lightly damped roll;
it is zero in exact arithmetic.) To compute them::

    OMP_NUM_THREADS=1 nice python scripts/make_dd963_database.py --skip-zero --speed 4.72 --speed 6.4
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from ship_env.vessels.database import HydroDatabase, rigid_body_inertia
from ship_env.vessels.particulars import DD963

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "ship_env" / "vessels" / "data"
HEADINGS = np.arange(0.0, 180.0 + 1e-9, 15.0)
# An earlier independent BEM computation of the same hull, zero speed, head seas.
EARLIER = {0.2: (0.99, 1.01), 0.4: (0.84, 0.92), 0.6: (0.34, 0.53), 0.72: (0.10, 0.21),
           0.9: (0.07, 0.06), 1.1: (0.03, 0.02)}


def frequency_grid(step: float) -> np.ndarray:
    """0.1-2.0 rad/s every ``step``, plus the papers' modal frequency 0.72 and the earlier check points."""
    w = np.arange(0.1, 2.0 + 1e-9, step)
    return np.unique(np.round(np.concatenate([w, list(EARLIER)]), 6))


def roll_gyradius_for_period(db: HydroDatabase, period: float) -> float:
    """k44 (m) about G that makes the uncoupled roll period about G equal ``period``:
    I44 = C44 (T / 2 pi)^2 - A44(2 pi / T)."""
    at_g = db.referred_to(db.cog)
    w = 2.0 * math.pi / period
    A44 = float(np.interp(w, db.frequencies, at_g.added_mass[:, 3, 3]))
    I44 = at_g.hydrostatic_stiffness[3, 3] / w**2 - A44
    if I44 <= 0:
        raise ValueError(f"roll period {period:g} s needs a negative roll inertia")
    return math.sqrt(I44 / db.mass)


def with_roll_gyradius(db: HydroDatabase, k44: float) -> HydroDatabase:
    k = list(db.metadata["radii_of_gyration"])
    k[0] = k44
    meta = dict(db.metadata, radii_of_gyration=k)
    return dataclasses.replace(db, inertia=rigid_body_inertia(db.mass, db.cog, k), metadata=meta)


def report(db: HydroDatabase) -> list[str]:
    """Long-wave limits, natural periods and the comparison with the earlier computation."""
    lines = []
    w, g, rho = db.frequencies, db.g, db.rho
    k = w**2 / g
    awp = db.metadata["waterplane_area"]
    i_l = db.metadata["bm_longitudinal"] * db.metadata["volume"]
    F = db.excitation_for(180.0)
    f3, f5 = F[0, 2] / (rho * g * awp), F[0, 4] / (rho * g * i_l * k[0])
    lines.append(f"long waves ({w[0]:.1f} rad/s): F3 / (rho g Awp) = {abs(f3):.3f} at {np.degrees(np.angle(f3)):+.1f} deg; "
                 f"head-sea F5 / (rho g I_L k) = {abs(f5):.3f} at {np.degrees(np.angle(f5)):+.1f} deg")
    rao = db.motion_rao(180.0, roll_damping=0.075)
    i = int(np.argmin(np.abs(w - 0.2)))
    lines.append(f"long waves ({w[i]:.1f} rad/s, head seas): heave RAO {abs(rao[i, 2]):.3f} at "
                 f"{np.degrees(np.angle(rao[i, 2])):+.1f} deg; pitch RAO / k {abs(rao[i, 4]) / k[i]:.3f} at "
                 f"{np.degrees(np.angle(rao[i, 4])):+.1f} deg")
    T = {d: 2 * math.pi / db.natural_frequency(d) for d in ("heave", "pitch", "roll")}
    k44 = db.metadata["radii_of_gyration"][0]
    lines.append(f"natural periods (uncoupled, about G): heave {T['heave']:.2f} s, pitch {T['pitch']:.2f} s, "
                 f"roll {T['roll']:.2f} s (k44 = {k44 / db.metadata['hull']['beam']:.3f} B, GM {db.metadata['gm_transverse']:.3f} m)")
    beam = db.motion_rao(90.0, roll_damping=0.075)
    j = int(np.argmax(np.abs(beam[:, 3]) / k))
    lines.append(f"beam seas, 7.5 % roll damping: roll RAO peak {abs(beam[j, 3]) / k[j]:.2f} k at {w[j]:.3f} rad/s "
                 f"(coupled with sway, period {2 * math.pi / w[j]:.2f} s)")
    high = w > 1.0
    lines.append(f"above 1.0 rad/s, head seas: largest heave RAO {np.abs(rao[high, 2]).max():.3f}, "
                 f"largest pitch RAO / k {(np.abs(rao[high, 4]) / k[high]).max():.3f}")
    lines.append("")
    lines.append("head seas, zero speed    heave RAO           pitch RAO / k")
    lines.append("w (rad/s)              here   earlier       here   earlier")
    worst = 0.0
    for wf, (h_old, p_old) in EARLIER.items():
        n = int(np.argmin(np.abs(w - wf)))
        h, p = abs(rao[n, 2]), abs(rao[n, 4]) / k[n]
        if h_old >= 0.1:
            worst = max(worst, abs(h / h_old - 1))
        if p_old >= 0.1:
            worst = max(worst, abs(p / p_old - 1))
        lines.append(f"{w[n]:.2f}                  {h:.3f}    {h_old:.2f}        {p:.3f}    {p_old:.2f}")
    lines.append(f"largest relative difference where the earlier value is >= 0.1: {100 * worst:.1f} %")
    return lines


def speed_report(db: HydroDatabase) -> list[str]:
    """At speed: RAOs at the comparison frequencies for each heading (7.5 % roll damping)."""
    w, k = db.frequencies, db.frequencies**2 / db.g
    lines = []
    for b in db.headings_deg:
        rao = db.motion_rao(float(b), roll_damping=0.075)
        we = w - k * db.speed * math.cos(math.radians(b))
        lines.append(f"  heading {b:g} deg:   w    w_e   heave  pitch/k  roll/k")
        for wf in EARLIER:
            n = int(np.argmin(np.abs(w - wf)))
            if abs(w[n] - wf) > 0.01:
                continue
            lines.append(f"               {w[n]:5.2f} {we[n]:5.2f}  {abs(rao[n, 2]):6.3f}  {abs(rao[n, 4]) / k[n]:6.3f}"
                         f"  {abs(rao[n, 3]) / k[n]:6.3f}")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=DATA / "dd963_wigley.json")
    parser.add_argument("--panels", type=int, nargs=2, default=(60, 14), metavar=("ALONG", "DEEP"),
                        help="panels per quarter hull: along the half length, waterline to keel")
    parser.add_argument("--check-panels", type=int, nargs=2, default=(40, 10), metavar=("ALONG", "DEEP"),
                        help="the second mesh of the convergence check")
    parser.add_argument("--no-check", action="store_true", help="skip the mesh-convergence check")
    parser.add_argument("--step", type=float, default=0.025, help="frequency spacing, rad/s")
    parser.add_argument("--roll-gyradius", type=float, default=None,
                        help="k44 in m (default: the one that gives the IMO roll period)")
    parser.add_argument("--speed", type=float, action="append", default=[],
                        help="also compute at this forward speed (m/s); repeatable")
    parser.add_argument("--speed-step", type=float, default=0.05, help="frequency spacing at speed, rad/s")
    parser.add_argument("--speed-headings", type=float, nargs="+", default=[135.0, 180.0],
                        help="headings at speed (default the papers' cases; each costs a Green-function "
                             "matrix per frequency)")
    parser.add_argument("--speed-panels", type=int, nargs=2, default=(40, 10), metavar=("ALONG", "DEEP"),
                        help="panels per quarter hull at speed")
    parser.add_argument("--skip-zero", action="store_true", help="only the --speed databases")
    args = parser.parse_args(argv)

    from ship_env.vessels import bem  # noqa: PLC0415 (needs capytaine)

    ship = DD963
    common = dict(gm=ship.gm, pitch_gyradius=ship.pitch_gyradius, yaw_gyradius=ship.yaw_gyradius,
                  rho=ship.rho, g=ship.g)
    hull = bem.wigley_hull(ship.length, ship.beam, ship.draft, panels_length=args.panels[0],
                           panels_depth=args.panels[1], name="DD-963 Wigley hull")
    print(hull.description, flush=True)

    k44 = args.roll_gyradius
    if not args.skip_zero:
        w = frequency_grid(args.step)
        t0 = time.perf_counter()
        db = bem.compute_database(hull, w, HEADINGS, name="DD-963 (Wigley hull, Capytaine)",
                                  note="made by scripts/make_dd963_database.py", **common)
        minutes = (time.perf_counter() - t0) / 60
        print(f"{w.size} frequencies x {HEADINGS.size} headings: {minutes:.1f} min", flush=True)
        if k44 is None:
            k44 = roll_gyradius_for_period(db, ship.roll_period)
        db = with_roll_gyradius(db, k44)
        meta = dict(db.metadata, solve_minutes=round(minutes, 1))
        check_lines = []
        if not args.no_check:
            coarse = bem.wigley_hull(ship.length, ship.beam, ship.draft, panels_length=args.check_panels[0],
                                     panels_depth=args.check_panels[1], name="DD-963 Wigley hull (check)")
            band = np.round(np.arange(0.2, 1.4 + 1e-9, 0.1), 6)
            check = bem.compute_database(coarse, band, [180.0], **common)
            c = bem.compare_databases(check, db, band=(0.2, 1.4), heading_deg=180.0)
            check_lines = [
                f"mesh convergence against {args.check_panels[0]} x {args.check_panels[1]} "
                f"({coarse.nb_faces} panels), 0.2-1.4 rad/s, head seas:",
                f"    A33 {100 * c['A33']:.2f} %, B33 {100 * c['B33']:.2f} %, |F3| {100 * c['F3']:.2f} % "
                f"of the band's largest value (pointwise {100 * c['A33_pointwise']:.2f}, "
                f"{100 * c['B33_pointwise']:.2f}, {100 * c['F3_pointwise']:.2f} %)"]
            meta["mesh_convergence"] = {"check_panels": coarse.nb_faces, "band": [0.2, 1.4],
                                        "heading_deg": 180.0, "A33": c["A33"], "B33": c["B33"], "F3": c["F3"]}
        db = dataclasses.replace(db, metadata=meta)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        db.write_json(args.out, significant_digits=6)
        back = HydroDatabase.read_json(args.out)  # report on the file as committed (6 digits)
        lines = report(back)
        lines[4:4] = check_lines
        print("\n".join(lines))
        print(f"wrote {args.out} ({args.out.stat().st_size / 1e6:.2f} MB; {hull.nb_faces} panels, "
              f"{db.metadata['lid_panels']} lid panels)", flush=True)
    elif k44 is None and args.out.exists():
        k44 = HydroDatabase.read_json(args.out).metadata["radii_of_gyration"][0]

    if args.speed:
        speed_hull = bem.wigley_hull(ship.length, ship.beam, ship.draft, panels_length=args.speed_panels[0],
                                     panels_depth=args.speed_panels[1], name="DD-963 Wigley hull")
        speed_headings = np.array(sorted(args.speed_headings))
    for U in args.speed:
        w = np.round(np.arange(0.1, 2.0 + 1e-9, args.speed_step), 6)
        t0 = time.perf_counter()
        db = bem.compute_database(speed_hull, w, speed_headings, speed=U, name=f"DD-963 (Wigley hull, Capytaine, {U:g} m/s)",
                                  note="made by scripts/make_dd963_database.py", **common)
        minutes = (time.perf_counter() - t0) / 60
        if k44 is not None:  # the same ship: the zero-speed database's roll inertia
            db = with_roll_gyradius(db, k44)
        db = dataclasses.replace(db, metadata=dict(db.metadata, solve_minutes=round(minutes, 1)))
        out = args.out.with_name(f"{args.out.stem}_u{U:g}.json")
        db.write_json(out, significant_digits=6)
        print(f"speed {U:g} m/s: {w.size} frequencies x {speed_headings.size} headings, {speed_hull.nb_faces} "
              f"panels, {minutes:.1f} min; wrote {out}", flush=True)
        print("\n".join(speed_report(db)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
