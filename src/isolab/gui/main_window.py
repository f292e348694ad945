"""The isolab workbench window: navigation, panels, layout dock, menus and files.

Bundled examples open as untitled copies (File ▸ Save asks for a new name, so an
example is never overwritten, and the Save dialog never starts in the examples
folder). Saving and exporting say what they did in the status bar; an export runs on a
worker thread with a busy indicator. Display units (View ▸ Units) are remembered.
"""

from __future__ import annotations

import gc
import time
from pathlib import Path

import pyqtgraph as pg
from PySide6.QtCore import QSettings, Qt, Signal
from PySide6.QtGui import QAction, QActionGroup, QKeySequence
from PySide6.QtWidgets import (
    QDialog,
    QDialogButtonBox,
    QDockWidget,
    QFileDialog,
    QLabel,
    QMainWindow,
    QMessageBox,
    QPlainTextEdit,
    QProgressBar,
    QScrollArea,
    QSplitter,
    QStackedWidget,
    QTreeWidget,
    QTreeWidgetItem,
    QVBoxLayout,
    QWidget,
)

from ..core.units import DEFAULT_UNIT_SYSTEM, MS_PER_S, UNIT_SYSTEMS
from ..io.project import EXAMPLES_DIR, ProjectError, example_paths
from .about import about_html
from .document import ProjectDocument
from .units import DisplayUnits
from .layout_view import LayoutPanel
from .panel_isolator_types import IsolatorTypesPanel
from .panel_montecarlo import MonteCarloPanel
from .panel_optimization import OptimizationPanel
from .panel_shock import ShockPanel
from .panels_model import BodyPanel, GravityPanel, IsolatorsPanel, LimitsPanel, PointsPanel, VibrationPanel
from .panels_results import HarmonicPanel, ModalPanel, RandomPanel, StaticPanel, SummaryPanel, TransmissibilityPanel
from .workers import TaskRunner

__all__ = ["MainWindow", "ProblemsDialog", "configure_pyqtgraph", "PANELS", "is_example"]

FILE_FILTER = "isolab projects (*.isoproj);;All files (*)"
MAX_RECENT = 8


def configure_pyqtgraph():
    """White plots with black text, antialiased (engineering plots)."""
    pg.setConfigOptions(background="w", foreground="k", antialias=True)


def is_example(path) -> bool:
    """True for a file of the bundled examples folder (opened as an untitled copy)."""
    try:
        return Path(path).resolve().parent == EXAMPLES_DIR.resolve()
    except OSError:
        return False


#: (group, [(key, label, panel class)]) in the order of the engineer's work
PANELS = (
    ("Model", [
        ("body", "Rigid body", BodyPanel),
        ("isolators", "Isolators", IsolatorsPanel),
        ("types", "Isolator types", IsolatorTypesPanel),
        ("gravity", "Gravity", GravityPanel),
        ("points", "Points of interest", PointsPanel),
        ("vibration", "Vibration profile", VibrationPanel),
        ("limits", "Limits and objective", LimitsPanel),
    ]),
    ("Results", [
        ("summary", "Summary", SummaryPanel),
        ("modal", "Modal", ModalPanel),
        ("static", "Static", StaticPanel),
        ("harmonic", "Harmonic", HarmonicPanel),
        ("random", "Random", RandomPanel),
        ("transmissibility", "Transmissibility", TransmissibilityPanel),
        ("shock", "Shock", ShockPanel),
    ]),
    ("Studies", [
        ("montecarlo", "Monte Carlo", MonteCarloPanel),
        ("optimization", "Optimization", OptimizationPanel),
    ]),
)


class ProblemsDialog(QDialog):
    """Every problem of a file that could not be opened, with its key path."""

    def __init__(self, path, problems, parent=None):
        super().__init__(parent)
        self.problems = list(problems)
        self.setWindowTitle("Cannot open project")
        lay = QVBoxLayout(self)
        n = len(self.problems)
        head = QLabel(f"<b>{Path(path).name}</b> was not opened ({n} problem{'s' if n != 1 else ''}); "
                      "the current project is unchanged.")
        head.setWordWrap(True)
        lay.addWidget(head)
        self.text = QPlainTextEdit("\n".join(self.problems))
        self.text.setReadOnly(True)
        self.text.setMinimumSize(560, 180)
        lay.addWidget(self.text)
        buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Close)
        buttons.rejected.connect(self.reject)
        buttons.accepted.connect(self.accept)
        lay.addWidget(buttons)


class MainWindow(QMainWindow):
    """The workbench. ``settings`` (QSettings) keeps the recent files, the last folder and the units."""

    report_written = Signal(str)
    report_failed = Signal(str)

    def __init__(self, settings: QSettings | None = None, parent=None):
        super().__init__(parent)
        configure_pyqtgraph()
        self.settings = settings if settings is not None else QSettings("isolab", "isolab")
        self.document = ProjectDocument(self)
        self.document.set_units(str(self.settings.value("display_units", DEFAULT_UNIT_SYSTEM)))
        self.report_runner = TaskRunner(self)
        self.report_runner.finished.connect(lambda p: self._report_done(str(p)))
        self.report_runner.failed.connect(self._report_error)
        self.report_runner.running_changed.connect(self._export_running)
        self._export_started = 0.0
        self._export_what = ""
        self.problems_dialog: ProblemsDialog | None = None
        self.message_box: QMessageBox | None = None
        self.resize(1500, 940)
        self._build_panels()
        self._build_layout_dock()
        self._build_menus()
        self._build_status()
        self.document.dirty_changed.connect(lambda *_: self.update_title())
        self.document.path_changed.connect(self.update_title)
        self.document.project_changed.connect(self.update_title)
        self.document.results_ready.connect(self._results_status)
        self.document.rejected_changed.connect(self._results_status)
        self.document.recompute_now()
        self.update_title()
        self.show_panel("isolators")
        # ~200 000 long-lived objects (the modules of numpy, scipy, Qt, pyqtgraph, pydantic,
        # the report writers) would make every full garbage collection a 100-250 ms pause of
        # the event loop: they are moved out of the collector's way
        gc.freeze()

    # -- construction -------------------------------------------------------------------
    def _build_panels(self):
        self.nav = QTreeWidget()
        self.nav.setHeaderHidden(True)
        self.nav.setMinimumWidth(140)
        self.nav.setMaximumWidth(220)
        self.stack = QStackedWidget()
        self.panels: dict[str, QWidget] = {}
        self._nav_items: dict[str, QTreeWidgetItem] = {}
        self._pages: dict[str, QScrollArea] = {}
        for group, entries in PANELS:
            top = QTreeWidgetItem([group])
            top.setFlags(Qt.ItemFlag.ItemIsEnabled)
            font = top.font(0)
            font.setBold(True)
            top.setFont(0, font)
            self.nav.addTopLevelItem(top)
            for key, label, cls in entries:
                panel = cls(self.document)
                self.panels[key] = panel
                scroll = QScrollArea()
                scroll.setWidgetResizable(True)
                scroll.setFrameShape(QScrollArea.Shape.NoFrame)
                scroll.setWidget(panel)
                self.stack.addWidget(scroll)
                self._pages[key] = scroll
                item = QTreeWidgetItem([label])
                item.setData(0, Qt.ItemDataRole.UserRole, key)
                top.addChild(item)
                self._nav_items[key] = item
        self.nav.expandAll()
        self.nav.currentItemChanged.connect(self._nav_changed)
        split = QSplitter()
        split.addWidget(self.nav)
        split.addWidget(self.stack)
        split.setStretchFactor(1, 1)
        split.setSizes([170, 800])
        self.setCentralWidget(split)

    def _build_layout_dock(self):
        self.layout_view = LayoutPanel(self.document)
        self.layout_dock = QDockWidget("Layout", self)
        self.layout_dock.setObjectName("layout_dock")
        self.layout_dock.setWidget(self.layout_view)
        self.layout_dock.setMinimumWidth(300)
        self.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, self.layout_dock)
        self.resizeDocks([self.layout_dock], [440], Qt.Orientation.Horizontal)

    def resizeEvent(self, event):
        super().resizeEvent(event)
        # the dock takes about a third of the window: the pages keep room for their tables
        if not getattr(self, "_dock_sized", False) or abs(event.size().width() - event.oldSize().width()) > 50:
            self._dock_sized = True
            width = max(300, min(560, int(0.3 * event.size().width())))
            self.resizeDocks([self.layout_dock], [width], Qt.Orientation.Horizontal)

    def _action(self, text, slot, shortcut=None, tip=""):
        act = QAction(text, self)
        act.triggered.connect(lambda *_: slot())
        if shortcut is not None:
            act.setShortcut(shortcut)
        if tip:
            act.setStatusTip(tip)
            act.setToolTip(tip)
        return act

    def _build_menus(self):
        self._build_file_menu()
        self._build_edit_menu()
        self._build_view_menu()
        self._build_analysis_menu()
        h = self.menuBar().addMenu("&Help")
        self.about_action = self._action("&About isolab", self.about)
        h.addAction(self.about_action)

    def _build_file_menu(self):
        m = self.menuBar().addMenu("&File")
        self.new_action = self._action("&New", self.new_project, QKeySequence.StandardKey.New)
        self.open_action = self._action("&Open…", self.open_dialog, QKeySequence.StandardKey.Open)
        m.addAction(self.new_action)
        m.addAction(self.open_action)
        self.examples_menu = m.addMenu("Open &example (as an untitled copy)")
        for path in example_paths():
            self.examples_menu.addAction(self._action(path.stem.replace("_", " "), lambda p=path: self.open_path(p)))
        self.recent_menu = m.addMenu("Open &recent")
        self._fill_recent()
        m.addSeparator()
        self.save_action = self._action("&Save", self.save, QKeySequence.StandardKey.Save)
        self.save_as_action = self._action("Save &as…", self.save_as, QKeySequence.StandardKey.SaveAs)
        m.addAction(self.save_action)
        m.addAction(self.save_as_action)
        m.addSeparator()
        self.report_action = self._action("Export &report (PDF)…", self.export_report_dialog, QKeySequence("Ctrl+P"))
        self.csv_action = self._action("Export &CSV…", self.export_csv_dialog, QKeySequence("Ctrl+Shift+E"))
        m.addAction(self.report_action)
        m.addAction(self.csv_action)
        m.addSeparator()
        self.close_action = self._action("&Close project", self.close_project, QKeySequence.StandardKey.Close,
                                         "Close the project (asks to save changes) and start an empty one")
        m.addAction(self.close_action)
        m.addAction(self._action("&Quit", self.close, QKeySequence.StandardKey.Quit))

    def _build_edit_menu(self):
        e = self.menuBar().addMenu("&Edit")
        self.undo_action = self.document.undo_stack.createUndoAction(self, "&Undo")
        self.undo_action.setShortcut(QKeySequence.StandardKey.Undo)
        self.redo_action = self.document.undo_stack.createRedoAction(self, "&Redo")
        self.redo_action.setShortcuts([QKeySequence.StandardKey.Redo, QKeySequence("Ctrl+Y")])
        e.addAction(self.undo_action)
        e.addAction(self.redo_action)

    def _build_view_menu(self):
        v = self.menuBar().addMenu("&View")
        v.addAction(self.layout_dock.toggleViewAction())
        units = v.addMenu("Display &units")
        self.unit_actions = {}
        group = QActionGroup(self)
        for key in UNIT_SYSTEMS:
            act = QAction(DisplayUnits.label_of(key), self, checkable=True)
            act.setChecked(key == self.document.units.key)
            act.triggered.connect(lambda _=False, k=key: self.set_units(k))
            group.addAction(act)
            units.addAction(act)
            self.unit_actions[key] = act
        v.addSeparator()
        for i, key in enumerate(self.panels):
            label = self._nav_items[key].text(0)
            act = self._action(label, lambda k=key: self.show_panel(k))
            if i < 9:
                act.setShortcut(QKeySequence(f"Ctrl+{i + 1}"))
            v.addAction(act)
        v.addSeparator()
        v.addAction(self._action("Next panel", lambda: self._step_panel(+1), QKeySequence("Ctrl+PgDown")))
        v.addAction(self._action("Previous panel", lambda: self._step_panel(-1), QKeySequence("Ctrl+PgUp")))

    def _build_analysis_menu(self):
        a = self.menuBar().addMenu("&Analysis")
        a.addAction(self._action("&Recompute now", self.document.recompute_now, QKeySequence("F5")))
        a.addSeparator()
        self.run_mc_action = self._action("Run &Monte Carlo", self.run_montecarlo, QKeySequence("Ctrl+M"),
                                          "Run the Monte Carlo study with the project's settings")
        self.run_opt_action = self._action("Run &optimization", self.run_optimization,
                                           QKeySequence("Ctrl+Shift+O"), "Run the optimization of the project")
        self.stop_action = self._action("&Stop running studies", self.stop_studies, QKeySequence("Ctrl+."),
                                        "Stop the Monte Carlo run and the optimization (results so far are kept)")
        for act in (self.run_mc_action, self.run_opt_action, self.stop_action):
            a.addAction(act)

    def _build_status(self):
        self.status_label = QLabel()
        self.status_label.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        # a normal (not permanent) widget: showMessage() feedback replaces it for a while
        self.statusBar().addWidget(self.status_label, 1)
        self.busy = QProgressBar()
        self.busy.setRange(0, 0)
        self.busy.setMaximumWidth(120)
        self.busy.setMaximumHeight(14)
        self.busy.hide()
        self.statusBar().addPermanentWidget(self.busy)

    # -- navigation ------------------------------------------------------------------------
    def _nav_changed(self, item, _previous=None):
        if item is None:
            return
        key = item.data(0, Qt.ItemDataRole.UserRole)
        if key:
            self.stack.setCurrentWidget(self._pages[key])

    def show_panel(self, key: str) -> QWidget:
        """Bring panel ``key`` (``"isolators"``, ``"modal"``, ...) to the front."""
        self.nav.setCurrentItem(self._nav_items[key])
        return self.panels[key]

    def current_panel_key(self) -> str:
        item = self.nav.currentItem()
        return item.data(0, Qt.ItemDataRole.UserRole) if item else ""

    def _step_panel(self, step):
        keys = list(self.panels)
        cur = self.current_panel_key()
        i = keys.index(cur) if cur in keys else 0
        self.show_panel(keys[(i + step) % len(keys)])

    # -- units -------------------------------------------------------------------------------
    def set_units(self, key: str) -> None:
        """Show lengths, stiffness, forces and masses in another system (View ▸ Display units)."""
        self.document.set_units(key)
        self.settings.setValue("display_units", self.document.units.key)
        for k, act in self.unit_actions.items():
            act.setChecked(k == self.document.units.key)
        self.statusBar().showMessage(f"Display units: {self.document.units.label} (files keep mm, N/m, kg)", 4000)

    # -- studies -----------------------------------------------------------------------------
    def run_montecarlo(self) -> int:
        panel = self.show_panel("montecarlo")
        return panel.run()

    def run_optimization(self) -> int:
        panel = self.show_panel("optimization")
        return panel.run()

    def stop_studies(self) -> None:
        stopped = []
        for key in ("montecarlo", "optimization"):
            panel = self.panels[key]
            if panel.running:
                panel.stop()
                stopped.append(self._nav_items[key].text(0))
        self.statusBar().showMessage(f"Stopping: {', '.join(stopped)}" if stopped else "No study is running", 4000)

    # -- title and status ----------------------------------------------------------------------
    def update_title(self):
        doc = self.document
        if doc.path:
            name = doc.path.name
        elif doc.copied_from is not None:
            name = f"untitled copy of {doc.copied_from.name}"
        else:
            name = "unsaved project"
        self.setWindowTitle(f"{name}{'*' if doc.dirty else ''} — {doc.model.name} — isolab")

    def _results_status(self):
        res = self.document.results
        if res is None:
            self.status_label.setStyleSheet("")
            self.status_label.setText("Analysing…" if self.document.analysis_pending else "")
            return
        if not res.ok:
            self.status_label.setStyleSheet("color: #c62828;")
            self.status_label.setText(f"Analysis failed: {res.error}")
            return
        f = res.analysis.modal.frequencies_hz
        bad = [c.label for c in res.limits if not bool(c.ok)]
        rejected = self.document.rejected
        warn = bad or rejected or res.warnings
        self.status_label.setStyleSheet("color: #c62828;" if bad or rejected else ("color: #a15c00;" if warn else ""))
        text = f"Analysed in {res.elapsed_s * MS_PER_S:.0f} ms — natural frequencies {f[0]:.2f} … {f[-1]:.2f} Hz"
        if res.limits:
            text += f" — limits: {len(res.limits) - len(bad)} of {len(res.limits)} met"
            if bad:
                text += " (violated: " + ", ".join(bad) + ")"
        if res.warnings:
            text += f" — {len(res.warnings)} warning{'s' if len(res.warnings) > 1 else ''} (Summary page)"
        if rejected:
            text += f" — last valid design: {len(rejected)} typed value{'s' if len(rejected) > 1 else ''} rejected"
        self.status_label.setText(text)
        self.status_label.setToolTip("\n".join([w.text for w in res.warnings] + list(rejected.values())))

    # -- files -------------------------------------------------------------------------------
    def ask_save_changes(self):
        """Save / Discard / Cancel before the current changes would be lost."""
        return QMessageBox.question(
            self, "Unsaved changes",
            f"The project “{self.document.model.name}” has unsaved changes. Save them?",
            QMessageBox.StandardButton.Save | QMessageBox.StandardButton.Discard | QMessageBox.StandardButton.Cancel,
            QMessageBox.StandardButton.Save,
        )

    def confirm_discard(self) -> bool:
        """True when the current project may be replaced (saved, discarded or clean)."""
        if not self.document.dirty:
            return True
        answer = self.ask_save_changes()
        if answer == QMessageBox.StandardButton.Save:
            return self.save()
        return answer == QMessageBox.StandardButton.Discard

    def new_project(self) -> bool:
        if not self.confirm_discard():
            return False
        self.document.new()
        self.statusBar().showMessage("New project", 3000)
        return True

    def close_project(self) -> bool:
        """File ▸ Close: the project is closed (after Save / Discard / Cancel), an empty one starts."""
        name = self.document.path.name if self.document.path else self.document.model.name
        if not self.confirm_discard():
            return False
        self.document.new()
        self.statusBar().showMessage(f"Closed {name}", 4000)
        return True

    def _start_folder(self) -> str:
        """Where file dialogs start: the project's folder or the last one used, never the examples."""
        candidates = []
        if self.document.path is not None:
            candidates.append(self.document.path.parent)
        last = self.settings.value("last_folder", "")
        if last:
            candidates.append(Path(str(last)))
        candidates.append(Path.home())
        for c in candidates:
            try:
                if c.is_dir() and c.resolve() != EXAMPLES_DIR.resolve():
                    return str(c)
            except OSError:
                continue
        return str(Path.home())

    def _remember_folder(self, path):
        folder = Path(path).resolve().parent
        if folder != EXAMPLES_DIR.resolve():
            self.settings.setValue("last_folder", str(folder))

    def open_dialog(self):
        if not self.confirm_discard():
            return
        name, _ = QFileDialog.getOpenFileName(self, "Open project", self._start_folder(), FILE_FILTER)
        if name:
            self.open_path(name, confirm=False)

    def open_path(self, path, *, confirm=True) -> bool:
        """Open a project file (a bundled example as an untitled copy); a broken file lists its
        problems and changes nothing."""
        if confirm and not self.confirm_discard():
            return False
        copy = is_example(path)
        try:
            self.document.load(path, as_copy=copy)
        except ProjectError as exc:
            self.problems_dialog = ProblemsDialog(path, exc.problems, self)
            self.problems_dialog.open()
            self.statusBar().showMessage(f"Could not open {Path(path).name}: {len(exc.problems)} problem(s)", 8000)
            return False
        if copy:
            self.statusBar().showMessage(f"Opened the example {Path(path).name} as an untitled copy: Save asks for "
                                         "a file name", 6000)
        else:
            self._add_recent(self.document.path)
            self._remember_folder(self.document.path)
            self.statusBar().showMessage(f"Opened {self.document.path}", 4000)
        return True

    def save(self) -> bool:
        if self.document.path is None:
            return self.save_as()
        return self.save_to(self.document.path)

    def save_as_name(self) -> str:
        """The file name the Save As dialog proposes (never in the examples folder)."""
        doc = self.document
        if doc.path is not None and doc.path.parent.resolve() != EXAMPLES_DIR.resolve():
            return str(doc.path)
        stem = doc.copied_from.stem if doc.copied_from is not None else (
            "".join(c if c.isalnum() or c in "-_ " else "_" for c in doc.model.name).strip() or "project")
        return str(Path(self._start_folder()) / f"{stem}.isoproj")

    def ask_save_path(self) -> str:
        name, _ = QFileDialog.getSaveFileName(self, "Save project as", self.save_as_name(), FILE_FILTER)
        return name

    def save_as(self) -> bool:
        name = self.ask_save_path()
        if not name:
            self.statusBar().showMessage("Not saved", 3000)
            return False
        if not name.endswith(".isoproj"):
            name += ".isoproj"
        if is_example(name):
            self._notify("Not saved", "The bundled examples cannot be overwritten: choose another folder.")
            return False
        return self.save_to(name)

    def save_to(self, path) -> bool:
        try:
            saved = self.document.save(path)
        except (OSError, ProjectError, ValueError) as exc:
            self._notify("Save failed", f"Could not save {path}:\n{exc}")
            return False
        self._add_recent(saved)
        self._remember_folder(saved)
        self.statusBar().showMessage(f"Saved {saved}", 5000)
        return True

    def recent_files(self) -> list[str]:
        value = self.settings.value("recent_files", [])
        if isinstance(value, str):
            value = [value]
        return [str(v) for v in (value or [])]

    def _add_recent(self, path):
        if path is None:
            return
        path = str(Path(path).resolve())
        files = [p for p in self.recent_files() if p != path]
        files.insert(0, path)
        self.settings.setValue("recent_files", files[:MAX_RECENT])
        self.settings.sync()
        self._fill_recent()

    def _fill_recent(self):
        self.recent_menu.clear()
        files = self.recent_files()
        for p in files:
            self.recent_menu.addAction(self._action(p, lambda p=p: self.open_path(p)))
        if files:
            self.recent_menu.addSeparator()
            self.recent_menu.addAction(self._action("Clear list", self._clear_recent))
        self.recent_menu.setEnabled(bool(files))

    def _clear_recent(self):
        self.settings.setValue("recent_files", [])
        self._fill_recent()

    # -- reports ------------------------------------------------------------------------------
    def _studies_for_report(self):
        """The Monte Carlo run and the optimization of the current design (older runs are not reported)."""
        return (self.document.study("montecarlo", current_only=True),
                self.document.study("optimization", current_only=True))

    def _current_results(self):
        return self.document.recompute_now() if not self.document.results_current else self.document.results

    def export_report(self, path) -> int:
        """Write the PDF report on a worker thread; ``report_written(path)`` when done."""
        from ..report.pdf_report import write_pdf_report

        res = self._current_results()
        if not res.ok:
            self._report_error(f"no report: the analysis failed ({res.error})")
            return 0
        project = self.document.project
        mc, opt = self._studies_for_report()
        self._start_export(f"the report {path}")
        return self.report_runner.start(
            lambda progress, cancel: write_pdf_report(project, res.analysis, path, montecarlo=mc, optimization=opt))

    def export_csv(self, directory) -> int:
        """Write the CSV tables and curves into ``directory`` on a worker thread."""
        from ..report.csv_report import write_csv_report

        res = self._current_results()
        if not res.ok:
            self._report_error(f"no CSV export: the analysis failed ({res.error})")
            return 0
        project = self.document.project
        mc, opt = self._studies_for_report()
        self._start_export(f"the CSV files into {directory}")

        def task(progress, cancel):
            write_csv_report(project, res.analysis, directory, montecarlo=mc, optimization=opt)
            return directory

        return self.report_runner.start(task)

    def _start_export(self, what: str):
        self._export_started = time.perf_counter()
        self._export_what = what
        self.statusBar().showMessage(f"Writing {what}…")

    def _export_running(self, running: bool):
        self.busy.setVisible(running)
        for act in (self.report_action, self.csv_action):
            act.setEnabled(not running)

    def export_report_dialog(self):
        doc = self.document
        stem = doc.path.stem if doc.path else (doc.copied_from.stem if doc.copied_from else "report")
        base = Path(self._start_folder()) / f"{stem}.pdf"
        name, _ = QFileDialog.getSaveFileName(self, "Export report", str(base), "PDF files (*.pdf)")
        if name:
            self._guarded(lambda: self.export_report(name))

    def export_csv_dialog(self):
        name = QFileDialog.getExistingDirectory(self, "Export CSV tables into folder", self._start_folder())
        if name:
            self._guarded(lambda: self.export_csv(name))

    def _guarded(self, fn):
        try:
            fn()
        except ImportError as exc:
            self._report_error(f"this build has no report writer ({exc})")

    def _report_done(self, path):
        elapsed = time.perf_counter() - self._export_started
        self.statusBar().showMessage(f"Wrote {path} ({elapsed:.1f} s)", 8000)
        self.report_written.emit(path)

    def _report_error(self, message):
        self.report_failed.emit(message)
        self._notify("Export failed", message)

    def _notify(self, title: str, message: str):
        """A warning in the status bar and in a window-modal box that does not block the event loop."""
        self.statusBar().showMessage(f"{title}: {message.splitlines()[0]}", 10000)
        self.message_box = QMessageBox(QMessageBox.Icon.Warning, title, message, QMessageBox.StandardButton.Close,
                                       self)
        self.message_box.open()

    # -- misc -----------------------------------------------------------------------------------
    def about(self):
        self.message_box = QMessageBox(QMessageBox.Icon.NoIcon, "About isolab", about_html(),
                                       QMessageBox.StandardButton.Close, self)
        self.message_box.setTextFormat(Qt.TextFormat.RichText)
        self.message_box.open()

    def shutdown(self):
        """Stop every background task (closing)."""
        self.report_runner.shutdown()
        self.document.shutdown()
        for key in ("montecarlo", "optimization"):
            self.panels[key].shutdown()

    def closeEvent(self, event):
        if not self.confirm_discard():
            event.ignore()
            return
        self.shutdown()
        event.accept()
