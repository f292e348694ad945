"""The Monte Carlo panel: tolerance settings, Run / Stop, live progress and the scatter.

The engine is :func:`isolab.core.montecarlo.run_montecarlo`; it runs on a worker
thread (:class:`~isolab.gui.workers.TaskRunner`), and so does everything that scales
with the number of samples: the worker returns a :class:`MonteCarloView` — the result
with its report tables, the density of each natural frequency and a decimated set of
dots — so that drawing a 100 000-sample run costs the window a few milliseconds (a
scatter of every sample would freeze it for seconds). Stop keeps what was completed
(``"19456 of 300000 samples"``). A result belongs to the design it ran on: it is
cleared by File ▸ New / Open and marked when the project has changed since.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QPainterPath, QPolygonF
from PySide6.QtWidgets import (
    QComboBox,
    QGraphicsPathItem,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QProgressBar,
    QPushButton,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import Cancelled, IsolabError
from ..core.units import MM_PER_M
from ..core.executor import executor_for
from ..core.montecarlo import QUANTITY_DISPLAY, MonteCarloResult, MonteCarloSettings, run_montecarlo
from ..io.schema import MonteCarloModel
from ..report.montecarlo_tables import entry_labels, limits_probability_table, montecarlo_tables
from .messages import NONNEGATIVE, Check
from .study_panel import StudyPanel
from .widgets import ChoiceField, CopyTable, ErrorLabel, IntField, NoteLabel, NumberField, PlotView, fmt_num, form

__all__ = ["MonteCarloPanel", "MonteCarloView", "prepare_view", "settings_from_project", "quantity_choices",
           "KEEP_SAMPLES_MAX", "DOTS_PER_MODE"]

AXES = ("x", "y", "z")
#: per-sample key -> (label, display unit, SI -> display scale)
_DISPLAY = QUANTITY_DISPLAY
#: the per-tone quantities: too many entries for the statistics choices and the histogram
#: choices (the sums over tones are listed; the reports and the JSON have every tone)
_PER_TONE = ("harmonic_acceleration_g", "harmonic_displacement_m", "harmonic_isolator_deflection_m")
#: keep every sample's values (histograms of every quantity) up to this many samples
KEEP_SAMPLES_MAX = 20000
#: the frequency scatter shows at most this many dots per mode (the density shows all)
DOTS_PER_MODE = 1500
DENSITY_BINS = 48
#: the schema's bound on montecarlo.samples
SAMPLES_MAX = 10_000_000


def settings_from_project(project) -> MonteCarloSettings:
    """The project's ``montecarlo`` section (defaults when absent) in SI."""
    return project.montecarlo_settings()


def quantity_choices(result: MonteCarloResult):
    """(label, key, index) of every scalar available per sample, frequencies first."""
    out = []
    for key in _DISPLAY:
        values = result.per_sample.get(key)
        if values is None or key in _PER_TONE:
            continue
        name, unit, _ = _DISPLAY[key]
        shape = values.shape[1:]
        for flat, lab in enumerate(entry_labels(result, key, shape)):
            out.append((f"{name}, {lab} [{unit}]", key, np.unravel_index(flat, shape)))
    return out


@dataclass
class ModeDensity:
    """One natural frequency over the samples: its density outline and a few dots."""

    grid_hz: np.ndarray | None  # (B,) bin centres, or None without per-sample values
    half_width: np.ndarray | None  # (B,) half-width of the violin at each bin (<= 0.4)
    dots_x: np.ndarray
    dots_hz: np.ndarray
    p5: float
    median: float
    p95: float
    minimum: float
    maximum: float


@dataclass
class MonteCarloView:
    """A Monte Carlo result with what its display needs, prepared on the worker thread."""

    result: MonteCarloResult
    tables: dict = field(default_factory=dict)
    modes: list = field(default_factory=list)
    choices: list = field(default_factory=list)
    dots: int = 0


def _mode_densities(result: MonteCarloResult) -> tuple[list, int]:
    st = result.stats["frequencies_hz"]
    per = result.per_sample.get("frequencies_hz")
    values = None
    if per is not None:
        values = per[: result.samples][result.valid[: result.samples]]
    modes, shown = [], 0
    rng = np.random.default_rng(0)  # the jitter only spreads the dots sideways
    for k in range(6):
        stats = [float(np.asarray(getattr(st, name))[k]) for name in ("p5", "median", "p95", "minimum", "maximum")]
        if values is None or values.shape[0] == 0:
            modes.append(ModeDensity(None, None, np.zeros(0), np.zeros(0), *stats))
            continue
        v = values[:, k]
        lo, hi = float(v.min()), float(v.max())
        if hi <= lo:
            hi = lo + max(abs(lo), 1.0) * 1e-6
        counts, edges = np.histogram(v, bins=DENSITY_BINS, range=(lo, hi))
        centres = 0.5 * (edges[1:] + edges[:-1])
        width = 0.4 * counts / max(int(counts.max()), 1)
        dots = v[:DOTS_PER_MODE]  # the first samples: deterministic, and a fair sample
        bin_of = np.clip(np.searchsorted(edges, dots, side="right") - 1, 0, DENSITY_BINS - 1)
        x = (k + 1) + rng.uniform(-1.0, 1.0, dots.size) * width[bin_of]
        shown += dots.size
        modes.append(ModeDensity(np.concatenate([[lo], centres, [hi]]), np.concatenate([[0.0], width, [0.0]]),
                                 x, dots, *stats))
    return modes, shown


def prepare_view(result: MonteCarloResult) -> MonteCarloView:
    """Everything the panel draws from ``result`` (run this on the worker thread)."""
    tables = {t.key: t for t in montecarlo_tables(result)}
    modes, dots = _mode_densities(result)
    return MonteCarloView(result, tables, modes, quantity_choices(result), dots)


class MonteCarloPanel(StudyPanel):
    title = "Monte Carlo"
    study_name = "montecarlo"
    intro = ("Scatter of the results when each isolator's stiffness, loss factor, position and angles, and the "
             "points' positions, deviate independently within the tolerances (uniform, or normal with the bound as "
             "3σ). Seeded and reproducible; the nominal design is marked in black.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self._build_settings()
        self._build_run_bar()
        self._build_results()
        self.result: MonteCarloResult | None = None
        self.view: MonteCarloView | None = None
        #: (x, y) of the dots of the frequency scatter (x jittered around the mode number)
        self.dots_xy = (np.zeros(0), np.zeros(0))
        self._run_model = None
        self._requested = 0
        self.connect_runner()
        self.hist_quantity.currentIndexChanged.connect(lambda *_: self.draw_histogram())
        self.stats_quantity.currentIndexChanged.connect(lambda *_: self.fill_stats())
        for c in (self.env_point, self.env_axis, self.env_quantity):
            c.currentIndexChanged.connect(lambda *_: self.draw_envelope())

    # -- construction ---------------------------------------------------------------------
    def _build_settings(self):
        d, doc = MonteCarloModel(), self.document
        box = QGroupBox("Settings (saved in the project)")
        row = QHBoxLayout(box)
        left, right = form(), form()
        path = ("montecarlo",)
        self.samples = IntField(doc, path + ("samples",), "", default=d.samples, label="Monte Carlo samples",
                                check=Check(lo=1, hi=SAMPLES_MAX, whole=True), text="Edit Monte Carlo samples")
        self.seed = IntField(doc, path + ("seed",), "", default=d.seed, label="Seed", check=NONNEGATIVE,
                             text="Edit Monte Carlo seed")
        self.distribution = ChoiceField(doc, path + ("distribution",),
                                        [("uniform", "uniform within ± bound"), ("normal", "normal, bound = 3σ")],
                                        default=d.distribution, text="Edit Monte Carlo distribution")
        left.addRow("Samples", self.samples)
        left.addRow("Seed", self.seed)
        left.addRow("Distribution", self.distribution)
        self.point_mm = NumberField(doc, path + ("point_mm",), kind="length", default=d.point_mm,
                                    label="Point position tolerance", check=NONNEGATIVE, text="Edit point tolerance")
        left.addRow("Point position ±", self.point_mm)
        pct = Check(lo=0.0, hi=100.0, hi_strict=True)
        self.stiffness_pct = NumberField(doc, path + ("stiffness_pct",), "%", default=d.stiffness_pct,
                                         label="Stiffness tolerance", check=pct, text="Edit stiffness tolerance")
        self.loss_pct = NumberField(doc, path + ("loss_factor_pct",), "%", default=d.loss_factor_pct,
                                    label="Loss factor tolerance", check=pct, text="Edit loss factor tolerance")
        self.position_mm = NumberField(doc, path + ("position_mm",), kind="length", default=d.position_mm,
                                       label="Isolator position tolerance", check=NONNEGATIVE,
                                       text="Edit isolator position tolerance")
        self.orientation_deg = NumberField(doc, path + ("orientation_deg",), "deg", default=d.orientation_deg,
                                           label="Isolator angle tolerance", check=NONNEGATIVE,
                                           text="Edit isolator angle tolerance")
        right.addRow("Stiffness ±", self.stiffness_pct)
        right.addRow("Loss factor ±", self.loss_pct)
        right.addRow("Isolator position ±", self.position_mm)
        right.addRow("Isolator angles ±", self.orientation_deg)
        row.addLayout(left, 1)
        row.addLayout(right, 1)
        self.add(box)

    def _build_run_bar(self):
        run = QHBoxLayout()
        self.run_button = QPushButton("Run Monte Carlo")
        self.run_button.setToolTip("Run with the settings above (Analysis ▸ Run Monte Carlo, Ctrl+M)")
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
        self.stale_note = self.add(NoteLabel())
        self.error = self.add(ErrorLabel())

    def _build_results(self):
        self.tabs = QTabWidget()
        self.scatter = PlotView("Natural frequencies of every sample", "mode", "natural frequency [Hz]",
                                legend_offset=(10, 10))
        self.scatter.plot.getAxis("bottom").setTicks([[(i + 1, f"f{i + 1}") for i in range(6)]])
        self.tabs.addTab(self.scatter, "Frequency scatter")
        self.tabs.addTab(self._build_histogram_page(), "Histograms")
        self.tabs.addTab(self._build_envelope_page(), "PSD envelopes")
        page = QWidget()
        lay = QVBoxLayout(page)
        top = QHBoxLayout()
        top.addWidget(QLabel("Quantity:"))
        self.stats_quantity = QComboBox()
        top.addWidget(self.stats_quantity, 1)
        lay.addLayout(top)
        self.stats_table = CopyTable()
        lay.addWidget(self.stats_table, 1)
        self.tabs.addTab(page, "Statistics")
        self.limits_table = CopyTable()
        self.tabs.addTab(self.limits_table, "Limits")
        self.tabs.setMinimumHeight(300)
        self.add(self.tabs, 1)
        self._scatter_items = []
        # a new result draws the plot in view; the others when their tab is shown (drawing all three
        # at once took ~150 ms for a large result, longer than the window may wait)
        self._plot_pages = {self.scatter: "scatter", self.histogram.parentWidget(): "histogram",
                            self.envelope.parentWidget(): "envelope"}
        self._stale_plots: set[str] = set()
        self.tabs.currentChanged.connect(lambda *_: self._draw_shown_plot())

    def _build_histogram_page(self) -> QWidget:
        page = QWidget()
        lay = QVBoxLayout(page)
        top = QHBoxLayout()
        top.addWidget(QLabel("Quantity:"))
        self.hist_quantity = QComboBox()
        self.hist_quantity.setMinimumWidth(260)
        top.addWidget(self.hist_quantity, 1)
        lay.addLayout(top)
        self.histogram = PlotView("Histogram", "value", "samples")
        lay.addWidget(self.histogram)
        return page

    def _build_envelope_page(self) -> QWidget:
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
        self.env_quantity.addItem("displacement PSD", "displacement")
        top.addWidget(self.env_quantity)
        top.addStretch(1)
        lay.addLayout(top)
        self.envelope = PlotView("Response PSD envelope", "frequency [Hz]", "PSD [g²/Hz]", log_x=True, log_y=True)
        lay.addWidget(self.envelope)
        return page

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
        scheduler = None if project.model.montecarlo is None else project.model.montecarlo.scheduler
        self._run_model = project.model
        self._requested = settings.samples
        self.progress.setValue(0)
        self.message.setText(f"Running {settings.samples} samples…")

        def task(progress, cancel):
            try:  # montecarlo.scheduler: the samples on a Dask cluster (connecting happens here, off the GUI thread)
                with executor_for(scheduler, where="montecarlo.scheduler") as executor:
                    result = run_montecarlo(system, settings, harmonic, random, limits, keep_samples=keep,
                                            cancel=cancel, isolators=True, progress=progress, executor=executor)
            except Cancelled as exc:
                raise Cancelled(str(exc), None if exc.partial is None else prepare_view(exc.partial)) from None
            return prepare_view(result)

        return self.runner.start(task)

    def _on_partial(self, partial):
        if isinstance(partial, MonteCarloView):
            self.show_view(partial, preview=True)

    def _on_finished(self, view):
        self.progress.setValue(1000)
        self._done(view)

    def _done(self, view):
        self.show_view(view)
        self.document.set_study(self.study_name, view.result, self._run_model)
        self._show_stale()

    def _on_cancelled(self, partial):
        if partial is None or partial.result.samples == 0:
            self.message.setText(f"Stopped before any sample was completed (of {self._requested}).")
            return
        self._done(partial)

    def _on_failed(self, message):
        self.error.show_problems([f"Monte Carlo failed: {message}"])
        self.message.setText("Failed.")

    def clear_study(self):
        """Forget the shown result (a new or opened project)."""
        self.result = self.view = None
        self._stale_plots = set()
        self._run_model = None
        self.progress.setValue(0)
        self.message.setText("Not run yet.")
        self.error.show_problems([])
        self.scatter.clear()
        self._clear_scatter_items()
        self.dots_xy = (np.zeros(0), np.zeros(0))
        self.scatter.set_labels(title="Natural frequencies of every sample", x_label="mode")
        self.histogram.clear()
        self.histogram.set_labels(title="Histogram", x_label="value")
        self.envelope.clear()
        self.envelope.set_labels(title="Response PSD envelope")
        self.hist_quantity.clear()
        self.stats_quantity.clear()
        self.stats_table.fill([], [])
        self.limits_table.fill([], [])

    # -- display ----------------------------------------------------------------------------
    def show_result(self, result: MonteCarloResult, preview: bool = False):
        """Show a result (prepares it here: the worker normally does this, see :func:`prepare_view`)."""
        self.show_view(prepare_view(result), preview)

    def show_view(self, view: MonteCarloView, preview: bool = False):
        self.view = view
        result = self.result = view.result
        state = "preview" if preview else ("complete" if result.complete else "stopped")
        invalid = f", {result.invalid_count} invalid (unstable or unphysical)" if result.invalid_count else ""
        self.message.setText(f"{state.capitalize()}: {result.samples} of {result.requested} samples in "
                             f"{result.elapsed_s:.2f} s{invalid}. Seed {result.settings.seed}, "
                             f"{result.settings.distribution} deviates.")
        self._refill(self.hist_quantity, [(label, (key, idx)) for label, key, idx in view.choices])
        names = list(result.point_names)
        cur = self.env_point.currentText()
        self.env_point.blockSignals(True)
        self.env_point.clear()
        self.env_point.addItems(names)
        if cur in names:
            self.env_point.setCurrentText(cur)
        self.env_point.blockSignals(False)
        self._stale_plots = set(self._plot_pages.values())
        self._draw_shown_plot()
        stats = [(view.tables[f"montecarlo_{key}"].title.removeprefix("Monte Carlo: "), f"montecarlo_{key}")
                 for key in _DISPLAY if key not in _PER_TONE and f"montecarlo_{key}" in view.tables]
        stats.append(("run settings", "montecarlo_settings"))
        self._refill(self.stats_quantity, stats)
        self.fill_stats()
        self.fill_limits()

    def _draw_shown_plot(self):
        """Draw the plot of the current tab if the result changed since it was drawn."""
        name = self._plot_pages.get(self.tabs.currentWidget())
        if name in self._stale_plots:
            getattr(self, f"draw_{name}")()

    @staticmethod
    def _refill(box: QComboBox, items):
        current = box.currentText()
        box.blockSignals(True)
        box.clear()
        for label, data in items:
            box.addItem(label, data)
        i = box.findText(current)
        box.setCurrentIndex(i if i >= 0 else 0)
        box.blockSignals(False)

    def _clear_scatter_items(self):
        for item in self._scatter_items:
            self.scatter.plot.removeItem(item)
        self._scatter_items = []

    def draw_scatter(self):
        """Density outlines, 5–95 % bars and min–max whiskers of every mode, a few dots, the nominal.

        Five plot items whatever the number of samples (one path for the six outlines, one
        curve for the dots): a 100 000-sample run draws as fast as a small one. A redraw (the
        final result after the previews) updates the items and keeps the legend."""
        self._stale_plots.discard("scatter")
        v = self.view
        if v is None:
            self.scatter.clear()
            self._clear_scatter_items()
            return
        r = v.result
        path, whiskers_xy, bars_xy = self._mode_paths(v.modes)
        x = np.concatenate([m.dots_x for m in v.modes])
        y = np.concatenate([m.dots_hz for m in v.modes])
        self.dots_xy = (x, y)
        # each dot a very short segment with a round cap: one path, drawn in a few ms (a
        # scatter item styles every symbol one by one; zero-length segments are not drawn)
        dy = 1e-4 * (float(np.ptp(y)) if y.size else 1.0) or 1e-6
        ys = np.repeat(y, 2)
        ys[1::2] += dy
        if not self._scatter_items:
            self._scatter_items = self._mode_items()
            for item in self._scatter_items:
                self.scatter.plot.addItem(item)
        density, whiskers, bars, dots = self._scatter_items
        density.setPath(path)
        whiskers.setData(*whiskers_xy)
        bars.setData(*bars_xy)
        dots.setData(np.repeat(x, 2), ys)
        self.scatter.begin()
        try:
            self._scatter_rest(v, r, density, whiskers, bars, dots)
        finally:
            self.scatter.end()
        self.scatter.plot.setXRange(0.5, 6.5, padding=0)
        self.scatter.plot.enableAutoRange(axis="y")

    def _scatter_rest(self, v, r, density, whiskers, bars, dots):
        """The scatter's legend, nominal, limit lines and labels (within a redraw)."""
        if density.path().elementCount():
            self.scatter.add_legend_entry("density", self._legend_sample, "density of all samples")
        self.scatter.add_legend_entry("bars", bars, "5–95 % and median")
        self.scatter.add_legend_entry("whiskers", whiskers, "min – max")
        self.scatter.add_legend_entry("dots", dots, "samples")
        nominal = r.nominal.modal.frequencies_hz
        self.scatter.add_curve("nominal", np.arange(1, 7), nominal, color="k", width=0, symbol="d", size=9)
        self.scatter.curves["nominal"].setPen(None)
        valid = int(r.valid[: r.samples].sum())
        shown = "all shown" if v.dots >= 6 * valid else f"dots: first {v.dots // 6}"
        title = f"Natural frequencies, {valid} valid samples ({shown})"
        below = []
        model = self._run_model
        lo = min([m.minimum for m in v.modes] + [float(np.min(nominal))])
        hi = max([m.maximum for m in v.modes] + [float(np.max(nominal))])
        if model is not None and model.optimization is not None:
            lim = model.optimization.limits
            for value, name in ((lim.stability_min_hz, "stability"), (lim.alignment_min_hz, "alignment")):
                if value:
                    # a limit far below the frequencies would squash them: it is noted instead
                    near = value >= lo - 0.5 * (hi - lo)
                    self.scatter.add_hline(value, f"{name} limit {value:g} Hz", ignore_bounds=not near)
                    if not near:
                        below.append(f"{name} limit {value:g} Hz")
        self.scatter.set_labels(title=title, x_label="mode" + (f" ({', '.join(below)}: below the view)"
                                                               if below else ""))

    @staticmethod
    def _mode_paths(modes):
        """(density outlines as one path, min–max whiskers (x, y), 5–95 % bars with the median (x, y))
        of all modes."""
        path = QPainterPath()
        bars_x, bars_y, whisk_x, whisk_y = [], [], [], []
        for k, m in enumerate(modes):
            x0 = k + 1
            if m.grid_hz is not None:
                outline = [QPointF(x0 - w, f) for w, f in zip(m.half_width, m.grid_hz)]
                outline += [QPointF(x0 + w, f) for w, f in zip(m.half_width[::-1], m.grid_hz[::-1])]
                path.addPolygon(QPolygonF(outline))
                path.closeSubpath()
            bars_x += [x0, x0, x0 - 0.06, x0 + 0.06]
            bars_y += [m.p5, m.p95, m.median, m.median]
            whisk_x += [x0, x0]
            whisk_y += [m.minimum, m.maximum]
        return path, (np.array(whisk_x, dtype=float), np.array(whisk_y, dtype=float)), \
            (np.array(bars_x, dtype=float), np.array(bars_y, dtype=float))

    def _mode_items(self):
        """The scatter's own items, made once: density outlines, min–max whiskers, 5–95 % bars, dots (and
        the density's legend sample)."""
        density = QGraphicsPathItem()
        pen = pg.mkPen("#1f77b4", width=1)
        pen.setCosmetic(True)
        density.setPen(pen)
        density.setBrush(pg.mkBrush(31, 119, 180, 60))
        whiskers = pg.PlotDataItem(pen=pg.mkPen("#0d3c66", width=1), connect="pairs")
        bars = pg.PlotDataItem(pen=pg.mkPen("#0d3c66", width=2.5), connect="pairs")
        dot_pen = pg.mkPen("#1f77b4", width=2.5)
        dot_pen.setCapStyle(Qt.PenCapStyle.RoundCap)
        dots = pg.PlotCurveItem(pen=dot_pen, connect="pairs", antialias=False)
        self._legend_sample = pg.PlotDataItem(pen=pen, fillLevel=0, brush=pg.mkBrush(31, 119, 180, 60))
        return [density, whiskers, bars, dots]

    def draw_histogram(self):
        self._stale_plots.discard("histogram")
        r = self.result
        data = self.hist_quantity.currentData()
        if r is None or data is None:
            self.histogram.clear()
            return
        key, idx = data
        _, unit, scale = _DISPLAY[key]
        values = r.per_sample[key][: r.samples][r.valid[: r.samples]]
        v = values[(slice(None),) + tuple(idx)] * scale
        if v.size == 0:
            self.histogram.clear()
            return
        self.histogram.begin()  # the curve, line and legend of the previous drawing (a preview's) are reused
        try:
            self._histogram_items(r, key, idx, scale, v)
        finally:
            self.histogram.end()
        self.histogram.autorange()

    def _histogram_items(self, r, key, idx, scale, v):
        bins = int(np.clip(np.sqrt(v.size), 5, 60))
        lo, hi = float(np.min(v)), float(np.max(v))
        if hi <= lo:
            lo, hi = lo - 0.5 * abs(lo or 1) * 1e-3, hi + 0.5 * abs(hi or 1) * 1e-3
        counts, edges = np.histogram(v, bins=bins, range=(lo, hi))
        self.histogram.add_curve("samples", edges, counts, color="#1f77b4", width=1, fill=(31, 119, 180, 90))
        nominal = float(np.asarray(r.stats[key].nominal)[tuple(idx)]) * scale
        self.histogram.add_vline(nominal, "nominal", color="#000")
        self.histogram.set_labels(title=f"{self.hist_quantity.currentText()}: {v.size} samples",
                                  x_label=self.hist_quantity.currentText(), y_label="samples")

    def draw_envelope(self):
        self._stale_plots.discard("envelope")
        r = self.result
        if r is None or r.psd_envelope is None or self.env_point.currentIndex() < 0:
            self.envelope.clear()
            self.envelope.set_labels(title="Response PSD envelope (needs random excitation)")
            return
        self.envelope.begin()  # the curves and legend of the previous drawing (a preview's) are reused
        try:
            self._envelope_curves(r)
        finally:
            self.envelope.end()
        self.envelope.autorange()

    def _envelope_curves(self, r):
        e = r.psd_envelope
        p, a = self.env_point.currentIndex(), self.env_axis.currentIndex()
        accel = self.env_quantity.currentData() == "acceleration"
        f = e.frequencies_hz
        length, lf = self.document.units.for_unit("mm")
        if accel:
            curves = (("max", e.acceleration_max_g2_per_hz, "#d62728"), ("median", e.acceleration_median_g2_per_hz,
                      "#ff7f0e"), ("min", e.acceleration_min_g2_per_hz, "#2ca02c"),
                      ("nominal", e.nominal_acceleration_g2_per_hz, "#000"))
            scale = 1.0
        else:
            curves = (("max", e.displacement_max_m2_per_hz, "#d62728"), ("median", e.displacement_median_m2_per_hz,
                      "#ff7f0e"), ("min", e.displacement_min_m2_per_hz, "#2ca02c"),
                      ("nominal", e.nominal_displacement_m2_per_hz, "#000"))
            scale = (MM_PER_M * lf) ** 2
        for name, arr, color in curves:
            self.envelope.add_curve(name, f, arr[:, p, a] * scale, color=color,
                                    width=1.5 if name != "nominal" else 2,
                                    style=Qt.PenStyle.DashLine if name == "nominal" else None)
        if accel and r.nominal.random is not None:
            rf = r.nominal.random.frequencies_hz
            self.envelope.add_curve("input", rf, r.nominal.random.input_psd_g2_per_hz, color="#777", width=1,
                                    style=Qt.PenStyle.DotLine)
        unit = "g²/Hz" if accel else f"{length}²/Hz"
        self.envelope.set_labels(title=f"{'Acceleration' if accel else 'Displacement'} PSD envelope at "
                                       f"{self.env_point.currentText()} {AXES[a]} ({r.samples} samples; "
                                       f"dashed: nominal design)", y_label=f"PSD [{unit}]")

    def fill_stats(self):
        v = self.view
        key = self.stats_quantity.currentData()
        if v is None or key not in v.tables:
            self.stats_table.fill([], [])
            return
        self.stats_table.show_table(v.tables[key], self.document.units)

    def fill_limits(self):
        r = self.result
        table = self.view.tables.get("montecarlo_limits") if self.view is not None else None
        if table is None:
            table = limits_probability_table(r) if r is not None else None
        if table is None:
            self.limits_table.fill(["Limit"], [["(no limits set: Limits and objective)"]])
            return
        self.limits_table.show_table(table, self.document.units)
