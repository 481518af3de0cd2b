"""The recorded-motion CSV reader: the format, resampling, gaps, and every error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from predictors import Persistence
from ship_env.records import MIN_SAMPLES, MotionRecord, RecordError, parse_record, read_record, write_record


def csv_text(time: np.ndarray, columns: dict[str, np.ndarray]) -> str:
    lines = [",".join(["time", *columns])]
    for i, t in enumerate(time):
        cells = ["" if np.isnan(c[i]) else repr(float(c[i])) for c in columns.values()]
        lines.append(",".join([repr(float(t)), *cells]))
    return "\n".join(lines) + "\n"


def motion(n: int = 200, rate: float = 10.0) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    t = 5.0 + np.arange(n) / rate
    return t, {"heave": 0.8 * np.sin(0.6 * t), "pitch": 0.02 * np.cos(0.6 * t), "roll": 0.05 * np.sin(0.4 * t)}


def test_round_trip_through_a_file(tmp_path: Path):
    t, cols = motion()
    values = np.stack(list(cols.values()), axis=1)
    values[17, 1] = np.nan
    path = tmp_path / "run.csv"
    write_record(path, t, values, list(cols))
    rec = read_record(path)
    assert isinstance(rec, MotionRecord) and rec.channels == ("heave", "pitch", "roll")
    assert rec.dt == pytest.approx(0.1) and rec.native_dt == pytest.approx(0.1) and rec.source == str(path)
    np.testing.assert_allclose(rec.time, t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(rec.values, values, rtol=0, atol=1e-12)   # NaN where NaN
    assert rec.gap_fraction == pytest.approx(1 / values.size)
    np.testing.assert_array_equal(rec.column("roll"), rec.values[:, 2])
    with pytest.raises(KeyError, match="no channel 'yaw'"):
        rec.column("yaw")
    # The predictors take the values as they are.
    forecast = Persistence(rec.dt, rec.channels, [0.0, 1.0]).run(rec.values)
    assert forecast.mean.shape == (len(t), 2, 3)


def test_comments_blank_lines_spaces_and_channel_choice():
    text = "# vessel: test\n\ntime, roll ,heave\n0.0, 0.01, 1.0\n0.5,0.02,\n" + "".join(
        f"{0.5 * i}, 0.0, 0.0\n" for i in range(2, 12))
    rec = parse_record(text, channels=["heave", "roll"])
    assert rec.channels == ("heave", "roll")
    np.testing.assert_array_equal(rec.values[:2, 1], [0.01, 0.02])
    assert rec.values[0, 0] == 1.0 and np.isnan(rec.values[1, 0])


def test_resampling_is_linear_interpolation_to_dt():
    t = np.arange(0.0, 10.0, 0.05)                       # 20 Hz
    ramp = 0.3 + 0.1 * t                                 # interpolated exactly
    rec = parse_record(csv_text(t, {"heave": ramp}), dt=0.2)
    np.testing.assert_allclose(np.diff(rec.time), 0.2, rtol=1e-12)
    np.testing.assert_allclose(rec.values[:, 0], 0.3 + 0.1 * rec.time, rtol=1e-12)
    finer = parse_record(csv_text(t, {"heave": ramp}), dt=0.01)
    np.testing.assert_allclose(finer.values[:, 0], 0.3 + 0.1 * finer.time, rtol=1e-12)
    assert finer.time[-1] <= t[-1] + 1e-12 and finer.time[-1] > t[-1] - 0.01


def test_gaps_stay_gaps_and_do_not_spread_beyond_their_neighbours():
    t = np.arange(0.0, 4.0, 0.1)
    y = np.sin(t)
    y[10] = np.nan
    rec = parse_record(csv_text(t, {"heave": y}), dt=0.05)
    gap = np.isnan(rec.values[:, 0])
    # Samples 10 (t = 1.0) is missing: the resampled points in (0.9, 1.1) are gaps, none else.
    np.testing.assert_array_equal(rec.time[gap].round(6), [0.95, 1.0, 1.05])
    np.testing.assert_allclose(rec.values[18, 0], np.sin(0.9))   # the neighbour itself survives


def test_skipped_rows_are_gaps():
    t = np.concatenate([np.arange(0.0, 2.0, 0.1), np.arange(2.5, 4.0, 0.1)])   # rows 2.0-2.4 missing
    rec = parse_record(csv_text(t, {"heave": np.cos(t)}))
    gap = np.isnan(rec.values[:, 0])
    np.testing.assert_allclose(rec.time[gap], [2.0, 2.1, 2.2, 2.3, 2.4], atol=1e-9)
    assert rec.dt == pytest.approx(0.1)


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    return path


def good_rows(n: int = 20, start: float = 0.0) -> str:
    return "".join(f"{start + 0.1 * i:.1f},0.1,0.01\n" for i in range(n))


@pytest.mark.parametrize("text, words", [
    ("", ["empty", "no header"]),
    ("heave,pitch\n" + "0.1,0.01\n" * 20, ["no 'time' column", "['heave', 'pitch']"]),
    ("time,heave,pitch\n0.0,0.1,0.01\n0.2,0.1,0.01\n0.1,0.1,0.01\n" + good_rows(20, 1.0),
     ["line 4", "time 0.1 s is not after 0.2 s", "increase strictly"]),
    ("time,heave,pitch\n0.0,0.1,0.01\n0.0,0.1,0.01\n" + good_rows(20, 1.0), ["line 3", "increase strictly"]),
    ("time,heave,pitch\n" + good_rows(5) + "0.5,abc,0.01\n" + good_rows(10, 0.6),
     ["line 7", "column 'heave'", "'abc' is not a number", "empty cell"]),
    ("time,heave,pitch\n" + good_rows(5) + "0.5,0.1\n", ["line 7", "2 cells", "header has 3"]),
    ("time,heave,pitch\n" + good_rows(5), ["too short", "5 samples", f">= {MIN_SAMPLES}"]),
    ("time,heave,pitch\n0.0,0.1,0.01\n", ["too short", "1 data rows"]),
    ("time,heave,pitch\n" + "".join(f"{0.1 * i:.1f},0.1,{3.0 * (-1) ** i}\n" for i in range(20)),
     ["'pitch'", "3 > pi/2", "degrees", "pi/180"]),
    ("time,heave,roll\n" + "".join(f"{0.1 * i:.1f},0.1,{10.0 + i}\n" for i in range(20)),
     ["'roll'", "29 > pi/2", "degrees"]),
    ("time,heave\n" + "".join(f"{0.1 * i:.1f},{800.0 * (-1) ** i}\n" for i in range(20)),
     ["'heave'", "800", "mm or cm", "wants m"]),
    ("time,heave\n" + "".join(f"{100 * i},0.1\n" for i in range(20)),
     ["time step is 100", "ms", "convert it to s"]),
    ("time,heave\n" + "".join(f"{t:.2f},0.1\n" for t in np.r_[np.arange(0, 1, 0.1), 1.05 + np.arange(0, 1, 0.1)]),
     ["interval 0.15 s is not a multiple", "constant rate"]),
    ("time,heave,heave\n" + good_rows(20), ["['heave']", "more than once"]),
    ("time,,pitch\n" + good_rows(20), ["empty column name"]),
    ("time,heave,pitch\n" + good_rows(5) + ",0.1,0.01\n" + good_rows(10, 0.6), ["line 7", "time cell is empty"]),
    ("time,heave,pitch\n" + good_rows(5) + "0.5,inf,0.01\n" + good_rows(10, 0.6), ["line 7", "infinite"]),
    ("time\n" + "".join(f"{0.1 * i:.1f}\n" for i in range(20)), ["no channel columns"]),
])
def test_bad_files_raise_clear_errors(tmp_path: Path, text: str, words: list[str]):
    path = write(tmp_path, text)
    with pytest.raises(RecordError) as info:
        read_record(path)
    message = str(info.value)
    assert message.startswith(str(path))
    for word in words:
        assert word in message, (word, message)
    assert isinstance(info.value, ValueError)


def test_argument_errors(tmp_path: Path):
    path = write(tmp_path, "time,heave,pitch\n" + good_rows(50))
    with pytest.raises(RecordError, match=r"no column \['yaw'\] in the header; it has \['heave', 'pitch'\]"):
        read_record(path, channels=["heave", "yaw"])
    with pytest.raises(TypeError, match="channels must be a sequence of column names"):
        read_record(path, channels="heave")
    with pytest.raises(ValueError, match=r"dt = 0 is outside the valid range \(0, inf\)"):
        read_record(path, dt=0)
    with pytest.raises(RecordError, match=r"too short: 50 samples \(4.9 s\).*min_duration = 60 s"):
        read_record(path, min_duration=60.0)
    with pytest.raises(RecordError, match="cannot read the record"):
        read_record(tmp_path / "missing.csv")
    assert read_record(path, min_duration=4.9).values.shape == (50, 2)
