"""Shared fixtures of the report tests: every example analysed once, its reports built once."""

import math

import pytest

from isolab.core import analyze
from isolab.io import example_paths, load_project


class Case:
    def __init__(self, path):
        self.path = path
        self.project = load_project(path)
        p = self.project
        self.result = analyze(p.system(), p.harmonic(), p.random())


@pytest.fixture(scope="session")
def cases():
    return {p.stem: Case(p) for p in example_paths()}


class Reports(dict):
    """{example: (path, text)}: each example's PDF report and its text, built when first asked for and
    then kept (so a test process builds only the reports of the tests it runs, each once)."""

    def __init__(self, cases, folder):
        super().__init__()
        self.cases, self.folder = cases, folder

    def __missing__(self, name):
        from isolab.report import write_pdf_report

        case = self.cases[name]
        path = write_pdf_report(case.project, case.result, self.folder / f"{name}.pdf")
        self[name] = (path, pdf_text(path))
        return self[name]


def pdf_text(path) -> str:
    import pypdf

    reader = pypdf.PdfReader(path)
    return "\n".join(page.extract_text() for page in reader.pages)


@pytest.fixture(scope="session")
def reports(cases, tmp_path_factory):
    """{example: (path, text)}: each example's report (write_pdf_report), built once."""
    return Reports(cases, tmp_path_factory.mktemp("pdf"))


def montecarlo_of(case, keep_samples=True, samples=None):
    from isolab.core.montecarlo import MonteCarloSettings, run_montecarlo

    m = case.project.model.montecarlo
    settings = MonteCarloSettings(
        samples=samples or m.samples, seed=m.seed, stiffness_pct=m.stiffness_pct, loss_factor_pct=m.loss_factor_pct,
        position_m=m.position_mm * 1e-3, orientation_rad=math.radians(m.orientation_deg), point_m=m.point_mm * 1e-3,
        distribution=m.distribution,
    )
    p = case.project
    return run_montecarlo(p.system(), settings, p.harmonic(), p.random(), p.limits(), keep_samples=keep_samples,
                          isolators=True)  # as the CLI and the GUI run it
