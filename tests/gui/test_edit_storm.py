"""An edit storm: random text and numbers into every field and table cell of the model panels, rows
added and deleted, undo / redo and panel switches. No exception, and the document stays a valid
project that saves and reads back."""

from __future__ import annotations

import random

import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication, QLineEdit

from isolab.gui.tables import RecordTable
from isolab.io.project import load_project, parse_project

from .conftest import example, wait_for_analysis

pytestmark = pytest.mark.gui

MODEL_PANELS = ("body", "isolators", "gravity", "points", "vibration", "limits")
HOSTILE = ["", " ", "abc", "-1", "0", "-0", "1e308", "1e400", "-1e400", "nan", "inf", "-inf", "1e15", "1.1e15",
           "1e-300", "9" * 400, "1,5", " 12 ", "\x00", "é", "1e5", "2.5e5", "0x1F", "1_000", "[1, 2]", "{a: 1}",
           "*alias", "&anchor 1", "x" * 5000, "\u202e", "true", "null", "~", "-", ".", "1e", "３"]


def _text(rng: random.Random) -> str:
    choice = rng.random()
    if choice < 0.45:
        return rng.choice(HOSTILE)
    if choice < 0.8:
        return repr(rng.choice([rng.uniform(-1e4, 1e4), rng.uniform(0, 1), 10 ** rng.uniform(-20, 20)]))
    return str(rng.randint(-10, 10**6))


def _lines(panel):
    return [w for w in panel.findChildren(QLineEdit)
            if w.isVisible() and w.isEnabled() and not w.isReadOnly()
            and not any(isinstance(p, RecordTable) for p in _parents(w))]


def _parents(widget):
    p = widget.parent()
    while p is not None:
        yield p
        p = p.parent()


@pytest.mark.parametrize("stem, seed", [("instrument_panel", 1), ("neoprene_temperatures", 2)])
def test_edit_storm_keeps_a_valid_saveable_document(window, qtbot, tmp_path, stem, seed):
    rng = random.Random(seed)
    window.open_path(example(stem), confirm=False)
    wait_for_analysis(qtbot, window, timeout=60000)
    doc = window.document
    panel = window.show_panel("body")
    edits = 0
    for step in range(140):
        action = rng.random()
        if action < 0.1:
            panel = window.show_panel(rng.choice(MODEL_PANELS))
        elif action < 0.18:
            (doc.undo_stack.undo if rng.random() < 0.6 else doc.undo_stack.redo)()
        elif action < 0.55:
            lines = _lines(panel)
            if lines:
                line = rng.choice(lines)
                line.setText(_text(rng))
                line.editingFinished.emit()
                edits += 1
        else:
            tables = [t for t in panel.findChildren(RecordTable) if t.isVisible()]
            if tables:
                table = rng.choice(tables)
                model = table.model
                if rng.random() < 0.06 and model.rowCount() > 0:
                    table.select_row(rng.randrange(model.rowCount()))
                    (table.add_row if rng.random() < 0.5 else table.delete_row)()
                elif model.rowCount() and model.columnCount():
                    index = model.index(rng.randrange(model.rowCount()), rng.randrange(model.columnCount()))
                    if model.flags(index) & Qt.ItemFlag.ItemIsEditable:
                        model.setData(index, _text(rng), Qt.ItemDataRole.EditRole)
                        edits += 1
        if step % 10 == 0:
            QApplication.processEvents()
    assert edits > 60
    for key in MODEL_PANELS + ("summary", "modal", "static", "harmonic", "random"):
        window.show_panel(key)
        QApplication.processEvents()
    wait_for_analysis(qtbot, window, timeout=60000)
    # the document is a valid project: it parses, saves and reads back as it is
    data = doc.model.model_dump(mode="python", exclude_none=True)
    parse_project(data)
    saved = doc.save(tmp_path / "storm.isoproj")
    assert load_project(saved).model.model_dump(mode="python", exclude_none=True) == data
