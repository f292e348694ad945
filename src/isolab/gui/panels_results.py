"""Result panels: modal, static, harmonic, random and transmissibility.

Each panel redraws from :attr:`ProjectDocument.results` when they change (and only
while it is visible; a hidden panel catches up when it is shown). Tables copy to the
clipboard, plots have a crosshair readout and export their data.
"""

from __future__ import annotations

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
from ..core.model import STANDARD_GRAVITY
from .panels_model import Panel, fill_limit_table
from .widgets import AXIS_COLORS, CopyTable, ErrorLabel, NumberField, PlotView, fmt_num, form

__all__ = ["ResultsPanel", "SummaryPanel", "ModalPanel", "StaticPanel", "HarmonicPanel", "RandomPanel",
           "TransmissibilityPanel"]

AXES = ("x", "y", "z")


def combo(items, parent=None) -> QComboBox:
    c = QComboBox(parent)
    for item in items:
        if isinstance(item, tuple):
            c.addItem(item[1], item[0])
        else:
            c.addItem(str(item), item)
    return c


class ResultsPanel(Panel):
    """Base: an error line and :meth:`update_results` called when results change."""

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.status = ErrorLabel()
        self.layout_.addWidget(self.status)
        self._stale = True
        document.results_ready.connect(self._results_ready)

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
        res = self.document.results
        if res is None or not res.ok:
            self.status.show_problems([res.error if res is not None else "no analysis yet"])
            self.clear_results()
            return
        self.status.show_problems([])
        self.show_results(res)

    def clear_results(self):  # pragma: no cover - overridden
        pass

    def show_results(self, res):  # pragma: no cover - overridden
        pass

    def point_names(self):
        res = self.document.results
        return list(res.analysis.point_names) if res is not None and res.ok else []

    @staticmethod
    def _reset_combo(box: QComboBox, names):
        current = box.currentText()
        box.blockSignals(True)
        box.clear()
        box.addItems(names)
        if current in names:
            box.setCurrentText(current)
        box.blockSignals(False)


# ---------------------------------------------------------------------------------------
class SummaryPanel(ResultsPanel):
    title = "Results summary"
    intro = "The analysis of the current design, recomputed after every valid edit."

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.text = QLabel()
        self.text.setWordWrap(True)
        self.add(self.text)
        box = QGroupBox("Key results")
        lay = QVBoxLayout(box)
        self.key = CopyTable()
        self.key.setMinimumHeight(260)
        lay.addWidget(self.key)
        self.add(box, 2)
        box = QGroupBox("Limits")
        lay = QVBoxLayout(box)
        self.limits = CopyTable()
        self.limits.setMinimumHeight(150)
        lay.addWidget(self.limits)
        self.add(box, 1)

    def clear_results(self):
        self.text.setText("")
        self.key.fill(["Result"], [])
        fill_limit_table(self.limits, self.document.results)

    def show_results(self, res):
        a = res.analysis
        system = a.system
        self.text.setText(
            f"{len(system.isolators)} isolators, mass {system.body.mass_kg:g} kg, {len(a.point_names)} reported "
            f"points ({', '.join(a.point_names)}); analysed in {res.elapsed_s * 1e3:.0f} ms.")
        rows = []
        for i, f in enumerate(a.modal.frequencies_hz):
            ke = a.modal.kinetic_energy_fraction[i]
            rows.append([f"natural frequency f{i + 1}", "Hz", f"{f:.4f}",
                         f"mostly {DOF_NAMES[int(np.argmax(ke))]} ({100 * np.max(ke):.0f} % of the kinetic energy)"])
        st = a.static
        d = np.abs(st.isolator_deflection_m) * 1e3
        i, k = np.unravel_index(int(np.argmax(d)), d.shape)
        rows.append(["largest static isolator deflection", "mm", fmt_num(d[i, k]),
                     f"{system.isolators[i].name}, along {AXES[k]}"])
        rot = np.degrees(st.rotation_rad)
        rows.append(["static body rotation", "deg", fmt_num(np.max(np.abs(rot))),
                     "about x, y, z: " + ", ".join(fmt_num(v, ".3g") for v in rot)])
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
        self.key.fill(["Result", "Unit", "Value", "Detail"], rows)
        fill_limit_table(self.limits, res)


# ---------------------------------------------------------------------------------------
class ModalPanel(ResultsPanel):
    title = "Modal analysis"
    intro = ("Natural frequencies and the kinetic-energy distribution of each mode over the six degrees of "
             "freedom (the decoupling table). Select a mode to animate it in the layout view.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.table = CopyTable()
        self.table.setSelectionBehavior(CopyTable.SelectionBehavior.SelectRows)
        self.table.setMinimumHeight(210)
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
        headers = ["Mode", "f [Hz]"] + [f"KE {d} [%]" for d in DOF_NAMES] + ["dominant"]
        rows = []
        for i, f in enumerate(modal.frequencies_hz):
            ke = modal.kinetic_energy_fraction[i] * 100
            rows.append([str(i + 1), f"{f:.4f}"] + [f"{v:.1f}" for v in ke] + [DOF_NAMES[int(np.argmax(ke))]])
        self.table.blockSignals(True)
        self.table.fill(headers, rows)
        self.table.blockSignals(False)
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
        res = self.document.results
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
        self.body = QLabel()
        self.add(self.body)
        self.table = CopyTable()
        self.table.setMinimumHeight(150)
        self.add(self.table)
        self.plot = PlotView("Isolator static deflection", "isolator", "|deflection| [mm]")
        self.add(self.plot, 1)
        self.bars = {}

    def clear_results(self):
        self.body.setText("")
        self.table.fill(["Isolator"], [])
        self.clear_results_plot()

    def show_results(self, res):
        a = res.analysis
        st = a.static
        t = st.cg_translation_m * 1e3
        r = np.degrees(st.rotation_rad)
        self.body.setText(
            f"CG translation [mm]: x {fmt_num(t[0])}, y {fmt_num(t[1])}, z {fmt_num(t[2])}     "
            f"rotation [deg]: rx {fmt_num(r[0])}, ry {fmt_num(r[1])}, rz {fmt_num(r[2])}")
        headers = (["Isolator"] + [f"d{c} [mm]" for c in AXES] + [f"d{c} [mm]" for c in "pqr"]
                   + [f"F{c} [N]" for c in AXES] + [f"F{c} [N]" for c in "pqr"])
        rows = []
        for i, iso in enumerate(a.system.isolators):
            rows.append([iso.name]
                        + [fmt_num(v) for v in st.isolator_deflection_m[i] * 1e3]
                        + [fmt_num(v) for v in st.isolator_deflection_local_m[i] * 1e3]
                        + [fmt_num(v) for v in st.isolator_force_n[i]]
                        + [fmt_num(v) for v in st.isolator_force_local_n[i]])
        self.table.fill(headers, rows)
        self.clear_results_plot()
        names = [iso.name for iso in a.system.isolators]
        n = len(names)
        x = np.arange(n)
        width = 0.25
        for k, axis in enumerate(AXES):
            h = np.abs(st.isolator_deflection_m[:, k]) * 1e3
            bar = pg.BarGraphItem(x=x + (k - 1) * width, height=h, width=width * 0.95, brush=AXIS_COLORS[k],
                                  name=f"|d{axis}|")
            self.plot.plot.addItem(bar)  # named items join the legend
            self.bars[axis] = bar
        self.plot.plot.getAxis("bottom").setTicks([list(enumerate(names))])
        opt = res.model.optimization
        lim = opt.limits.static_deflection_mm if opt is not None else None
        if lim:
            self.plot.add_hline(lim, f"limit {lim:g} mm")
        self.plot.plot.setXRange(-0.7, n - 0.3)
        top = float(np.max(np.abs(st.isolator_deflection_m)) * 1e3)
        self.plot.plot.setYRange(0, max(top, lim or 0) * 1.15 or 1.0)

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
        self.quantity = combo([("acceleration", "acceleration [g]"), ("displacement", "displacement [mm]")])
        row.addWidget(self.quantity)
        row.addStretch(1)
        self.layout_.addLayout(row)
        split = QSplitter(Qt.Orientation.Vertical)
        self.plot = PlotView("Harmonic amplitude per tone", "tone frequency [Hz]", "amplitude [g]",
                             log_x=True, log_y=True)
        split.addWidget(self.plot)
        self.tabs = QTabWidget()
        self.table = CopyTable()
        self.iso_table = CopyTable()
        self.tabs.addTab(self.table, "Points")
        self.tabs.addTab(self.iso_table, "Isolators (relative motion)")
        split.addWidget(self.tabs)
        split.setSizes([320, 260])
        self.add(split, 1)
        self.point.currentIndexChanged.connect(lambda *_: self.redraw_plot())
        self.quantity.currentIndexChanged.connect(lambda *_: self.redraw_plot())

    def clear_results(self):
        self.plot.clear()
        self.table.fill(["Point"], [])
        self.iso_table.fill(["Isolator"], [])

    def show_results(self, res):
        h = res.analysis.harmonic
        if h is None:
            self.status.show_problems(["the project has no harmonic excitation (Vibration profile ▸ Harmonic)"])
            self.clear_results()
            return
        names = res.analysis.point_names
        self._reset_combo(self.point, names)
        headers = ["Point", "Tone [Hz]", "Input [g]"] + [f"a{c} [g]" for c in AXES] + [f"d{c} [mm]" for c in AXES]
        rows = []
        for p, name in enumerate(names):
            for t, f in enumerate(h.frequencies_hz):
                rows.append([name, f"{f:g}", fmt_num(h.input_acceleration_g[t])]
                            + [fmt_num(v) for v in h.acceleration_g[t, p]]
                            + [fmt_num(v) for v in h.displacement_m[t, p] * 1e3])
            rows.append([name, "sum", ""] + [fmt_num(v) for v in h.acceleration_sum_g[p]]
                        + [fmt_num(v) for v in h.displacement_sum_m[p] * 1e3])
        self.table.fill(headers, rows)
        iso_headers = ["Isolator", "Tone [Hz]"] + [f"δ{c} [mm]" for c in AXES] + [f"F{c} [N]" for c in AXES]
        rows = []
        for i, iso in enumerate(res.analysis.system.isolators):
            for t, f in enumerate(h.frequencies_hz):
                rows.append([iso.name, f"{f:g}"] + [fmt_num(v) for v in h.isolator_deflection_m[t, i] * 1e3]
                            + [fmt_num(v) for v in h.isolator_force_n[t, i]])
        self.iso_table.fill(iso_headers, rows)
        self.redraw_plot()

    def redraw_plot(self):
        res = self.document.results
        self.plot.clear()
        if res is None or not res.ok or res.analysis.harmonic is None or self.point.currentIndex() < 0:
            return
        h = res.analysis.harmonic
        p = self.point.currentIndex()
        accel = self.quantity.currentData() == "acceleration"
        unit = "g" if accel else "mm"
        f = h.frequencies_hz
        data = h.acceleration_g[:, p, :] if accel else h.displacement_m[:, p, :] * 1e3
        excited = np.array(res.model.excitation.harmonic.axes)
        inp = h.input_acceleration_g if accel else h.input_acceleration_g * STANDARD_GRAVITY / (2 * np.pi * f) ** 2 * 1e3
        order = np.argsort(f)
        self.plot.add_curve(f"input ({', '.join(excited)})", f[order], inp[order], color="#333", width=1,
                            style=Qt.PenStyle.DotLine, symbol="t")
        for k, axis in enumerate(AXES):
            self.plot.add_curve(f"{axis}", f[order], data[order, k], color=AXIS_COLORS[k], width=1.5, symbol="o")
        opt = res.model.optimization
        lim = None
        if opt is not None:
            lim = opt.limits.harmonic_acceleration_g if accel else opt.limits.harmonic_displacement_mm
        if lim:
            self.plot.add_hline(lim, f"limit {lim:g} {unit}")
        for i, fn in enumerate(res.analysis.modal.frequencies_hz):
            self.plot.add_vline(fn, f"f{i + 1}" if i in (0, 5) else "")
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
        self.quantity = combo([("acceleration", "acceleration PSD [g²/Hz]"),
                               ("displacement", "displacement PSD [mm²/Hz]")])
        row.addWidget(self.quantity)
        row.addStretch(1)
        self.layout_.addLayout(row)
        split = QSplitter(Qt.Orientation.Vertical)
        self.plot = PlotView("Response PSD", "frequency [Hz]", "PSD [g²/Hz]", log_x=True, log_y=True)
        split.addWidget(self.plot)
        self.tabs = QTabWidget()
        self.table = CopyTable()
        self.iso_table = CopyTable()
        self.tabs.addTab(self.table, "Points")
        self.tabs.addTab(self.iso_table, "Isolators (relative motion)")
        split.addWidget(self.tabs)
        split.setSizes([340, 220])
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
            self.status.show_problems(["the project has no random excitation (Vibration profile ▸ Random)"])
            self.clear_results()
            return
        names = res.analysis.point_names
        self._reset_combo(self.point, names)
        headers = (["Point"] + [f"a{c} [g-rms]" for c in AXES] + [f"d{c} [mm-rms]" for c in AXES]
                   + ["performance [%]"])
        perf = r.isolation_performance_pct
        rows = [[n] + [fmt_num(v) for v in r.acceleration_grms[p]] + [fmt_num(v) for v in r.displacement_rms_m[p] * 1e3]
                + [fmt_num(perf[p], ".4g")] for p, n in enumerate(names)]
        rows.append(["input"] + [fmt_num(r.input_grms) if e else "0" for e in r.excited_axes] + ["", "", "", ""])
        self.table.fill(headers, rows)
        iso_headers = (["Isolator"] + [f"δ{c} rms [mm]" for c in AXES] + [f"δ{c} 3σ [mm]" for c in AXES]
                       + [f"F{c} rms [N]" for c in AXES])
        rows = []
        for i, iso in enumerate(res.analysis.system.isolators):
            d = r.isolator_deflection_rms_m[i] * 1e3
            rows.append([iso.name] + [fmt_num(v) for v in d] + [fmt_num(3 * v) for v in d]
                        + [fmt_num(v) for v in r.isolator_force_rms_n[i]])
        self.iso_table.fill(iso_headers, rows)
        self.redraw_plot()

    def redraw_plot(self):
        res = self.document.results
        self.plot.clear()
        if res is None or not res.ok or res.analysis.random is None or self.point.currentIndex() < 0:
            return
        r = res.analysis.random
        p = self.point.currentIndex()
        accel = self.quantity.currentData() == "acceleration"
        f = r.frequencies_hz
        axes = range(3) if self.axis.currentData() == "all" else [int(self.axis.currentData())]
        unit = "g²/Hz" if accel else "mm²/Hz"
        if accel:
            self.plot.add_curve("input PSD", f, r.input_psd_g2_per_hz, color="#333", width=1.5,
                                style=Qt.PenStyle.DashLine)
        else:
            w2 = (2 * np.pi * f) ** 2
            self.plot.add_curve("input PSD", f, r.input_psd_g2_per_hz * (STANDARD_GRAVITY / w2) ** 2 * 1e6,
                                color="#333", width=1.5, style=Qt.PenStyle.DashLine)
        for k in axes:
            if accel:
                y = r.acceleration_psd_g2_per_hz[:, p, k]
                rms = f"{r.acceleration_grms[p, k]:.3g} g-rms"
            else:
                y = r.displacement_psd_m2_per_hz[:, p, k] * 1e6
                rms = f"{r.displacement_rms_m[p, k] * 1e3:.3g} mm-rms"
            self.plot.add_curve(f"{AXES[k]} ({rms})", f, y, color=AXIS_COLORS[k])
        opt = res.model.optimization
        if accel and opt is not None and opt.limits.psd_envelope_g2_per_hz:
            env = np.array(opt.limits.psd_envelope_g2_per_hz)
            self.plot.add_curve("envelope limit", env[:, 0], env[:, 1], color="#c62828", width=1.5,
                                style=Qt.PenStyle.DashDotLine)
        for i, fn in enumerate(res.analysis.modal.frequencies_hz):
            if f[0] <= fn <= f[-1]:
                self.plot.add_vline(fn)
        self.plot.set_labels(title=f"Response {'acceleration' if accel else 'displacement'} PSD at "
                                   f"{self.point.currentText()}", y_label=f"PSD [{unit}]")
        self.plot.autorange()


# ---------------------------------------------------------------------------------------
class TransmissibilityPanel(ResultsPanel):
    title = "Transmissibility"
    intro = ("|T_ij(f)|: response of a point along output axis i per unit base motion along input axis j (the "
             "same for displacement and acceleration). Dotted lines mark the natural frequencies.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        box = QWidget()
        f = form(box)
        f.setContentsMargins(0, 0, 0, 0)
        rng = QHBoxLayout()
        self.f_min = NumberField(document, ("analysis", "frequency_range_hz", 0), "Hz", text="Edit frequency range")
        self.f_max = NumberField(document, ("analysis", "frequency_range_hz", 1), "Hz", text="Edit frequency range")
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
        self.plot = PlotView("Transmissibility", "frequency [Hz]", "|T| [-]", log_x=True, log_y=True)
        self.add(self.plot, 1)
        for c in (self.point, self.input_axis, self.output_axis):
            c.currentIndexChanged.connect(lambda *_: self.redraw_plot())

    def clear_results(self):
        self.plot.clear()

    def show_results(self, res):
        self._reset_combo(self.point, res.analysis.point_names)
        self.redraw_plot()

    def redraw_plot(self):
        res = self.document.results
        self.plot.clear()
        if res is None or not res.ok or self.point.currentIndex() < 0:
            return
        p = self.point.currentIndex()
        j = int(self.input_axis.currentData())
        outs = range(3) if self.output_axis.currentData() == "all" else [int(self.output_axis.currentData())]
        f = res.frequencies_hz
        for i in outs:
            self.plot.add_curve(f"T{AXES[i]}{AXES[j]}", f, np.abs(res.transmissibility[:, p, i, j]),
                                color=AXIS_COLORS[i])
        for k, fn in enumerate(res.analysis.modal.frequencies_hz):
            if f[0] <= fn <= f[-1]:
                self.plot.add_vline(fn, f"f{k + 1}")
        self.plot.set_labels(title=f"Transmissibility at {self.point.currentText()}, input {AXES[j]}")
        self.plot.autorange()
