"""The ``ship-env`` command line (console script ``ship-env = "agents.cli:main"``).

``main`` and the parser are in :mod:`agents.cli.main`, the helpers the subcommands share
in :mod:`agents.cli.args`, and each subcommand in a module of its own
(:mod:`agents.cli.benchmark`, ``evaluate``, ``export_model``, ``predictability``,
``sensitivity``, ``train``). Here ``agents.cli.main`` is the function; take the module's
other names with ``from agents.cli.main import build_parser, SUBCOMMANDS``.
"""

import signal as _signal


def _quiet_while_importing() -> dict:
    """Until :func:`main` takes over, Ctrl-C (SIGTERM) during this package's import exits
    130 (143) with one line instead of a traceback; returns the handlers to restore."""
    import os
    import sys

    def stop(signum, frame) -> None:
        sys.stderr.write("ship-env: interrupted\n" if signum == _signal.SIGINT else "ship-env: terminated\n")
        sys.stderr.flush()
        os._exit(128 + signum)  # nothing to clean up yet

    previous = {}
    for name in ("SIGINT", "SIGTERM"):
        signum = getattr(_signal, name, None)
        current = None if signum is None else _signal.getsignal(signum)
        if current is _signal.default_int_handler or current == _signal.SIG_DFL:
            try:
                previous[signum] = _signal.signal(signum, stop)
            except ValueError:  # not the main thread
                pass
    return previous


_previous = _quiet_while_importing()
try:
    from agents.cli.main import main
finally:
    for _signum, _handler in _previous.items():
        _signal.signal(_signum, _handler)
    del _previous

__all__ = ["main"]
