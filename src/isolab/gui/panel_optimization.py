"""The optimization panel: design variables (thesis Table 2.1), solver settings, Run /
Stop with a live convergence plot and the best design so far, the final design with
every limit's margin, a before/after comparison and *Apply design* (one undoable edit).

The engine is :func:`isolab.optim.optimize_project` (differential evolution, then
SLSQP with the limits as constraints); it runs on a worker thread. Its ``on_best``
snapshots (:class:`isolab.optim.BestSoFar`) come back as the worker's ``partial``
results, so a superseded run never shows its designs. Objective and limits are set on
the *Limits and objective* page.
"""

from __future__ import annotations

import math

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
from ..io.project import Project
from ..io.schema import SettingsModel, VariablesModel
from ..optim import BestSoFar, OptimizationProblem, OptimizationResult, objective_of, optimize_project
from .document import DELETE, compute_results
from .study_panel import StudyPanel
from .tables import RecordTable, pair_column, vector_column
from .widgets import (
    BoolField,
    ChoiceField,
    CopyTable,
    ErrorLabel,
    IntField,
    NumberField,
    PlotView,
    RangeField,
    fmt_num,
    form,
)

__all__ = ["OptimizationPanel", "LocationEditor"]

VAR = ("optimization", "variables")
SET = ("optimization", "settings")
#: BestSoFar.phase as the Best design tab names it
PHASES = {"global": "global search", "polish": "SLSQP polish", "neighbourhood": "neighbourhood search"}
_CHANGED = "Values changed from the project's are blue."

REGION_COLUMNS = [
    vector_column("x min [mm]", "x_mm", 0, default=(0.0, 0.0)), vector_column("x max [mm]", "x_mm", 1, default=(0.0, 0.0)),
    vector_column("y min [mm]", "y_mm", 0, default=(0.0, 0.0)), vector_column("y max [mm]", "y_mm", 1, default=(0.0, 0.0)),
    vector_column("z min [mm]", "z_mm", 0, default=(0.0, 0.0)), vector_column("z max [mm]", "z_mm", 1, default=(0.0, 0.0)),
]
CANDIDATE_COLUMNS = [pair_column("x [mm]", 0), pair_column("y [mm]", 1), pair_column("z [mm]", 2)]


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
        self.grid = NumberField(document, VAR + ("location", "grid_mm"), "mm", optional=True, text="Edit grid step")
        f.addRow("Grid step", self.grid)
        self.form = f
        lay.addLayout(f)
        self.regions = RecordTable(document, VAR + ("location", "regions"), REGION_COLUMNS,
                                   new_record=self._new_region, edit_text="Edit region",
                                   title="Regions (boxes; min = max: a plane)", compact=True)
        self.regions.view.setMinimumHeight(110)
        lay.addWidget(self.regions)
        self.candidates = RecordTable(document, VAR + ("location", "candidates_mm"), CANDIDATE_COLUMNS,
                                      new_record=lambda recs: list(recs[-1]) if recs else [0.0, 0.0, 0.0],
                                      edit_text="Edit candidate", title="Candidate points", compact=True)
        self.candidates.view.setMinimumHeight(110)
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
    intro = ("Finds the isolator stiffness, orientation and/or location that minimise the objective while meeting "
             "every limit (Limits and objective page): differential evolution, then an SLSQP polish with the "
             "limits as constraints. Stop keeps the best design found so far.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        v, s = VariablesModel(), SettingsModel()
        box = QGroupBox("Design variables (thesis Table 2.1)")
        lay = QHBoxLayout(box)
        f = form()
        self.isolator_type = ChoiceField(document, VAR + ("isolator_type",),
                                         [("single", "single type (shared)"),
                                          ("individual", "individual types")],
                                         default=v.isolator_type, text="Edit isolator type")
        self.axial_axis = ChoiceField(document, VAR + ("axial_axis",), [("p", "p"), ("q", "q"), ("r", "r")],
                                      default=v.axial_axis, text="Edit axial axis")
        self.k_axial = RangeField(document, VAR + ("axial_stiffness_n_per_m",), "N/m",
                                  modes=(("absent", "project's"), ("fixed", "fixed"),
                                         ("range", "optimise")), text="Edit axial stiffness")
        self.ratio = RangeField(document, VAR + ("axial_to_radial",), "-", default=v.axial_to_radial,
                                modes=(("fixed", "fixed"), ("range", "optimise")), text="Edit axial/radial ratio")
        self.orientation = RangeField(document, VAR + ("orientation_deg",), "deg",
                                      modes=(("absent", "project's"), ("range", "optimise")),
                                      text="Edit orientation bounds")
        f.addRow("Isolator type", self.isolator_type)
        f.addRow("Axial axis", self.axial_axis)
        f.addRow("Axial stiffness", self.k_axial)
        f.addRow("Axial / radial", self.ratio)
        f.addRow("Orientation angles", self.orientation)
        lay.addLayout(f, 1)
        self.location = LocationEditor(document)
        lay.addWidget(self.location, 1)
        self.add(box)
        box = QGroupBox("Solver (differential evolution + SLSQP)")
        row = QHBoxLayout(box)
        left, right = form(), form()
        self.seed = IntField(document, SET + ("seed",), "", default=s.seed, text="Edit seed")
        self.population = IntField(document, SET + ("population",), "", default=s.population, text="Edit population")
        self.generations = IntField(document, SET + ("generations",), "", default=s.generations,
                                    text="Edit generations")
        self.stall = IntField(document, SET + ("stall_generations",), "", default=s.stall_generations,
                              text="Edit stall generations")
        self.time_limit = NumberField(document, SET + ("time_limit_s",), "s", default=s.time_limit_s,
                                      text="Edit time limit")
        self.mutation = RangeField(document, SET + ("mutation",), "-", default=s.mutation,
                                   modes=(("fixed", "fixed"), ("range", "dithered in")), text="Edit mutation")
        self.crossover = NumberField(document, SET + ("crossover",), "-", default=s.crossover,
                                     text="Edit crossover")
        self.workers = IntField(document, SET + ("workers",), "", default=s.workers, text="Edit workers")
        self.restarts = IntField(document, SET + ("restarts",), "", default=s.restarts, text="Edit restarts")
        self.polish = BoolField(document, SET + ("polish",), "SLSQP polish, limits as constraints",
                                default=s.polish, text="Edit polish")
        for label, w in (("Seed", self.seed), ("Population", self.population), ("Generations", self.generations),
                         ("Stall generations", self.stall), ("Time limit", self.time_limit)):
            left.addRow(label, w)
        for label, w in (("Mutation", self.mutation), ("Crossover", self.crossover), ("Worker threads", self.workers),
                         ("Restarts", self.restarts), ("Polish", self.polish)):
            right.addRow(label, w)
        row.addLayout(left, 1)
        row.addLayout(right, 1)
        self.add(box)
        self.scenario = QLabel()
        self.scenario.setWordWrap(True)
        self.add(self.scenario)
        self.problem_error = self.add(ErrorLabel())
        run = QHBoxLayout()
        self.run_button = QPushButton("Run optimization")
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
        self.error = self.add(ErrorLabel())
        self.tabs = QTabWidget()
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
        self.tabs.setMinimumHeight(320)
        self.add(self.tabs, 1)
        self.result: OptimizationResult | None = None
        self.best: BestSoFar | None = None  # the latest snapshot of the running optimization
        self.live: list[tuple[float, float, int]] = []
        self._run_project: Project | None = None
        self._run_results = None
        self.connect_runner()
        self.apply_button.clicked.connect(self.apply_design)
        document.project_changed.connect(self.refresh_problem)
        self.refresh_problem()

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
        self.design_table.fill([], [])
        self.design_summary.setText("Running: the best design so far appears here.")
        return self.runner.start(lambda progress, cancel: optimize_project(
            project, progress=progress, cancel=cancel, on_best=progress.partial))

    def _on_partial(self, snapshot):
        """A :class:`BestSoFar` of the running optimization: the Best design tab follows it."""
        if not isinstance(snapshot, BestSoFar) or self.result is not None:
            return
        self.best = snapshot
        self._summarise_best("running")
        self.fill_design(snapshot.design)
        if math.isfinite(snapshot.objective):
            # the best design changes only through these snapshots: they are the convergence curve
            self.live.append((snapshot.elapsed_s, snapshot.objective, snapshot.n_violated))
            self.draw_convergence()

    def _summarise_best(self, when):
        b = self.best
        state = "every limit met" if b.feasible else f"{b.n_violated} limit(s) violated"
        self.design_summary.setText(
            f"<b>Best so far</b> ({when}): objective {fmt_num(b.objective)} {b.objective_unit}, {state} — "
            f"found by the {PHASES.get(b.phase, b.phase)} after {b.evaluations} designs, {b.elapsed_s:.3g} s. "
            f"{_CHANGED}")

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
        head = f"objective {result.objective:.5g} {result.objective_unit}"
        if result.cancelled:
            text = f"<b>Stopped</b>: the best design so far, {head}."
        elif result.feasible:
            text = f"<b>Feasible</b>: {head}, every limit met."
        else:
            text = f"<b>Not feasible</b>: {head}; {result.message}."
        self.message.setText(f"{text} {result.evaluations} designs, {result.nit} generations, "
                             f"{result.elapsed_s:.1f} s.")
        self.message.setTextFormat(Qt.TextFormat.RichText)
        self.apply_button.setEnabled(result.analysis is not None)
        self.draw_convergence()
        state = "every limit met" if result.feasible else f"{len(result.violations)} limit(s) violated"
        self.design_summary.setText(
            f"<b>{'Stopped' if result.cancelled else 'Final'} design</b>: objective {fmt_num(result.objective)} "
            f"{result.objective_unit}, {state} (analysed). {_CHANGED}")
        self.fill_design(result.design)
        self.fill_limits()
        self.fill_compare()
        if self._run_project is not None:
            self.document.set_study("optimization", result, self._run_project.model)

    def history(self):
        """(elapsed [s], best objective, violated) — the result's history, or the live one while running."""
        if self.result is not None and self.result.history:
            return [(h["elapsed_s"], h["best_objective"], h["violated"]) for h in self.result.history
                    if h.get("best_objective") is not None and math.isfinite(h["best_objective"])]
        return list(self.live)

    def draw_convergence(self):
        self.convergence.clear()
        hist = self.history()
        if not hist:
            return
        t = np.array([h[0] for h in hist])
        best = np.array([h[1] for h in hist])
        violated = np.array([h[2] for h in hist])
        self.convergence.add_curve("best objective", t, best, color="#1f77b4", symbol="o")
        self.convergence.curves["best objective"].setSymbolSize(5)
        if np.any(violated > 0):
            self.convergence.add_curve("limits violated", t[violated > 0], best[violated > 0], color="#c62828",
                                       width=0, symbol="x")
            self.convergence.curves["limits violated"].setPen(None)
        unit = self.result.objective_unit if self.result is not None else ""
        self.convergence.set_labels(y_label=f"best objective [{unit}]" if unit else "best objective")
        self.convergence.autorange()

    def fill_design(self, design):
        """The Best design table: one row per isolator (project-file dicts, mm, N/m, deg)."""
        before = {iso.name: iso for iso in self._run_project.model.isolators} if self._run_project else {}
        headers = ["Isolator", "x [mm]", "y [mm]", "z [mm]", "kp [N/m]", "kq [N/m]", "kr [N/m]", "η [-]",
                   "rx [deg]", "ry [deg]", "rz [deg]"]
        rows, colors = [], {}
        for i, d in enumerate(design):
            vals = list(d["position_mm"]) + list(d["stiffness_n_per_m"]) + [d.get("loss_factor", 0.0)] + list(
                d.get("orientation_deg", [0.0, 0.0, 0.0]))
            old = before.get(d["name"])
            if old is not None:
                prev = list(old.position_mm) + list(old.stiffness_n_per_m) + [old.loss_factor] + list(old.orientation_deg)
                for c, (a, b) in enumerate(zip(vals, prev)):
                    if not math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9):
                        colors[(i, c + 1)] = "#1565c0"
            rows.append([d["name"]] + [fmt_num(v, ".6g") for v in vals])
        self.design_table.fill(headers, rows, colors=colors)

    def fill_limits(self):
        r = self.result
        headers = ["Limit", "Value", "Limit value", "Unit", "Margin [%]", "State", "Where"]
        if not r.limits:
            self.limits_table.fill(headers, [["(no limits set)", "", "", "", "", "", ""]])
            return
        rows, colors = [], {}
        for i, s in enumerate(r.limits):
            state = "VIOLATED" if s["violated"] else ("active" if s["active"] else "ok")
            rows.append([s["label"], fmt_num(s["value"]), fmt_num(s["limit"]), s["unit"],
                         fmt_num(100 * s["margin"], ".3g"), state, s["where"]])
            colors[(i, 5)] = {"VIOLATED": "#c62828", "active": "#ef6c00", "ok": "#2e7d32"}[state]
        self.limits_table.fill(headers, rows, colors=colors)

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
            rows.append([name, unit, fmt_num(a), fmt_num(b), fmt_num(change, ".3g")])

        row("objective", r.objective_unit, objective_of(r.problem, before.analysis), r.objective)
        for i, (a, b) in enumerate(zip(before.analysis.modal.frequencies_hz, r.analysis.modal.frequencies_hz)):
            row(f"natural frequency f{i + 1}", "Hz", float(a), float(b))
        after = {s["name"]: s for s in r.limits}
        for c in before.limits:
            s = after.get(c.name)
            if s is not None:
                row(c.label, c.unit, float(c.display_value), s["value"])
        self.compare_table.fill(headers, rows)

    def apply_design(self) -> list[str]:
        """Replace the project's isolators by the result's (one undoable edit)."""
        if self.result is None:
            return ["no optimization result to apply"]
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
