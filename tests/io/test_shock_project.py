"""Shock in project files, the analysis, the JSON and the reports (SPEC §9)."""

import json

import numpy as np
import pytest

from isolab.cli import main
from isolab.core.analysis import MountModel, response_points
from isolab.core.shock import shock_response
from isolab.io import EXAMPLES_DIR, ProjectError, load_project, loads_project
from isolab.io.project import dumps_project
from isolab.report.tables import analysis_tables

SHOCK = EXAMPLES_DIR / "oh6a_shock.isoproj"


@pytest.fixture(scope="module")
def project():
    return load_project(SHOCK)


@pytest.fixture(scope="module")
def result(project):
    return project.analyze()


def test_pulses_become_load_cases_per_axis_and_polarity(project):
    shock = project.shock()
    assert [c.name for c in shock.cases][:3] == ["FS 20g x+", "FS 20g x-", "FS 20g y+"]
    assert len(shock.cases) == 12
    pulse = shock.cases[0].pulse
    assert pulse.kind == "terminal_peak_sawtooth" and pulse.peak_g == 20.0 and pulse.duration_s == pytest.approx(0.011)
    assert shock.q == 10.0 and shock.srs_frequencies_hz[0] == pytest.approx(1.0)


def test_the_analysis_equals_the_core_engine_on_the_box_corners(project, result):
    system = project.system()
    assert system.corners_m.shape == (8, 3)
    np.testing.assert_allclose(np.abs(system.corners_m), np.array([0.13, 0.06, 0.135]) * np.ones((8, 3)))
    _, points = response_points(system)
    direct = shock_response(MountModel.build(system.arrays()), project.shock().cases, points, system.corners_m)
    np.testing.assert_allclose(result.shock.acceleration_g, direct.acceleration_g, rtol=1e-12)
    np.testing.assert_allclose(result.shock.clearance_m, direct.clearance_m, rtol=1e-12)
    # a polarity flips every response: peaks are the same
    np.testing.assert_allclose(result.shock.acceleration_g[0], result.shock.acceleration_g[1], rtol=1e-12)
    # the crash-hazard pulse is the functional one doubled: the response doubles (linearity)
    np.testing.assert_allclose(result.shock.isolator_deflection_m[6:], 2 * result.shock.isolator_deflection_m[:6],
                               rtol=1e-9)


def test_the_clearance_limit_is_checked_and_fails_at_10_kn_per_m(result):
    by = {c.name: c for c in result.checks}
    clear = by["shock_clearance_mm"]
    assert clear.display_value == pytest.approx(1e3 * result.shock.corner_excursion_m.max())
    assert not clear.ok and clear.where.startswith("CH 40g") and "corner" in clear.where


def test_json_shock_section(tmp_path, result):
    out = tmp_path / "r.json"
    assert main(["analyze", str(SHOCK), "--json", str(out), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    cases = doc["shock"]["cases"]
    assert len(cases) == 12 and cases[0]["name"] == "FS 20g x+" and cases[0]["axis"] == "x"
    assert cases[0]["polarity"] == "+" and cases[1]["polarity"] == "-"
    assert [p["name"] for p in cases[0]["points"]] == ["CG", "Lens"]
    np.testing.assert_allclose(cases[5]["points"][1]["peak_acceleration_g"], result.shock.acceleration_g[5, 1])
    np.testing.assert_allclose(cases[7]["isolators"][2]["peak_deflection_mm"],
                               1e3 * result.shock.isolator_deflection_m[7, 2])
    np.testing.assert_allclose(cases[11]["clearance_mm"], 1e3 * result.shock.clearance_m[11])
    assert len(doc["shock"]["srs"]["input_g"]) == 12


def test_report_tables_and_summary(project, result, capsys):
    tables = analysis_tables(project, result)
    for key in ("shock_pulses", "shock_points", "shock_isolators", "shock_clearance"):
        assert tables[key].rows
    assert len(tables["shock_points"].rows) == 12 * 2
    clear = tables["shock_clearance"]
    assert clear.column("clearance y [mm]")[7] == pytest.approx(1e3 * result.shock.clearance_m[7, 1])
    assert any(c >= 1 for _, c in clear.highlight)  # beyond the 25 mm limit
    assert main(["analyze", str(SHOCK)]) == 0
    out = capsys.readouterr().out
    assert "Shock: clearance the body needs" in out and "shock peak excursion of the body" in out


def _with_shock(pulse: str) -> str:
    text = dumps_project(load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj").model)
    return text.replace("analysis:", "  shock:\n" + pulse + "analysis:", 1)


@pytest.mark.parametrize("pulse, message", [
    ("  - {name: A, pulse: half_sine, duration_ms: 11}\n", r"excitation\.shock\[0\]\.peak_g"),
    ("  - {name: A, pulse: half_sine, peak_g: 20}\n", r"excitation\.shock\[0\]\.duration_ms"),
    ("  - {name: A, pulse: trapezoid, peak_g: 20, duration_ms: 5, rise_ms: 3, fall_ms: 3}\n",
     r"excitation\.shock\[0\]"),
    ("  - {name: A, pulse: sine, peak_g: 20, duration_ms: 5}\n", r"excitation\.shock\[0\]\.pulse"),
    ("  - {name: A, pulse: table, time_history: [[0, 0], [0.002, 5], [0.001, 0]]}\n",
     r"excitation\.shock\[0\]\.time_history"),
    ("  - {name: A, pulse: half_sine, peak_g: 20, duration_ms: 11, axes: [x, w]}\n", r"excitation\.shock\[0\]\.axes"),
    ("  - {name: A, pulse: half_sine, peak_g: 20, duration_ms: 11}\n"
     "  - {name: A, pulse: half_sine, peak_g: 10, duration_ms: 11}\n", r"excitation\.shock: two pulses"),
])
def test_bad_pulses_are_named_by_key_path(pulse, message):
    with pytest.raises(ProjectError, match=message):
        loads_project(_with_shock(pulse))


def test_a_table_pulse_and_a_project_without_a_box(tmp_path):
    text = _with_shock("  - {name: T, pulse: table, time_history: [[0, 0], [0.005, 30], [0.010, 0]], axes: [y],"
                       " polarity: negative}\n").replace("  dimensions_mm: [260.0, 120.0, 270.0]\n", "")
    project = loads_project(text)
    assert project.system().corners_m is None
    result = project.analyze()
    assert [c.name for c in result.shock.cases] == ["T y-"]
    # without a box the clearance is that of the isolator attachment points
    assert result.shock.corners_m.shape == (4, 3)
    np.testing.assert_allclose(result.shock.corners_m, project.system().arrays().positions_m)
