"""The Isolator types page: the type table, its details, the curves per temperature, catalogs."""

import numpy as np
import pytest
from PySide6.QtCore import Qt

from isolab.io.catalog import BUNDLED_CATALOG, load_catalog
from isolab.report.isolator_type_tables import type_curve_frequencies

from .conftest import wait_for_analysis
from .test_editing import type_into

NEOPRENE = "NE-10 neoprene (typical)"


def _col(table, label):
    return [c.label for c in table.model.columns].index(label)


@pytest.fixture
def types(window, qtbot, opened):
    opened("oh6a_neoprene_temperatures")
    panel = window.show_panel("types")
    qtbot.waitUntil(panel.isVisible, timeout=2000)
    return panel


def test_curves_are_the_types_at_each_operating_temperature(window, types):
    doc = window.document
    kind = doc.project.isolator_types()[NEOPRENE]
    f = type_curve_frequencies(doc.project)
    assert list(types.ratio_plot.curves) == ["-40 °C", "23 °C", "71 °C"]
    for temp in (-40.0, 23.0, 71.0):
        ratio, eta = kind.stiffness_ratio_and_loss(f, temp)
        x, y = types.ratio_plot.curves[f"{temp:g} °C"].getOriginalDataset()
        np.testing.assert_allclose(x, f)
        np.testing.assert_allclose(y, ratio * float(kind.static_stiffness_factor(temp)))
        np.testing.assert_allclose(types.loss_plot.curves[f"{temp:g} °C"].getOriginalDataset()[1], eta)
    assert not types.ratio_plot.log_y and types.ratio_plot.log_x
    model = types.table.model
    assert model.data(model.index(0, _col(types.table, "kq"))) == "10000"
    assert model.data(model.index(0, _col(types.table, "η"))) == "table"  # from its dynamic table, in grey


def test_type_edits_rename_the_isolators_and_bad_rows_are_named(window, qtbot, types):
    doc = window.document
    model = types.table.model
    assert model.setData(model.index(0, _col(types.table, "name")), "NE-10 B")
    assert doc.model.isolator_types[0].name == "NE-10 B"
    assert {iso.type for iso in doc.model.isolators} == {"NE-10 B"}  # one edit renames its isolators too
    doc.undo_stack.undo()
    assert {iso.type for iso in doc.model.isolators} == {NEOPRENE} and doc.model.isolator_types[0].name == NEOPRENE
    assert model.setData(model.index(0, _col(types.table, "part number")), "NE-10-A")
    assert doc.model.isolator_types[0].part_number == "NE-10-A"
    dyn = types.dynamic.model
    assert dyn.setData(dyn.index(1, 2), "0.13")
    assert doc.model.isolator_types[0].dynamic.table[1].loss_factor == 0.13
    before = doc.model
    assert not dyn.setData(dyn.index(2, 0), "5")  # 5 Hz after 10 Hz: the table must be sorted
    assert "Type NE-10 neoprene (typical)" in types.dynamic.error.text()
    assert not dyn.setData(dyn.index(0, 1), "-1")
    assert "stiffness ratio must be > 0" in types.dynamic.error.text()
    assert doc.model is before
    dyn.clear_rejected()
    # the temperature model: WLF instead of the shift table, its constants through their fields
    assert types.set_shift_mode("wlf") == []
    assert doc.model.isolator_types[0].temperature_shift.wlf.c1 == pytest.approx(8.86)
    types.details.setCurrentIndex(2)
    type_into(qtbot, types.wlf_c1.line, "9.5")
    assert doc.model.isolator_types[0].temperature_shift.wlf.c1 == 9.5
    types.details.setCurrentIndex(3)
    radial = types.rating_fields["radial_load_n"]
    type_into(qtbot, radial.line, "-3")
    assert radial.problems and "Rated radial load must be > 0" in radial.problems[0]
    type_into(qtbot, radial.line, "20")
    assert doc.model.isolator_types[0].rating.radial_load_n == 20.0
    wait_for_analysis(qtbot, window)


def test_catalog_types_are_copied_into_the_project(window, qtbot, types):
    doc = window.document
    catalog = load_catalog(BUNDLED_CATALOG)
    dialog = types.catalog_dialog(BUNDLED_CATALOG)
    assert dialog.table.rowCount() == len(catalog.types) == 9
    dialog.table.selectRow(0)
    assert dialog.selected_names() == [catalog.types[0].name]
    dialog.accept()
    assert [t.name for t in doc.model.isolator_types] == [NEOPRENE, catalog.types[0].name]
    assert types.current_row() == 1
    # the catalog's axial form shows as kp, kq, kr in grey; typing one states all three
    model = types.table.model
    kind = doc.project.isolator_types()[catalog.types[0].name]
    kp = _col(types.table, "kp")
    assert float(model.data(model.index(1, kp))) == pytest.approx(kind.stiffness_n_per_m[0], rel=1e-9)
    assert model.data(model.index(1, kp), Qt.ItemDataRole.ForegroundRole) is not None
    assert model.setData(model.index(1, kp), "4000")
    rec = doc.model.isolator_types[1]
    assert rec.static_stiffness_n_per_m == [4000.0, *map(float, kind.stiffness_n_per_m[1:])]
    assert rec.axial_n_per_m is None and rec.axial_axis == "q"
    # the same part again gets a new name; a broken catalog file says why and adds nothing
    assert types.import_types(catalog, [catalog.types[0].name]) == []
    assert doc.model.isolator_types[2].name == f"{catalog.types[0].name} 2"
    assert types.catalog_dialog(BUNDLED_CATALOG.parent / "missing.yaml") is None
    assert "no such file" in types.catalog_error.text() and len(doc.model.isolator_types) == 3
