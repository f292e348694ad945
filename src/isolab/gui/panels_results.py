"""Result panels: summary, modal, static, harmonic, random and transmissibility.

Each panel redraws from :attr:`ProjectDocument.results` when they change (and only
while it is visible; a hidden panel catches up when it is shown). The tables are the
report's (:mod:`isolab.report.tables`: the PDF and CSV show the same rows), in the
chosen display units; plots have a crosshair read-out and export their data. While a
typed value is rejected, every page says that it shows the last valid design.
"""

from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtWidgets import (
    QComboBox,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QSplitter,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from ..core.modal import DOF_NAMES
from ..core.units import DEG_PER_RAD, MM_PER_M, MS_PER_S, STANDARD_GRAVITY
from ..io.project import Project
from ..report.isolator_type_tables import temperature_table
from ..report.tables import harmonic_tables, modal_tables, random_tables, static_tables
from .formatting import fmt_num, noise_floor
from .panels_model import Panel, fill_limit_table
from .plots import group_close
from .widgets import AXIS_COLORS, CopyTable, ErrorLabel, NoteLabel, NumberField, PlotView, form

__all__ = ["ResultsPanel", "SummaryPanel", "ModalPanel", "StaticPanel", "HarmonicPanel", "RandomPanel",
           "TransmissibilityPanel", "conclusion", "last_valid_notice"]

AXES = ("x", "y", "z")


def combo(items, parent=None) -> QComboBox:
    c = QComboBox(parent)
    for item in items:
        if isinstance(item, tuple):
            c.addItem(item[1], item[0])
        else:
            c.addItem(str(item), item)
    return c


def last_valid_notice(document) -> str:
    """The sentence a result page shows while typed values are rejected ('' when none)."""
    rejected = document.rejected
    if not rejected:
        return ""
    first = next(iter(rejected.values()))
    more = f" (and {len(rejected) - 1} more)" if len(rejected) > 1 else ""
    return (f"These results are for the last valid design: a typed value was not applied — {first}{more}. "
            "Correct it (or press Escape in the table) to update them.")


def conclusion(checks) -> str:
    """One line: every limit met, or which ones fail."""
    if not checks:
        return "No limits are set (Limits and objective page)."
    failed = [c.label for c in checks if not bool(np.all(c.ok))]
    if not failed:
        return f"Conclusion: all {len(checks)} limits are met."
    return f"Conclusion: {len(failed)} of {len(checks)} limits violated — {', '.join(failed)}."


class ResultsPanel(Panel):
    """Base: a status line, the last-valid-design notice and :meth:`update_results`."""

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.status = ErrorLabel()
        self.layout_.addWidget(self.status)
        self.notice = NoteLabel()
        self.layout_.addWidget(self.notice)
        self.temperature_box = QWidget()
        row = QHBoxLayout(self.temperature_box)
        row.setContentsMargins(0, 0, 0, 0)
        row.addWidget(QLabel("Operating temperature:"))
        self.temperature = QComboBox()
        self.temperature.setToolTip("The project is analysed at each of its operating temperatures "
                                    "(analysis.temperatures_c); the pages show one of them")
        self.temperature.activated.connect(lambda i: self.document.set_display_temperature(i))
        row.addWidget(self.temperature)
        row.addStretch(1)
        self.temperature_box.hide()
        self.layout_.addWidget(self.temperature_box)
        self._stale = True
        document.results_ready.connect(self._results_ready)
        document.units_changed.connect(self._results_ready)
        document.display_temperature_changed.connect(self._results_ready)
        document.rejected_changed.connect(self._show_notice)

    def _show_notice(self):
        text = last_valid_notice(self.document)
        self.notice.show_problems([text] if text else [])

    def _results_ready(self):
        if self.isVisible():
            self.update_results()
        else:
            self._stale = True

    def showEvent(self, event):
        super().showEvent(event)
        if self._stale:
            self.update_results()

    def update_results(self):
        self._stale = False
        self._show_notice()
        res = self.document.results
        if res is None and self.document.analysis_pending:
            self.status.show_problems([])
            self.notice.show_problems(["Analysing the design (shock load cases or several temperatures take a "
                                       "moment)…"])
            self.clear_results()
            return
        if res is None or not res.ok:
            self.status.show_problems([res.error if res is not None else "no analysis yet"])
            self.clear_results()
            return
        self._show_temperature(res)
        self.status.show_problems([])
        self.show_results(self.document.shown_results)

    def _show_temperature(self, res):
        """With several operating temperatures a selector picks the one shown; the limits hold at all."""
        temps = res.temperatures_c
        self.temperature_box.setVisible(len(temps) > 1)
        if len(temps) < 2:
            return
        items = [f"{t:g} °C" + (" (first)" if i == 0 else "") for i, t in enumerate(temps)]
        if items != [self.temperature.itemText(i) for i in range(self.temperature.count())]:
            self.temperature.blockSignals(True)
            self.temperature.clear()
            self.temperature.addItems(items)
            self.temperature.blockSignals(False)
        index = min(self.document.display_temperature, len(temps) - 1)
        if self.temperature.currentIndex() != index:
            self.temperature.blockSignals(True)
            self.temperature.setCurrentIndex(index)
            self.temperature.blockSignals(False)
        others = ", ".join(f"{t:g}" for t in temps)
        which = "the first of the operating temperatures" if index == 0 else "one of the operating temperatures"
        text = (f"Results at {temps[index]:g} °C, {which} ({others} °C); the limits are checked at all of them.")
        self.notice.show_problems([t for t in (last_valid_notice(self.document), text) if t])

    def clear_results(self):  # pragma: no cover - overridden
        pass

    def show_results(self, res):  # pragma: no cover - overridden
        pass

    @property
    def units(self):
        return self.document.units

    def project_of(self, res) -> Project:
        """The project the results belong to (the last valid design)."""
        return Project(res.model, None)

    def point_names(self):
        res = self.document.shown_results
        return list(res.analysis.point_names) if res is not None and res.ok else []

    @staticmethod
    def _reset_combo(box: QComboBox, names):
        current = box.currentText()
        if [box.itemText(i) for i in range(box.count())] == list(names):
            return
        box.blockSignals(True)
        box.clear()
        box.addItems(names)
        if current in names:
            box.setCurrentText(current)
        box.blockSignals(False)

    def _natural_frequency_lines(self, plot: PlotView, freqs, f_lo, f_hi, labelled=True, position=0.97):
        """Dotted lines at the natural frequencies; close ones share one label (no overlap)."""
        shown = [(k, f) for k, f in enumerate(freqs) if f_lo <= f <= f_hi]
        if not shown:
            return
        decades = max(math.log10(f_hi / f_lo), 0.1) if f_lo > 0 else 1.0
        ratio = 10 ** (0.025 * decades)  # labels closer than 2.5 % of the axis would overlap
        values = [f for _, f in shown]
        for group in group_close(values, ratio):
            names = ", ".join(f"f{shown[i][0] + 1}" for i in group)
            for n, i in enumerate(group):
                plot.add_vline(values[i], names if labelled and n == 0 else "", position=position)


# ---------------------------------------------------------------------------------------
class SummaryPanel(ResultsPanel):
    title = "Results summary"
    intro = "The analysis of the current design, recomputed after every valid edit."

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.text = QLabel()
        self.text.setWordWrap(True)
        self.add(self.text)
        self.verdict = QLabel()
        self.verdict.setWordWrap(True)
        self.add(self.verdict)
        self.warnings = NoteLabel()
        self.add(self.warnings)
        box = QGroupBox("Key results")
        lay = QVBoxLayout(box)
        self.key = CopyTable()
        self.key.setMinimumHeight(200)
        lay.addWidget(self.key)
        self.add(box, 2)
        box = QGroupBox("Limits")
        lay = QVBoxLayout(box)
        self.limits = CopyTable()
        self.limits.setMinimumHeight(130)
        lay.addWidget(self.limits)
        self.add(box, 1)
        self.temperatures_box = QGroupBox("Results at each operating temperature")
        lay = QVBoxLayout(self.temperatures_box)
        self.temperatures = CopyTable()
        self.temperatures.setMinimumHeight(110)
        lay.addWidget(self.temperatures)
        self.temperatures_box.hide()
        self.add(self.temperatures_box, 1)

    def clear_results(self):
        self.text.setText("")
        self.verdict.setText("")
        res = self.document.shown_results
        self.warnings.show_problems([w.text for w in res.warnings] if res is not None else [])
        self.key.fill(["Result"], [])
        fill_limit_table(self.limits, res, self.units)

    def show_results(self, res):
        a = res.analysis
        system = a.system
        u = self.units
        mass_unit, mass_f = u.symbol("mass"), u.factor("mass")
        self.text.setText(
            f"{len(system.isolators)} isolators, mass {fmt_num(system.body.mass_kg * mass_f)} {mass_unit}, "
            f"{len(a.point_names)} reported points ({', '.join(a.point_names)}); analysed in "
            f"{res.elapsed_s * MS_PER_S:.0f} ms.")
        bad = any(not bool(np.all(c.ok)) for c in res.limits)
        color = "#c62828" if bad else ("#2e7d32" if res.limits else "#444")
        self.verdict.setStyleSheet(f"font-weight: bold; color: {color};")
        self.verdict.setText(conclusion(res.limits))
        self.warnings.show_problems([w.text for w in res.warnings])
        self.key.fill(["Result", "Unit", "Value", "Detail"], self.key_rows(res))
        fill_limit_table(self.limits, res, u)
        every = self.document.results  # by_temperature is held by the first temperature's result
        table = temperature_table(every.analysis) if every is not None and every.ok else None
        self.temperatures_box.setVisible(table is not None)
        if table is not None:
            self.temperatures.show_table(table, u)
            self.temperatures.show_rows(len(table.rows))

    def key_rows(self, res) -> list:
        a = res.analysis
        system = a.system
        length, lf = self.units.for_unit("mm")
        rows = []
        for i, f in enumerate(a.modal.frequencies_hz):
            ke = a.modal.kinetic_energy_fraction[i]
            rows.append([f"natural frequency f{i + 1}", "Hz", f"{f:.4f}",
                         f"mostly {DOF_NAMES[int(np.argmax(ke))]} ({100 * np.max(ke):.0f} % of the kinetic energy)"])
        st = a.static
        d = np.abs(st.isolator_deflection_m) * MM_PER_M
        i, k = np.unravel_index(int(np.argmax(d)), d.shape)
        rows.append(["largest static isolator deflection", length, fmt_num(d[i, k] * lf),
                     f"{system.isolators[i].name}, along {AXES[k]}"])
        rot = st.rotation_rad * DEG_PER_RAD
        z = noise_floor("deg")
        rows.append(["static body rotation", "deg", fmt_num(np.max(np.abs(rot)), zero=z),
                     "about x, y, z: " + ", ".join(fmt_num(v, ".3g", zero=z) for v in rot)])
        if a.harmonic is not None:
            h = a.harmonic
            for p, name in enumerate(a.point_names):
                t, k = np.unravel_index(int(np.argmax(h.acceleration_g[:, p, :])), h.acceleration_g[:, p, :].shape)
                rows.append([f"harmonic acceleration at {name} (largest tone)", "g",
                             fmt_num(h.acceleration_g[t, p, k]), f"{h.frequencies_hz[t]:g} Hz, along {AXES[k]}"])
                rows.append([f"harmonic acceleration at {name} (sum over tones)", "g",
                             fmt_num(np.max(h.acceleration_sum_g[p])),
                             "x, y, z: " + ", ".join(fmt_num(v, ".4g") for v in h.acceleration_sum_g[p])])
        if a.random is not None:
            r = a.random
            rows.append(["random input (each excited axis)", "g-rms", fmt_num(r.input_grms),
                         "axes " + ", ".join(AXES[k] for k in range(3) if r.excited_axes[k])])
            perf = r.isolation_performance_pct
            for p, name in enumerate(a.point_names):
                rows.append([f"random acceleration at {name}", "g-rms", fmt_num(np.max(r.acceleration_grms[p])),
                             "x, y, z: " + ", ".join(fmt_num(v, ".4g") for v in r.acceleration_grms[p])])
                rows.append([f"isolation performance at {name} (Eq. 74)", "%", fmt_num(perf[p], ".4g"), ""])
        return rows


# ---------------------------------------------------------------------------------------
class ModalPanel(ResultsPanel):
    title = "Modal analysis"
    intro = ("Natural frequencies and the kinetic-energy distribution of each mode over the six degrees of "
             "freedom (the decoupling table). Select a mode to animate it in the layout views.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.table = CopyTable()
        self.table.setSelectionBehavior(CopyTable.SelectionBehavior.SelectRows)
        self.table.setMinimumHeight(200)
        self.table.itemSelectionChanged.connect(self._selected)
        self.add(self.table)
        row = QHBoxLayout()
        row.addWidget(QLabel("Mode:"))
        self.mode_combo = combo([])
        self.mode_combo.setMinimumWidth(150)
        self.mode_combo.activated.connect(lambda i: self.document.set_display_mode(int(self.mode_combo.itemData(i))))
        row.addWidget(self.mode_combo)
        row.addStretch(1)
        self.layout_.addLayout(row)
        self.energy_plot = PlotView("Kinetic energy distribution", "degree of freedom", "share [%]")
        self.energy_plot.plot.getAxis("bottom").setTicks([list(enumerate(DOF_NAMES))])
        self.energy_plot.plot.setYRange(0, 100)
        self.energy_plot.plot.setXRange(-0.6, 5.6)
        self.bars = pg.BarGraphItem(x=np.arange(6), height=np.zeros(6), width=0.6, brush="#1f77b4")
        self.energy_plot.plot.addItem(self.bars)
        self.add(self.energy_plot, 1)
        document.display_mode_changed.connect(self._mode_changed)

    def clear_results(self):
        self.table.fill(["Mode"], [])
        self.mode_combo.clear()
        self.bars.setOpts(height=np.zeros(6))

    def show_results(self, res):
        modal = res.analysis.modal
        table = next(t for t in modal_tables(res.analysis) if t.key == "energy_distribution")
        self.table.blockSignals(True)
        self.table.show_table(table)
        self.table.blockSignals(False)
        self.table.show_rows(len(table.rows))  # all six modes in view
        self.mode_combo.blockSignals(True)
        self.mode_combo.clear()
        self.mode_combo.addItem("none", -1)
        for i, f in enumerate(modal.frequencies_hz):
            self.mode_combo.addItem(f"{i + 1}: {f:.3f} Hz", i)
        self.mode_combo.blockSignals(False)
        self._mode_changed(self.document.display_mode)

    def frequencies(self) -> list[float]:
        """The frequencies shown in the table [Hz]."""
        return [float(self.table.cell_text(r, 1)) for r in range(self.table.rowCount())]

    def _selected(self):
        rows = sorted({i.row() for i in self.table.selectedIndexes()})
        if rows:
            self.document.set_display_mode(rows[0])

    def _mode_changed(self, mode):
        idx = self.mode_combo.findData(mode)
        if idx >= 0:
            self.mode_combo.setCurrentIndex(idx)
        res = self.document.shown_results
        if res is None or not res.ok or mode < 0:
            self.bars.setOpts(height=np.zeros(6))
            self.energy_plot.set_labels(title="Kinetic energy distribution (select a mode)")
            return
        ke = res.analysis.modal.kinetic_energy_fraction[mode] * 100
        self.bars.setOpts(height=ke)
        self.energy_plot.set_labels(
            title=f"Kinetic energy distribution, mode {mode + 1} ({res.analysis.modal.frequencies_hz[mode]:.3f} Hz)")
        selected = {i.row() for i in self.table.selectedIndexes()}
        if 0 <= mode < self.table.rowCount() and mode not in selected:
            self.table.blockSignals(True)
            self.table.selectRow(mode)
            self.table.blockSignals(False)


# ---------------------------------------------------------------------------------------
class StaticPanel(ResultsPanel):
    title = "Static deflection"
    intro = ("Sag under gravity: CG translation and body rotation, and each isolator's deflection and force in "
             "global axes and along its own p, q, r axes. The plot compares the deflections with the limit.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.tabs = QTabWidget()
        self.table = CopyTable()
        self.force_table = CopyTable()
        self.body_table = CopyTable()
        self.tabs.addTab(self.table, "Isolator deflection")
        self.tabs.addTab(self.force_table, "Isolator forces")
        self.tabs.addTab(self.body_table, "Body (CG translation, rotation)")
        self.tabs.setMinimumHeight(170)
        self.add(self.tabs)
        self.plot = PlotView("Isolator static deflection", "isolator", "|deflection| [mm]")
        self.add(self.plot, 1)
        self.bars = {}

    def clear_results(self):
        for t in (self.table, self.force_table, self.body_table):
            t.fill(["Isolator"], [])
        self.clear_results_plot()

    def show_results(self, res):
        a = res.analysis
        st = a.static
        tables = {t.key: t for t in static_tables(self.project_of(res), a)}
        self.table.show_table(tables["static_isolators"], self.units)
        self.force_table.show_table(tables["static_isolator_forces"], self.units)
        self.body_table.show_table(tables["static_body"], self.units)
        self.clear_results_plot()
        length, lf = self.units.for_unit("mm")
        names = [iso.name for iso in a.system.isolators]
        n = len(names)
        x = np.arange(n)
        width = 0.25
        for k, axis in enumerate(AXES):
            h = np.abs(st.isolator_deflection_m[:, k]) * MM_PER_M * lf
            bar = pg.BarGraphItem(x=x + (k - 1) * width, height=h, width=width * 0.95, brush=AXIS_COLORS[k],
                                  name=f"|d{axis}|")
            self.plot.plot.addItem(bar)  # named items join the legend
            self.bars[axis] = bar
        self.plot.plot.getAxis("bottom").setTicks([list(enumerate(names))])
        self.plot.set_labels(y_label=f"|deflection| [{length}]")
        opt = res.model.optimization
        lim = opt.limits.static_deflection_mm if opt is not None else None
        if lim:
            self.plot.add_hline(lim * lf, f"limit {fmt_num(lim * lf)} {length}", label_at="left")
        self.plot.plot.setXRange(-0.7, n - 0.3)
        top = float(np.max(np.abs(st.isolator_deflection_m)) * MM_PER_M * lf)
        self.plot.plot.setYRange(0, max(top, (lim or 0) * lf) * 1.15 or 1.0)

    def clear_results_plot(self):
        self.plot.clear()
        for b in self.bars.values():
            self.plot.plot.removeItem(b)
        self.bars = {}
        self.plot.legend.clear()


# ---------------------------------------------------------------------------------------
class HarmonicPanel(ResultsPanel):
    title = "Harmonic response"
    intro = ("Response amplitude to each sine tone (all excited axes in phase) at every point, the sum over "
             "tones (an upper bound of the combined peak) and the relative motion across each isolator "
             "(sway space). Limits apply to every single tone.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        row = QHBoxLayout()
        row.addWidget(QLabel("Point:"))
        self.point = combo([])
        row.addWidget(self.point)
        row.addWidget(QLabel("Quantity:"))
        self.quantity = combo([("acceleration", "acceleration"), ("displacement", "displacement")])
        row.addWidget(self.quantity)
        row.addStretch(1)
        self.layout_.addLayout(row)
        split = QSplitter(Qt.Orientation.Vertical)
        self.plot = PlotView("Harmonic amplitude per tone", "tone frequency [Hz]", "amplitude [g]",
                             log_x=True, log_y=True)
        split.addWidget(self.plot)
        self.tabs = QTabWidget()
        self.table = CopyTable()
        self.sum_table = CopyTable()
        self.iso_table = CopyTable()
        self.tabs.addTab(self.table, "Points, per tone")
        self.tabs.addTab(self.sum_table, "Points, sum over tones")
        self.tabs.addTab(self.iso_table, "Isolators (relative motion)")
        split.addWidget(self.tabs)
        split.setSizes([320, 240])
        self.add(split, 1)
        self.point.currentIndexChanged.connect(lambda *_: self.redraw_plot())
        self.quantity.currentIndexChanged.connect(lambda *_: self.redraw_plot())

    def clear_results(self):
        self.plot.clear()
        for t in (self.table, self.sum_table, self.iso_table):
            t.fill(["Point"], [])

    def show_results(self, res):
        h = res.analysis.harmonic
        if h is None:
            self.status.show_problems(["the project has no harmonic excitation (Vibration profile ▸ Sine tones)"])
            self.clear_results()
            return
        self._reset_combo(self.point, res.analysis.point_names)
        tables = {t.key: t for t in harmonic_tables(self.project_of(res), res.analysis)}
        self.table.show_table(tables["harmonic_points"], self.units)
        self.sum_table.show_table(tables["harmonic_sum"], self.units)
        self.iso_table.show_table(tables["harmonic_isolators"], self.units)
        self.redraw_plot()

    def redraw_plot(self):
        res = self.document.shown_results
        if res is None or not res.ok or res.analysis.harmonic is None or self.point.currentIndex() < 0:
            self.plot.clear()
            return
        h = res.analysis.harmonic
        p = self.point.currentIndex()
        accel = self.quantity.currentData() == "acceleration"
        unit, scale = ("g", 1.0) if accel else self.units.for_unit("mm")
        f = h.frequencies_hz
        data = h.acceleration_g[:, p, :] if accel else h.displacement_m[:, p, :] * MM_PER_M * scale
        excited = np.array(res.model.excitation.harmonic.axes)
        inp = h.input_acceleration_g if accel else (h.input_acceleration_g * STANDARD_GRAVITY / (2 * np.pi * f) ** 2
                                                     * MM_PER_M * scale)
        order = np.argsort(f)
        self.plot.begin()
        self.plot.add_curve(f"input ({', '.join(excited)})", f[order], inp[order], color="#333", width=1,
                            style=Qt.PenStyle.DotLine, symbol="t")
        for k, axis in enumerate(AXES):
            self.plot.add_curve(f"{axis}", f[order], data[order, k], color=AXIS_COLORS[k], width=1.5, symbol="o")
        opt = res.model.optimization
        lim = None
        if opt is not None:
            lim = opt.limits.harmonic_acceleration_g if accel else opt.limits.harmonic_displacement_mm
        if lim:
            shown = lim if accel else lim * scale
            self.plot.add_hline(shown, f"limit {fmt_num(shown)} {unit}")
        fr = res.analysis.modal.frequencies_hz
        self._natural_frequency_lines(self.plot, fr, min(f.min(), fr.min()) / 1.2, max(f.max(), fr.max()) * 1.2)
        self.plot.end()
        self.plot.set_labels(title=f"Harmonic {'acceleration' if accel else 'displacement'} amplitude at "
                                   f"{self.point.currentText()}", y_label=f"amplitude [{unit}]")
        self.plot.autorange()


# ---------------------------------------------------------------------------------------
class RandomPanel(ResultsPanel):
    title = "Random response"
    intro = ("Response PSD and RMS at every point for the base acceleration PSD (displacement PSD = acceleration "
             "PSD · (g₀/ω²)²), the isolation performance of thesis Eq. 74 and the RMS relative motion across "
             "each isolator.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        row = QHBoxLayout()
        row.addWidget(QLabel("Point:"))
        self.point = combo([])
        row.addWidget(self.point)
        row.addWidget(QLabel("Axis:"))
        self.axis = combo([("all", "x, y, z"), (0, "x"), (1, "y"), (2, "z")])
        row.addWidget(self.axis)
        row.addWidget(QLabel("Quantity:"))
        self.quantity = combo([("acceleration", "acceleration PSD"), ("displacement", "displacement PSD")])
        row.addWidget(self.quantity)
        row.addStretch(1)
        self.layout_.addLayout(row)
        split = QSplitter(Qt.Orientation.Vertical)
        self.plot = PlotView("Response PSD", "frequency [Hz]", "PSD [g²/Hz]", log_x=True, log_y=True, scales=True,
                             power=True)
        self.plot.scale_changed.connect(lambda *_: self.redraw_plot())
        split.addWidget(self.plot)
        self.tabs = QTabWidget()
        self.table = CopyTable()
        self.iso_table = CopyTable()
        self.tabs.addTab(self.table, "Points")
        self.tabs.addTab(self.iso_table, "Isolators (relative motion)")
        split.addWidget(self.tabs)
        split.setSizes([340, 200])
        self.add(split, 1)
        for c in (self.point, self.axis, self.quantity):
            c.currentIndexChanged.connect(lambda *_: self.redraw_plot())

    def clear_results(self):
        self.plot.clear()
        self.table.fill(["Point"], [])
        self.iso_table.fill(["Isolator"], [])

    def show_results(self, res):
        r = res.analysis.random
        if r is None:
            self.status.show_problems(["the project has no random excitation (Vibration profile ▸ Random PSD)"])
            self.clear_results()
            return
        self._reset_combo(self.point, res.analysis.point_names)
        tables = {t.key: t for t in random_tables(self.project_of(res), res.analysis)}
        self.table.show_table(tables["random_points"], self.units)
        self.iso_table.show_table(tables["random_isolators"], self.units)
        self.redraw_plot()

    def redraw_plot(self):
        res = self.document.shown_results
        if res is None or not res.ok or res.analysis.random is None or self.point.currentIndex() < 0:
            self.plot.clear()
            return
        r = res.analysis.random
        p = self.point.currentIndex()
        accel = self.quantity.currentData() == "acceleration"
        f = r.frequencies_hz
        axes = range(3) if self.axis.currentData() == "all" else [int(self.axis.currentData())]
        length, lf = self.units.for_unit("mm")
        unit = "g²/Hz" if accel else f"{length}²/Hz"
        pv = self.plot
        pv.begin()
        w2 = (2 * np.pi * f) ** 2
        inp = r.input_psd_g2_per_hz if accel else r.input_psd_g2_per_hz * (STANDARD_GRAVITY / w2) ** 2 * (
            MM_PER_M * lf) ** 2
        pv.add_curve("input PSD", f, pv.y_values(inp), color="#333", width=1.5, style=Qt.PenStyle.DashLine)
        shown = []
        for k in axes:
            if accel:
                y = r.acceleration_psd_g2_per_hz[:, p, k]
                rms = f"{r.acceleration_grms[p, k]:.3g} g-rms"
            else:
                y = r.displacement_psd_m2_per_hz[:, p, k] * (MM_PER_M * lf) ** 2
                rms = f"{r.displacement_rms_m[p, k] * MM_PER_M * lf:.3g} {length}-rms"
            y = pv.y_values(y)
            shown.append(y)
            pv.add_curve(AXES[k], f, y, color=AXIS_COLORS[k], label=f"{AXES[k]} ({rms})")
            if len(axes) == 1:
                pv.mark_peak(AXES[k], f, y, AXIS_COLORS[k], pv.y_unit(unit))
        opt = res.model.optimization
        if accel and opt is not None and opt.limits.psd_envelope_g2_per_hz:
            env = np.array(opt.limits.psd_envelope_g2_per_hz)
            pv.add_curve("envelope limit", env[:, 0], pv.y_values(env[:, 1]), color="#c62828", width=1.5,
                         style=Qt.PenStyle.DashDotLine)
        self._natural_frequency_lines(pv, res.analysis.modal.frequencies_hz, f[0], f[-1], labelled=False)
        pv.end()
        pv.set_labels(title=f"Response {'acceleration' if accel else 'displacement'} PSD at "
                            f"{self.point.currentText()}", y_label=f"PSD [{pv.y_unit(unit)}]")
        pv.clip_range(shown, floor_of=[pv.y_values(inp)])


# ---------------------------------------------------------------------------------------
class TransmissibilityPanel(ResultsPanel):
    title = "Transmissibility"
    intro = ("|T_ij(f)|: response of a point along output axis i per unit base motion along input axis j (the "
             "same for displacement and acceleration). Solid: the direct term (i = j); dashed: cross terms, which "
             "never set the scale. Dotted lines mark the natural frequencies.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        box = QWidget()
        f = form(box)
        f.setContentsMargins(0, 0, 0, 0)
        rng = QHBoxLayout()
        self.f_min = NumberField(document, ("analysis", "frequency_range_hz", 0), "Hz", label="Lowest frequency",
                                 text="Edit frequency range")
        self.f_max = NumberField(document, ("analysis", "frequency_range_hz", 1), "Hz", label="Highest frequency",
                                 text="Edit frequency range")
        rng.addWidget(QLabel("from"))
        rng.addWidget(self.f_min)
        rng.addWidget(QLabel("to"))
        rng.addWidget(self.f_max)
        rng.addStretch(1)
        f.addRow("Frequency range", rng)
        self.add(box)
        row = QHBoxLayout()
        row.addWidget(QLabel("Point:"))
        self.point = combo([])
        row.addWidget(self.point)
        row.addWidget(QLabel("Input axis:"))
        self.input_axis = combo([(0, "x"), (1, "y"), (2, "z")])
        self.input_axis.setCurrentIndex(1)
        row.addWidget(self.input_axis)
        row.addWidget(QLabel("Output axis:"))
        self.output_axis = combo([("all", "x, y, z"), (0, "x"), (1, "y"), (2, "z")])
        row.addWidget(self.output_axis)
        row.addStretch(1)
        self.layout_.addLayout(row)
        self.plot = PlotView("Transmissibility", "frequency [Hz]", "|T| [-]", log_x=True, log_y=True, scales=True)
        self.plot.scale_changed.connect(lambda *_: self.redraw_plot())
        self.add(self.plot, 1)
        self.peaks: dict[str, str] = {}
        for c in (self.point, self.input_axis, self.output_axis):
            c.currentIndexChanged.connect(lambda *_: self.redraw_plot())

    def clear_results(self):
        self.plot.clear()

    def show_results(self, res):
        self._reset_combo(self.point, res.analysis.point_names)
        self.redraw_plot()

    def redraw_plot(self):
        res = self.document.shown_results
        if res is None or not res.ok or self.point.currentIndex() < 0:
            self.plot.clear()
            return
        p = self.point.currentIndex()
        j = int(self.input_axis.currentData())
        outs = range(3) if self.output_axis.currentData() == "all" else [int(self.output_axis.currentData())]
        f = res.frequencies_hz
        pv = self.plot
        pv.begin()
        direct, cross = [], []
        self.peaks = {}
        for i in outs:
            name = f"T{AXES[i]}{AXES[j]}"
            y = pv.y_values(np.abs(res.transmissibility[:, p, i, j]))
            if i == j:
                pv.add_curve(name, f, y, color=AXIS_COLORS[i], width=2.5)
                direct.append(y)
            else:
                pv.add_curve(name, f, y, color=AXIS_COLORS[i], width=1.3, style=Qt.PenStyle.DashLine)
                cross.append(y)
            if i == j or len(outs) == 1:
                marked = pv.mark_peak(name, f, y, AXIS_COLORS[i], pv.y_unit("-") if pv.scale == "db" else "")
                if marked:
                    self.peaks[name] = marked[1]
        # labels at the bottom: at the natural frequencies the curves are high, the peak labels on top
        self._natural_frequency_lines(pv, res.analysis.modal.frequencies_hz, f[0], f[-1], position=0.03)
        pv.end()
        kind = "direct (solid) and cross terms (dashed)" if len(outs) > 1 else (
            "direct term" if outs[0] == j else "cross term")
        pv.set_labels(title=f"Transmissibility at {self.point.currentText()}, input {AXES[j]}: {kind}",
                      y_label=f"|T| [{pv.y_unit('-')}]")
        # the direct term sets the scale; cross terms may extend it only so far below its peak
        pv.clip_range(direct or cross, floor_of=cross if direct else None)
