"""Report building blocks and unusual projects: no excitation, no limits, unsaved, many points."""

import subprocess
import sys

import pytest

from isolab.core import analyze
from isolab.io.project import parse_project
from isolab.report import build_pdf_report, write_csv_report
from isolab.report._text import csv_number, format_number, pretty
from isolab.report.figures import decade_label

from .test_csv_report import read
from .test_pdf_report import flat


@pytest.mark.parametrize("value, fmt, zero, text", [
    (-1e-17, ".5g", 1e-9, "0"), (-0.0, ".4f", 0.0, "0.0000"), (-0.00004, ".4f", 0.0, "0.0000"),
    (1.40278785, ".5g", 0.0, "1.4028"), (float("nan"), ".4g", 0.0, "n/a"), (float("inf"), ".4g", 0.0, "inf"),
    ("PASS", ".4g", 0.0, "PASS"), (None, ".4g", 0.0, ""), (12.5, "+.1f", 0.0, "+12.5"),
])
def test_format_number(value, fmt, zero, text):
    assert format_number(value, fmt, zero) == text


def test_csv_numbers_round_trip_and_units_read_well():
    for x in (0.1, 1 / 3, -1.9464942545454549, 6.869342639141548e-11):
        assert float(csv_number(x)) == x
    assert csv_number(None) == "" and csv_number(3) == "3"
    assert pretty("g^2/Hz") == "g²/Hz" and pretty("kg m^2") == "kg·m²" and pretty("3-sigma dx") == "3σ dx"


@pytest.mark.parametrize("value, text", [(1, "1"), (10, "10"), (1000, "1000"), (0.01, "0.01"), (1e-5, "10⁻⁵"),
                                         (1e6, "10⁶"), (20, "")])
def test_decade_labels(value, text):
    assert decade_label(value) == text


@pytest.fixture(scope="module")
def bare(cases):
    """The OH-6A unit without excitation or limits, with four points, never saved."""
    model = cases["oh6a_instrument_panel"].project.model
    data = model.model_dump(mode="python", exclude_none=True)
    data.pop("optimization")
    data["name"] = "Beta unit A&B <rev 2> η"
    data["excitation"] = {}
    data["points"] = [{"name": f"P{i}", "position_mm": [10.0 * i, -20.0, 5.0 * i]} for i in range(1, 5)]
    project = parse_project(data)
    return project, analyze(project.system())


def test_report_without_excitation_limits_or_file(bare, tmp_path):
    import io

    import pypdf

    project, result = bare
    pdf = build_pdf_report(project, result)
    reader = pypdf.PdfReader(io.BytesIO(pdf))
    words = flat("\n".join(p.extract_text() for p in reader.pages))
    assert "The project defines no excitation; only modal and static results follow." in words
    assert "The project sets no limits (optimization.limits)." in words
    assert "(unsaved project)" in words and "(not saved)" in words
    assert words.count("Beta unit A&B <rev 2> η") >= 1 + len(reader.pages)  # title and every page header
    assert reader.metadata.title == "isolab report — Beta unit A&B <rev 2> η"
    assert len(reader.outline) >= 3  # bookmarks: Summary, 1 Design, 2 Results
    assert "Harmonic response" not in words and "Random response" not in words
    # 5 points x 3 inputs: the transmissibility spreads over 2 figures of at most 3 rows
    forms = sum(1 for page in reader.pages
                for ref in page["/Resources"].get_object().get("/XObject", {}).values()
                if ref.get_object().get("/Subtype") == "/Form")
    assert forms == 1 + 2
    for name in ("CG", "P1", "P4"):
        assert f"{name}: input z" in words
    files = write_csv_report(project, result, tmp_path)
    stems = {f.stem for f in files}
    assert not stems & {"tones", "input_psd", "harmonic_points", "random_points", "response_acceleration_psd"}
    head, rows = read(tmp_path / "limits.csv")
    assert rows == []


def test_report_package_does_not_import_qt():
    code = ("import sys, isolab.report, isolab.report.pdf_report, isolab.report.csv_report; "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('PySide6', 'pyqtgraph', 'PyQt5', 'PyQt6')]; "
            "print(bad); sys.exit(1 if bad else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_psd_envelope_limit_is_checked_and_drawn(cases):
    import io

    import pypdf

    case = cases["thesis_ch3_orthogonal"]
    data = case.project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"] = {"limits": {"psd_envelope_g2_per_hz": [[10.0, 0.02], [50.0, 0.02]]}}
    project = parse_project(data)
    result = analyze(project.system(), project.harmonic(), project.random())
    words = flat("\n".join(p.extract_text() for p in pypdf.PdfReader(io.BytesIO(build_pdf_report(project, result))).pages))
    assert "response PSD envelope 10 Hz: 0.02; 50 Hz: 0.02 g²/Hz" in words  # the design's limits table
    # the Y response peaks above 0.02 g²/Hz near the first modes: the check fails
    peak = result.random.acceleration_psd_g2_per_hz.max() / 0.02
    assert f"response PSD / envelope max 1 {peak:.4g}" in words and "FAIL" in words
    assert "limit envelope" in words  # legend of the PSD plot (figure text is searchable)
