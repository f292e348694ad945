"""Building blocks shared by the panels.

- :class:`ErrorLabel` — red text shown next to the field it belongs to;
- :class:`NumberField`, :class:`VectorField`, :class:`TextField`, :class:`ChoiceField`,
  :class:`IntField` — form fields bound to one key path of the project, with their
  unit; a rejected value leaves the project unchanged and shows the problem;
- :class:`CopyTable` — read-only table whose contents copy to the clipboard as TSV;
- :class:`PlotView` — a pyqtgraph plot with a crosshair readout and CSV/PNG export.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QAction, QGuiApplication, QKeySequence
from PySide6.QtWidgets import (
    QAbstractItemView,
    QCheckBox,
    QComboBox,
    QFileDialog,
    QFormLayout,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QLineEdit,
    QMenu,
    QPushButton,
    QSizePolicy,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from .document import DELETE, ProjectDocument, get_in

__all__ = [
    "fmt", "fmt_num", "ErrorLabel", "BoundField", "NumberField", "IntField", "TextField", "ChoiceField",
    "VectorField", "BoolField", "RangeField", "CopyTable", "PlotView", "LogAxis", "AXIS_COLORS", "problems_for",
    "form",
]

#: x, y, z in every plot and the layout view
AXIS_COLORS = ("#d62728", "#2ca02c", "#1f77b4")
CURVE_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")
ERROR_STYLE = "QLineEdit { border: 1px solid #c62828; background: #fff3f3; }"


def fmt(value) -> str:
    """A number as the user typed it: up to 10 significant digits, no trailing zeros."""
    if value is None:
        return ""
    v = float(value)
    if v == 0:
        return "0"
    return f"{v:.10g}"


def fmt_num(value, spec=".5g") -> str:
    """A result for a table: ``spec`` digits, no ``-0``, ``—`` for not-a-number."""
    v = float(value)
    if not math.isfinite(v):
        return "—"
    text = format(v, spec)
    return text[1:] if text.startswith("-") and float(text) == 0 else text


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


def form(parent=None) -> QFormLayout:
    lay = QFormLayout(parent)
    lay.setFieldGrowthPolicy(QFormLayout.FieldGrowthPolicy.AllNonFixedFieldsGrow)
    lay.setLabelAlignment(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
    lay.setRowWrapPolicy(QFormLayout.RowWrapPolicy.DontWrapRows)
    return lay


class ErrorLabel(QLabel):
    """Red, word-wrapped text; hidden while empty."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setStyleSheet("color: #c62828;")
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


class BoundField(QWidget):
    """A form field bound to one key of the project (``path`` in file keys).

    Subclasses provide the editor(s), :meth:`text_value` (the value to store, or
    :data:`DELETE`) and :meth:`show_value`. The field refreshes from the document on
    every change; a rejected edit keeps the typed text and shows the reason in red.
    """

    committed = Signal()

    def __init__(self, document: ProjectDocument, path, unit: str = "", *, tooltip: str = "",
                 text: str | None = None, default=None, parent=None):
        super().__init__(parent)
        self.default = default
        self.document = document
        self.path = tuple(path)
        self.unit = unit
        self.edit_text = text
        self.error = ErrorLabel()
        outer = QVBoxLayout(self)
        outer.setContentsMargins(0, 0, 0, 0)
        outer.setSpacing(2)
        self.row = QHBoxLayout()
        self.row.setContentsMargins(0, 0, 0, 0)
        outer.addLayout(self.row)
        outer.addWidget(self.error)
        self.build()
        if unit:
            self.unit_label = QLabel(unit)
            self.unit_label.setMinimumWidth(48)
            self.row.addWidget(self.unit_label)
        if tooltip:
            self.setToolTip(tooltip)
        document.project_changed.connect(self.refresh)
        self.refresh()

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
        self.show_value(self.current())
        self.set_problems([])

    def set_problems(self, problems):
        self._problems = list(problems)
        self.error.show_problems(problems)
        for w in self.editors():
            w.setStyleSheet(ERROR_STYLE if problems else "")

    def editors(self):
        return []

    @property
    def problems(self) -> list[str]:
        """The problems shown under the field (empty when the value was accepted)."""
        return list(getattr(self, "_problems", []))

    def commit(self):
        try:
            value = self.text_value()
        except ValueError as exc:
            self.set_problems([f"{'.'.join(map(str, self.path))}: {exc}"])
            return
        if value == self.current() or (value is DELETE and self.current() is None):
            self.set_problems([])
            return
        problems = self.document.edit(self.path, value, self.edit_text or f"Edit {self.path[-1]}")
        if problems:
            self.set_problems(problems_for(problems, self.path))
        else:
            self.set_problems([])
            self.committed.emit()


def _parse_number_text(text: str):
    """Text for the schema: a float where possible, else the text (the schema explains)."""
    text = text.strip()
    try:
        return float(text)
    except ValueError:
        return text


class NumberField(BoundField):
    """One number; ``optional=True`` lets an empty field mean "not set"."""

    def __init__(self, document, path, unit="", *, optional=False, placeholder="", **kw):
        self.optional = optional
        self.placeholder = placeholder or ("not set" if optional else "")
        super().__init__(document, path, unit, **kw)

    def build(self):
        self.line = QLineEdit()
        self.line.setPlaceholderText(self.placeholder)
        self.line.setMinimumWidth(90)
        self.line.editingFinished.connect(self.commit)
        self.row.addWidget(self.line, 1)

    def editors(self):
        return [self.line]

    def text_value(self):
        text = self.line.text().strip()
        if not text:
            if self.optional:
                return DELETE
            raise ValueError("expected a number, the field is empty")
        return _parse_number_text(text)

    def show_value(self, value):
        self.line.setText(fmt(value) if isinstance(value, (int, float)) else "")


class IntField(NumberField):
    def text_value(self):
        text = self.line.text().strip()
        if not text:
            if self.optional:
                return DELETE
            raise ValueError("expected a whole number, the field is empty")
        try:
            return int(text)
        except ValueError:
            return text

    def show_value(self, value):
        self.line.setText("" if value is None else str(int(value)))


class TextField(BoundField):
    def build(self):
        self.line = QLineEdit()
        self.line.editingFinished.connect(self.commit)
        self.row.addWidget(self.line, 1)

    def editors(self):
        return [self.line]

    def text_value(self):
        return self.line.text().strip()

    def show_value(self, value):
        self.line.setText("" if value is None else str(value))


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
        self.label = label
        super().__init__(document, path, "", **kw)

    def build(self):
        self.box = QCheckBox(self.label)
        self.box.toggled.connect(lambda *_: self.commit())
        self.row.addWidget(self.box)
        self.row.addStretch(1)

    def text_value(self):
        return self.box.isChecked()

    def show_value(self, value):
        self.box.blockSignals(True)
        self.box.setChecked(bool(value))
        self.box.blockSignals(False)


class RangeField(BoundField):
    """A number, or with "optimise" checked a range ``[min, max]`` (``absent``: not set at all).

    ``modes`` lists the offered choices from ("absent", "fixed", "range") with labels.
    """

    def __init__(self, document, path, unit="", *, modes=(("fixed", "fixed"), ("range", "range [min, max]")), **kw):
        self.modes = list(modes)
        super().__init__(document, path, unit, **kw)

    def build(self):
        self.mode = QComboBox()
        for key, label in self.modes:
            self.mode.addItem(label, key)
        self.mode.activated.connect(self._mode_picked)
        self.row.addWidget(self.mode)
        self.low = QLineEdit()
        self.high = QLineEdit()
        self.low.setMinimumWidth(64)
        self.high.setMinimumWidth(64)
        self.dash = QLabel("to")
        for w in (self.low, self.dash, self.high):
            self.row.addWidget(w, 1 if isinstance(w, QLineEdit) else 0)
        self.low.editingFinished.connect(self.commit)
        self.high.editingFinished.connect(self.commit)

    def editors(self):
        return [self.low, self.high]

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
            return _parse_number_text(self.low.text())
        return [_parse_number_text(self.low.text()), _parse_number_text(self.high.text())]

    def show_value(self, value):
        if value is None:
            mode = "absent" if any(k == "absent" for k, _ in self.modes) else self.modes[0][0]
            self.low.setText("")
            self.high.setText("")
        elif isinstance(value, (list, tuple)):
            mode = "range"
            self.low.setText(fmt(value[0]))
            self.high.setText(fmt(value[1]))
        else:
            mode = "fixed"
            self.low.setText(fmt(value))
            self.high.setText("")
        idx = self.mode.findData(mode)
        self.mode.setCurrentIndex(max(idx, 0))
        self._show_mode(self.mode.currentData())


class VectorField(BoundField):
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
            line.setMinimumWidth(80)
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
        return [_parse_number_text(t) for t in texts]

    def show_value(self, value):
        for i, line in enumerate(self.lines):
            line.setText(fmt(value[i]) if isinstance(value, (list, tuple)) and len(value) > i else "")


class CopyTable(QTableWidget):
    """Read-only results table; Ctrl+C (or the context menu) copies it as tab-separated text."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.setSelectionMode(QAbstractItemView.SelectionMode.ExtendedSelection)
        self.setAlternatingRowColors(True)
        self.verticalHeader().setVisible(False)
        self.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        self.horizontalHeader().setStretchLastSection(False)
        self.setContextMenuPolicy(Qt.ContextMenuPolicy.CustomContextMenu)
        self.customContextMenuRequested.connect(self._menu)
        copy_action = QAction("Copy", self)
        copy_action.setShortcut(QKeySequence.StandardKey.Copy)
        copy_action.setShortcutContext(Qt.ShortcutContext.WidgetShortcut)
        copy_action.triggered.connect(self.copy_to_clipboard)
        self.addAction(copy_action)

    def fill(self, headers, rows, *, colors=None) -> None:
        """Headers and rows of cell texts; ``colors`` maps (row, column) to a QColor name."""
        self.clear()
        self.setColumnCount(len(headers))
        self.setRowCount(len(rows))
        self.setHorizontalHeaderLabels([str(h) for h in headers])
        for r, row in enumerate(rows):
            for c, cell in enumerate(row):
                item = QTableWidgetItem(str(cell))
                if c > 0:
                    item.setTextAlignment(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
                if colors and (r, c) in colors:
                    item.setForeground(pg.mkColor(colors[(r, c)]))
                self.setItem(r, c, item)
        self.resizeColumnsToContents()

    def cell_text(self, row, column) -> str:
        item = self.item(row, column)
        return item.text() if item is not None else ""

    def headers(self) -> list[str]:
        return [self.horizontalHeaderItem(c).text() for c in range(self.columnCount())]

    def as_tsv(self, selected_only=True) -> str:
        rows = range(self.rowCount())
        cols = range(self.columnCount())
        ranges = self.selectedRanges() if selected_only else []
        if ranges:
            rows = sorted({r for rg in ranges for r in range(rg.topRow(), rg.bottomRow() + 1)})
            cols = sorted({c for rg in ranges for c in range(rg.leftColumn(), rg.rightColumn() + 1)})
        lines = ["\t".join(self.horizontalHeaderItem(c).text() for c in cols)]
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


_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def log_label(x: float) -> str:
    """A log-axis tick label: plain numbers from 0.001 to 99999, else 10ⁿ / m·10ⁿ."""
    if 1e-3 <= x < 1e5:
        return f"{x:.6g}"
    exp = int(math.floor(math.log10(x) + 1e-9))
    mant = round(x / 10**exp)
    head = "" if mant == 1 else f"{mant}·"
    return f"{head}10{str(exp).translate(_SUPERSCRIPT)}"


class LogAxis(pg.AxisItem):
    """Readable log ticks: labels at 1, 2, 5 × 10ⁿ (only 10ⁿ over wide ranges)."""

    def logTickStrings(self, values, scale, spacing):
        vals = [10 ** float(v) * scale for v in values]
        if not vals:
            return []
        span = math.log10(max(vals) / min(vals)) if min(vals) > 0 else 0
        keep = (1,) if span > 3.5 else (1, 2, 5)
        out = []
        for x in vals:
            if not (x > 0 and math.isfinite(x)):
                out.append("")
                continue
            exp = math.floor(math.log10(x) + 1e-9)
            mant = round(x / 10**exp, 6)
            out.append(log_label(x) if any(abs(mant - k) < 1e-3 for k in keep) else "")
        return out


class PlotView(QWidget):
    """A plot with a crosshair readout, a legend and CSV / image export.

    ``curves`` maps each curve's name to its ``PlotDataItem``; ``getOriginalDataset()``
    gives the data in physical units (``getData()`` is log10 on log axes).
    """

    def __init__(self, title="", x_label="", y_label="", *, log_x=False, log_y=False, legend_offset=(-10, 10),
                 parent=None):
        super().__init__(parent)
        self.log_x, self.log_y = log_x, log_y
        self.x_label, self.y_label = x_label, y_label
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.setSpacing(2)
        self.plot_widget = pg.PlotWidget(axisItems={"bottom": LogAxis("bottom"), "left": LogAxis("left")})
        self.plot = self.plot_widget.getPlotItem()
        for side in ("bottom", "left"):
            self.plot.getAxis(side).enableAutoSIPrefix(False)
        self.plot.setTitle(title)
        self.plot.setLabel("bottom", x_label)
        self.plot.setLabel("left", y_label)
        self.plot.showGrid(x=True, y=True, alpha=0.25)
        self.plot.setLogMode(log_x, log_y)
        self.legend = self.plot.addLegend(offset=legend_offset, labelTextSize="8pt")
        self.legend.setBrush(pg.mkBrush(255, 255, 255, 200))
        self.plot.getViewBox().setDefaultPadding(0.05)
        self.plot_widget.setMinimumHeight(220)
        lay.addWidget(self.plot_widget, 1)
        bar = QHBoxLayout()
        self.readout = QLabel(" ")
        self.readout.setStyleSheet("color: #333; font-family: monospace;")
        bar.addWidget(self.readout, 1)
        self.csv_button = QPushButton("Export CSV…")
        self.csv_button.clicked.connect(self._ask_csv)
        self.png_button = QPushButton("Export image…")
        self.png_button.clicked.connect(self._ask_image)
        bar.addWidget(self.csv_button)
        bar.addWidget(self.png_button)
        lay.addLayout(bar)
        self.curves: dict[str, pg.PlotDataItem] = {}
        self.markers: list = []
        pen = pg.mkPen("#888", width=1, style=Qt.PenStyle.DashLine)
        self.vline = pg.InfiniteLine(angle=90, movable=False, pen=pen)
        self.hline = pg.InfiniteLine(angle=0, movable=False, pen=pen)
        self.plot.addItem(self.vline, ignoreBounds=True)
        self.plot.addItem(self.hline, ignoreBounds=True)
        self.vline.hide()
        self.hline.hide()
        self._proxy = pg.SignalProxy(self.plot.scene().sigMouseMoved, rateLimit=30, slot=self._moved)

    # -- content ---------------------------------------------------------------------------
    def clear(self) -> None:
        for item in list(self.curves.values()) + self.markers:
            self.plot.removeItem(item)
        self.curves.clear()
        self.markers.clear()
        self.legend.clear()

    def set_labels(self, title=None, x_label=None, y_label=None):
        if title is not None:
            self.plot.setTitle(title)
        if x_label is not None:
            self.x_label = x_label
            self.plot.setLabel("bottom", x_label)
        if y_label is not None:
            self.y_label = y_label
            self.plot.setLabel("left", y_label)

    def add_curve(self, name, x, y, *, color=None, width=2, style=None, symbol=None, legend=True):
        color = color or CURVE_COLORS[len(self.curves) % len(CURVE_COLORS)]
        pen = pg.mkPen(color, width=width, style=style or Qt.PenStyle.SolidLine) if symbol is None or width else None
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if self.log_y:
            y = np.where(y > 0, y, np.nan)
        kwargs = {"pen": pen, "name": name if legend else None, "connect": "finite"}
        if symbol:
            kwargs.update(symbol=symbol, symbolBrush=color, symbolPen=color, symbolSize=7)
        curve = self.plot.plot(x, y, **kwargs)
        self.curves[name] = curve
        return curve

    def add_vline(self, x, label="", color="#999"):
        line = pg.InfiniteLine(
            pos=math.log10(x) if self.log_x and x > 0 else x, angle=90, movable=False,
            pen=pg.mkPen(color, width=1, style=Qt.PenStyle.DotLine),
            label=label,
            labelOpts={"position": 0.97, "color": color, "rotateAxis": (1, 0), "anchors": [(1, 0), (1, 0)]},
        )
        self.plot.addItem(line, ignoreBounds=True)
        self.markers.append(line)
        return line

    def add_hline(self, y, label="", color="#c62828"):
        line = pg.InfiniteLine(
            pos=math.log10(y) if self.log_y and y > 0 else y, angle=0, movable=False,
            pen=pg.mkPen(color, width=1.5, style=Qt.PenStyle.DashLine),
            label=label, labelOpts={"position": 0.05, "color": color, "anchors": [(0, 1), (0, 1)]},
        )
        self.plot.addItem(line)
        self.markers.append(line)
        return line

    def autorange(self):
        self.plot.enableAutoRange()

    # -- cursor ------------------------------------------------------------------------------
    def _to_data(self, vx, vy):
        return (10 ** vx if self.log_x else vx), (10 ** vy if self.log_y else vy)

    def _moved(self, evt):
        pos = evt[0]
        if not self.plot.sceneBoundingRect().contains(pos):
            return
        p = self.plot.vb.mapSceneToView(pos)
        self.set_cursor(*self._to_data(p.x(), p.y()))

    def set_cursor(self, x, y) -> str:
        """Move the crosshair to data coordinates (x, y); returns the readout text."""
        self.vline.setPos(math.log10(x) if self.log_x and x > 0 else x)
        self.hline.setPos(math.log10(y) if self.log_y and y > 0 else y)
        self.vline.show()
        self.hline.show()
        parts = [f"x = {x:.4g}", f"y = {y:.4g}"]
        for name, curve in list(self.curves.items())[:4]:
            cx, cy = curve.getOriginalDataset()
            if cx is None or len(cx) < 2 or not curve.opts.get("pen"):
                continue
            order = np.argsort(cx)
            cx, cy = np.asarray(cx)[order], np.asarray(cy)[order]
            if cx[0] <= x <= cx[-1]:
                parts.append(f"{name}: {np.interp(x, cx, cy):.4g}")
        text = "   ".join(parts)
        self.readout.setText(text)
        return text

    # -- export ------------------------------------------------------------------------------
    def export_csv(self, path) -> Path:
        """Write every curve: one x column per curve and its y (curves may have different x)."""
        path = Path(path)
        columns, headers = [], []
        for name, curve in self.curves.items():
            x, y = curve.getOriginalDataset()
            if x is None:
                continue
            columns += [np.asarray(x, float), np.asarray(y, float)]
            headers += [f"{name}: {self.x_label}", f"{name}: {self.y_label}"]
        n = max((len(c) for c in columns), default=0)
        with path.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(headers)
            for i in range(n):
                w.writerow(["" if i >= len(c) or not np.isfinite(c[i]) else f"{c[i]:.10g}" for c in columns])
        return path

    def export_image(self, path) -> Path:
        path = Path(path)
        self.plot_widget.grab().save(str(path))
        return path

    def _ask_csv(self):
        name, _ = QFileDialog.getSaveFileName(self, "Export plot data", "plot.csv", "CSV files (*.csv)")
        if name:
            self.export_csv(name)

    def _ask_image(self):
        name, _ = QFileDialog.getSaveFileName(self, "Export plot image", "plot.png", "Images (*.png *.jpg)")
        if name:
            self.export_image(name)

