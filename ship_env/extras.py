"""The optional dependency groups (extras) and the error raised when one is missing.

The core install (``pip install ship-motion-gym``) runs the envs, the predictors, the
studies and the rule-agent benchmark. Training and loading reinforcement-learning
agents needs the ``rl`` extra (stable-baselines3 and torch): the code that needs it
calls :func:`require_extra` first, which raises :class:`MissingExtraError`, one line
saying what to install, instead of a bare ``ModuleNotFoundError`` deep in a traceback.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence

from ship_env import DISTRIBUTION

__all__ = ["EXTRAS", "MissingExtraError", "require_extra"]

#: Extra name -> the top-level modules it provides (what :func:`require_extra` imports).
EXTRAS: dict[str, tuple[str, ...]] = {
    "rl": ("stable_baselines3", "torch"),
}


class MissingExtraError(ImportError):
    """An optional dependency group is not installed; the message (one line) says which
    and how to install it, e.g. ``train needs the rl extra: pip install "ship-motion-gym[rl]"``."""


def require_extra(extra: str, what: str, modules: Sequence[str] | None = None) -> None:
    """Import the modules of ``extra``; raise :class:`MissingExtraError` if one is missing.

    Parameters
    ----------
    extra
        The extra's name, a key of :data:`EXTRAS`.
    what
        What needs it, for the message (e.g. ``"train"``).
    modules
        The modules to import (default: all of the extra's).

    Raises
    ------
    MissingExtraError
        If one of the modules cannot be imported (the original error is its ``__cause__``).
    ValueError
        If ``extra`` is not one of :data:`EXTRAS`.
    """
    if extra not in EXTRAS:
        raise ValueError(f"extra = {extra!r} is not valid; choose one of {sorted(EXTRAS)}")
    for name in EXTRAS[extra] if modules is None else modules:
        try:
            importlib.import_module(name)
        except ImportError as error:
            raise MissingExtraError(
                f'{what} needs the {extra} extra ({", ".join(EXTRAS[extra])}): '
                f'pip install "{DISTRIBUTION}[{extra}]" (no module {name!r})') from error
