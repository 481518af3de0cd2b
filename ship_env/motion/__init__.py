"""The motion core: truth, measurements, Kalman filter and forecasts, batched over N envs.

``config`` says what to simulate (:class:`MotionConfig`, :class:`SeaRange`),
``designs`` builds and caches the per-sea matrices, ``bank`` the adaptive filter
bank, ``deck`` steps the batch (:class:`DeckMotion`).
"""

from ship_env.motion.config import (
    DEFAULT_HEADING,
    DEFAULT_HORIZONS,
    DEFAULT_SPEED,
    FILTER_DESIGNS,
    HOOKS,
    PREDICTORS,
    TRUTHS,
    MotionConfig,
    SeaRange,
)
from ship_env.motion.deck import DeckMotion

__all__ = [
    "DEFAULT_HEADING",
    "DEFAULT_HORIZONS",
    "DEFAULT_SPEED",
    "FILTER_DESIGNS",
    "HOOKS",
    "PREDICTORS",
    "TRUTHS",
    "DeckMotion",
    "MotionConfig",
    "SeaRange",
]
