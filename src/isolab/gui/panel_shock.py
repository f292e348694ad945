"""The shock results page (SPEC §9): time histories, peak tables and shock response spectra.

One load case (a pulse on one base axis in one polarity) at a time: the absolute
acceleration of a chosen point and the deflection of a chosen isolator along its own
axes against time, and the maximax shock response spectra of the input and of the
point. The tables are the report's (:func:`isolab.report.shock_tables.shock_tables`),
for every case. The shock analysis itself runs with the project's analysis on the
document's worker thread; this page only draws its results.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QHBoxLayout, QLabel, QSplitter, QTabWidget

from ..core.units import MM_PER_M, MS_PER_S
from ..report.shock_tables import shock_tables
from .formatting import fmt_num
from .panels_results import ResultsPanel, combo
from .widgets import AXIS_COLORS, CopyTable, PlotView

__all__ = ["ShockPanel", "worst_case"]

XYZ = ("x", "y", "z")
PQR = ("p", "q", "r")


def worst_case(shock) -> int:
    """The load case that needs the most sway space (largest clearance), as the report shows."""
    return int(np.argmax(shock.clearance_m.max(axis=-1)))


class ShockPanel(ResultsPanel):
    title = "Shock response"
    intro = ("Response to each shock load case (a pulse on one base axis in one polarity), by modal superposition: "
             "the absolute acceleration at a point and the deflection across an isolator along its own p, q, r axes "
             "against time, the maximax shock response spectra (SRS) of the input and at the point, and the peaks of "
             "every case. The sway envelope is drawn in the layout views.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        row = QHBoxLayout()
        row.addWidget(QLabel("Load case:"))
        self.case = combo([])
        self.case.setMinimumWidth(160)
        row.addWidget(self.case)
        row.addWidget(QLabel("Point:"))
        self.point = combo([])
        row.addWidget(self.point)
        row.addWidget(QLabel("Isolator:"))
        self.isolator = combo([])
        row.addWidget(self.isolator)
        row.addStretch(1)
        self.layout_.addLayout(row)
        split = QSplitter(Qt.Orientation.Vertical)
        self.plots = QTabWidget()
        histories = QSplitter(Qt.Orientation.Horizontal)
        self.accel_plot = PlotView("Absolute acceleration", "time [ms]", "absolute acceleration [g]",
                                   legend_offset=(-10, -10))
        self.defl_plot = PlotView("Isolator deflection", "time [ms]", "deflection [mm]", legend_offset=(-10, -10))
        histories.addWidget(self.accel_plot)
        histories.addWidget(self.defl_plot)
        self.plots.addTab(histories, "Time histories")
        self.srs_plot = PlotView("Shock response spectrum", "natural frequency of the oscillator [Hz]",
                                 "maximax SRS [g]", log_x=True, log_y=True, legend_offset=(-10, -10))
        self.plots.addTab(self.srs_plot, "Shock response spectrum")
        split.addWidget(self.plots)
        self.tabs = QTabWidget()
        self.tables: dict[str, CopyTable] = {}
        for key, label in (("shock_points", "Peak acceleration"), ("shock_isolators", "Isolator deflection"),
                           ("shock_clearance", "Clearance"), ("shock_pulses", "Pulses")):
            table = CopyTable()
            self.tables[key] = table
            self.tabs.addTab(table, label)
        split.addWidget(self.tabs)
        split.setSizes([340, 220])
        self.add(split, 1)
        self._cases: list = []
        #: the report tables of the results shown, each rendered when its tab is first shown
        self._tables: dict = {}
        self._filled: set = set()
        self._plots_stale: set = set()
        self.tabs.currentChanged.connect(lambda *_: self._fill_current_table())
        self.plots.currentChanged.connect(lambda *_: self._draw_current_plots())
        self.case.currentIndexChanged.connect(lambda *_: self.redraw_plots())
        self.point.currentIndexChanged.connect(lambda *_: self.redraw_plots())
        self.isolator.currentIndexChanged.connect(lambda *_: self.redraw_plots())

    def clear_results(self):
        for p in (self.accel_plot, self.defl_plot, self.srs_plot):
            p.clear()
        for t in self.tables.values():
            t.fill(["Case"], [])

    def show_results(self, res):
        s = res.analysis.shock
        if s is None:
            self.status.show_problems(["the project has no shock pulses (Vibration profile ▸ Shock pulses)"])
            self.clear_results()
            return
        names = s.case_names
        if names != self._cases:  # a new set of load cases: show the one that needs the most sway space
            self._reset_combo(self.case, names)
            self.case.blockSignals(True)
            self.case.setCurrentIndex(worst_case(s))
            self.case.blockSignals(False)
            self._cases = list(names)
        self._reset_combo(self.point, list(res.analysis.point_names))
        self._reset_combo(self.isolator, res.analysis.isolator_names)
        self._tables = {t.key: t for t in shock_tables(self.project_of(res), res.analysis) if t.key in self.tables}
        self._filled = set()
        self._fill_current_table()
        self.redraw_plots()

    def _fill_current_table(self):
        """Render the report table of the tab in front (the others when they are shown: an edit
        costs one table, not four)."""
        key = next((k for k, t in self.tables.items() if t is self.tabs.currentWidget()), None)
        if key is not None and key in self._tables and key not in self._filled:
            self.tables[key].show_table(self._tables[key], self.units)
            self._filled.add(key)

    def fill_all_tables(self):
        """Render every table now (copying or testing them all)."""
        for key, table in self._tables.items():
            if key not in self._filled:
                self.tables[key].show_table(table, self.units)
                self._filled.add(key)

    def _limits(self, res):
        opt = res.model.optimization
        return opt.limits if opt is not None else None

    def redraw_plots(self):
        res = self.document.shown_results
        if res is None or not res.ok or res.analysis.shock is None or min(
                self.case.currentIndex(), self.point.currentIndex(), self.isolator.currentIndex()) < 0:
            for p in (self.accel_plot, self.defl_plot, self.srs_plot):
                p.clear()
            return
        self._plots_stale = {"histories", "spectrum"}
        self._draw_current_plots()

    def _draw_current_plots(self):
        """Draw the plots of the tab in front (the other tab's when it is shown)."""
        res = self.document.shown_results
        which = "histories" if self.plots.currentIndex() == 0 else "spectrum"
        if which not in self._plots_stale or res is None or not res.ok or res.analysis.shock is None:
            return
        self._plots_stale.discard(which)
        s = res.analysis.shock
        c, p, i = self.case.currentIndex(), self.point.currentIndex(), self.isolator.currentIndex()
        case = s.cases[c]
        if which == "histories" and s.history is not None:
            limits = self._limits(res)
            self._draw_acceleration(s, c, p, case, limits)
            self._draw_deflection(s, c, i, case, limits)
        if which == "spectrum" and s.spectrum is not None:
            self._draw_spectrum(res, s, c, p, case)

    def _draw_acceleration(self, s, c, p, case, limits):
        h = s.history
        t = h.time_s[c] * MS_PER_S
        pv = self.accel_plot
        pv.begin()
        pv.add_curve("input", t, h.input_g[c], color="#777", width=1, style=Qt.PenStyle.DashLine,
                     label="input", antialias=False)
        ex = s.acceleration
        for k, ax in enumerate(XYZ):
            peak, when = float(ex.peak[c, p, k]), float(ex.peak_time_s[c, p, k]) * MS_PER_S
            pv.add_curve(f"a{ax}", t, h.acceleration_g[c, p, k], color=AXIS_COLORS[k], width=1, antialias=False,
                         label=f"a{ax}: {fmt_num(peak, '.3g')} g at {fmt_num(when, '.3g')} ms")
        lim = None if limits is None else limits.shock_acceleration_g
        if lim:
            pv.add_hline(lim, f"limit ±{fmt_num(lim)} g")
            pv.add_hline(-lim, "")
        pv.end()
        pv.set_labels(title=f"{s.point_names[p]}, {case.name}: peaks")
        pv.autorange()

    def _draw_deflection(self, s, c, i, case, limits):
        h = s.history
        t = h.time_s[c] * MS_PER_S
        length, lf = self.units.for_unit("mm")
        pv = self.defl_plot
        pv.begin()
        ex = s.isolator_deflection
        for k, ax in enumerate(PQR):
            peak = float(ex.peak[c, i, k]) * MM_PER_M * lf
            when = float(ex.peak_time_s[c, i, k]) * MS_PER_S
            pv.add_curve(f"d{ax}", t, h.isolator_deflection_m[c, i, k] * MM_PER_M * lf, color=AXIS_COLORS[k],
                         width=1, antialias=False,
                         label=f"d{ax}: {fmt_num(peak, '.3g')} {length} at {fmt_num(when, '.3g')} ms")
        lim = None if limits is None else limits.shock_isolator_deflection_mm
        if lim:
            pv.add_hline(lim * lf, f"limit ±{fmt_num(lim * lf)} {length}")
            pv.add_hline(-lim * lf, "")
        pv.end()
        pv.set_labels(title=f"{s.isolator_names[i]}, {case.name}: peaks", y_label=f"deflection (own axes) [{length}]")
        pv.autorange()

    def _draw_spectrum(self, res, s, c, p, case):
        sp = s.spectrum
        f = sp.frequencies_hz
        pv = self.srs_plot
        pv.begin()
        pv.add_curve("input", f, sp.input_g[c], color="#333", width=2, style=Qt.PenStyle.DashLine,
                     label=f"input ({case.name})")
        shown = [sp.input_g[c]]
        for k, ax in enumerate(XYZ):
            y = sp.acceleration_g[c, p, k]
            shown.append(y)
            pv.add_curve(ax, f, y, color=AXIS_COLORS[k], width=2.2 if k == case.axis else 1.2,
                         style=None if k == case.axis else Qt.PenStyle.DashDotLine, label=f"{s.point_names[p]} {ax}")
        self._natural_frequency_lines(pv, res.analysis.modal.frequencies_hz, f[0], f[-1], labelled=False)
        pv.end()
        pv.set_labels(title=f"Maximax SRS (Q = {sp.q:g}) at {s.point_names[p]}, {case.name}")
        pv.clip_range(shown)
