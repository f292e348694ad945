"""`isolab analyze PROJECT --report OUT.pdf --csv DIR` writes both reports."""

import pypdf

from isolab.cli import main
from isolab.io import EXAMPLES_DIR, load_project


def test_analyze_writes_pdf_and_csv(tmp_path, capsys):
    path = EXAMPLES_DIR / "thesis_ch3_orthogonal.isoproj"
    pdf, folder = tmp_path / "r.pdf", tmp_path / "csv"
    assert main(["analyze", str(path), "--report", str(pdf), "--csv", str(folder), "--quiet"]) == 0
    text = "\n".join(p.extract_text() for p in pypdf.PdfReader(pdf).pages)
    assert load_project(path).name in text.replace("\n", " ")
    assert (folder / "index.csv").is_file() and (folder / "modal.csv").is_file()


def test_report_into_a_missing_folder_creates_it(tmp_path, capsys):
    # one rule for every output (README, --help): missing folders are created
    path = EXAMPLES_DIR / "thesis_ch3_orthogonal.isoproj"
    assert main(["analyze", str(path), "--report", str(tmp_path / "no" / "r.pdf"), "--quiet"]) == 0
    assert (tmp_path / "no" / "r.pdf").read_bytes().startswith(b"%PDF")


def test_report_under_a_file_fails_cleanly_before_the_work(tmp_path, capsys):
    path = EXAMPLES_DIR / "thesis_ch3_orthogonal.isoproj"
    (tmp_path / "file").write_text("keep")
    assert main(["analyze", str(path), "--report", str(tmp_path / "file" / "r.pdf"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "is a file" in err and str(tmp_path / "file") in err and "Traceback" not in err
    assert (tmp_path / "file").read_text() == "keep"
