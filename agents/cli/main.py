"""The ``ship-env`` command line: the parser, the dispatch, and how errors are reported.

Every subcommand that produces numbers accepts ``--json`` and then prints exactly
one JSON object on stdout. Bad arguments exit with status 2 and one line on
stderr, never a traceback. Each subcommand is a module of this package with ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``, registered in ``SUBCOMMANDS``; its
docstring is the description its --help prints. The modules import what their options
need inside ``add_arguments`` and their heavy dependencies inside ``run``, and
:func:`main` adds only the options of the subcommand it runs, so ``ship-env --help``
stays fast.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Collection
from types import ModuleType
from typing import Sequence

from agents.cli import benchmark, evaluate, export_model, predictability, sensitivity, train

#: Subcommand name -> its module, in the order ``ship-env --help`` lists them.
SUBCOMMANDS: dict[str, ModuleType] = {
    "predictability": predictability,
    "export-model": export_model,
    "sensitivity": sensitivity,
    "benchmark": benchmark,
    "train": train,
    "evaluate": evaluate,
}


class UsageError(Exception):
    """Bad input from the user: reported as one line on stderr, exit status 2."""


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
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, module in SUBCOMMANDS.items():
        child = sub.add_parser(name, help=module.HELP, description=module.__doc__)
        if commands is None or name in commands:
            module.add_arguments(child)
        child.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``ship-env`` on ``argv`` (default ``sys.argv[1:]``); returns the exit status.

    0 on success, 2 for bad arguments or values (one line on stderr), 130 when interrupted.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    # The first word that is not an option names the subcommand (the top level has no
    # option that takes a value): only its options are built.
    command = next((word for word in argv if not word.startswith("-")), None)
    parser = build_parser(commands=[command] if command in SUBCOMMANDS else [])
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
