"""Sensitivity of the Kalman predictor to errors in the design sea (OTC 4388's sensitivity study).

A filter designed for the nominal sea (sea state 5, the papers' case for the
group, or the --sea-state/--hs/--peak-period/--heading/--speed overrides) runs on
true seas whose modal frequency is off by -40 % to +40 %, whose Hs is off by
-50 % to +100 %, whose heading is off by up to 45 deg, and on a double-peaked sea
(swell plus wind sea) with a single-peak against a double-peak design. Prints the
exact rms prediction error (% of the true sea's rms motion) at 2, 5 and 10 s, and
writes one PNG per parameter with --out.

With --adaptive it instead runs the on-line modal-frequency estimators and the
adaptive predictor on a sea 30 % off the nominal and on a slowly drifting sea,
and plots the estimates against the truth.
"""

from __future__ import annotations

import argparse
import json
import sys

from agents.cli.args import (
    add_json_argument, add_out_argument, add_sea_arguments, add_vessel_argument, check_vessel_arg, emit_json,
    output_directory, parse_channels, positive_float, positive_int, progress_bar, sea_from_args,
)

HELP = "rms prediction error vs errors in the design sea (modal frequency, Hs, heading, swell)"


def _owned(stem: str) -> tuple[str, ...]:
    """The files of --out for ``stem`` (sensitivity or adaptive), replaced as a set: the
    other study's files, and anyone's, in the same directory are kept."""
    return (f"{stem}.json", f"{stem}.md", f"{stem}_*.png")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ship-env sensitivity``."""
    from ship_env.studies.sensitivity import SWELL_HS, SWELL_PEAK_PERIOD
    from ship_env.vessels.catalog import GROUPS, PAPERS_VESSEL

    # The papers' studies are of the ship: its two motion groups, not the rig's or the pair's.
    ship_groups = tuple(g for g in GROUPS if g not in ("semisub", "relative"))
    parser.add_argument("--group", choices=ship_groups, default="heave-pitch",
                        help="which decoupled motion group (default heave-pitch)")
    parser.add_argument("--measure", default=None, metavar="CH1,CH2",
                        help="comma list of measured channels (default: the group's motions)")
    parser.add_argument("--noise", type=positive_float("--noise"), default=1.0, metavar="SCALE",
                        help="measurement-noise scale relative to the default sensor levels (default 1)")
    parser.add_argument("--swell-hs", type=positive_float("--swell-hs"), default=None, metavar="M",
                        help=f"swell Hs of the double-peaked true sea, m (default {SWELL_HS})")
    parser.add_argument("--swell-peak-period", type=positive_float("--swell-peak-period"), default=None,
                        metavar="S", help=f"swell peak period, s (default {SWELL_PEAK_PERIOD:g})")
    parser.add_argument("--adaptive", action="store_true",
                        help="run the on-line modal-frequency estimation / adaptive predictor study instead")
    parser.add_argument("--duration", type=positive_float("--duration"), default=None, metavar="S",
                        help="--adaptive: length of the constant-sea records, s (default 1200)")
    parser.add_argument("--records", type=positive_int("--records"), default=None,
                        help="--adaptive: number of records (default 8)")
    parser.add_argument("--seed", type=int, default=0, help="--adaptive: seed (default 0)")
    add_vessel_argument(parser, PAPERS_VESSEL)
    add_sea_arguments(parser)
    add_out_argument(parser, "sensitivity_*.png, .json and .md (or adaptive_*.png ... with --adaptive)")
    add_json_argument(parser)


def run(args: argparse.Namespace) -> int:
    """``ship-env sensitivity``: the mismatch study (or --adaptive), printed or --json, and --out files."""
    from ship_env.studies import sensitivity as study

    measured = None if args.measure is None else parse_channels(args.measure)
    if args.measure is not None and measured is None:
        raise ValueError("--measure: a sensitivity study needs measured channels, not 'full-state'")
    sea = sea_from_args(args)
    vessel = check_vessel_arg(args.vessel)
    if args.adaptive:
        if vessel != "dd963-papers":
            raise ValueError(f"--vessel {vessel}: --adaptive runs on the papers' DD-963 only (dd963-papers) for now")
        return _run_adaptive(args, sea, measured)
    if args.duration is not None or args.records is not None:
        raise ValueError("--duration and --records apply to --adaptive only (the study itself is exact theory)")
    swell_hs = study.SWELL_HS if args.swell_hs is None else args.swell_hs
    swell_tp = study.SWELL_PEAK_PERIOD if args.swell_peak_period is None else args.swell_peak_period
    with output_directory(args.out, _owned("sensitivity")) as tmp:  # checks --out now, swaps it in at the end
        with progress_bar("sensitivity", total=study.n_cases(), unit="case") as bar:
            result = study.sensitivity(group=args.group, sea=sea, speed=args.speed, heading=args.heading,
                                       measured=measured, noise=args.noise, swell_hs=swell_hs,
                                       swell_peak_period=swell_tp, progress=bar.update, vessel=vessel)
        payload = result.to_json()
        figures = lambda: {p: study.plot(payload, p) for p in study.PARAMETERS  # noqa: E731
                           if any(c["parameter"] == p for c in payload["cases"])}
        markdown = study.markdown_table(payload)
        _write(tmp, "sensitivity", payload, markdown, figures)
    return _report(args, "sensitivity", payload, markdown)


def _write(tmp, stem: str, payload: dict, markdown: str, figures) -> None:
    """The --out files into ``tmp`` (None: no --out): stem.json, stem.md, stem_NAME.png for
    figures() -> {NAME: Figure}."""
    if tmp is None:
        return
    from agents.files import save_figure_atomic, write_atomic

    write_atomic(tmp / f"{stem}.json", json.dumps(payload, indent=2) + "\n")
    write_atomic(tmp / f"{stem}.md", markdown)
    for name, figure in figures().items():
        save_figure_atomic(figure, tmp / f"{stem}_{name}.png", dpi=110)


def _report(args: argparse.Namespace, stem: str, payload: dict, markdown: str) -> int:
    """stdout: the JSON payload (--json) or the Markdown table and what --out holds."""
    if args.json:
        emit_json(payload)
    else:
        sys.stdout.write(markdown)
        if args.out is not None:
            sys.stdout.write(f"\nwrote {args.out}/{stem}_*.png, .json, .md\n")
    return 0


def _run_adaptive(args: argparse.Namespace, sea, measured) -> int:
    """``ship-env sensitivity --adaptive``: the on-line estimation / adaptive predictor study."""
    from ship_env.studies import adaptive as study

    if args.swell_hs is not None or args.swell_peak_period is not None:
        raise ValueError("--swell-hs/--swell-peak-period apply to the sensitivity study, not --adaptive")
    given = {"duration_s": args.duration, "n_records": args.records}  # None: the study's default
    with output_directory(args.out, _owned("adaptive")) as tmp:  # checks --out now, swaps it in at the end
        with progress_bar("adaptive", total=None, unit="run") as bar:
            payload = study.adaptive_study(group=args.group, sea=sea, speed=args.speed, heading=args.heading,
                                           measured=measured, noise=args.noise, seed=args.seed, progress=bar.update,
                                           **{k: v for k, v in given.items() if v is not None})
        markdown = study.adaptive_markdown(payload)
        _write(tmp, "adaptive", payload, markdown, lambda: study.adaptive_plots(payload))
    return _report(args, "adaptive", payload, markdown)
