"""Plots an engineer reads: a pyqtgraph plot with a crosshair read-out, a choice of
scale (log, linear, dB), peak markers with their values, curves that are updated in
place (an edit redraws in milliseconds) and CSV / image export.

:class:`PlotView` keeps its curves by name (:attr:`PlotView.curves`); ``getOriginalDataset()``
of a curve gives the data in physical units (``getData()`` is log10 on log axes).
Curves are drawn with :meth:`PlotView.begin` … :meth:`PlotView.add_curve` … :meth:`PlotView.end`:
items of the previous drawing are reused for curves of the same name, the rest removed.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import QComboBox, QFileDialog, QHBoxLayout, QLabel, QPushButton, QSizePolicy, QVBoxLayout, QWidget

from .formatting import fmt_num

__all__ = ["PlotView", "LogAxis", "log_label", "AXIS_COLORS", "CURVE_COLORS", "SCALES", "to_db", "group_close"]

#: x, y, z in every plot and view, as in the reports (x blue, y red, z green)
AXIS_COLORS = ("#1f5fbf", "#c8102e", "#2a8c3c")
CURVE_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")
#: y scales offered by plots with ``scales=True``: key -> label
SCALES = {"log": "log", "linear": "linear", "db": "dB"}
#: a log axis never spans more decades than this below the largest value shown
MAX_DECADES = 6.0
#: curves that do not set the scale may extend it this many decades below those that do
FLOOR_DECADES = 1.0


def _finite(arrays) -> np.ndarray:
    if not arrays:
        return np.zeros(0)
    v = np.concatenate([np.asarray(a, dtype=float).ravel() for a in arrays])
    return v[np.isfinite(v)]


def to_db(values, power=False):
    """20·log10 (amplitudes) or 10·log10 (powers); non-positive values -> NaN."""
    v = np.asarray(values, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = (10.0 if power else 20.0) * np.log10(np.where(v > 0, v, np.nan))
    return out


def group_close(values, min_ratio=1.06):
    """Indices of ``values`` (sorted ascending, > 0) grouped when neighbours are within ``min_ratio``."""
    groups = []
    for i, v in enumerate(values):
        if groups and v <= values[groups[-1][-1]] * min_ratio:
            groups[-1].append(i)
        else:
            groups.append([i])
    return groups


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
    """A plot with a crosshair read-out, a legend, optional y-scale choice and export.

    Parameters
    ----------
    scales : bool — offer log / linear / dB for the y axis (``scale_changed`` is emitted
        and the owner redraws; :meth:`y_values` converts data to the chosen scale)
    power : bool — the y quantity is a power (PSD): dB is 10·log10 instead of 20·log10
    """

    scale_changed = Signal(str)

    def __init__(self, title="", x_label="", y_label="", *, log_x=False, log_y=False, legend_offset=(-10, 10),
                 scales=False, power=False, parent=None):
        super().__init__(parent)
        self.log_x, self.log_y = log_x, log_y
        self.power = power
        self.scale = "log" if log_y else "linear"
        self.x_label, self.y_label = x_label, y_label
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.setSpacing(2)
        self.plot_widget = pg.PlotWidget(axisItems={"bottom": LogAxis("bottom"), "left": LogAxis("left")})
        self.plot = self.plot_widget.getPlotItem()
        for side in ("bottom", "left"):
            self.plot.getAxis(side).enableAutoSIPrefix(False)
        self.plot.setTitle(title)
        self._title = title
        self._free_title()
        self.plot.setLabel("bottom", x_label)
        self.plot.setLabel("left", y_label)
        self.plot.showGrid(x=True, y=True, alpha=0.25)
        self.plot.setLogMode(log_x, log_y)
        self.legend = self.plot.addLegend(offset=legend_offset, labelTextSize="8pt")
        self.legend.setBrush(pg.mkBrush(255, 255, 255, 200))
        self.plot.getViewBox().setDefaultPadding(0.05)
        self.plot_widget.setMinimumHeight(200)
        lay.addWidget(self.plot_widget, 1)
        bar = QHBoxLayout()
        self.readout = QLabel(" ")
        self.readout.setStyleSheet("color: #333; font-family: monospace;")
        # the read-out never widens the page: it is clipped to the space it gets
        self.readout.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Preferred)
        self.readout.setMinimumWidth(40)
        bar.addWidget(self.readout, 1)
        self.scale_combo = None
        if scales:
            bar.addWidget(QLabel("y scale:"))
            self.scale_combo = QComboBox()
            for key, label in SCALES.items():
                self.scale_combo.addItem(label, key)
            self.scale_combo.setCurrentIndex(self.scale_combo.findData(self.scale))
            self.scale_combo.currentIndexChanged.connect(lambda *_: self.set_scale(self.scale_combo.currentData()))
            bar.addWidget(self.scale_combo)
        self.csv_button = QPushButton("Export CSV…")
        self.csv_button.clicked.connect(self._ask_csv)
        self.png_button = QPushButton("Export image…")
        self.png_button.clicked.connect(self._ask_image)
        bar.addWidget(self.csv_button)
        bar.addWidget(self.png_button)
        lay.addLayout(bar)
        self.curves: dict[str, pg.PlotDataItem] = {}
        self.markers: list = []  # the InfiniteLines (natural frequencies, limits)
        self.labels: list = []  # text items (peak values)
        self._spare_lines: list = []
        self._spare_texts: list = []
        self._legend_names: list = []
        self._title = title
        self._labels = {"bottom": x_label, "left": y_label}
        self._drawing = None
        pen = pg.mkPen("#888", width=1, style=Qt.PenStyle.DashLine)
        self.vline = pg.InfiniteLine(angle=90, movable=False, pen=pen)
        self.hline = pg.InfiniteLine(angle=0, movable=False, pen=pen)
        self.plot.addItem(self.vline, ignoreBounds=True)
        self.plot.addItem(self.hline, ignoreBounds=True)
        self.vline.hide()
        self.hline.hide()
        self._proxy = pg.SignalProxy(self.plot.scene().sigMouseMoved, rateLimit=30, slot=self._moved)

    # -- scale -----------------------------------------------------------------------------
    def set_scale(self, scale: str) -> None:
        """``"log"``, ``"linear"`` or ``"db"`` for the y axis (the owner redraws the curves)."""
        if scale not in SCALES:
            raise ValueError(f"y scale: expected one of {', '.join(SCALES)}, got {scale!r}")
        if self.scale_combo is not None and self.scale_combo.currentData() != scale:
            self.scale_combo.blockSignals(True)
            self.scale_combo.setCurrentIndex(self.scale_combo.findData(scale))
            self.scale_combo.blockSignals(False)
        if scale == self.scale:
            return
        self.scale = scale
        self.log_y = scale == "log"
        self.plot.setLogMode(self.log_x, self.log_y)
        self.scale_changed.emit(scale)

    def y_values(self, y):
        """Data in the plot's y scale (dB converted; log and linear as they are)."""
        return to_db(y, self.power) if self.scale == "db" else np.asarray(y, dtype=float)

    def y_unit(self, unit: str) -> str:
        """The y-axis unit in the chosen scale (``dB`` re 1 ``unit``)."""
        if self.scale != "db":
            return unit
        return f"dB re 1 {unit}" if unit not in ("-", "") else "dB"

    # -- content ---------------------------------------------------------------------------
    def clear(self) -> None:
        for item in list(self.curves.values()) + self.markers + self._spare_lines + self.labels + self._spare_texts:
            self.plot.removeItem(item)
        self.curves.clear()
        self.markers.clear()
        self.labels.clear()
        self._spare_lines.clear()
        self._spare_texts.clear()
        self.legend.clear()
        self._legend_names = []

    def begin(self) -> None:
        """Start a redraw: curves, lines and labels added until :meth:`end` reuse the items of
        the previous drawing (creating pyqtgraph items costs far more than updating them)."""
        self._drawing = {"old": dict(self.curves), "legend": []}
        self.curves = {}
        self._spare_lines = self.markers + self._spare_lines
        self.markers = []
        self._spare_texts = self.labels + self._spare_texts
        self.labels = []

    def end(self) -> None:
        """Remove the items the redraw did not reuse; the legend is rebuilt only if it changed."""
        if self._drawing is None:
            return
        for item in self._drawing["old"].values():
            self.plot.removeItem(item)
        for item in self._spare_lines + self._spare_texts:
            item.hide()
        entries = self._drawing["legend"]
        keys = [k for k, _, _ in entries]
        if keys != self._legend_names or len(self.legend.items) != len(entries) or any(
                sample.item is not item for (sample, _), (_, item, _) in zip(self.legend.items, entries)):
            self.legend.clear()
            for _, item, text in entries:
                self.legend.addItem(item, text)
            self._legend_names = keys
        else:  # the same curves: only their texts may have changed (an RMS value in the name)
            for (_, label), (_, _, text) in zip(self.legend.items, entries):
                if label.text != text:
                    label.setText(text)
        self._drawing = None

    def add_legend_entry(self, name, item, text) -> None:
        """A legend entry (a curve's, or an item the caller draws itself), kept when a redraw between
        :meth:`begin` and :meth:`end` has the same entries."""
        if self._drawing is not None:
            self._drawing["legend"].append((name, item, text))
        else:
            self.legend.addItem(item, text)
            self._legend_names.append(name)

    def _free_title(self):
        # a long title must not widen the plot beyond its page (pyqtgraph makes the title's
        # width the plot's minimum width): it is clipped instead, and shown in full as tool tip
        self.plot.titleLabel.setMinimumWidth(0)
        self.plot.titleLabel.item.setToolTip(self._title or "")

    def set_labels(self, title=None, x_label=None, y_label=None):
        """Title and axis labels (set only when they change: a label costs milliseconds)."""
        if title is not None and title != self._title:
            self._title = title
            self.plot.setTitle(title)
            self._free_title()
        if x_label is not None and x_label != self._labels.get("bottom"):
            self.x_label = self._labels["bottom"] = x_label
            self.plot.setLabel("bottom", x_label)
        if y_label is not None and y_label != self._labels.get("left"):
            self.y_label = self._labels["left"] = y_label
            self.plot.setLabel("left", y_label)

    def add_curve(self, name, x, y, *, color=None, width=2, style=None, symbol=None, legend=True, size=7,
                  label=None, antialias=None, fill=None):
        """A curve (or with ``symbol`` and ``width=0`` markers only); y is plotted as given.

        ``name`` identifies the curve (:attr:`curves`, reuse between drawings); ``label`` is its
        legend text when it differs (``"x (0.38 g-rms)"``); ``antialias=False`` draws a long
        time history several times faster (default: the global setting). ``fill`` (a colour):
        a histogram, x the len(y) + 1 bin edges, filled down to zero."""
        color = color or CURVE_COLORS[len(self.curves) % len(CURVE_COLORS)]
        pen = pg.mkPen(color, width=width, style=style or Qt.PenStyle.SolidLine) if symbol is None or width else None
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if self.log_y:
            y = np.where(y > 0, y, np.nan)
        kwargs = {"pen": pen, "connect": "finite"}
        if antialias is not None:
            kwargs["antialias"] = antialias
        if symbol:
            kwargs.update(symbol=symbol, symbolBrush=color, symbolPen=color, symbolSize=size)
        else:
            kwargs.update(symbol=None)
        if fill is not None:
            kwargs.update(stepMode="center", fillLevel=0, brush=fill)
        old = self._drawing["old"].pop(name, None) if self._drawing is not None else None
        if old is not None:
            old.setData(x, y, **kwargs)
            curve = old
        else:
            curve = self.plot.plot(x, y, name=None, **kwargs)
        if legend:
            self.add_legend_entry(name, curve, label or name)
        self.curves[name] = curve
        return curve

    def _line(self, angle, pos, pen, label, label_opts, ignore_bounds):
        for i, line in enumerate(self._spare_lines):
            text_item = getattr(line, "label", None)  # pyqtgraph sets .label only on labelled lines
            if line.angle == angle and (text_item is not None) == bool(label):
                self._spare_lines.pop(i)
                line.setPen(pen)
                line.setPos(pos)
                if text_item is not None:
                    text_item.setFormat(label)
                    text_item.setColor(label_opts["color"])
                    text_item.anchors = label_opts["anchors"]
                    text_item.setPosition(label_opts["position"])
                line.show()
                return line
        line = pg.InfiniteLine(pos=pos, angle=angle, movable=False, pen=pen, label=label or None,
                               labelOpts=label_opts)
        self.plot.addItem(line, ignoreBounds=ignore_bounds)
        return line

    def add_vline(self, x, label="", color="#999", position=0.97):
        """A dotted vertical line (a natural frequency); its label reads along the line, near the
        top (``position`` 0.97) or, below 0.5, near the bottom."""
        pen = pg.mkPen(color, width=1, style=Qt.PenStyle.DotLine)
        anchors = [(1, 0), (1, 0)] if position >= 0.5 else [(0, 0), (0, 0)]
        opts = {"position": position, "color": color, "rotateAxis": (1, 0), "anchors": anchors}
        line = self._line(90, math.log10(x) if self.log_x and x > 0 else x, pen, label, opts, True)
        self.markers.append(line)
        return line

    def add_hline(self, y, label="", color="#c62828", *, ignore_bounds=False, label_at="right"):
        """A dashed horizontal line (a limit) with its label above the line, at its right or left end."""
        pen = pg.mkPen(color, width=1.5, style=Qt.PenStyle.DashLine)
        yy = float(self.y_values([y])[0]) if self.scale == "db" else y
        right = label_at == "right"
        opts = {"position": 0.98 if right else 0.02, "color": color,
                "anchors": [(1, 1), (1, 1)] if right else [(0, 1), (0, 1)]}
        line = self._line(0, math.log10(yy) if self.log_y and yy > 0 else yy, pen, label, opts, ignore_bounds)
        self.markers.append(line)
        return line

    def mark_peak(self, name, x, y, color, unit="", x_unit="Hz"):
        """A marker at the largest value of (x, y) with its value (``"12.3 at 15.1 Hz"``)."""
        y = np.asarray(y, dtype=float)
        if y.size == 0 or not np.any(np.isfinite(y)):
            return None
        i = int(np.nanargmax(y))
        text = f"{fmt_num(y[i], '.4g')}{' ' + unit if unit else ''} at {fmt_num(x[i], '.4g')} {x_unit}"
        item = self.add_curve(f"peak {name}", [x[i]], [y[i]], color=color, width=0, symbol="o", legend=False, size=9)
        if self._spare_texts:
            label = self._spare_texts.pop(0)
            label.setText(text, color=color)
            label.show()
        else:
            # right of the peak at its height: inside the plot even when the peak is at the top
            label = pg.TextItem(text, color=color, anchor=(-0.06, 0.5))
            self.plot.addItem(label, ignoreBounds=True)
        px = math.log10(x[i]) if self.log_x and x[i] > 0 else x[i]
        py = math.log10(y[i]) if self.log_y and y[i] > 0 else y[i]
        label.setPos(px, py)
        self.labels.append(label)
        return item, text

    def set_y_range(self, lo, hi):
        """Fix the y range in data units (log axes: positive values; a margin is added).

        A range within a few per cent of the current one is kept: the curves of successive
        edits stay comparable and the axes are not regenerated for nothing."""
        if self.log_y:
            a, b = math.log10(lo), math.log10(hi)
        else:
            a, b = lo, hi
        pad = 0.05 * (b - a or abs(b) or 1.0)
        a, b = a - pad, b + pad
        cur_a, cur_b = self.plot.getViewBox().viewRange()[1]
        tol = 0.04 * (b - a)
        if not (self.plot.getViewBox().autoRangeEnabled()[1]) and abs(cur_a - a) < tol and abs(cur_b - b) < tol:
            return
        self.plot.setYRange(a, b, padding=0)

    def autorange(self):
        self.plot.enableAutoRange()

    def clip_range(self, values, floor_of=None):
        """Fit the y axis to ``values`` (the curves that matter). ``floor_of``: curves
        that may lower the bottom of the axis by at most :data:`FLOOR_DECADES` decades
        (20 dB per decade in dB) below the lowest value that matters, so that tiny
        cross terms cannot squash the curve that matters; never more than
        :data:`MAX_DECADES` decades below the peak."""
        v = _finite(values)
        if v.size == 0:
            self.autorange()
            return
        w = _finite(floor_of) if floor_of is not None else np.zeros(0)
        self.plot.enableAutoRange(axis="x")
        if self.scale == "log":
            v, w = v[v > 0], w[w > 0]
            if v.size == 0:
                self.autorange()
                return
            hi, lo = float(v.max()), float(v.min())
            if w.size:
                lo = max(min(lo, float(w.min())), lo * 10 ** -FLOOR_DECADES)
            self.set_y_range(max(lo, hi * 10 ** -MAX_DECADES), hi)
        elif self.scale == "db":
            per_decade = 10.0 if self.power else 20.0
            hi, lo = float(v.max()), float(v.min())
            if w.size:
                lo = max(min(lo, float(w.min())), lo - per_decade * FLOOR_DECADES)
            self.set_y_range(max(lo, hi - per_decade * MAX_DECADES), hi)
        else:
            allv = np.concatenate([v, w])
            self.set_y_range(min(0.0, float(allv.min())), float(allv.max()))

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
        """Move the crosshair to data coordinates (x, y); returns the read-out text."""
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
        self.readout.setToolTip(text)
        return text

    # -- export ------------------------------------------------------------------------------
    def export_csv(self, path) -> Path:
        """Write every curve: one x column per curve and its y (curves may have different x)."""
        path = Path(path)
        columns, headers = [], []
        for name, curve in self.curves.items():
            x, y = curve.getOriginalDataset()
            if x is None or name.startswith("peak "):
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
