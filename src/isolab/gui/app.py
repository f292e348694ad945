"""``isolab gui [PROJECT]``: start the application."""

from __future__ import annotations

import sys

from PySide6.QtWidgets import QApplication

from .crash_guard import install_crash_guard
from .main_window import MainWindow, configure_pyqtgraph

__all__ = ["run", "application"]


def application() -> QApplication:
    """The QApplication (created on first use)."""
    app = QApplication.instance()
    if app is None:
        app = QApplication(sys.argv[:1])
    app.setApplicationName("isolab")
    app.setOrganizationName("isolab")
    configure_pyqtgraph()
    return app


def run(project_path=None) -> int:
    """Open the workbench (on ``project_path`` if given) and run the event loop; the exit code."""
    app = application()
    window = MainWindow()
    install_crash_guard(window)  # an internal error: a dialog and a crash log, the document stays open
    window.show()
    if project_path:
        window.open_path(project_path, confirm=False)
    return int(app.exec())
