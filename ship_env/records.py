"""Recorded ship motion: the CSV format, read into a record the predictors take.

The format (docs/records.md): a header row of column names, one of them ``time`` (s,
strictly increasing, conventionally first), the others channels (``heave`` m up,
``pitch`` rad bow down, ``roll`` rad starboard down, or any other name); one row per
sample at a constant rate; an empty cell (or ``nan``) is a missing sample (a gap);
lines starting with ``#`` are comments. :func:`read_record` checks it, resamples it
to ``dt`` by linear interpolation and returns a :class:`MotionRecord` whose
``values`` (T, m) go straight into a predictor's ``run``.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .checks import check_positive

__all__ = ["ANGLE_CHANNELS", "MIN_SAMPLES", "MotionRecord", "RecordError", "parse_record", "read_record",
           "write_record"]

#: Channels in rad whose |value| above pi/2 means the file is in degrees (a ship does not
#: pitch or roll past 90 deg).
ANGLE_CHANNELS = ("pitch", "roll")
#: |heave| above this, m, means the file is not in metres (mm, cm).
_MAX_HEAVE = 30.0
#: A native sample interval above this, s, means the time column is not in seconds (ms).
_MAX_STEP = 5.0
#: Fewest samples a record may have after resampling.
MIN_SAMPLES = 10
#: Jitter allowed in the time column, relative to the median interval: time stamps
#: rounded to the millisecond at 100 Hz still pass.
_JITTER = 0.1


class RecordError(ValueError):
    """A motion record that does not follow the format; the message says where and why."""


@dataclass(frozen=True)
class MotionRecord:
    """A recorded motion resampled to a constant interval.

    Attributes
    ----------
    time : (T,) sample times, s (the file's first time plus multiples of dt).
    values : (T, m) samples of the channels, their units (m, rad); NaN in gaps.
    channels : the m channel names, in the file's order.
    dt : sample interval, s.
    native_dt : the file's own (median) sample interval, s.
    source : where it was read from ("" for text).
    """

    time: np.ndarray
    values: np.ndarray
    channels: tuple[str, ...]
    dt: float
    native_dt: float
    source: str = ""

    def column(self, name: str) -> np.ndarray:
        """(T,) samples of one channel."""
        if name not in self.channels:
            raise KeyError(f"no channel {name!r} in this record; it has {list(self.channels)}")
        return self.values[:, self.channels.index(name)]

    @property
    def gap_fraction(self) -> float:
        """Share of the samples that are missing (NaN), 0..1."""
        return float(np.mean(np.isnan(self.values))) if self.values.size else 0.0


def read_record(path: str | Path, dt: float | None = None, channels: Sequence[str] | None = None,
                min_duration: float = 0.0) -> MotionRecord:
    """Read a motion CSV (docs/records.md), check it and resample it to ``dt``.

    Parameters
    ----------
    path : the CSV file.
    dt : sample interval of the result, s; default the file's own (median) interval.
        Resampling is linear interpolation between neighbouring samples; a sample of the
        result is a gap if either neighbour is, or if the file skips rows there (an
        interval over 1.5 times the native one). Going coarser does not low-pass filter.
    channels : the channels wanted, in this order; default every column but ``time``.
    min_duration : shortest acceptable record, s (after resampling it must also hold
        :data:`MIN_SAMPLES` samples).

    Raises
    ------
    RecordError
        (a ValueError) for an unreadable or empty file, a missing ``time`` or requested
        column, duplicate or empty column names, a row of the wrong length, a
        non-numeric cell, a time column with gaps, out of order or not at a constant
        rate, a record too short, or values that suggest wrong units (pitch or roll
        beyond pi/2: degrees; heave beyond 30 m: mm or cm; a time step over 5 s: ms).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordError(f"{path}: cannot read the record ({exc})") from None
    return parse_record(text, dt=dt, channels=channels, min_duration=min_duration, source=str(path))


def parse_record(text: str, dt: float | None = None, channels: Sequence[str] | None = None,
                 min_duration: float = 0.0, source: str = "") -> MotionRecord:
    """:func:`read_record` on the CSV's text (``source`` names it in errors)."""
    where = source or "record"
    if dt is not None:
        dt = check_positive("dt", dt)
    min_duration = check_positive("min_duration", min_duration, allow_zero=True)
    header, lines, rows = _table(text, where)
    if "time" not in header:
        raise RecordError(f"{where}: no 'time' column (s); the header has {header}")
    available = [name for name in header if name != "time"]
    if channels is None:
        channels = available
    else:
        if isinstance(channels, str):
            raise TypeError(f"channels must be a sequence of column names, got {channels!r}")
        missing = [name for name in channels if name not in available]
        if missing:
            raise RecordError(f"{where}: no column {missing} in the header; it has {available}")
        if not channels:
            raise RecordError(f"{where}: channels must name at least one column of {available}")
    if not available:
        raise RecordError(f"{where}: no channel columns beside 'time'; the header has {header}")
    table = _numbers(header, lines, rows, where)
    time = table[:, header.index("time")]
    values = table[:, [header.index(name) for name in channels]]
    native_dt = _check_time(time, lines, where)
    _check_units(values, tuple(channels), where)
    step = native_dt if dt is None else dt
    out_time = time[0] + step * np.arange(int(math.floor((time[-1] - time[0]) / step + 1e-9)) + 1)
    duration = out_time[-1] - out_time[0]
    if len(out_time) < MIN_SAMPLES or duration < min_duration:
        raise RecordError(f"{where}: too short: {len(out_time)} samples ({duration:g} s) at dt = {step:g} s; "
                          f"needs >= {MIN_SAMPLES} samples and >= min_duration = {min_duration:g} s")
    return MotionRecord(time=out_time, values=_resample(time, values, out_time, native_dt),
                        channels=tuple(channels), dt=float(step), native_dt=native_dt, source=source)


def write_record(path: str | Path, time: np.ndarray, values: np.ndarray, channels: Sequence[str]) -> None:
    """Write samples (T, m) at times (T,) s as a motion CSV; NaN become empty cells."""
    time = np.asarray(time, dtype=float)
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or values.shape != (len(time), len(channels)):
        raise ValueError(f"values must have shape ({len(time)}, {len(channels)}), got {values.shape}")
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["time", *channels])
    for t, row in zip(time, values):
        writer.writerow([repr(float(t)), *("" if np.isnan(v) else repr(float(v)) for v in row)])
    Path(path).write_text(out.getvalue(), encoding="utf-8")


def _table(text: str, where: str) -> tuple[list[str], list[int], list[list[str]]]:
    """Header names, the line number of each data row, and the rows' cells."""
    header: list[str] | None = None
    lines, rows = [], []
    for number, cells in enumerate(csv.reader(io.StringIO(text)), start=1):
        if not cells or (cells[0].lstrip().startswith("#")) or all(not c.strip() for c in cells):
            continue
        cells = [c.strip() for c in cells]
        if header is None:
            header = cells
            if any(not name for name in header):
                raise RecordError(f"{where}: line {number}: an empty column name in the header {header}")
            duplicated = sorted({name for name in header if header.count(name) > 1})
            if duplicated:
                raise RecordError(f"{where}: line {number}: columns {duplicated} appear more than once")
            continue
        if len(cells) != len(header):
            raise RecordError(f"{where}: line {number}: {len(cells)} cells, the header has {len(header)}")
        lines.append(number)
        rows.append(cells)
    if header is None:
        raise RecordError(f"{where}: empty: no header row")
    return header, lines, rows


def _numbers(header: list[str], lines: list[int], rows: list[list[str]], where: str) -> np.ndarray:
    """(rows, columns) floats; empty cells and 'nan' are NaN; other text is an error."""
    table = np.empty((len(rows), len(header)))
    for i, (number, cells) in enumerate(zip(lines, rows)):
        for j, cell in enumerate(cells):
            if not cell:
                table[i, j] = np.nan
                continue
            try:
                table[i, j] = float(cell)
            except ValueError:
                raise RecordError(f"{where}: line {number}, column {header[j]!r}: {cell!r} is not a number "
                                  "(a gap is an empty cell)") from None
            if math.isinf(table[i, j]):
                raise RecordError(f"{where}: line {number}, column {header[j]!r}: {cell!r} is infinite")
    return table


def _check_time(time: np.ndarray, lines: list[int], where: str) -> float:
    """The native (median) interval, s, after checking the time column."""
    if len(time) < 2:
        raise RecordError(f"{where}: too short: {len(time)} data rows; needs >= {MIN_SAMPLES}")
    if np.any(np.isnan(time)):
        i = int(np.flatnonzero(np.isnan(time))[0])
        raise RecordError(f"{where}: line {lines[i]}: the time cell is empty (only channels may have gaps)")
    step = np.diff(time)
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0])
        raise RecordError(f"{where}: line {lines[i + 1]}: time {time[i + 1]:g} s is not after "
                          f"{time[i]:g} s on line {lines[i]}: the time column must increase strictly")
    native = float(np.median(step))
    if native > _MAX_STEP:
        raise RecordError(f"{where}: the time step is {native:g}: over {_MAX_STEP:g} s suggests the time "
                          "column is not in seconds (ms?); convert it to s")
    # Whole multiples of the native step are rows the file skipped (gaps); anything else is
    # not a constant rate.
    multiple = step / native
    off = np.abs(multiple - np.rint(multiple)) > _JITTER
    if np.any(off):
        i = int(np.flatnonzero(off)[0])
        raise RecordError(f"{where}: line {lines[i + 1]}: interval {step[i]:g} s is not a multiple of the "
                          f"record's step {native:g} s: the samples must come at a constant rate")
    return native


def _check_units(values: np.ndarray, channels: tuple[str, ...], where: str) -> None:
    for j, name in enumerate(channels):
        column = values[:, j]
        peak = float(np.nanmax(np.abs(column))) if np.any(np.isfinite(column)) else 0.0
        if name in ANGLE_CHANNELS and peak > np.pi / 2:
            raise RecordError(f"{where}: column {name!r} reaches |{name}| = {peak:g} > pi/2: it looks like "
                              "degrees; the format wants rad (multiply by pi/180)")
        if name == "heave" and peak > _MAX_HEAVE:
            raise RecordError(f"{where}: column 'heave' reaches |heave| = {peak:g} > {_MAX_HEAVE:g}: it looks "
                              "like mm or cm; the format wants m")


def _resample(time: np.ndarray, values: np.ndarray, out_time: np.ndarray, native_dt: float) -> np.ndarray:
    """Linear interpolation of values (N, m) at out_time; gaps and skipped rows stay NaN."""
    right = np.clip(np.searchsorted(time, out_time, side="right"), 1, len(time) - 1)
    left = right - 1
    span = time[right] - time[left]
    weight = np.clip((out_time - time[left]) / span, 0.0, 1.0)[:, None]
    # A point within 1e-6 of a sample interval of a sample (the native grid, rebuilt as
    # t0 + k dt, differs from the file's times by rounding) is that sample: a gap beside
    # it must not leak into it.
    weight = np.where(weight < 1e-6, 0.0, np.where(weight > 1.0 - 1e-6, 1.0, weight))
    a, b = values[left], values[right]
    out = np.where(weight == 0.0, a, np.where(weight == 1.0, b, (1.0 - weight) * a + weight * b))
    skipped = (span > 1.5 * native_dt)[:, None] & (weight > 0.0) & (weight < 1.0)
    return np.where(skipped, np.nan, out)
