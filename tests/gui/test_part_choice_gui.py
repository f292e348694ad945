"""The optimization page's Parts tab (issue 14 item 1): catalog part choice edited, undone, saved,
run, shown per isolator and applied as the design."""

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

from isolab.io.catalog import BUNDLED_CATALOG, Catalog, dumps_catalog, load_catalog
from isolab.io.project import load_project

from .test_editing import type_into

SMALL = ["SI-10 silicone (typical)", "NR-10 natural rubber (typical)"]
NE05 = "NE-05 neoprene (typical)"


def small_catalog(folder):
    bundled = load_catalog(BUNDLED_CATALOG)
    path = folder / "small parts.yaml"
    path.write_text(dumps_catalog(Catalog("small", tuple(bundled.get(n) for n in SMALL))), encoding="utf-8")
    return path


def tick(editor, key, on=True):
    item = editor.item(*key)
    assert item is not None, key
    item.setCheckState(0, Qt.CheckState.Checked if on else Qt.CheckState.Unchecked)
    QApplication.processEvents()  # the list is rebuilt after the tick's signal


def checked(editor, *key) -> bool:
    return editor.item(*key).checkState(0) == Qt.CheckState.Checked


def test_part_choice_is_edited_undone_and_saved(window, qtbot, opened, tmp_path, screenshots):
    opened("jet_equipment_bay_typical")
    doc = window.document
    opt = window.show_panel("optimization")
    parts = opt.parts
    opt.setup_tabs.setCurrentWidget(parts)
    assert opt.setup_tabs.tabText(opt.setup_tabs.currentIndex()) == "Parts"
    assert not parts.on.isChecked() and not parts.tree.isEnabled()
    # an axial stiffness range first: the part choice replaces it in the same undoable step
    assert doc.edit(("optimization", "variables", "axial_stiffness_n_per_m"), [5000.0, 20000.0]) == []
    assert opt.k_axial.isEnabled()
    steps = doc.undo_stack.count()
    parts.on.setChecked(True)
    var = doc.model.optimization.variables
    assert var.part.types == ["bundled"] and var.part.choose == "single"
    assert var.axial_stiffness_n_per_m is None and doc.undo_stack.count() == steps + 1
    assert "axial stiffness variable" in parts.note.text() and not parts.note.isHidden()
    assert not opt.k_axial.isEnabled() and not opt.part_note.isHidden()
    assert "9 candidate parts" in parts.summary.text()
    assert checked(parts, "catalog", "bundled") and checked(parts, "catalog part", "bundled", NE05)
    # the rows say what one chooses among: stiffness and rating
    row = parts.item("catalog part", "bundled", NE05)
    cells = [row.text(c) for c in range(parts.tree.columnCount())]
    assert cells[:5] == [NE05, "—", "4166.7", "5000", "4166.7"] and "along q" in cells[5] and "5 / 5" in cells[7]
    assert "OptimizationProblem" not in opt.problem_error.text() and "part choice (one part of 9)" in opt.scenario.text()
    doc.undo_stack.undo()
    assert doc.model.optimization.variables.part is None
    assert doc.model.optimization.variables.axial_stiffness_n_per_m == [5000.0, 20000.0]
    assert not parts.on.isChecked() and opt.k_axial.isEnabled()
    doc.undo_stack.redo()
    assert doc.model.optimization.variables.part.types == ["bundled"] and parts.on.isChecked()

    # the last candidate cannot go: a plain message, nothing changes
    steps = doc.undo_stack.count()
    tick(parts, ("catalog", "bundled"), False)
    assert doc.undo_stack.count() == steps and "at least one candidate" in parts.error.text()
    assert checked(parts, "catalog", "bundled")
    # another catalog file: its entry is the file
    catalog = small_catalog(tmp_path)
    assert parts.add_catalog_file(catalog) == []
    assert doc.model.optimization.variables.part.types == ["bundled", str(catalog.resolve())]
    assert parts.error.isHidden()
    tick(parts, ("catalog", "bundled"), False)
    assert doc.model.optimization.variables.part.types == [str(catalog.resolve())]
    assert "2 candidate parts" in parts.summary.text()
    # one part of the bundled catalog: copied into the project's types and named (one step); the
    # list is rebuilt, the keyboard stays on the part
    steps = doc.undo_stack.count()
    parts.tree.setCurrentItem(parts.item("catalog part", "bundled", NE05))
    tick(parts, ("catalog part", "bundled", NE05))
    assert parts.tree.currentItem().data(0, Qt.ItemDataRole.UserRole) == ("catalog part", "bundled", NE05)
    assert doc.undo_stack.count() == steps + 1
    assert [t.name for t in doc.model.isolator_types] == [NE05]
    assert doc.model.optimization.variables.part.types == [str(catalog.resolve()), NE05]
    assert checked(parts, "own", NE05) and checked(parts, "catalog part", "bundled", NE05)
    assert "3 candidate parts" in parts.summary.text()
    # the keyboard: Space on a part unticks and ticks it (one step each)
    parts.tree.setFocus()
    parts.tree.setCurrentItem(parts.item("own", NE05))
    qtbot.keyClick(parts.tree, Qt.Key.Key_Space)
    QApplication.processEvents()
    assert doc.model.optimization.variables.part.types == [str(catalog.resolve())]
    qtbot.keyClick(parts.tree, Qt.Key.Key_Space)
    QApplication.processEvents()
    assert doc.model.optimization.variables.part.types == [str(catalog.resolve()), NE05]
    parts.choose.setCurrentIndex(parts.choose.findData("individual"))
    parts.choose.activated.emit(parts.choose.currentIndex())
    assert doc.model.optimization.variables.part.choose == "individual"
    assert "(3^4 = 81 combinations)" in parts.summary.text()
    # a bad catalog file: a message, no edit, no exception
    bad = tmp_path / "bad.yaml"
    bad.write_text("types: [{name: X}]\n", encoding="utf-8")
    steps = doc.undo_stack.count()
    problems = parts.add_catalog_file(bad)
    assert problems and "bad.yaml" in parts.error.text() and doc.undo_stack.count() == steps
    assert parts.add_catalog_file(tmp_path / "missing.yaml") and "no such file" in parts.error.text()
    # renaming the copied type on the Isolator types page keeps it a candidate
    types_panel = window.show_panel("types")
    model = types_panel.table.model
    model.setData(model.index(0, 0), "NE-05 spare")
    assert doc.model.optimization.variables.part.types == [str(catalog.resolve()), "NE-05 spare"]
    window.show_panel("optimization")
    assert checked(parts, "own", "NE-05 spare")

    for size in ((1280, 720), (1920, 1080)):
        window.resize(*size)
        qtbot.wait(50)
        assert window.grab().save(str(screenshots / f"optimization_parts_{size[0]}.png"))
    # the handle below the set-up tabs gives the candidate list more rows (the results keep their minimum)
    window.resize(1280, 720)
    qtbot.wait(50)
    rows_before = parts.tree.viewport().height()
    top, bottom = opt.split.sizes()
    opt.split.setSizes([top + 200, bottom - 200])
    qtbot.wait(50)
    assert parts.tree.viewport().height() > rows_before + 40  # about twice the rows at 1280x720
    assert opt.tabs.height() >= opt.tabs.minimumHeight()
    assert window.grab().save(str(screenshots / "optimization_parts_dragged_1280.png"))
    opt.split.setSizes([top, bottom])
    opt.setup_tabs.setCurrentIndex(0)
    qtbot.wait(50)
    assert window.grab().save(str(screenshots / "optimization_parts_variables_1280.png"))

    # saved and opened again: the part choice is kept; a catalog beside the project is named relatively
    target = tmp_path / "with parts.isoproj"
    doc.save(target)
    again = load_project(target).model.optimization.variables.part
    assert again.types == [str(catalog.resolve()), "NE-05 spare"] and again.choose == "individual"
    assert parts.entry_for(catalog) == "small parts.yaml" and parts.entry_for(BUNDLED_CATALOG) == "bundled"
    assert window.open_path(target, confirm=False)
    assert window.show_panel("optimization") is opt
    opt.setup_tabs.setCurrentWidget(parts)  # a hidden tab is brought up to date when shown
    assert window.document.model.optimization.variables.part == again
    assert parts.on.isChecked() and parts.choose.currentData() == "individual"
    assert checked(parts, "catalog", str(catalog.resolve())) and checked(parts, "own", "NE-05 spare")
    assert "3 candidate parts" in parts.summary.text()
    # an entry that is neither a type nor a file is listed in red, and unticking it removes it
    doc = window.document
    assert doc.edit(("optimization", "variables", "part", "types"), [str(catalog.resolve()), "ghost"]) == []
    assert "not found" in parts.item("catalog", "ghost").text(0) and checked(parts, "catalog", "ghost")
    assert "ghost" in parts.summary.text() and "neither" in parts.summary.text()
    tick(parts, ("catalog", "ghost"), False)
    assert doc.model.optimization.variables.part.types == [str(catalog.resolve())]
    # display units follow the window's
    doc.set_units("US")
    assert parts.tree.headerItem().text(2) == f"kp [{doc.units.symbol('stiffness')}]" != "kp [N/m]"
    doc.set_units("SI")
    # switched off in one step
    parts.on.setChecked(False)
    assert doc.model.optimization.variables.part is None and not parts.tree.isEnabled()
    # a catalog file added while off switches the part choice on with it, in one step (named relatively)
    steps = doc.undo_stack.count()
    assert parts.add_catalog_file(catalog) == [] and doc.undo_stack.count() == steps + 1
    assert doc.model.optimization.variables.part.types == ["small parts.yaml"]
    assert "2 candidate parts" in parts.summary.text()


def test_an_optimization_with_part_choice_names_the_parts_and_applies_them(window, qtbot, opened, screenshots):
    opened("jet_equipment_bay_typical")
    doc = window.document
    opt = window.show_panel("optimization")
    opt.setup_tabs.setCurrentWidget(opt.parts)
    opt.parts.on.setChecked(True)
    assert opt.parts.set_choose("individual") == []
    type_into(qtbot, opt.population.line, "8")
    type_into(qtbot, opt.generations.line, "8")
    type_into(qtbot, opt.time_limit.line, "6")
    before = doc.model
    with qtbot.waitSignal(opt.runner.finished, timeout=60000):
        opt.run()
    r = opt.result
    assert r.parts is not None and len(r.parts) == 4
    table = opt.design_table
    assert table.headers()[:3] == ["Isolator", "Part", "x [mm]"]
    assert [table.cell_text(i, 1) for i in range(4)] == r.parts
    # the part's static stiffness is shown (the design row names only the type)
    bundled = load_catalog(BUNDLED_CATALOG).core_types()
    kq = bundled[r.parts[0]].stiffness_n_per_m[1]
    assert float(table.cell_text(0, table.headers().index("kq [N/m]"))) == round(kq)
    summary = opt.design_summary.text()
    assert all(p in summary for p in set(r.parts))
    opt.tabs.setCurrentIndex(opt.tabs.indexOf(table.parentWidget()))
    for size in ((1280, 720), (1920, 1080)):
        window.resize(*size)
        qtbot.wait(150)
        assert window.grab().save(str(screenshots / f"optimization_parts_result_{size[0]}.png"))
    # applied: the isolators name their parts, whose records join the project's types (one undo step)
    assert opt.apply_design() == []
    model = doc.model
    assert [iso.type for iso in model.isolators] == r.parts
    assert sorted(t.name for t in model.isolator_types) == sorted(set(r.parts))
    assert doc.results_current or doc.analysis_pending
    doc.undo_stack.undo()
    assert doc.model == before
