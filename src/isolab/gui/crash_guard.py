"""The GUI's last line of defence: an unexpected exception shows a dialog, writes a crash log
and leaves the application running with the document as it was (never a quit, never a lost edit).

:func:`install_crash_guard` replaces ``sys.excepthook`` and ``threading.excepthook``; an
exception from a worker thread is shown on the GUI thread. While one dialog is open, further
exceptions are only logged (a failing paint event would otherwise open hundreds).
"""

from __future__ import annotations

import sys
import threading
import traceback

from PySide6.QtCore import QObject, Qt, Signal, Slot
from PySide6.QtWidgets import QMessageBox, QWidget

from ..io.crash_log import crash_summary, write_crash_log

__all__ = ["CrashGuard", "install_crash_guard"]


class CrashGuard(QObject):
    """Turns unexpected exceptions into a crash log and one dialog over ``window``."""

    #: (summary, log path or "", traceback text): sent to the GUI thread
    crashed = Signal(str, str, str)

    def __init__(self, window: QWidget | None = None):
        super().__init__(window)
        self.window = window
        self.logs: list = []
        self.dialog: QMessageBox | None = None
        self._previous = None
        self._previous_thread = None
        self.crashed.connect(self._show, Qt.ConnectionType.QueuedConnection)

    def install(self) -> "CrashGuard":
        self._previous, sys.excepthook = sys.excepthook, self.handle
        self._previous_thread, threading.excepthook = threading.excepthook, self._handle_thread
        return self

    def uninstall(self) -> None:
        if sys.excepthook == self.handle and self._previous is not None:
            sys.excepthook = self._previous
        if threading.excepthook == self._handle_thread and self._previous_thread is not None:
            threading.excepthook = self._previous_thread

    def handle(self, exc_type, exc, tb) -> None:
        """``sys.excepthook``: log the exception and tell the user; the event loop goes on."""
        if issubclass(exc_type, KeyboardInterrupt) and self._previous is not None:
            self._previous(exc_type, exc, tb)
            return
        try:
            if exc is None:
                exc = exc_type()
            if exc.__traceback__ is None:
                exc = exc.with_traceback(tb)
            path = write_crash_log(exc, context="isolab gui")
            self.logs.append(path)
            text = "".join(traceback.format_exception(exc_type, exc, tb))
            self.crashed.emit(crash_summary(exc), "" if path is None else str(path), text)
        except Exception:  # noqa: BLE001 - the guard itself must never raise
            pass

    def _handle_thread(self, args) -> None:
        self.handle(args.exc_type, args.exc_value, args.exc_traceback)

    @Slot(str, str, str)
    def _show(self, summary: str, path: str, text: str) -> None:
        if self.dialog is not None and self.dialog.isVisible():
            return
        where = f"The details are in\n{path}\n" if path else "No crash log could be written.\n"
        box = QMessageBox(QMessageBox.Icon.Critical, "isolab: internal error",
                          f"isolab met an internal error and stopped what it was doing:\n\n{summary}\n\n"
                          "Your project is still open and unchanged; save it (under a new name to be safe) "
                          f"before you go on.\n\n{where}This is a bug in isolab: please report it with that file.",
                          QMessageBox.StandardButton.Ok, self.window)
        box.setDetailedText(text)
        box.setWindowModality(Qt.WindowModality.WindowModal)
        box.open()  # not exec(): the event loop keeps running
        self.dialog = box


def install_crash_guard(window: QWidget | None = None) -> CrashGuard:
    """Install a :class:`CrashGuard` over ``window`` (kept alive as its child); returns it."""
    return CrashGuard(window).install()
