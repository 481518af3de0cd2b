"""Argument checkers: one set for the whole package, one message style.

Every public constructor and keyword of :mod:`ship_env` checks its input here, so a
user's mistake fails at once with an error that names the parameter, the value
received and what is valid::

    TypeError:  <name> must be <kind>, got <value> (<type>)
    ValueError: <name> = <value> is outside the valid range [<low>, <high>]
    ValueError: <name> = <value> is not valid; choose one of [...]

Wrong *kinds* (a string where a number belongs) raise TypeError, wrong *values*
ValueError, as Python's own functions do.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = [
    "check_bounds",
    "check_choice",
    "check_count",
    "check_fixed_or_range",
    "check_flag",
    "check_point",
    "check_positive",
    "check_range",
    "check_real",
]

_REAL_TYPES = (int, float, np.integer, np.floating)


def _is_real(value: Any) -> bool:
    return not isinstance(value, (bool, np.bool_)) and isinstance(value, _REAL_TYPES)


def check_real(name: str, value: Any) -> float:
    """``value`` as a finite float.

    Raises
    ------
    TypeError
        If ``value`` is not a real number (bools are refused).
    ValueError
        If it is not finite.
    """
    if not _is_real(value):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    x = float(value)
    if not np.isfinite(x):
        raise ValueError(f"{name} = {value!r} must be finite")
    return x


def check_range(name: str, value: Any, low: float, high: float, *, low_open: bool = False) -> float:
    """``value`` as a float inside ``[low, high]`` (``(low, high]`` with ``low_open``)."""
    if not _is_real(value):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    x = float(value)
    inside = np.isfinite(x) and (x > low if low_open else x >= low) and x <= high
    if not inside:
        raise ValueError(f"{name} = {value!r} is outside the valid range {_interval(low, high, low_open)}")
    return x


def _interval(low: float, high: float, low_open: bool) -> str:
    """``[low, high]`` in interval notation; infinite ends are open and printed as ``inf``."""
    left = "(" if low_open or np.isinf(low) else "["
    right = ")" if np.isinf(high) else "]"
    return f"{left}{low:g}, {high:g}{right}"


def check_positive(name: str, value: Any, *, allow_zero: bool = False) -> float:
    """``value`` as a finite float > 0 (>= 0 with ``allow_zero``)."""
    return check_range(name, value, 0.0, np.inf, low_open=not allow_zero)


def check_count(name: str, value: Any, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum`` (bools and floats are refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer >= {minimum}, got {value!r} ({type(value).__name__})")
    if value < minimum:
        raise ValueError(f"{name} = {value!r} is outside the valid range [{minimum}, inf)")
    return int(value)


def check_choice(name: str, value: Any, choices: Sequence[str]) -> str:
    """``value`` if it is one of the strings ``choices``."""
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, one of {list(choices)}; got {value!r} ({type(value).__name__})")
    if value not in choices:
        raise ValueError(f"{name} = {value!r} is not valid; choose one of {list(choices)}")
    return value


def check_flag(name: str, value: Any) -> bool:
    """``value`` as a bool (only True or False, not 0 or 1)."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r} ({type(value).__name__})")
    return bool(value)


def check_bounds(name: str, value: Any, low: float, high: float) -> tuple[float, float]:
    """A ``(lo, hi)`` pair of numbers with ``low <= lo <= hi <= high``."""
    if not isinstance(value, (tuple, list, np.ndarray)):
        raise TypeError(f"{name} must be a (low, high) pair of numbers, got {value!r} ({type(value).__name__})")
    if len(value) != 2:
        raise ValueError(f"{name} = {value!r} must be a (low, high) pair of numbers")
    lo = check_range(f"{name}[0]", value[0], low, high)
    hi = check_range(f"{name}[1]", value[1], low, high)
    if lo > hi:
        raise ValueError(f"{name} = {value!r}: low {lo} is above high {hi}")
    return lo, hi


def check_fixed_or_range(name: str, value: Any, low: float, high: float, *,
                         low_open: bool = False) -> float | tuple[float, float]:
    """One number (fixed), or a ``(lo, hi)`` pair (a range to draw from), inside the valid range."""
    if isinstance(value, (tuple, list, np.ndarray)):
        if len(value) != 2:
            raise ValueError(f"{name} = {value!r}: give one number or a (low, high) pair")
        lo = check_range(f"{name}[0]", value[0], low, high, low_open=low_open)
        hi = check_range(f"{name}[1]", value[1], low, high, low_open=low_open)
        if lo > hi:
            raise ValueError(f"{name} = {value!r}: low {lo} is above high {hi}")
        return (lo, hi)
    return check_range(name, value, low, high, low_open=low_open)


def check_point(name: str, value: Any, half_length: float = np.inf,
                half_beam: float = np.inf) -> tuple[float, float]:
    """A point ``(x, y)`` in m from the CG, x forward, y to port.

    ``half_length`` and ``half_beam`` bound ``|x|`` and ``|y|``; the envs use them to
    catch typos, the vessel layer leaves them open.
    """
    if not isinstance(value, (tuple, list, np.ndarray)):
        raise TypeError(f"{name} must be an (x, y) pair in metres, got {value!r} ({type(value).__name__})")
    if len(value) != 2:
        raise ValueError(f"{name} = {value!r} must be an (x, y) pair in metres")
    x = check_range(f"{name}[0] (x, m forward of the CG)", value[0], -half_length, half_length)
    y = check_range(f"{name}[1] (y, m to port of the CG)", value[1], -half_beam, half_beam)
    return (x, y)
