"""Export a motion group's continuous-time state-space model to a NumPy .npz file.

Keys: A (n, n) 1/s; B (n, 1), the input matrix for unit-intensity white noise;
C (p, n); output_names (p,), including wave_elevation and the group's motions;
state_names (n,); and the sea, speed and heading it was built for. With
--measure CH1,CH2: H (m, n), the measurement matrix of those channels; R (m, m),
the discrete measurement-noise covariance at step dt; dt (s); measured_names.
Anyone can then check the model with their own tools.
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

from agents.cli.args import (
    add_json_argument, add_sea_arguments, add_vessel_argument, check_noise, check_vessel_arg, emit_json,
    output_file, parse_channels, sea_from_args,
)

HELP = "write the continuous-time model (A, B, C, names, measurement matrices) to an .npz file"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ship-env export-model``."""
    from ship_env.vessels.catalog import DT, GROUPS, PAPERS_VESSEL

    parser.add_argument("--group", choices=tuple(GROUPS), default="heave-pitch",
                        help="which motion group (default heave-pitch)")
    add_vessel_argument(parser, PAPERS_VESSEL)
    parser.add_argument("--measure", default="full-state", metavar="full-state|CH1,CH2",
                        help="'full-state' (no measurement matrices) or measured channels, e.g. heave,pitch")
    parser.add_argument("--noise", type=float, default=None, metavar="SCALE",
                        help="measurement-noise scale for R (default: as ship-env predictability)")
    parser.add_argument("--dt", type=float, default=None, metavar="S", help=f"sampling step for R, s (default {DT:g})")
    add_sea_arguments(parser)
    parser.add_argument("--out", type=Path, required=True, metavar="FILE.npz", help="where to write the model")
    add_json_argument(parser, help="print a JSON summary on stdout and nothing else")


def run(args: argparse.Namespace) -> int:
    """``ship-env export-model``: build the group's model and write the .npz (atomically)."""
    import numpy as np

    from ship_env.simulate import MeasurementModel
    from ship_env.studies.predictability import LARGE_NOISE
    from ship_env.vessels.catalog import DT, build_model

    from agents.files import write_atomic

    if args.out.suffix != ".npz":
        raise ValueError(f"--out must end in .npz, got {str(args.out)!r}")
    output_file(args.out)  # before the work: the file can be written there
    vessel_name = check_vessel_arg(args.vessel)
    sea = sea_from_args(args)
    vessel = build_model(args.group, sea, args.speed, args.heading, vessel=vessel_name)
    model = vessel.linear
    arrays = {
        "A": model.A, "B": model.B, "C": model.C,
        "output_names": np.array(model.output_names), "state_names": np.array(model.state_names),
        "hs": np.float64(sea.hs), "peak_period": np.float64(sea.peak_period),
        "speed": np.float64(vessel.speed), "heading": np.float64(vessel.heading),
        "vessel": np.array(vessel_name),
    }
    measured = parse_channels(args.measure)
    if measured is not None:
        dt = DT if args.dt is None else args.dt
        if not (dt > 0 and np.isfinite(dt)):
            raise ValueError(f"--dt must be a positive number of seconds, got {args.dt}")
        noise = LARGE_NOISE if check_noise(args.noise) is None else args.noise
        unknown = [name for name in measured if name not in model.output_names]
        if unknown:
            raise ValueError(f"--measure: {unknown} are not outputs; choose from {list(model.output_names)}")
        measurement = MeasurementModel(channels=measured, dt=dt).scaled(noise)
        arrays.update(H=model.output_matrix(measured), R=measurement.noise_covariance(dt), dt=np.float64(dt),
                      measured_names=np.array(measured))
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    write_atomic(args.out, buffer.getvalue())
    summary = {
        "out": str(args.out), "states": model.n_states, "outputs": list(model.output_names),
        "measured": list(measured) if measured is not None else None,
    }
    if args.json:
        emit_json(summary)
    else:
        sys.stdout.write(f"wrote {args.out}: {model.n_states} states, outputs {', '.join(model.output_names)}\n")
    return 0
