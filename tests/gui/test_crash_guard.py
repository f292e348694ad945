"""The GUI's last line of defence: a dialog and a crash log; the document stays open and unchanged."""

from __future__ import annotations

import sys
import threading

import pytest

from isolab.gui.crash_guard import install_crash_guard

from .conftest import example

pytestmark = pytest.mark.gui


def _raise(kind=ZeroDivisionError, message="division by zero"):
    try:
        raise kind(message)
    except kind as exc:
        return type(exc), exc, exc.__traceback__


def test_an_internal_error_shows_one_dialog_and_keeps_the_document(window, qtbot, tmp_path, monkeypatch):
    monkeypatch.setenv("ISOLAB_CRASH_DIR", str(tmp_path / "crash"))
    window.open_path(example("instrument_panel"), confirm=False)
    before = window.document.model.model_dump()
    guard = install_crash_guard(window)
    try:
        assert sys.excepthook == guard.handle
        guard.handle(*_raise())
        qtbot.waitUntil(lambda: guard.dialog is not None and guard.dialog.isVisible(), timeout=5000)
        assert "ZeroDivisionError: division by zero" in guard.dialog.text()
        assert str(guard.logs[0]) in guard.dialog.text() and guard.logs[0].exists()
        assert "Traceback (most recent call last)" in guard.dialog.detailedText()
        dialog = guard.dialog
        guard.handle(*_raise(KeyError, "again"))  # while the dialog is open: logged, no second dialog
        qtbot.wait(50)
        assert guard.dialog is dialog and len(guard.logs) == 2
        # a worker thread's exception arrives on the GUI thread
        dialog.close()
        worker = threading.Thread(target=lambda: 1 / 0)
        worker.start()
        worker.join()
        qtbot.waitUntil(lambda: guard.dialog is not dialog and guard.dialog.isVisible(), timeout=5000)
        assert len(guard.logs) == 3
        assert window.isVisible() and window.document.model.model_dump() == before
        saved = window.document.save(tmp_path / "after.isoproj")  # and saveable
        from isolab.io.project import load_project

        assert load_project(saved).model.model_dump() == before
    finally:
        guard.uninstall()
        if guard.dialog is not None:
            guard.dialog.close()
    assert sys.excepthook != guard.handle
