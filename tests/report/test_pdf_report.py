"""PDF report: searchable text with the computed numbers, vector figures, atomic writing."""

import re

import numpy as np
import pypdf
import pytest

from isolab import __version__
from isolab.io import example_paths
from isolab.report import pdf_report, write_pdf_report

EXAMPLES = [p.stem for p in example_paths()]


def flat(text: str) -> str:
    return re.sub(r"\s+", " ", text)


@pytest.mark.parametrize("name", EXAMPLES)
def test_report_text_holds_the_computed_results(cases, reports, name):
    case = cases[name]
    path, text = reports[name]
    words = flat(text)
    assert case.project.name in words
    assert str(case.path) in words and __version__ in words
    for f in case.result.modal.frequencies_hz:
        assert f"{f:.4f}" in words
    for iso, d in zip(case.result.system.isolators, case.result.static.isolator_deflection_m * 1e3):
        assert iso.name in words
        for v in d:
            if abs(v) > 1e-6:
                assert format(v, ".5g") in words
    for section in ("Summary", "Limits: pass/fail summary", "1 Design", "2 Results", "Natural frequencies",
                    "Static deflection under gravity"):
        assert section in words
    r, h = case.result.random, case.result.harmonic
    assert ("Random response" in words) == (r is not None)
    assert ("Harmonic response" in words) == (h is not None)
    if r is not None:
        for p in range(len(case.result.point_names)):
            for v in r.acceleration_grms[p]:
                assert format(v, ".4g") in words
            assert f"{r.isolation_performance_pct[p]:.2f}" in words
        for v in (3e3 * r.isolator_deflection_rms_m).ravel():
            assert format(v, ".4g") in words
    if h is not None:
        for v in h.acceleration_g.ravel():
            assert format(v, ".4g") in words


@pytest.mark.parametrize("name, frequencies, sag", [
    ("thesis_ch3_orthogonal", "15.0500 16.4231 16.4713 21.0105 22.4706 30.0476", "1.4027 1.3281 0.6122 0.7531"),
    ("thesis_ch3_inclined", "15.1251 16.4021 16.4659 20.5758 22.8393 29.9562", "1.3753 1.3066 0.6393 0.7690"),
])
def test_report_prints_the_thesis_verification_values(reports, name, frequencies, sag):
    """SPEC §7: the ANSYS-checked frequencies to the printed digits, the static Y deflections
    within the thesis' last digit (it truncates: 1.40279 mm is printed 1.4027)."""
    words = flat(reports[name][1])
    for f in frequencies.split():
        assert f in words
    table = words[words.index("Static deflection under gravity: isolators"):]
    for i, d in enumerate(sag.split()):
        row = re.search(rf"I{i + 1} (\S+) (\S+) (\S+)", table)
        assert row, f"no row for I{i + 1}"
        assert float(row.group(2)) == pytest.approx(-float(d), abs=1.01e-4)


def test_limits_pass_fail_with_margins(cases, reports):
    words = flat(reports["oh6a_instrument_panel"][1])
    # the OH-6A design sags 1.9465 mm against the 1.5 mm limit (thesis §5.2.2)
    assert "static isolator deflection max 1.5 1.946 mm I1, y -29.8 FAIL" in words
    assert "Limit: static isolator deflection ≤ 1.5 mm — worst 1.946 mm at I1, y: FAIL (margin -29.8 %)" in words
    assert "1 of 6 checked limits violated" in words


def test_figures_are_vector_forms_and_text_is_embedded(reports):
    path, _ = reports["c130b_propeller"]
    reader = pypdf.PdfReader(path)
    forms, images = 0, 0
    for page in reader.pages:
        xobjects = page["/Resources"].get_object().get("/XObject", {})
        for ref in xobjects.values():
            obj = ref.get_object()
            if obj.get("/Subtype") == "/Form":
                forms += 1
                assert "/Image" not in {v.get_object().get("/Subtype") for v in
                                        obj["/Resources"].get_object().get("/XObject", {}).values()}
            elif obj.get("/Subtype") == "/Image":
                images += 1
    assert images == 0
    assert forms >= 3  # layout, transmissibility, response PSDs
    fonts = set()
    for page in reader.pages:
        for font in page["/Resources"].get_object().get("/Font", {}).values():
            fonts.add(str(font.get_object().get("/BaseFont")))
    assert any("DejaVuSans" in f for f in fonts)
    assert reader.metadata.title.startswith("isolab report")


def test_layout_without_body_dimensions_uses_the_extent(cases):
    from isolab.report.layout import body_box_mm

    case = cases["oh6a_instrument_panel"]
    body = case.project.model.body.model_copy(update={"dimensions_mm": None})
    project = case.project.with_model(case.project.model.model_copy(update={"body": body}))
    lo, hi, from_dims = body_box_mm(project, case.result)
    assert not from_dims
    every = np.vstack([[i.position_mm for i in project.model.isolators], case.result.point_positions_m * 1e3])
    assert np.all(lo < every.min(axis=0)) and np.all(hi > every.max(axis=0))
    lo, hi, from_dims = body_box_mm(case.project, case.result)
    assert from_dims and np.allclose(hi - lo, [260, 120, 270])


def test_failed_report_keeps_the_previous_file(cases, tmp_path, monkeypatch):
    case = cases["thesis_ch3_orthogonal"]
    target = tmp_path / "report.pdf"
    target.write_bytes(b"previous report")

    def broken(*args, **kwargs):
        raise RuntimeError("figure failed")

    monkeypatch.setattr(pdf_report, "psd_figures", broken)
    with pytest.raises(RuntimeError, match="figure failed"):
        write_pdf_report(case.project, case.result, target)
    assert target.read_bytes() == b"previous report"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.pdf"]  # no temporary file left


def test_missing_folders_are_made_and_a_folder_target_is_a_clear_error(cases, tmp_path, monkeypatch):
    from isolab.io.atomic import OutputPathError

    case = cases["thesis_ch3_orthogonal"]
    monkeypatch.setattr(pdf_report, "build_pdf_report", lambda *a, **k: b"%PDF-1.4 new")
    with pytest.raises(OutputPathError, match="is a folder"):
        write_pdf_report(case.project, case.result, tmp_path)
    assert list(tmp_path.iterdir()) == []
    write_pdf_report(case.project, case.result, tmp_path / "no" / "such" / "r.pdf")
    assert (tmp_path / "no" / "such" / "r.pdf").read_bytes() == b"%PDF-1.4 new"


def test_write_failure_at_the_file_system_keeps_the_previous_file(cases, tmp_path, monkeypatch):
    """Even when the final write fails (disk full), the old file stays and no temporary is left."""
    from isolab.io import atomic as _atomic

    case = cases["thesis_ch3_orthogonal"]
    target = tmp_path / "r.pdf"
    target.write_bytes(b"old")
    monkeypatch.setattr(pdf_report, "build_pdf_report", lambda *a, **k: b"%PDF-1.4 new")

    def no_space(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(_atomic.os, "replace", no_space)
    with pytest.raises(OSError, match="No space"):
        write_pdf_report(case.project, case.result, target)
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["r.pdf"]
