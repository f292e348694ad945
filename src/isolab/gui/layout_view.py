"""The layout view: body outline, isolators with their axes and points of interest in
three orthographic projections (front x–y, side z–y, top x–z), and the animated mode
shape chosen through :meth:`ProjectDocument.set_display_mode`.

Lengths are mm, relative to the CG (the global origin). The outline is the box of
``body.dimensions_mm`` centred at ``body.box_center_mm``, or, without dimensions, the
box around the isolators and points.
"""

from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QCheckBox, QComboBox, QGridLayout, QHBoxLayout, QLabel, QVBoxLayout, QWidget

from ..core.assembly import rotation_matrix
from ..core.modal import DOF_NAMES
from .document import ProjectDocument

__all__ = ["LayoutView", "body_box", "box_edges", "PROJECTIONS", "mode_displacement_mm"]

#: (title, horizontal axis, vertical axis)
PROJECTIONS = (("Front (x–y)", 0, 1), ("Side (z–y)", 2, 1), ("Top (x–z)", 0, 2))
AXIS_PEN_COLORS = ("#d62728", "#2ca02c", "#1f77b4")  # p, q, r
_NAMES = "xyz"


def body_box(model):
    """(centre, half-size) of the outline box [mm]."""
    body = model.body
    if body.dimensions_mm is not None:
        centre = np.array(body.box_center_mm if body.box_center_mm is not None else [0.0, 0.0, 0.0])
        return centre, np.array(body.dimensions_mm) / 2
    pts = [np.zeros(3)] + [np.array(i.position_mm) for i in model.isolators] + [np.array(p.position_mm) for p in model.points]
    pts = np.array(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = max(float(np.max(hi - lo)), 20.0)
    pad = 0.08 * span
    half = (hi - lo) / 2 + pad
    half = np.maximum(half, 0.05 * span)
    return (lo + hi) / 2, half


def box_corners(centre, half):
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    return centre + signs * half


def box_edges():
    """Index pairs of the 12 edges of :func:`box_corners`."""
    edges = []
    for a in range(8):
        for b in range(a + 1, 8):
            if bin(a ^ b).count("1") == 1:
                edges.append((a, b))
    return edges


def mode_displacement_mm(shape, points_mm):
    """Displacement u = x + θ × P [mm, arbitrary scale] of points (N, 3) [mm] for a mode (6,)."""
    shape = np.asarray(shape, dtype=float)
    return shape[:3] * 1e3 + np.cross(shape[3:], np.asarray(points_mm, dtype=float))


class LayoutView(QWidget):
    """See the module docstring. ``plots`` are the three projections' PlotItems."""

    def __init__(self, document: ProjectDocument, parent=None):
        super().__init__(parent)
        self.document = document
        self.phase = math.pi / 2
        self.amplitude = 0.12  # largest mode displacement, fraction of the largest box side
        lay = QVBoxLayout(self)
        lay.setContentsMargins(2, 2, 2, 2)
        bar = QHBoxLayout()
        bar.addWidget(QLabel("Mode shape:"))
        self.mode_combo = QComboBox()
        self.mode_combo.setMinimumWidth(150)
        self.mode_combo.activated.connect(self._combo_picked)
        bar.addWidget(self.mode_combo)
        self.animate_box = QCheckBox("Animate")
        self.animate_box.setChecked(True)
        self.animate_box.toggled.connect(self._update_timer)
        bar.addWidget(self.animate_box)
        bar.addStretch(1)
        lay.addLayout(bar)
        grid = QGridLayout()
        grid.setSpacing(2)
        self.widgets, self.plots = [], []
        for i, (title, h, v) in enumerate(PROJECTIONS):
            w = pg.PlotWidget()
            p = w.getPlotItem()
            p.setTitle(title, size="9pt")
            p.setLabel("bottom", f"{_NAMES[h]} [mm]")
            p.setLabel("left", f"{_NAMES[v]} [mm]")
            p.setAspectLocked(True)
            p.showGrid(x=True, y=True, alpha=0.15)
            p.hideButtons()
            w.setMinimumSize(170, 160)
            self.widgets.append(w)
            self.plots.append(p)
            grid.addWidget(w, i // 2, i % 2)
        self.info = QLabel()
        self.info.setWordWrap(True)
        self.info.setAlignment(Qt.AlignmentFlag.AlignTop | Qt.AlignmentFlag.AlignLeft)
        self.info.setStyleSheet("padding: 6px;")
        self.info.setTextFormat(Qt.TextFormat.RichText)
        grid.addWidget(self.info, 1, 1)
        lay.addLayout(grid, 1)
        # items per projection
        self.outline, self.deformed, self.iso_items, self.iso_axes, self.point_items, self.cg_items = [], [], [], [], [], []
        self.moved_isolators = []
        self.labels: list[list] = [[] for _ in PROJECTIONS]
        for p in self.plots:
            o = pg.PlotDataItem(pen=pg.mkPen("#555", width=1.5), connect="pairs")
            d = pg.PlotDataItem(pen=pg.mkPen("#ff7f0e", width=2, style=Qt.PenStyle.DashLine), connect="pairs")
            axes = [pg.PlotDataItem(pen=pg.mkPen(c, width=2), connect="pairs") for c in AXIS_PEN_COLORS]
            iso = pg.ScatterPlotItem(symbol="s", size=10, brush=pg.mkBrush("#444"), pen=pg.mkPen("k"))
            moved = pg.ScatterPlotItem(symbol="s", size=8, brush=pg.mkBrush("#ff7f0e"), pen=None)
            pts = pg.ScatterPlotItem(symbol="star", size=14, brush=pg.mkBrush("#9467bd"), pen=pg.mkPen("#5b3f8c"))
            cg = pg.ScatterPlotItem(symbol="+", size=14, brush=pg.mkBrush("k"), pen=pg.mkPen("k", width=2))
            for item in (o, d, *axes, iso, moved, pts, cg):
                p.addItem(item)
            self.outline.append(o)
            self.deformed.append(d)
            self.iso_axes.append(axes)
            self.iso_items.append(iso)
            self.moved_isolators.append(moved)
            self.point_items.append(pts)
            self.cg_items.append(cg)
        self.timer = QTimer(self)
        self.timer.setInterval(50)
        self.timer.timeout.connect(self._tick)
        document.project_changed.connect(self.redraw)
        document.results_ready.connect(self._results_changed)
        document.display_mode_changed.connect(self._mode_changed)
        self._results_changed()
        self.redraw()

    # -- geometry ------------------------------------------------------------------------
    def positions_mm(self):
        """Positions [mm]: box corners (8, 3), isolators (n, 3), points (m, 3)."""
        model = self.document.model
        centre, half = body_box(model)
        corners = box_corners(centre, half)
        isolators = np.array([i.position_mm for i in model.isolators], dtype=float).reshape(-1, 3)
        points = np.array([p.position_mm for p in model.points], dtype=float).reshape(-1, 3)
        return corners, isolators, points

    def redraw(self):
        model = self.document.model
        corners, isolators, points = self.positions_mm()
        edges = box_edges()
        size = float(np.max(np.ptp(corners, axis=0)))
        axis_len = 0.12 * size
        orient = np.radians(np.array([i.orientation_deg for i in model.isolators], dtype=float).reshape(-1, 3))
        rot = rotation_matrix(orient) if len(orient) else np.zeros((0, 3, 3))
        for k, (title, h, v) in enumerate(PROJECTIONS):
            seg = corners[np.array(edges).reshape(-1)]
            self.outline[k].setData(seg[:, h], seg[:, v])
            self.iso_items[k].setData(isolators[:, h], isolators[:, v])
            self.point_items[k].setData(points[:, h], points[:, v]) if len(points) else self.point_items[k].setData([], [])
            self.cg_items[k].setData([0.0], [0.0])
            for a in range(3):
                # own axis a in global coordinates: row a of R (local = R @ global)
                ends = []
                for n in range(len(isolators)):
                    ends += [isolators[n], isolators[n] + axis_len * rot[n, a, :]]
                ends = np.array(ends).reshape(-1, 3)
                self.iso_axes[k][a].setData(ends[:, h], ends[:, v]) if len(ends) else self.iso_axes[k][a].setData([], [])
            for item in self.labels[k]:
                self.plots[k].removeItem(item)
            self.labels[k] = []
            # names of items that coincide in this projection share one label
            groups: dict = {}
            for name, pos, color in ([(i.name, i.position_mm, "#222") for i in model.isolators]
                                     + [(p.name, p.position_mm, "#5b3f8c") for p in model.points]
                                     + [("CG", (0.0, 0.0, 0.0), "#000")]):
                key = (round(pos[h], 3), round(pos[v], 3), color)
                groups.setdefault(key, []).append(name)
            centre_h = 0.5 * (corners[:, h].min() + corners[:, h].max())
            for (x, y, color), names in groups.items():
                # labels right of items in the left half, left of those in the right half
                anchor = (-0.15, 1.1) if x <= centre_h else (1.15, 1.1)
                if names == ["CG"]:
                    anchor = (-0.2, -0.1)  # below right, clear of the isolators' labels
                t = pg.TextItem(", ".join(names), color=color, anchor=anchor)
                t.setPos(x, y)
                self.plots[k].addItem(t)
                self.labels[k].append(t)
            every = np.vstack([corners, isolators, points, np.zeros((1, 3))])
            lo, hi = every.min(axis=0), every.max(axis=0)
            pad = 0.18 * size
            self.plots[k].setRange(xRange=(lo[h] - pad, hi[h] + 1.4 * pad), yRange=(lo[v] - pad, hi[v] + pad),
                                   padding=0)
        self._draw_mode()

    # -- mode shapes -----------------------------------------------------------------------
    def _results_changed(self):
        res = self.document.results
        self.mode_combo.blockSignals(True)
        self.mode_combo.clear()
        self.mode_combo.addItem("none", -1)
        if res is not None and res.ok:
            for i, f in enumerate(res.analysis.modal.frequencies_hz):
                self.mode_combo.addItem(f"{i + 1}: {f:.3f} Hz", i)
        idx = self.mode_combo.findData(self.document.display_mode)
        self.mode_combo.setCurrentIndex(max(idx, 0))
        self.mode_combo.blockSignals(False)
        self._draw_mode()
        self._update_timer()

    def _combo_picked(self, index):
        self.document.set_display_mode(int(self.mode_combo.itemData(index)))

    def _mode_changed(self, mode):
        idx = self.mode_combo.findData(mode)
        if idx >= 0:
            self.mode_combo.setCurrentIndex(idx)
        self.phase = math.pi / 2
        self._draw_mode()
        self._update_timer()

    def current_shape(self):
        """(mode index, frequency [Hz], shape (6,), kinetic-energy fractions (6,)) or None."""
        mode = self.document.display_mode
        res = self.document.results
        if mode < 0 or res is None or not res.ok:
            return None
        modal = res.analysis.modal
        return mode, float(modal.frequencies_hz[mode]), modal.shapes[:, mode], modal.kinetic_energy_fraction[mode]

    def _update_timer(self):
        run = self.animate_box.isChecked() and self.current_shape() is not None and self.isVisible()
        if run and not self.timer.isActive():
            self.timer.start()
        elif not run:
            self.timer.stop()

    def showEvent(self, event):
        super().showEvent(event)
        self._update_timer()

    def hideEvent(self, event):
        super().hideEvent(event)
        self.timer.stop()

    def _tick(self):
        self.set_phase(self.phase + 2 * math.pi / 30)

    def set_phase(self, phase: float):
        """Show the mode shape at ``sin(phase)`` of its amplitude."""
        self.phase = phase % (2 * math.pi)
        self._draw_mode()

    def mode_scale(self, shape, corners, isolators):
        u = mode_displacement_mm(shape, np.vstack([corners, isolators]))
        peak = float(np.max(np.linalg.norm(u, axis=1)))
        size = float(np.max(np.ptp(corners, axis=0)))
        return self.amplitude * size / peak if peak > 0 else 0.0

    def _draw_mode(self):
        current = self.current_shape()
        corners, isolators, _ = self.positions_mm()
        if current is None:
            for k in range(len(PROJECTIONS)):
                self.deformed[k].setData([], [])
                self.moved_isolators[k].setData([], [])
            self.info.setText(self._legend_html())
            return
        mode, freq, shape, energy = current
        s = self.mode_scale(shape, corners, isolators) * math.sin(self.phase)
        moved_c = corners + s * mode_displacement_mm(shape, corners)
        moved_i = isolators + s * mode_displacement_mm(shape, isolators)
        seg = moved_c[np.array(box_edges()).reshape(-1)]
        for k, (title, h, v) in enumerate(PROJECTIONS):
            self.deformed[k].setData(seg[:, h], seg[:, v])
            self.moved_isolators[k].setData(moved_i[:, h], moved_i[:, v])
        rows = "".join(
            f"<tr><td>{name}</td><td align='right'>{100 * e:.1f} %</td></tr>" for name, e in zip(DOF_NAMES, energy)
        )
        self.info.setText(
            f"<b>Mode {mode + 1}: {freq:.3f} Hz</b><br>kinetic energy:<table>{rows}</table>"
            f"<br>{self._legend_html(short=True)}"
        )

    @staticmethod
    def _legend_html(short=False):
        axes = ("<span style='color:#d62728'>■ p</span> <span style='color:#2ca02c'>■ q</span> "
                "<span style='color:#1f77b4'>■ r</span> isolator axes")
        if short:
            return f"<small>{axes}; <span style='color:#ff7f0e'>dashed</span>: mode shape</small>"
        return (f"<b>Layout</b> (mm, from the CG)<br>■ isolator &nbsp; ★ point of interest &nbsp; + CG<br>{axes}"
                "<br><br>Pick a mode shape above or in Results ▸ Modal to animate it.")
