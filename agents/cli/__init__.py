"""The ``ship-env`` command line (console script ``ship-env = "agents.cli:main"``).

``main`` and the parser are in :mod:`agents.cli.main`, the helpers the subcommands share
in :mod:`agents.cli.args`, and each subcommand in a module of its own
(:mod:`agents.cli.benchmark`, ``evaluate``, ``export_model``, ``predictability``,
``sensitivity``, ``train``). Here ``agents.cli.main`` is the function; take the module's
other names with ``from agents.cli.main import build_parser, SUBCOMMANDS``.
"""

from agents.cli.main import main

__all__ = ["main"]
