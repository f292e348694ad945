"""The 3-D layout view (pyqtgraph.opengl): body box, isolators with their own p, q, r axes,
points of interest, the CG, the optimizer's location regions and candidate points, the
shock sway envelope and the animated mode shape — rotatable with the mouse (drag: orbit, wheel: zoom).

Axes are those of the report's views: the scene is drawn with y up; *Front* looks from
+z (x right, y up), *Top* from +y (x right, z down), *Side* from +x (z left, y up), the
same as :data:`isolab.report.layout.VIEWS`. OpenGL's z is up, so a model point
(x, y, z) is drawn at (x, −z, y) (a proper rotation: handedness is kept).

Where OpenGL is not available (the offscreen platform of the tests, a remote display
without GLX) :func:`opengl_available` is False and the layout dock shows only the 2-D views.
"""

from __future__ import annotations

import os

import numpy as np
from PySide6.QtGui import QColor, QGuiApplication, QOffscreenSurface, QOpenGLContext, QVector3D
from PySide6.QtWidgets import QHBoxLayout, QPushButton, QVBoxLayout, QWidget

from .plots import AXIS_COLORS

__all__ = ["View3D", "opengl_available", "to_gl", "CAMERAS"]

#: camera (elevation, azimuth) [deg] of the named views (see the module docstring)
CAMERAS = {"Iso": (22.0, -58.0), "Front": (0.0, -90.0), "Top": (90.0, -90.0), "Side": (0.0, 0.0)}
#: field of view [deg]: a perspective for Iso, nearly orthographic for the report's three views
FIELD_OF_VIEW = {"Iso": 40.0, "Front": 1.0, "Top": 1.0, "Side": 1.0}
_ROTATE = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # model -> GL (det +1)


def to_gl(points_mm) -> np.ndarray:
    """Model points (..., 3) [mm] in the scene's coordinates (y up): (x, −z, y)."""
    return np.asarray(points_mm, dtype=float) @ _ROTATE.T


def _rgba(color, alpha=1.0):
    c = QColor(color)
    return (c.redF(), c.greenF(), c.blueF(), alpha)


def opengl_available() -> bool:
    """True when an OpenGL context can be made current here (``ISOLAB_NO_OPENGL=1`` forces False)."""
    if os.environ.get("ISOLAB_NO_OPENGL", "") not in ("", "0"):
        return False
    app = QGuiApplication.instance()
    if app is None or app.platformName() in ("offscreen", "minimal"):
        return False
    try:
        import OpenGL.GL  # noqa: F401  (PyOpenGL: what pyqtgraph.opengl draws with)
        import pyqtgraph.opengl  # noqa: F401
    except Exception:  # noqa: BLE001 - any failure to load GL bindings means no 3-D view
        return False
    context = QOpenGLContext()
    if not context.create():
        return False
    surface = QOffscreenSurface()
    surface.setFormat(context.format())
    surface.create()
    ok = surface.isValid() and context.makeCurrent(surface)
    if ok:
        context.doneCurrent()
    return bool(ok)


class View3D(QWidget):
    """See the module docstring; :meth:`draw` takes a :class:`~isolab.gui.layout_view.Geometry`."""

    def __init__(self, parent=None):
        super().__init__(parent)
        import pyqtgraph.opengl as gl

        self.gl = gl
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.setSpacing(2)
        self.view = gl.GLViewWidget()
        self.view.setBackgroundColor("w")
        self.view.setMinimumSize(220, 200)
        lay.addWidget(self.view, 1)
        bar = QHBoxLayout()
        self.camera_buttons = {}
        for name in CAMERAS:
            b = QPushButton(name)
            b.setToolTip(f"Look at the layout: {name.lower()} view (as in the report)")
            b.clicked.connect(lambda _=False, n=name: self.set_camera(n))
            bar.addWidget(b)
            self.camera_buttons[name] = b
        bar.addStretch(1)
        lay.addLayout(bar)
        self.box = gl.GLLinePlotItem(mode="lines", color=_rgba("#444"), width=1.5, antialias=True)
        self.regions = gl.GLLinePlotItem(mode="lines", color=_rgba("#e07b00"), width=1.2, antialias=True)
        self.sway = gl.GLLinePlotItem(mode="lines", color=_rgba("#6a1b9a", 0.8), width=1.2, antialias=True)
        self.deformed = gl.GLLinePlotItem(mode="lines", color=_rgba("#c2185b"), width=2.0, antialias=True)
        self.axes = [gl.GLLinePlotItem(mode="lines", color=_rgba(c), width=2.5, antialias=True) for c in AXIS_COLORS]
        self.frame = gl.GLLinePlotItem(mode="lines", width=1.5, antialias=True)
        self.iso = gl.GLScatterPlotItem(color=_rgba("#333"), size=11, pxMode=True)
        self.moved = gl.GLScatterPlotItem(color=_rgba("#c2185b"), size=9, pxMode=True)
        self.points = gl.GLScatterPlotItem(color=_rgba("#7b4fb8"), size=12, pxMode=True)
        self.candidates = gl.GLScatterPlotItem(color=_rgba("#e07b00"), size=7, pxMode=True)
        self.cg = gl.GLScatterPlotItem(pos=np.zeros((1, 3)), color=_rgba("#000"), size=9, pxMode=True)
        for item in (self.box, self.regions, self.sway, self.deformed, *self.axes, self.frame, self.iso, self.moved, self.points,
                     self.candidates, self.cg):
            item.setGLOptions("translucent")
            self.view.addItem(item)
        self.labels: list = []
        self.size = 100.0
        self.camera = "Iso"
        self.set_camera("Iso")

    def grab_image(self):
        """The rendered scene with its labels (``QWidget.grab`` leaves out what the labels paint)."""
        return self.view.grabFramebuffer()

    def _distance(self, name: str) -> float:
        """The camera distance that frames the layout in the (horizontal) field of view: 1.3 × its
        size seen along an axis, 2.5 × in the oblique view (the box's diagonal and the perspective)."""
        fov = FIELD_OF_VIEW[name]
        span = (2.5 if name == "Iso" else 1.3) * self.size
        return span / (2.0 * np.tan(np.radians(fov) / 2.0))

    def set_camera(self, name: str):
        elevation, azimuth = CAMERAS[name]
        self.camera = name
        self.view.opts["fov"] = FIELD_OF_VIEW[name]
        self.view.setCameraPosition(distance=self._distance(name), elevation=elevation, azimuth=azimuth)

    def _set_labels(self, texts):
        """``[(text, position (3,) model mm, colour)]``, reusing the text items."""
        while len(self.labels) < len(texts):
            item = self.gl.GLTextItem()
            self.view.addItem(item)
            self.labels.append(item)
        for item, (text, pos, color) in zip(self.labels, texts):
            item.setData(pos=to_gl(pos), text=text, color=QColor(color))
            item.setVisible(True)
        for item in self.labels[len(texts):]:
            item.setVisible(False)

    def draw(self, g):
        from .layout_view import _EDGES, box_corners

        self.size = max(g.size, 1.0)
        self.box.setData(pos=to_gl(g.corners[_EDGES]))
        segs = [box_corners((lo + hi) / 2, np.maximum((hi - lo) / 2, 1e-3 * g.size))[_EDGES] for lo, hi in g.regions]
        self.regions.setData(pos=to_gl(np.vstack(segs)) if segs else np.zeros((0, 3)))
        self.regions.setVisible(bool(segs))
        if g.sway is not None:
            lo, hi = g.sway
            self.sway.setData(pos=to_gl(box_corners((lo + hi) / 2, (hi - lo) / 2)[_EDGES]))
        self.sway.setVisible(g.sway is not None)
        axis_len = 0.12 * g.size
        for a in range(3):
            ends = np.stack([g.isolators, g.isolators + axis_len * g.axes[:, a, :]], axis=1).reshape(-1, 3)
            self.axes[a].setData(pos=to_gl(ends))
        # the global frame at the CG: x, y, z in the axis colours
        tri = 0.2 * g.size
        frame = np.array([[0, 0, 0], [tri, 0, 0], [0, 0, 0], [0, tri, 0], [0, 0, 0], [0, 0, tri]], dtype=float)
        colors = np.repeat(np.array([_rgba(c) for c in AXIS_COLORS]), 2, axis=0)
        self.frame.setData(pos=to_gl(frame), color=colors)
        self.iso.setData(pos=to_gl(g.isolators))
        self.points.setData(pos=to_gl(g.points) if len(g.points) else np.zeros((0, 3)))
        self.candidates.setData(pos=to_gl(g.candidates) if len(g.candidates) else np.zeros((0, 3)))
        lift = np.array([0.0, 0.025 * g.size, 0.0])  # labels just above their markers
        texts = [(n, p + lift, "#222") for n, p in zip(g.isolator_names, g.isolators)]
        texts += [(n, p + lift, "#5b3f8c") for n, p in zip(g.point_names, g.points)]
        texts += [(a, frame[2 * k + 1] * 1.08, AXIS_COLORS[k]) for k, a in enumerate("xyz")]
        self._set_labels(texts)
        self.view.opts["center"] = QVector3D(*(float(c) for c in to_gl(g.corners.mean(axis=0))))
        wanted = self._distance(self.camera)
        if abs(self.view.opts["distance"] - wanted) > 0.3 * wanted:  # a new project, not a small edit
            self.view.setCameraPosition(distance=wanted)

    def draw_mode(self, g, moved_corners, moved_isolators):
        from .layout_view import _EDGES

        if moved_corners is None:
            if self.deformed.visible():
                self.deformed.setVisible(False)
                self.moved.setVisible(False)
            return
        self.deformed.setData(pos=to_gl(moved_corners[_EDGES]))
        self.moved.setData(pos=to_gl(moved_isolators))
        self.deformed.setVisible(True)
        self.moved.setVisible(True)
