"""Editable tables of project records (isolators, points, tones, PSD breakpoints, ...).

:class:`RecordTableModel` is a ``QAbstractTableModel`` over one list of the project
(``path``, e.g. ``("isolators",)``). Editing a cell first checks the typed number
against its :class:`Column` (so that the message names the cell: ``I1 kq must be > 0
N/m, got -5000``), then builds the whole new list and hands it to
:meth:`ProjectDocument.edit`; a rejected value leaves the project unchanged, stays in
its cell (red, with the reason as tool tip) until it is corrected, and
:attr:`RecordTableModel.problems` reports why (the panel shows it under the table).
Columns of a ``kind`` (length, stiffness...) show and take the document's display
units. :class:`RecordTable` adds the add / duplicate / delete / move buttons.
"""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass
from typing import Callable

from PySide6.QtCore import QAbstractTableModel, QModelIndex, Qt, Signal
from PySide6.QtGui import QAction, QBrush, QColor, QKeySequence
from PySide6.QtWidgets import (
    QAbstractItemView,
    QComboBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QStyledItemDelegate,
    QTableView,
    QVBoxLayout,
    QWidget,
)

from .document import ProjectDocument, get_in
from .formatting import fmt
from .messages import ANY, Check, parse_number, plain_problem
from .widgets import ErrorLabel, NoteLabel

__all__ = ["Column", "key_column", "vector_column", "pair_column", "RecordTableModel", "RecordTable",
           "unique_name", "parse_cell"]


def parse_cell(text):
    """A cell's text as a number where it is one; otherwise the text (the schema explains)."""
    if isinstance(text, (int, float)):
        return float(text)
    text = str(text).strip()
    try:
        return float(text)
    except ValueError:
        return text


@dataclass(frozen=True)
class Column:
    """One table column: header (with unit), read and write functions on a record.

    ``label`` names the column in messages (``kq``); ``kind`` (length, stiffness, ...)
    converts to and from the display units; ``check`` bounds a typed number;
    ``unit`` is the file's unit (the header shows the display unit for a ``kind``).
    """

    header: str
    get: Callable
    set: Callable
    choices: tuple = ()
    tooltip: str = ""
    width: int = 0
    label: str = ""
    unit: str = ""
    kind: str | None = None
    check: Check = ANY
    numeric: bool = True
    #: False: the header is the label alone (the table's title gives the unit: narrow tables)
    unit_in_header: bool = True
    #: the record key of a vector column (a missing vector is filled from the model's fallback)
    vector_key: str = ""
    #: choices that depend on the project (e.g. its isolator types), instead of ``choices``
    choices_of: Callable | None = None

    def header_for(self, units) -> str:
        if not self.unit_in_header:
            return self.label
        if self.kind is None or units is None:
            return self.header
        return f"{self.label} [{units.symbol(self.kind)}]"


def key_column(header, key, *, text=False, choices=(), tooltip="", width=0, label="", unit="", kind=None,
               check=ANY) -> Column:
    def get(rec):
        return rec.get(key) if isinstance(rec, dict) else None

    def put(rec, value):
        rec = dict(rec)
        if text or choices:
            rec[key] = str(value).strip()
        else:
            rec[key] = parse_cell(value)
        return rec

    return Column(header, get, put, tuple(choices), tooltip, width, label or header.split(" [")[0], unit, kind, check,
                  not (text or choices))


def vector_column(header, key, index, *, default=(0.0, 0.0, 0.0), tooltip="", width=0, label="", unit="",
                  kind=None, check=ANY, unit_in_header=True) -> Column:
    def get(rec):
        vec = rec.get(key, default)
        return vec[index] if isinstance(vec, (list, tuple)) and len(vec) > index else None

    def put(rec, value):
        rec = dict(rec)
        vec = list(rec.get(key, default) or ())
        vec[index] = parse_cell(value)
        rec[key] = vec
        return rec

    return Column(header, get, put, (), tooltip, width, label or header.split(" [")[0], unit, kind, check,
                  unit_in_header=unit_in_header, vector_key=key)


def pair_column(header, index, tooltip="", *, label="", unit="", kind=None, check=ANY, unit_in_header=True) -> Column:
    """A column of a list of pairs (PSD breakpoints: ``[frequency, level]``)."""

    def get(rec):
        return rec[index]

    def put(rec, value):
        rec = list(rec)
        rec[index] = parse_cell(value)
        return rec

    return Column(header, get, put, (), tooltip, 0, label or header.split(" [")[0], unit, kind, check,
                  unit_in_header=unit_in_header)


def unique_name(prefix, existing) -> str:
    """``prefix`` + the first number that makes a name not in ``existing``."""
    taken = set(existing)
    m = re.match(r"^(.*?)(\d+)$", prefix)
    base = m.group(1) if m else prefix
    n = int(m.group(2)) if m else 1
    while f"{base}{n}" in taken:
        n += 1
    return f"{base}{n}"


class RecordTableModel(QAbstractTableModel):
    """See the module docstring. ``problems`` carries the messages of a rejected edit."""

    problems = Signal(list)

    def __init__(self, document: ProjectDocument, path, columns, edit_text="Edit table", parent=None):
        super().__init__(parent)
        self.document = document
        self.path = tuple(path)
        self.columns = list(columns)
        self.edit_text = edit_text
        self._records = self._read()
        #: (row, column) -> (typed text, message) of rejected values still shown
        self.rejected: dict[tuple[int, int], tuple[str, str]] = {}
        #: ``fallback(row, column) -> (value, why)`` for cells the record leaves empty (an
        #: isolator of a type shows the type's stiffness), or None
        self.fallback: Callable | None = None
        document.project_changed.connect(self.refresh)
        document.units_changed.connect(self._units_changed)

    def _read(self):
        return copy.deepcopy(get_in(self.document.snapshot(), self.path, []) or [])

    def records(self):
        return copy.deepcopy(self._records)

    def refresh(self):
        new = self._read()
        if new == self._records:
            return
        if len(new) == len(self._records):
            self._records = new
            if new:
                self.dataChanged.emit(self.index(0, 0), self.index(len(new) - 1, len(self.columns) - 1))
        else:
            self.beginResetModel()
            self._records = new
            self._set_rejected({})
            self.endResetModel()

    def set_path(self, path) -> None:
        """Show another list of the project (e.g. the time history of the selected pulse)."""
        path = tuple(path)
        if path == self.path:
            return
        self.beginResetModel()
        self._set_rejected({})
        self.path = path
        self._records = self._read()
        self.endResetModel()

    def set_columns(self, columns) -> None:
        """Another set of columns (e.g. with the isolator type once the project has types)."""
        if [c.header for c in columns] == [c.header for c in self.columns]:
            return
        self.beginResetModel()
        self.columns = list(columns)
        self._set_rejected({})
        self.endResetModel()

    def _fallback(self, row, col):
        if self.fallback is None:
            return None
        return self.fallback(row, col)

    def _units_changed(self):
        self._set_rejected({})
        self.headerDataChanged.emit(Qt.Orientation.Horizontal, 0, len(self.columns) - 1)
        if self._records:
            self.dataChanged.emit(self.index(0, 0), self.index(len(self._records) - 1, len(self.columns) - 1))

    def _rejected_key(self, row, col):
        return f"{'.'.join(map(str, self.path))}[{row}].{self.columns[col].label}"

    def _set_rejected(self, rejected):
        for (r, c) in set(self.rejected) - set(rejected):
            self.document.set_rejected(self._rejected_key(r, c), None)
        for (r, c), (_, message) in rejected.items():
            self.document.set_rejected(self._rejected_key(r, c), message)
        self.rejected = dict(rejected)

    def clear_rejected(self):
        """Forget the rejected values (Escape on the table, or a reset)."""
        cells = list(self.rejected)
        self._set_rejected({})
        for r, c in cells:
            if r < len(self._records):
                self.dataChanged.emit(self.index(r, c), self.index(r, c))
        self.problems.emit([])

    # -- Qt model API -----------------------------------------------------------------------
    def rowCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self._records)

    def columnCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self.columns)

    def headerData(self, section, orientation, role=Qt.ItemDataRole.DisplayRole):
        if role == Qt.ItemDataRole.DisplayRole:
            if orientation == Qt.Orientation.Horizontal:
                return self.columns[section].header_for(self.document.units)
            return str(section + 1)
        if role == Qt.ItemDataRole.ToolTipRole and orientation == Qt.Orientation.Horizontal:
            return self.columns[section].tooltip or None
        return None

    def _shown(self, col: Column, value) -> str:
        if value is None:
            return ""
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return fmt(self.document.units.show(col.kind, value))
        return str(value)

    def data(self, index, role=Qt.ItemDataRole.DisplayRole):
        if not index.isValid():
            return None
        col = self.columns[index.column()]
        rejected = self.rejected.get((index.row(), index.column()))
        if rejected is not None:
            if role in (Qt.ItemDataRole.DisplayRole, Qt.ItemDataRole.EditRole):
                return rejected[0]
            if role == Qt.ItemDataRole.BackgroundRole:
                return QBrush(QColor("#ffd9d9"))
            if role == Qt.ItemDataRole.ForegroundRole:
                return QBrush(QColor("#b71c1c"))
            if role == Qt.ItemDataRole.ToolTipRole:
                return rejected[1]
        value = col.get(self._records[index.row()])
        inherited = None
        if value is None:
            inherited = self._fallback(index.row(), col)
            if inherited is not None:
                value = inherited[0]
        if role in (Qt.ItemDataRole.DisplayRole, Qt.ItemDataRole.EditRole):
            return self._shown(col, value)
        if role == Qt.ItemDataRole.TextAlignmentRole:
            if isinstance(value, (int, float)):
                return int(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
        if inherited is not None:
            if role == Qt.ItemDataRole.ForegroundRole:
                return QBrush(QColor("#6d6d6d"))  # grey: not the isolator's own value
            if role == Qt.ItemDataRole.ToolTipRole:
                return inherited[1]
        return None

    def flags(self, index):
        if not index.isValid():
            return Qt.ItemFlag.NoItemFlags
        return Qt.ItemFlag.ItemIsEnabled | Qt.ItemFlag.ItemIsSelectable | Qt.ItemFlag.ItemIsEditable

    def row_name(self, row) -> str:
        rec = self._records[row] if 0 <= row < len(self._records) else None
        if isinstance(rec, dict) and rec.get("name"):
            return str(rec["name"])
        return f"row {row + 1}"

    def _check_cell(self, row, col: Column, text):
        """(value in file units or text, problem or None) of a typed cell."""
        if not col.numeric:
            return str(text).strip(), None
        units = self.document.units
        unit = units.symbol(col.kind) if col.kind else col.unit
        label = f"{self.row_name(row)} {col.label}"
        value = parse_number(text)
        if value is None:
            shown = str(text).strip()
            return shown, (f"{label}: {shown!r} is not a number" if shown else f"{label}: a number is needed")
        problem = col.check.problem(value, label, unit)
        return units.store(col.kind, value), problem

    def setData(self, index, value, role=Qt.ItemDataRole.EditRole):
        if role != Qt.ItemDataRole.EditRole or not index.isValid():
            return False
        row, c = index.row(), index.column()
        col = self.columns[c]
        text = str(value).strip() if not isinstance(value, (int, float)) else fmt(value)
        shown = col.get(self._records[row])
        inherited = self._fallback(row, col) if shown is None else None
        if (row, c) not in self.rejected and text == self._shown(col, inherited[0] if inherited else shown):
            return True  # unchanged (a value shown in other units would come back rounded)
        parsed, problem = self._check_cell(row, col, text)
        problems = [problem] if problem else []
        if not problems:
            records = self.records()
            if col.vector_key and col.vector_key not in records[row] and self.fallback is not None:
                # the other components of a vector the record leaves to its type
                records[row][col.vector_key] = self.fallback_vector(row, col.vector_key)
            records[row] = col.set(records[row], parsed)
            name = self.row_name(row)
            problems = [plain_problem(p, self.document.model) for p in
                        self.document.edit(self.path, records, f"{self.edit_text}: {name} {col.label}")]
        rejected = dict(self.rejected)
        if problems:
            rejected[(row, c)] = (text, "; ".join(problems))
        else:
            rejected.pop((row, c), None)
        self._set_rejected(rejected)
        self.dataChanged.emit(index, index)
        self.problems.emit([m for _, m in self.rejected.values()])
        return not problems

    def fallback_vector(self, row, key) -> list:
        """The whole vector ``key`` the fallback shows for a row (every column of that key)."""
        cols = [c for c in self.columns if c.vector_key == key]
        return [float(self._fallback(row, c)[0]) for c in cols]

    # -- whole-list edits -------------------------------------------------------------------
    def set_records(self, records, text) -> list[str]:
        problems = [plain_problem(p, self.document.model) for p in self.document.edit(self.path, records, text)]
        self.problems.emit(problems)
        return problems


class ChoiceDelegate(QStyledItemDelegate):
    """A combo-box editor for columns with fixed choices."""

    def __init__(self, columns=None, parent=None):
        super().__init__(parent)

    def createEditor(self, parent, option, index):
        col = index.model().columns[index.column()]
        choices = col.choices_of() if col.choices_of is not None else col.choices
        if not choices:
            return super().createEditor(parent, option, index)
        combo = QComboBox(parent)
        combo.addItems(list(choices))
        return combo

    def setEditorData(self, editor, index):
        if isinstance(editor, QComboBox):
            editor.setCurrentText(str(index.data(Qt.ItemDataRole.EditRole)))
        else:
            super().setEditorData(editor, index)

    def setModelData(self, editor, model, index):
        if isinstance(editor, QComboBox):
            model.setData(index, editor.currentText(), Qt.ItemDataRole.EditRole)
        else:
            super().setModelData(editor, model, index)


class RecordTable(QWidget):
    """A :class:`RecordTableModel` in a ``QTableView`` with row buttons and an error line.

    ``new_record(records)`` returns the record that *Add* appends (after the selected
    row); ``rename(record, records)`` makes a duplicate's name unique.
    """

    def __init__(self, document, path, columns, *, new_record, title="", edit_text="Edit",
                 min_rows=0, rename=None, compact=False, stretch_last=False, model_class=None, parent=None):
        super().__init__(parent)
        self.document = document
        self.new_record = new_record
        self.rename = rename
        self.min_rows = min_rows
        self.model = (model_class or RecordTableModel)(document, path, columns, edit_text, self)
        self.view = self._build_view(stretch_last)
        self.error = ErrorLabel()
        self.note = NoteLabel()
        self.model.problems.connect(self.error.show_problems)
        document.results_ready.connect(self._show_warnings)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        self.title = title
        self.title_label = None
        if title:
            self.title_label = QLabel()
            lay.addWidget(self.title_label)
            document.units_changed.connect(self._show_title)
            self._show_title()
        self.buttons = self._build_buttons(compact)
        lay.addWidget(self.view, 1)
        lay.addLayout(self.buttons)
        lay.addWidget(self.error)
        lay.addWidget(self.note)
        for text, key, slot in (("Delete row", QKeySequence.StandardKey.Delete, self.delete_row),
                                ("Forget rejected values", QKeySequence(Qt.Key.Key_Escape), self.model.clear_rejected)):
            action = QAction(text, self.view)
            action.setShortcut(key)
            action.setShortcutContext(Qt.ShortcutContext.WidgetShortcut)
            action.triggered.connect(slot)
            self.view.addAction(action)

    def _build_view(self, stretch_last: bool) -> QTableView:
        view = QTableView()
        view.setModel(self.model)
        view.setItemDelegate(ChoiceDelegate(parent=view))
        view.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        view.setSelectionMode(QAbstractItemView.SelectionMode.SingleSelection)
        view.setEditTriggers(
            QAbstractItemView.EditTrigger.DoubleClicked | QAbstractItemView.EditTrigger.EditKeyPressed
            | QAbstractItemView.EditTrigger.AnyKeyPressed | QAbstractItemView.EditTrigger.SelectedClicked
        )
        view.setAlternatingRowColors(True)
        header = view.horizontalHeader()
        header.setMinimumSectionSize(44)
        view.verticalHeader().setDefaultSectionSize(24)
        if stretch_last:
            header.setSectionResizeMode(QHeaderView.ResizeMode.Interactive)
            header.setStretchLastSection(True)
            for i, col in enumerate(self.model.columns):
                view.setColumnWidth(i, col.width or max(56, 7 * len(col.header_for(self.document.units)) + 12))
        else:
            # every column in view (no horizontal scrolling to reach the last one)
            header.setSectionResizeMode(QHeaderView.ResizeMode.Stretch)
        return view

    def _build_buttons(self, compact: bool) -> QHBoxLayout:
        buttons = QHBoxLayout()
        labels = ("Add", "Copy", "Delete", "↑", "↓") if compact else ("Add", "Duplicate", "Delete", "Move up",
                                                                     "Move down")
        self.add_button, self.dup_button, self.del_button, self.up_button, self.down_button = (
            QPushButton(text) for text in labels)
        for b, fn, tip in (
            (self.add_button, self.add_row, "Add a row after the selected one"),
            (self.dup_button, self.duplicate_row, "Copy the selected row"),
            (self.del_button, self.delete_row, "Delete the selected row"),
            (self.up_button, lambda: self.move_row(-1), "Move the selected row up"),
            (self.down_button, lambda: self.move_row(+1), "Move the selected row down"),
        ):
            b.clicked.connect(fn)
            b.setToolTip(tip)
            if compact:
                b.setMinimumWidth(36)
                b.setMaximumWidth(64)
            buttons.addWidget(b)
        buttons.addStretch(1)
        return buttons

    def _show_title(self):
        """``title`` may hold ``{length}``, ``{stiffness}``... : the display units' symbols."""
        units = self.document.units
        self.title_label.setText("<b>" + self.title.format(**{k: units.symbol(k) for k in
                                                             ("length", "stiffness", "force", "mass")}) + "</b>")

    def _show_warnings(self):
        res = self.document.results
        key = ".".join(map(str, self.model.path))
        self.note.show_problems([w.text for w in (res.warnings if res is not None else [])
                                 if w.path == key or w.path.startswith(key + "[")])

    def current_row(self) -> int:
        idx = self.view.currentIndex()
        return idx.row() if idx.isValid() else -1

    def select_row(self, row: int):
        if 0 <= row < self.model.rowCount():
            self.view.selectRow(row)
            self.view.setCurrentIndex(self.model.index(row, 0))

    def _apply(self, records, text, select):
        if not self.model.set_records(records, text):
            self.select_row(select)

    def add_row(self):
        records = self.model.records()
        row = self.current_row()
        at = row + 1 if row >= 0 else len(records)
        records.insert(at, self.new_record(records))
        self._apply(records, "Add row", at)

    def duplicate_row(self):
        records = self.model.records()
        row = self.current_row()
        if row < 0:
            if not records:
                return
            row = len(records) - 1
        dup = copy.deepcopy(records[row])
        if self.rename is not None:
            dup = self.rename(dup, records)
        records.insert(row + 1, dup)
        self._apply(records, "Duplicate row", row + 1)

    def delete_row(self):
        records = self.model.records()
        row = self.current_row()
        if row < 0 or row >= len(records):
            return
        if len(records) <= self.min_rows:
            self.error.show_problems([f"at least {self.min_rows} row(s) needed; add one before deleting this"])
            return
        del records[row]
        self._apply(records, "Delete row", min(row, len(records) - 1))

    def move_row(self, step):
        records = self.model.records()
        row = self.current_row()
        new = row + step
        if row < 0 or not 0 <= new < len(records):
            return
        records[row], records[new] = records[new], records[row]
        self._apply(records, "Move row", new)


def rename_record(rec, records, key="name"):
    """A duplicate's unique name (``I1`` -> ``I5``)."""
    rec = dict(rec)
    rec[key] = unique_name(rec.get(key, "R1"), [r.get(key) for r in records])
    return rec
