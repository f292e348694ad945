"""Building blocks shared by the panels.

- :class:`ErrorLabel` — red text shown next to the field it belongs to; :class:`NoteLabel`
  — an amber note (implausible values, results that belong to another design);
- :class:`NumberField`, :class:`VectorField`, :class:`TextField`, :class:`ChoiceField`,
  :class:`IntField`, :class:`RangeField`, :class:`BoolField` — form fields bound to one
  key path of the project, with their unit (in the chosen display units); a rejected
  value stays in the field, in red with the reason in the window's words, until it is
  corrected (the document lists it: :attr:`ProjectDocument.rejected`);
- :class:`CopyTable` — read-only table whose contents copy to the clipboard as TSV; it
  renders the shared report tables (:meth:`CopyTable.show_table`).
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QAction, QGuiApplication, QKeySequence
from PySide6.QtWidgets import (
    QAbstractItemView,
    QCheckBox,
    QComboBox,
    QFormLayout,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QLineEdit,
    QMenu,
    QSizePolicy,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from ..report._text import pretty
from .document import DELETE, ProjectDocument, get_in
from .formatting import fmt, fmt_num
from .messages import ANY, Check, key_label, parse_number, plain_problem
from .plots import AXIS_COLORS, LogAxis, PlotView

__all__ = [
    "fmt", "fmt_num", "ErrorLabel", "NoteLabel", "BoundField", "NumberField", "IntField", "TextField", "ChoiceField",
    "VectorField", "BoolField", "RangeField", "CopyTable", "PlotView", "LogAxis", "AXIS_COLORS", "problems_for",
    "form", "table_cell_text",
]

#: the colour of a limit's state wherever a table shows it
_STATE_COLORS = {"PASS": "#2e7d32", "met": "#2e7d32", "ok": "#2e7d32", "FAIL": "#c62828", "VIOLATED": "#c62828",
                 "active": "#ef6c00"}
ERROR_STYLE = "QLineEdit { border: 1px solid #c62828; background: #fff3f3; }"
WARN_STYLE = "QLineEdit { border: 1px solid #ef6c00; background: #fff8ec; }"


def problems_for(problems, path) -> list[str]:
    """The problems that concern ``path`` (or all of them when none does)."""
    key = ".".join(str(p) for p in path)
    mine = []
    for p in problems:
        where = p.split(":", 1)[0]
        where_norm = where.replace("[", ".").replace("]", "")
        if where_norm == key or where_norm.startswith(key + ".") or key.startswith(where_norm + "."):
            mine.append(p)
    return mine or list(problems)


def path_key(path) -> str:
    """``("isolators", 0, "position_mm")`` -> ``"isolators[0].position_mm"`` (the schema's spelling)."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else ("." if out else "") + str(p)
    return out


def form(parent=None) -> QFormLayout:
    lay = QFormLayout(parent)
    lay.setFieldGrowthPolicy(QFormLayout.FieldGrowthPolicy.AllNonFixedFieldsGrow)
    lay.setLabelAlignment(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
    lay.setRowWrapPolicy(QFormLayout.RowWrapPolicy.DontWrapRows)
    return lay


class ErrorLabel(QLabel):
    """Red, word-wrapped text; hidden while empty."""

    color = "#c62828"

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setStyleSheet(f"color: {self.color};")
        self.setWordWrap(True)
        self.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Minimum)
        self.hide()

    def show_problems(self, problems) -> None:
        if problems:
            self.setText("\n".join(problems))
            self.show()
        else:
            self.clear()
            self.hide()


class NoteLabel(ErrorLabel):
    """An amber note: not an error, but something to look at (hidden while empty)."""

    color = "#a15c00"


class BoundField(QWidget):
    """A form field bound to one key of the project (``path`` in file keys).

    Parameters
    ----------
    unit : str — the file's unit, shown after the field (ignored when ``kind`` is given)
    kind : str, optional — ``"length"``, ``"stiffness"``, ``"force"``, ``"mass"`` or
        ``"inertia"``: the value is shown and typed in the document's display units
    label : str — the field's name in messages (default: from the key path)
    check : Check — bounds tested as the value is typed (messages name the field)

    Subclasses provide the editor(s), :meth:`text_value` (the value to store in file
    units, or :data:`DELETE`) and :meth:`show_value`.
    """

    committed = Signal()

    def __init__(self, document: ProjectDocument, path, unit: str = "", *, tooltip: str = "",
                 text: str | None = None, default=None, label: str = "", kind: str | None = None,
                 check: Check = ANY, parent=None):
        super().__init__(parent)
        self.default = default
        self.document = document
        self.path = tuple(path)
        self.key = path_key(self.path)
        self.kind = kind
        self.file_unit = unit
        self.label = label or key_label(self.path, document.model)
        self.check = check
        self.edit_text = text
        self._problems: list[str] = []
        self._rejected_against = None
        self.error = ErrorLabel()
        self.note = NoteLabel()
        outer = QVBoxLayout(self)
        outer.setContentsMargins(0, 0, 0, 0)
        outer.setSpacing(2)
        self.row = QHBoxLayout()
        self.row.setContentsMargins(0, 0, 0, 0)
        outer.addLayout(self.row)
        outer.addWidget(self.error)
        outer.addWidget(self.note)
        self.build()
        self.unit_label = None
        if unit or kind:
            self.unit_label = QLabel(self.unit)
            self.unit_label.setMinimumWidth(40)
            self.row.addWidget(self.unit_label)
        if tooltip:
            self.setToolTip(tooltip)
        revert = QAction("Revert", self)
        revert.setShortcut(QKeySequence(Qt.Key.Key_Escape))
        revert.setShortcutContext(Qt.ShortcutContext.WidgetWithChildrenShortcut)
        revert.triggered.connect(self.refresh_now)
        self.addAction(revert)
        document.project_changed.connect(self.refresh)
        document.units_changed.connect(self._units_changed)
        document.results_ready.connect(self._show_warnings)
        self.refresh()

    @property
    def unit(self) -> str:
        """The unit the field shows (display units for a ``kind``; ``mm-rms`` keeps its ``-rms``)."""
        if not self.kind:
            return self.file_unit
        suffix = self.file_unit.partition("-")[2] if "-" in self.file_unit else ""
        return self.document.units.symbol(self.kind) + (f"-{suffix}" if suffix else "")

    def to_display(self, value):
        return self.document.units.show(self.kind, value) if self.kind else value

    def to_file(self, value):
        return self.document.units.store(self.kind, value) if self.kind else value

    # subclass API
    def build(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def text_value(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def show_value(self, value):  # pragma: no cover - abstract
        raise NotImplementedError

    def current(self):
        """The project's value at :attr:`path` (the schema default when the key is absent)."""
        return get_in(self.document.snapshot(), self.path, self.default)

    def refresh(self):
        value = self.current()
        if self._problems and value == self._rejected_against:
            return  # another edit: the rejected text stays until it is corrected
        self.show_value(value)
        self.set_problems([])

    def _units_changed(self):
        if self.unit_label is not None:
            self.unit_label.setText(self.unit)
        self._problems = []
        self.refresh()

    def _show_warnings(self):
        res = self.document.results
        notes = [w.text for w in (res.warnings if res is not None else []) if w.path == self.key]
        self.note.show_problems(notes)
        if not self._problems:
            for w in self.editors():
                w.setStyleSheet(WARN_STYLE if notes else "")

    def set_problems(self, problems):
        self._problems = list(problems)
        self.error.show_problems(problems)
        for w in self.editors():
            w.setStyleSheet(ERROR_STYLE if problems else "")
        self.document.set_rejected(self.key, "; ".join(problems) if problems else None)

    def editors(self):
        return []

    @property
    def problems(self) -> list[str]:
        """The problems shown under the field (empty when the value was accepted)."""
        return list(self._problems)

    def parse(self, text: str, label: str | None = None, check: Check | None = None):
        """A typed number in file units; raises ValueError with the window's message."""
        label = label or self.label
        value = parse_number(text)
        if value is None:
            raise ValueError(f"{label}: {text.strip()!r} is not a number" if text.strip()
                             else f"{label}: a number is needed")
        problem = (check or self.check).problem(value, label, self.unit)
        if problem:
            raise ValueError(problem)
        return self.to_file(value)

    def reject(self, problems):
        self._rejected_against = self.current()
        self.set_problems(problems)

    def commit(self):
        if not self.changed():
            if self._problems:  # the text was put back to the project's value
                self.refresh_now()
            return
        try:
            value = self.text_value()
        except ValueError as exc:
            self.reject([str(exc)])
            return
        if value == self.current() or (value is DELETE and self.current() is None):
            self.set_problems([])
            return
        problems = self.document.edit(self.path, value, self.edit_text or f"Edit {self.label}")
        if problems:
            model = self.document.model
            self.reject([plain_problem(p, model) for p in problems_for(problems, self.path)])
        else:
            self.set_problems([])
            self.committed.emit()

    def refresh_now(self):
        self._problems = []
        self.refresh()

    def changed(self) -> bool:
        """True when the editors hold something else than what the field showed."""
        return True


class _LineField(BoundField):
    """Fields of line edits: a commit with the shown text unchanged is no edit (a
    value shown in other units would otherwise come back rounded)."""

    def _set_text(self, line: QLineEdit, text: str):
        line.setText(text)
        line.setProperty("shown", text)

    def changed(self) -> bool:
        return any(ln.text() != (ln.property("shown") or "") for ln in self.editors()) or bool(self._problems)


class NumberField(_LineField):
    """One number; ``optional=True`` lets an empty field mean "not set"."""

    def __init__(self, document, path, unit="", *, optional=False, placeholder="", **kw):
        self.optional = optional
        self.placeholder = placeholder or ("not set" if optional else "")
        super().__init__(document, path, unit, **kw)

    def build(self):
        self.line = QLineEdit()
        self.line.setPlaceholderText(self.placeholder)
        self.line.setMinimumWidth(80)
        self.line.editingFinished.connect(self.commit)
        self.row.addWidget(self.line, 1)

    def editors(self):
        return [self.line]

    def text_value(self):
        text = self.line.text().strip()
        if not text:
            if self.optional:
                return DELETE
            raise ValueError(f"{self.label}: a number is needed (the field is empty)")
        return self.parse(text)

    def show_value(self, value):
        shown = fmt(self.to_display(value)) if isinstance(value, (int, float)) and not isinstance(value, bool) else ""
        self._set_text(self.line, shown)


class IntField(NumberField):
    def text_value(self):
        text = self.line.text().strip()
        if not text:
            if self.optional:
                return DELETE
            raise ValueError(f"{self.label}: a whole number is needed (the field is empty)")
        value = parse_number(text)
        if value is None or not float(value).is_integer():
            raise ValueError(f"{self.label} must be a whole number, got {text!r}")
        problem = self.check.problem(value, self.label, self.unit)
        if problem:
            raise ValueError(problem)
        return int(value)

    def show_value(self, value):
        self._set_text(self.line, "" if value is None else str(int(value)))


class TextField(_LineField):
    def build(self):
        self.line = QLineEdit()
        self.line.editingFinished.connect(self.commit)
        self.row.addWidget(self.line, 1)

    def editors(self):
        return [self.line]

    def text_value(self):
        return self.line.text().strip()

    def show_value(self, value):
        self._set_text(self.line, "" if value is None else str(value))


class ChoiceField(BoundField):
    """A combo box of (value, label) pairs."""

    def __init__(self, document, path, choices, unit="", **kw):
        self.choices = list(choices)
        super().__init__(document, path, unit, **kw)

    def build(self):
        self.combo = QComboBox()
        for value, label in self.choices:
            self.combo.addItem(label, value)
        self.combo.activated.connect(lambda *_: self.commit())
        self.row.addWidget(self.combo, 1)

    def editors(self):
        return []

    def text_value(self):
        return self.combo.currentData()

    def show_value(self, value):
        for i in range(self.combo.count()):
            if self.combo.itemData(i) == value:
                self.combo.setCurrentIndex(i)
                return
        self.combo.setCurrentIndex(0)

    def current(self):
        value = super().current()
        if value is None and self.choices:
            return self.choices[0][0]
        return value


class BoolField(BoundField):
    """A check box."""

    def __init__(self, document, path, label, **kw):
        self.box_label = label
        super().__init__(document, path, "", **kw)

    def build(self):
        self.box = QCheckBox(self.box_label)
        self.box.toggled.connect(lambda *_: self.commit())
        self.row.addWidget(self.box)
        self.row.addStretch(1)

    def text_value(self):
        return self.box.isChecked()

    def show_value(self, value):
        self.box.blockSignals(True)
        self.box.setChecked(bool(value))
        self.box.blockSignals(False)


class RangeField(_LineField):
    """A number, or with "optimise" checked a range ``[min, max]`` (``absent``: not set at all).

    ``modes`` lists the offered choices from ("absent", "fixed", "range") with labels.
    """

    def __init__(self, document, path, unit="", *, modes=(("fixed", "fixed"), ("range", "range [min, max]")), **kw):
        self.modes = list(modes)
        super().__init__(document, path, unit, **kw)

    def build(self):
        self.mode = QComboBox()
        self.mode.setSizeAdjustPolicy(QComboBox.SizeAdjustPolicy.AdjustToContents)
        for key, label in self.modes:
            self.mode.addItem(label, key)
        self.mode.activated.connect(self._mode_picked)
        self.row.addWidget(self.mode)
        self.low = QLineEdit()
        self.high = QLineEdit()
        self.low.setMinimumWidth(56)
        self.high.setMinimumWidth(56)
        self.dash = QLabel("to")
        for w in (self.low, self.dash, self.high):
            self.row.addWidget(w, 1 if isinstance(w, QLineEdit) else 0)
        self.low.editingFinished.connect(self.commit)
        self.high.editingFinished.connect(self.commit)

    def editors(self):
        return [self.low, self.high]

    def changed(self) -> bool:
        return super().changed() or self.mode.currentData() != self._shown_mode

    def _mode_picked(self, *_):
        mode = self.mode.currentData()
        if mode == "range" and not self.high.text().strip():
            self.high.setText(self.low.text())
        self._show_mode(mode)
        self.commit()

    def _show_mode(self, mode):
        self.low.setVisible(mode != "absent")
        self.high.setVisible(mode == "range")
        self.dash.setVisible(mode == "range")

    def text_value(self):
        mode = self.mode.currentData()
        if mode == "absent":
            return DELETE
        if mode == "fixed":
            return self.parse(self.low.text())
        return [self.parse(self.low.text(), f"{self.label} (min)"), self.parse(self.high.text(), f"{self.label} (max)")]

    def show_value(self, value):
        if value is None:
            mode = "absent" if any(k == "absent" for k, _ in self.modes) else self.modes[0][0]
            self._set_text(self.low, "")
            self._set_text(self.high, "")
        elif isinstance(value, (list, tuple)):
            mode = "range"
            self._set_text(self.low, fmt(self.to_display(value[0])))
            self._set_text(self.high, fmt(self.to_display(value[1])))
        else:
            mode = "fixed"
            self._set_text(self.low, fmt(self.to_display(value)))
            self._set_text(self.high, "")
        idx = self.mode.findData(mode)
        self.mode.setCurrentIndex(max(idx, 0))
        self._shown_mode = self.mode.currentData()
        self._show_mode(self._shown_mode)


class VectorField(_LineField):
    """Three numbers (x, y, z or p, q, r) in three boxes; ``optional``: all empty = not set."""

    def __init__(self, document, path, unit="", *, labels=("x", "y", "z"), optional=False, **kw):
        self.labels = labels
        self.optional = optional
        super().__init__(document, path, unit, **kw)

    def build(self):
        self.lines = []
        for lab in self.labels:
            tag = QLabel(lab)
            tag.setStyleSheet("color: #555;")
            self.row.addWidget(tag)
            line = QLineEdit()
            line.setMinimumWidth(60)
            line.setPlaceholderText("not set" if self.optional else "")
            line.editingFinished.connect(self.commit)
            self.lines.append(line)
            self.row.addWidget(line, 1)

    def editors(self):
        return self.lines

    def text_value(self):
        texts = [ln.text().strip() for ln in self.lines]
        if self.optional and not any(texts):
            return DELETE
        return [self.parse(t, f"{self.label} {lab}") for t, lab in zip(texts, self.labels)]

    def show_value(self, value):
        for i, line in enumerate(self.lines):
            ok = isinstance(value, (list, tuple)) and len(value) > i
            self._set_text(line, fmt(self.to_display(value[i])) if ok else "")


def _is_margin(column) -> bool:
    return column.fmt == "margin" or column.name.startswith("margin")


def _looks_numeric(text: str) -> bool:
    t = text.strip().replace("−", "-").removesuffix(" %").removesuffix("× limit")
    if t in ("", "—"):
        return True
    try:
        float(t)
    except ValueError:
        return False
    return True


def table_cell_text(value, column, factor=1.0) -> str:
    """A report-table cell as text (:meth:`Column.text`: the column's format, noise as 0), in display units."""
    if column.fmt == "s" or not isinstance(value, (int, float)) or isinstance(value, bool):
        text = "" if value is None else str(value)
        return pretty(text) if column.name == "unit" else text
    if column.fmt == "d" and isinstance(value, int):
        return str(value)
    return column.text(value * factor)


class CopyTable(QTableWidget):
    """Read-only results table; Ctrl+C (or the context menu) copies it as tab-separated text."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.setSelectionMode(QAbstractItemView.SelectionMode.ExtendedSelection)
        self.setAlternatingRowColors(True)
        self.verticalHeader().setVisible(False)
        self.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.Interactive)
        self.horizontalHeader().setStretchLastSection(False)
        self.setTextElideMode(Qt.TextElideMode.ElideRight)
        self._natural: list[int] = []
        self._text_cols: set[int] = set()
        self._headers: list[str] = []
        self.setContextMenuPolicy(Qt.ContextMenuPolicy.CustomContextMenu)
        self.customContextMenuRequested.connect(self._menu)
        copy_action = QAction("Copy", self)
        copy_action.setShortcut(QKeySequence.StandardKey.Copy)
        copy_action.setShortcutContext(Qt.ShortcutContext.WidgetShortcut)
        copy_action.triggered.connect(self.copy_to_clipboard)
        self.addAction(copy_action)

    def fill(self, headers, rows, *, colors=None) -> None:
        """Headers and rows of cell texts; ``colors`` maps (row, column) to a QColor name.

        Columns take the width of their contents; when the table is wider than its view,
        the text columns (names, "where") are narrowed and elided with their full text as
        tool tip — numbers are never cut, and the last column (the status) stays in view.
        """
        headers = [str(h) for h in headers]
        same_shape = (headers == self._headers and len(rows) == self.rowCount()
                      and all(len(row) == len(headers) for row in rows))
        self.setUpdatesEnabled(False)
        if not same_shape:
            self.clear()
            self.setColumnCount(len(headers))
            self.setRowCount(len(rows))
            self.setHorizontalHeaderLabels(headers)
            self._headers = headers
        text_cols = set()
        grew = not same_shape
        metrics = self.fontMetrics()
        for r, row in enumerate(rows):
            for c, cell in enumerate(row):
                text = str(cell)
                numeric = _looks_numeric(text)
                if not numeric and text:
                    text_cols.add(c)
                item = self.item(r, c) if same_shape else None
                if item is None:
                    item = QTableWidgetItem(text)
                    if c > 0:
                        item.setTextAlignment(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
                    self.setItem(r, c, item)
                elif item.text() != text:
                    item.setText(text)  # an edit changes numbers, rarely the shape: update in place
                    if not grew and metrics.horizontalAdvance(text) + 8 > self._natural[c]:
                        grew = True
                item.setToolTip(text if not numeric and text else "")
                color = colors.get((r, c)) if colors else None
                if same_shape or color:
                    item.setForeground(pg.mkColor(color) if color else self.palette().text())
        if grew:
            self.resizeColumnsToContents()
            self._natural = [self.columnWidth(c) for c in range(self.columnCount())]
        self._text_cols = text_cols
        self._fit_columns()
        self.setUpdatesEnabled(True)

    def show_rows(self, rows: int) -> None:
        """Keep at least ``rows`` rows in view (a short table needs no scroll bar)."""
        header = self.horizontalHeader().sizeHint().height()
        row = self.verticalHeader().defaultSectionSize()
        self.setMinimumHeight(header + rows * row + 2 * self.frameWidth() + 4)

    def _fit_columns(self) -> None:
        natural = getattr(self, "_natural", [])
        if not natural or len(natural) != self.columnCount():
            return
        widths = list(natural)
        excess = sum(widths) - self.viewport().width()
        if excess > 0:
            for c in sorted(self._text_cols, key=lambda c: -widths[c]):
                cut = min(excess, max(widths[c] - 90, 0))
                widths[c] -= cut
                excess -= cut
                if excess <= 0:
                    break
        for c, w in enumerate(widths):
            if self.columnWidth(c) != w:
                self.setColumnWidth(c, w)

    def resizeEvent(self, event):
        super().resizeEvent(event)
        self._fit_columns()

    def show_table(self, table, units=None) -> None:
        """Render a report :class:`~isolab.report.tables.Table` (the CSV and PDF show the same).

        ``units`` (:class:`~isolab.gui.units.DisplayUnits`) converts lengths and forces;
        a ``unit`` column converts the numbers of its row that have no unit of their
        own. Cells beyond a limit are red; margins read as :func:`fmt_margin`; PASS/FAIL
        are coloured.
        """
        from .formatting import fmt_margin

        cols = list(table.columns)
        headers, factors = [], []
        for c in cols:
            unit, f = units.for_unit(c.unit) if units is not None and c.unit else (c.unit, 1.0)
            if _is_margin(c):
                unit = ""  # margins carry their own "%" or "× limit"
            # two header lines, name and [unit], as in the PDF: narrow numeric columns
            headers.append(pretty(f"{c.name}\n[{unit}]" if unit else c.name))
            factors.append(f)
        unit_col = next((i for i, c in enumerate(cols) if c.name == "unit"), None)
        rows, colors = [], {}
        for r, row in enumerate(table.rows):
            row_factor, row_unit = 1.0, None
            if unit_col is not None and units is not None and isinstance(row[unit_col], str):
                row_unit, row_factor = units.for_unit(row[unit_col])
            cells = []
            for c, (value, col, f) in enumerate(zip(row, cols, factors)):
                if c == unit_col and row_unit is not None:
                    cells.append(pretty(row_unit))
                elif _is_margin(col) and isinstance(value, (int, float)):
                    cells.append(fmt_margin(value / 100.0 if col.unit == "%" else value))
                else:
                    factor = row_factor if (not col.unit and col.fmt != "s" and unit_col is not None) else f
                    cells.append(table_cell_text(value, col, factor))
                if cells[-1] in _STATE_COLORS:
                    colors[(r, c)] = _STATE_COLORS[cells[-1]]
            rows.append(cells)
        for cell in table.highlight:
            colors[cell] = "#c62828"
        self.fill(headers, rows, colors=colors)
        self.setToolTip(table.note)

    def cell_text(self, row, column) -> str:
        item = self.item(row, column)
        return item.text() if item is not None else ""

    def headers(self) -> list[str]:
        return [self.horizontalHeaderItem(c).text().replace("\n", " ") for c in range(self.columnCount())]

    def as_tsv(self, selected_only=True) -> str:
        rows = range(self.rowCount())
        cols = range(self.columnCount())
        ranges = self.selectedRanges() if selected_only else []
        if ranges:
            rows = sorted({r for rg in ranges for r in range(rg.topRow(), rg.bottomRow() + 1)})
            cols = sorted({c for rg in ranges for c in range(rg.leftColumn(), rg.rightColumn() + 1)})
        headers = self.headers()
        lines = ["\t".join(headers[c] for c in cols)]
        for r in rows:
            lines.append("\t".join(self.cell_text(r, c) for c in cols))
        return "\n".join(lines) + "\n"

    def copy_to_clipboard(self, selected_only=True) -> str:
        text = self.as_tsv(selected_only)
        QGuiApplication.clipboard().setText(text)
        return text

    def _menu(self, pos):
        menu = QMenu(self)
        menu.addAction("Copy selection", lambda: self.copy_to_clipboard(True))
        menu.addAction("Copy whole table", lambda: self.copy_to_clipboard(False))
        menu.exec(self.viewport().mapToGlobal(pos))
