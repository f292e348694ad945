"""The application as a whole: reports, screenshots of every panel, the Qt boundary."""

import os
import subprocess
import sys

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

from isolab.io import load_project
from isolab.io.catalog import BUNDLED_CATALOG

from .test_editing import type_into


def test_export_pdf_report_and_csv(window, qtbot, opened, tmp_path):
    opened("thesis_ch3_inclined")
    mc = window.show_panel("montecarlo")
    type_into(qtbot, mc.samples.line, "30")
    with qtbot.waitSignal(mc.runner.finished, timeout=30000):
        mc.run()
    pdf = tmp_path / "report.pdf"
    with qtbot.waitSignal(window.report_written, timeout=60000) as blocker:
        window.export_report(pdf)
    assert blocker.args == [str(pdf)]
    assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 10000
    out = tmp_path / "csv"
    with qtbot.waitSignal(window.report_written, timeout=60000):
        window.export_csv(out)
    files = sorted(p.name for p in out.glob("*.csv"))
    assert "index.csv" in files and len(files) > 5


#: (width, height, sub-folder): the README's set, then the two checked sizes
SIZES = ((1500, 940, ""), (1280, 720, "1280x720"), (1920, 1080, "1920x1080"))


def grab_all(window, qtbot, folder, first, skip=()):
    """Screenshots of every panel into ``folder``; returns the paths."""
    saved = []
    for i, key in enumerate(window.panels):
        if key in skip:
            continue
        window.show_panel(key)
        if key in ("transmissibility", "random", "harmonic"):
            window.panels[key].point.setCurrentText("Lens")
        qtbot.waitUntil(lambda: window.panels[key].isVisible(), timeout=2000)
        path = folder / f"{first + i:02d}_{key}.png"
        assert window.grab().save(str(path))
        saved.append(path)
    return saved


def test_screenshots_of_every_panel(window, qtbot, opened, screenshots, tmp_path):
    """Screenshots of every panel at 1500x940 (the README's: ``make screenshots``), 1280x720 and 1920x1080
    (into a temporary folder unless ISOLAB_SCREENSHOTS names one, the two sizes there too with
    ISOLAB_SCREENSHOT_SIZES=1: look at them after a GUI change)."""
    opened("oh6a_helicopter_sine_on_random")  # harmonic and random excitation, limits
    mc = window.show_panel("montecarlo")
    type_into(qtbot, mc.samples.line, "150")
    with qtbot.waitSignal(mc.runner.finished, timeout=30000):
        mc.run()
    mc.env_point.setCurrentText("Lens")
    window.document.set_display_mode(3)
    window.layout_view.animate_box.setChecked(False)
    window.layout_view.set_phase(1.2)
    saved = []
    # the two checked sizes go next to the README's set only when asked for
    sizes_root = screenshots if os.environ.get("ISOLAB_SCREENSHOT_SIZES") else tmp_path

    def folder_of(sub):
        folder = sizes_root / sub if sub else screenshots
        folder.mkdir(parents=True, exist_ok=True)
        return folder

    for w, h, sub in SIZES:
        folder = folder_of(sub)
        window.resize(w, h)
        QApplication.processEvents()
        saved += grab_all(window, qtbot, folder, 1, skip=("optimization", "shock", "types"))
    # the optimization page after a run, on its own example (isolator locations on a grid)
    opened("thesis_case6_discrete_free")
    opt = window.show_panel("optimization")
    type_into(qtbot, opt.population.line, "10")
    type_into(qtbot, opt.generations.line, "6")
    with qtbot.waitSignal(opt.runner.finished, timeout=60000):
        qtbot.mouseClick(opt.run_button, Qt.MouseButton.LeftButton)
    n = list(window.panels).index("optimization") + 1
    for w, h, sub in SIZES:
        folder = folder_of(sub)
        window.resize(w, h)
        QApplication.processEvents()
        for tab in range(opt.tabs.count()):
            opt.tabs.setCurrentIndex(tab)
            path = folder / (f"{n:02d}_optimization.png" if tab == 0 else f"extra_optimization_tab{tab}.png")
            assert window.grab().save(str(path))
            saved.append(path)
    # the shock page on the shock example, the isolator types on the neoprene one (three temperatures)
    for stem, key in (("oh6a_shock", "shock"), ("oh6a_neoprene_temperatures", "types")):
        opened(stem)
        n = list(window.panels).index(key) + 1
        for w, h, sub in SIZES:
            folder = folder_of(sub)
            window.resize(w, h)
            QApplication.processEvents()
            window.show_panel(key)
            qtbot.waitUntil(lambda: window.panels[key].isVisible(), timeout=2000)
            path = folder / f"{n:02d}_{key}.png"
            assert window.grab().save(str(path))
            saved.append(path)
        if key == "shock":
            window.resize(1500, 940)
            window.panels["shock"].plots.setCurrentIndex(1)
            assert window.grab().save(str(screenshots / "extra_shock_spectrum.png"))
            vib = window.show_panel("vibration")
            vib.tabs.setCurrentWidget(vib.shock)
            assert window.grab().save(str(screenshots / "extra_shock_pulses.png"))
    window.resize(1500, 940)
    panel = window.show_panel("modal")  # the operating-temperature selector
    window.document.set_display_temperature(2)
    assert panel.temperature_box.isVisible()
    assert window.grab().save(str(screenshots / "extra_temperature_selector.png"))
    types = window.show_panel("types")
    for tab, name in ((1, "dynamic_table"), (2, "temperature"), (3, "rating")):
        types.details.setCurrentIndex(tab)
        assert window.grab().save(str(screenshots / f"extra_isolator_types_{name}.png"))
    dialog = types.catalog_dialog(BUNDLED_CATALOG)
    qtbot.waitExposed(dialog)
    assert dialog.grab().save(str(screenshots / "extra_isolator_catalog.png"))
    dialog.reject()
    # vibration profile tabs and Monte Carlo result tabs, on their own
    window.show_panel("vibration").tabs.setCurrentIndex(2)
    assert window.grab().save(str(screenshots / "extra_profile_generator.png"))
    opened("c130b")
    vib = window.show_panel("vibration")
    assert vib.tabs.currentIndex() == 1  # the example has a PSD only
    assert window.grab().save(str(screenshots / "extra_random_psd.png"))
    mc = window.show_panel("montecarlo")
    with qtbot.waitSignal(mc.runner.finished, timeout=30000):
        mc.run()
    for i, name in ((1, "histogram"), (2, "psd_envelopes"), (3, "statistics"), (4, "limits")):
        mc.tabs.setCurrentIndex(i)
        assert window.grab().save(str(screenshots / f"extra_montecarlo_{name}.png"))
    assert len(saved) == 3 * len(window.panels) + 3 * (opt.tabs.count() - 1)
    assert all(p.stat().st_size > 20000 for p in saved)


def test_core_optim_io_report_do_not_import_qt():
    code = (
        "import sys\n"
        "import isolab.core, isolab.core.montecarlo, isolab.core.profiles, isolab.optim, isolab.io, "
        "isolab.io.profiles, isolab.report, isolab.report.pdf_report, isolab.report.csv_report, isolab.cli\n"
        "import isolab.cli.gui\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('PySide6', 'pyqtgraph', 'shiboken6') "
        "or m.startswith('isolab.gui'))\n"
        "print(bad)\n"
        "sys.exit(1 if bad else 0)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_gui_command_opens_the_window(monkeypatch, qtbot, tmp_path):
    """``isolab gui PROJECT`` reaches isolab.gui.app.run with the path; the window opens it."""
    import isolab.gui.app as app_module
    from isolab.cli import main

    from .conftest import example

    seen = {}

    class Probe(app_module.MainWindow):
        def __init__(self):
            from PySide6.QtCore import QSettings

            super().__init__(settings=QSettings(str(tmp_path / "s.ini"), QSettings.Format.IniFormat))
            seen["window"] = self
            qtbot.addWidget(self)

    monkeypatch.setattr(app_module, "MainWindow", Probe)
    monkeypatch.setattr(app_module.QApplication, "exec", lambda self: 0)
    path = example("oh6a_instrument")
    assert main(["gui", str(path)]) == 0
    w = seen["window"]
    # a bundled example opens as an untitled copy
    assert w.document.path is None and w.document.copied_from == path.resolve() and w.isVisible()
    assert w.document.model.name == load_project(path).model.name
    w.shutdown()
    own = tmp_path / "own.isoproj"
    own.write_text(path.read_text())
    assert main(["gui", str(own)]) == 0
    w = seen["window"]
    assert w.document.path == own.resolve() and w.document.copied_from is None
    w.shutdown()
