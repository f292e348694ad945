"""What broke an engineer's trust in the workbench (issue 11), one test per defect, and
what was built with it: study results tied to their design, no frozen window, examples
as untitled copies, the stop count, feedback, plain messages on the cell, a layout that
fits, readable plots and numbers, display units, the 3-D view's axes, the study
commands and the report's document control."""

import math

import numpy as np
import pyqtgraph as pg
import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QKeySequence
from PySide6.QtWidgets import QApplication, QTableView

from isolab import __version__
from isolab.core.montecarlo import run_montecarlo
from isolab.core.units import UNIT_SYSTEMS
from isolab.gui import panel_montecarlo
from isolab.gui.formatting import fmt_margin, fmt_num
from isolab.gui.main_window import MainWindow
from isolab.gui.study_panel import STALE_TEXT
from isolab.gui.view3d import CAMERAS, opengl_available, to_gl
from isolab.io import EXAMPLES_DIR, load_project
from isolab.report.layout import VIEWS

from .conftest import example, wait_for_analysis
from .test_editing import edit_cell, type_into


def small_optimization(qtbot, opt):
    type_into(qtbot, opt.population.line, "6")
    type_into(qtbot, opt.generations.line, "3")
    with qtbot.waitSignal(opt.runner.finished, timeout=60000):
        opt.run()
    assert opt.result is not None


def small_montecarlo(qtbot, mc, samples="40"):
    type_into(qtbot, mc.samples.line, samples)
    with qtbot.waitSignal(mc.runner.finished, timeout=30000):
        mc.run()
    assert mc.result is not None


def assert_cleared(window):
    mc, opt = window.panels["montecarlo"], window.panels["optimization"]
    assert mc.result is None and mc.message.text() == "Not run yet." and len(mc.dots_xy[1]) == 0
    assert mc.scatter.plot.titleLabel.text == "Natural frequencies of every sample"
    assert opt.result is None and not opt.apply_button.isEnabled() and opt.design_table.rowCount() == 0
    assert window.document.study("montecarlo") is None and window.document.study("optimization") is None
    assert opt.apply_design() == ["no optimization result to apply"]


# -- 1. study results belong to the design they ran on -----------------------------------

def test_new_and_open_clear_the_study_results(window, qtbot, opened):
    opened("thesis_case1_single_fixed")
    mc, opt = window.show_panel("montecarlo"), window.show_panel("optimization")
    small_montecarlo(qtbot, mc)
    small_optimization(qtbot, opt)
    assert window.new_project()
    assert_cleared(window)
    before = window.document.model
    assert opt.apply_design() and window.document.model is before  # nothing is written into the new project
    opened("thesis_case1_single_fixed")
    small_optimization(qtbot, opt)
    opened("c130b")
    assert_cleared(window)


def test_opening_a_project_abandons_a_running_study(window, qtbot, opened):
    opened("c130b")
    mc = window.show_panel("montecarlo")
    type_into(qtbot, mc.samples.line, "200000")
    with qtbot.waitSignal(mc.runner.progress, timeout=30000):
        mc.run()
    opened("oh6a_instrument_panel")
    assert not mc.runner.running and mc.result is None
    mc.runner.pool.waitForDone(60000)
    QApplication.processEvents()  # whatever the abandoned run still sends is dropped
    assert mc.result is None and window.document.study("montecarlo") is None


def test_apply_is_refused_for_a_stale_result(window, qtbot, opened):
    opened("thesis_case1_single_fixed")
    opt = window.show_panel("optimization")
    small_optimization(qtbot, opt)
    assert opt.apply_button.isEnabled() and not opt.stale_note.isVisible()
    isolators = window.document.model.isolators
    window.document.edit(("body", "mass_kg"), 3.0)  # the design changes after the run
    assert opt.stale_note.isVisible() and opt.stale_note.text() == STALE_TEXT
    assert not opt.apply_button.isEnabled()
    problems = opt.apply_design()
    assert problems and "earlier design" in problems[0] and window.document.model.isolators == isolators
    assert window.document.study("optimization", current_only=True) is None
    window.undo_action.trigger()  # back to the design it ran on: current again
    assert not opt.stale_note.isVisible() and opt.apply_button.isEnabled()
    assert opt.apply_design() == []
    assert [i.stiffness_n_per_m for i in window.document.model.isolators] == [d["stiffness_n_per_m"]
                                                                              for d in opt.result.design]
    # the Monte Carlo page says so too
    mc = window.show_panel("montecarlo")
    small_montecarlo(qtbot, mc)
    assert not mc.stale_note.isVisible()
    window.document.edit(("body", "mass_kg"), 3.5)
    assert mc.stale_note.isVisible() and window.document.study("montecarlo", current_only=True) is None


# -- 2. no frozen window after a large Monte Carlo run --------------------------------------

def test_a_large_cloud_is_drawn_decimated_with_the_density_of_every_sample(window, qtbot, opened, monkeypatch):
    opened("oh6a_instrument_panel")
    mc = window.show_panel("montecarlo")
    monkeypatch.setattr(panel_montecarlo, "DOTS_PER_MODE", 250)
    finished = []
    mc.runner.finished.connect(finished.append)
    small_montecarlo(qtbot, mc, "3000")
    view = finished[0]
    assert isinstance(view, panel_montecarlo.MonteCarloView)  # prepared on the worker thread
    r = mc.result
    valid = r.per_sample["frequencies_hz"][: r.samples][r.valid[: r.samples]]
    x, y = mc.dots_xy
    assert len(y) == 6 * 250  # not 6 x 3000 symbols
    np.testing.assert_allclose(y[:250], valid[:250, 0])
    for k, m in enumerate(view.modes):  # the outline covers every sample of the mode
        assert m.grid_hz[0] == pytest.approx(valid[:, k].min()) and m.grid_hz[-1] == pytest.approx(valid[:, k].max())
        assert 0 < m.half_width.max() <= 0.4
    assert "dots: first 250" in mc.scatter.plot.titleLabel.text


# -- 3. an example opens as an untitled copy ------------------------------------------------

def test_an_example_opens_as_an_untitled_copy_and_save_asks_for_a_name(window, qtbot, opened, tmp_path):
    path = opened("oh6a_instrument_panel")
    original = path.read_bytes()
    doc = window.document
    assert doc.path is None and doc.copied_from == path.resolve()
    assert window.windowTitle().startswith(f"untitled copy of {path.name}")
    assert window.save_as_name() and window.save_as_name().rsplit("/", 1)[0] != str(EXAMPLES_DIR)
    type_into(qtbot, window.show_panel("body").mass.line, "7")
    asked = []
    target = tmp_path / "mine.isoproj"
    window.ask_save_path = lambda: asked.append(window.save_as_name()) or str(target)
    window.save_action.trigger()  # Ctrl+S
    assert len(asked) == 1 and not asked[0].startswith(str(EXAMPLES_DIR))
    assert path.read_bytes() == original and load_project(target).model.body.mass_kg == 7
    assert doc.path == target.resolve() and doc.copied_from is None and not doc.dirty
    # Save As never writes into the examples folder
    window.ask_save_path = lambda: str(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj")
    assert not window.save_as() and path.read_bytes() == original


# -- 4. the stop count -------------------------------------------------------------------------

def test_stopping_early_reports_the_samples_asked_for(window, qtbot, opened, monkeypatch):
    opened("c130b")
    mc = window.show_panel("montecarlo")
    type_into(qtbot, mc.samples.line, "300000")
    calls = []
    real = panel_montecarlo.run_montecarlo
    monkeypatch.setattr(panel_montecarlo, "run_montecarlo",
                        lambda system, settings, *a, **kw: calls.append(settings.samples) or real(system, settings,
                                                                                                 *a, **kw))
    stopped = []

    def stop_at_first_samples(fraction, message):
        if "samples" in message and not stopped:  # the first samples are done
            stopped.append(message)
            mc.stop()

    mc.runner.progress.connect(stop_at_first_samples)
    with qtbot.waitSignal(mc.runner.cancelled, timeout=60000):
        mc.run()
    r = mc.result
    assert calls == [300000] and r.requested == 300000 and 0 < r.samples < 300000
    assert mc.message.text().startswith(f"Stopped: {r.samples} of 300000 samples")


# -- 5. feedback and the Close item ----------------------------------------------------------------

def test_save_and_export_say_what_they_did(window, qtbot, opened, tmp_path):
    opened("oh6a_instrument_panel")
    bar = window.statusBar()
    assert window.save_to(tmp_path / "p.isoproj")
    assert bar.currentMessage() == f"Saved {(tmp_path / 'p.isoproj').resolve()}"
    assert not window.status_label.isVisible()  # the message is shown, not covered by the analysis status
    pdf = tmp_path / "r.pdf"
    with qtbot.waitSignal(window.report_written, timeout=60000):
        window.export_report(pdf)
        assert bar.currentMessage() == f"Writing the report {pdf}…" and window.busy.isVisible()
        assert not window.report_action.isEnabled()
    assert bar.currentMessage().startswith(f"Wrote {pdf} (") and bar.currentMessage().endswith(" s)")
    assert not window.busy.isVisible() and window.report_action.isEnabled()
    bar.clearMessage()
    assert window.status_label.isVisible() and window.status_label.text().startswith("Analysed in")


def test_file_close_closes_the_project(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    assert window.close_action.shortcut() == QKeySequence(QKeySequence.StandardKey.Close)
    window.close_action.trigger()
    assert window.document.model.name == "Untitled" and window.document.copied_from is None
    assert window.statusBar().currentMessage().startswith("Closed ")


# -- 6. plain-language messages on the cell, the last valid design, implausible values ------------

def test_a_rejected_cell_keeps_its_text_and_says_why_in_plain_words(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    panel = window.show_panel("isolators")
    model = panel.table.model
    before = window.document.model
    edit_cell(qtbot, panel.table, 0, "kq [N/m]", "-5000")
    assert panel.table.error.text() == "I1 kq must be > 0 N/m, got -5000"
    idx = model.index(0, 5)
    assert model.data(idx) == "-5000"
    assert model.data(idx, Qt.ItemDataRole.ToolTipRole) == "I1 kq must be > 0 N/m, got -5000"
    assert model.data(idx, Qt.ItemDataRole.BackgroundRole) is not None
    assert window.document.model is before
    # another, valid edit keeps the rejected cell as it is
    edit_cell(qtbot, panel.table, 1, "kp [N/m]", "12000")
    assert window.document.model.isolators[1].stiffness_n_per_m[0] == 12000 and model.data(idx) == "-5000"
    # every result page says it shows the last valid design
    summary = window.show_panel("summary")
    assert summary.notice.isVisible() and "last valid design" in summary.notice.text()
    assert "I1 kq must be > 0 N/m" in summary.notice.text()
    assert "last valid design" in window.status_label.text()
    # correcting the cell clears it all
    window.show_panel("isolators")
    edit_cell(qtbot, panel.table, 0, "kq [N/m]", "15000")
    assert window.document.rejected == {} and not panel.table.error.isVisible()
    assert window.document.model.isolators[0].stiffness_n_per_m[1] == 15000
    window.show_panel("summary")
    assert not summary.notice.isVisible()


def test_a_rejected_field_value_stays_and_the_results_say_they_are_older(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    body = window.show_panel("body")
    type_into(qtbot, body.mass.line, "-1")
    assert body.mass.line.text() == "-1" and body.mass.error.text() == "Mass must be > 0 kg, got -1"
    window.document.edit(("body", "inertia_kgm2", "xx"), 0.04)  # an edit elsewhere keeps the typed text
    assert body.mass.line.text() == "-1" and body.mass.error.isVisible()
    modal = window.show_panel("modal")
    assert "last valid design" in modal.notice.text() and "Mass must be > 0 kg, got -1" in modal.notice.text()
    summary = window.show_panel("summary")
    assert "mass 6.4 kg" in summary.text.text()


def test_implausible_values_are_accepted_with_a_warning(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    panel = window.show_panel("isolators")
    with qtbot.waitSignal(window.document.results_ready, timeout=10000):
        edit_cell(qtbot, panel.table, 0, "kp [N/m]", "1e-9")
    assert window.document.model.isolators[0].stiffness_n_per_m[0] == 1e-9
    assert panel.table.note.isVisible() and "I1 kp = 1e-09 N/m is implausible" in panel.table.note.text()
    assert "warning" in window.status_label.text()
    summary = window.show_panel("summary")
    assert "I1 kp = 1e-09 N/m is implausible" in summary.warnings.text()
    body = window.show_panel("body")
    with qtbot.waitSignal(window.document.results_ready, timeout=10000):
        type_into(qtbot, body.mass.line, "1e6")
    assert "a mass of 1e+06 kg is implausible" in body.mass.note.text()


# -- 7. a layout that fits ----------------------------------------------------------------------------

def clipped_by(widget, top):
    """The ancestor (below ``top``) that cuts ``widget`` off on the right or at the bottom, else None."""
    rect = widget.rect()
    parent = widget.parentWidget()
    while parent is not None and parent is not top:
        corner = widget.mapTo(parent, rect.bottomRight())
        if corner.x() > parent.width() + 1 or corner.y() > parent.height() + 1:
            return parent
        parent = parent.parentWidget()
    return None


@pytest.mark.parametrize("size", [(1280, 720), (1920, 1080)], ids=["1280x720", "1920x1080"])
def test_every_page_fits_the_window(window, qtbot, opened, size):
    opened("oh6a_helicopter_sine_on_random")  # harmonic, random and limits: the fullest pages
    small_montecarlo(qtbot, window.panels["montecarlo"], "60")  # its plots have their titles
    window.resize(*size)
    QApplication.processEvents()
    for key in window.panels:
        window.show_panel(key)
        QApplication.processEvents()
        scroll = window._pages[key]
        assert scroll.horizontalScrollBar().maximum() == 0, f"{key}: page wider than the window"
        assert scroll.verticalScrollBar().maximum() == 0, f"{key}: page taller than the window"
        page = scroll.widget()
        for table in page.findChildren(QTableView):
            if table.isVisible() and table.model() is not None and table.model().columnCount():
                last = table.model().columnCount() - 1
                header = table.horizontalHeader()
                right = header.sectionViewportPosition(last) + header.sectionSize(last)
                assert right <= table.viewport().width() + 1, f"{key}: the last column of a table is cut"
        for child in page.findChildren(pg.PlotWidget) + page.findChildren(QTableView):
            if child.isVisible():  # no plot or table wider or taller than the tab or box it sits in
                assert clipped_by(child, scroll.viewport()) is None, f"{key}: a {type(child).__name__} is cut off"
    # the cursor read-out never widens the page
    t = window.show_panel("transmissibility")
    t.plot.readout.setText("x = 15   y = 1   " + "Tyy: 1.234   " * 40)
    QApplication.processEvents()
    assert window._pages["transmissibility"].horizontalScrollBar().maximum() == 0


def test_choosing_a_tab_does_not_scroll_the_optimization_page(window, qtbot, opened):
    opened("thesis_case6_discrete_free")
    window.resize(1280, 560)  # short enough for the page to scroll
    opt = window.show_panel("optimization")
    QApplication.processEvents()
    bar = window._pages["optimization"].verticalScrollBar()
    assert bar.maximum() > 0
    bar.setValue(bar.maximum() // 2)
    before = bar.value()
    tabbar = opt.tabs.tabBar()
    for i in range(opt.tabs.count()):
        qtbot.mouseClick(tabbar, Qt.MouseButton.LeftButton, pos=tabbar.tabRect(i).center())
        QApplication.processEvents()
        assert opt.tabs.currentIndex() == i and bar.value() == before


# -- 8. transmissibility that an engineer reads ---------------------------------------------------------

def test_transmissibility_scale_direct_and_cross_terms_and_mode_labels(window, qtbot, opened):
    opened("thesis_ch3_inclined")
    t = window.show_panel("transmissibility")
    t.point.setCurrentText("Corner")
    t.input_axis.setCurrentIndex(1)
    res = window.document.results
    direct = np.abs(res.transmissibility[:, 1, 1, 1])
    cross = np.abs(res.transmissibility[:, 1, 0, 1])
    assert cross.min() < direct.min() / 100  # the cross term falls far below the direct one
    lo, hi = t.plot.plot.viewRange()[1]  # log10 units
    assert lo >= math.log10(direct.min()) - 1.2 and hi <= math.log10(direct.max()) + 0.3
    assert t.plot.curves["Tyy"].opts["pen"].widthF() > t.plot.curves["Txy"].opts["pen"].widthF()
    assert t.plot.curves["Txy"].opts["pen"].style() == Qt.PenStyle.DashLine
    assert t.peaks["Tyy"] == f"{fmt_num(direct.max(), '.4g')} at {fmt_num(res.frequencies_hz[np.argmax(direct)], '.4g')} Hz"
    # the labels of the natural frequencies never sit on top of each other
    labelled = sorted(10 ** m.value() for m in t.plot.markers if getattr(m, "label", None) is not None
                      and m.label.format)
    decades = math.log10(res.frequencies_hz[-1] / res.frequencies_hz[0])
    assert all(math.log10(b / a) >= 0.025 * decades for a, b in zip(labelled, labelled[1:]))
    names = [m.label.format for m in t.plot.markers if getattr(m, "label", None) is not None and m.label.format]
    assert names[0] == "f1, f2, f3"  # 15.1, 16.4 and 16.5 Hz share one label
    # dB and linear
    t.plot.set_scale("db")
    np.testing.assert_allclose(t.plot.curves["Tyy"].getData()[1], 20 * np.log10(direct))
    assert "dB" in t.plot.plot.getAxis("left").labelText
    t.plot.set_scale("linear")
    np.testing.assert_allclose(t.plot.curves["Tyy"].getData()[1], direct)
    t.plot.set_scale("log")


# -- 9. numbers, and views oriented as in the report -------------------------------------------------------

def test_numbers_read_well():
    assert fmt_num(10342.018034215) == "10342" and fmt_num(123456.7) == "123457"
    assert fmt_num(0.0012345678) == "0.0012346" and fmt_num(2.5e-5) == "2.5e-05" and fmt_num(-1e-20) == "-1e-20"
    assert fmt_num(3.1613e-13, zero=1e-9) == "0" and fmt_num(-3.1613e-13, zero=1e-9) == "0"
    assert fmt_margin(108.66) == "110× limit" and fmt_margin(-0.298) == "-29.8 %" and fmt_margin(0.0) == "0.0 %"
    assert fmt_margin(-20.0) == "21× limit"  # a value 21 times its upper limit


def test_margins_and_noise_in_the_window(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    lim = window.show_panel("limits")
    rows = {lim.checks.cell_text(r, 0): r for r in range(lim.checks.rowCount())}
    f1 = window.document.results.analysis.modal.frequencies_hz[0]
    assert lim.checks.cell_text(rows["alignment: first natural frequency"], 6) == f"{fmt_num(f1 / 0.1, '.3g')}× limit"
    window.new_project()  # a symmetric box: no static rotation but rounding noise
    summary = window.show_panel("summary")
    row = [summary.key.cell_text(r, 0) for r in range(summary.key.rowCount())].index("static body rotation")
    assert summary.key.cell_text(row, 2) == "0" and summary.key.cell_text(row, 3) == "about x, y, z: 0, 0, 0"


def test_the_views_are_the_reports(window, opened):
    opened("oh6a_instrument_panel")
    views = window.layout_view.views2d.views
    assert set(views) == set(VIEWS)
    for key, v in views.items():
        h, vv, inv_h, inv_v, _ = VIEWS[key]
        vb = v.plot.getViewBox()
        assert (v.h, v.v, vb.xInverted(), vb.yInverted()) == (h, vv, inv_h, inv_v)
    # top view (from +y): I1 at z = +121.5 mm lies below the CG on screen, towards the front view
    vb = views["top"].plot.getViewBox()
    i1 = window.document.model.isolators[0].position_mm
    assert vb.mapViewToScene(QPointF(i1[0], i1[2])).y() > vb.mapViewToScene(QPointF(0.0, 0.0)).y()


# -- also built -------------------------------------------------------------------------------------------

def test_display_units_show_and_take_values_the_file_keeps_si(window, qtbot, opened, tmp_path):
    path = opened("oh6a_instrument_panel")
    panel = window.show_panel("isolators")
    model = panel.table.model
    window.set_units("US")
    assert window.unit_actions["US"].isChecked()
    assert model.headerData(4, Qt.Orientation.Horizontal) == "kp [lbf/in]"
    assert model.headerData(1, Qt.Orientation.Horizontal) == "x [in]"
    assert float(model.data(model.index(0, 4))) == pytest.approx(10000 / 175.12683524647636, rel=1e-9)
    assert float(model.data(model.index(0, 1))) == pytest.approx(-78 / 25.4, rel=1e-9)
    count = window.document.undo_stack.count()
    edit_cell(qtbot, panel.table, 0, "kp [N/m]", model.data(model.index(0, 4)))  # unchanged text: no edit
    assert window.document.undo_stack.count() == count
    edit_cell(qtbot, panel.table, 0, "kp [N/m]", "100")
    assert window.document.model.isolators[0].stiffness_n_per_m[0] == pytest.approx(17512.683524647636)
    body = window.show_panel("body")
    assert body.mass.unit_label.text() == "lb" and float(body.mass.line.text()) == pytest.approx(6.4 / 0.45359237)
    type_into(qtbot, body.mass.line, "10")
    assert window.document.model.body.mass_kg == pytest.approx(4.5359237)
    static = window.show_panel("static")
    assert static.table.headers()[1] == "dx [in]"
    dy = window.document.results.analysis.static.isolator_deflection_m[0, 1] / 0.0254
    assert float(static.table.cell_text(0, 2)) == pytest.approx(dy, rel=1e-4)
    window.set_units("SI (N/mm)")
    assert model.headerData(4, Qt.Orientation.Horizontal) == "kp [N/mm]"
    assert float(model.data(model.index(1, 4))) == 10.0
    assert window.save_to(tmp_path / "u.isoproj")
    text = (tmp_path / "u.isoproj").read_text()
    assert "stiffness_n_per_m:" in text and "mass_kg: 4.5359237" in text and "lbf" not in text
    saved = load_project(tmp_path / "u.isoproj").model
    assert saved.isolators[0].stiffness_n_per_m == pytest.approx([17512.683524647636, 10000.0, 10000.0])
    # the choice is remembered
    again = MainWindow(settings=window.settings)
    qtbot.addWidget(again)
    assert again.document.units.key == "SI (N/mm)"
    window.set_units("SI")
    assert UNIT_SYSTEMS["SI"]["stiffness"].symbol == "N/m" and model.headerData(4, Qt.Orientation.Horizontal) == \
        "kp [N/m]"


def test_the_3d_view_axes_are_the_reports_and_offscreen_falls_back(window, monkeypatch):
    # the scene shows y up: (x, y, z) -> (x, -z, y), a rotation (handedness kept)
    r = np.array([to_gl(e) for e in np.eye(3)])
    assert np.linalg.det(r) == pytest.approx(1.0)

    def camera_direction(name):  # from the target towards the camera, in scene coordinates
        elev, azim = np.radians(CAMERAS[name])
        return np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])

    # Front looks from +z, Top from +y, Side from +x: the report's views
    for name, axis in (("Front", 2), ("Top", 1), ("Side", 0)):
        np.testing.assert_allclose(camera_direction(name), to_gl(np.eye(3)[axis]), atol=1e-12)
    # offscreen (the tests) there is no OpenGL: the dock shows the three views and says why
    panel = window.layout_view
    assert not opengl_available() and panel.view3d is None
    assert panel.tabs.tabText(1) == "3-D (unavailable)" and not panel.tabs.isTabEnabled(1)
    monkeypatch.setenv("ISOLAB_NO_OPENGL", "1")
    assert not opengl_available()


def test_study_commands_in_the_analysis_menu(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    assert window.run_mc_action.shortcut().toString() == "Ctrl+M"
    assert window.run_opt_action.shortcut().toString() == "Ctrl+Shift+O"
    assert window.stop_action.shortcut().toString() == "Ctrl+."
    mc = window.panels["montecarlo"]
    type_into(qtbot, mc.samples.line, "200000")
    with qtbot.waitSignal(mc.runner.cancelled, timeout=60000):
        window.run_mc_action.trigger()
        assert window.current_panel_key() == "montecarlo" and mc.running
        window.stop_action.trigger()
        # read at once: the message stays 4 s, the worker may take longer to stop on a loaded machine
        assert window.statusBar().currentMessage() == "Stopping: Monte Carlo"
    assert not mc.running
    window.stop_action.trigger()
    assert window.statusBar().currentMessage() == "No study is running"


def test_about_names_version_model_source_and_licence(window):
    window.about()
    text = window.message_box.text()
    for part in (f"isolab {__version__}", "6 degrees of freedom", "hysteretic", "Middle East Technical University",
                 "Passive Vibration Isolation Analysis and Optimization Software", "MIT licence"):
        assert part in text
    window.message_box.close()


def test_the_report_carries_the_document_control_the_conclusion_and_the_assumptions(window, qtbot, opened,
                                                                                     tmp_path):
    from pypdf import PdfReader

    opened("oh6a_helicopter_sine_on_random")
    body = window.show_panel("body")
    for key, text in (("document_number", "RPT-0042"), ("revision", "B"), ("author", "A. Engineer"),
                      ("checker", "C. Checker"), ("date", "2025-03-01")):
        type_into(qtbot, body.report_fields[key].line, text)
    assert window.document.model.report.document_number == "RPT-0042"
    saved = tmp_path / "doc.isoproj"
    assert window.save_to(saved)
    assert load_project(saved).model.report.checker == "C. Checker"
    pdf = tmp_path / "doc.pdf"
    with qtbot.waitSignal(window.report_written, timeout=60000):
        window.export_report(pdf)
    pages = PdfReader(str(pdf)).pages
    first = pages[0].extract_text()
    for part in ("Document number RPT-0042", "Revision B", "Author A. Engineer", "Checked by C. Checker",
                 "Date 2025-03-01", "Conclusion: the design violates 1 of 6 limits: static isolator deflection."):
        assert part in first
    everything = " ".join(p.extract_text() for p in pages[:4]).replace("\n", " ")
    assert "1.4 Assumptions of the model" in everything and "The base is rigid" in everything
    assert "axes x, y, z uncorrelated" in everything


# -- the newer project features in the window -------------------------------------------------------------

def test_isolators_of_a_type_show_the_type_and_take_overrides(window, qtbot, opened):
    opened("oh6a_neoprene_temperatures")
    panel = window.show_panel("isolators")
    model = panel.table.model
    headers = [model.headerData(c, Qt.Orientation.Horizontal) for c in range(model.columnCount())]
    assert headers[:3] == ["Name", "Type", "x [mm]"]
    kq = headers.index("kq [N/m]")
    system = window.document.project.system()
    assert float(model.data(model.index(0, kq))) == system.isolators[0].stiffness_n_per_m[1]  # the type's
    assert "from the type NE-10 neoprene (typical)" in model.data(model.index(0, kq), Qt.ItemDataRole.ToolTipRole)
    assert model.data(model.index(0, kq), Qt.ItemDataRole.ForegroundRole) is not None  # grey
    edit_cell(qtbot, panel.table, 0, "kq [N/m]", "12000")  # an override keeps the type and the other springs
    iso = window.document.model.isolators[0]
    assert iso.type == "NE-10 neoprene (typical)" and iso.stiffness_n_per_m == [10000.0, 12000.0, 10000.0]
    assert model.setData(model.index(1, 1), "(own springs)")  # the type's springs become its own
    iso = window.document.model.isolators[1]
    assert iso.type is None and iso.stiffness_n_per_m == list(map(float, system.isolators[1].stiffness_n_per_m))
    assert iso.loss_factor == pytest.approx(system.isolators[1].loss_factor)
    wait_for_analysis(qtbot, window)
    modal = window.show_panel("modal")  # several operating temperatures: the pages say which one they show
    assert "the first of the operating temperatures" in modal.notice.text()


def test_a_slow_analysis_runs_off_the_window_and_the_shock_sway_is_drawn(window, qtbot, opened):
    from isolab.gui.layout_view import sway_envelope_mm

    opened("oh6a_shock")  # shock load cases: far slower than an edit may keep the window waiting
    doc = window.document
    assert doc.analysis_in_background
    shock = doc.results.analysis.shock
    lo, hi = sway_envelope_mm(shock)
    corners = np.asarray(shock.corners_m) * 1e3
    assert np.all(lo <= corners.min(axis=0)) and np.all(hi >= corners.max(axis=0))  # it encloses the box
    x, y = window.layout_view.views2d.views["front"].sway.getData()
    assert (min(x), max(x), min(y), max(y)) == pytest.approx((lo[0], hi[0], lo[1], hi[1]))
    doc.edit(("body", "mass_kg"), 7.0)
    assert doc.analysis_pending and not doc.results_current  # the edit returned; the worker analyses
    wait_for_analysis(qtbot, window)
    assert doc.results.model.body.mass_kg == 7.0 and doc.results.analysis.shock is not None
