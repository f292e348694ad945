"""Editable tables of project records (isolators, points, tones, PSD breakpoints, ...).

:class:`RecordTableModel` is a ``QAbstractTableModel`` over one list of the project
(``path``, e.g. ``("isolators",)``). Editing a cell builds the whole new list and
hands it to :meth:`ProjectDocument.edit`; a rejected value leaves the project
unchanged and :attr:`RecordTableModel.problems` reports why (the panel shows it in
red under the table). :class:`RecordTable` adds the add / duplicate / delete /
move buttons.
"""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass
from typing import Callable

from PySide6.QtCore import QAbstractTableModel, QModelIndex, Qt, Signal
from PySide6.QtGui import QAction, QKeySequence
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
from .widgets import ErrorLabel, fmt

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
    """One table column: header (with unit), read and write functions on a record."""

    header: str
    get: Callable
    set: Callable
    choices: tuple = ()
    tooltip: str = ""
    width: int = 0


def key_column(header, key, *, text=False, choices=(), tooltip="", width=0) -> Column:
    def get(rec):
        return rec.get(key) if isinstance(rec, dict) else None

    def put(rec, value):
        rec = dict(rec)
        if text or choices:
            rec[key] = str(value).strip()
        else:
            rec[key] = parse_cell(value)
        return rec

    return Column(header, get, put, tuple(choices), tooltip, width)


def vector_column(header, key, index, *, default=(0.0, 0.0, 0.0), tooltip="", width=0) -> Column:
    def get(rec):
        vec = rec.get(key, default)
        return vec[index] if isinstance(vec, (list, tuple)) and len(vec) > index else None

    def put(rec, value):
        rec = dict(rec)
        vec = list(rec.get(key, default))
        vec[index] = parse_cell(value)
        rec[key] = vec
        return rec

    return Column(header, get, put, (), tooltip, width)


def pair_column(header, index, tooltip="") -> Column:
    """A column of a list of pairs (PSD breakpoints: ``[frequency, level]``)."""

    def get(rec):
        return rec[index]

    def put(rec, value):
        rec = list(rec)
        rec[index] = parse_cell(value)
        return rec

    return Column(header, get, put, (), tooltip)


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
        document.project_changed.connect(self.refresh)

    def _read(self):
        return copy.deepcopy(get_in(self.document.snapshot(), self.path, []) or [])

    def records(self):
        return copy.deepcopy(self._records)

    def refresh(self):
        new = self._read()
        if len(new) == len(self._records):
            self._records = new
            if new:
                self.dataChanged.emit(self.index(0, 0), self.index(len(new) - 1, len(self.columns) - 1))
        else:
            self.beginResetModel()
            self._records = new
            self.endResetModel()

    # -- Qt model API -----------------------------------------------------------------------
    def rowCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self._records)

    def columnCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self.columns)

    def headerData(self, section, orientation, role=Qt.ItemDataRole.DisplayRole):
        if role == Qt.ItemDataRole.DisplayRole:
            if orientation == Qt.Orientation.Horizontal:
                return self.columns[section].header
            return str(section + 1)
        if role == Qt.ItemDataRole.ToolTipRole and orientation == Qt.Orientation.Horizontal:
            return self.columns[section].tooltip or None
        return None

    def data(self, index, role=Qt.ItemDataRole.DisplayRole):
        if not index.isValid():
            return None
        col = self.columns[index.column()]
        value = col.get(self._records[index.row()])
        if role in (Qt.ItemDataRole.DisplayRole, Qt.ItemDataRole.EditRole):
            if value is None:
                return ""
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                return fmt(value)
            return str(value)
        if role == Qt.ItemDataRole.TextAlignmentRole:
            if isinstance(value, (int, float)):
                return int(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
        return None

    def flags(self, index):
        if not index.isValid():
            return Qt.ItemFlag.NoItemFlags
        return Qt.ItemFlag.ItemIsEnabled | Qt.ItemFlag.ItemIsSelectable | Qt.ItemFlag.ItemIsEditable

    def setData(self, index, value, role=Qt.ItemDataRole.EditRole):
        if role != Qt.ItemDataRole.EditRole or not index.isValid():
            return False
        records = self.records()
        row = index.row()
        col = self.columns[index.column()]
        records[row] = col.set(records[row], value)
        name = records[row].get("name", row + 1) if isinstance(records[row], dict) else row + 1
        problems = self.document.edit(self.path, records, f"{self.edit_text}: {name} {col.header}")
        self.problems.emit(problems)
        return not problems

    # -- whole-list edits -------------------------------------------------------------------
    def set_records(self, records, text) -> list[str]:
        problems = self.document.edit(self.path, records, text)
        self.problems.emit(problems)
        return problems


class ChoiceDelegate(QStyledItemDelegate):
    """A combo-box editor for columns with fixed choices."""

    def __init__(self, columns, parent=None):
        super().__init__(parent)
        self.columns = columns

    def createEditor(self, parent, option, index):
        choices = self.columns[index.column()].choices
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
                 min_rows=0, rename=None, compact=False, stretch_last=False, parent=None):
        super().__init__(parent)
        self.document = document
        self.new_record = new_record
        self.rename = rename
        self.min_rows = min_rows
        self.model = RecordTableModel(document, path, columns, edit_text, self)
        self.view = QTableView()
        self.view.setModel(self.model)
        self.view.setItemDelegate(ChoiceDelegate(self.model.columns, self.view))
        self.view.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.view.setSelectionMode(QAbstractItemView.SelectionMode.SingleSelection)
        self.view.setEditTriggers(
            QAbstractItemView.EditTrigger.DoubleClicked | QAbstractItemView.EditTrigger.EditKeyPressed
            | QAbstractItemView.EditTrigger.AnyKeyPressed | QAbstractItemView.EditTrigger.SelectedClicked
        )
        self.view.setAlternatingRowColors(True)
        header = self.view.horizontalHeader()
        header.setSectionResizeMode(QHeaderView.ResizeMode.Interactive)
        header.setStretchLastSection(stretch_last)
        self.view.verticalHeader().setDefaultSectionSize(24)
        for i, col in enumerate(self.model.columns):
            self.view.setColumnWidth(i, col.width or max(56, 7 * len(col.header) + 12))
        self.error = ErrorLabel()
        self.model.problems.connect(self.error.show_problems)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        if title:
            lab = QLabel(f"<b>{title}</b>")
            lay.addWidget(lab)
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
        self.buttons = buttons
        lay.addWidget(self.view, 1)
        lay.addLayout(buttons)
        lay.addWidget(self.error)
        delete = QAction("Delete row", self.view)
        delete.setShortcut(QKeySequence.StandardKey.Delete)
        delete.setShortcutContext(Qt.ShortcutContext.WidgetShortcut)
        delete.triggered.connect(self.delete_row)
        self.view.addAction(delete)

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
