"""The open project: one validated model, its file, undo history and analysis results.

Every panel reads and writes through :class:`ProjectDocument`. An edit is a whole
new project mapping; it is validated with the same code that loads files
(:func:`isolab.io.project.parse_project`), so an invalid value never reaches the
project: :meth:`ProjectDocument.apply` returns the problems instead, and the panel
shows them next to the field. Valid edits go on a ``QUndoStack`` (whole models, so
undo is exact) and schedule a re-analysis at the next pass of the event loop (edits of
one pass are analysed once). The document also keeps the studies' results with the
design each ran on, the typed values that were rejected, and the display units.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PySide6.QtCore import QObject, QThreadPool, QTimer, Signal
from PySide6.QtGui import QUndoCommand, QUndoStack

from ..core.analysis import AnalysisResult
from ..core.errors import IsolabError
from ..io.project import Project, ProjectError, load_project, parse_project, save_project
from ..io.schema import ProjectModel
from .plausibility import model_warnings, result_warnings
from .units import DisplayUnits
from .workers import TaskRunner

__all__ = ["ProjectDocument", "Results", "default_model", "set_in", "get_in", "DELETE", "compute_results"]

#: an analysis up to this long runs on the GUI thread right after an edit; a longer one
#: makes the next ones run on a worker thread [s]
FAST_ANALYSIS_S = 0.03

#: value for :func:`set_in` that removes the key (an optional setting left unset)
DELETE = object()


def get_in(data, path, default=None):
    """``data[path[0]][path[1]]...`` or ``default`` when a step is missing."""
    cur = data
    for key in path:
        try:
            cur = cur[key]
        except (KeyError, IndexError, TypeError):
            return default
        if cur is None:
            return default
    return cur


def set_in(data: dict, path, value) -> dict:
    """Set (or with :data:`DELETE` remove) ``value`` at ``path``, creating mappings on the way."""
    cur = data
    for key in path[:-1]:
        if isinstance(cur, dict):
            if cur.get(key) is None:
                cur[key] = {}
            cur = cur[key]
        else:
            cur = cur[key]
    last = path[-1]
    if value is DELETE:
        if isinstance(cur, dict):
            cur.pop(last, None)
        else:
            del cur[last]
    else:
        cur[last] = value
    return data


def default_model() -> ProjectModel:
    """The File ▸ New project: a 2 kg box of 200 x 100 x 150 mm on four corner mounts."""
    m, (a, b, c) = 2.0, (0.2, 0.1, 0.15)
    inertia = {"xx": m * (b * b + c * c) / 12, "yy": m * (a * a + c * c) / 12, "zz": m * (a * a + b * b) / 12}
    isolators = [
        {"name": f"I{i + 1}", "position_mm": [x, -50.0, z], "stiffness_n_per_m": [10000.0, 10000.0, 10000.0],
         "loss_factor": 0.2}
        for i, (x, z) in enumerate([(-90.0, 65.0), (90.0, 65.0), (90.0, -65.0), (-90.0, -65.0)])
    ]
    return ProjectModel.model_validate({
        "name": "Untitled",
        "body": {"mass_kg": m, "inertia_kgm2": inertia, "dimensions_mm": [200.0, 100.0, 150.0]},
        "isolators": isolators,
        "excitation": {"random": {"psd_g2_per_hz": [[20.0, 0.01], [2000.0, 0.01]]}},
    })


@dataclass(frozen=True)
class Results:
    """Analysis of one project model (the one in :attr:`model`).

    ``analysis`` is None when the layout cannot be analysed; ``error`` says why.
    ``limits`` are the limit checks, ``warnings`` the implausible inputs and results
    (:mod:`isolab.gui.plausibility`). ``frequencies_hz`` / ``transmissibility``
    (F, P, 3, 3) cover the project's ``analysis.frequency_range_hz`` on a grid that
    resolves every peak; they are computed on first use (only the Transmissibility
    page needs them).
    """

    model: ProjectModel
    analysis: AnalysisResult | None = None
    error: str | None = None
    limits: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    elapsed_s: float = 0.0
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def ok(self) -> bool:
        return self.analysis is not None

    @property
    def temperatures_c(self) -> list:
        """The operating temperatures analysed [°C] (empty for one analysis at the types' reference)."""
        if self.analysis is None or len(self.analysis.by_temperature) < 2:
            return []
        return [float(r.temperature_c) for r in self.analysis.by_temperature]

    def at_temperature(self, index: int) -> "Results":
        """These results at operating temperature ``index`` (the limits: the worst over all of them)."""
        temps = self.temperatures_c
        if not temps or index <= 0 or index >= len(temps):
            return self
        key = ("at", index)
        if key not in self._cache:
            self._cache[key] = Results(self.model, self.analysis.by_temperature[index], None, self.limits,
                                       self.warnings, self.elapsed_s)
        return self._cache[key]

    def _curves(self):
        if "t" not in self._cache:
            if self.analysis is None:
                self._cache["t"] = (None, None)
            else:
                self._cache["t"] = self.analysis.transmissibility(
                    range_hz=tuple(self.model.analysis.frequency_range_hz))
        return self._cache["t"]

    @property
    def frequencies_hz(self) -> np.ndarray | None:
        return self._curves()[0]

    @property
    def transmissibility(self) -> np.ndarray | None:
        return self._curves()[1]


def compute_results(project: Project) -> Results:
    """The analysis of ``project`` with its limit checks (:meth:`Project.analyze`) and its warnings."""
    t0 = time.perf_counter()
    model = project.model
    try:
        system = project.system()
    except IsolabError:
        system = None
    warnings = model_warnings(model, system)
    try:
        result = project.analyze()
    except (IsolabError, np.linalg.LinAlgError) as exc:
        return Results(model, None, str(exc), warnings=warnings, elapsed_s=time.perf_counter() - t0)
    warnings += result_warnings(model, result)
    return Results(model, result, None, list(result.checks), warnings, time.perf_counter() - t0)


def likely_slow(model: ProjectModel) -> bool:
    """True for a project whose analysis takes long (shock load cases, several temperatures)."""
    temperatures = model.analysis.temperatures_c or []
    return model.excitation.shock is not None or len(temperatures) > 1


class _ModelCommand(QUndoCommand):
    """One edit: the whole project before and after."""

    def __init__(self, document: "ProjectDocument", before: Project, after: Project, text: str):
        super().__init__(text)
        self._document = document
        self._before = before
        self._after = after

    def redo(self):
        self._document._set_project(self._after)

    def undo(self):
        self._document._set_project(self._before)


class ProjectDocument(QObject):
    """The open project (see the module docstring).

    Signals
    -------
    project_changed : the model changed (edit, undo/redo, new, open)
    project_replaced : a new or opened project replaced the old one (studies are gone)
    results_ready : :attr:`results` now belong to the current model
    dirty_changed(bool) : unsaved changes appeared or disappeared
    path_changed : the file name changed (open, save as, new)
    display_mode_changed(int) : the mode shape to show in the layout view (-1 = none)
    display_temperature_changed(int) : the operating temperature the result pages show
        (an index into ``analysis.temperatures_c``; :attr:`shown_results`)
    studies_changed : a Monte Carlo or optimization result was stored or cleared
    rejected_changed : a typed value was rejected, or a rejected one was corrected
    units_changed : the display units changed (:attr:`units`)
    """

    project_changed = Signal()
    project_replaced = Signal()
    results_ready = Signal()
    dirty_changed = Signal(bool)
    path_changed = Signal()
    display_mode_changed = Signal(int)
    display_temperature_changed = Signal(int)
    studies_changed = Signal()
    rejected_changed = Signal()
    units_changed = Signal()

    def __init__(self, parent=None, debounce_ms: int = 0):
        super().__init__(parent)
        self.undo_stack = QUndoStack(self)
        self._project = Project(default_model(), None)
        self._path: Path | None = None
        self._copied_from: Path | None = None
        self._results: Results | None = None
        self._dirty = False
        self._display_mode = -1
        self._display_temperature = 0
        self._studies: dict = {}
        self._rejected: dict[str, str] = {}
        self._units = DisplayUnits()
        self._snapshot = None
        # edits within one pass of the event loop are analysed once (0 ms: at the next pass)
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(debounce_ms)
        self._timer.timeout.connect(self._analyse_scheduled)
        # an analysis that is not reliably fast (shock, several temperatures, a slow machine)
        # runs on its own worker thread: the window never waits for it
        self._pool = QThreadPool(self)
        self._pool.setMaxThreadCount(1)
        self._analysis = TaskRunner(self, self._pool)
        self._analysis.finished.connect(self._analysed)
        self._analysis.failed.connect(self._analysis_failed)
        self._last_elapsed_s = 0.0
        self.undo_stack.cleanChanged.connect(self._update_dirty)
        self.undo_stack.indexChanged.connect(self._update_dirty)

    # -- state ---------------------------------------------------------------------------
    @property
    def model(self) -> ProjectModel:
        return self._project.model

    @property
    def project(self) -> Project:
        return self._project

    @property
    def path(self) -> Path | None:
        return self._path

    @property
    def copied_from(self) -> Path | None:
        """The file an untitled copy was opened from (a bundled example), else None."""
        return self._copied_from

    @property
    def dirty(self) -> bool:
        return self._dirty

    @property
    def results(self) -> Results | None:
        """The latest results; they may lag one pending re-analysis behind the model."""
        return self._results

    @property
    def results_current(self) -> bool:
        return self._results is not None and self._results.model is self.model

    @property
    def analysis_pending(self) -> bool:
        return self._timer.isActive() or self._analysis.running

    @property
    def analysis_in_background(self) -> bool:
        """True when the next edit's analysis runs on the worker thread (the last one was slow)."""
        return self._last_elapsed_s > FAST_ANALYSIS_S

    @property
    def display_mode(self) -> int:
        return self._display_mode

    def set_display_mode(self, index: int) -> None:
        if index != self._display_mode:
            self._display_mode = index
            self.display_mode_changed.emit(index)

    # -- operating temperature shown ---------------------------------------------------------
    @property
    def display_temperature(self) -> int:
        """Index of the operating temperature the result pages show (0: the first)."""
        return self._display_temperature

    def set_display_temperature(self, index: int) -> None:
        index = max(0, int(index))
        if index != self._display_temperature:
            self._display_temperature = index
            self.display_temperature_changed.emit(index)

    @property
    def shown_results(self) -> "Results | None":
        """:attr:`results` at the operating temperature chosen on the result pages.

        With several ``analysis.temperatures_c`` the analysis holds one result per
        temperature (``by_temperature``); the limit checks stay the worst over all.
        """
        res = self._results
        return None if res is None else res.at_temperature(self._display_temperature)

    # -- display units -----------------------------------------------------------------------
    @property
    def units(self) -> DisplayUnits:
        return self._units

    def set_units(self, key: str) -> None:
        """Show lengths, stiffness, forces and masses in another system (files keep theirs)."""
        if key != self._units.key:
            self._units = DisplayUnits(key)
            self.units_changed.emit()

    # -- studies -----------------------------------------------------------------------------
    def set_study(self, name: str, result, model: ProjectModel) -> None:
        """Keep the latest ``"montecarlo"`` / ``"optimization"`` result and the model it ran on."""
        self._studies[name] = (model, result)
        self.studies_changed.emit()

    def study(self, name: str, current_only: bool = False):
        """The latest result of a study (None if none, or if ``current_only`` and the model changed)."""
        model, result = self._studies.get(name, (None, None))
        if current_only and not self.study_current(name):
            return None
        return result

    def study_model(self, name: str) -> ProjectModel | None:
        """The model the latest result of a study ran on."""
        return self._studies.get(name, (None, None))[0]

    def study_current(self, name: str) -> bool:
        """True while the project is the design the study ran on (an undo back to it counts)."""
        model = self.study_model(name)
        return model is not None and (model is self.model or model == self.model)

    # -- rejected inputs ----------------------------------------------------------------------
    @property
    def rejected(self) -> dict[str, str]:
        """``{input: message}`` of typed values that were rejected and are still shown."""
        return dict(self._rejected)

    def set_rejected(self, key: str, message: str | None) -> None:
        """Record (``message``) or clear (None) a rejected value of the input ``key``."""
        if message:
            if self._rejected.get(key) != message:
                self._rejected[key] = message
                self.rejected_changed.emit()
        elif key in self._rejected:
            del self._rejected[key]
            self.rejected_changed.emit()

    def snapshot(self) -> dict:
        """The project as a plain mapping (file keys), cached per model: read it, never change it."""
        if self._snapshot is None or self._snapshot[0] is not self.model:
            self._snapshot = (self.model, self.model.model_dump(mode="python", exclude_none=True))
        return self._snapshot[1]

    def data(self) -> dict:
        """A deep, mutable copy of the project as a plain mapping (file keys), to edit."""
        return copy.deepcopy(self.snapshot())

    # -- editing ---------------------------------------------------------------------------
    def validate(self, data) -> tuple[Project | None, list[str]]:
        """``(project, [])`` for a valid mapping/model, ``(None, problems)`` otherwise."""
        if isinstance(data, ProjectModel):
            data = data.model_dump(mode="python", exclude_none=True)
        try:
            return parse_project(data, None), []
        except ProjectError as exc:
            return None, exc.problems

    def apply(self, data, text: str = "Edit") -> list[str]:
        """Replace the project by ``data`` (undoably) if it is valid; else return its problems."""
        project, problems = self.validate(data)
        if project is None:
            return problems
        if project.model == self.model:
            return []
        self.undo_stack.push(_ModelCommand(self, self._project, Project(project.model, self._path), text))
        return []

    def edit(self, path, value, text: str | None = None) -> list[str]:
        """Set one key (``path`` of keys/indices; ``value`` may be :data:`DELETE`)."""
        data = set_in(self.data(), tuple(path), value)
        return self.apply(data, text or f"Edit {'.'.join(str(p) for p in path)}")

    def _set_project(self, project: Project) -> None:
        self._project = project
        self.project_changed.emit()
        self._timer.start()

    def _update_dirty(self, *_):
        dirty = not self.undo_stack.isClean()
        if dirty != self._dirty:
            self._dirty = dirty
            self.dirty_changed.emit(dirty)

    # -- files -----------------------------------------------------------------------------
    def _replace(self, project: Project, path: Path | None, copied_from: Path | None = None) -> None:
        self._timer.stop()
        self.undo_stack.clear()
        self.undo_stack.setClean()
        self._project = project
        self._path = path
        self._copied_from = copied_from
        self._studies = {}
        self._rejected = {}
        self._update_dirty()
        self.set_display_mode(-1)
        self.set_display_temperature(0)
        self.project_replaced.emit()
        self.studies_changed.emit()
        self.rejected_changed.emit()
        self.path_changed.emit()
        self.project_changed.emit()
        self._last_elapsed_s = 0.0
        if likely_slow(project.model):
            self._results = None  # the pages say "analysing" until the worker's results arrive
            self.results_ready.emit()
            self._last_elapsed_s = float("inf")
            self._analyse_scheduled()
        else:
            self.recompute_now()

    def new(self, model: ProjectModel | None = None) -> None:
        self._replace(Project(model or default_model(), None), None)

    def load(self, path, *, as_copy: bool = False) -> None:
        """Open a project file; raises :class:`ProjectError` and changes nothing if it is invalid.

        ``as_copy``: open it as an untitled copy (bundled examples): Save asks for a
        new file name, so the original is never overwritten.
        """
        path = Path(path).resolve()
        project = load_project(path)
        if as_copy:
            self._replace(Project(project.model, None), None, copied_from=path)
        else:
            self._replace(project, path)

    def save(self, path=None) -> Path:
        """Save (atomically) to ``path`` or the current file; the document becomes clean."""
        target = Path(path) if path is not None else self._path
        if target is None:
            raise ValueError("the project has no file name yet; use Save As")
        save_project(self.model, target)
        changed = self._path != target.resolve()
        self._path = target.resolve()
        self._copied_from = None
        self._project = Project(self.model, self._path)
        self.undo_stack.setClean()
        self._update_dirty()
        if changed:
            self.path_changed.emit()
        return self._path

    # -- analysis --------------------------------------------------------------------------
    def schedule_analysis(self) -> None:
        self._timer.start()

    def recompute_now(self) -> Results:
        """Analyse the current model now, on this thread (normally an edit schedules it)."""
        self._timer.stop()
        self._analysis.cancel_and_forget()
        self._set_results(compute_results(self._project))
        return self._results

    def _analyse_scheduled(self):
        if not self.analysis_in_background:
            self.recompute_now()
            return
        project = self._project
        self._analysis.start(lambda progress, cancel: compute_results(project))

    def _analysed(self, results: Results):
        if results.model is self.model:  # an edit since then has its own analysis coming
            self._set_results(results)

    def _analysis_failed(self, message: str):
        self._set_results(Results(self.model, None, f"the analysis failed: {message}"))

    def _set_results(self, results: Results):
        self._results = results
        self._last_elapsed_s = results.elapsed_s
        self.results_ready.emit()

    def shutdown(self) -> None:
        """Stop a background analysis (closing the window)."""
        self._timer.stop()
        self._analysis.shutdown()
