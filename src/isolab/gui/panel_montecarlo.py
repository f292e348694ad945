"""The Monte Carlo panel: tolerance settings, Run / Stop, live progress and the scatter.

The engine is :func:`isolab.core.montecarlo.run_montecarlo`; it runs on a worker
thread (:class:`~isolab.gui.workers.TaskRunner`). A large run first computes a
preview of a tenth of the samples (the same first samples, the deviates are
reproducible per index), shown while the rest runs; Stop keeps what was completed.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtWidgets import (
    QComboBox,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QProgressBar,
    QPushButton,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import IsolabError
from ..core.montecarlo import QUANTITY_DISPLAY, MonteCarloResult, MonteCarloSettings, run_montecarlo
from ..io.schema import MonteCarloModel
from .study_panel import StudyPanel
from .widgets import ChoiceField, CopyTable, ErrorLabel, IntField, NumberField, PlotView, fmt_num, form

__all__ = ["MonteCarloPanel", "settings_from_project", "quantity_choices"]

AXES = ("x", "y", "z")
#: per-sample key -> (label, display unit, SI -> display scale)
_DISPLAY = QUANTITY_DISPLAY
#: the per-tone quantities: too many entries for the statistics table and the histogram
#: choices (the sums over tones are listed; the reports and the JSON have every tone)
_PER_TONE = ("harmonic_acceleration_g", "harmonic_displacement_m", "harmonic_isolator_deflection_m")
#: keep every sample's values (histograms) up to this many samples
KEEP_SAMPLES_MAX = 20000
PREVIEW_MIN_SAMPLES = 200


def settings_from_project(project) -> MonteCarloSettings:
    """The project's ``montecarlo`` section (defaults when absent) in SI."""
    return project.montecarlo_settings()


def _labels(key, shape, result: MonteCarloResult):
    """One label per entry of a quantity of ``shape`` (without the sample axis)."""
    pts, isos = result.point_names, result.isolator_names
    tones = [] if result.tone_frequencies_hz is None else [f"{f:g} Hz" for f in result.tone_frequencies_hz]
    if key == "frequencies_hz":
        return [((i,), f"f{i + 1}") for i in range(shape[0])]
    if key == "static_deflection_m" or "isolator" in key and len(shape) == 2:  # (isolator, axis)
        return [((i, a), f"{isos[i]} {AXES[a]}") for i in range(shape[0]) for a in range(3)]
    if key == "harmonic_isolator_deflection_m":
        return [((t, i, a), f"{isos[i]} {AXES[a]} @ {tones[t]}") for t in range(shape[0]) for i in range(shape[1])
                for a in range(3)]
    if key == "static_rotation_rad":
        return [((a,), f"about {AXES[a]}") for a in range(3)]
    if key == "isolation_performance_pct":
        return [((p,), pts[p]) for p in range(shape[0])]
    if key in ("harmonic_acceleration_g", "harmonic_displacement_m"):
        return [((t, p, a), f"{pts[p]} {AXES[a]} @ {tones[t]}") for t in range(shape[0]) for p in range(shape[1])
                for a in range(3)]
    return [((p, a), f"{pts[p]} {AXES[a]}") for p in range(shape[0]) for a in range(3)]


def quantity_choices(result: MonteCarloResult):
    """(label, key, index) of every scalar available per sample, frequencies first."""
    out = []
    for key in _DISPLAY:
        values = result.per_sample.get(key)
        if values is None or key in _PER_TONE:
            continue
        name, unit, _ = _DISPLAY[key]
        for idx, lab in _labels(key, values.shape[1:], result):
            out.append((f"{name} {lab} [{unit}]", key, idx))
    return out


class MonteCarloPanel(StudyPanel):
    title = "Monte Carlo"
    intro = ("Scatter of the results when each isolator's stiffness, loss factor, position and angles, and the "
             "points' positions, deviate independently within the tolerances (uniform, or normal with the bound as "
             "3σ). Seeded and reproducible; the nominal design is marked in black.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        d = MonteCarloModel()
        box = QGroupBox("Settings (saved in the project)")
        row = QHBoxLayout(box)
        left, right = form(), form()
        path = ("montecarlo",)
        self.samples = IntField(document, path + ("samples",), "", default=d.samples, text="Edit Monte Carlo samples")
        self.seed = IntField(document, path + ("seed",), "", default=d.seed, text="Edit Monte Carlo seed")
        self.distribution = ChoiceField(document, path + ("distribution",),
                                        [("uniform", "uniform within ± bound"), ("normal", "normal, bound = 3σ")],
                                        default=d.distribution, text="Edit Monte Carlo distribution")
        left.addRow("Samples", self.samples)
        left.addRow("Seed", self.seed)
        left.addRow("Distribution", self.distribution)
        self.point_mm = NumberField(document, path + ("point_mm",), "mm", default=d.point_mm,
                                    text="Edit point tolerance")
        left.addRow("Point position ±", self.point_mm)
        self.stiffness_pct = NumberField(document, path + ("stiffness_pct",), "%", default=d.stiffness_pct,
                                         text="Edit stiffness tolerance")
        self.loss_pct = NumberField(document, path + ("loss_factor_pct",), "%", default=d.loss_factor_pct,
                                    text="Edit loss factor tolerance")
        self.position_mm = NumberField(document, path + ("position_mm",), "mm", default=d.position_mm,
                                       text="Edit isolator position tolerance")
        self.orientation_deg = NumberField(document, path + ("orientation_deg",), "deg", default=d.orientation_deg,
                                           text="Edit isolator angle tolerance")
        right.addRow("Stiffness ±", self.stiffness_pct)
        right.addRow("Loss factor ±", self.loss_pct)
        right.addRow("Isolator position ±", self.position_mm)
        right.addRow("Isolator angles ±", self.orientation_deg)
        row.addLayout(left, 1)
        row.addLayout(right, 1)
        self.add(box)
        run = QHBoxLayout()
        self.run_button = QPushButton("Run Monte Carlo")
        self.run_button.setShortcut("Ctrl+M")
        self.run_button.setToolTip("Run with the settings above (Ctrl+M)")
        self.stop_button = QPushButton("Stop")
        self.stop_button.setEnabled(False)
        self.progress = QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.setTextVisible(True)
        self.progress.setFormat("%p %")
        run.addWidget(self.run_button)
        run.addWidget(self.stop_button)
        run.addWidget(self.progress, 1)
        self.layout_.addLayout(run)
        self.message = QLabel("Not run yet.")
        self.message.setWordWrap(True)
        self.add(self.message)
        self.error = self.add(ErrorLabel())
        # results
        self.tabs = QTabWidget()
        page = QWidget()
        lay = QVBoxLayout(page)
        self.scatter = PlotView("Natural frequencies of every sample", "mode", "natural frequency [Hz]",
                                legend_offset=(10, 10))
        self.scatter.plot.getAxis("bottom").setTicks([[(i + 1, f"f{i + 1}") for i in range(6)]])
        lay.addWidget(self.scatter)
        self.tabs.addTab(page, "Frequency scatter")
        page = QWidget()
        lay = QVBoxLayout(page)
        top = QHBoxLayout()
        top.addWidget(QLabel("Quantity:"))
        self.hist_quantity = QComboBox()
        self.hist_quantity.setMinimumWidth(320)
        top.addWidget(self.hist_quantity, 1)
        lay.addLayout(top)
        self.histogram = PlotView("Histogram", "value", "samples")
        lay.addWidget(self.histogram)
        self.tabs.addTab(page, "Histograms")
        page = QWidget()
        lay = QVBoxLayout(page)
        top = QHBoxLayout()
        top.addWidget(QLabel("Point:"))
        self.env_point = QComboBox()
        top.addWidget(self.env_point)
        top.addWidget(QLabel("Axis:"))
        self.env_axis = QComboBox()
        self.env_axis.addItems(list(AXES))
        self.env_axis.setCurrentIndex(1)
        top.addWidget(self.env_axis)
        top.addWidget(QLabel("Quantity:"))
        self.env_quantity = QComboBox()
        self.env_quantity.addItem("acceleration PSD [g²/Hz]", "acceleration")
        self.env_quantity.addItem("displacement PSD [mm²/Hz]", "displacement")
        top.addWidget(self.env_quantity)
        top.addStretch(1)
        lay.addLayout(top)
        self.envelope = PlotView("Response PSD envelope", "frequency [Hz]", "PSD [g²/Hz]", log_x=True, log_y=True)
        lay.addWidget(self.envelope)
        self.tabs.addTab(page, "PSD envelopes")
        self.stats_table = CopyTable()
        self.tabs.addTab(self.stats_table, "Statistics")
        self.limits_table = CopyTable()
        self.tabs.addTab(self.limits_table, "Limits")
        self.tabs.setMinimumHeight(420)
        self.add(self.tabs, 1)
        self.result: MonteCarloResult | None = None
        self.connect_runner()
        self.hist_quantity.currentIndexChanged.connect(lambda *_: self.draw_histogram())
        for c in (self.env_point, self.env_axis, self.env_quantity):
            c.currentIndexChanged.connect(lambda *_: self.draw_envelope())
        self._run_model = None

    # -- running --------------------------------------------------------------------------
    def run(self) -> int:
        """Start a run with the project's current settings (a running one is superseded)."""
        project = self.document.project
        try:
            settings = settings_from_project(project)
            system, harmonic, random, limits = project.system(), project.harmonic(), project.random(), project.limits()
        except IsolabError as exc:
            self.error.show_problems([str(exc)])
            return 0
        self.error.show_problems([])
        keep = settings.samples <= KEEP_SAMPLES_MAX
        self._run_model = project.model
        self.progress.setValue(0)
        self.message.setText(f"Running {settings.samples} samples…")

        def task(progress, cancel):
            n = settings.samples
            start = 0.0
            if n >= PREVIEW_MIN_SAMPLES:
                k = max(n // 10, 20)
                preview = run_montecarlo(system, replace(settings, samples=k), harmonic, random, limits,
                                         keep_samples=keep, cancel=cancel, isolators=True,
                                         progress=lambda f, m: progress(0.1 * f, f"preview: {m}"))
                progress.partial(preview)
                start = 0.1
            return run_montecarlo(system, settings, harmonic, random, limits, keep_samples=keep, cancel=cancel,
                                  isolators=True,
                                  progress=lambda f, m: progress(start + (1 - start) * f, m))

        return self.runner.start(task)

    def _on_partial(self, preview):
        self.show_result(preview, preview=True)

    def _on_finished(self, result):
        self._done(result, "complete")

    def _done(self, result, how):
        self.progress.setValue(1000 if how == "complete" else self.progress.value())
        self.show_result(result)
        self.document.set_study("montecarlo", result, self._run_model)

    def _on_cancelled(self, partial):
        if partial is None:
            self.message.setText("Stopped before any sample was completed.")
            return
        self._done(partial, "cancelled")

    def _on_failed(self, message):
        self.error.show_problems([f"Monte Carlo failed: {message}"])
        self.message.setText("Failed.")

    # -- display ----------------------------------------------------------------------------
    def show_result(self, result: MonteCarloResult, preview: bool = False):
        self.result = result
        state = "preview" if preview else ("complete" if result.complete else "stopped")
        invalid = f", {result.invalid_count} invalid (unstable or unphysical)" if result.invalid_count else ""
        self.message.setText(f"{state.capitalize()}: {result.samples} of {result.requested} samples in "
                             f"{result.elapsed_s:.2f} s{invalid}. Seed {result.settings.seed}, "
                             f"{result.settings.distribution} deviates.")
        self.draw_scatter()
        choices = quantity_choices(result)
        current = self.hist_quantity.currentText()
        self.hist_quantity.blockSignals(True)
        self.hist_quantity.clear()
        for label, key, idx in choices:
            self.hist_quantity.addItem(label, (key, idx))
        i = self.hist_quantity.findText(current)
        self.hist_quantity.setCurrentIndex(i if i >= 0 else 0)
        self.hist_quantity.blockSignals(False)
        self.draw_histogram()
        names = list(result.point_names)
        cur = self.env_point.currentText()
        self.env_point.blockSignals(True)
        self.env_point.clear()
        self.env_point.addItems(names)
        if cur in names:
            self.env_point.setCurrentText(cur)
        self.env_point.blockSignals(False)
        self.draw_envelope()
        self.fill_stats()
        self.fill_limits()

    def draw_scatter(self):
        r = self.result
        self.scatter.clear()
        if r is None:
            return
        f = r.per_sample["frequencies_hz"][: r.samples][r.valid[: r.samples]]
        rng = np.random.default_rng(0)  # jitter only spreads the dots sideways
        x = (np.arange(1, 7)[None, :] + rng.uniform(-0.25, 0.25, f.shape)).ravel()
        self.scatter.add_curve("samples", x, f.ravel(), color="#1f77b4", width=0, symbol="o")
        self.scatter.curves["samples"].setSymbolSize(4)
        self.scatter.curves["samples"].setPen(None)
        nominal = r.nominal.modal.frequencies_hz
        self.scatter.add_curve("nominal", np.arange(1, 7), nominal, color="k", width=0, symbol="d")
        self.scatter.curves["nominal"].setPen(None)
        model = self._run_model
        if model is not None and model.optimization is not None:
            lim = model.optimization.limits
            for value, name in ((lim.stability_min_hz, "stability"), (lim.alignment_min_hz, "alignment")):
                if value:
                    self.scatter.add_hline(value, f"{name} limit {value:g} Hz")
        self.scatter.plot.setXRange(0.5, 6.5)
        self.scatter.plot.enableAutoRange(axis="y")

    def draw_histogram(self):
        r = self.result
        self.histogram.clear()
        data = self.hist_quantity.currentData()
        if r is None or data is None:
            return
        key, idx = data
        _, unit, scale = _DISPLAY[key]
        values = r.per_sample[key][: r.samples][r.valid[: r.samples]]
        v = values[(slice(None),) + tuple(idx)] * scale
        if v.size == 0:
            return
        bins = int(np.clip(np.sqrt(v.size), 5, 60))
        lo, hi = float(np.min(v)), float(np.max(v))
        if hi <= lo:
            lo, hi = lo - 0.5 * abs(lo or 1) * 1e-3, hi + 0.5 * abs(hi or 1) * 1e-3
        counts, edges = np.histogram(v, bins=bins, range=(lo, hi))
        curve = self.histogram.plot.plot(edges, counts, stepMode="center", fillLevel=0, brush=(31, 119, 180, 90),
                                         pen="#1f77b4", name="samples")
        self.histogram.curves["samples"] = curve
        nominal = float(np.asarray(r.stats[key].nominal)[tuple(idx)]) * scale
        self.histogram.add_vline(nominal, "nominal", color="#000")
        self.histogram.set_labels(title=f"{self.hist_quantity.currentText()}: {v.size} samples",
                                  x_label=self.hist_quantity.currentText(), y_label="samples")
        self.histogram.autorange()

    def draw_envelope(self):
        r = self.result
        self.envelope.clear()
        if r is None or r.psd_envelope is None or self.env_point.currentIndex() < 0:
            self.envelope.set_labels(title="Response PSD envelope (needs random excitation)")
            return
        e = r.psd_envelope
        p, a = self.env_point.currentIndex(), self.env_axis.currentIndex()
        accel = self.env_quantity.currentData() == "acceleration"
        f = e.frequencies_hz
        if accel:
            curves = (("max", e.acceleration_max_g2_per_hz, "#d62728"), ("median", e.acceleration_median_g2_per_hz,
                      "#ff7f0e"), ("min", e.acceleration_min_g2_per_hz, "#2ca02c"),
                      ("nominal", e.nominal_acceleration_g2_per_hz, "#000"))
            scale = 1.0
        else:
            curves = (("max", e.displacement_max_m2_per_hz, "#d62728"), ("median", e.displacement_median_m2_per_hz,
                      "#ff7f0e"), ("min", e.displacement_min_m2_per_hz, "#2ca02c"),
                      ("nominal", e.nominal_displacement_m2_per_hz, "#000"))
            scale = 1e6
        for name, arr, color in curves:
            self.envelope.add_curve(name, f, arr[:, p, a] * scale, color=color,
                                    width=1.5 if name != "nominal" else 1,
                                    style=Qt.PenStyle.DashLine if name == "nominal" else None)
        if accel and r.nominal.random is not None:
            rf = r.nominal.random.frequencies_hz
            self.envelope.add_curve("input", rf, r.nominal.random.input_psd_g2_per_hz, color="#777", width=1,
                                    style=Qt.PenStyle.DotLine)
        unit = "g²/Hz" if accel else "mm²/Hz"
        self.envelope.set_labels(title=f"{'Acceleration' if accel else 'Displacement'} PSD envelope at "
                                       f"{self.env_point.currentText()} {AXES[a]} ({r.samples} samples)",
                                 y_label=f"PSD [{unit}]")
        self.envelope.autorange()

    def fill_stats(self):
        r = self.result
        headers = ["Quantity", "Unit", "Nominal", "Min", "5 %", "Median", "95 %", "Max", "Below nominal [%]",
                   "Above nominal [%]"]
        rows = []
        for key, st in r.stats.items():
            if key not in _DISPLAY or key in _PER_TONE:
                continue
            name, unit, scale = _DISPLAY[key]
            below, above = st.deviation_pct
            for idx, lab in _labels(key, np.shape(st.nominal), r):
                vals = [np.asarray(getattr(st, k))[idx] * scale for k in ("nominal", "minimum", "p5", "median",
                                                                           "p95", "maximum")]
                rows.append([f"{name} {lab}", unit] + [fmt_num(v) for v in vals]
                            + [fmt_num(np.asarray(below)[idx], ".3g"), fmt_num(np.asarray(above)[idx], ".3g")])
        self.stats_table.fill(headers, rows)

    def fill_limits(self):
        r = self.result
        headers = ["Limit", "Unit", "Limit value", "Nominal", "Nominal margin [%]", "Worst sample", "P(exceed) [%]",
                   "± s.e. [%]"]
        if not r.limit_checks and not r.nominal_checks:
            self.limits_table.fill(headers, [["(no limits set: Limits and objective)", "", "", "", "", "", "", ""]])
            return
        rows, colors = [], {}
        nominal = {c.name: c for c in r.nominal_checks}
        for i, c in enumerate(r.limit_checks):
            n = nominal.get(c.name)
            values = np.asarray(c.display_value, dtype=float).reshape(-1)[: r.samples]
            ok = values[np.isfinite(values)]
            worst = (np.max(ok) if c.sense == "max" else np.min(ok)) if ok.size else float("nan")
            p = r.exceed_probability.get(c.name, float("nan"))
            rows.append([c.label, c.unit, fmt_num(c.display_limit),
                         fmt_num(n.display_value) if n is not None else "",
                         fmt_num(100 * float(n.margin), ".3g") if n is not None else "",
                         fmt_num(worst), fmt_num(100 * p, ".3g"), fmt_num(100 * r.exceed_standard_error(c.name), ".2g")])
            colors[(i, 6)] = "#c62828" if p > 0 else "#2e7d32"
        self.limits_table.fill(headers, rows, colors=colors)
