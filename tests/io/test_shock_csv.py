"""CSV import/export of shock time histories: round trips, units, bad rows by row and column."""

import numpy as np
import pytest

from isolab.core.units import STANDARD_GRAVITY
from isolab.core.pulses import ShockPulse
from isolab.io.profile_csv import CsvError
from isolab.io.shock_csv import (
    pulse_from_csv,
    read_time_history_csv,
    time_history_from_csv,
    time_history_to_csv,
    write_time_history_csv,
)


def test_round_trip_is_exact(tmp_path):
    rows = [[0.0, 0.0], [0.1 / 3, 1 / 7], [0.05, -2.5e-5], [0.0625, 12.0]]  # digits that need all 17
    path = write_time_history_csv(rows, tmp_path / "pulse.csv")
    assert path.read_text().splitlines()[0] == "time [s],acceleration [g]"
    assert read_time_history_csv(path) == rows
    pulse = pulse_from_csv(path.read_text(), "measured")
    assert pulse.kind == "table" and pulse.time_history.tolist() == rows


@pytest.mark.parametrize("pulse", [
    ShockPulse("TPS", "terminal_peak_sawtooth", 20.0, 0.011),
    ShockPulse("IPS", "initial_peak_sawtooth", 20.0, 0.011),
    ShockPulse("TRAP", "trapezoid", 30.0, 0.011, 0.001, 0.002),
    ShockPulse("RECT", "trapezoid", 5.0, 0.004, 0.0, 0.0),
], ids=lambda p: p.name)
def test_piecewise_linear_pulses_export_exactly(pulse):
    table = pulse_from_csv(time_history_to_csv(pulse), "back")
    t = np.linspace(-0.001, 0.012, 2601)
    assert table.acceleration_g(t) == pytest.approx(pulse.acceleration_g(t), abs=1e-12)


def test_half_sine_exports_as_samples():
    pulse = ShockPulse("HS", "half_sine", 15.0, 0.011)
    rows = time_history_from_csv(time_history_to_csv(pulse, samples=101))
    assert len(rows) == 101 and rows[-1] == [0.011, 0.0]
    assert rows[50][1] == pytest.approx(15.0, rel=1e-15)


def test_lenient_reading_and_units():
    text = "\ufeff# from the test lab\nTime (ms);Acceleration (m/s²)\n\n0;0\n1,5;9,80665\n3;0\n"
    assert np.array(time_history_from_csv(text)) == pytest.approx(np.array([[0.0, 0.0], [0.0015, 1.0], [0.003, 0.0]]))
    assert time_history_from_csv("t_s\ta_g\n0\t1\n0.002\t2\n") == [[0.0, 1.0], [0.002, 2.0]]
    assert time_history_from_csv("time [s],acceleration [g],\n0,1,\n0.001,2,\n") == [[0.0, 1.0], [0.001, 2.0]]
    text = f"acceleration [m/s^2],time [s]\n{STANDARD_GRAVITY},0\n0,0.01\n"  # columns in any order
    assert time_history_from_csv(text) == [[0.0, 1.0], [0.01, 0.0]]


BAD = [
    ("", r"the file is empty"),
    ("0,1\n0.001,2\n", r"row 1: expected a header row like 'time \[s\],acceleration \[g\]' \(with units\)"),
    ("time,acceleration [g]\n0,1\n", r"row 1, column 1: header 'time' needs its unit"),
    ("time [h],acceleration [g]\n0,1\n", r"row 1, column 1: header 'time \[h\]' has an unknown unit"),
    ("speed [m/s],acceleration [g]\n0,1\n", r"row 1, column 1: header 'speed \[m/s\]' not understood"),
    ("time [s],time [ms]\n0,1\n", r"row 1, column 2: column 'time \[s\]' appears twice"),
    ("time [s]\n0\n", r"row 1: expected the columns"),
    ("time [s],acceleration [g]\n0,1\n0.001,abc\n", r"row 3, column 'acceleration \[g\]': expected a number, got 'abc'"),
    ("time [s],acceleration [g]\n0,1\n,2\n", r"row 3, column 'time \[s\]': expected a number, got an empty cell"),
    ("time [s],acceleration [g]\n0,1\n0.002,2\n0.002,3\n",
     r"row 4, column 'time \[s\]': times must increase, got 0.002 s after 0.002 s"),
    ("time [s],acceleration [g]\n-0.001,1\n0.002,2\n", r"row 2, column 'time \[s\]': the first time must be >= 0 s"),
    ("time [s],acceleration [g]\n0,1\n0.001,nan\n", r"row 3, column 'acceleration \[g\]': expected a finite number"),
    ("time [s],acceleration [g]\n0,1,7\n", r"row 2: expected 2 values \(time \[s\], acceleration \[g\]\), got 3"),
    ("time [s],acceleration [g]\n0,1\n", r"expected at least 2 rows below the header, got 1"),
]


@pytest.mark.parametrize("text, message", BAD)
def test_bad_rows_name_row_and_column(text, message):
    with pytest.raises(CsvError, match=message):
        time_history_from_csv(text, "pulse.csv")


def test_pulse_from_csv_scales_and_reports_the_source():
    pulse = pulse_from_csv("time [s],acceleration [g]\n0,0\n0.001,2\n0.003,-4\n", "m", peak_g=10.0)
    assert pulse.peak_g == 10.0 and pulse.time_history[:, 1].tolist() == [0.0, 5.0, -10.0]
    with pytest.raises(CsvError, match=r"zero.csv: shock pulse.peak_g: the time history is all zero"):
        pulse_from_csv("time [s],acceleration [g]\n0,0\n0.001,0\n", "z", "zero.csv", peak_g=1.0)


def test_missing_file(tmp_path):
    with pytest.raises(CsvError, match="no such file"):
        read_time_history_csv(tmp_path / "nope.csv")
