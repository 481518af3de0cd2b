"""What the subcommands share: argument types, the sea and --json options, progress, output.

argparse types raise ``argparse.ArgumentTypeError`` naming the option; checks that need
more than one option (or a subcommand's default) raise ValueError, which
:func:`agents.cli.main.main` reports as one line with exit status 2. This module imports
only the standard library at load time: what an option needs from ship_env or agents'
library is imported inside the function that adds it, so ``ship-env --help`` stays fast.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator

__all__ = [
    "add_env_argument", "add_json_argument", "add_out_argument", "add_sea_arguments",
    "check_noise", "emit_json", "finite_float", "number_list", "output_directory", "output_file", "parse_channels",
    "positive_float", "positive_int", "progress_bar", "sea_from_args", "sea_kwargs", "sea_state", "sea_state_list",
    "sea_state_range",
    "split_list",
]

# --------------------------------------------------------------------------- argparse types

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
    """argparse type for option ``name``: a finite number > 0."""
    return _float_parser(name, positive=True)


def finite_float(name: str) -> Callable[[str], float]:
    """argparse type for option ``name``: a finite number."""
    return _float_parser(name, positive=False)


def positive_int(name: str) -> Callable[[str], int]:
    """argparse type for option ``name``: a whole number > 0."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a whole number, got {text!r}") from None
        if value <= 0:
            raise argparse.ArgumentTypeError(f"{name} must be a positive whole number, got {text!r}")
        return value

    return parse


def split_list(name: str, text: str, what: str, sep: str = ",") -> list[str]:
    """The entries of option ``name``'s ``sep``-separated list ``text``, stripped.

    Raises ValueError naming the option and the empty entry (``'4,,5'``, ``'4,5,'``,
    ``''``): an empty entry is a typo, never dropped silently. ``what`` says what the
    entries are, for the message (e.g. ``"whole numbers"``).
    """
    parts = [part.strip() for part in text.split(sep)]
    for index, part in enumerate(parts, start=1):
        if not part:
            which = "the list is empty" if len(parts) == 1 else f"entry {index} of {len(parts)} is empty"
            raise ValueError(f"{name} {text!r}: {which}; give {what} separated by single {sep!r}")
    return parts


def number_list(name: str, kind: type = float) -> Callable[[str], list]:
    """argparse type for option ``name``: a comma list of numbers of ``kind`` (int or float), no empty entry."""
    what = "whole numbers" if kind is int else "numbers"

    def parse(text: str) -> list:
        try:
            parts = split_list(name, text, what)
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None
        try:
            return [kind(p) for p in parts]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a comma list of {what}, got {text!r}") from None

    return parse


def _sea_state_range() -> tuple[int, int]:
    """The sea states the command line accepts: ship_env.sea.state.SEA_STATES (1..9, no calm 0)."""
    from ship_env.sea.state import SEA_STATES

    return min(SEA_STATES), max(SEA_STATES)


def _check_sea_state(name: str, text: str) -> int:
    low, high = _sea_state_range()
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or not low <= value <= high:
        raise argparse.ArgumentTypeError(f"{name} must be a sea state {low}..{high} (0, a calm sea, has no waves "
                                         f"to model), got {text!r}")
    return value


def sea_state(name: str) -> Callable[[str], int]:
    """argparse type for option ``name``: a sea state 1..9 (the calm 0 is refused: no waves, no models)."""
    return lambda text: _check_sea_state(name, text)


def sea_state_list(name: str) -> Callable[[str], list[int]]:
    """argparse type for option ``name``: a comma list of sea states 1..9, no empty entry."""
    def parse(text: str) -> list[int]:
        low, high = _sea_state_range()
        try:
            parts = split_list(name, text, f"sea states {low}..{high}")
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None
        return [_check_sea_state(name, part) for part in parts]

    return parse


# --------------------------------------------------------------------------- shared options

def _fixed_or_range(name: str, low: float, high: float, unit: str,
                    low_open: bool = False) -> Callable[[str], float | tuple[float, float]]:
    """argparse type for option ``name``: one number (a fixed sea) or ``LOW,HIGH`` (a range
    drawn uniformly per episode), each inside [low, high] (``low_open``: (low, high]),
    LOW below HIGH; errors name the option, the value and the valid range."""
    valid = f"{'(' if low_open else '['}{low:g}, {high:g}] {unit}"

    def number(text: str, whole: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and (low < value if low_open else low <= value) and value <= high):
            raise argparse.ArgumentTypeError(f"{name} must be a number or LOW,HIGH in {valid}, got {whole!r}")
        return value

    def parse(text: str) -> float | tuple[float, float]:
        if "," not in text:
            return number(text.strip(), text)
        try:
            parts = split_list(name, text, f"LOW,HIGH in {valid}")
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None
        if len(parts) != 2:
            raise argparse.ArgumentTypeError(f"{name} takes one number or LOW,HIGH (two numbers), got {text!r}")
        lo, hi = (number(part, text) for part in parts)
        if not lo < hi:
            raise argparse.ArgumentTypeError(f"{name} {text!r}: LOW must be below HIGH (give one number for a "
                                             "fixed sea)")
        return (lo, hi)

    return parse


def sea_state_range(name: str) -> Callable[[str], tuple[int, int]]:
    """argparse type for option ``name``: sea states ``LOW-HIGH`` (or one ``CODE``), 1..9, LOW <= HIGH."""
    def parse(text: str) -> tuple[int, int]:
        low_text, dash, high_text = text.partition("-")
        low = _check_sea_state(name, low_text.strip() if dash else text)
        high = _check_sea_state(name, high_text.strip()) if dash else low
        if high < low:
            raise argparse.ArgumentTypeError(f"{name} {text!r}: the first sea state must not exceed the second "
                                             "(give LOW-HIGH, e.g. 4-7)")
        return low, high

    return parse


def add_sea_arguments(parser: argparse.ArgumentParser, defaults: dict[str, float] | None = None,
                      ranges: bool = False) -> None:
    """The one-sea overrides shared by every subcommand: --sea-state --hs --peak-period --heading --speed.

    Without them the sea is ship_env's default sea state (5, the papers' case). ``ranges``
    (``ship-env train``): --hs and --peak-period also take ``LOW,HIGH`` and --sea-states
    ``LOW-HIGH`` is added: random seas, each env drawing its own sea every episode
    (:func:`sea_kwargs` turns them into the envs' ``(low, high)`` keywords).
    """
    from ship_env.envs.config import DEFAULT_SEA_STATE
    from ship_env.sea.state import HS_RANGE, PEAK_PERIOD_RANGE

    defaults = defaults or {}
    group = parser.add_argument_group(f"sea (defaults: sea state {DEFAULT_SEA_STATE}, the papers' case)")
    group.add_argument("--sea-state", type=sea_state("--sea-state"), default=None, metavar="CODE",
                       help=f"sea-state code 1-9 (sets Hs and peak period; default {DEFAULT_SEA_STATE})")
    if ranges:
        group.add_argument("--sea-states", type=sea_state_range("--sea-states"), default=None, metavar="LOW-HIGH",
                           help="random seas: Hs and peak period drawn uniformly per env and episode between the "
                                "smallest and largest of these sea states' (e.g. 4-7: Hs 1.88-7.5 m, Tp 8.7-15 s)")
        group.add_argument("--hs", type=_fixed_or_range("--hs", *HS_RANGE, "m", low_open=True), default=None,
                           metavar="M|LOW,HIGH",
                           help="significant wave height, m, or a range drawn per episode (overrides --sea-state(s))")
        group.add_argument("--peak-period", type=_fixed_or_range("--peak-period", *PEAK_PERIOD_RANGE, "s"),
                           default=None, metavar="S|LOW,HIGH",
                           help="spectral peak period, s, or a range drawn per episode (overrides --sea-state(s))")
    else:
        group.add_argument("--hs", type=positive_float("--hs"), default=None, metavar="M",
                           help="significant wave height, m (overrides --sea-state)")
        group.add_argument("--peak-period", type=positive_float("--peak-period"), default=None, metavar="S",
                           help="spectral peak period, s (overrides --sea-state)")
    group.add_argument("--heading", type=finite_float("--heading"), default=defaults.get("heading"),
                       metavar="DEG", help="wave heading relative to the ship, deg: 180 head, 90 beam, 0 following")
    group.add_argument("--speed", type=finite_float("--speed"), default=defaults.get("speed"), metavar="M/S",
                       help="ship speed, m/s")


def add_json_argument(parser: argparse.ArgumentParser,
                      help: str = "print one JSON object on stdout and nothing else") -> None:  # noqa: A002
    """--json: the one JSON object on stdout that every number-producing subcommand offers."""
    parser.add_argument("--json", action="store_true", help=help)


def add_out_argument(parser: argparse.ArgumentParser, files: str, default: str = "") -> None:
    """--out DIR: the directory a subcommand writes ``files`` to (None if not given).

    ``default`` is said after the help line, e.g. " (default results/NAME)", when the
    subcommand writes somewhere without --out. The subcommand writes the directory
    through :func:`output_directory`.
    """
    parser.add_argument("--out", type=Path, default=None, metavar="DIR", help=f"write {files} here{default}")


def add_env_argument(parser: argparse.ArgumentParser, from_model: bool = False) -> None:
    """--env, one of the ship-env task ids (``agents.training.ENVS``).

    Parameters
    ----------
    parser
        The subcommand's parser.
    from_model
        Default None, meaning the env a model was trained on (``ship-env evaluate``),
        instead of ``agents.training.DEFAULT_ENV``.
    """
    from agents.training import DEFAULT_ENV, ENVS

    if from_model:
        parser.add_argument("--env", choices=ENVS, default=None, help="environment id (default: the model's)")
    else:
        parser.add_argument("--env", choices=ENVS, default=DEFAULT_ENV, help=f"environment id (default {DEFAULT_ENV})")


# --------------------------------------------------------------------------- reading the options

def add_vessel_argument(parser: argparse.ArgumentParser, default: str | None) -> None:
    """--vessel NAME|PATH: a preset (ship_env.vessels.presets.PRESETS) or a vessel file (.json, .mat).

    ``default`` None: the env's own default (ship_env.envs.config.DEFAULT_VESSEL).
    """
    from ship_env.envs.config import DEFAULT_VESSEL
    from ship_env.vessels.presets import PRESETS

    shown = default if default is not None else f"the env's, {DEFAULT_VESSEL}"
    parser.add_argument("--vessel", default=default, metavar="NAME|PATH",
                        help=f"the vessel: a preset ({', '.join(PRESETS)}) or a .json/.nc/.mat vessel file "
                             f"(default {shown}; `ship-env vessel list`)")


def add_world_argument(parser: argparse.ArgumentParser) -> None:
    """--world ideal|realistic (default: the env's, ship_env.envs.config.default_world)."""
    parser.add_argument("--world", choices=("ideal", "realistic"), default=None,
                        help="the world the env runs in: 'ideal' (the filter's model is the truth; the envs' "
                             "default) or 'realistic' (short-crested wave field through the exact response, sea "
                             "estimated on line, calibrated forecast std, hull vibration; docs/worlds.md)")


def world_of(env_kwargs: dict[str, Any]) -> str:
    """The world an env built with these keywords runs in."""
    from ship_env.envs.config import DEFAULT_VESSEL, default_world

    if env_kwargs.get("world") is not None:
        return str(env_kwargs["world"])
    vessel = env_kwargs.get("vessel") or ("dd963-papers" if env_kwargs.get("hook") == "semisub" else DEFAULT_VESSEL)
    return default_world(vessel, env_kwargs.get("hook", "fixed"))


def check_vessel_arg(text: str) -> str:
    """The --vessel value checked now (before any work): ValueError naming the option otherwise."""
    from ship_env.vessels.presets import check_vessel

    try:
        return check_vessel(text)
    except (TypeError, ValueError) as error:
        raise ValueError(f"--vessel: {error}") from None


def sea_from_args(args: argparse.Namespace):
    """SeaState from --sea-state / --hs / --peak-period (ValueError on bad values)."""
    from ship_env.envs.config import DEFAULT_SEA_STATE
    from ship_env.sea import SeaState

    base = SeaState.from_code(DEFAULT_SEA_STATE if args.sea_state is None else args.sea_state)
    hs = base.hs if args.hs is None else args.hs
    peak_period = base.peak_period if args.peak_period is None else args.peak_period
    return SeaState(hs=hs, peak_period=peak_period)


def sea_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    """Env keywords for the sea options that were given (the env's defaults otherwise).

    With :func:`add_sea_arguments`' ``ranges``, ``hs`` and ``peak_period`` may be
    ``(low, high)`` pairs (m, s): --sea-states LOW-HIGH spans the smallest to the largest
    Hs and peak period of those codes, and --hs / --peak-period override either.
    ValueError if --sea-state and --sea-states are both given."""
    from ship_env.sea import SeaState

    kwargs: dict[str, Any] = {}
    codes = getattr(args, "sea_states", None)
    ranged = any(isinstance(v, tuple) for v in (args.hs, args.peak_period))
    if codes is not None or ranged:
        if codes is not None and args.sea_state is not None:
            raise ValueError("give --sea-state (one sea) or --sea-states (random seas), not both")
        if codes is not None:
            seas = [SeaState.from_code(code) for code in range(codes[0], codes[1] + 1)]
            hs_span = (min(s.hs for s in seas), max(s.hs for s in seas))
            tp_span = (min(s.peak_period for s in seas), max(s.peak_period for s in seas))
        else:
            base = sea_from_args(argparse.Namespace(sea_state=args.sea_state, hs=None, peak_period=None))
            hs_span, tp_span = base.hs, base.peak_period
        pick = lambda given, span: span if given is None else given  # noqa: E731
        hs, tp = pick(args.hs, hs_span), pick(args.peak_period, tp_span)
        kwargs.update(hs=hs if not isinstance(hs, tuple) or hs[0] < hs[1] else hs[0],
                      peak_period=tp if not isinstance(tp, tuple) or tp[0] < tp[1] else tp[0])
    elif args.sea_state is not None or args.hs is not None or args.peak_period is not None:
        sea = sea_from_args(args)
        kwargs.update(hs=sea.hs, peak_period=sea.peak_period)
    if args.heading is not None:
        kwargs["heading"] = args.heading
    if args.speed is not None:
        kwargs["speed"] = args.speed
    return kwargs


def parse_channels(text: str) -> tuple[str, ...] | None:
    """--measure: 'full-state' -> None, else a comma list of channel names."""
    if text.strip() == "full-state":
        return None
    return tuple(split_list("--measure", text, "'full-state' or channel names"))


def check_noise(noise: float | None) -> float | None:
    """--noise as given: None (the subcommand's default) or a finite scale >= 0 (ValueError otherwise)."""
    if noise is not None and not (noise >= 0 and math.isfinite(noise)):
        raise ValueError(f"--noise must be a finite number >= 0, got {noise}")
    return noise


# --------------------------------------------------------------------------- output

def output_directory(path: Path | None, owned: tuple[str, ...], option: str = "--out"):
    """The set of files a subcommand writes to the directory ``path`` (from ``option``).

    ``with output_directory(args.out, OWNED) as tmp:`` checks the location at once
    (ValueError naming the option: exit 2 before any work), yields a fresh directory
    beside it to write the set into, and swaps it in as a whole when the block ends
    (``ship_env.files.atomic_directory``; ``owned`` are the set's file names, globs
    allowed: other files already in the directory are kept). ``path`` None (no --out):
    nothing is written, the context yields None.
    """
    from contextlib import nullcontext

    from ship_env.files import atomic_directory

    return nullcontext() if path is None else atomic_directory(path, owned=owned, name=option)


def output_file(path: Path, option: str = "--out") -> Path:
    """Check, before any work, that the file ``path`` (from ``option``) can be written (ValueError naming it)."""
    from ship_env.files import check_output_file

    return check_output_file(path, name=option)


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
