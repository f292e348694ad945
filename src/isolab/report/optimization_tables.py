"""Optimization results (isolab.optim.OptimizationResult) as report tables and curves.

Before = the project's design (the analysis the report is about); after = the
optimum (``optimization.analysis``, None when the best design found has a rigid-body
mode). A cancelled run or a run that found no feasible design still has every field
of :class:`~isolab.optim.result.OptimizationResult`, so the tables rely on them.
"""

from __future__ import annotations

import numpy as np

from ..core.analysis import AnalysisResult
from ..core.units import MM_PER_M
from .tables import Column, Table, limit_checks

__all__ = ["objective_before", "optimization_tables", "optimization_curves", "optimized_project"]

XYZ = ("x", "y", "z")
PQR = ("p", "q", "r")


def objective_before(opt, result: AnalysisResult) -> float:
    """Eq. 70/71 of the project's own design."""
    from ..optim.solver import objective_of

    return float(objective_of(opt.problem, result))


def optimized_project(project, opt):
    """The project with the optimum's isolators (a validated Project), or None when they do not validate."""
    from ..io.project import ProjectError

    try:
        return project.with_model(opt.apply_to(project.model))
    except (ProjectError, ValueError):
        return None


def _summary(project, result, opt) -> Table:
    unit = opt.objective_unit
    after = float(opt.objective)
    before = objective_before(opt, result)
    problem = opt.problem
    rows = [("scenario", problem.scenario, "thesis Table 2.1"), ("result", opt.message, "")]
    rows.append(("feasible (every limit met)", "yes" if opt.feasible else "no", ""))
    if opt.cancelled:
        rows.append(("run", "cancelled: best design so far", ""))
    rows.append(("objective", f"{problem.quantity}, {problem.excitation}",
                 "thesis Eq. 70/71: weighted mean over points of (x + y + z)"))
    n_before = sum(1 for c in limit_checks(project, result) if not bool(np.all(c.ok)))
    rows.append(("objective before", before, unit))
    rows.append(("limits violated before", n_before, "by the project's design"))
    rows.append(("objective after", after, unit))
    if before and np.isfinite(after):
        rows.append(("change", (after - before) / before * 100.0, "%"))
    rows += [("designs evaluated", int(opt.evaluations), ""), ("generations", int(opt.nit), ""),
             ("elapsed", round(float(opt.elapsed_s), 3), "s"), ("seed", int(opt.seed), "")]
    return Table("optimization_summary", "Optimization: summary",
                 (Column("quantity", "", "s"), Column("value", "", ".6g"), Column("unit / note", "", "s")), rows)


def _variables(opt) -> Table | None:
    variables = list(opt.problem.variables)
    x = np.asarray(opt.x, dtype=float).reshape(-1)
    rows = []
    for v, value in zip(variables, x):
        at_bound = ""
        span = v.upper - v.lower
        if span > 0 and min(value - v.lower, v.upper - value) <= 1e-6 * span:
            at_bound = "at bound"
        rows.append((v.name, float(v.lower), float(v.upper), float(value), v.unit or "", at_bound,
                     "integer" if v.integer else "continuous"))
    return Table("optimization_variables", "Optimization: design variables",
                 (Column("variable", "", "s"), Column("lower", "", ".6g"), Column("upper", "", ".6g"),
                  Column("optimum", "", ".6g"), Column("unit", "", "s"), Column("bound", "", "s"), Column("kind", "", "s")),
                 rows)


def _design(opt) -> Table | None:
    isolators = opt.problem.system_for(opt.x).isolators
    typed = any(iso.isolator_type is not None for iso in isolators)
    rows = [(d["name"], *(iso.isolator_type.name if iso.isolator_type is not None else "-",) * typed,
             *map(float, d["position_mm"]), *map(float, d.get("stiffness_n_per_m", iso.stiffness_n_per_m)),
             float(d.get("loss_factor", iso.loss_factor)), *map(float, d["orientation_deg"]))
            for d, iso in zip(opt.design, isolators)]
    return Table(
        "optimization_design", "Optimization: optimized isolators",
        (Column("isolator", "", "s"),) + (Column("part", "", "s"),) * typed + tuple(Column(a, "mm", ".6g") for a in XYZ)
        + tuple(Column(f"k{a}", "N/m", ".6g") for a in PQR) + (Column("loss factor eta", "-", ".4g"),)
        + tuple(Column(f"r{a}", "deg", ".4g") for a in XYZ),
        rows, "As in a project file (isolab optimize --save writes them); the stiffness of a part is its static "
        "stiffness at its reference temperature, the loss factor its loss-factor scale.",
    )


def _comparison(project, result, opt) -> Table | None:
    after = opt.analysis
    if after is None:
        return None
    rows = []
    for i, (b, a) in enumerate(zip(result.modal.frequencies_hz, after.modal.frequencies_hz)):
        rows.append((f"natural frequency {i + 1}", float(b), float(a), "Hz"))
    b_st = np.abs(result.static.isolator_deflection_m).max() * MM_PER_M
    a_st = np.abs(after.static.isolator_deflection_m).max() * MM_PER_M
    rows.append(("largest static isolator deflection", float(b_st), float(a_st), "mm"))
    if result.random is not None and after.random is not None:
        for p, name in enumerate(result.point_names):
            for i, ax in enumerate(XYZ):
                rows.append((f"random {name} {ax}", float(result.random.acceleration_grms[p, i]),
                             float(after.random.acceleration_grms[p, i]), "g-rms"))
    if result.harmonic is not None and after.harmonic is not None:
        for p, name in enumerate(result.point_names):
            for i, ax in enumerate(XYZ):
                rows.append((f"harmonic sum {name} {ax}", float(result.harmonic.acceleration_sum_g[p, i]),
                             float(after.harmonic.acceleration_sum_g[p, i]), "g"))
    rows = [(label, b, a, u, (a - b) / b * 100.0 if b else None) for label, b, a, u in rows]
    return Table("optimization_comparison", "Optimization: before and after",
                 (Column("quantity", "", "s"), Column("before", "", ".5g"), Column("after", "", ".5g"),
                  Column("unit", "", "s"), Column("change", "%", "+.1f")), rows,
                 "Before: the project's design; after: the optimum, analysed with the same settings.")


def _limits(project, result, opt) -> Table | None:
    statuses = list(opt.limits)
    if not statuses:
        return None
    before = {c.name: c for c in limit_checks(project, result)}
    rows, hl = [], set()
    for s in statuses:
        b = before.get(s["name"])
        if s["violated"]:
            state = "VIOLATED"
            hl.add((len(rows), 7))
        elif s["active"]:
            state = "active"
        else:
            state = "met"
        rows.append((s["label"], s["sense"], s["limit"], None if b is None else float(b.display_value), s["value"],
                     s["unit"], float(s["margin"]) * 100.0, state))
    return Table("optimization_limits", "Optimization: limits before and after",
                 (Column("limit", "", "s"), Column("sense", "", "s"), Column("limit value", "", ".4g"),
                  Column("before", "", ".4g"), Column("after", "", ".4g"), Column("unit", "", "s"),
                  Column("margin after", "%", "margin"), Column("state after", "", "s")),
                 rows, "Active: the optimum sits on the limit (margin below 0.1 %).", frozenset(hl))


def optimization_tables(project, result: AnalysisResult, opt) -> list[Table]:
    if opt is None:
        return []
    out = [_summary(project, result, opt)]
    for t in (_variables(opt), _design(opt), _comparison(project, result, opt), _limits(project, result, opt)):
        if t is not None:
            out.append(t)
    return out


def optimization_curves(opt) -> dict:
    """The convergence history, for the CSV files."""
    history = list(opt.history) if opt is not None else []
    if not history:
        return {}
    unit = opt.objective_unit
    rows = [(h["phase"], h["generation"], h["evaluations"], h["elapsed_s"], h["best_score"], h["best_objective"],
             h["violated"]) for h in history]
    return {"optimization_history": Table(
        "optimization_history", "Optimization convergence",
        (Column("phase", "", "s"), Column("generation", "", "d"), Column("evaluations", "", "d"),
         Column("elapsed", "s", ".4g"), Column("best score", unit, ".6g"), Column("best objective", unit, ".6g"),
         Column("violated limits", "", "d")), rows)}
