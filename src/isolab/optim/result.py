"""The outcome of an optimization: design, objective, every limit's state, history."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import OptimizeResult

__all__ = ["BestSoFar", "OptimizationResult", "LIMIT_ACTIVE_MARGIN", "apply_design", "limit_status"]

#: a limit is "active" when its margin is within this fraction of the limit
LIMIT_ACTIVE_MARGIN = 1e-3


def limit_status(check) -> dict:
    """One (unbatched) LimitCheck as a plain dict in display units."""
    margin = float(check.margin)
    violated = not bool(check.ok)
    return {
        "name": check.name,
        "label": check.label,
        "unit": check.unit,
        "value": float(check.display_value),
        "limit": float(check.display_limit),
        "sense": check.sense,
        "margin": margin,
        "active": (not violated) and margin <= LIMIT_ACTIVE_MARGIN,
        "violated": violated,
        "where": check.where,
    }


def apply_design(model, design, part_types=()):
    """A copy of a :class:`~isolab.io.schema.ProjectModel` with the design's isolators.

    ``design`` is a list of project-file isolator dicts (or an OptimizationResult).
    Everything else of the project (body, points, excitation, settings) is kept. The
    catalog parts the design uses (records among ``part_types``, e.g. a part choice's
    candidates from a catalog file) join the project's ``isolator_types`` if missing.
    """
    from ..io.project import Project
    from ..io.schema import IsolatorModel, IsolatorTypeModel, ProjectModel

    if isinstance(model, Project):
        model = model.model
    if isinstance(design, (OptimizationResult, BestSoFar)):
        part_types = tuple(part_types) or tuple(design.part_types)
        design = design.design
    isolators = [IsolatorModel.model_validate(d) for d in design]
    if len(isolators) != len(model.isolators):
        raise ValueError(f"design: expected {len(model.isolators)} isolators, got {len(isolators)}")
    data = model.model_dump(mode="python")
    data["isolators"] = [iso.model_dump(mode="python") for iso in isolators]
    have = {t.name for t in model.isolator_types}
    used = {iso.type for iso in isolators if iso.type is not None}
    for rec in part_types:
        rec = IsolatorTypeModel.model_validate(rec)
        if rec.name in used and rec.name not in have:
            data["isolator_types"].append(rec.model_dump(mode="python"))
            have.add(rec.name)
    return ProjectModel.model_validate(data)


@dataclass(frozen=True)
class BestSoFar:
    """The design :func:`isolab.optim.optimize` would return if it stopped now.

    Sent to ``optimize(..., on_best=)`` from the optimizer's thread whenever that design
    improves (at most about ten a second, and always at the end of each phase). The last
    snapshot of a run is the design of its :class:`OptimizationResult`
    (``snapshot.design == result.design``); the result's objective and limits are then
    recomputed by :func:`isolab.core.analyze`.

    Attributes
    ----------
    objective : float — Eq. 70/71 as the optimizer scored the design: on the search's
        coarser random-response grid in the global phase, on the design's own grid (as
        ``analyze``) in the polish and neighbourhood phases; inf for an unstable layout
    objective_unit : str
    score : float — objective plus the penalties of the violated limits (Eq. 72)
    n_violated : int — limits the design violates (all of them for an unstable layout)
    feasible : bool — stable and every limit met
    elapsed_s : float [s] — since the start of the optimization, when the design was found
    evaluations : int — designs evaluated until then
    phase : str — ``"global"``, ``"polish"`` or ``"neighbourhood"``: where it was found
    design : list of dict — the isolators as in a project file (mm, N/m, deg), the form
        of :attr:`OptimizationResult.design`
    part_types : tuple — file records of a part choice's candidates (see :func:`apply_design`)
    """

    objective: float
    objective_unit: str
    score: float
    n_violated: int
    feasible: bool
    elapsed_s: float
    evaluations: int
    phase: str
    design: list
    part_types: tuple = ()

    def apply_to(self, model):
        """A copy of the project model with this design's isolators (and the catalog parts it uses)."""
        return apply_design(model, self.design, self.part_types)


class OptimizationResult(OptimizeResult):
    """Result of :func:`isolab.optim.optimize` (a :class:`scipy.optimize.OptimizeResult`).

    Attributes
    ----------
    x : (D,) design vector (see ``problem.variables``)
    fun, objective : float — Eq. 70/71 of the design, recomputed by
        :func:`isolab.core.analyze` (what ``isolab analyze`` reports for it)
    objective_unit : str
    feasible : bool — every limit holds
    success : bool — a feasible design was found
    cancelled : bool — stopped through the cancel token (best design so far)
    status : int — 0 feasible, 1 no feasible design found, 2 cancelled
    message : str
    limits : list of dict — every limit: name, label, unit, value, limit, margin,
        active, violated, where
    violations : list of dict — the violated limits
    active : list of str — names of the active limits (margin below 0.1 %)
    design : list of dict — the isolators as in a project file (mm, N/m, deg)
    history : list of dict — per generation / polish step: phase, generation,
        evaluations, elapsed_s, best_score, best_objective, violated
    evaluations, nfev : int — designs evaluated
    nit : int — generations of the global search (all restarts)
    elapsed_s : float
    analysis : AnalysisResult of the design
    problem : OptimizationProblem
    """

    def __repr__(self):
        keys = ("message", "objective", "objective_unit", "feasible", "active", "evaluations", "nit", "elapsed_s")
        body = ", ".join(f"{k}={self.get(k)!r}" for k in keys)
        return f"OptimizationResult({body})"

    @property
    def part_types(self) -> tuple:
        """File records of the candidate parts of a part choice (empty without one)."""
        return tuple(self.problem.type_records())

    @property
    def parts(self) -> list | None:
        """The part number of every isolator of the design; None without a part choice."""
        return self.problem.part_names(self.x)

    def apply_to(self, model):
        """A copy of the project model with this design's isolators (and the catalog parts it uses)."""
        return apply_design(model, self.design, self.part_types)

    def isolator_models(self):
        from ..io.schema import IsolatorModel

        return [IsolatorModel.model_validate(d) for d in self.design]

    def to_dict(self) -> dict:
        """The ``isolab optimize --json`` document (SPEC §6.3)."""
        return {
            "objective": float(self.objective),
            "objective_unit": self.objective_unit,
            "feasible": bool(self.feasible),
            "cancelled": bool(self.cancelled),
            "message": self.message,
            "scenario": self.problem.scenario,
            "violations": [
                {k: v[k] for k in ("name", "label", "value", "limit", "unit", "where")} for v in self.violations
            ],
            "active": list(self.active),
            "limits": list(self.limits),
            "design": list(self.design),
            "variables": {v.name: float(x) for v, x in zip(self.problem.variables, self.x)},
            **({} if self.parts is None else {"parts": {iso["name"]: name for iso, name in zip(self.design, self.parts)}}),
            "natural_frequencies_hz": np.asarray(self.analysis.modal.frequencies_hz, dtype=float).tolist(),
            "evaluations": int(self.evaluations),
            "generations": int(self.nit),
            "elapsed_s": float(self.elapsed_s),
            "seed": int(self.seed),
            "history": list(self.history),
        }
