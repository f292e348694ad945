"""Shock in the window: the pulse editor of the vibration profile and the shock results page."""

import numpy as np
import pytest
from PySide6.QtCore import Qt

from isolab.core.pulses import SHOCK_PRESETS
from isolab.core.units import MS_PER_S
from isolab.gui.document import default_model
from isolab.io.project import shock_pulse_from_record
from isolab.io.shock_csv import read_time_history_csv

from .conftest import wait_for_analysis


SAW = {"name": "FS", "pulse": "terminal_peak_sawtooth", "peak_g": 20.0, "duration_ms": 11.0, "axes": ["y"],
       "polarity": "positive"}


def _column(table, label):
    return [c.label for c in table.model.columns].index(label)


def _set(table, row, label, text):
    model = table.model
    return model.setData(model.index(row, _column(table, label)), text)


@pytest.fixture
def editor(window, qtbot):
    data = default_model().model_dump(mode="python", exclude_none=True)
    data["excitation"] = {"shock": [dict(SAW)]}  # shock only, spectra up to 500 Hz: a quick analysis
    data["analysis"] = {"frequency_range_hz": [5.0, 500.0]}
    window.document.new(type(default_model()).model_validate(data))
    wait_for_analysis(qtbot, window)
    panel = window.show_panel("vibration")
    panel.tabs.setCurrentWidget(panel.shock)
    qtbot.waitUntil(panel.shock.isVisible, timeout=2000)
    return panel.shock


def test_pulse_edits_are_undoable_and_bad_entries_name_the_field(window, qtbot, editor):
    doc = window.document
    assert _set(editor.pulses, 0, "peak", "25")
    assert doc.model.excitation.shock[0].peak_g == 25.0
    # the plot is the core's pulse: 25 g at the end of the 11 ms ramp, zero after it
    x, y = editor.plot.curves["positive"].getOriginalDataset()
    pulse = shock_pulse_from_record(doc.model.excitation.shock[0])
    np.testing.assert_allclose(y, pulse.acceleration_g(np.asarray(x) / MS_PER_S))
    assert np.max(y) == pytest.approx(25.0, rel=1e-6) and y[-1] == 0.0
    doc.undo_stack.undo()
    assert doc.model.excitation.shock[0].peak_g == 20.0
    before = doc.model
    for label, text, words in (("peak", "-5", "FS peak must be > 0 g"), ("duration", "abc", "FS duration: 'abc' is "
                                                                                           "not a number"),
                               ("rise time", "2", "FS rise time"), ("axes", "x, w", "FS axes")):
        assert not _set(editor.pulses, 0, label, text)
        shown = editor.pulses.error.text()
        assert words in shown, shown
        assert doc.model is before  # nothing applied
        editor.pulses.model.clear_rejected()
    assert "only a trapezoid" in doc.validate({**doc.data(), "excitation": {"shock": [{**SAW, "rise_ms": 2.0}]}})[1][0]


def test_shapes_convert_exactly_and_tables_edit_their_rows(window, qtbot, editor):
    doc = window.document
    assert _set(editor.pulses, 0, "shape", "trapezoid")
    rec = doc.model.excitation.shock[0]
    assert (rec.pulse, rec.rise_ms, rec.fall_ms) == ("trapezoid", pytest.approx(1.1), pytest.approx(1.1))
    assert _set(editor.pulses, 0, "shape", "tabulated time history")
    rec = doc.model.excitation.shock[0]
    assert rec.pulse == "table" and rec.duration_ms is None and rec.peak_g is None
    np.testing.assert_allclose(rec.time_history, [[0, 0], [0.0011, 20], [0.0099, 20], [0.011, 0]], atol=1e-12)
    # the table's peak and duration show in grey, derived from its rows
    model = editor.pulses.model
    assert model.data(model.index(0, _column(editor.pulses, "duration"))) == "11"
    assert editor.history_box.isVisibleTo(editor)
    hist = editor.history
    assert [hist.model.data(hist.model.index(r, 0)) for r in range(4)] == ["0", "1.1", "9.9", "11"]
    assert hist.model.setData(hist.model.index(1, 1), "30")  # a row, in g
    assert doc.model.excitation.shock[0].time_history[1] == [0.0011, 30.0]
    assert not hist.model.setData(hist.model.index(2, 0), "0.5")  # times must increase: named, not applied
    assert "FS time history row 3" in hist.error.text() and "increase" in hist.error.text()
    hist.model.clear_rejected()
    assert _set(editor.pulses, 0, "shape", "half-sine")  # back: peak and duration of the table
    rec = doc.model.excitation.shock[0]
    assert (rec.pulse, rec.peak_g, rec.duration_ms, rec.time_history) == ("half_sine", 30.0, pytest.approx(11.0), None)
    assert not editor.history_box.isVisibleTo(editor)


def test_presets_csv_and_the_section_toggle(window, qtbot, editor, tmp_path):
    doc = window.document
    key = "crash_hazard_40g_11ms_sawtooth"
    assert editor.add_preset(key) == []
    rec = doc.model.excitation.shock[1]
    assert "(typical)" in rec.name and rec.peak_g == SHOCK_PRESETS[key].peak_g and rec.duration_ms == 11.0
    assert editor.current_row() == 1
    path = tmp_path / "crash.csv"
    assert editor.export_csv(path) == []
    rows = read_time_history_csv(path)
    assert editor.import_csv(path) == []  # a sawtooth is selected: the file becomes a new tabulated pulse
    new = doc.model.excitation.shock[2]
    assert new.name == "crash" and new.pulse == "table" and new.time_history == rows
    assert shock_pulse_from_record(new).peak_g == pytest.approx(40.0)
    bad = tmp_path / "bad.csv"
    bad.write_text("time [s],acceleration [g]\n0,0\n0.002,5\n0.001,3\n")
    assert editor.import_csv(bad) and "row 4" in editor.error.text()  # the file's line, nothing changed
    assert len(doc.model.excitation.shock) == 3
    editor.box.setChecked(False)
    assert doc.model.excitation.shock is None
    doc.undo_stack.undo()
    assert len(doc.model.excitation.shock) == 3 and editor.box.isChecked()
    wait_for_analysis(qtbot, window)


def test_shock_results_page_shows_the_cores_histories_tables_and_spectra(window, qtbot, opened):
    from isolab.gui.panel_shock import worst_case
    from isolab.io import load_project
    from isolab.report.shock_tables import shock_tables

    path = opened("oh6a_shock")
    panel = window.show_panel("shock")
    qtbot.waitUntil(lambda: panel.case.count() == 12, timeout=5000)
    s = window.document.results.analysis.shock
    assert panel.case.currentIndex() == worst_case(s)  # the case that needs the most sway space first
    assert panel.plots.count() == 2 and panel.srs_plot.log_x and panel.srs_plot.log_y
    # the peak table is the report's table, row for row
    project = load_project(path)
    table = next(t for t in shock_tables(project, window.document.results.analysis) if t.key == "shock_points")
    view = panel.tables["shock_points"]
    assert view.rowCount() == len(table.rows) == 24
    assert [view.cell_text(5, c) for c in range(2)] == list(table.rows[5][:2])
    assert float(view.cell_text(5, 3)) == pytest.approx(table.rows[5][3], rel=1e-3)
    # the histories of the chosen case, point and isolator
    panel.case.setCurrentIndex(4)
    panel.point.setCurrentText("Lens")
    panel.isolator.setCurrentText("I3")
    h = s.history
    t, ay = panel.accel_plot.curves["ay"].getOriginalDataset()
    np.testing.assert_allclose(t, h.time_s[4] * MS_PER_S)
    np.testing.assert_allclose(ay, h.acceleration_g[4, 1, 1])
    _, dq = panel.defl_plot.curves["dq"].getOriginalDataset()
    np.testing.assert_allclose(dq, h.isolator_deflection_m[4, 2, 1] * 1e3)
    legend = [label.text for _, label in panel.accel_plot.legend.items]
    assert any(text.startswith("ay: ") and f"{s.acceleration.peak[4, 1, 1]:.3g} g" in text for text in legend)
    # the spectra: the input's and the point's, against the oscillator frequency (drawn when shown)
    panel.plots.setCurrentIndex(1)
    f, srs_in = panel.srs_plot.curves["input"].getOriginalDataset()
    np.testing.assert_allclose(f, s.spectrum.frequencies_hz)
    np.testing.assert_allclose(srs_in, s.spectrum.input_g[4])
    np.testing.assert_allclose(panel.srs_plot.curves["z"].getOriginalDataset()[1], s.spectrum.acceleration_g[4, 1, 2])
    # in inches the deflections change unit, the accelerations stay in g
    window.set_units("US")
    panel.plots.setCurrentIndex(0)
    panel.tabs.setCurrentIndex(1)
    _, dq_in = panel.defl_plot.curves["dq"].getOriginalDataset()
    np.testing.assert_allclose(dq_in, h.isolator_deflection_m[4, 2, 1] / 0.0254)
    assert "[in]" in panel.tables["shock_isolators"].headers()[2]


def test_the_editor_counts_the_load_cases_the_analysis_runs(window, qtbot, editor):
    assert editor.cases.text() == "1 load case"  # y, positive
    _set(editor.pulses, 0, "polarity", "both")
    _set(editor.pulses, 0, "axes", "x z")
    assert window.document.model.excitation.shock[0].axes == ["x", "z"]
    assert editor.cases.text() == "4 load cases" == f"{len(window.document.project.shock().cases)} load cases"
    wait_for_analysis(qtbot, window)
