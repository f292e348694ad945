"""The optimization panel: design variables (thesis Table 2.1), locations, the catalog part
choice (Parts tab, :mod:`isolab.gui.part_choice`), solver settings, Run /
Stop with a live convergence plot and the best design so far, the final design with
every limit's margin, a before/after comparison and *Apply design* (one undoable edit).

The engine is :func:`isolab.optim.optimize_project` (differential evolution, then
SLSQP with the limits as constraints); it runs on a worker thread. Its ``on_best``
snapshots (:class:`isolab.optim.BestSoFar`) come back as the worker's ``partial``
results, so a superseded run never shows its designs. Objective and limits are set on
the *Limits and objective* page. A result belongs to the design it ran on: File ▸ New /
Open clears it, and *Apply design* is refused once the project has changed since the
run (an undo back to that design makes it current again).
"""

from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QHBoxLayout,
    QLabel,
    QProgressBar,
    QPushButton,
    QSplitter,
    QTableWidget,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import IsolabError
from ..core.limits import LIMITS
from ..core.units import MM_PER_M
from ..io.project import Project
from ..io.schema import SettingsModel, VariablesModel
from ..optim import BestSoFar, OptimizationProblem, OptimizationResult, objective_of, optimize_project
from ..report.optimization_tables import optimization_tables, optimization_tables_robust
from .document import DELETE, compute_results, get_in
from .messages import NONNEGATIVE, POSITIVE, WHOLE_POSITIVE, Check
from .part_choice import PartEditor
from .study_panel import StudyPanel
from .tables import RecordTable, pair_column, vector_column
from .widgets import (
    BoolField,
    ChoiceField,
    CopyTable,
    ErrorLabel,
    IntField,
    NoteLabel,
    NumberField,
    PlotView,
    RangeField,
    fmt_num,
    form,
)

__all__ = ["OptimizationPanel", "LocationEditor"]

VAR = ("optimization", "variables")
SET = ("optimization", "settings")
ROB = ("optimization", "robust")
PAR = ("optimization", "pareto")
#: BestSoFar.phase as the Best design tab names it
PHASES = {"global": "global search", "polish": "SLSQP polish", "neighbourhood": "neighbourhood search"}
_CHANGED = "Values changed from the project's are blue."

REGION_COLUMNS = [
    vector_column(f"{a} {end} [mm]", f"{a}_mm", k, default=(0.0, 0.0), label=f"{a} {end}", unit="mm", kind="length",
                  unit_in_header=False)
    for a in "xyz" for k, end in enumerate(("min", "max"))
]
CANDIDATE_COLUMNS = [pair_column(f"{a} [mm]", k, label=a, unit="mm", kind="length", unit_in_header=False)
                     for k, a in enumerate("xyz")]
#: the columns of the Best design table: (header label, kind or unit, getter of a design dict)
_NONE3 = (float("nan"),) * 3
#: (a design of isolators of a type may leave stiffness and loss factor to the type: shown as —)
DESIGN_COLUMNS = (
    [(a, "length", lambda d, k=k: d["position_mm"][k]) for k, a in enumerate("xyz")]
    + [(f"k{a}", "stiffness", lambda d, k=k: (d.get("stiffness_n_per_m") or _NONE3)[k]) for k, a in enumerate("pqr")]
    + [("η", "-", lambda d: d.get("loss_factor", float("nan")))]
    + [(f"r{a}", "deg", lambda d, k=k: d.get("orientation_deg", [0.0, 0.0, 0.0])[k]) for k, a in enumerate("xyz")]
)


class ResultTabs(QTabWidget):
    """The result tabs, sized by their minimum: a page with wrapped text (the trade-off front's note)
    would otherwise make the tabs ask the page's scroll area for its *preferred* height at the
    page's width, and the page would scroll even in a window where everything fits."""

    def hasHeightForWidth(self) -> bool:
        return False


class LocationEditor(QWidget):
    """``optimization.variables.location``: kind, regions, grid step, candidate points."""

    KINDS = (("none", "fixed (the project's)"), ("continuous", "continuous in regions"),
             ("discrete", "grid in regions"), ("candidates", "candidate points"))

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.document = document
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        f = form()
        self.kind = QComboBox()
        for key, label in self.KINDS:
            self.kind.addItem(label, key)
        self.kind.activated.connect(self._kind_picked)
        f.addRow("Location", self.kind)
        self.grid = NumberField(document, VAR + ("location", "grid_mm"), kind="length", optional=True,
                                label="Grid step", check=POSITIVE, text="Edit grid step")
        f.addRow("Grid step", self.grid)
        self.form = f
        lay.addLayout(f)
        self.regions = RecordTable(document, VAR + ("location", "regions"), REGION_COLUMNS,
                                   new_record=self._new_region, edit_text="Edit region",
                                   title="Regions [{length}] (boxes; min = max: a plane)", compact=True)
        self.regions.view.setMinimumHeight(80)
        lay.addWidget(self.regions)
        self.candidates = RecordTable(document, VAR + ("location", "candidates_mm"), CANDIDATE_COLUMNS,
                                      new_record=lambda recs: list(recs[-1]) if recs else [0.0, 0.0, 0.0],
                                      edit_text="Edit candidate", title="Candidate points [{length}]", compact=True)
        self.candidates.view.setMinimumHeight(80)
        lay.addWidget(self.candidates)
        self.error = ErrorLabel()
        lay.addWidget(self.error)
        document.project_changed.connect(self.refresh)
        self.refresh()

    def current_kind(self) -> str:
        opt = self.document.model.optimization
        loc = opt.variables.location if opt is not None else None
        return loc.kind if loc is not None else "none"

    def refresh(self):
        kind = self.current_kind()
        self.kind.setCurrentIndex(max(self.kind.findData(kind), 0))
        self.form.setRowVisible(self.grid, kind == "discrete")
        self.regions.setVisible(kind in ("continuous", "discrete"))
        self.candidates.setVisible(kind == "candidates")

    def _bounding_region(self):
        pos = np.array([i.position_mm for i in self.document.model.isolators])
        lo, hi = pos.min(axis=0), pos.max(axis=0)
        return {f"{a}_mm": [float(lo[k]), float(hi[k])] for k, a in enumerate("xyz")}

    def _new_region(self, records):
        return dict(records[-1]) if records else self._bounding_region()

    def _kind_picked(self, *_):
        kind = self.kind.currentData()
        if kind == self.current_kind():
            return
        if kind == "none":
            problems = self.document.edit(VAR + ("location",), DELETE, "Fix isolator positions")
        else:
            data = self.document.data()
            old = (data.get("optimization", {}).get("variables", {}) or {}).get("location") or {}
            loc = {"kind": kind}
            if kind in ("continuous", "discrete"):
                loc["regions"] = old.get("regions") or [self._bounding_region()]
            if kind == "discrete":
                loc["grid_mm"] = old.get("grid_mm", 10.0)
            if kind == "candidates":
                loc["candidates_mm"] = old.get("candidates_mm") or [list(i.position_mm) for i in
                                                                    self.document.model.isolators]
            problems = self.document.edit(VAR + ("location",), loc, f"Optimise isolator locations ({kind})")
        self.error.show_problems(problems)
        if problems:
            self.refresh()


class OptimizationPanel(StudyPanel):
    title = "Optimization"
    study_name = "optimization"
    intro = ("Finds the isolator stiffness, orientation and/or location that minimise the objective while meeting "
             "every limit (Limits and objective page): differential evolution, then an SLSQP polish with the "
             "limits as constraints. Stop keeps the best design found so far.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.setup_tabs = QTabWidget()
        self.setup_tabs.tabBar().setFocusPolicy(Qt.FocusPolicy.NoFocus)
        # short tab names (the page must fit a 1280-pixel window beside the layout view); the long ones as tips
        for page, name, tip in (
                (self._build_variables(), "Design variables", "Design variables (thesis Table 2.1)"),
                (LocationEditor(document), "Locations", "Isolator locations"),
                (PartEditor(document), "Parts", "Catalog part choice: which isolator type each isolator is"),
                (self._build_solver(), "Solver", "Solver: differential evolution, then an SLSQP polish"),
                (self._build_robust_pareto(), "Robust / trade-off", "Robust optimization and trade-off front")):
            self.setup_tabs.setTabToolTip(self.setup_tabs.addTab(page, name), tip)
        self.location = self.setup_tabs.widget(1)
        self.parts = self.setup_tabs.widget(2)
        # the set-up above, the run and its results below a handle: drag it down for a longer
        # candidate list or location table, up for a taller plot
        self.split = QSplitter(Qt.Orientation.Vertical)
        self.split.setChildrenCollapsible(False)
        self.split.addWidget(self.setup_tabs)
        lower = QWidget()
        page_layout, self.layout_ = self.layout_, QVBoxLayout(lower)
        self.layout_.setContentsMargins(0, 0, 0, 0)
        self.scenario = QLabel()
        self.scenario.setWordWrap(True)
        self.add(self.scenario)
        self.problem_error = self.add(ErrorLabel())
        self._build_run_bar()
        self._build_results()
        self.layout_ = page_layout
        self.split.addWidget(lower)
        self.split.setStretchFactor(0, 0)
        self.split.setStretchFactor(1, 1)
        self.add(self.split, 1)
        self.result: OptimizationResult | None = None
        self.best: BestSoFar | None = None  # the latest snapshot of the running optimization
        self.live: list[tuple[float, float, int]] = []
        self._run_project: Project | None = None
        self._run_results = None
        self._type_values: tuple = (None, {})  # (key, {type name: (stiffness, loss factor)}) of the run
        self.connect_runner()
        self.apply_button.clicked.connect(self.apply_design)
        self.when_visible(document.project_changed, self.refresh_problem)
        document.units_changed.connect(self._units_changed)
        self.refresh_problem()

    # -- construction ---------------------------------------------------------------------
    def _build_variables(self):
        v, d = VariablesModel(), self.document
        box = QWidget()
        lay = QHBoxLayout(box)
        f = form()
        self.isolator_type = ChoiceField(d, VAR + ("isolator_type",),
                                         [("single", "single type (shared)"), ("individual", "individual types")],
                                         default=v.isolator_type, text="Edit isolator type")
        self.axial_axis = ChoiceField(d, VAR + ("axial_axis",), [("p", "p"), ("q", "q"), ("r", "r")],
                                      default=v.axial_axis, text="Edit axial axis")
        self.k_axial = RangeField(d, VAR + ("axial_stiffness_n_per_m",), kind="stiffness", label="Axial stiffness",
                                  check=POSITIVE, modes=(("absent", "project's"), ("fixed", "fixed"),
                                                         ("range", "optimise")), text="Edit axial stiffness")
        self.ratio = RangeField(d, VAR + ("axial_to_radial",), "-", default=v.axial_to_radial, label="Axial / radial",
                                check=POSITIVE, modes=(("fixed", "fixed"), ("range", "optimise")),
                                text="Edit axial/radial ratio")
        self.orientation = RangeField(d, VAR + ("orientation_deg",), "deg", label="Orientation bounds",
                                      modes=(("absent", "project's"), ("range", "optimise")),
                                      text="Edit orientation bounds")
        f.addRow("Isolator type", self.isolator_type)
        f.addRow("Axial axis", self.axial_axis)
        f.addRow("Axial stiffness", self.k_axial)
        f.addRow("Axial / radial", self.ratio)
        f.addRow("Orientation angles", self.orientation)
        self.part_note = NoteLabel()
        # one line: a wrapped label's minimum height (its text at its narrowest) would make every setup tab taller
        self.part_note.setWordWrap(False)
        self.part_note.setToolTip("A part sets each isolator's stiffness and loss factor: the isolator type sharing, "
                                  "the axial stiffness and the axial / radial ratio are not used with a part choice.")
        f.addRow(self.part_note)
        lay.addLayout(f, 1)
        d.project_changed.connect(self._refresh_part_exclusions)
        self._refresh_part_exclusions()
        return box

    def _refresh_part_exclusions(self):
        """With a part choice the part sets the stiffness: its variables are off (unless the file still has them)."""
        var = get_in(self.document.snapshot(), VAR, None) or {}
        part = var.get("part") is not None
        for field, used in ((self.k_axial, "axial_stiffness_n_per_m" in var),
                            (self.ratio, isinstance(var.get("axial_to_radial"), list)),
                            (self.isolator_type, False)):
            field.setEnabled(not part or used)
            field.setToolTip("set by the part (Parts tab)" if part else "")
        self.part_note.show_problems(
            ["Part choice is on (Parts tab): the parts set stiffness and loss factor; the fields above are unused."]
            if part else [])

    def _build_solver(self):
        s, d = SettingsModel(), self.document
        box = QWidget()
        row = QHBoxLayout(box)
        left, right = form(), form()
        self.seed = IntField(d, SET + ("seed",), "", default=s.seed, label="Seed", check=NONNEGATIVE,
                             text="Edit seed")
        self.population = IntField(d, SET + ("population",), "", default=s.population, label="Population",
                                   check=Check(lo=4, hi=10_000, whole=True), text="Edit population")
        self.generations = IntField(d, SET + ("generations",), "", default=s.generations, label="Generations",
                                    check=WHOLE_POSITIVE, text="Edit generations")
        self.stall = IntField(d, SET + ("stall_generations",), "", default=s.stall_generations,
                              label="Stall generations", check=WHOLE_POSITIVE, text="Edit stall generations")
        self.time_limit = NumberField(d, SET + ("time_limit_s",), "s", default=s.time_limit_s, label="Time limit",
                                      check=POSITIVE, text="Edit time limit")
        self.mutation = RangeField(d, SET + ("mutation",), "", default=s.mutation, label="Mutation",
                                   check=Check(lo=0.0, hi=2.0), modes=(("fixed", "fixed"), ("range", "dither")),
                                   text="Edit mutation")
        self.mutation.setToolTip("differential weight F: a number, or [min, max] dithered per generation (0 to 2)")
        self.crossover = NumberField(d, SET + ("crossover",), "", default=s.crossover, label="Crossover",
                                     check=Check(lo=0.0, hi=1.0), text="Edit crossover")
        self.workers = IntField(d, SET + ("workers",), "", default=s.workers, label="Worker threads",
                                check=Check(lo=1, hi=64, whole=True), text="Edit workers")
        self.restarts = IntField(d, SET + ("restarts",), "", default=s.restarts, label="Restarts",
                                 check=Check(lo=0, hi=100, whole=True), text="Edit restarts")
        self.polish = BoolField(d, SET + ("polish",), "SLSQP polish, limits as constraints",
                                default=s.polish, text="Edit polish")
        for label, w in (("Seed", self.seed), ("Population", self.population), ("Generations", self.generations),
                         ("Stall generations", self.stall), ("Time limit", self.time_limit)):
            left.addRow(label, w)
        for label, w in (("Mutation", self.mutation), ("Crossover", self.crossover), ("Worker threads", self.workers),
                         ("Restarts", self.restarts), ("Polish", self.polish)):
            right.addRow(label, w)
        row.addLayout(left, 1)
        row.addLayout(right, 1)
        return box

    def _build_robust_pareto(self):
        """optimization.robust (Monte Carlo scoring, chance constraints) and optimization.pareto (front)."""
        from ..io.schema import RobustModel
        from ..optim.pareto import PARETO_QUANTITIES

        d, rb = self.document, RobustModel()
        box = QWidget()
        row = QHBoxLayout(box)
        left, right = form(), form()
        self.robust_on = QCheckBox("Robust: each design over Monte Carlo samples")
        self.robust_on.setToolTip("Every design is scored over the same samples of the tolerances "
                                  "set on the Monte Carlo page (common random numbers).")
        self.robust_samples = IntField(d, ROB + ("samples",), "", default=rb.samples, label="Samples",
                                       check=Check(lo=2, hi=100_000, whole=True), text="Edit robust samples")
        self.robust_statistic = ChoiceField(d, ROB + ("statistic",), [("mean", "mean"),
                                            ("mean_plus_3sigma", "mean + 3 sigma"), ("p99", "99th percentile")],
                                            default=rb.statistic, text="Edit robust statistic")
        self.robust_probability = NumberField(d, ROB + ("max_violation_probability",), "",
                                              default=rb.max_violation_probability,
                                              label="Max. violation probability", check=Check(lo=0.0, hi=0.999),
                                              text="Edit violation probability")
        self.robust_check = IntField(d, ROB + ("check_samples",), "", default=rb.check_samples,
                                     label="Check samples", check=Check(lo=2, hi=1_000_000, whole=True),
                                     text="Edit check samples")
        left.addRow(self.robust_on)
        for label, w in (("Samples", self.robust_samples), ("Objective statistic", self.robust_statistic),
                         ("Max. violation probability", self.robust_probability),
                         ("Fresh check samples", self.robust_check)):
            left.addRow(label, w)
        self.pareto_on = QCheckBox("Trade-off front against a second quantity")
        labels = {spec.key: spec.label for spec in LIMITS}
        self.pareto_second = ChoiceField(d, PAR + ("second",), [(k, labels[k]) for k in PARETO_QUANTITIES],
                                         default="static_deflection_mm", text="Edit front quantity")
        self.pareto_points = IntField(d, PAR + ("points",), "", default=7, label="Points",
                                      check=Check(lo=2, hi=100, whole=True), text="Edit front points")
        right.addRow(self.pareto_on)
        right.addRow("Second quantity", self.pareto_second)
        right.addRow("Points", self.pareto_points)
        row.addLayout(left, 1)
        row.addLayout(right, 1)
        self.robust_on.toggled.connect(lambda on: self._toggle_section(ROB, on, {}, "robust optimization"))
        self.pareto_on.toggled.connect(lambda on: self._toggle_section(
            PAR, on, {"second": "static_deflection_mm", "points": 7}, "trade-off front"))
        d.project_changed.connect(self._refresh_sections)
        self._refresh_sections()
        return box

    def _toggle_section(self, path, on, value, what):
        present = get_in(self.document.snapshot(), path, None) is not None
        if on != present:
            self.document.edit(path, value if on else DELETE, f"{'Add' if on else 'Remove'} {what}")

    def _refresh_sections(self):
        snap = self.document.snapshot()
        for box, path, fields in ((self.robust_on, ROB, (self.robust_samples, self.robust_statistic,
                                                         self.robust_probability, self.robust_check)),
                                  (self.pareto_on, PAR, (self.pareto_second, self.pareto_points))):
            on = get_in(snap, path, None) is not None
            box.blockSignals(True)
            box.setChecked(on)
            box.blockSignals(False)
            for f in fields:
                f.setEnabled(on)

    def _build_run_bar(self):
        run = QHBoxLayout()
        self.run_button = QPushButton("Run optimization")
        self.run_button.setToolTip("Analysis ▸ Run optimization (Ctrl+Shift+O)")
        self.stop_button = QPushButton("Stop")
        self.stop_button.setEnabled(False)
        self.apply_button = QPushButton("Apply design")
        self.apply_button.setEnabled(False)
        self.apply_button.setToolTip("Replace the project's isolators by the best design (Edit ▸ Undo reverts it)")
        self.progress = QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.setFormat("%p %")
        for w in (self.run_button, self.stop_button, self.progress, self.apply_button):
            run.addWidget(w, 1 if w is self.progress else 0)
        self.layout_.addLayout(run)
        self.message = QLabel("Not run yet.")
        self.message.setWordWrap(True)
        self.add(self.message)
        self.stale_note = self.add(NoteLabel())
        self.error = self.add(ErrorLabel())

    def _build_results(self):
        self.tabs = ResultTabs()
        # choosing a tab must not move keyboard focus (the page would scroll to it)
        self.tabs.tabBar().setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.tabs.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.convergence = PlotView("Convergence", "elapsed time [s]", "best objective")
        self.tabs.addTab(self.convergence, "Convergence")
        page = QWidget()
        page_lay = QVBoxLayout(page)
        page_lay.setContentsMargins(4, 4, 4, 4)
        self.design_summary = QLabel("No design yet: run the optimization.")
        self.design_summary.setWordWrap(True)
        self.design_summary.setTextFormat(Qt.TextFormat.RichText)
        page_lay.addWidget(self.design_summary)
        self.design_table = CopyTable()
        page_lay.addWidget(self.design_table, 1)
        self.tabs.addTab(page, "Best design")
        self.limits_table = CopyTable()
        self.tabs.addTab(self.limits_table, "Limits")
        self.compare_table = CopyTable()
        self.tabs.addTab(self.compare_table, "Before / after")
        self.tabs.addTab(self._build_compare_page(), "Before / after plot")
        self.robust_table = CopyTable()
        self.tabs.addTab(self.robust_table, "Robust")
        self.tabs.addTab(self._build_pareto_page(), "Trade-off front")
        self.tabs.setMinimumHeight(250)
        self.add(self.tabs, 1)

    def _build_compare_page(self) -> QWidget:
        """The before / after overlay (the numbers are on the next tab)."""
        page = QWidget()
        lay = QVBoxLayout(page)
        lay.setContentsMargins(4, 4, 4, 4)
        top = QHBoxLayout()
        top.addWidget(QLabel("Point:"))
        self.compare_point = QComboBox()
        top.addWidget(self.compare_point)
        top.addWidget(QLabel("Axis:"))
        self.compare_axis = QComboBox()
        self.compare_axis.addItems(["x", "y", "z"])
        self.compare_axis.setCurrentIndex(1)
        top.addWidget(self.compare_axis)
        top.addStretch(1)
        lay.addLayout(top)
        self.compare_plot = PlotView("Before / after", "frequency [Hz]", "", log_x=True, log_y=True)
        self.compare_plot.plot_widget.setMinimumHeight(150)
        lay.addWidget(self.compare_plot, 1)
        for c in (self.compare_point, self.compare_axis):
            c.currentIndexChanged.connect(lambda *_: self.draw_compare())
        return page

    def _build_pareto_page(self) -> QWidget:
        """The trade-off front (optimization.pareto): plot, points table, apply the selected point."""
        page = QWidget()
        lay = QVBoxLayout(page)
        lay.setContentsMargins(4, 4, 4, 4)
        self.pareto_plot = PlotView("Trade-off front", "second quantity", "objective")
        self.pareto_plot.plot_widget.setMinimumHeight(150)
        lay.addWidget(self.pareto_plot, 1)
        self.pareto_table = CopyTable()
        self.pareto_table.setSelectionBehavior(QTableWidget.SelectionBehavior.SelectRows)
        self.pareto_table.setSelectionMode(QTableWidget.SelectionMode.SingleSelection)
        self.pareto_table.setMaximumHeight(160)
        lay.addWidget(self.pareto_table)
        bar = QHBoxLayout()
        self.pareto_note = QLabel("No front: add optimization.pareto (second quantity, points) to the project.")
        self.pareto_note.setWordWrap(True)
        bar.addWidget(self.pareto_note, 1)
        self.pareto_apply = QPushButton("Apply selected point")
        self.pareto_apply.setEnabled(False)
        self.pareto_apply.setToolTip("Replace the project's isolators by the selected front point's design "
                                     "(Edit ▸ Undo reverts it)")
        bar.addWidget(self.pareto_apply)
        lay.addLayout(bar)
        self.pareto_table.itemSelectionChanged.connect(self._pareto_selected)
        self.pareto_apply.clicked.connect(self.apply_pareto_point)
        return page

    def pareto_index(self) -> int | None:
        """The selected front point (row of the front), or None."""
        front = None if self.result is None else self.result.get("pareto")
        rows = {i.row() for i in self.pareto_table.selectedIndexes()}
        if front is None or len(rows) != 1:
            return None
        row = rows.pop()
        return row if row < len(front.points) else None

    def _pareto_selected(self):
        i = self.pareto_index()
        self.pareto_apply.setEnabled(i is not None and not self.runner.running)
        self.draw_pareto(i)

    def fill_pareto(self):
        front = None if self.result is None else self.result.get("pareto")
        if front is None:
            self.pareto_table.fill([], [])
            self.pareto_plot.clear()
            self.pareto_note.setText("No front: add optimization.pareto (second quantity, points) to the project.")
            self.pareto_apply.setEnabled(False)
            return
        headers = ["Point", f"{front.second_label} [{front.second_unit}]", f"objective [{front.objective_unit}]",
                   f"bound [{front.second_unit}]"]
        rows = [[f"{i + 1}", fmt_num(p.second), fmt_num(p.objective), fmt_num(p.epsilon)]
                for i, p in enumerate(front.points)]
        rows += [[f"({why})", fmt_num(p.second), fmt_num(p.objective), fmt_num(p.epsilon)]
                 for p, why in front.dropped]
        self.pareto_table.fill(headers, rows)
        self.pareto_note.setText(f"{len(front.points)} non-dominated points, {len(front.dropped)} dropped, "
                                 f"{front.elapsed_s:.1f} s. Select a point to apply its design.")
        self.draw_pareto(None)

    def draw_pareto(self, selected=None):
        front = None if self.result is None else self.result.get("pareto")
        pv = self.pareto_plot
        pv.begin()
        if front is not None and front.points:
            q = np.array([p.second for p in front.points])
            f = np.array([p.objective for p in front.points])
            pv.add_curve("front", q, f, color="#1f77b4", symbol="o", size=7)
            if selected is not None:
                pv.add_curve("selected", q[selected:selected + 1], f[selected:selected + 1], color="#c62828",
                             width=0, symbol="o", size=12)
                pv.curves["selected"].setPen(None)
        pv.end()
        if front is not None:
            pv.set_labels(x_label=f"{front.second_label} [{front.second_unit}]",
                          y_label=f"objective [{front.objective_unit}]")
        pv.autorange()

    def apply_pareto_point(self) -> list[str]:
        """Replace the project's isolators by the selected front point's design (one undoable edit)."""
        i = self.pareto_index()
        if i is None:
            problems = ["select a point of the front first"]
        elif not self.result_current():
            problems = ["the optimization ran on an earlier design: the project has changed since — the design "
                        "was not applied"]
        else:
            point = self.result.pareto.points[i]
            try:
                model = point.result.apply_to(self.document.model)
            except (ValueError, IsolabError) as exc:
                problems = [str(exc)]
            else:
                problems = self.document.apply(model, f"Apply trade-off point {i + 1}")
        self.error.show_problems(problems)
        return problems

    def fill_robust(self):
        """The report's nominal / robust / fresh-sample table (optimization.robust)."""
        r = self.result
        table = None if r is None else next((t for t in optimization_tables_robust(r)), None)
        if table is None:
            self.robust_table.fill(["robust"], [["(no robust optimization: add optimization.robust)"]])
            return
        self.robust_table.show_table(table, self.document.units)

    # -- problem ---------------------------------------------------------------------------
    def problem(self) -> OptimizationProblem:
        return OptimizationProblem.from_project(self.document.project)

    def refresh_problem(self):
        if self.document.model.optimization is None:
            self.scenario.setText("The project has no optimization section yet: set the limits and objective, and "
                                  "choose the design variables above.")
            self.problem_error.show_problems([])
            return
        try:
            problem = self.problem()
        except IsolabError as exc:
            self.scenario.setText("")
            self.problem_error.show_problems([str(exc)])
            return
        self.problem_error.show_problems([])
        names = ", ".join(v.name for v in problem.variables[:8]) + (" …" if problem.size > 8 else "")
        self.scenario.setText(f"<b>Scenario:</b> {problem.scenario} — {problem.size} variable"
                              f"{'s' if problem.size != 1 else ''} ({names}); objective in {problem.objective_unit}.")

    # -- running ---------------------------------------------------------------------------
    def run(self) -> int:
        project = self.document.project
        try:
            OptimizationProblem.from_project(project)
        except IsolabError as exc:
            self.error.show_problems([str(exc)])
            return 0
        self.error.show_problems([])
        self._run_project = project
        self._run_results = compute_results(project)
        self.live = []
        self.result = None
        self.best = None
        self.apply_button.setEnabled(False)
        self.progress.setValue(0)
        self.message.setText("Starting…")
        self.convergence.clear()
        self.compare_plot.clear()
        self.design_table.fill([], [])
        self.design_summary.setText("Running: the best design so far appears here.")
        return self.runner.start(lambda progress, cancel: optimize_project(
            project, progress=progress, cancel=cancel, on_best=progress.partial))

    def clear_study(self):
        """Forget the shown result (a new or opened project)."""
        self.result = None
        self.best = None
        self.live = []
        self._run_project = None
        self._run_results = None
        self.apply_button.setEnabled(False)
        self.progress.setValue(0)
        self.message.setText("Not run yet.")
        self.error.show_problems([])
        self.convergence.clear()
        self.compare_plot.clear()
        self.design_summary.setText("No design yet: run the optimization.")
        for t in (self.design_table, self.limits_table, self.compare_table, self.robust_table, self.pareto_table):
            t.fill([], [])
        self.pareto_plot.clear()
        self.pareto_apply.setEnabled(False)

    def study_state_changed(self, stale: bool) -> None:
        r = self.result
        self.apply_button.setEnabled(r is not None and r.analysis is not None and not stale
                                     and not self.runner.running)

    def _units_changed(self):
        if self.result is not None:
            self.fill_design(self.result.design, self.result)
            self.draw_compare()
        elif self.best is not None:
            self.fill_design(self.best.design, self.best)

    def _on_partial(self, snapshot):
        """A :class:`BestSoFar` of the running optimization: the Best design tab follows it."""
        if not isinstance(snapshot, BestSoFar) or self.result is not None:
            return
        self.best = snapshot
        self._summarise_best("running")
        self.fill_design(snapshot.design, snapshot)
        if math.isfinite(snapshot.objective):
            # the best design changes only through these snapshots: they are the convergence curve
            self.live.append((snapshot.elapsed_s, snapshot.objective, snapshot.n_violated))
            self.draw_convergence()

    def _summarise_best(self, when):
        b = self.best
        state = "every limit met" if b.feasible else f"{b.n_violated} limit(s) violated"
        self.design_summary.setText(
            f"<b>Best so far</b> ({when}): objective {fmt_num(b.objective)} {b.objective_unit}, {state} — "
            f"found by the {PHASES.get(b.phase, b.phase)} after {b.evaluations} designs, {b.elapsed_s:.3g} s"
            f"{self._parts_suffix(b.design)}. {_CHANGED}")

    def _on_finished(self, result):
        self.progress.setValue(1000)
        self.show_result(result)

    def _on_cancelled(self, partial):
        if isinstance(partial, OptimizationResult):
            self.show_result(partial)
        else:
            self.message.setText("Stopped.")
            if self.best is not None:
                self._summarise_best("stopped")

    def _on_failed(self, message):
        self.error.show_problems([f"Optimization failed: {message}"])
        self.message.setText("Failed.")
        if self.best is not None:
            self._summarise_best("the run failed")

    # -- results ---------------------------------------------------------------------------
    def show_result(self, result: OptimizationResult):
        self.result = result
        head = f"objective {fmt_num(result.objective)} {result.objective_unit}"
        if result.cancelled:
            text = f"<b>Stopped</b>: the best design so far, {head}."
        elif result.feasible:
            text = f"<b>Feasible</b>: {head}, every limit met."
        else:
            text = f"<b>Not feasible</b>: {head}; {result.message}."
        self.message.setText(f"{text} {result.evaluations} designs, {result.nit} generations, "
                             f"{result.elapsed_s:.1f} s.")
        self.message.setTextFormat(Qt.TextFormat.RichText)
        self.draw_convergence()
        state = "every limit met" if result.feasible else f"{len(result.violations)} limit(s) violated"
        self.design_summary.setText(
            f"<b>{'Stopped' if result.cancelled else 'Final'} design</b>: objective {fmt_num(result.objective)} "
            f"{result.objective_unit}, {state} (analysed){self._parts_suffix(result.design)}. {_CHANGED}")
        self.fill_design(result.design, result)
        self.fill_limits()
        self.fill_compare()
        self.fill_robust()
        self.fill_pareto()
        names = list(result.analysis.point_names) if result.analysis is not None else []
        cur = self.compare_point.currentText()
        self.compare_point.blockSignals(True)
        self.compare_point.clear()
        self.compare_point.addItems(names)
        if cur in names:
            self.compare_point.setCurrentText(cur)
        self.compare_point.blockSignals(False)
        self.draw_compare()
        if self._run_project is not None:
            self.document.set_study(self.study_name, result, self._run_project.model)
        self._show_stale()

    def history(self):
        """(elapsed [s], best objective, violated) — the result's history, or the live one while running."""
        if self.result is not None and self.result.history:
            return [(h["elapsed_s"], h["best_objective"], h["violated"]) for h in self.result.history
                    if h.get("best_objective") is not None and math.isfinite(h["best_objective"])]
        return list(self.live)

    def draw_convergence(self):
        hist = self.history()
        pv = self.convergence
        pv.begin()
        if hist:
            t = np.array([h[0] for h in hist])
            best = np.array([h[1] for h in hist])
            violated = np.array([h[2] for h in hist])
            pv.add_curve("best objective", t, best, color="#1f77b4", symbol="o", size=5)
            if np.any(violated > 0):
                pv.add_curve("limits violated", t[violated > 0], best[violated > 0], color="#c62828", width=0,
                             symbol="x")
                pv.curves["limits violated"].setPen(None)
        pv.end()
        unit = self.result.objective_unit if self.result is not None else ""
        pv.set_labels(y_label=f"best objective [{unit}]" if unit else "best objective")
        pv.autorange()

    def design_headers(self, parts: bool = False) -> list[str]:
        units = self.document.units
        return ["Isolator"] + ["Part"] * parts + [
            f"{label} [{units.symbol(kind) if kind in ('length', 'stiffness') else kind}]"
            for label, kind, _ in DESIGN_COLUMNS]

    def design_cells(self, d) -> list[str]:
        """One design row as text (display units; 5 significant digits: 10342 N/m)."""
        units = self.document.units
        out = []
        for _, kind, get in DESIGN_COLUMNS:
            v = float(get(d))
            if kind in ("length", "stiffness"):
                v = units.show(kind, v)
            out.append(fmt_num(v, ".5g", zero=1e-9))
        return out

    def _part_values(self, design) -> dict:
        """Static stiffness and loss factor of each type a design names: ``{name: (k, eta)}``."""
        from ..io.records import isolator_type_from_record

        if self._run_project is None:
            return {}
        records = tuple(getattr(design, "part_types", ()) or ())
        key = (id(self._run_project), tuple(rec.name for rec in records))
        if self._type_values[0] == key:  # the snapshots of a run share their candidates
            return self._type_values[1]
        values = {}
        for j, rec in enumerate(records):
            try:
                t = isolator_type_from_record(rec, f"part[{j}]")
            except IsolabError:
                continue
            values[t.name] = (list(map(float, t.stiffness_n_per_m)), float(t.nominal_loss_factor))
        try:
            own = self._run_project.isolator_types()
        except IsolabError:
            own = {}
        for name, t in own.items():
            values[name] = (list(map(float, t.stiffness_n_per_m)), float(t.nominal_loss_factor))
        self._type_values = (key, values)
        return values

    @staticmethod
    def _with_type_values(d, values) -> dict:
        """A design row of an isolator of a type: the type's stiffness and loss factor where the row has none."""
        k_eta = values.get(d.get("type"))
        if k_eta is None:
            return d
        return {**d, "stiffness_n_per_m": d.get("stiffness_n_per_m") or k_eta[0],
                "loss_factor": d.get("loss_factor", k_eta[1])}

    def fill_design(self, design, source=None):
        """The Best design table: one row per isolator (display units); with parts, a Part column.

        ``source``: the result or snapshot the design belongs to (its candidate parts give the
        stiffness of an isolator of a part).
        """
        before = {iso.name: iso for iso in self._run_project.model.isolators} if self._run_project else {}
        values = self._part_values(source)
        parts = any(d.get("type") for d in design)
        rows, colors = [], {}
        shift = 1 + parts
        for i, d in enumerate(design):
            shown = self._with_type_values(d, values)
            vals = [float(get(shown)) for _, _, get in DESIGN_COLUMNS]
            old = before.get(d["name"])
            if old is not None:
                was = self._with_type_values(old.model_dump(exclude_none=True), values)
                prev = [float(get(was)) for _, _, get in DESIGN_COLUMNS]
                for c, (a, b) in enumerate(zip(vals, prev)):
                    if (math.isfinite(a) or math.isfinite(b)) and not math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9):
                        colors[(i, c + shift)] = "#1565c0"
                if parts and d.get("type") != old.type:
                    colors[(i, 1)] = "#1565c0"
            rows.append([d["name"]] + [d.get("type") or "—"] * parts + self.design_cells(shown))
        self.design_table.fill(self.design_headers(parts), rows, colors=colors)

    def _parts_suffix(self, design) -> str:
        text = self.parts_text(design)
        return f"; {text}" if text else ""

    @staticmethod
    def parts_text(design) -> str:
        """The parts of a design ('' without): ``part <b>A</b> for all 4 isolators``, or
        ``parts <b>A</b> × 3, <b>B</b> × 1`` (each isolator's in the Part column)."""
        from html import escape

        types = [d.get("type") for d in design]
        if not any(types):
            return ""
        counts: dict = {}
        for t in types:
            counts[t or "—"] = counts.get(t or "—", 0) + 1
        if len(counts) == 1:
            return f"part <b>{escape(str(types[0]))}</b> for all {len(types)} isolators"
        return "parts " + ", ".join(f"<b>{escape(t)}</b> × {n}" for t, n in counts.items()) + " (Part column)"

    def fill_limits(self):
        """The report's table: every limit before and after, the margin and state after."""
        r = self.result
        table = None
        if self._run_results is not None and self._run_results.ok:
            table = next((t for t in optimization_tables(Project(self._run_project.model, None),
                                                          self._run_results.analysis, r)
                          if t.key == "optimization_limits"), None)
        if table is None:
            self.limits_table.fill(["limit"], [["(no limits set)"]])
            return
        self.limits_table.show_table(table, self.document.units)

    def fill_compare(self):
        r = self.result
        headers = ["Quantity", "Unit", "Before", "After", "Change [%]"]
        rows = []
        before = self._run_results
        if before is None or not before.ok or r.analysis is None:
            self.compare_table.fill(headers, [["(the design before the run could not be analysed)", "", "", "", ""]])
            return

        def row(name, unit, a, b):
            change = (b - a) / abs(a) * 100 if a not in (0, None) and math.isfinite(a) else float("nan")
            rows.append([name, unit, fmt_num(a), fmt_num(b), fmt_num(change, "+.3g")])

        row("objective", r.objective_unit, objective_of(r.problem, before.analysis), r.objective)
        for i, (a, b) in enumerate(zip(before.analysis.modal.frequencies_hz, r.analysis.modal.frequencies_hz)):
            row(f"natural frequency f{i + 1}", "Hz", float(a), float(b))
        after = {s["name"]: s for s in r.limits}
        for c in before.limits:
            s = after.get(c.name)
            if s is not None:
                row(c.label, c.unit, float(c.display_value), s["value"])
        self.compare_table.fill(headers, rows)

    def draw_compare(self):
        """Before (dashed) and after (solid): the response PSD, or the harmonic amplitudes, at a point."""
        r, before = self.result, self._run_results
        pv = self.compare_plot
        if r is None or r.analysis is None or before is None or not before.ok or self.compare_point.currentIndex() < 0:
            pv.clear()
            return
        p, a = self.compare_point.currentIndex(), self.compare_axis.currentIndex()
        quantity = r.problem.quantity
        pv.begin()
        after_a = r.analysis
        if after_a.random is not None and before.analysis.random is not None:
            accel = quantity != "displacement"
            length, lf = self.document.units.for_unit("mm")
            for name, res, style, color in (("before", before.analysis, Qt.PenStyle.DashLine, "#777"),
                                            ("after", after_a, Qt.PenStyle.SolidLine, "#1f77b4")):
                rr = res.random
                if accel:
                    y, rms = rr.acceleration_psd_g2_per_hz[:, p, a], f"{rr.acceleration_grms[p, a]:.4g} g-rms"
                else:
                    y = rr.displacement_psd_m2_per_hz[:, p, a] * (MM_PER_M * lf) ** 2
                    rms = f"{rr.displacement_rms_m[p, a] * MM_PER_M * lf:.4g} {length}-rms"
                pv.add_curve(name, rr.frequencies_hz, y, color=color, width=2, style=style, label=f"{name} ({rms})")
            unit = "g²/Hz" if accel else f"{length}²/Hz"
            pv.set_labels(title=f"Response {'acceleration' if accel else 'displacement'} PSD at "
                                f"{self.compare_point.currentText()} {'xyz'[a]}: before (dashed) and after",
                          x_label="frequency [Hz]", y_label=f"PSD [{unit}]")
        elif after_a.harmonic is not None and before.analysis.harmonic is not None:
            for name, res, style, color in (("before", before.analysis, Qt.PenStyle.DashLine, "#777"),
                                            ("after", after_a, Qt.PenStyle.SolidLine, "#1f77b4")):
                h = res.harmonic
                order = np.argsort(h.frequencies_hz)
                pv.add_curve(name, h.frequencies_hz[order], h.acceleration_g[order, p, a], color=color, width=2,
                             style=style, symbol="o")
            pv.set_labels(title=f"Harmonic acceleration at {self.compare_point.currentText()} {'xyz'[a]}: "
                                "before (dashed) and after", x_label="tone frequency [Hz]",
                          y_label="amplitude [g]")
        for k, f in enumerate(after_a.modal.frequencies_hz):
            pv.add_vline(float(f), "", color="#1f77b4")
        pv.end()
        shown = [c.getOriginalDataset()[1] for c in pv.curves.values()]
        pv.clip_range(shown)

    def apply_design(self) -> list[str]:
        """Replace the project's isolators by the result's (one undoable edit).

        Refused when the project has changed since the run: the optimum belongs to that
        design (its isolators could lie outside a new body, its limits be others).
        """
        if self.result is None:
            problems = ["no optimization result to apply"]
        elif not self.result_current():
            problems = ["the optimization ran on an earlier design: the project has changed since (undo back to "
                        "it, or run the optimization again) — the design was not applied"]
        else:
            try:
                model = self.result.apply_to(self.document.model)
            except (ValueError, IsolabError) as exc:
                problems = [str(exc)]
            else:
                problems = self.document.apply(model, "Apply optimized design")
        self.error.show_problems(problems)
        if not problems:
            self.message.setText(self.message.text() + " — design applied to the project (Edit ▸ Undo reverts it).")
        return problems
