"""Large projects in the reports: the PDF summarises long tables and draws the first points, the CSV has all."""

import io

import numpy as np
import pypdf
import pytest

from isolab.core import analyze
from isolab.io.project import parse_project
from isolab.report import build_pdf_report, write_csv_report
from isolab.report.pdf_report import PDF_FIGURE_POINTS
from isolab.report.pdf_story import PDF_TABLE_MAX_ROWS
from isolab.report.tables import Column, Table, summarised

from .test_csv_report import read
from .test_pdf_report import flat


def test_a_short_table_is_kept_and_a_long_one_summarised():
    cols = (Column("item", "", "s"), Column("value", "mm"))
    rows = [(f"r{i}", float(i)) for i in range(100)]
    short = Table("t", "T", cols, rows[:10])
    assert summarised(short, 10) is short
    long = Table("t", "T", cols, rows, "Values.", frozenset({(70, 1), (95, 1), (3, 1)}))
    s = summarised(long, 10)
    assert len(s.rows) == 10
    # the first rows, and the rows beyond a limit (up to half), in table order
    assert [r[0] for r in s.rows] == ["r0", "r1", "r2", "r3", "r4", "r5", "r6", "r7", "r70", "r95"]
    assert s.highlight == frozenset({(3, 1), (8, 1), (9, 1)})
    assert s.note == "Values. Shown: 10 of 100 rows (the first rows and those beyond a limit); every row is in t.csv " \
                     "of the CSV report."
    many = Table("t", "T", cols, rows, "", frozenset((i, 1) for i in range(50, 100)))
    m = summarised(many, 10)
    assert len(m.rows) == 10 and "(50 rows beyond a limit in all)" in m.note


@pytest.fixture(scope="module")
def many_points(cases):
    """The C-130B example with 80 points: 81 reported, more than a PDF table shows."""
    data = cases["c130b_propeller"].project.model.model_dump(mode="python", exclude_none=True)
    rng = np.random.default_rng(4)
    data["points"] = [{"name": f"P{i}", "position_mm": rng.uniform(-100, 100, 3).round(2).tolist()}
                      for i in range(80)]
    project = parse_project(data)
    return project, analyze(project.system(), project.harmonic(), project.random())


def test_many_points_pdf_is_summarised_and_csv_complete(many_points, tmp_path):
    project, result = many_points
    assert len(result.point_names) == 81 > PDF_TABLE_MAX_ROWS
    pdf = build_pdf_report(project, result)
    text = flat("\n".join(p.extract_text() for p in pypdf.PdfReader(io.BytesIO(pdf)).pages))
    assert f"The plots show the first {PDF_FIGURE_POINTS} of the 81 reported points" in text
    assert f"Shown: {PDF_TABLE_MAX_ROWS} of 81 rows" in text and "random_points.csv of the CSV report" in text
    assert "P4" in text and "Response PSDs at P4" in text and "Response PSDs at P5" not in text
    folder = tmp_path / "csv"
    write_csv_report(project, result, folder)
    head, rows = read(folder / "random_points.csv")
    assert len(rows) == 81 and rows[-1][0] == "P79"
    head, _ = read(folder / "response_acceleration_psd.csv")
    assert "P79 z [g^2/Hz]" in head


def test_a_few_points_are_all_drawn(reports):
    text = flat(reports["c130b_propeller"][1])  # the example's own report (write_pdf_report of build_pdf_report)
    assert "The plots show the first" not in text and "Shown:" not in text
