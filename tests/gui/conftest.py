"""GUI tests: real widgets under the offscreen Qt platform (set before Qt is imported)."""

import os

os.environ["QT_QPA_PLATFORM"] = "offscreen"

from pathlib import Path  # noqa: E402

import pytest  # noqa: E402

from isolab.io.project import example_paths  # noqa: E402

#: the tests' timeouts for the window's background work (an analysis, a study, a report on a worker thread) guard
#: against hangs, they do not time the work: with `make test`'s two test processes on two cores, and whatever else
#: the machine runs, that work takes several times as long as alone, so every qtbot wait gets this many times the
#: timeout written in the test (ISOLAB_TEST_WAIT_SCALE=1 for the timeouts as written)
WAIT_SCALE = float(os.environ.get("ISOLAB_TEST_WAIT_SCALE", "3"))
SCALED_WAITS = ("waitSignal", "waitSignals", "waitUntil", "waitExposed", "waitActive", "waitCallback")


@pytest.fixture
def qtbot(qtbot):
    """pytest-qt's qtbot whose waits allow WAIT_SCALE times their timeout (default 5 s, as pytest-qt's)."""
    for name in SCALED_WAITS:
        wait = getattr(qtbot, name)

        def scaled(*args, _wait=wait, timeout=5000, **kwargs):
            return _wait(*args, timeout=int(timeout * WAIT_SCALE), **kwargs)

        setattr(qtbot, name, scaled)
    return qtbot



@pytest.fixture
def screenshots(tmp_path) -> Path:
    """Where screenshots go: a temporary folder, or ``$ISOLAB_SCREENSHOTS`` when set
    (``make screenshots`` sets it to docs/screenshots to refresh the README's)."""
    target = os.environ.get("ISOLAB_SCREENSHOTS")
    folder = Path(target) if target else tmp_path / "screenshots"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def example(stem_part: str) -> Path:
    """The bundled example whose file name contains ``stem_part``."""
    matches = [p for p in example_paths() if stem_part in p.stem]
    assert matches, f"no example matching {stem_part!r}"
    return matches[0]


def wait_for_analysis(qtbot, window, timeout=20000):
    """Until the results belong to the current model (a slow analysis runs on a worker)."""
    qtbot.waitUntil(lambda: window.document.results_current and not window.document.analysis_pending,
                    timeout=timeout)


@pytest.fixture
def window(qtbot, tmp_path):
    """The main window with its own settings file; closing never prompts."""
    from PySide6.QtCore import QSettings
    from PySide6.QtWidgets import QMessageBox

    from isolab.gui.main_window import MainWindow

    settings = QSettings(str(tmp_path / "isolab-settings.ini"), QSettings.Format.IniFormat)
    w = MainWindow(settings=settings)
    w.ask_save_changes = lambda: QMessageBox.StandardButton.Discard
    qtbot.addWidget(w)
    w.show()
    qtbot.waitExposed(w)
    yield w
    w.shutdown()


@pytest.fixture(scope="module")
def shared_window(qapp, tmp_path_factory):
    """One window for a module's tests that only open projects (keeps the suite quick)."""
    from PySide6.QtCore import QSettings
    from PySide6.QtWidgets import QMessageBox

    from isolab.gui.main_window import MainWindow

    path = tmp_path_factory.mktemp("settings") / "isolab-settings.ini"
    w = MainWindow(settings=QSettings(str(path), QSettings.Format.IniFormat))
    w.ask_save_changes = lambda: QMessageBox.StandardButton.Discard
    w.show()
    yield w
    w.shutdown()
    w.close()
    w.deleteLater()


@pytest.fixture
def opened(window, qtbot):
    """A function opening an example in the window and waiting for its analysis."""

    def open_example(stem_part):
        path = example(stem_part)
        assert window.open_path(path)
        wait_for_analysis(qtbot, window)
        return path

    return open_example
