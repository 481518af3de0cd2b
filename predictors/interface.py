"""One interface for every record predictor: feed measurements, read forecasts with their std.

A predictor is built with the sample interval ``dt`` (s), the names of the measured
``channels`` (the columns of a record, e.g. ``("heave", "pitch", "roll")`` in m, rad,
rad) and the forecast ``horizons`` (s, each a multiple of dt, 0 allowed). Then:

- :meth:`Predictor.update` takes one sample ``y`` (m,) or n consecutive samples (n, m);
- :meth:`Predictor.forecast` returns the current forecast: mean and std (H, k) of the
  ``outputs`` (k channels, default all m) at each horizon;
- :meth:`Predictor.run` forecasts a whole record (T, m) from a fresh start: mean and std
  (T, H, k), row t issued after sample t for time t + h;
- :meth:`Predictor.truth` lines a record up with those forecasts: (T, H, k) true values
  at t + h (NaN past the record's end), so ``truth - mean`` are the forecast errors.

Gaps: a NaN in ``y`` is a missing sample (an empty cell of a recorded CSV). Every
predictor skips it (no update from it) and says what it holds meanwhile. A forecast it
cannot make yet (before its first fit, before the first sample) is NaN; so is a std it
cannot estimate yet.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from . import _arguments as args


class Forecast(NamedTuple):
    """Forecast means and error standard deviations, same shape, units of the channels."""

    mean: np.ndarray
    std: np.ndarray


class Predictor(ABC):
    """Base of the record predictors (see the module docstring for the protocol).

    Parameters
    ----------
    dt : sample interval, s (> 0).
    channels : names of the m measured channels, in the order of a sample's entries.
    horizons : (H,) forecast times, s, each >= 0 and a multiple of dt.
    outputs : names of the k forecast quantities; default the channels. Predictors
        that forecast measured channels take a subset of ``channels`` here.
    """

    def __init__(self, dt: float, channels: Sequence[str], horizons: Sequence[float] | np.ndarray,
                 outputs: Sequence[str] | None = None) -> None:
        self.dt = args.real_in("dt", dt, 0.0, low_open=True)
        self.channels = args.names("channels", channels)
        self.outputs = self.channels if outputs is None else args.names("outputs", outputs)
        self.horizons, self.horizon_steps = args.horizon_steps(horizons, self.dt)
        self.horizons.setflags(write=False)
        self.horizon_steps.setflags(write=False)
        #: Column of each output among the channels, or None where outputs are not channels.
        self.output_columns: np.ndarray | None = None
        if set(self.outputs) <= set(self.channels):
            self.output_columns = np.array([self.channels.index(o) for o in self.outputs])
        #: Samples fed since the last reset (gaps included).
        self.steps_seen = 0

    @property
    def n_channels(self) -> int:
        """m, the number of measured channels."""
        return len(self.channels)

    @property
    def n_outputs(self) -> int:
        """k, the number of forecast quantities."""
        return len(self.outputs)

    def _require_channel_outputs(self) -> np.ndarray:
        if self.output_columns is None:
            missing = [o for o in self.outputs if o not in self.channels]
            raise ValueError(f"outputs must be among channels {list(self.channels)}; "
                             f"{missing} are not")
        return self.output_columns

    def reset(self) -> None:
        """Forget every sample: back to the state right after construction."""
        self.steps_seen = 0
        self._reset()

    def update(self, y: np.ndarray | Sequence[float]) -> None:
        """Feed one sample (m,) or n consecutive samples (n, m); NaN entries are gaps."""
        for row in self._samples("y", y, allow_1d=True):
            self._step(row)
            self.steps_seen += 1

    @abstractmethod
    def forecast(self) -> Forecast:
        """Current forecast: mean and std, each (H, k), for times t + horizons."""

    def run(self, record: np.ndarray) -> Forecast:
        """Reset, then forecast after every sample of ``record`` (T, m): mean, std (T, H, k)."""
        samples = self._samples("record", record, allow_1d=False)
        self.reset()
        shape = (len(samples), len(self.horizons), self.n_outputs)
        mean, std = np.empty(shape), np.empty(shape)
        for t, row in enumerate(samples):
            self._step(row)
            self.steps_seen += 1
            mean[t], std[t] = self.forecast()
        return Forecast(mean, std)

    def truth(self, record: np.ndarray) -> np.ndarray:
        """(T, H, k): ``record[t + h]`` of each output, NaN where t + h is past the end."""
        columns = self._require_channel_outputs()
        samples = self._samples("record", record, allow_1d=False)[:, columns]
        T = len(samples)
        padded = np.concatenate([samples, np.full((int(self.horizon_steps.max()), len(columns)), np.nan)])
        return padded[np.arange(T)[:, None] + self.horizon_steps[None, :]]

    @abstractmethod
    def _reset(self) -> None:
        """Subclass state back to its start."""

    @abstractmethod
    def _step(self, y: np.ndarray) -> None:
        """Take one sample (m,) (NaN entries are gaps)."""

    def _samples(self, name: str, value: object, *, allow_1d: bool) -> np.ndarray:
        """``value`` as float (n, m) samples: NaN allowed (gaps), inf refused."""
        m = self.n_channels
        try:
            a = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be a numeric array of shape (n, {m}), got "
                            f"{type(value).__name__}") from None
        if allow_1d and a.ndim == 1:
            a = a[None]
        if a.ndim != 2 or a.shape[1] != m:
            want = f"({m},) or (n, {m})" if allow_1d else f"(T, {m})"
            raise ValueError(f"{name} must have shape {want} for channels {list(self.channels)}, "
                             f"got {np.shape(value)}")
        if np.any(np.isinf(a)):
            raise ValueError(f"{name} must not hold inf (NaN marks a gap)")
        return a


class PastErrors:
    """Rms error of the forecasts a rule has issued, scored as the truth arrives.

    Each step the rule's forecast (H, k) is stored; the sample at t then scores the
    forecast issued at t - h for each horizon h. ``std`` is the rms of all errors scored
    so far, per horizon and output (about zero, not about the errors' mean: the interval
    is centred on the forecast), NaN until one has been scored. Samples or forecasts that
    are NaN are not scored.
    """

    def __init__(self, horizon_steps: np.ndarray, n_outputs: int) -> None:
        self.horizon_steps = np.asarray(horizon_steps, dtype=int)
        self._length = int(self.horizon_steps.max()) + 1
        self._columns = np.arange(len(self.horizon_steps))
        self._issued = np.full((self._length, len(self.horizon_steps), n_outputs), np.nan)
        self._sum_sq = np.zeros((len(self.horizon_steps), n_outputs))
        self._count = np.zeros((len(self.horizon_steps), n_outputs), dtype=int)

    def reset(self) -> None:
        """Forget every forecast and error."""
        self._issued.fill(np.nan)
        self._sum_sq.fill(0.0)
        self._count.fill(0)

    def add(self, t: int, mean: np.ndarray, y: np.ndarray) -> None:
        """Store the forecast (H, k) issued at step t, then score past ones against y (k,)."""
        self._issued[t % self._length] = mean
        # Ring buffer of max(h) + 1 rows: the forecast issued at t - h is still there.
        issued = self._issued[(t - self.horizon_steps) % self._length, self._columns]
        err = y[None, :] - issued
        scored = np.isfinite(err) & (t - self.horizon_steps >= 0)[:, None]
        self._sum_sq += np.where(scored, err, 0.0) ** 2
        self._count += scored

    @property
    def count(self) -> np.ndarray:
        """(H, k) errors scored so far."""
        return self._count.copy()

    @property
    def std(self) -> np.ndarray:
        """(H, k) rms of the errors scored so far; NaN where none has been."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self._count > 0, np.sqrt(self._sum_sq / np.maximum(self._count, 1)), np.nan)
