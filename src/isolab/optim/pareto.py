"""Trade-off fronts (SPEC §10): the objective against a second quantity, by epsilon constraints.

``optimization.pareto: {second: <limit key>, points: N}``. The second quantity is one of
the limit registry's upper-bounded quantities (:data:`PARETO_QUANTITIES`: static sag, the
shock isolator deflection, the shock acceleration, ...), so that it is measured, reported
and constrained exactly as that limit is. The front:

1. **The objective end**: the ordinary optimum (the project's limits; the second quantity
   measured through its limit set out of reach, or the project's own value of it);
   its second value ``q_hi`` is the loosest useful bound.
2. **The other end**: the smallest second value ``q_lo`` among the designs the searches
   evaluated that meet every other limit, refined by a run whose bound is just above it.
3. ``N`` bounds ``ε_j`` evenly from ``q_lo`` to ``q_hi``; for each, the hybrid optimizer
   minimises the objective with the second quantity's limit set to ``ε_j`` (seeded with
   the neighbouring points' designs), and :func:`isolab.core.analyze` checks the design.
4. Infeasible points and points dominated by another (no worse in both, better in one)
   are dropped; the front is sorted by the second quantity.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np

from ..core.errors import ModelError
from ..core.executor import executor_for
from ..core.limits import LIMIT_SPECS, Limits

__all__ = ["PARETO_QUANTITIES", "ParetoSettings", "ParetoPoint", "ParetoFront", "pareto_front", "non_dominated"]

#: second quantities of a front: the registry's number limits with an upper bound
PARETO_QUANTITIES = tuple(spec.key for spec in LIMIT_SPECS.values() if spec.value_kind == "number"
                          and spec.sense == "max")

#: the bound that measures a quantity without limiting it (times its natural size)
_OUT_OF_REACH = 1e9


@dataclass(frozen=True)
class ParetoSettings:
    """``optimization.pareto``: the second quantity (a limit key) and the number of bounds."""

    second: str
    points: int = 7

    def __post_init__(self):
        if self.second not in PARETO_QUANTITIES:
            raise ModelError(f"optimization.pareto.second: expected one of {', '.join(PARETO_QUANTITIES)}, "
                             f"got {self.second!r}")
        if int(self.points) < 2:
            raise ModelError(f"optimization.pareto.points: expected at least 2, got {self.points}")

    @property
    def spec(self):
        return LIMIT_SPECS[self.second]

    @classmethod
    def from_project(cls, project) -> "ParetoSettings | None":
        opt = project.model.optimization
        pareto = None if opt is None else opt.pareto
        return None if pareto is None else cls(pareto.second, pareto.points)


@dataclass(frozen=True)
class ParetoPoint:
    """One point of the front: the optimum under the bound ``epsilon`` on the second quantity.

    objective [objective unit] and second [the limit's display unit] are the final analysis'
    (:func:`isolab.core.analyze`); result is the full :class:`OptimizationResult`.
    """

    epsilon: float
    objective: float
    second: float
    feasible: bool
    result: object = field(repr=False, compare=False)

    @property
    def design(self) -> list:
        return self.result.design  # type: ignore[attr-defined]


@dataclass
class ParetoFront:
    """The non-dominated points (``points``, by increasing second value) and what was dropped."""

    settings: ParetoSettings
    objective_unit: str
    second_label: str
    second_unit: str
    points: list
    dropped: list
    elapsed_s: float = 0.0
    cancelled: bool = False

    def to_dict(self) -> dict:
        def row(p, why=None):
            d = {"epsilon": p.epsilon, "objective": p.objective, "second": p.second, "feasible": p.feasible,
                 "design": list(p.design)}
            if why:
                d["dropped"] = why
            return d

        return {"second": self.settings.second, "second_label": self.second_label, "second_unit": self.second_unit,
                "objective_unit": self.objective_unit, "points": [row(p) for p in self.points],
                "dropped": [row(p, why) for p, why in self.dropped], "elapsed_s": self.elapsed_s,
                "cancelled": self.cancelled}


def non_dominated(objective, second) -> np.ndarray:
    """Mask of the points no other point dominates (<= in both, < in one); NaN/inf are dominated."""
    f = np.asarray(objective, dtype=float)
    q = np.asarray(second, dtype=float)
    ok = np.isfinite(f) & np.isfinite(q)
    le = (f[None, :] <= f[:, None]) & (q[None, :] <= q[:, None])  # [i, j]: j no worse than i
    lt = (f[None, :] < f[:, None]) | (q[None, :] < q[:, None])
    dominated = np.any(le & lt & ok[None, :], axis=1)
    return ok & ~dominated


def _with_bound(problem, spec, value):
    """A shallow copy of the problem whose limit ``spec`` is ``value`` (SI)."""
    import copy

    values = {s.field: v for s, v in problem.limits.items()}
    values[spec.field] = value
    out = copy.copy(problem)
    out.limits = Limits(**values)
    return out


def _second_value(result, key):
    for s in result.limits:
        if s["name"] == key:
            return float(s["value"])
    return float("nan")


def pareto_front(problem, settings, pareto: ParetoSettings, *, first=None, progress=None, cancel=None,
                 optimizer=None) -> ParetoFront:
    """The front of the problem's objective against ``pareto.second`` (the module docstring).

    Parameters
    ----------
    problem : OptimizationProblem; settings : SolverSettings — of every point's run (the
        time limit is shared: each run gets ``time_limit_s / (points + 1)``)
    first : OptimizationResult, optional — the objective end, when already optimised
    progress, cancel : as :func:`isolab.optim.optimize`
    optimizer : callable like :func:`isolab.optim.optimize` (default it; with
        ``settings.scheduler`` every point's run uses one connection to the cluster)
    """
    from .solver import optimize

    if optimizer is not None or settings.scheduler is None:
        return _front(problem, settings, pareto, first, progress, cancel, optimizer or optimize)
    cluster = executor_for(settings.scheduler, where="optimization.settings.scheduler")
    try:
        return _front(problem, settings, pareto, first, progress, cancel, partial(optimize, executor=cluster))
    finally:
        cluster.close()


def _front(problem, settings, pareto, first, progress, cancel, run) -> ParetoFront:
    spec = pareto.spec
    if spec.needs is not None and getattr(problem, spec.needs) is None:
        raise ModelError(f"optimization.pareto.second: {spec.key} needs excitation.{spec.needs} in the project")
    t0 = time.perf_counter()
    own = getattr(problem.limits, spec.field)
    scale = float(spec.scale) if hasattr(spec, "scale") else 1.0
    measured = problem if own is not None else _with_bound(problem, spec, _OUT_OF_REACH)
    per_run = replace(settings, time_limit_s=max(settings.time_limit_s / (pareto.points + 1), 1.0))
    n_steps = pareto.points + 1

    def step(i, message):
        if progress is not None:
            progress(min(i / n_steps, 1.0), f"Pareto front: {message}")

    results = []
    if first is None or own is None:
        step(0, "the objective end")
        first = run(measured, per_run, cancel=cancel)
    results.append((float("inf") if own is None else own * scale, first))
    q_hi = _second_value(first, spec.key)
    # the other end: the smallest second value any evaluated design reaches while meeting the other limits
    q_lo = _smallest_second(measured, spec, settings.seed)
    if not np.isfinite(q_lo) or not np.isfinite(q_hi) or q_lo >= q_hi:
        q_lo = q_hi
    bounds = np.linspace(q_lo, q_hi, pareto.points)
    designs = [first]
    for j, eps in enumerate(bounds[:-1]):  # the last bound is the objective end
        if cancel is not None and cancel.cancelled:
            break
        step(j + 1, f"bound {j + 1} of {pareto.points - 1}: {spec.label} <= {eps:.4g} {_unit(spec)}")
        bounded = _with_bound(problem, spec, eps / scale)
        r = run(bounded, per_run, initial=[d for d in designs[-2:]], cancel=cancel)
        designs.append(r)
        results.append((float(eps), r))
    points = [ParetoPoint(eps, float(r.objective), _second_value(r, spec.key), bool(r.feasible), r)
              for eps, r in results]
    keep = non_dominated([p.objective if p.feasible else np.inf for p in points], [p.second for p in points])
    front = sorted((p for p, k in zip(points, keep) if k), key=lambda p: p.second)
    dropped = [(p, "infeasible" if not p.feasible else "dominated") for p, k in zip(points, keep) if not k]
    step(n_steps, f"{len(front)} non-dominated points")
    return ParetoFront(pareto, problem.objective_unit, spec.label, _unit(spec), front, dropped,
                       time.perf_counter() - t0, bool(cancel is not None and cancel.cancelled))


def _unit(spec) -> str:
    return spec.check_unit or spec.unit


def _smallest_second(problem, spec, seed, n=512):
    """The smallest second value over a Latin-hypercube sample of the box meeting every other limit."""
    from scipy.stats import qmc

    from .objective import Evaluator

    sampler = qmc.LatinHypercube(d=problem.size, rng=np.random.default_rng([seed, 7]))
    X = problem.lower + sampler.random(n) * (problem.upper - problem.lower)
    ev = Evaluator(problem).evaluate(X, density=1.0)
    i = ev.limit_names.index(spec.key)
    others = np.delete(ev.violation, i, axis=1)
    ok = ev.stable & ~np.any(others > 0, axis=1)
    if not np.any(ok):
        return float("nan")
    check = ev.checks[i]
    return float(np.min(np.asarray(check.display_value)[ok]))
