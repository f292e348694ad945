"""Result panels and the layout view: the data behind the plots and tables is the core's."""

import csv
import math

import numpy as np
from PySide6.QtGui import QGuiApplication
from PySide6.QtWidgets import QTableWidgetSelectionRange

from isolab.core import analyze, isolator_global_stiffness
from isolab.gui.layout_view import body_box, box_corners, box_edges, mode_displacement_mm
from isolab.io import load_project

from .conftest import example

INCLINED_HZ = [15.1251, 16.4021, 16.4659, 20.5758, 22.8393, 29.9562]   # SPEC §7
INCLINED_SAG_Y_MM = [1.3753, 1.3066, 0.6393, 0.7690]
INCLINED_CORNER_DISP_MM = [0.2062, 3.694, 0.4339]                      # 0.9 g at 15 Hz in Y


def core_result(stem):
    p = load_project(example(stem))
    return p, analyze(p.system(), p.harmonic(), p.random())


def test_modal_table_and_mode_animation(window, qtbot, opened):
    opened("thesis_ch3_inclined")
    modal = window.show_panel("modal")
    np.testing.assert_allclose(modal.frequencies(), INCLINED_HZ, atol=6e-5)
    _, ref = core_result("thesis_ch3_inclined")
    ke = ref.modal.kinetic_energy_fraction
    assert [float(modal.table.cell_text(2, c)) for c in range(2, 8)] == [round(100 * v, 1) + 0.0 for v in ke[2]]
    # pick mode 2 in the table: the layout view animates it
    modal.table.selectRow(1)
    assert window.document.display_mode == 1
    np.testing.assert_allclose(modal.bars.opts["height"], 100 * ke[1])
    view = window.layout_view
    qtbot.waitUntil(lambda: view.timer.isActive(), timeout=2000)
    phase0 = view.phase
    qtbot.waitUntil(lambda: view.phase != phase0, timeout=3000)
    view.tabs.setCurrentWidget(view.views2d)
    view.set_phase(math.pi / 2)
    corners = box_corners(*body_box(window.document.model))
    isolators = np.array([i.position_mm for i in window.document.model.isolators])
    shape = ref.modal.shapes[:, 1]
    s = view.mode_scale(shape, corners, isolators)
    moved = corners + s * mode_displacement_mm(shape, corners)
    seg = moved[np.array(box_edges()).reshape(-1)]
    x, y = view.views2d.deformed["front"].getData()  # front view: x horizontal, y vertical
    np.testing.assert_allclose(x, seg[:, 0])
    np.testing.assert_allclose(y, seg[:, 1])
    peak = np.max(np.linalg.norm(np.vstack([moved - corners]), axis=1))
    assert peak <= view.amplitude * 200 + 1e-9  # the largest box side is 200 mm
    assert "Mode 2: 16.402 Hz" in view.info.text()
    # the layout view's own picker goes through the document too
    view.mode_combo.setCurrentIndex(0)
    view._combo_picked(0)
    assert window.document.display_mode == -1 and not view.timer.isActive()
    front = view.views2d.deformed["front"].getData()[0]
    assert front is None or len(front) == 0


def test_layout_view_follows_edits(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    views = window.layout_view.views2d.views
    front, side, top = views["front"].iso, views["side"].iso, views["top"].iso
    np.testing.assert_allclose(front.getData()[0], [-78, 120, 120, -78])
    np.testing.assert_allclose(top.getData()[1], [121.5, 121.5, -128.5, -128.5])
    window.document.edit(("isolators", 0, "position_mm"), [-100.0, 5.0, 121.5])
    np.testing.assert_allclose(front.getData()[0], [-100, 120, 120, -78])
    np.testing.assert_allclose(side.getData()[1], [5, 0, 0, 0])
    # the outline is the body box (260 x 120 x 270 mm around the CG)
    x, y = views["front"].outline.getData()
    assert (min(x), max(x), min(y), max(y)) == (-130, 130, -60, 60)
    # an inclined isolator: the q axis drawn is the direction its kq spring acts along
    window.document.edit(("isolators", 0), {"name": "I1", "position_mm": [-100.0, 5.0, 121.5],
                                            "stiffness_n_per_m": [1000.0, 5000.0, 2000.0], "loss_factor": 0.2,
                                            "orientation_deg": [30.0, 0.0, 0.0]})
    qz, qy = views["side"].axes[1].getData()  # side view: horizontal z, vertical y
    qx, _ = views["front"].axes[1].getData()   # front view: horizontal x
    d = np.array([qx[1] - qx[0], qy[1] - qy[0], qz[1] - qz[0]])
    d /= np.linalg.norm(d)
    kg = isolator_global_stiffness(np.array([1000.0, 5000.0, 2000.0]), np.radians([30.0, 0.0, 0.0]))
    np.testing.assert_allclose(kg @ d, 5000.0 * d, atol=1e-9)
    assert math.isclose(abs(math.degrees(math.atan2(d[2], d[1]))), 30.0, abs_tol=1e-9)
    # labels of isolators that coincide in a projection are merged
    texts = [t.textItem.toPlainText() for t in views["front"].labels if t.isVisible()]
    assert "I3, I4" not in texts and "I2, I3" in texts


def test_static_panel_against_thesis(window, qtbot, opened):
    opened("thesis_ch3_inclined")
    st = window.show_panel("static")
    # isolab's linear point map differs from the thesis' Eq. 52 by the second-order
    # rotation term, ~1e-4 mm here (tests/core/test_thesis_verification.py)
    dy = [float(st.table.cell_text(r, 2)) for r in range(4)]
    np.testing.assert_allclose(np.abs(dy), INCLINED_SAG_Y_MM, atol=2e-4)
    _, ref = core_result("thesis_ch3_inclined")
    np.testing.assert_allclose(dy, ref.static.isolator_deflection_m[:, 1] * 1e3, rtol=1e-4)  # 5 digits shown
    np.testing.assert_allclose(st.bars["y"].opts["height"], np.abs(ref.static.isolator_deflection_m[:, 1]) * 1e3)


def test_harmonic_panel_against_thesis(window, qtbot, opened):
    opened("thesis_ch3_inclined")
    h = window.show_panel("harmonic")
    h.point.setCurrentText("Corner")
    h.quantity.setCurrentIndex(1)  # displacement [mm]
    got = [h.plot.curves[a].getOriginalDataset()[1][0] for a in "xyz"]
    np.testing.assert_allclose(got, INCLINED_CORNER_DISP_MM, rtol=0.02)  # SPEC §7: within 1-2 %
    _, ref = core_result("thesis_ch3_inclined")
    np.testing.assert_allclose(got, ref.harmonic.displacement_m[0, 1] * 1e3)
    assert h.plot.curves["x"].getOriginalDataset()[0][0] == 15.0
    rows = [h.table.cell_text(r, 0) for r in range(h.table.rowCount())]
    assert rows == ["CG", "Corner"]  # one tone per point (the report's table)
    assert h.table.headers()[4] == "ay [g]"
    assert float(h.table.cell_text(1, 4)) == float(f"{ref.harmonic.acceleration_g[0, 1, 1]:.4g}")
    assert [h.sum_table.cell_text(r, 0) for r in range(h.sum_table.rowCount())] == ["CG", "Corner"]


def test_random_panel_psd_and_rms(window, qtbot, opened):
    opened("thesis_ch3_inclined")
    r = window.show_panel("random")
    r.point.setCurrentText("Corner")
    _, ref = core_result("thesis_ch3_inclined")
    rr = ref.random
    names = list(r.plot.curves)
    assert names[0] == "input PSD" and len(names) == 4
    f, y = r.plot.curves[names[2]].getOriginalDataset()  # the y axis
    np.testing.assert_allclose(f, rr.frequencies_hz)
    np.testing.assert_allclose(y, rr.acceleration_psd_g2_per_hz[:, 1, 1])
    # SPEC §7: corner 0.098 2.162 ~0.628 g-rms (y only excited)
    grms = [float(r.table.cell_text(1, c)) for c in (1, 2, 3)]
    np.testing.assert_allclose(grms, [0.098, 2.162, 0.628], rtol=0.03)
    r.quantity.setCurrentIndex(1)
    r.axis.setCurrentIndex(2)  # y only
    f, d = r.plot.curves[list(r.plot.curves)[1]].getOriginalDataset()
    np.testing.assert_allclose(d, rr.displacement_psd_m2_per_hz[:, 1, 1] * 1e6)


def test_transmissibility_plot_cursor_and_export(window, qtbot, opened, tmp_path):
    opened("thesis_ch3_inclined")
    t = window.show_panel("transmissibility")
    t.point.setCurrentText("Corner")
    t.input_axis.setCurrentIndex(1)  # y
    res = window.document.results
    f = res.frequencies_hz
    ref = res.analysis.model.transmissibility(res.analysis.point_positions_m, f)
    for i, name in enumerate(("Txy", "Tyy", "Tzy")):
        x, y = t.plot.curves[name].getOriginalDataset()
        np.testing.assert_allclose(x, f)
        np.testing.assert_allclose(y, np.abs(ref[:, 1, i, 1]))
    assert f[0] == 1.0 and f[-1] == 50.0
    # transmissibility -> 1 at low frequency for the excited axis
    assert abs(t.plot.curves["Tyy"].getOriginalDataset()[1][0] - 1) < 0.02
    # natural frequencies marked (log axis: the line sits at log10 f)
    marks = sorted(10 ** m.value() for m in t.plot.markers)
    np.testing.assert_allclose(marks, INCLINED_HZ, atol=6e-5)
    # crosshair readout
    text = t.plot.set_cursor(15.0, 1.0)
    assert "x = 15" in text and "Tyy:" in text
    # CSV export round trip
    out = t.plot.export_csv(tmp_path / "t.csv")
    rows = list(csv.reader(out.open()))
    assert rows[0][:2] == ["Txy: frequency [Hz]", "Txy: |T| [-]"]
    col = np.array([float(r[3]) for r in rows[1:]])
    np.testing.assert_allclose(col, np.abs(ref[:, 1, 1, 1]), rtol=1e-9)
    png = t.plot.export_image(tmp_path / "t.png")
    assert png.stat().st_size > 1000
    # editing the range recomputes the grid
    with qtbot.waitSignal(window.document.results_ready, timeout=10000):
        t.f_max.line.setText("200")
        t.f_max.commit()
    assert window.document.results.frequencies_hz[-1] == 200.0
    assert t.plot.curves["Tyy"].getOriginalDataset()[0][-1] == 200.0


def test_tables_copy_to_clipboard(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    modal = window.show_panel("modal")
    text = modal.table.copy_to_clipboard(selected_only=False)
    assert QGuiApplication.clipboard().text() == text
    lines = text.splitlines()
    assert lines[0].split("\t")[:2] == ["mode", "frequency [Hz]"] and len(lines) == 7
    modal.table.clearSelection()
    modal.table.setRangeSelected(QTableWidgetSelectionRange(0, 1, 1, 1), True)
    part = modal.table.copy_to_clipboard(selected_only=True)
    assert part.splitlines() == ["frequency [Hz]", modal.table.cell_text(0, 1), modal.table.cell_text(1, 1)]


def test_limits_panel_margins(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    lim = window.show_panel("limits")
    headers = lim.checks.headers()
    assert headers == ["limit", "sense", "limit value", "worst value", "unit", "where", "margin", "status"]
    worst, margin, status = (headers.index(h) for h in ("worst value", "margin", "status"))
    rows = {lim.checks.cell_text(r, 0): r for r in range(lim.checks.rowCount())}
    r = rows["static isolator deflection"]
    assert lim.checks.cell_text(r, status) == "FAIL"   # OH-6A sags 1.947 mm > 1.5 mm
    # thesis Table 5.6: 1.947 mm (the table prints 4 digits, like the report)
    assert math.isclose(float(lim.checks.cell_text(r, worst)), 1.947, abs_tol=1.1e-3)
    # relax the limit in its field: the margin becomes positive
    with qtbot.waitSignal(window.document.results_ready, timeout=10000):
        lim.fields["static_deflection_mm"].line.setText("2.5")
        lim.fields["static_deflection_mm"].commit()
    rows = {lim.checks.cell_text(r, 0): r for r in range(lim.checks.rowCount())}
    r = rows["static isolator deflection"]
    assert lim.checks.cell_text(r, status) == "PASS"
    value = float(lim.checks.cell_text(r, worst))
    shown = lim.checks.cell_text(r, margin)
    assert shown.endswith(" %") and math.isclose(float(shown[:-2]), 100 * (2.5 - value) / 2.5, abs_tol=0.1)
    # clearing a field removes the limit
    with qtbot.waitSignal(window.document.results_ready, timeout=10000):
        lim.fields["static_deflection_mm"].line.setText("")
        lim.fields["static_deflection_mm"].commit()
    assert window.document.model.optimization.limits.static_deflection_mm is None
    # objective weights
    item = lim.weights.table.item(1, 1)
    item.setText("3")
    assert window.document.model.optimization.objective.weights == {"CG": 1.0, "Lens": 3.0}
    lim.weights.table.item(1, 1).setText("heavy")
    assert lim.weights.error.text() == "Weight of Lens: 'heavy' is not a number"
    assert window.document.model.optimization.objective.weights == {"CG": 1.0, "Lens": 3.0}


def test_vibration_profile_csv_and_generator(window, qtbot, opened, tmp_path):
    opened("oh6a_instrument_panel")
    vib = window.show_panel("vibration")
    assert vib.harmonic_box.isChecked() and not vib.random_box.isChecked()
    # export / import the tone list
    vib.export_tones(tmp_path / "tones.csv")
    window.document.edit(("excitation", "harmonic", "tones", 0, "acceleration_g"), 5.0)
    assert vib.import_tones(tmp_path / "tones.csv") == []
    assert window.document.model.excitation.harmonic.tones[0].acceleration_g == 0.27
    # a random PSD from the propeller generator (C-130B: 2.744 g-rms)
    vib.tabs.setCurrentIndex(2)
    gen = vib.generator
    gen.kind.setCurrentIndex(1)
    assert gen.generate() == []
    exc = window.document.model.excitation
    assert exc.profile.kind == "propeller" and exc.random is not None and exc.harmonic is not None
    assert "2.744 g-rms" in vib.grms.text()
    x, y = vib.psd_plot.curves["breakpoints"].getOriginalDataset()
    np.testing.assert_allclose(x, [p[0] for p in exc.random.psd_g2_per_hz])
    # a typo in a generator field names the field and changes nothing
    gen.fields["propeller"]["shaft_rpm"].setText("fast")
    before = window.document.model
    assert gen.generate() and "profile.shaft_rpm" in gen.error.text()
    assert window.document.model is before
    # the PSD round-trips through CSV
    vib.export_psd(tmp_path / "psd.csv")
    assert vib.import_psd(tmp_path / "psd.csv") == []
    assert window.document.model.excitation.random.psd_g2_per_hz == exc.random.psd_g2_per_hz
    bad = tmp_path / "bad.csv"
    bad.write_text("frequency [Hz],psd [g^2/Hz]\n10,0.1\n5,0.1\n")
    problems = vib.import_psd(bad)
    assert problems and "must increase" in vib.file_error.text()
    # switching a tone's unit converts its amplitude at the tone frequency
    tones = vib.tones.model
    col = [c.header for c in tones.columns].index("Unit")
    assert tones.setData(tones.index(0, col), "mm")
    d = window.document.model.excitation.harmonic.tones[0].displacement_mm
    assert math.isclose(d, 0.27 * 9.80665 / (2 * math.pi * 8.1) ** 2 * 1e3, rel_tol=1e-9)
    # removing the harmonic excitation, undoably
    vib.tabs.setCurrentIndex(0)
    vib.harmonic_box.setChecked(False)
    assert window.document.model.excitation.harmonic is None
    window.undo_action.trigger()
    assert window.document.model.excitation.harmonic is not None


def test_result_pages_show_the_chosen_operating_temperature(window, qtbot, opened):
    opened("oh6a_neoprene_temperatures")
    doc = window.document
    every = doc.results.analysis.by_temperature
    assert [r.temperature_c for r in every] == [-40.0, 23.0, 71.0]
    modal = window.show_panel("modal")
    assert modal.temperature_box.isVisible() and modal.temperature.count() == 3
    np.testing.assert_allclose(modal.frequencies(), every[0].modal.frequencies_hz, atol=6e-5)
    modal.temperature.setCurrentIndex(2)
    modal.temperature.activated.emit(2)  # as a click picks it
    assert doc.display_temperature == 2
    np.testing.assert_allclose(modal.frequencies(), every[2].modal.frequencies_hz, atol=6e-5)
    assert "Results at 71 °C" in modal.notice.text()
    assert not np.allclose(every[0].modal.frequencies_hz, every[2].modal.frequencies_hz, rtol=1e-2)  # stiffer cold
    # every page and the layout view follow; the limits stay the worst over all temperatures
    static = window.show_panel("static")
    assert static.temperature.currentIndex() == 2
    assert f"{every[2].modal.frequencies_hz[0]:.3f} Hz" in window.layout_view.mode_combo.itemText(1)
    summary = window.show_panel("summary")
    assert summary.temperatures_box.isVisible() and summary.temperatures.rowCount() == 3
    assert summary.key.cell_text(0, 2) == f"{every[2].modal.frequencies_hz[0]:.4f}"
    assert doc.shown_results.limits is doc.results.limits
    # a project with one temperature has no selector; opening another project starts at the first
    opened("oh6a_instrument_panel")
    assert doc.display_temperature == 0 and not window.show_panel("modal").temperature_box.isVisible()
