"""The ``ship-env`` command line.

Every subcommand that produces numbers accepts ``--json`` and then prints exactly
one JSON object on stdout. Bad arguments exit with status 2 and one line on
stderr, never a traceback. Subcommands register themselves in ``SUBCOMMANDS``;
each module keeps its own argument definitions and its ``run(args)``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from contextlib import contextmanager
from typing import Any, Callable, Iterator, Sequence

from agents.files import save_figure_atomic, write_atomic  # noqa: F401  (the commands' import path, until they move)


class UsageError(Exception):
    """Bad input from the user: reported as one line on stderr, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors as one line and exit status 2 (never a usage dump)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")


# ------------------------------------------------------------------ helpers
def _float_parser(name: str, positive: bool) -> Callable[[str], float]:
    """argparse type: a finite float (and > 0 when ``positive``), errors naming the option."""
    requirement = "a positive number" if positive else "a finite number"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be {requirement}, got {text!r}") from None
        if not math.isfinite(value) or (positive and value <= 0):
            raise argparse.ArgumentTypeError(f"{name} must be {requirement}, got {text!r}")
        return value

    return parse


def positive_float(name: str) -> Callable[[str], float]:
    return _float_parser(name, positive=True)


def finite_float(name: str) -> Callable[[str], float]:
    return _float_parser(name, positive=False)


def positive_int(name: str) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a whole number, got {text!r}") from None
        if value <= 0:
            raise argparse.ArgumentTypeError(f"{name} must be a positive whole number, got {text!r}")
        return value

    return parse


def add_sea_arguments(parser: argparse.ArgumentParser, defaults: dict[str, float] | None = None) -> None:
    """The one-sea overrides shared by every subcommand: --sea-state --hs --peak-period --heading --speed."""
    defaults = defaults or {}
    group = parser.add_argument_group("sea (defaults: sea state 5, the papers' case)")
    group.add_argument("--sea-state", type=int, default=None, metavar="CODE",
                       help="sea-state code 1-9 (sets Hs and peak period; default 5)")
    group.add_argument("--hs", type=positive_float("--hs"), default=None, metavar="M",
                       help="significant wave height, m (overrides --sea-state)")
    group.add_argument("--peak-period", type=positive_float("--peak-period"), default=None, metavar="S",
                       help="spectral peak period, s (overrides --sea-state)")
    group.add_argument("--heading", type=finite_float("--heading"), default=defaults.get("heading"),
                       metavar="DEG", help="wave heading relative to the ship, deg: 180 head, 90 beam, 0 following")
    group.add_argument("--speed", type=finite_float("--speed"), default=defaults.get("speed"), metavar="M/S",
                       help="ship speed, m/s")


def add_json_argument(parser: argparse.ArgumentParser) -> None:
    """--json: the one JSON object on stdout that every number-producing subcommand offers."""
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout and nothing else")


def sea_from_args(args: argparse.Namespace):
    """SeaState from --sea-state / --hs / --peak-period (ValueError on bad values)."""
    from ship_env.sea import SeaState

    base = SeaState.from_code(5 if args.sea_state is None else args.sea_state)
    hs = base.hs if args.hs is None else args.hs
    peak_period = base.peak_period if args.peak_period is None else args.peak_period
    return SeaState(hs=hs, peak_period=peak_period)


def parse_channels(text: str) -> tuple[str, ...] | None:
    """--measure: 'full-state' -> None, else a comma list of channel names."""
    if text.strip() == "full-state":
        return None
    channels = tuple(part.strip() for part in text.split(",") if part.strip())
    if not channels:
        raise ValueError(f"--measure must be 'full-state' or a comma list of channels, got {text!r}")
    return channels


@contextmanager
def progress_bar(desc: str, total: int | None = None, unit: str = "it") -> Iterator[Any]:
    """A tqdm progress bar on stderr (shown on a terminal, silent in logs); yields the bar."""
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=False, disable=None,
               mininterval=0.5, dynamic_ncols=True)
    try:
        yield bar
    finally:
        bar.close()


def emit_json(payload: dict[str, Any]) -> None:
    """The one JSON object a --json run prints on stdout."""
    sys.stdout.write(json.dumps(payload, allow_nan=False) + "\n")


# ------------------------------------------------------------- dispatching
def _subcommands() -> dict[str, Any]:
    """name -> module with ``add_arguments(parser)``, ``run(args) -> int`` and ``HELP``."""
    from agents import commands

    return commands.SUBCOMMANDS


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="ship-env",
        description="Ship-motion prediction for VTOL landing and crane transfer: models, forecasts, benchmarks.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, module in _subcommands().items():
        child = sub.add_parser(name, help=module.HELP, description=module.__doc__)
        module.add_arguments(child)
        child.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if getattr(args, "_run", None) is None:
            parser.print_help(sys.stderr)
            return 2
        return int(args._run(args) or 0)
    except UsageError as error:
        print(str(error).splitlines()[0], file=sys.stderr)
        return 2
    except (ValueError, TypeError, KeyError, FileNotFoundError) as error:
        # Bad values reach the models as ValueError/TypeError with the parameter named.
        message = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        print(f"ship-env: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ship-env: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
