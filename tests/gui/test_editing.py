"""Editing through the real widgets: tables, fields, undo/redo, files."""

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QAbstractItemView, QLineEdit, QMessageBox, QPushButton

from isolab.core import analyze
from isolab.io import load_project, parse_project
from isolab.io.project import example_paths

from .conftest import example, wait_for_analysis


def type_into(qtbot, line: QLineEdit, text: str):
    line.setFocus()
    line.selectAll()
    qtbot.keyClicks(line, text)
    qtbot.keyClick(line, Qt.Key.Key_Return)


def edit_cell(qtbot, table, row, header, text):
    """Double-click-style edit of one cell through the view's editor."""
    model = table.model
    col = [c.header for c in model.columns].index(header)
    idx = model.index(row, col)
    view = table.view
    view.setCurrentIndex(idx)
    view.edit(idx)
    editors = [w for w in view.viewport().findChildren(QLineEdit) if w.isVisible()]
    assert editors, "no cell editor opened"
    editor = editors[0]
    editor.selectAll()
    qtbot.keyClicks(editor, text)
    qtbot.keyClick(editor, Qt.Key.Key_Return)
    # the delegate commits on a queued call; wait until the editor has closed
    qtbot.waitUntil(lambda: view.state() != QAbstractItemView.State.EditingState, timeout=3000)


@pytest.mark.parametrize("path", example_paths(), ids=lambda p: p.stem)
def test_window_starts_on_every_example(shared_window, qtbot, path):
    window = shared_window
    assert window.open_path(path)
    wait_for_analysis(qtbot, window)
    assert window.problems_dialog is None
    res = window.document.results
    assert res.ok, res.error
    expected = load_project(path).analyze().modal.frequencies_hz  # at the first operating temperature
    modal = window.show_panel("modal")
    np.testing.assert_allclose(modal.frequencies(), expected, atol=6e-5)
    assert path.name in window.windowTitle()
    for key in window.panels:  # every page can be shown without errors
        window.show_panel(key)
    assert not window.document.dirty


def test_edit_stiffness_in_table_changes_modal_frequencies(window, qtbot, opened):
    path = opened("oh6a_instrument_panel")
    panel = window.show_panel("isolators")
    with qtbot.waitSignal(window.document.results_ready, timeout=10000):
        edit_cell(qtbot, panel.table, 0, "kq [N/m]", "20000")
    assert window.document.model.isolators[0].stiffness_n_per_m == [10000.0, 20000.0, 10000.0]
    assert panel.table.model.data(panel.table.model.index(0, 5)) == "20000"
    data = load_project(path).model.model_dump()
    data["isolators"][0]["stiffness_n_per_m"] = [10000.0, 20000.0, 10000.0]
    expected = analyze(parse_project(data).system()).modal.frequencies_hz
    modal = window.show_panel("modal")
    np.testing.assert_allclose(modal.frequencies(), expected, atol=6e-5)
    before = analyze(load_project(path).system()).modal.frequencies_hz
    assert not np.allclose(expected, before, atol=1e-3)  # the edit did change them
    assert window.document.dirty and window.windowTitle().split(" — ")[0].endswith("*")


def test_invalid_field_value_shows_message_and_leaves_project(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    body = window.show_panel("body")
    before = window.document.model
    count = window.document.undo_stack.count()
    type_into(qtbot, body.mass.line, "-3")
    assert body.mass.error.isVisible()
    assert body.mass.error.text() == "Mass must be > 0 kg, got -3"
    assert window.document.model is before
    assert window.document.undo_stack.count() == count and not window.document.dirty
    type_into(qtbot, body.mass.line, "abc")
    assert body.mass.error.text() == "Mass: 'abc' is not a number"
    assert body.mass.line.text() == "abc"  # the rejected text stays where it was typed
    assert window.document.model is before
    # a valid value clears the message and is applied
    type_into(qtbot, body.mass.line, "7.5")
    assert not body.mass.error.isVisible()
    assert window.document.model.body.mass_kg == 7.5
    assert window.document.rejected == {}


def test_invalid_table_cell_shows_message_under_the_table(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    panel = window.show_panel("isolators")
    before = window.document.model
    edit_cell(qtbot, panel.table, 1, "kp [N/m]", "abc")
    assert panel.table.error.isVisible()
    assert panel.table.error.text() == "I2 kp: 'abc' is not a number"
    edit_cell(qtbot, panel.table, 1, "η [-]", "5")
    assert "I2 η must be ≤ 2, got 5" in panel.table.error.text()
    assert window.document.model is before
    model = panel.table.model
    assert model.data(model.index(1, 4)) == "abc"  # rejected values stay in their cells
    # Escape forgets them: the cells show the project's values again
    panel.table.view.setFocus()
    qtbot.keyClick(panel.table.view, Qt.Key.Key_Escape)
    assert model.data(model.index(1, 4)) == "10000" and not panel.table.error.isVisible()


def test_unstable_layout_is_reported_not_a_crash(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    panel = window.show_panel("isolators")
    for _ in range(3):  # one isolator left: rigid-body modes
        panel.table.select_row(0)
        panel.table.delete_row()
    with qtbot.waitSignal(window.document.results_ready, timeout=10000):
        pass
    assert len(window.document.model.isolators) == 1
    modal = window.show_panel("modal")
    assert "unstable mount layout" in modal.status.text()
    assert "unstable" in window.status_label.text()
    panel = window.show_panel("isolators")
    panel.table.select_row(0)
    panel.table.delete_row()  # the last one cannot go
    assert "at least 1" in panel.table.error.text()


def test_table_row_operations(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    panel = window.show_panel("isolators")
    t = panel.table
    t.select_row(1)
    t.duplicate_row()
    names = [i.name for i in window.document.model.isolators]
    assert names == ["I1", "I2", "I5", "I3", "I4"]
    assert window.document.model.isolators[2].position_mm == window.document.model.isolators[1].position_mm
    t.move_row(-1)
    assert [i.name for i in window.document.model.isolators] == ["I1", "I5", "I2", "I3", "I4"]
    t.select_row(4)
    t.add_row()
    assert [i.name for i in window.document.model.isolators][-1] == "I6"
    t.delete_row()
    assert len(window.document.model.isolators) == 5
    # catalogue helper: axial q = 12000 N/m, ratio 2 -> radial 6000
    panel.k_axial.setText("12000")
    panel.ratio.setText("2")
    panel.axial_axis.setCurrentText("q")
    assert panel.apply_catalogue(all_rows=True) == []
    assert all(i.stiffness_n_per_m == [6000.0, 12000.0, 6000.0] for i in window.document.model.isolators)


def test_undo_redo_of_edits(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    body = window.show_panel("body")
    original = window.document.model
    type_into(qtbot, body.mass.line, "8")
    type_into(qtbot, body.inertia["xx"].line, "0.05")
    assert window.document.model.body.mass_kg == 8 and window.document.model.body.inertia_kgm2.xx == 0.05
    assert window.document.dirty and "*" in window.windowTitle()
    window.undo_action.trigger()
    assert window.document.model.body.inertia_kgm2.xx == original.body.inertia_kgm2.xx
    assert body.inertia["xx"].line.text() == "0.032372241"
    window.undo_action.trigger()
    assert window.document.model == original and not window.document.dirty
    assert "*" not in window.windowTitle()
    window.redo_action.trigger()
    assert window.document.model.body.mass_kg == 8 and body.mass.line.text() == "8"
    assert window.document.dirty
    # the keyboard shortcut goes through the same action
    window.activateWindow()
    qtbot.keyClick(window, Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)
    qtbot.waitUntil(lambda: window.document.model == original, timeout=2000)


def test_save_reopen_and_compare(window, qtbot, opened, tmp_path):
    opened("thesis_ch3_inclined")
    window.show_panel("gravity")
    window.panels["gravity"].gravity.lines[1].setText("-9.80665")
    window.panels["gravity"].gravity.commit()
    type_into(qtbot, window.panels["body"].name.line, "Saved copy")
    edited = window.document.model
    target = tmp_path / "copy.isoproj"
    assert window.save_to(target)
    assert not window.document.dirty and window.document.path == target.resolve()
    assert window.windowTitle().startswith("copy.isoproj — Saved copy")
    assert str(target.resolve()) == window.recent_files()[0]
    assert load_project(target).model == edited
    window.document.new()
    assert window.document.model.name == "Untitled"
    with qtbot.waitSignal(window.document.results_ready, timeout=10000):
        assert window.open_path(target)
    assert window.document.model == edited
    assert [a.text() for a in window.recent_menu.actions()][0] == str(target.resolve())


def test_prompt_before_discarding_changes(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    type_into(qtbot, window.show_panel("body").mass.line, "9")
    asked = []
    window.ask_save_changes = lambda: asked.append(1) or QMessageBox.StandardButton.Cancel
    assert not window.new_project()
    assert window.document.model.body.mass_kg == 9 and asked
    assert not window.open_path(example("c130b"))
    assert window.document.model.body.mass_kg == 9
    window.ask_save_changes = lambda: QMessageBox.StandardButton.Discard
    assert window.new_project()
    assert window.document.model.name == "Untitled" and not window.document.dirty


BROKEN = """\
format: isolab-project/1
name: Broken
body: {mass_kg: -1, inertia_kgm2: {xx: 1, yy: 1, zz: 1}}
isolators:
  - {name: I1, position_mm: [0, 0], stiffness_n_per_m: [1000, 1000, 1000]}
colour: red
"""


def test_open_broken_file_lists_every_problem(window, qtbot, opened, tmp_path):
    path = opened("oh6a_instrument_panel")
    before = window.document.model
    broken = tmp_path / "broken.isoproj"
    broken.write_text(BROKEN)
    assert not window.open_path(broken)
    dialog = window.problems_dialog
    assert dialog is not None and dialog.isVisible()
    text = dialog.text.toPlainText()
    for key in ("body.mass_kg", "isolators[0].position_mm", "colour: unknown key"):
        assert key in text
    assert len(dialog.problems) >= 3
    assert window.document.model is before and window.document.copied_from == path.resolve()
    dialog.close()
    # and a YAML syntax error
    broken.write_text("format: isolab-project/1\nname: [unclosed\n")
    assert not window.open_path(broken)
    assert "YAML syntax" in window.problems_dialog.text.toPlainText()
    assert window.document.model is before


def test_vector_field_error_and_gravity_presets(window, qtbot, opened):
    opened("oh6a_instrument_panel")
    g = window.show_panel("gravity")
    g.gravity.lines[0].setText("x")
    g.gravity.commit()
    assert g.gravity.error.text() == "Gravity gx: 'x' is not a number"
    assert window.document.model.gravity_ms2 == [0.0, -9.81, 0.0]
    # Escape puts the project's value back
    g.gravity.lines[0].setFocus()
    qtbot.keyClick(g.gravity.lines[0], Qt.Key.Key_Escape)
    assert not g.gravity.error.isVisible() and g.gravity.lines[0].text() == "0"
    buttons = {b.text(): b for b in g.findChildren(QPushButton)}
    qtbot.mouseClick(buttons["−Z standard"], Qt.MouseButton.LeftButton)
    assert window.document.model.gravity_ms2 == [0.0, 0.0, -9.80665]
    assert g.gravity.lines[2].text() == "-9.80665" and "(1 g)" in g.magnitude.text()
