"""A recorded motion as the truth: measured ship motion replayed into the envs (``truth="recorded"``).

:class:`RecordedMotion` has the motion core's interface (:class:`~ship_env.motion.DeckMotion`'s
``true_now``, ``measured_now``, ``forecast_mean``, ``forecast_std``, ``true_future``,
``previous_true``, ``sea_params``, ``reset``, ``step``), so both envs run on it unchanged
and agents can be evaluated on measured motion.

**The records.** ``config.record`` is one motion CSV or a folder of them (``*.csv``,
sorted by name), in the format of :mod:`ship_env.records` (docs/records.md), resampled
to ``config.dt``. Each must hold ``heave``, ``pitch`` and ``roll`` and every
``config.measured`` channel. Gaps (empty cells) are filled by linear interpolation
between the neighbouring samples (a truth cannot have holes); leading and trailing gap
rows are dropped. A record must be at least the warm-up plus ``EPISODE_SPAN_S`` plus
the longest horizon long.

**The truth** is the record: the task point's ``z = heave - x pitch + y roll`` (m),
``vz`` its central difference (m/s; one-sided at the record's ends), roll and pitch as
recorded (rad). A recording is a measurement, so its sensor noise is in this truth; the
measurement the agent observes is the same record (``measured_now`` = the recorded
channels now): ``noise_scale`` adds nothing.

**Episodes** start at seeded random offsets: each env's generator draws a record
(weighted by how many starts it has) and a start uniformly among those that leave the
warm-up before and ``EPISODE_SPAN_S`` plus the longest horizon after. The warm-up is
``WARMUP_S``, or with the Kalman predictor three of its filter's slowest time constants
if longer (the replayed filter starts from a zero state at the record's start, and that
start has decayed to 5 % by then; the DD-963's filter in sea state 5: 79 s, so 237 s). An episode that outlasts the span runs on into the record, and
past the record's end wraps to its start (a jump in the motion; the envs' registered
waiting limit, 60 s, stays well inside the span).

**The forecasts**: ``predictor="kalman"`` runs the vessel model's steady-state Kalman
filter (``filter_design`` "true": designed for the config's ``sea``, the sea the
operator states; "nominal": for ``nominal_sea``) over each whole record once, at
construction, and serves its forecasts of z, vz, roll, pitch and its Riccati std;
"oracle" the record's own future (std 0); "none" zeros.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ship_env.motion.config import MotionConfig
from ship_env.motion.field import QUANTITIES, check_active, check_motion_args, reset_rows

__all__ = ["EPISODE_SPAN_S", "RecordedMotion", "WARMUP_S", "WARMUP_TIME_CONSTANTS", "load_records", "model_filter"]

#: Least record before an episode's start, s (more with a slow filter: the module docstring).
WARMUP_S = 60.0
#: Slowest filter time constants the warm-up spans: the zero start decays to e^-3 = 5 %.
WARMUP_TIME_CONSTANTS = 3.0
#: Record an episode's start leaves after it, s: the envs' 60 s waiting limit and the
#: descent or lift after a commitment, with room to spare.
EPISODE_SPAN_S = 120.0
#: The channels the truth is made of.
SHIP_CHANNELS = ("heave", "pitch", "roll")


def load_records(source: str | Path, dt: float, channels: Sequence[str]) -> list[Any]:
    """The motion records (:class:`ship_env.records.MotionRecord`) in a CSV or a folder of CSVs.

    Read with :func:`ship_env.records.read_record` at ``dt`` s, keeping ``channels`` in
    this order; ValueError for a folder without CSVs or a path that does not exist, and
    :class:`~ship_env.records.RecordError` (a ValueError) naming the file for a bad one.
    """
    from ship_env.records import read_record

    path = Path(source)
    if path.is_dir():
        files = sorted(p for p in path.iterdir() if p.suffix.lower() == ".csv" and p.is_file())
        if not files:
            raise ValueError(f"record = {str(source)!r}: the folder holds no .csv motion records")
    elif path.is_file():
        files = [path]
    else:
        raise ValueError(f"record = {str(source)!r}: no such file or folder")
    return [read_record(f, dt=dt, channels=tuple(channels)) for f in files]


def _filled(values: np.ndarray, where: str) -> np.ndarray:
    """(T', m) values with leading/trailing gap rows dropped and inner gaps interpolated linearly."""
    measured = np.all(np.isfinite(values), axis=1)
    if not measured.any():
        raise ValueError(f"{where}: every row has a gap")
    first, last = np.flatnonzero(measured)[[0, -1]]
    values = values[first:last + 1].copy()
    t = np.arange(len(values))
    for j in range(values.shape[1]):
        ok = np.isfinite(values[:, j])
        if not ok.all():
            values[~ok, j] = np.interp(t[~ok], t[ok], values[ok, j])
    return values


def model_filter(config: MotionConfig, outputs: Sequence[str], sea: Any | None = None) -> Any:
    """The vessel model's steady-state :class:`~predictors.forecast.KalmanPredictor` for config's point.

    Designed for ``sea`` (default ``config.sea``) at config's heading and speed, measuring
    ``config.measured`` with the sensors' default noise (the motion core's filter noise);
    forecasts the named vessel outputs (``ship_env.motion.designs.point_names`` for the
    point's z, vz, roll, pitch) at ``config.horizons``.
    """
    from predictors.forecast import KalmanPredictor
    from ship_env.motion.designs import DesignCache

    cache = DesignCache(config)
    model = cache.model((config.sea if sea is None else sea, float(config.speed), float(config.heading)))
    return KalmanPredictor(model.A, model.B @ model.B.T, model.output_matrix(config.model_measured),
                           cache.R_filter, config.dt, model.output_matrix(tuple(outputs)), config.horizons,
                           output_names=tuple(outputs))


class RecordedMotion:
    """N envs' deck motion replayed from records (module docstring): the motion core's interface.

    Parameters
    ----------
    config : ``truth="recorded"`` with ``record`` a CSV or a folder of CSVs.
    n_envs : N.
    """

    QUANTITIES = QUANTITIES

    def __init__(self, config: MotionConfig, n_envs: int) -> None:
        from ship_env.motion.designs import point_names

        N = check_motion_args(config, n_envs)
        if config.truth != "recorded" or config.record is None:
            raise ValueError("RecordedMotion needs truth = 'recorded' and a record")
        self.config = config
        self.n_envs = N
        self.dt = config.dt
        self._steps = np.asarray(config.horizon_steps, dtype=int)
        channels = tuple(dict.fromkeys(SHIP_CHANNELS + tuple(config.measured)))
        records = load_records(config.record, config.dt, channels)
        x, y = config.point
        self._truth: list[np.ndarray] = []        # per record (T, 4): z, vz, roll, pitch
        self._measured: list[np.ndarray] = []     # per record (T, m)
        self._mean: list[np.ndarray] = []         # per record (T, H, 4)
        self._std: list[np.ndarray] = []
        self.sources = [r.source for r in records]
        kalman, warmup = None, WARMUP_S
        if config.predictor == "kalman":
            sea = config.sea if config.filter_design == "true" else config.nominal_sea
            from predictors import KalmanAdapter

            design = model_filter(config, point_names(), sea)
            warmup = max(WARMUP_S, WARMUP_TIME_CONSTANTS * design.time_constant)
            kalman = KalmanAdapter(design, config.measured, QUANTITIES)
        elif config.predictor not in ("none", "oracle"):
            raise ValueError(f"predictor = {config.predictor!r} is not available with truth = 'recorded': use "
                             "'kalman', 'oracle' or 'none'")
        #: Record before an episode's start, s.
        self.warmup_s = float(warmup)
        self._warm = int(np.ceil(warmup / self.dt - 1e-9))
        need = self._warm + int(round(EPISODE_SPAN_S / self.dt)) + int(self._steps[-1]) + 1
        for record in records:
            values = _filled(record.values, record.source)
            if len(values) < need:
                raise ValueError(f"{record.source}: {len(values) * self.dt:g} s of record; truth = 'recorded' needs "
                                 f">= {need * self.dt:g} s ({self.warmup_s:g} s before an episode, {EPISODE_SPAN_S:g} s "
                                 "after it and the longest horizon)")
            heave, pitch, roll = (values[:, channels.index(c)] for c in SHIP_CHANNELS)
            z = heave - x * pitch + y * roll
            truth = np.column_stack([z, np.gradient(z, self.dt), roll, pitch])
            measured = values[:, [channels.index(c) for c in config.measured]]
            T, H = len(values), len(self._steps)
            if kalman is not None:
                mean, std = kalman.run(measured)
            elif config.predictor == "oracle":
                mean, std = self._gather(truth, np.arange(T)), np.zeros((T, H, 4))
            else:
                mean, std = np.zeros((T, H, 4)), np.zeros((T, H, 4))
            self._truth.append(truth)
            self._measured.append(measured)
            self._mean.append(mean)
            self._std.append(std)
        self._starts = np.array([len(t) - need + 1 for t in self._truth])    # valid starts per record
        self.record_index = np.zeros(N, dtype=int)   # which record each env replays
        self.time_index = np.full(N, self._warm)     # its sample now
        s = config.sea
        self.sea_params = np.tile([s.hs, s.peak_period, float(config.heading), float(config.speed)], (N, 1))
        self.true_now = np.zeros((N, 4))
        self.previous_true = np.zeros((N, 4))
        self.measured_now = np.zeros((N, len(config.measured)))
        self.forecast_mean = np.zeros((N, H, 4))
        self.forecast_std = np.zeros((N, H, 4))
        self._refresh(np.arange(N))

    def _gather(self, truth: np.ndarray, t: np.ndarray) -> np.ndarray:
        """(len(t), H, 4) truth at t + horizons, wrapping past the record's end."""
        return truth[(t[:, None] + self._steps[None, :]) % len(truth)]

    @property
    def true_future(self) -> np.ndarray:
        """(N, H, 4) the recorded QUANTITIES at now + horizons (a fresh gather)."""
        out = np.empty((self.n_envs, len(self._steps), 4))
        for i in range(self.n_envs):
            out[i] = self._gather(self._truth[self.record_index[i]], self.time_index[i:i + 1])[0]
        return out

    def _refresh(self, idx: np.ndarray) -> None:
        for i in idx:
            r, t = self.record_index[i], self.time_index[i]
            T = len(self._truth[r])
            self.true_now[i] = self._truth[r][t % T]
            self.measured_now[i] = self._measured[r][t % T]
            self.forecast_mean[i] = self._mean[r][t % T]
            self.forecast_std[i] = self._std[r][t % T]

    def reset(self, rngs: Sequence[np.random.Generator], mask: np.ndarray | None = None) -> None:
        """New episodes for the masked envs: each draws a record and a start from its own generator."""
        idx = reset_rows(rngs, mask, self.n_envs)
        weights = self._starts / self._starts.sum()
        for i in idx:
            rng = rngs[i]
            r = int(rng.choice(len(self._starts), p=weights)) if len(self._starts) > 1 else 0
            self.record_index[i] = r
            self.time_index[i] = self._warm + int(rng.integers(self._starts[r]))
        self._refresh(idx)
        self.previous_true[idx] = self._truth_at(idx, -1)

    def _truth_at(self, idx: np.ndarray, offset: int) -> np.ndarray:
        return np.array([self._truth[self.record_index[i]][(self.time_index[i] + offset) % len(self._truth[
            self.record_index[i]])] for i in idx]).reshape(len(idx), 4)

    def step(self, active: np.ndarray | None = None) -> None:
        """Advance the active envs (default all) by dt along their records."""
        idx = np.arange(self.n_envs) if active is None else np.flatnonzero(check_active(active, self.n_envs))
        self.previous_true[idx] = self.true_now[idx]
        self.time_index[idx] += 1
        self._refresh(idx)
