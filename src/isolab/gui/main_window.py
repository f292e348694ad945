"""The isolab workbench window: navigation, panels, layout view, menus and files."""

from __future__ import annotations

from pathlib import Path

import pyqtgraph as pg
from PySide6.QtCore import QSettings, Qt, Signal
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import (
    QDialog,
    QDialogButtonBox,
    QDockWidget,
    QFileDialog,
    QLabel,
    QMainWindow,
    QMessageBox,
    QPlainTextEdit,
    QScrollArea,
    QSplitter,
    QStackedWidget,
    QTreeWidget,
    QTreeWidgetItem,
    QVBoxLayout,
    QWidget,
)

from .. import __version__
from ..io.project import ProjectError, example_paths
from .document import ProjectDocument
from .layout_view import LayoutView
from .panels_model import BodyPanel, GravityPanel, IsolatorsPanel, LimitsPanel, PointsPanel, VibrationPanel
from .panels_results import HarmonicPanel, ModalPanel, RandomPanel, StaticPanel, SummaryPanel, TransmissibilityPanel
from .workers import TaskRunner

__all__ = ["MainWindow", "ProblemsDialog", "configure_pyqtgraph", "PANELS"]

FILE_FILTER = "isolab projects (*.isoproj);;All files (*)"
MAX_RECENT = 8


def configure_pyqtgraph():
    """White plots with black text, antialiased (engineering plots)."""
    pg.setConfigOptions(background="w", foreground="k", antialias=True)


def _studies():
    """The Monte Carlo and optimization panels (their engines are separate packages)."""
    out = []
    try:
        from .panel_montecarlo import MonteCarloPanel
    except ImportError:  # the Monte Carlo engine is not part of this build
        MonteCarloPanel = None
    if MonteCarloPanel is not None:
        out.append(("montecarlo", "Monte Carlo", MonteCarloPanel))
    try:
        from .panel_optimization import OptimizationPanel
    except ImportError:  # the optimizer is not part of this build
        OptimizationPanel = None
    if OptimizationPanel is not None:
        out.append(("optimization", "Optimization", OptimizationPanel))
    return out


#: (group, [(key, label, panel class)]) in the order of the engineer's work
PANELS = (
    ("Model", [
        ("body", "Rigid body", BodyPanel),
        ("isolators", "Isolators", IsolatorsPanel),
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
    """The workbench. ``settings`` (QSettings) keeps the recent files."""

    report_written = Signal(str)
    report_failed = Signal(str)

    def __init__(self, settings: QSettings | None = None, parent=None):
        super().__init__(parent)
        configure_pyqtgraph()
        self.settings = settings if settings is not None else QSettings("isolab", "isolab")
        self.document = ProjectDocument(self)
        self.report_runner = TaskRunner(self)
        self.report_runner.finished.connect(lambda p: self._report_done(str(p)))
        self.report_runner.failed.connect(self._report_error)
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
        self.document.recompute_now()
        self.update_title()
        self.show_panel("isolators")

    # -- construction -------------------------------------------------------------------
    def _build_panels(self):
        self.nav = QTreeWidget()
        self.nav.setHeaderHidden(True)
        self.nav.setMinimumWidth(170)
        self.nav.setMaximumWidth(240)
        self.stack = QStackedWidget()
        self.panels: dict[str, QWidget] = {}
        self._nav_items: dict[str, QTreeWidgetItem] = {}
        self._pages: dict[str, QScrollArea] = {}
        groups = list(PANELS)
        studies = _studies()
        if studies:
            groups.append(("Studies", studies))
        for group, entries in groups:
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
        split.setSizes([190, 800])
        self.setCentralWidget(split)

    def _build_layout_dock(self):
        self.layout_view = LayoutView(self.document)
        self.layout_dock = QDockWidget("Layout", self)
        self.layout_dock.setObjectName("layout_dock")
        self.layout_dock.setWidget(self.layout_view)
        self.layout_dock.setMinimumWidth(400)
        self.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, self.layout_dock)
        self.resizeDocks([self.layout_dock], [480], Qt.Orientation.Horizontal)

    def _action(self, text, slot, shortcut=None, tip=""):
        act = QAction(text, self)
        act.triggered.connect(lambda *_: slot())
        if shortcut is not None:
            act.setShortcut(shortcut)
        if tip:
            act.setStatusTip(tip)
        return act

    def _build_menus(self):
        bar = self.menuBar()
        m = bar.addMenu("&File")
        self.new_action = self._action("&New", self.new_project, QKeySequence.StandardKey.New)
        self.open_action = self._action("&Open…", self.open_dialog, QKeySequence.StandardKey.Open)
        m.addAction(self.new_action)
        m.addAction(self.open_action)
        self.examples_menu = m.addMenu("Open &example")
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
        m.addAction(self._action("&Quit", self.close, QKeySequence.StandardKey.Quit))
        e = bar.addMenu("&Edit")
        self.undo_action = self.document.undo_stack.createUndoAction(self, "&Undo")
        self.undo_action.setShortcut(QKeySequence.StandardKey.Undo)
        self.redo_action = self.document.undo_stack.createRedoAction(self, "&Redo")
        self.redo_action.setShortcuts([QKeySequence.StandardKey.Redo, QKeySequence("Ctrl+Y")])
        e.addAction(self.undo_action)
        e.addAction(self.redo_action)
        v = bar.addMenu("&View")
        v.addAction(self.layout_dock.toggleViewAction())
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
        a = bar.addMenu("&Analysis")
        a.addAction(self._action("&Recompute now", self.document.recompute_now, QKeySequence("F5")))
        h = bar.addMenu("&Help")
        h.addAction(self._action("&About isolab", self.about))

    def _build_status(self):
        self.status_label = QLabel()
        self.statusBar().addPermanentWidget(self.status_label, 1)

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

    # -- title and status ----------------------------------------------------------------------
    def update_title(self):
        doc = self.document
        name = doc.path.name if doc.path else "unsaved project"
        self.setWindowTitle(f"{name}{'*' if doc.dirty else ''} — {doc.model.name} — isolab")

    def _results_status(self):
        res = self.document.results
        if res is None:
            return
        if not res.ok:
            self.status_label.setStyleSheet("color: #c62828;")
            self.status_label.setText(f"Analysis failed: {res.error}")
            return
        f = res.analysis.modal.frequencies_hz
        bad = [c.label for c in res.limits if not bool(c.ok)]
        self.status_label.setStyleSheet("color: #c62828;" if bad else "")
        text = f"Analysed in {res.elapsed_s * 1e3:.0f} ms — natural frequencies {f[0]:.2f} … {f[-1]:.2f} Hz"
        if res.limits:
            text += f" — limits: {len(res.limits) - len(bad)} of {len(res.limits)} met"
            if bad:
                text += " (violated: " + ", ".join(bad) + ")"
        self.status_label.setText(text)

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

    def open_dialog(self):
        if not self.confirm_discard():
            return
        start = str(self.document.path.parent) if self.document.path else ""
        name, _ = QFileDialog.getOpenFileName(self, "Open project", start, FILE_FILTER)
        if name:
            self.open_path(name, confirm=False)

    def open_path(self, path, *, confirm=True) -> bool:
        """Open a project file; a broken file lists its problems and changes nothing."""
        if confirm and not self.confirm_discard():
            return False
        try:
            self.document.load(path)
        except ProjectError as exc:
            self.problems_dialog = ProblemsDialog(path, exc.problems, self)
            self.problems_dialog.open()
            self.statusBar().showMessage(f"Could not open {Path(path).name}: {len(exc.problems)} problem(s)", 8000)
            return False
        self._add_recent(self.document.path)
        self.statusBar().showMessage(f"Opened {self.document.path}", 4000)
        return True

    def save(self) -> bool:
        if self.document.path is None:
            return self.save_as()
        return self.save_to(self.document.path)

    def save_as(self) -> bool:
        start = str(self.document.path) if self.document.path else f"{self.document.model.name}.isoproj"
        name, _ = QFileDialog.getSaveFileName(self, "Save project as", start, FILE_FILTER)
        if not name:
            return False
        if not name.endswith(".isoproj"):
            name += ".isoproj"
        return self.save_to(name)

    def save_to(self, path) -> bool:
        try:
            saved = self.document.save(path)
        except (OSError, ProjectError, ValueError) as exc:
            QMessageBox.critical(self, "Save failed", f"Could not save {path}:\n{exc}")
            return False
        self._add_recent(saved)
        self.statusBar().showMessage(f"Saved {saved}", 4000)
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
        """The Monte Carlo run of the current design, and the latest optimization."""
        return self.document.study("montecarlo", current_only=True), self.document.study("optimization")

    def export_report(self, path) -> int:
        """Write the PDF report on a worker thread; ``report_written(path)`` when done."""
        from ..report.pdf_report import write_pdf_report

        res = self.document.recompute_now() if not self.document.results_current else self.document.results
        if not res.ok:
            self._report_error(f"no report: the analysis failed ({res.error})")
            return 0
        project = self.document.project
        mc, opt = self._studies_for_report()
        self.statusBar().showMessage(f"Writing {path}…")
        return self.report_runner.start(
            lambda progress, cancel: write_pdf_report(project, res.analysis, path, montecarlo=mc, optimization=opt))

    def export_csv(self, directory) -> int:
        """Write the CSV tables and curves into ``directory`` on a worker thread."""
        from ..report.csv_report import write_csv_report

        res = self.document.recompute_now() if not self.document.results_current else self.document.results
        if not res.ok:
            self._report_error(f"no CSV export: the analysis failed ({res.error})")
            return 0
        project = self.document.project
        mc, opt = self._studies_for_report()
        self.statusBar().showMessage(f"Writing CSV files into {directory}…")

        def task(progress, cancel):
            write_csv_report(project, res.analysis, directory, montecarlo=mc, optimization=opt)
            return directory

        return self.report_runner.start(task)

    def export_report_dialog(self):
        base = self.document.path.with_suffix(".pdf") if self.document.path else Path("report.pdf")
        name, _ = QFileDialog.getSaveFileName(self, "Export report", str(base), "PDF files (*.pdf)")
        if name:
            self._guarded(lambda: self.export_report(name))

    def export_csv_dialog(self):
        name = QFileDialog.getExistingDirectory(self, "Export CSV tables into folder")
        if name:
            self._guarded(lambda: self.export_csv(name))

    def _guarded(self, fn):
        try:
            fn()
        except ImportError as exc:
            self._report_error(f"this build has no report writer ({exc})")

    def _report_done(self, path):
        self.statusBar().showMessage(f"Wrote {path}", 6000)
        self.report_written.emit(path)

    def _report_error(self, message):
        self.statusBar().showMessage(message, 10000)
        self.report_failed.emit(message)
        self.message_box = QMessageBox(QMessageBox.Icon.Warning, "Export failed", message,
                                       QMessageBox.StandardButton.Close, self)
        self.message_box.open()  # not modal-blocking: the window stays usable

    # -- misc -----------------------------------------------------------------------------------
    def about(self):
        QMessageBox.about(self, "About isolab", f"<b>isolab {__version__}</b><br>Vibration isolation of rigid "
                          "equipment on elastomeric isolators: analysis, Monte Carlo and optimization.")

    def shutdown(self):
        """Stop every background task (closing)."""
        self.report_runner.shutdown()
        for panel in self.panels.values():
            stop = getattr(panel, "shutdown", None)
            if stop is not None:
                stop()

    def closeEvent(self, event):
        if not self.confirm_discard():
            event.ignore()
            return
        self.shutdown()
        event.accept()
