"""The isolator types of the project (``isolator_types``, SPEC §8): catalogue parts.

A table of the types (name, part number, static stiffness along p, q, r, constant loss
factor, note) and, for the selected type, its dynamic table (frequency, stiffness
ratio, loss factor at the reference temperature), its temperature model (shift table
or WLF, static-stiffness factor) and its rating, with plots of the stiffness ratio
and the loss factor against frequency at each operating temperature
(:meth:`isolab.core.isolator_types.IsolatorType.stiffness_ratio_and_loss`). Types
are copied from a catalog file or the bundled catalog of typical families
(:mod:`isolab.io.catalog`) so that the project stays self-contained. Renaming a type
renames it in the isolators that use it and among the candidate parts of the
optimization's part choice. Every edit goes through the document (undo, validation,
messages naming the field).
"""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtWidgets import (
    QAbstractItemView,
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QFileDialog,
    QGroupBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QSplitter,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import IsolabError
from ..io.catalog import BUNDLED_CATALOG, Catalog, CatalogError, load_catalog
from ..report.isolator_type_tables import catalog_table, type_curve_frequencies
from .formatting import fmt_num
from .messages import LOSS_FACTOR, POSITIVE, plain_problem
from .panels_model import Panel
from .plots import CURVE_COLORS
from .tables import Column, RecordTable, RecordTableModel, key_column, pair_column, unique_name, vector_column
from .widgets import CopyTable, ErrorLabel, NumberField, PlotView, RangeField, VectorField, form, path_key

__all__ = ["IsolatorTypesPanel", "CatalogDialog", "TYPE_COLUMNS"]

AXES = ("p", "q", "r")

def _static_column(k: int, axis: str) -> Column:
    """kp, kq or kr; typing one states all three directly (the axial form is dropped)."""
    col = vector_column(f"k{axis} static [N/m]", "static_stiffness_n_per_m", k, default=None, width=90,
                        label=f"k{axis}", unit="N/m", kind="stiffness", check=POSITIVE,
                        tooltip=f"static stiffness along the own {axis} axis at the reference temperature")
    put = col.set

    def set_direct(rec, value):
        rec = put(rec, value)
        rec.pop("axial_n_per_m", None)
        rec.pop("axial_to_radial", None)
        return rec

    return replace(col, set=set_direct)


TYPE_COLUMNS = [
    key_column("Name", "name", text=True, width=170, label="name"),
    key_column("Part number", "part_number", text=True, width=100, label="part number"),
    *[_static_column(k, a) for k, a in enumerate(AXES)],
    key_column("η [-]", "loss_factor", width=60, label="η", check=LOSS_FACTOR,
               tooltip="constant loss factor of a type without a dynamic table"),
    key_column("Note", "note", text=True, width=200, label="note"),
]

DYNAMIC_COLUMNS = [
    key_column("Frequency [Hz]", "frequency_hz", label="frequency", unit="Hz", check=POSITIVE),
    key_column("Stiffness ratio [-]", "stiffness_ratio", label="stiffness ratio", check=POSITIVE,
               tooltip="dynamic storage stiffness / static stiffness"),
    key_column("Loss factor [-]", "loss_factor", label="loss factor", check=LOSS_FACTOR),
]
SHIFT_COLUMNS = [pair_column("T [°C]", 0, label="temperature", unit="°C"),
                 pair_column("log10 aT [-]", 1, label="log10 aT", tooltip="log10 of the shift factor (0 at T ref)")]
FACTOR_COLUMNS = [pair_column("T [°C]", 0, label="temperature", unit="°C"),
                  pair_column("factor [-]", 1, label="factor", check=POSITIVE,
                              tooltip="static stiffness at T / at the reference temperature")]


def _new_type(records):
    return {"name": unique_name("T1", [r.get("name") for r in records]), "static_stiffness_n_per_m": [10000.0] * 3,
            "loss_factor": 0.2}


def _rename_type(rec, records):
    """A duplicate's name: ``NE-10 (typical)`` -> ``NE-10 (typical) 2`` (names need not end in a number)."""
    rec = dict(rec)
    existing = [r.get("name") for r in records]
    rec["name"] = unique_name(f"{rec.get('name', 'T')} 2", existing)
    return rec


def _new_dynamic_row(records):
    if not records:
        return {"frequency_hz": 1.0, "stiffness_ratio": 1.0, "loss_factor": 0.1}
    last = dict(records[-1])
    last["frequency_hz"] = float(last.get("frequency_hz") or 1.0) * 10
    return last


def _new_pair(records):
    if not records:
        return [23.0, 0.0]
    return [float(records[-1][0]) + 20.0, records[-1][1]]


class _TypesModel(RecordTableModel):
    """The types table: a new name is also given to the isolators of the type (one edit)."""

    def setData(self, index, value, role=Qt.ItemDataRole.EditRole):
        col = self.columns[index.column()] if index.isValid() else None
        if col is None or col.label != "name" or role != Qt.ItemDataRole.EditRole:
            return super().setData(index, value, role)
        row = index.row()
        old, new = self._records[row].get("name"), str(value).strip()
        if new == old:
            return True
        data = self.document.data()
        data["isolator_types"][row]["name"] = new
        for iso in data.get("isolators", []):
            if iso.get("type") == old:
                iso["type"] = new
        part = ((data.get("optimization") or {}).get("variables") or {}).get("part")
        if part and old in part.get("types", []):  # a candidate of the part choice keeps its place
            part["types"] = [new if t == old else t for t in part["types"]]
        problems = [plain_problem(p, self.document.model) for p in
                    self.document.apply(data, f"Rename isolator type {old} to {new}")]
        rejected = dict(self.rejected)
        if problems:
            rejected[(row, index.column())] = (new, "; ".join(problems))
        else:
            rejected.pop((row, index.column()), None)
        self._set_rejected(rejected)
        self.dataChanged.emit(index, index)
        self.problems.emit([m for _, m in self.rejected.values()])
        return not problems


def _rebind(field, path) -> None:
    """Point a bound field at another key (the selected type's)."""
    field.path = tuple(path)
    field.key = path_key(field.path)
    field.refresh_now()


class CatalogDialog(QDialog):
    """The parts of a catalog; the selected ones are copied into the project."""

    def __init__(self, catalog: Catalog, parent=None):
        super().__init__(parent)
        self.catalog = catalog
        self.setWindowTitle(f"Isolator catalog: {catalog.name}")
        lay = QVBoxLayout(self)
        head = QLabel(f"<b>{catalog.name}</b> — select the parts to copy into the project (the project keeps its "
                      "own copy of each).")
        head.setWordWrap(True)
        lay.addWidget(head)
        self.table = CopyTable()
        self.table.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.table.show_table(catalog_table(catalog))
        self.table.setMinimumSize(1000, 300)
        lay.addWidget(self.table, 1)
        buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Cancel)
        self.copy_button = buttons.addButton("Copy selected into the project", QDialogButtonBox.ButtonRole.AcceptRole)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        lay.addWidget(buttons)

    def selected_names(self) -> list[str]:
        rows = sorted({i.row() for i in self.table.selectedIndexes()})
        return [self.catalog.types[r].name for r in rows]


class IsolatorTypesPanel(Panel):
    title = "Isolator types"
    intro = ("Catalogue parts an isolator can name as its type (Isolators page, Type column): static stiffness "
             "along the own p, q, r axes at the reference temperature, an optional dynamic table (stiffness ratio = "
             "dynamic storage / static stiffness, and loss factor, against frequency; linear in log f, constant "
             "beyond its ends), the temperature model (time-temperature shift, static-stiffness factor) and the "
             "rating. The plots show each type at every operating temperature.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        top = QHBoxLayout()
        self.bundled_button = QPushButton("Add from the bundled catalog (typical)…")
        self.bundled_button.setToolTip("Typical families shipped with isolab: no vendor's data")
        self.bundled_button.clicked.connect(lambda: self.catalog_dialog(BUNDLED_CATALOG))
        self.file_button = QPushButton("Add from a catalog file…")
        self.file_button.clicked.connect(self._open_catalog)
        top.addWidget(self.bundled_button)
        top.addWidget(self.file_button)
        top.addStretch(1)
        self.layout_.addLayout(top)
        self.catalog_error = self.add(ErrorLabel())
        split = QSplitter(Qt.Orientation.Vertical)
        self.table = RecordTable(document, ("isolator_types",), TYPE_COLUMNS, new_record=_new_type,
                                 edit_text="Edit isolator type", model_class=_TypesModel, rename=_rename_type)
        self.table.model.fallback = self._derived
        header = self.table.view.horizontalHeader()
        for i, col in enumerate(TYPE_COLUMNS):  # names whole; the note takes what is left
            header.setSectionResizeMode(i, QHeaderView.ResizeMode.Stretch if col.label == "note"
                                        else QHeaderView.ResizeMode.ResizeToContents)
        self.table.view.setMinimumHeight(110)
        split.addWidget(self.table)
        self.details = QTabWidget()
        self.details.addTab(self._build_curves(), "Curves")
        self.details.addTab(self._build_dynamic(), "Dynamic table")
        self.details.addTab(self._build_temperature(), "Temperature")
        self.details.addTab(self._build_rating(), "Rating")
        split.addWidget(self.details)
        split.setSizes([170, 380])
        self.add(split, 1)
        self.dialog: CatalogDialog | None = None
        self._row = -1
        self.table.view.selectionModel().currentRowChanged.connect(lambda *_: self.show_selected())
        self.when_visible(document.project_changed, self.show_selected)
        self.show_selected()

    # -- construction --------------------------------------------------------------------
    def _build_curves(self) -> QWidget:
        page = QWidget()
        row = QHBoxLayout(page)
        row.setContentsMargins(0, 0, 0, 0)
        self.ratio_plot = PlotView("Stiffness", "frequency [Hz]", "k_dyn / k_static at T ref [-]", log_x=True,
                                   legend_offset=(10, 10))
        self.loss_plot = PlotView("Loss factor", "frequency [Hz]", "loss factor η [-]", log_x=True,
                                  legend_offset=(10, 10))
        for pv in (self.ratio_plot, self.loss_plot):
            pv.legend.setColumnCount(4)  # one line of temperatures above the curves
            row.addWidget(pv)
        return page

    def _build_dynamic(self) -> QWidget:
        page = QWidget()
        lay = QVBoxLayout(page)
        self.dynamic_box = QGroupBox("Frequency-dependent (a dynamic table at the reference temperature)")
        self.dynamic_box.setCheckable(True)
        self.dynamic_box.toggled.connect(self._toggle_dynamic)
        dl = QVBoxLayout(self.dynamic_box)
        f = form()
        self.reference = NumberField(self.document, ("isolator_types", 0, "dynamic", "reference_temperature_c"),
                                     "°C", label="Reference temperature", text="Edit reference temperature",
                                     default=23.0)
        f.addRow("Reference temperature", self.reference)
        dl.addLayout(f)
        self.dynamic = RecordTable(self.document, ("isolator_types", 0, "dynamic", "table"), DYNAMIC_COLUMNS,
                                   new_record=_new_dynamic_row, edit_text="Edit dynamic table", min_rows=2)
        dl.addWidget(self.dynamic, 1)
        lay.addWidget(self.dynamic_box)
        return page

    def _build_temperature(self) -> QWidget:
        page = QWidget()
        row = QHBoxLayout(page)
        shift = QGroupBox("Time-temperature shift (reduced frequency f·aT)")
        sl = QVBoxLayout(shift)
        self.shift_mode = QComboBox()
        for key, label in (("none", "none"), ("table", "table of log10 aT"), ("wlf", "WLF equation")):
            self.shift_mode.addItem(label, key)
        self.shift_mode.activated.connect(lambda *_: self.set_shift_mode(self.shift_mode.currentData()))
        sl.addWidget(self.shift_mode)
        f = form()
        self.wlf_c1 = NumberField(self.document, ("isolator_types", 0, "temperature_shift", "wlf", "c1"),
                                  label="WLF c1", check=POSITIVE, text="Edit WLF c1")
        self.wlf_c2 = NumberField(self.document, ("isolator_types", 0, "temperature_shift", "wlf", "c2_k"), "K",
                                  label="WLF c2", check=POSITIVE, text="Edit WLF c2")
        self.wlf_form = QWidget()
        wf = form(self.wlf_form)
        wf.addRow("c1", self.wlf_c1)
        wf.addRow("c2", self.wlf_c2)
        sl.addLayout(f)
        sl.addWidget(self.wlf_form)
        self.shift_table = RecordTable(self.document, ("isolator_types", 0, "temperature_shift", "table"),
                                       SHIFT_COLUMNS, new_record=_new_pair, edit_text="Edit shift table",
                                       min_rows=2, compact=True)
        sl.addWidget(self.shift_table, 1)
        row.addWidget(shift, 1)
        self.factor_box = QGroupBox("Static-stiffness factor against temperature")
        self.factor_box.setCheckable(True)
        self.factor_box.toggled.connect(self._toggle_factor)
        fl = QVBoxLayout(self.factor_box)
        self.factor_table = RecordTable(self.document, ("isolator_types", 0, "static_factor"), FACTOR_COLUMNS,
                                        new_record=_new_pair, edit_text="Edit static factor", min_rows=2,
                                        compact=True)
        fl.addWidget(self.factor_table, 1)
        row.addWidget(self.factor_box, 1)
        return page

    def _build_rating(self) -> QWidget:
        page = QWidget()
        lay = QVBoxLayout(page)
        box = QGroupBox("Rating (checked as limits when set: static load, deflection, temperatures)")
        f = form(box)
        base = ("isolator_types", 0, "rating")
        absent = (("absent", "not rated"), ("range", "range [min, max]"))
        self.rating_axis = QComboBox()
        for key, label in (("", "the type's axial axis"), ("p", "p"), ("q", "q"), ("r", "r")):
            self.rating_axis.addItem(label, key)
        self.rating_axis.activated.connect(lambda *_: self._set_rating_axis(self.rating_axis.currentData()))
        f.addRow("Axial axis", self.rating_axis)
        self.rating_fields = {
            "axial_load_n": RangeField(self.document, base + ("axial_load_n",), kind="force", modes=absent,
                                       label="Rated axial load", text="Edit rated axial load"),
            "radial_load_n": NumberField(self.document, base + ("radial_load_n",), kind="force", optional=True,
                                         check=POSITIVE, label="Rated radial load", text="Edit rated radial load"),
            "max_deflection_mm": VectorField(self.document, base + ("max_deflection_mm",), kind="length",
                                             labels=("axial", "radial"), optional=True, check=POSITIVE,
                                             label="Rated deflection", text="Edit rated deflection"),
            "temperature_c": RangeField(self.document, base + ("temperature_c",), "°C", modes=absent,
                                        label="Rated temperatures", text="Edit rated temperatures"),
        }
        for key, label in (("axial_load_n", "Axial load"), ("radial_load_n", "Radial load (max)"),
                           ("max_deflection_mm", "Max. deflection"), ("temperature_c", "Temperatures")):
            f.addRow(label, self.rating_fields[key])
        lay.addWidget(box)
        self.rating_error = ErrorLabel()
        lay.addWidget(self.rating_error)
        lay.addStretch(1)
        return page

    # -- state ---------------------------------------------------------------------------
    def current_row(self) -> int:
        n = len(self.document.model.isolator_types)
        row = self.table.current_row()
        return row if 0 <= row < n else (0 if n else -1)

    def kinds(self) -> dict:
        """The project's types as core objects, by name (built once per model: cells ask often)."""
        model = self.document.model
        if getattr(self, "_kinds", (None, None))[0] is not model:
            self._kinds = (model, self.document.project.isolator_types())
        return self._kinds[1]

    def _derived(self, row, col):
        """Grey values a type states otherwise: kp, kq, kr from axial stiffness and ratio; η from its table."""
        types = self.document.model.isolator_types
        if not 0 <= row < len(types):
            return None
        rec = types[row]
        if col.vector_key == "static_stiffness_n_per_m" and rec.static_stiffness_n_per_m is None:
            kind = self.kinds().get(rec.name)
            if kind is not None:
                return (float(kind.stiffness_n_per_m[AXES.index(col.label[1])]),
                        f"from the axial stiffness {fmt_num(rec.axial_n_per_m)} N/m and axial / radial "
                        f"{fmt_num(rec.axial_to_radial)} (type a value to set p, q, r directly)")
        if col.label == "η" and rec.dynamic is not None:
            return "table", "the loss factor is the dynamic table's third column"
        return None

    def _set_path_of(self, row):
        base = ("isolator_types", max(row, 0))
        self.dynamic.model.set_path(base + ("dynamic", "table"))
        self.shift_table.model.set_path(base + ("temperature_shift", "table"))
        self.factor_table.model.set_path(base + ("static_factor",))
        _rebind(self.reference, base + ("dynamic", "reference_temperature_c"))
        _rebind(self.wlf_c1, base + ("temperature_shift", "wlf", "c1"))
        _rebind(self.wlf_c2, base + ("temperature_shift", "wlf", "c2_k"))
        for key, field in self.rating_fields.items():
            _rebind(field, base + ("rating", key))

    def show_selected(self):
        """The details and curves of the selected type."""
        row = self.current_row()
        types = self.document.model.isolator_types
        self.details.setEnabled(row >= 0)
        if row != self._row:
            self._set_path_of(row)
            self._row = row
        rec = types[row] if row >= 0 else None
        for box, on in ((self.dynamic_box, rec is not None and rec.dynamic is not None),
                        (self.factor_box, rec is not None and rec.static_factor is not None)):
            box.blockSignals(True)
            box.setChecked(on)
            box.blockSignals(False)
        shift = rec.temperature_shift if rec is not None else None
        mode = "none" if shift is None else ("wlf" if shift.wlf is not None else "table")
        self.shift_mode.setCurrentIndex(self.shift_mode.findData(mode))
        self.wlf_form.setVisible(mode == "wlf")
        self.shift_table.setVisible(mode == "table")
        axis = rec.rating.axial_axis if rec is not None and rec.rating is not None else None
        self.rating_axis.setCurrentIndex(self.rating_axis.findData(axis or ""))
        self.draw_curves()

    def temperatures(self) -> list:
        """The operating temperatures the curves are drawn at (None: the type's reference temperature)."""
        return list(self.document.model.analysis.temperatures_c or []) or [None]

    def draw_curves(self):
        row = self.current_row()
        types = self.document.model.isolator_types
        for pv in (self.ratio_plot, self.loss_plot):
            pv.begin()
        name = types[row].name if row >= 0 else None
        kind = self.kinds().get(name) if name is not None else None
        shown = {self.ratio_plot: [], self.loss_plot: []}
        if kind is not None:
            f = type_curve_frequencies(self.document.project)
            for j, temp in enumerate(self.temperatures()):
                ratio, eta = kind.stiffness_ratio_and_loss(f, temp)
                factor = float(kind.static_stiffness_factor(temp))
                t = kind.reference_temperature_c if temp is None else temp
                color = CURVE_COLORS[j % len(CURVE_COLORS)]
                label = f"{t:g} °C"
                for pv, y in ((self.ratio_plot, ratio * factor), (self.loss_plot, eta)):
                    y = np.broadcast_to(y, f.shape)
                    pv.add_curve(label, f, y, color=color)
                    shown[pv].append(y)
            self.ratio_plot.set_labels(title=f"{name}: stiffness",
                                       y_label=f"k_dyn / k_static at {kind.reference_temperature_c:g} °C [-]")
            self.loss_plot.set_labels(title=f"{name}: damping")
        else:
            self.ratio_plot.set_labels(title="Stiffness (add a type)")
            self.loss_plot.set_labels(title="Loss factor")
        for pv, values in shown.items():
            pv.end()
            if values:  # room above the curves for the legend (top left)
                lo, hi = float(np.min(values)), float(np.max(values))
                span = hi - lo or 0.1 * abs(hi) or 1.0
                pv.plot.enableAutoRange(axis="x")
                pv.plot.setYRange(lo - 0.05 * span, hi + 0.3 * span, padding=0)
            else:
                pv.autorange()

    # -- edits of the selected type --------------------------------------------------------
    def _edit_type(self, change, text) -> list[str]:
        row = self.current_row()
        if row < 0:
            return []
        data = self.document.data()
        rec = data["isolator_types"][row]
        change(rec)
        problems = [plain_problem(p, self.document.model) for p in self.document.apply(data, text)]
        self.table.error.show_problems(problems)
        if problems:
            self.show_selected()  # the boxes back to the project's state
        return problems

    def _toggle_dynamic(self, on):
        row = self.current_row()
        if row < 0:
            return
        kind = self.kinds().get(self.document.model.isolator_types[row].name)

        def change(rec):
            if on:
                eta = float(kind.nominal_loss_factor) if kind is not None else 0.1
                rec["dynamic"] = {"reference_temperature_c": 23.0, "table": [
                    {"frequency_hz": 1.0, "stiffness_ratio": 1.0, "loss_factor": eta},
                    {"frequency_hz": 1000.0, "stiffness_ratio": 1.0, "loss_factor": eta}]}
                rec.pop("loss_factor", None)
            else:
                rec.pop("dynamic", None)
                rec["loss_factor"] = float(kind.nominal_loss_factor) if kind is not None else 0.1
        self._edit_type(change, "Add dynamic table" if on else "Remove dynamic table")

    def set_shift_mode(self, mode: str) -> list[str]:
        """``"none"``, ``"table"`` or ``"wlf"``: the temperature shift of the selected type."""
        def change(rec):
            shift = rec.get("temperature_shift") or {}
            if mode == "none":
                rec.pop("temperature_shift", None)
            elif mode == "table" and "table" not in shift:
                rec["temperature_shift"] = {"table": [[-40.0, 2.0], [23.0, 0.0], [71.0, -1.0]]}
            elif mode == "wlf" and "wlf" not in shift:
                rec["temperature_shift"] = {"wlf": {"c1": 8.86, "c2_k": 101.6}}
        return self._edit_type(change, f"Temperature shift: {mode}")

    def _toggle_factor(self, on):
        def change(rec):
            if on:
                rec.setdefault("static_factor", [[-40.0, 2.0], [23.0, 1.0], [71.0, 0.9]])
            else:
                rec.pop("static_factor", None)
        self._edit_type(change, "Add static factor" if on else "Remove static factor")

    def _set_rating_axis(self, axis):
        def change(rec):
            rating = rec.setdefault("rating", {})
            if axis:
                rating["axial_axis"] = axis
            else:
                rating.pop("axial_axis", None)
        self.rating_error.show_problems(self._edit_type(change, "Edit rating axial axis"))

    # -- catalogs ---------------------------------------------------------------------------
    def import_types(self, catalog: Catalog, names) -> list[str]:
        """Copy the catalog's types ``names`` into the project (one undoable edit); a name the
        project already has gets a number."""
        data = self.document.data()
        types = data.setdefault("isolator_types", [])
        added = []
        for name in names:
            rec = copy.deepcopy(catalog.get(name).model_dump(mode="python", exclude_none=True))
            existing = [t.get("name") for t in types]
            if rec["name"] in existing:
                rec["name"] = unique_name(f"{rec['name']} 2", existing)
            types.append(rec)
            added.append(rec["name"])
        if not added:
            return []
        problems = [plain_problem(p, self.document.model) for p in
                    self.document.apply(data, f"Add isolator type{'s' if len(added) > 1 else ''} from {catalog.name}")]
        self.catalog_error.show_problems(problems)
        if not problems:
            self.table.select_row(len(types) - 1)
        return problems

    def catalog_dialog(self, path) -> CatalogDialog | None:
        """Open a catalog file and show its parts (non-blocking); a bad file says why."""
        try:
            catalog = load_catalog(path)
        except (CatalogError, IsolabError) as exc:
            problems = getattr(exc, "problems", [str(exc)])
            self.catalog_error.show_problems([f"{path}: {p}" for p in problems[:8]])
            return None
        self.catalog_error.show_problems([])
        self.dialog = CatalogDialog(catalog, self)
        self.dialog.accepted.connect(lambda: self.import_types(catalog, self.dialog.selected_names()))
        self.dialog.open()
        return self.dialog

    def _open_catalog(self):
        name, _ = QFileDialog.getOpenFileName(self, "Isolator catalog", "", "Catalogs (*.yaml *.yml);;All files (*)")
        if name:
            self.catalog_dialog(name)

