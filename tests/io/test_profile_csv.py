"""CSV import/export of PSD tables and tone lists: round trips and bad rows by row and column."""

import pytest

from isolab.core import AccelerationPsd, Tone
from isolab.io import EXAMPLES_DIR, load_project
from isolab.io.profile_csv import (
    CsvError,
    psd_from_csv,
    psd_to_csv,
    read_psd_csv,
    read_tones_csv,
    tones_from_csv,
    tones_to_csv,
    write_psd_csv,
    write_tones_csv,
)
from isolab.io.schema import ToneModel


def test_psd_round_trip_is_exact(tmp_path):
    psd = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj").random().psd
    path = write_psd_csv(psd, tmp_path / "c130b.csv")
    text = path.read_text()
    assert text.splitlines()[0] == "frequency [Hz],psd [g^2/Hz]"
    back = read_psd_csv(path)
    assert back.as_pairs() == psd.as_pairs()
    assert back.grms() == psd.grms()
    odd = AccelerationPsd([0.1 / 3, 1 / 7, 10.0], [1e-7 / 3, 0.0, 2.5e-5])  # digits that need all 17
    assert psd_from_csv(psd_to_csv(odd)).as_pairs() == odd.as_pairs()


def test_tone_round_trip_with_labels_and_units(tmp_path):
    tones = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj").model.excitation.harmonic.tones
    path = write_tones_csv(tones, tmp_path / "tones.csv")
    assert path.read_text().splitlines()[0] == "frequency [Hz],acceleration [g],label"
    assert read_tones_csv(path) == list(tones)
    mixed = [ToneModel(frequency_hz=8.1, displacement_mm=1.0236), ToneModel(frequency_hz=32.4, acceleration_g=1.75)]
    text = tones_to_csv(mixed)
    assert text.splitlines() == ["frequency [Hz],acceleration [g],displacement [mm]", "8.1,,1.0236", "32.4,1.75,"]
    assert tones_from_csv(text) == mixed
    core = [Tone(10.0, 1.0), Tone.from_displacement(20.0, 2e-3)]
    back = tones_from_csv(tones_to_csv(core, labels=["a", ""]))
    assert back[0] == ToneModel(frequency_hz=10.0, acceleration_g=1.0, label="a")
    assert back[1].displacement_mm == pytest.approx(2.0, rel=1e-14) and back[1].label is None


def test_lenient_reading():
    text = "\ufeff# exported from a spreadsheet\nFrequency (Hz);PSD (g²/Hz)\n\n10;0,04\n2000;0,04\n"
    assert psd_from_csv(text).as_pairs() == [[10.0, 0.04], [2000.0, 0.04]]
    assert psd_from_csv("frequency_hz\tpsd_g2_per_hz\n10\t1e-3\n20\t2e-3\n").as_pairs() == [[10, 1e-3], [20, 2e-3]]
    assert tones_from_csv("frequency [Hz],displacement [mm]\n5,1\n")[0].displacement_mm == 1.0
    assert psd_from_csv("frequency [Hz],psd [g^2/Hz],\n10,1,\n20,1,\n").as_pairs() == [[10, 1], [20, 1]]


PSD_BAD = [
    ("frequency [Hz],psd [g^2/Hz]\n10,0.04\n20,abc\n", r"row 3, column 'psd \[g\^2/Hz\]': expected a number, got 'abc'"),
    ("frequency [Hz],psd [g^2/Hz]\n10,0.04\nx,0.1\n", r"row 3, column 'frequency \[Hz\]': expected a number"),
    ("frequency [Hz],psd [g^2/Hz]\n10,0.04\n20,\n", r"row 3, column 'psd \[g\^2/Hz\]': expected a number, got an empty cell"),
    ("frequency [Hz],psd [g^2/Hz]\n10,0.04\n10,0.05\n", r"row 3, column 'frequency \[Hz\]': frequencies must increase, got 10 Hz after 10 Hz"),
    ("frequency [Hz],psd [g^2/Hz]\n# c\n10,0.04\n5,0.05\n", r"row 4, column 'frequency \[Hz\]': frequencies must increase"),
    ("frequency [Hz],psd [g^2/Hz]\n10,0.04\n20,-0.01\n", r"row 3, column 'psd \[g\^2/Hz\]': level must be non-negative"),
    ("frequency [Hz],psd [g^2/Hz]\n0,0.04\n20,0.01\n", r"row 2, column 'frequency \[Hz\]': frequency must be positive"),
    ("frequency [Hz],psd [g^2/Hz]\n10,inf\n20,0.01\n", r"row 2, column 'psd \[g\^2/Hz\]': expected a finite number"),
    ("frequency [Hz],psd [g^2/Hz]\n10,0.04,7\n", r"row 2: expected 2 values \(frequency \[Hz\], psd \[g\^2/Hz\]\), got 3"),
    ("frequency [Hz],psd [g^2/Hz]\n10,0.04\n", r"expected at least 2 rows of breakpoints, got 1"),
    ("10,0.04\n20,0.04\n", r"row 1: expected a header row like 'frequency \[Hz\],psd \[g\^2/Hz\]' \(with units\)"),
    ("frequency,psd [g^2/Hz]\n10,0.04\n", r"row 1, column 1: header 'frequency' needs its unit; expected 'frequency \[Hz\]'"),
    ("frequency [Hz],psd [(m/s^2)^2/Hz]\n", r"row 1, column 2: header .* has the wrong unit"),
    ("frequency [Hz],level [g^2/Hz],acceleration [g]\n", r"row 1, column 3: column 'acceleration \[g\]' does not belong here"),
    ("frequency [Hz],frequency [Hz]\n", r"row 1, column 2: column 'frequency \[Hz\]' appears twice"),
    ("time [s],psd [g^2/Hz]\n", r"row 1, column 1: header 'time \[s\]' not understood"),
    ("", r"the file is empty"),
]


@pytest.mark.parametrize("text, match", PSD_BAD, ids=range(len(PSD_BAD)))
def test_bad_psd_rows_are_named(text, match):
    with pytest.raises(CsvError, match=match):
        psd_from_csv(text, "in.csv")


TONES_BAD = [
    ("frequency [Hz],acceleration [g]\n8.1,0.27\n32.4,x\n", r"row 3, column 'acceleration \[g\]': expected a number"),
    ("frequency [Hz],acceleration [g]\n8.1,-0.27\n", r"row 2, column 'acceleration \[g\]': amplitude must be non-negative"),
    ("frequency [Hz],displacement [mm]\n-8.1,1\n", r"row 2, column 'frequency \[Hz\]': frequency must be positive"),
    ("frequency [Hz],acceleration [g]\n8.1,0.27\n8.1,0.5\n", r"row 3, column 'frequency \[Hz\]': 8.1 Hz is already listed in row 2"),
    ("frequency [Hz],acceleration [g],displacement [mm]\n8.1,0.27,1.0\n", r"row 2: give exactly one amplitude"),
    ("frequency [Hz],acceleration [g],displacement [mm]\n8.1,,\n", r"row 2: give exactly one amplitude .* got 0"),
    ("frequency [Hz],label\n8.1,x\n", r"expected the columns"),
    ("frequency [Hz],acceleration [g]\n", r"expected at least one tone"),
    ("frequency [Hz],displacement [m]\n", r"header 'displacement \[m\]' has the wrong unit; expected 'displacement \[mm\]'"),
]


@pytest.mark.parametrize("text, match", TONES_BAD, ids=range(len(TONES_BAD)))
def test_bad_tone_rows_are_named(text, match):
    with pytest.raises(CsvError, match=match):
        tones_from_csv(text, "tones.csv")


def test_messages_name_the_file(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("frequency [Hz],psd [g^2/Hz]\n10,1\n5,1\n")
    with pytest.raises(CsvError, match=r"bad.csv: row 3"):
        read_psd_csv(path)
    with pytest.raises(CsvError, match="no such file"):
        read_tones_csv(tmp_path / "missing.csv")
    assert issubclass(CsvError, ValueError)
