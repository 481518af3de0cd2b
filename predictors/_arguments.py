"""Scalar and name arguments of the record predictors, checked in one message style.

``predictors`` must not import ``ship_env``, so it cannot use ``ship_env.checks``; the
messages follow the same pattern (the parameter, the value received, what is valid):

    TypeError:  <name> must be <kind>, got <value> (<type>)
    ValueError: <name> = <value> is outside the valid range <interval>
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

_NUMBER_TYPES = (int, float, np.integer, np.floating)


def _is_number(value: Any) -> bool:
    return isinstance(value, _NUMBER_TYPES) and not isinstance(value, (bool, np.bool_))


def real_in(name: str, value: Any, low: float, high: float = np.inf, *, low_open: bool = False) -> float:
    """``value`` as a float in ``[low, high]`` (``(low, high]`` with ``low_open``)."""
    if not _is_number(value):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    x = float(value)
    if not (np.isfinite(x) and (x > low if low_open else x >= low) and x <= high):
        left = "(" if low_open or np.isinf(low) else "["
        right = ")" if np.isinf(high) else "]"
        raise ValueError(f"{name} = {value!r} is outside the valid range {left}{low:g}, {high:g}{right}")
    return x


def integer_in(name: str, value: Any, low: int, high: float = np.inf) -> int:
    """``value`` as an int in ``[low, high]`` (bools and floats are refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    if not low <= value <= high:
        right = "inf)" if np.isinf(high) else f"{int(high)}]"
        raise ValueError(f"{name} = {value!r} is outside the valid range [{low}, {right}")
    return int(value)


def choice(name: str, value: Any, choices: Sequence[str]) -> str:
    """``value`` if it is one of the strings ``choices``."""
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, one of {list(choices)}; got {value!r} "
                        f"({type(value).__name__})")
    if value not in choices:
        raise ValueError(f"{name} = {value!r} is not valid; choose one of {list(choices)}")
    return value


def names(name: str, value: Any) -> tuple[str, ...]:
    """A non-empty sequence of distinct non-empty strings, as a tuple."""
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise TypeError(f"{name} must be a sequence of strings, got {value!r} ({type(value).__name__})")
    if len(value) == 0:
        raise ValueError(f"{name} must name at least one channel, got {list(value)!r}")
    for item in value:
        if not isinstance(item, str) or not item:
            raise TypeError(f"{name} must hold non-empty strings, got {item!r} in {list(value)!r}")
    if len(set(value)) != len(value):
        raise ValueError(f"{name} must be distinct, got {list(value)!r}")
    return tuple(value)


def horizon_steps(horizons: Any, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Horizons in s (each >= 0 and a multiple of dt) as (seconds (H,), steps (H,) ints)."""
    try:
        h = np.atleast_1d(np.asarray(horizons, dtype=float))
    except (TypeError, ValueError):
        raise TypeError(f"horizons must be a sequence of times in s, got {horizons!r}") from None
    if h.ndim != 1 or h.size == 0:
        raise ValueError(f"horizons must be a non-empty 1-D sequence of times in s, got {horizons!r}")
    if not np.all(np.isfinite(h)) or np.any(h < 0):
        raise ValueError(f"horizons = {h.tolist()} must be finite and in [0, inf) s")
    steps = np.rint(h / dt)
    # 1e-6 of a step: horizons typed in decimal (0.1 s steps) carry rounding, not intent.
    off = np.abs(h / dt - steps) > 1e-6
    if np.any(off):
        raise ValueError(f"horizons must be multiples of dt = {dt:g} s; {h[off].tolist()} are not")
    return h, steps.astype(int)
