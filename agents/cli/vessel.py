"""Vessels: the presets, a vessel's fitted rational model, and new hydrodynamic databases.

ship-env vessel list names the presets (--vessel NAME in the other commands) and says
which are hydrodynamic data. ship-env vessel fit PATH|NAME fits a data vessel's motions
(heave, pitch, roll, sway, yaw; in encounter frequency, at a speed and heading) by stable
rational functions, as the envs do, and reports the natural periods, the fit errors and
the long-wave limits; --out writes the fitted model (wave elevation in, motions out) to
an .npz, --plot the exact and fitted RAOs. ship-env vessel bem computes a database with
Capytaine (the bem extra) for a Wigley hull, a box barge or a mesh file and writes it in
the plain format (docs/vessel-format.md).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from agents.cli.args import add_json_argument, emit_json, finite_float, number_list, output_file, positive_float, positive_int

HELP = "the vessel presets, a vessel's fitted model (natural periods, fit errors), BEM databases"

#: Speeds and headings the fit takes (as Vessel.model checks them).
SPEED_RANGE = (0.0, 12.0)
HEADING_RANGE = (0.0, 360.0)
#: The fit needs this many of the data's frequencies in its band (up to 10 poles are tried).
MIN_BAND_FREQUENCIES = 8
#: Vessel files ``fit`` reads (ship_env.vessels.readers.read_vessel).
VESSEL_SUFFIXES = (".json", ".nc", ".mat")
#: ``bem``'s default grid: 0.1 to 2.0 rad/s every 0.05, headings 0 to 180 every 30 degrees.
DEFAULT_FREQUENCIES = tuple(round(0.1 + 0.05 * i, 2) for i in range(39))
DEFAULT_HEADINGS = (0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0)
HULLS = ("wigley", "box", "mesh")
ACTIONS = ("list", "fit", "bem")
_BEM_INSTALL = 'pip install ".[bem]"'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The actions of ``ship-env vessel``: list, fit, bem."""
    actions = parser.add_subparsers(dest="vessel_action", metavar="ACTION", parser_class=type(parser))

    listing = actions.add_parser("list", help="the vessel presets and which are hydrodynamic data",
                                 description="The vessel presets (--vessel NAME in the other commands), "
                                             "with their descriptions and whether they are hydrodynamic data "
                                             "(which `ship-env vessel fit` takes) or a rational model family.")
    add_json_argument(listing, help="print {'presets': [{name, description, data}]} and nothing else")

    fit = actions.add_parser("fit", help="fit a data vessel's motions; natural periods, fit errors, the model",
                             description="Fit each motion's response (heave, pitch, roll, sway, yaw; encounter "
                                         "frequency, at --speed and --heading) by a stable rational function "
                                         "over the fit band, as the envs' data vessels do, and report the "
                                         "natural periods, the fit errors and the long-wave limits.")
    fit.add_argument("vessel", metavar="PATH|NAME",
                     help="a data preset (dd963, s175; `ship-env vessel list`) or a vessel file "
                          "(.json plain format, .nc Capytaine dataset, .mat MSS vessel)")
    fit.add_argument("--speed", type=finite_float("--speed"), default=0.0, metavar="M/S",
                     help=f"ship speed, m/s, {SPEED_RANGE[0]:g} to {SPEED_RANGE[1]:g} (default 0)")
    fit.add_argument("--heading", type=finite_float("--heading"), default=180.0, metavar="DEG",
                     help="wave heading relative to the ship, deg, 0 to 360: 180 head, 90 beam from "
                          "starboard, 0 following (default 180)")
    fit.add_argument("--out", type=Path, default=None, metavar="FILE.npz",
                     help="write the fitted model (A, B, C, D, names) and the report to this .npz")
    fit.add_argument("--plot", type=Path, default=None, metavar="FILE.png",
                     help="plot the exact and fitted RAO magnitudes of heave, pitch and roll over the band")
    add_json_argument(fit, help="print the report as one JSON object and nothing else")

    bem = actions.add_parser("bem", help="compute a hydrodynamic database with Capytaine (the bem extra)",
                             description="Solve the radiation and diffraction problems of a hull with Capytaine "
                                         "(ship_env.vessels.bem.compute_database; zero speed, deep water) and "
                                         "write the database in the plain format (docs/vessel-format.md). "
                                         f"Needs the bem extra: {_BEM_INSTALL}.")
    bem.add_argument("--hull", choices=HULLS, required=True,
                     help="wigley (y = B/2 (1 - (2x/L)^2)(1 - (z/T)^2)), box (a barge) or mesh (--mesh FILE)")
    for option, what in (("--length", "length L"), ("--beam", "beam B"), ("--draft", "draft T")):
        bem.add_argument(option, type=positive_float(option), default=None, metavar="M",
                         help=f"{what}, m (wigley and box)")
    bem.add_argument("--mesh", type=Path, default=None, metavar="FILE",
                     help="a mesh file Capytaine reads (GDF, DAT, STL, MSH, ...), x forward, y to port, z up, "
                          "origin midships in the waterline (--hull mesh; its main dimensions are its bounding box)")
    for option, kind, metavar, what in (
            ("--panel-size", positive_float, "M", "box: target panel edge, m (default min(B, T)/4)"),
            ("--panels-length", positive_int, "N", "wigley: panels along the half length (default 40)"),
            ("--panels-depth", positive_int, "N", "wigley: panels from the waterline to the keel (default 10)")):
        bem.add_argument(option, type=kind(option), default=None, metavar=metavar, help=what)
    bem.add_argument("--frequencies", type=number_list("--frequencies"), default=list(DEFAULT_FREQUENCIES),
                     metavar="W1,W2,...",
                     help="wave frequencies, rad/s, positive and increasing (default 0.1 to 2.0 every 0.05)")
    bem.add_argument("--headings", type=number_list("--headings"), default=list(DEFAULT_HEADINGS),
                     metavar="B1,B2,...",
                     help="wave headings, deg, increasing, in [0, 360) (default 0 to 180 every 30; 0-180 "
                          "suffice for a hull symmetric about its centreline)")
    centre = bem.add_mutually_exclusive_group()
    centre.add_argument("--vcg", type=finite_float("--vcg"), default=None, metavar="M",
                        help="height of G above the waterline, m (default 0: G in the waterline)")
    centre.add_argument("--gm", type=finite_float("--gm"), default=None, metavar="M",
                        help="transverse metacentric height GM, m (instead of --vcg)")
    bem.add_argument("--gyradii", type=number_list("--gyradii"), default=None, metavar="K44,K55,K66",
                     help="radii of gyration about G, m (default 0.40 B, 0.25 L, 0.25 L)")
    bem.add_argument("--name", default=None, help="the database's name (default the hull's)")
    bem.add_argument("--out", type=Path, required=True, metavar="FILE.json", help="where to write the database")
    add_json_argument(bem, help="print a JSON summary on stdout and nothing else")


def run(args: argparse.Namespace) -> int:
    """``ship-env vessel ACTION``."""
    if args.vessel_action is None:
        raise ValueError(f"ship-env vessel needs an action: {', '.join(ACTIONS)} (ship-env vessel --help)")
    return {"list": _list, "fit": _fit, "bem": _bem}[args.vessel_action](args)


# --------------------------------------------------------------------------- list

def _list(args: argparse.Namespace) -> int:
    from ship_env.vessels.presets import DATA_PRESETS, PRESETS

    rows = [{"name": name, "description": text, "data": name in DATA_PRESETS} for name, text in PRESETS.items()]
    if args.json:
        emit_json({"presets": rows})
        return 0
    width = max(len(row["name"]) for row in rows)
    lines = [f"{'preset':<{width}}  data  description"]
    lines += [f"{row['name']:<{width}}  {'yes' if row['data'] else 'no ':<4}  {row['description']}" for row in rows]
    lines.append("or a vessel file: .json (plain format), .nc (Capytaine dataset), .mat (MSS vessel); "
                 "data vessels are what `ship-env vessel fit` takes")
    sys.stdout.write("\n".join(lines) + "\n")
    return 0


# --------------------------------------------------------------------------- fit

def _check_range(option: str, value: float, bounds: tuple[float, float], unit: str) -> float:
    low, high = bounds
    if not low <= value <= high:
        raise ValueError(f"{option} {value:g} is outside the valid range [{low:g}, {high:g}] {unit}")
    return value


def _data_vessel(spec: str):
    """The Vessel of a data preset or a vessel file (ValueError naming the argument otherwise)."""
    from ship_env.vessels.presets import DATA_PRESETS, PRESETS, data_vessel
    from ship_env.vessels.readers import read_vessel
    from ship_env.vessels.vessel import Vessel, VesselSize

    data = ", ".join(DATA_PRESETS)
    if spec in PRESETS:
        if spec not in DATA_PRESETS:
            raise ValueError(f"vessel {spec!r} is a rational model family, not hydrodynamic data: nothing to fit; "
                             f"give a data preset ({data}) or a vessel file ({', '.join(VESSEL_SUFFIXES)})")
        return data_vessel(spec)
    path = Path(spec)
    if path.suffix.lower() not in VESSEL_SUFFIXES:
        raise ValueError(f"vessel {spec!r} is not valid: give a data preset ({data}) or a vessel file "
                         f"({', '.join(VESSEL_SUFFIXES)}); `ship-env vessel list` lists the presets")
    if not path.is_file():
        raise ValueError(f"vessel {spec!r}: no such file")
    # The main dimensions (deck points, plots) play no part in the fit: unknown is fine here.
    unknown = VesselSize(math.nan, math.nan, math.nan)
    return Vessel.from_database(read_vessel(path), unknown, name=path.stem)


def _fit(args: argparse.Namespace) -> int:
    speed = _check_range("--speed", args.speed, SPEED_RANGE, "m/s")
    heading = _check_range("--heading", args.heading, HEADING_RANGE, "deg")
    for option, path, suffix in (("--out", args.out, ".npz"), ("--plot", args.plot, ".png")):
        if path is not None:
            if path.suffix.lower() != suffix:
                raise ValueError(f"{option} must end in {suffix}, got {str(path)!r}")
            output_file(path, option)   # before the work: the file can be written there

    import functools

    from ship_env.vessels.vessel import FIT_BAND

    vessel = _data_vessel(args.vessel)
    w = vessel.data.frequencies
    inside = int(((w >= FIT_BAND[0]) & (w <= FIT_BAND[1])).sum())
    if inside < MIN_BAND_FREQUENCIES:
        raise ValueError(f"vessel {args.vessel!r}: {inside} of its {w.size} frequencies lie in the fit band "
                         f"[{FIT_BAND[0]:g}, {FIT_BAND[1]:g}] rad/s, the fit needs at least {MIN_BAND_FREQUENCIES} "
                         "(compute the data on a finer grid: ship-env vessel bem --frequencies)")
    try:
        report = vessel.fit_report(speed, heading)
        fits, _ = vessel.fit(speed, heading)
    except ValueError as error:
        raise ValueError(f"vessel {args.vessel!r}, --speed {speed:g}, --heading {heading:g}: {error}") from None
    report["long_wave"].update(speed=0.0, heading=180.0)   # the data's own check: zero speed, head seas
    blocks = [fit.realise(f"{name}_", name, rate) for (_, name, rate), fit in fits.items()]
    response = functools.reduce(lambda a, b: a.parallel_outputs(b), blocks)
    if args.out is not None:
        _write_model(args.out, response, report)
    if args.plot is not None:
        _plot(args.plot, vessel, {name: fit for (_, name, _), fit in fits.items()}, speed, heading)
    payload = {**report, "states": response.n_states, "stable": bool(response.is_stable()),
               "out": None if args.out is None else str(args.out),
               "plot": None if args.plot is None else str(args.plot)}
    if args.json:
        emit_json(payload)
    else:
        sys.stdout.write(_fit_text(payload))
    return 0


def _fit_text(report: dict) -> str:
    periods = ", ".join(f"{m} {t:.2f} s" for m, t in report["natural_periods_s"].items())
    errors = ", ".join(f"{m} {'negligible' if e is None else f'{e:.2f}'}" for m, e in report["fit_error_pct"].items())
    orders = ", ".join(f"{m} {n}" for m, n in report["fit_order"].items())
    lw = report["long_wave"]
    band = report["band_rad_s"]
    lines = [
        f"{report['vessel']}: rational fit at speed {report['speed']:g} m/s, heading {report['heading']:g} deg "
        f"(band {band[0]:g}-{band[1]:g} rad/s)",
        f"  natural periods: {periods}",
        f"  fit error, % rms of the response over the band: {errors}",
        f"  fit order: {orders}; {report['states']} states, {'stable' if report['stable'] else 'UNSTABLE'}",
        f"  long waves ({lw['frequency']:g} rad/s, head seas, zero speed): heave RAO {lw['heave_rao']:.3f}, "
        f"pitch RAO / k {lw['pitch_rao_over_k']:.3f}",
    ]
    lines += [f"wrote {report[key]}" for key in ("out", "plot") if report[key]]
    return "\n".join(lines) + "\n"


def _write_model(path: Path, model, report: dict) -> None:
    import io

    import numpy as np

    from agents.files import write_atomic

    buffer = io.BytesIO()
    np.savez(buffer, A=model.A, B=model.B, C=model.C, D=model.D, state_names=np.array(model.state_names),
             input_names=np.array(model.input_names), output_names=np.array(model.output_names),
             report=np.array(json.dumps(report, allow_nan=False)))
    write_atomic(path, buffer.getvalue())


def _plot(path: Path, vessel, fits: dict, speed: float, heading: float) -> None:
    import numpy as np
    from matplotlib.figure import Figure

    from ship_env.sea import encounter_frequency
    from ship_env.vessels.vessel import FIT_BAND

    from agents.files import save_figure_atomic

    w = vessel.data.frequencies
    grid = w[(w >= FIT_BAND[0]) & (w <= FIT_BAND[1])]
    dense = np.linspace(grid[0], grid[-1], 400)
    exact_grid = vessel.exact_rao(grid, speed, heading)
    exact = vessel.exact_rao(dense, speed, heading)
    we = np.abs(encounter_frequency(dense, speed, heading))
    figure = Figure(figsize=(7.5, 7.0), layout="constrained")
    axes = figure.subplots(3, 1, sharex=True)
    for ax, (dof, name, scale, unit) in zip(axes, ((2, "heave", 1.0, "m/m"), (4, "pitch", 180 / np.pi, "deg/m"),
                                                   (3, "roll", 180 / np.pi, "deg/m"))):
        ax.plot(dense, scale * np.abs(exact[:, dof]), color="0.2", label="exact (from the data)")
        ax.plot(grid, scale * np.abs(exact_grid[:, dof]), "o", color="0.2", markersize=3, label="data frequencies")
        ax.plot(dense, scale * np.abs(fits[name](we)), "--", color="tab:red",
                label=f"rational fit (order {fits[name].order})")
        ax.set_ylabel(f"|{name}| ({unit})")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_title(f"{vessel.name}: RAOs at {speed:g} m/s, heading {heading:g} deg")
    axes[-1].set_xlabel("wave frequency (rad/s)")
    save_figure_atomic(figure, path, dpi=120)


# --------------------------------------------------------------------------- bem

def _bem(args: argparse.Namespace) -> int:
    import numpy as np

    from ship_env.extras import MissingExtraError

    hull_options = {"wigley": ("--panels-length", "--panels-depth"), "box": ("--panel-size",), "mesh": ("--mesh",)}
    given = {"--length": args.length, "--beam": args.beam, "--draft": args.draft, "--mesh": args.mesh,
             "--panel-size": args.panel_size, "--panels-length": args.panels_length,
             "--panels-depth": args.panels_depth}
    for option in [o for opts in hull_options.values() for o in opts]:
        if given[option] is not None and option not in hull_options[args.hull]:
            raise ValueError(f"{option} is for --hull {next(h for h, o in hull_options.items() if option in o)}, "
                             f"not --hull {args.hull}")
    if args.hull == "mesh":
        if args.mesh is None:
            raise ValueError("--hull mesh needs --mesh FILE")
        if not args.mesh.is_file():
            raise ValueError(f"--mesh {str(args.mesh)!r}: no such file")
        extra = [o for o in ("--length", "--beam", "--draft") if given[o] is not None]
        if extra:
            raise ValueError(f"{extra[0]} is not used with --hull mesh: the mesh's bounding box gives the main dimensions")
    else:
        missing = [o for o in ("--length", "--beam", "--draft") if given[o] is None]
        if missing:
            raise ValueError(f"--hull {args.hull} needs {', '.join(missing)} (m)")
    w, heads = np.asarray(args.frequencies, dtype=float), np.asarray(args.headings, dtype=float)
    if np.any(w <= 0) or np.any(np.diff(w) <= 0):
        raise ValueError(f"--frequencies must be positive and strictly increasing (rad/s), got {args.frequencies}")
    if np.any((heads < 0) | (heads >= 360)) or np.any(np.diff(heads) <= 0):
        raise ValueError(f"--headings must be strictly increasing and in [0, 360) deg, got {args.headings}")
    if args.gyradii is not None and (len(args.gyradii) != 3 or min(args.gyradii) <= 0):
        raise ValueError(f"--gyradii must be three positive numbers K44,K55,K66 (m), got {args.gyradii}")
    if args.out.suffix.lower() != ".json":
        raise ValueError(f"--out must end in .json (the plain format), got {str(args.out)!r}")
    from ship_env.vessels import bem

    try:
        bem.require_capytaine()
    except ImportError as error:
        raise MissingExtraError(f"ship-env vessel bem needs Capytaine, the bem extra: {_BEM_INSTALL} "
                                f"({error.__cause__ or error})".replace("\n", " ")) from error
    output_file(args.out)   # before the work: the file can be written there

    if args.hull == "wigley":
        panels = {k: v for k, v in (("panels_length", args.panels_length), ("panels_depth", args.panels_depth))
                  if v is not None}
        hull = bem.wigley_hull(args.length, args.beam, args.draft, **panels)
    elif args.hull == "box":
        hull = bem.box_barge(args.length, args.beam, args.draft, panel_size=args.panel_size)
    else:
        hull = bem.mesh_hull(args.mesh)
    radii = {} if args.gyradii is None else dict(zip(("roll_gyradius", "pitch_gyradius", "yaw_gyradius"),
                                                     args.gyradii))
    centre = {"gm": args.gm} if args.gm is not None else {"vcg": 0.0 if args.vcg is None else args.vcg}
    if sys.stderr.isatty():
        sys.stderr.write(f"solving {6 + heads.size} problems at each of {w.size} frequencies on "
                         f"{hull.nb_faces} panels...\n")
    db = bem.compute_database(hull, w, heads, name=args.name, **centre, **radii)
    db.write_json(args.out)
    meta = db.metadata
    summary = {"out": str(args.out), "name": db.name, "panels": hull.nb_faces, "frequencies": int(w.size),
               "headings_deg": heads.tolist(), "mass_kg": db.mass, "cog": db.cog.tolist(),
               "gm_transverse_m": meta["gm_transverse"], "gm_longitudinal_m": meta["gm_longitudinal"],
               "solve_seconds": meta["solve_seconds"]}
    if args.json:
        emit_json(summary)
    else:
        sys.stdout.write(f"wrote {args.out}: {db.name}, {hull.nb_faces} panels, {w.size} frequencies x "
                         f"{heads.size} headings, mass {db.mass:.4g} kg, GM {meta['gm_transverse']:.3g} m, "
                         f"solved in {meta['solve_seconds']:g} s\n")
    return 0
