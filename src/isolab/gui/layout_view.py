"""The layout dock: the body, isolators with their own axes, points of interest and the
optimizer's location regions, in a rotatable 3-D view (:mod:`isolab.gui.view3d`, where
OpenGL is available) and in the report's three orthographic views, with the animated
mode shape chosen through :meth:`ProjectDocument.set_display_mode` and, for a project
with shock pulses, the sway envelope: the box the body's corners sweep under every
shock load case (the space the installation must leave free).

The 2-D views are those of the PDF report (:data:`isolab.report.layout.VIEWS`, third-angle
projection): the top view (from +y, z pointing down towards the front view) above the
front view (from +z: x right, y up), the right-side view (from +x, z pointing left
towards the front view) beside it. Lengths are mm, relative to the CG (the global origin).
The outline is the box of ``body.dimensions_mm`` centred at ``body.box_center_mm``, or,
without dimensions, the box around the isolators and points.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QObject, Qt, QTimer, Signal
from PySide6.QtWidgets import QCheckBox, QComboBox, QGridLayout, QHBoxLayout, QLabel, QTabWidget, QVBoxLayout, QWidget

from ..core.assembly import rotation_matrix
from ..core.modal import DOF_NAMES
from ..core.units import MM_PER_M, RAD_PER_DEG
from ..report.layout import VIEWS, design_space_mm
from .document import ProjectDocument
from .plots import AXIS_COLORS

__all__ = ["LayoutPanel", "LayoutView", "ModeAnimation", "Geometry", "body_box", "box_corners", "box_edges",
           "mode_displacement_mm", "sway_envelope_mm", "VIEW_ORDER"]

#: the 2-D views in the grid: (view key, row, column); the legend takes the free cell
VIEW_ORDER = (("top", 0, 0), ("front", 1, 0), ("side", 1, 1))
REGION_COLOR = "#e07b00"
SWAY_COLOR = "#6a1b9a"


def sway_envelope_mm(shock):
    """(lo (3,), hi (3,)) [mm]: the box the body's corners sweep under every shock load case."""
    corners = np.asarray(shock.corners_m, dtype=float)
    ext = shock.corner_excursion
    lo = (corners + np.min(ext.minimum, axis=0)).min(axis=0)
    hi = (corners + np.max(ext.maximum, axis=0)).max(axis=0)
    return lo * MM_PER_M, hi * MM_PER_M
MODE_COLOR = "#c2185b"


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
    return np.asarray(centre, dtype=float) + signs * np.asarray(half, dtype=float)


def box_edges():
    """Index pairs of the 12 edges of :func:`box_corners`."""
    edges = []
    for a in range(8):
        for b in range(a + 1, 8):
            if bin(a ^ b).count("1") == 1:
                edges.append((a, b))
    return edges


_EDGES = np.array(box_edges()).reshape(-1)


def mode_displacement_mm(shape, points_mm):
    """Displacement u = x + θ × P [mm, arbitrary scale] of points (N, 3) [mm] for a mode (6,)."""
    shape = np.asarray(shape, dtype=float)
    return shape[:3] * MM_PER_M + np.cross(shape[3:], np.asarray(points_mm, dtype=float))


class Geometry:
    """What the views draw, from one project model [mm]: box corners (8, 3), isolator
    positions (n, 3) and own-axis directions (n, 3, 3; row a = axis a in global),
    points (m, 3), location regions [(lo, hi)] and candidate points (K, 3)."""

    def __init__(self, model, sway=None):
        #: (lo (3,), hi (3,)) [mm] of the shock sway envelope (the space the box corners sweep), or None
        self.sway = sway
        centre, half = body_box(model)
        self.corners = box_corners(centre, half)
        self.from_dimensions = model.body.dimensions_mm is not None
        self.isolators = np.array([i.position_mm for i in model.isolators], dtype=float).reshape(-1, 3)
        orient = RAD_PER_DEG * np.array([i.orientation_deg for i in model.isolators], dtype=float).reshape(-1, 3)
        self.axes = rotation_matrix(orient) if len(orient) else np.zeros((0, 3, 3))
        self.points = np.array([p.position_mm for p in model.points], dtype=float).reshape(-1, 3)
        self.isolator_names = [i.name for i in model.isolators]
        self.point_names = [p.name for p in model.points]
        from ..io.project import Project

        self.regions, self.candidates = design_space_mm(Project(model, None))
        self.size = float(np.max(np.ptp(self.corners, axis=0)))

    def every(self):
        extra = [np.vstack(r) for r in self.regions] + [self.candidates]
        if self.sway is not None:
            extra.append(np.vstack(self.sway))
        return np.vstack([self.corners, self.isolators, self.points, np.zeros((1, 3))] + extra)


class ModeAnimation(QObject):
    """The phase of the animated mode shape, shared by the 3-D and the 2-D views."""

    changed = Signal()

    def __init__(self, parent=None, interval_ms=50, steps=30):
        super().__init__(parent)
        self.phase = math.pi / 2
        self.amplitude = 0.12  # largest mode displacement, fraction of the largest box side
        self.steps = steps
        self.timer = QTimer(self)
        self.timer.setInterval(interval_ms)
        self.timer.timeout.connect(lambda: self.set_phase(self.phase + 2 * math.pi / self.steps))

    def set_phase(self, phase: float):
        self.phase = phase % (2 * math.pi)
        self.changed.emit()

    def scale(self, shape, geometry: Geometry) -> float:
        """The factor that makes the largest displacement of the box and isolators ``amplitude`` × box size."""
        u = mode_displacement_mm(shape, np.vstack([geometry.corners, geometry.isolators]))
        peak = float(np.max(np.linalg.norm(u, axis=1)))
        return self.amplitude * geometry.size / peak if peak > 0 else 0.0


class _View2D:
    """The items of one orthographic view."""

    def __init__(self, key, widget):
        h, v, inv_h, inv_v, title = VIEWS[key]
        self.key, self.h, self.v = key, h, v
        self.widget = widget
        p = widget.getPlotItem()
        self.plot = p
        seen = re.search(r"\(from [^)]*\)", title)
        # short titles: the views are narrow in the dock
        p.setTitle(f"{key.capitalize()} {seen.group(0) if seen else ''}".strip(), size="8pt")
        p.setContentsMargins(0, 0, 10, 0)  # room for the last tick label
        p.setLabel("bottom", f"{'xyz'[h]} [mm]")
        p.setLabel("left", f"{'xyz'[v]} [mm]")
        p.setAspectLocked(True)
        p.showGrid(x=True, y=True, alpha=0.15)
        p.hideButtons()
        p.invertX(inv_h)
        p.invertY(inv_v)
        self.outline = pg.PlotDataItem(pen=pg.mkPen("#555", width=1.5), connect="pairs")
        self.regions = pg.PlotDataItem(pen=pg.mkPen(REGION_COLOR, width=1, style=Qt.PenStyle.DashLine),
                                       connect="pairs")
        self.sway = pg.PlotDataItem(pen=pg.mkPen(SWAY_COLOR, width=1.2, style=Qt.PenStyle.DashDotLine),
                                    connect="pairs")
        self.candidates = pg.ScatterPlotItem(symbol="x", size=9, pen=pg.mkPen(REGION_COLOR, width=1.5))
        self.deformed = pg.PlotDataItem(pen=pg.mkPen(MODE_COLOR, width=2, style=Qt.PenStyle.DashLine), connect="pairs")
        self.axes = [pg.PlotDataItem(pen=pg.mkPen(c, width=2), connect="pairs") for c in AXIS_COLORS]
        self.iso = pg.ScatterPlotItem(symbol="s", size=10, brush=pg.mkBrush("#444"), pen=pg.mkPen("k"))
        self.moved = pg.ScatterPlotItem(symbol="s", size=8, brush=pg.mkBrush(MODE_COLOR), pen=None)
        self.points = pg.ScatterPlotItem(symbol="star", size=14, brush=pg.mkBrush("#9467bd"), pen=pg.mkPen("#5b3f8c"))
        self.cg = pg.ScatterPlotItem(symbol="+", size=14, brush=pg.mkBrush("k"), pen=pg.mkPen("k", width=2))
        for item in (self.outline, self.regions, self.sway, self.candidates, self.deformed, *self.axes, self.iso,
                     self.moved, self.points, self.cg):
            p.addItem(item)
        self.labels: list[pg.TextItem] = []

    def xy(self, pts):
        pts = np.asarray(pts, dtype=float).reshape(-1, 3)
        return pts[:, self.h], pts[:, self.v]

    def set_labels(self, texts):
        """``[(text, x, y, colour, anchor)]``, reusing the text items."""
        while len(self.labels) < len(texts):
            item = pg.TextItem("")
            self.plot.addItem(item, ignoreBounds=True)
            self.labels.append(item)
        for item, (text, x, y, color, anchor) in zip(self.labels, texts):
            item.setText(text, color=color)
            item.setAnchor(anchor)
            item.setPos(x, y)
            item.show()
        for item in self.labels[len(texts):]:
            item.hide()


class LayoutView(QWidget):
    """The report's three orthographic views (see the module docstring), drawn from a :class:`Geometry`."""

    def __init__(self, parent=None):
        super().__init__(parent)
        grid = QGridLayout(self)
        grid.setContentsMargins(0, 0, 0, 0)
        grid.setSpacing(2)
        self.views: dict[str, _View2D] = {}
        for key, row, col in VIEW_ORDER:
            w = pg.PlotWidget()
            w.setMinimumSize(160, 150)
            self.views[key] = _View2D(key, w)
            grid.addWidget(w, row, col)
        self.info = QLabel()
        self.info.setWordWrap(True)
        self.info.setAlignment(Qt.AlignmentFlag.AlignTop | Qt.AlignmentFlag.AlignLeft)
        self.info.setStyleSheet("padding: 6px;")
        self.info.setTextFormat(Qt.TextFormat.RichText)
        grid.addWidget(self.info, 0, 1)
        self._showing_mode = False

    @property
    def deformed(self):
        return {k: v.deformed for k, v in self.views.items()}

    @property
    def iso_items(self):
        return {k: v.iso for k, v in self.views.items()}

    def draw(self, g: Geometry, names_for_cg="CG"):
        axis_len = 0.12 * g.size
        seg = g.corners[_EDGES]
        rseg = np.vstack([box_corners((lo + hi) / 2, np.maximum((hi - lo) / 2, 1e-3 * g.size))[_EDGES]
                          for lo, hi in g.regions]) if g.regions else np.zeros((0, 3))
        for view in self.views.values():
            h, v = view.h, view.v
            view.outline.setData(*view.xy(seg))
            view.outline.setPen(pg.mkPen("#555", width=1.5, style=Qt.PenStyle.SolidLine if g.from_dimensions
                                         else Qt.PenStyle.DashLine))
            view.regions.setData(*view.xy(rseg))
            sseg = (box_corners((g.sway[0] + g.sway[1]) / 2, (g.sway[1] - g.sway[0]) / 2)[_EDGES]
                    if g.sway is not None else np.zeros((0, 3)))
            view.sway.setData(*view.xy(sseg))
            view.candidates.setData(*view.xy(g.candidates))
            view.iso.setData(*view.xy(g.isolators))
            view.points.setData(*view.xy(g.points))
            view.cg.setData([0.0], [0.0])
            for a in range(3):
                # own axis a in global coordinates: row a of R (local = R @ global)
                ends = np.stack([g.isolators, g.isolators + axis_len * g.axes[:, a, :]], axis=1).reshape(-1, 3)
                view.axes[a].setData(*view.xy(ends))
            # names of items that coincide in this projection share one label
            groups: dict = {}
            for name, pos, color in ([(n, p, "#222") for n, p in zip(g.isolator_names, g.isolators)]
                                     + [(n, p, "#5b3f8c") for n, p in zip(g.point_names, g.points)]
                                     + [(names_for_cg, (0.0, 0.0, 0.0), "#000")]):
                key = (round(float(pos[h]), 3), round(float(pos[v]), 3), color)
                groups.setdefault(key, []).append(name)
            centre_v = 0.5 * (g.corners[:, v].min() + g.corners[:, v].max())
            inv_v = view.plot.getViewBox().yInverted()
            texts = []
            point_names = set(g.point_names) | {names_for_cg}
            for (x, y, color), names in groups.items():
                # labels centred above the items in the upper half of the view, below those in
                # the lower half (on screen: an inverted axis flips the sides), so that labels of
                # opposite items never run into each other nor out of the view at its sides
                up = (y >= centre_v) != inv_v
                anchor = (0.5, 1.25) if up else (0.5, -0.25)
                if set(names) <= point_names:  # points (inside the box, mostly): right, below
                    anchor = (-0.15, -0.05)
                texts.append((", ".join(names), x, y, color, anchor))
            view.set_labels(texts)
            every = g.every()
            lo, hi = every.min(axis=0), every.max(axis=0)
            pad = 0.18 * g.size
            view.plot.setRange(xRange=(lo[h] - 1.4 * pad, hi[h] + 1.4 * pad), yRange=(lo[v] - pad, hi[v] + pad),
                               padding=0)

    def draw_mode(self, g: Geometry, moved_corners, moved_isolators):
        if moved_corners is None and not self._showing_mode:
            return  # nothing drawn, nothing to clear (a redraw would repaint three plots)
        self._showing_mode = moved_corners is not None
        for view in self.views.values():
            if moved_corners is None:
                view.deformed.setData([], [])
                view.moved.setData([], [])
            else:
                view.deformed.setData(*view.xy(moved_corners[_EDGES]))
                view.moved.setData(*view.xy(moved_isolators))


class LayoutPanel(QWidget):
    """The layout dock: mode picker, the 3-D view (or a note where OpenGL is missing) and the three views."""

    def __init__(self, document: ProjectDocument, parent=None, *, opengl: bool | None = None):
        super().__init__(parent)
        from .view3d import View3D, opengl_available

        self.document = document
        self.animation = ModeAnimation(self)
        self.timer = self.animation.timer
        lay = QVBoxLayout(self)
        lay.setContentsMargins(2, 2, 2, 2)
        bar = QHBoxLayout()
        bar.addWidget(QLabel("Mode shape:"))
        self.mode_combo = QComboBox()
        self.mode_combo.setMinimumWidth(140)
        self.mode_combo.activated.connect(self._combo_picked)
        bar.addWidget(self.mode_combo)
        self.animate_box = QCheckBox("Animate")
        self.animate_box.setChecked(True)
        self.animate_box.toggled.connect(self._update_timer)
        bar.addWidget(self.animate_box)
        bar.addStretch(1)
        lay.addLayout(bar)
        self.tabs = QTabWidget()
        self.opengl = opengl_available() if opengl is None else opengl
        self.view3d = View3D() if self.opengl else None
        if self.view3d is not None:
            self.tabs.addTab(self.view3d, "3-D")
        else:
            note = QLabel("The 3-D view needs OpenGL, which this display does not offer; the three views show "
                          "the same layout.")
            note.setWordWrap(True)
            note.setAlignment(Qt.AlignmentFlag.AlignCenter)
            self.no_3d_note = note
        self.views2d = LayoutView()
        self.info = self.views2d.info
        self.tabs.addTab(self.views2d, "Three views")
        if self.view3d is None:
            self.tabs.addTab(self.no_3d_note, "3-D (unavailable)")
            self.tabs.setTabEnabled(1, False)
        lay.addWidget(self.tabs, 1)
        self.geometry_: Geometry | None = None
        self.animation.changed.connect(self._draw_mode)
        self.tabs.currentChanged.connect(lambda *_: self._draw_mode())
        self._drawn_key = None
        self._drawn_sway = None
        document.project_changed.connect(self._project_changed)
        document.results_ready.connect(self._results_changed)
        document.display_mode_changed.connect(self._mode_changed)
        document.display_temperature_changed.connect(lambda *_: self._results_changed())
        self._results_changed()
        self.redraw()

    # compatibility with the single-view API
    @property
    def phase(self) -> float:
        return self.animation.phase

    @property
    def amplitude(self) -> float:
        return self.animation.amplitude

    def set_phase(self, phase: float):
        """Show the mode shape at ``sin(phase)`` of its amplitude."""
        self.animation.set_phase(phase)

    def mode_scale(self, shape, corners, isolators):
        g = self.geometry_
        return self.animation.scale(shape, g)

    def positions_mm(self):
        g = self.geometry_
        return g.corners, g.isolators, g.points

    # -- geometry ------------------------------------------------------------------------
    @staticmethod
    def geometry_key(model) -> tuple:
        """What the views draw of a model: a stiffness edit leaves it (and the views) unchanged."""
        opt = model.optimization
        loc = opt.variables.location if opt is not None else None
        return (model.body.dimensions_mm, model.body.box_center_mm,
                tuple((i.name, tuple(i.position_mm), tuple(i.orientation_deg)) for i in model.isolators),
                tuple((p.name, tuple(p.position_mm)) for p in model.points),
                None if loc is None else loc.model_dump_json())

    def _project_changed(self):
        key = self.geometry_key(self.document.model)
        if key != self._drawn_key:
            self.redraw()

    def current_sway(self):
        """The shock sway envelope of the current results [mm] (at the temperature shown), or None."""
        res = self.document.shown_results
        if res is None or not res.ok or res.analysis.shock is None or res.model is not self.document.model:
            return None
        return sway_envelope_mm(res.analysis.shock)

    def redraw(self):
        self._drawn_key = self.geometry_key(self.document.model)
        self._drawn_sway = self.current_sway()
        self.geometry_ = Geometry(self.document.model, self._drawn_sway)
        res = self.document.results
        cg = res.analysis.point_names[0] if res is not None and res.ok else "CG"
        self.views2d.draw(self.geometry_, cg)
        if self.view3d is not None:
            self.view3d.draw(self.geometry_)
        self._draw_mode()

    # -- mode shapes -----------------------------------------------------------------------
    def _results_changed(self):
        sway = self.current_sway()
        if (sway is None) != (self._drawn_sway is None) or (sway is not None and not all(
                np.allclose(a, b) for a, b in zip(sway, self._drawn_sway))):
            self.redraw()
        res = self.document.shown_results
        items = ["none"] + ([f"{i + 1}: {f:.3f} Hz" for i, f in enumerate(res.analysis.modal.frequencies_hz)]
                            if res is not None and res.ok else [])
        if items != [self.mode_combo.itemText(i) for i in range(self.mode_combo.count())]:
            self.mode_combo.blockSignals(True)
            self.mode_combo.clear()
            for i, text in enumerate(items):
                self.mode_combo.addItem(text, i - 1)
            self.mode_combo.blockSignals(False)
        idx = self.mode_combo.findData(self.document.display_mode)
        if self.mode_combo.currentIndex() != max(idx, 0):
            self.mode_combo.blockSignals(True)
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
        self.animation.phase = math.pi / 2
        self._draw_mode()
        self._update_timer()

    def current_shape(self):
        """(mode index, frequency [Hz], shape (6,), kinetic-energy fractions (6,)) or None."""
        mode = self.document.display_mode
        res = self.document.shown_results
        if mode < 0 or res is None or not res.ok or res.model is not self.document.model:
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

    def _draw_mode(self):
        g = self.geometry_
        if g is None:
            return
        current = self.current_shape()
        showing_3d = self.view3d is not None and self.tabs.currentWidget() is self.view3d
        if current is None:
            self.views2d.draw_mode(g, None, None)
            if self.view3d is not None:
                self.view3d.draw_mode(g, None, None)
            legend = self._legend_html()
            if self.info.text() != legend:
                self.info.setText(legend)
            return
        mode, freq, shape, energy = current
        s = self.animation.scale(shape, g) * math.sin(self.animation.phase)
        moved_c = g.corners + s * mode_displacement_mm(shape, g.corners)
        moved_i = g.isolators + s * mode_displacement_mm(shape, g.isolators)
        # only the view in front is animated (the other catches up when it is shown)
        if showing_3d:
            self.view3d.draw_mode(g, moved_c, moved_i)
        else:
            self.views2d.draw_mode(g, moved_c, moved_i)
        rows = "".join(
            f"<tr><td>{name}</td><td align='right'>{100 * e:.1f} %</td></tr>" for name, e in zip(DOF_NAMES, energy)
        )
        self.info.setText(
            f"<b>Mode {mode + 1}: {freq:.3f} Hz</b><br>kinetic energy:<table>{rows}</table>"
            f"<br>{self._legend_html(short=True)}"
        )

    @staticmethod
    def _legend_html(short=False):
        c = AXIS_COLORS
        axes = (f"<span style='color:{c[0]}'>■ p</span> <span style='color:{c[1]}'>■ q</span> "
                f"<span style='color:{c[2]}'>■ r</span> isolator axes")
        if short:
            return f"<small>{axes}; <span style='color:{MODE_COLOR}'>dashed</span>: mode shape</small>"
        return (f"<b>Layout</b> (mm, from the CG)<br>■ isolator &nbsp; ★ point of interest &nbsp; + CG<br>{axes}"
                f"<br><span style='color:{REGION_COLOR}'>- - location region, × candidate</span>"
                f"<br><span style='color:{SWAY_COLOR}'>-·- shock sway envelope</span>"
                "<br><br>Pick a mode shape above or in Results ▸ Modal to animate it.")
