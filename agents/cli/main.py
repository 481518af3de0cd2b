"""The ``ship-env`` command line: the parser, the dispatch, and how errors are reported.

Every subcommand that produces numbers accepts ``--json`` and then prints exactly
one JSON object on stdout. Bad arguments exit with status 2 and one line on
stderr, never a traceback; so does an output location that cannot be written, checked
before any work. Ctrl-C exits with status 130 and SIGTERM with 143, each with one line
on stderr; the outputs are then the previous complete set or the new one
(:class:`ship_env.files.atomic_directory`). Each subcommand is a module of this package with ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``, registered in ``SUBCOMMANDS``; its
docstring is the description its --help prints. The modules import what their options
need inside ``add_arguments`` and their heavy dependencies inside ``run``, and
:func:`main` adds only the options of the subcommand it runs, so ``ship-env --help``
stays fast.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from types import ModuleType
from typing import Sequence

from agents.cli import (benchmark, evaluate, export_model, forecast_benchmark, predict, predictability, sensitivity,
                        train, train_predictor, vessel)

#: Subcommand name -> its module, in the order ``ship-env --help`` lists them.
SUBCOMMANDS: dict[str, ModuleType] = {
    "predictability": predictability,
    "export-model": export_model,
    "sensitivity": sensitivity,
    "benchmark": benchmark,
    "train": train,
    "evaluate": evaluate,
    "vessel": vessel,
    "forecast-benchmark": forecast_benchmark,
    "predict": predict,
    "train-predictor": train_predictor,
}


class UsageError(Exception):
    """Bad input from the user: reported as one line on stderr, exit status 2."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C's KeyboardInterrupt (so the same clean-up runs): exit status 143."""


class _Version(argparse.Action):
    """--version: print ``ship-env VERSION`` (ship_env.__version__) and exit 0; ship_env loads only then."""

    def __init__(self, option_strings: Sequence[str], dest: str = argparse.SUPPRESS, **kwargs) -> None:
        super().__init__(option_strings, dest=dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        from ship_env import __version__

        sys.stdout.write(f"ship-env {__version__}\n")
        parser.exit(0)


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors as one line and exit status 2 (never a usage dump)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")


def build_parser(commands: Collection[str] | None = None) -> argparse.ArgumentParser:
    """The ``ship-env`` parser with one subparser per entry of ``SUBCOMMANDS``.

    Parameters
    ----------
    commands
        The subcommands whose options to add (None: all). The others are listed, with
        their help line, but parse no options.

    Returns
    -------
    argparse.ArgumentParser
        Reports bad arguments by raising :class:`UsageError`.
    """
    parser = _Parser(
        prog="ship-env",
        description="Ship-motion prediction for VTOL landing and crane transfer: models, forecasts, benchmarks.",
    )
    parser.add_argument("--version", action=_Version, help="print the version (ship-env VERSION) and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, module in SUBCOMMANDS.items():
        child = sub.add_parser(name, help=module.HELP, description=module.__doc__)
        if commands is None or name in commands:
            module.add_arguments(child)
        child.set_defaults(_run=module.run)
    return parser


#: The signal main's handlers received during the run (None: none), read by the error reporting.
_received: list[int] = []


@contextmanager
def _signals_raise() -> Iterator[None]:
    """SIGINT raises KeyboardInterrupt and SIGTERM :class:`Terminated`, and each is noted in
    ``_received``, for the duration (main thread only; the old handlers are restored).

    A signal left ignored (``nohup``, a background job) stays ignored.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame) -> None:
        _received.append(signum)
        raise Terminated() if signum == getattr(signal, "SIGTERM", None) else KeyboardInterrupt()

    previous = {}
    for name in ("SIGINT", "SIGTERM"):
        signum = getattr(signal, name, None)
        if signum is not None and signal.getsignal(signum) not in (None, signal.SIG_IGN):
            previous[signum] = signal.signal(signum, handler)
    try:
        yield
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old)


def _one_line(error: BaseException) -> str:
    """The first line of an error's message (its class name when it has none)."""
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


def _report(error: BaseException) -> int:
    """Say what stopped the run in one line on stderr; returns the exit status (re-raises
    what is not the user's or the system's doing: a bug shows its traceback)."""
    if isinstance(error, KeyboardInterrupt) or _received:
        # After a signal, whatever a library made of it (an ImportError from an extension
        # whose initialisation it cut short, ...) is the signal.
        terminated = isinstance(error, Terminated) or (_received and _received[0] == getattr(signal, "SIGTERM", None))
        print(f"ship-env: {'terminated' if terminated else 'interrupted'}", file=sys.stderr)
        return 143 if terminated else 130
    if isinstance(error, UsageError):
        print(_one_line(error), file=sys.stderr)
        return 2
    from ship_env.extras import MissingExtraError  # agents.training's: train, evaluate, benchmark --model

    if isinstance(error, (ValueError, TypeError, KeyError, FileNotFoundError, MissingExtraError)):
        # Bad values reach the models as ValueError/TypeError with the parameter named;
        # unusable output locations as ValueError naming the option (checked before the
        # work); a missing rl extra as MissingExtraError saying what to install.
        print(f"ship-env: error: {_one_line(error)}", file=sys.stderr)
        return 2
    if isinstance(error, OSError):  # the file system failed during the run (disk full, ...)
        where = f"{error.filename}: " if error.filename and str(error.filename) not in str(error) else ""
        print(f"ship-env: error: {where}{_one_line(error)}", file=sys.stderr)
        return 1
    raise error


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``ship-env`` on ``argv`` (default ``sys.argv[1:]``); returns the exit status.

    0 on success; 2 for bad arguments or values, an output location that cannot be
    written, or a missing optional extra (one line on stderr); 1 for another file-system
    error (one line); 130 when interrupted (Ctrl-C), 143 on SIGTERM (one line each).

    Called without ``argv`` (the ``ship-env`` script, ``python -m agents.cli``), main is
    the program: once it has its exit status it ignores SIGINT and SIGTERM, so a signal
    in the interpreter's last moments (its clean-up takes a fraction of a second) cannot
    kill a finished run or print a traceback. With ``argv`` (tests, other programs) the
    handlers are left as they were.
    """
    _received.clear()
    status = 130
    try:
        try:
            with _signals_raise():
                status = _main(argv)
        except SystemExit:  # --help, --version
            raise
        except BaseException as error:  # noqa: BLE001  _report re-raises what it does not report
            status = _report(error)
    except KeyboardInterrupt as stop:  # a second signal while the first was reported
        status = 143 if isinstance(stop, Terminated) else status
    if argv is None and threading.current_thread() is threading.main_thread():
        for name in ("SIGINT", "SIGTERM"):
            if hasattr(signal, name):
                signal.signal(getattr(signal, name), signal.SIG_IGN)
    return status


def _main(argv: Sequence[str] | None) -> int:
    """Parse ``argv`` and run the subcommand; errors propagate to :func:`main`'s reporting."""
    argv = list(sys.argv[1:] if argv is None else argv)
    # The first word that is not an option names the subcommand (the top level has no
    # option that takes a value): only its options are built.
    command = next((word for word in argv if not word.startswith("-")), None)
    parser = build_parser(commands=[command] if command in SUBCOMMANDS else [])
    args = parser.parse_args(argv)
    if getattr(args, "_run", None) is None:
        parser.print_help(sys.stderr)
        return 2
    return int(args._run(args) or 0)
