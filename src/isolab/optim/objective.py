"""Objective (thesis Eq. 70/71), limits and penalties of a whole population at once.

.. math::

    f = \\frac{\\sum_j K_j (r_{x,j} + r_{y,j} + r_{z,j})}{\\sum_j K_j}

over the CG and the points of interest, with ``r`` the RMS response (random) or the
sum over tones of the amplitudes (harmonic) of acceleration [g] or displacement
[mm]. Every limit is checked by :func:`isolab.core.limits.evaluate_limits`.

For the global search the limits become penalties (thesis Eq. 72):

.. math::

    \\mathrm{score} = f + \\sum_i p_i, \\qquad
    p_i = P\\,(1 + v_i) \\ \\text{if limit } i \\text{ is violated, else } 0

``P`` is the objective of the rigidly mounted body (the objective's natural scale, so
that a violated limit always costs more than any isolation gains) and ``v_i`` the
relative violation (``-margin``) that leads the search back to feasibility. For the
PSD envelope ``v`` is the gradual penalty of Eq. 73, the response PSD above the
envelope integrated over frequency relative to the envelope's own integral.
Designs with a rigid-body mode score ``P (L + 2)`` for L limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.analysis import MountModel, random_grid
from ..core.executor import Executor, InProcessExecutor, split_evenly
from ..core.limits import evaluate_limits
from ..core.montecarlo import batch_random_response
from .problem import OptimizationProblem
from .robust import quantile_checks, statistic_of, violation_probability

__all__ = ["Evaluation", "Evaluator", "FEASIBILITY_TOLERANCE", "CHUNK_SYSTEMS"]

#: a limit holds when its margin is at least -this (as LimitCheck.ok)
FEASIBILITY_TOLERANCE = 1e-9

#: mount systems (designs x systems per design) per chunk at most: a larger batch is evaluated
#: in chunks, here as on a cluster (fixed, like the Monte Carlo batches: batched numpy is exact
#: per row only to rounding, so the chunks, not who computes them, fix the last bits). 512: each
#: chunk's fixed cost of ~300 numpy calls is ~2 us per system (256: ~8 us of a robust system's ~80)
CHUNK_SYSTEMS = 512

_SERIAL = InProcessExecutor()


@dataclass
class Evaluation:
    """Scores of a batch of S designs.

    Attributes
    ----------
    X : (S, D) the designs (repaired: integers rounded, no shared location)
    objective : (S,) Eq. 70/71 [g, g-rms, mm or mm-rms]; inf for an unstable layout
    checks : list of LimitCheck, values (S,)
    stable : (S,) bool — no rigid-body mode
    penalties : (S, L) penalty of every limit (zero exactly where it holds)
    violation : (S, L) relative violation max(0, -margin) (zero exactly where it holds)
    score : (S,) objective + penalties — what the global search minimises
    grid_size : int — random-analysis frequencies used (0 without random)
    violation_probability : (S, L) or None — robust: the share of the samples that violate
        each limit (objective and checks are then the statistic and the quantile margins of
        :mod:`isolab.optim.robust`)
    """

    X: np.ndarray
    objective: np.ndarray
    checks: list
    stable: np.ndarray
    penalties: np.ndarray
    violation: np.ndarray
    score: np.ndarray
    grid_size: int = 0
    violation_probability: np.ndarray | None = None

    @property
    def limit_names(self) -> list:
        return [c.name for c in self.checks]

    @property
    def feasible(self) -> np.ndarray:
        return self.stable & ~np.any(self.violation > 0, axis=1)

    @property
    def n_violated(self) -> np.ndarray:
        """Limits violated per design; a layout with a rigid-body mode counts as violating all."""
        return np.where(self.stable, np.sum(self.violation > 0, axis=1), len(self.checks))


class Evaluator:
    """Batched evaluation of designs of an :class:`OptimizationProblem`.

    Parameters
    ----------
    problem : OptimizationProblem
    density : float — random-analysis grid density (1 = :func:`isolab.core.analyze`'s);
        0.5 keeps RMS values within ~1e-4 for the search, polish and final analysis use
        finer grids
    workers : int — threads that evaluate chunks of a batch (when no ``executor`` is given)
    executor : :class:`~isolab.core.executor.Executor`, optional — where the chunks of a
        batch larger than :data:`CHUNK_SYSTEMS` systems are evaluated (a
        :class:`~isolab.core.executor.DaskExecutor`: on a cluster); the caller closes it.
        A batch is planned whole (its random-analysis grids and its groups of similar
        frequencies) and cut into the same chunks wherever they run: the same scores in
        this process, on threads or on a cluster, bit for bit
    max_grid : int — a batch whose common grid would be longer (default: twice the grid of
        one design) is split into groups of similar natural frequencies, each with its own
        grid, so that lightly damped populations with spread frequencies stay cheap
    robust : bool — with the problem's ``robust`` settings score every design over its
        Monte Carlo samples (:mod:`isolab.optim.robust`); False: the nominal designs
    samples : (start, stop) or None — robust: the samples to score on (default the fixed
        sample ``0..M-1``; the final check uses fresh ones)
    """

    def __init__(self, problem: OptimizationProblem, density=0.5, workers=1, max_grid=None,
                 executor: Executor | None = None, robust=True, samples=None):
        self.problem = problem
        self.robust = problem.robust if robust else None
        if self.robust is not None:
            self.samples = tuple(samples) if samples is not None else (0, self.robust.samples)
        self.density = float(density)
        self.workers = int(workers)
        self.penalty_scale = problem.unisolated_objective()
        self.unstable_score = self.penalty_scale * (len(problem.limits.specs()) + 2)
        self.loss_min = problem.loss_factor_floor
        self.max_grid = max_grid
        self.designs_evaluated = 0
        self._own_executor = executor is None and self.workers > 1
        self.executor: Executor | None = InProcessExecutor(self.workers) if self._own_executor else executor

    def close(self):
        """Stop the threads of its own executor (a given executor is the caller's to close)."""
        if self._own_executor and self.executor is not None:
            self.executor.close()
        self.executor = None

    def __getstate__(self):  # the context of the chunks on a cluster: no executor
        state = dict(self.__dict__)
        state["executor"], state["_own_executor"] = None, False
        return state

    # ---------------------------------------------------------------------------------------------

    @property
    def needs_random(self) -> bool:
        p = self.problem
        return p.random is not None and (p.excitation == "random" or p.limits.needs("random"))

    @property
    def needs_harmonic(self) -> bool:
        p = self.problem
        return p.harmonic is not None and (p.excitation == "harmonic" or p.limits.needs("harmonic"))

    @property
    def needs_shock(self) -> bool:
        p = self.problem
        return p.shock is not None and (p.excitation == "shock" or p.limits.needs("shock"))

    def grid_for(self, X, density=None):
        """The random-analysis grid that resolves the resonances of every design in X; with several
        operating temperatures a tuple of grids, one per temperature."""
        p = self.problem
        grids = []
        for k in range(len(p.temperatures_c)):
            arrays = p.decode(np.atleast_2d(X), temperature=k)
            if self.robust is not None:  # every sample's resonances
                arrays, _ = self.robust.deviate(arrays, p.point_positions_m, *self.samples)
            model = MountModel.build(arrays, receptance=False)
            f = model.modal.frequencies_hz[model.modal.stable]
            grids.append(random_grid(p.random, f, self._loss_min(model),
                                     density=self.density if density is None else density))
        return grids[0] if len(grids) == 1 else tuple(grids)

    def _loss_min(self, model) -> float:
        """The loss factor that sets the grid: with frequency-dependent isolators the model's own."""
        return self.loss_min if model.direct is None else model.loss_factor_min

    def evaluate(self, X, grid=None, density=None) -> Evaluation:
        """Objective, limits and penalties of designs X (S, D).

        ``grid`` fixes the random-analysis frequencies (the polish uses one grid for
        all its finite-difference steps); otherwise each batch gets its own.
        """
        X = self.problem.repair(np.atleast_2d(np.asarray(X, dtype=float)))
        S = X.shape[0]
        self.designs_evaluated += S
        if S > self.chunk_designs:
            return self._evaluate_chunked(X, grid, density, self.executor or _SERIAL)
        return self._evaluate(X, grid, density)

    def sampled(self, X):
        """Robust: the sampled objective (S * M,) and margins (S * M, L) of designs X at this evaluator's
        samples, before any statistic (the fresh-sample check of a design)."""
        robust, self.robust = self.robust, None
        p = self.problem
        try:
            X = p.repair(np.atleast_2d(np.asarray(X, dtype=float)))
            arrays = [p.decode(X, temperature=k) for k in range(len(p.temperatures_c))]
            parts = []
            for k, a in enumerate(arrays):
                dev, points = robust.deviate(a, p.point_positions_m, *self.samples)
                parts.append(self._sampled_at(dev, points, k))
        finally:
            self.robust = robust
        objective = np.max([q[0] for q in parts], axis=0)
        margins = np.min([q[1] for q in parts], axis=0)
        return objective, margins

    def _sampled_at(self, arrays, points, k):
        p = self.problem
        with np.errstate(all="ignore"):
            model = MountModel.build(arrays)
            stable = np.asarray(model.modal.stable)
            random = harmonic = shock = None
            if self.needs_random:
                f = model.modal.frequencies_hz[stable]
                grid = random_grid(p.random, f, self._loss_min(model), density=1.0)
                random = model.random(points, p.random, grid, isolators=self.needs_isolators)
            if self.needs_harmonic:
                harmonic = model.harmonic(points, p.harmonic, isolators=self.needs_isolators)
            if self.needs_shock:
                shock = model.shock(points, p.shock, p.system.corners_m)
            checks = evaluate_limits(p.limits, model.modal, model.static(), harmonic, random, shock=shock,
                                     ratings=arrays.ratings, temperature_c=p.temperatures_c[k], gradual=True)
            objective = np.where(stable, self._objective(random, harmonic, shock), np.inf)
        margins = np.stack([np.asarray(c.margin, dtype=float) for c in checks], axis=-1) if checks else \
            np.zeros(objective.shape + (0,))
        return objective, np.where(stable[:, None], margins, -np.inf)

    @property
    def chunk_designs(self) -> int:
        """Designs per chunk at most (:data:`CHUNK_SYSTEMS` mount systems)."""
        return max(1, CHUNK_SYSTEMS // self.systems_per_design)

    # ------------------------------------------------------------------ chunks on an executor

    def _leaves(self, X, idx, k, grid, density, out) -> None:
        """Append (rows of X, grid, modes model or None) of the groups one evaluation at temperature k
        would make (:meth:`_evaluate_at` and :meth:`_split`), so that each can be cut into chunks;
        the model that planned a group's grid (its matrices and modes) goes to its chunks too."""
        if grid is not None or not self.needs_random:
            out.append((idx, grid, None))
            return
        with np.errstate(all="ignore"):
            _, _, model = self._batch_model(X[idx], k, receptance=False)
            grid = self._batch_grid(model, idx.size, self.density if density is None else density)
        if grid is None:
            for half in _halves(model, idx.size)[1]:
                self._leaves(X, idx[half], k, None, density, out)
            return
        out.append((idx, grid, model if model.direct is None else None))

    def _evaluate_chunked(self, X, grid, density, executor) -> Evaluation:
        """The batch planned whole, its groups cut into chunks evaluated on ``executor``, reassembled."""
        temps = self.problem.temperatures_c
        grids = grid if isinstance(grid, tuple) else (grid,) * len(temps)
        S = X.shape[0]
        plans = []  # per temperature: the rows of X in the order of its chunks
        items = []
        per = self.chunk_designs
        for k in range(len(temps)):
            leaves: list = []
            self._leaves(X, np.arange(S), k, grids[k], density, leaves)
            order = []
            m = self.systems_per_design
            for idx, g, model in leaves:
                for r in split_evenly(idx.size, -(-idx.size // per)):
                    rows = idx[r.start: r.stop]
                    order.append(rows)
                    # the chunk's systems are rows r.start * m .. r.stop * m of the group's (design-major)
                    systems = slice(r.start * m, r.stop * m)
                    planned = None if model is None else (model.matrices.rows(systems), model.modal.rows(systems))
                    items.append((k, X[rows], g, density, planned))
            plans.append(np.concatenate(order))
        results = list(executor.map(_evaluate_chunk, self, items))
        parts, at = [], 0
        for k, perm in enumerate(plans):
            count = sum(1 for item in items if item[0] == k)
            ev = _concatenate(X[perm], results[at: at + count])
            at += count
            inverse = np.empty_like(perm)
            inverse[perm] = np.arange(perm.size)
            parts.append(_take(ev, inverse) if not np.array_equal(perm, np.arange(S)) else ev)
        if len(temps) == 1:
            return parts[0]
        return _worst_over(self, X, parts)

    @property
    def needs_isolators(self) -> bool:
        """Rating deflections need the dynamic isolator deflections."""
        return self.problem.rated and any(
            s.key == "rating_deflection" for s in self.problem.limits.specs())

    def _evaluate(self, X, grid, density) -> Evaluation:
        """The designs at every operating temperature; the worst over them is what counts."""
        temps = self.problem.temperatures_c
        if len(temps) == 1:
            return self._evaluate_at(X, 0, grid, density)
        grids = grid if isinstance(grid, tuple) else (grid,) * len(temps)
        return _worst_over(self, X, [self._evaluate_at(X, k, grids[k], density) for k in range(len(temps))])

    def _evaluate_at(self, X, k, grid, density, planned=None) -> Evaluation:
        """The designs X at temperature k; ``planned``: their (matrices, modes) computed when the
        batch was planned (:meth:`_leaves`), so that only the receptance is left to compute."""
        p = self.problem
        density = self.density if density is None else density
        isolators = self.needs_isolators
        robust = self.robust
        with np.errstate(all="ignore"):
            if planned is None:
                arrays, points, model = self._batch_model(X, k)
            else:
                arrays, points = self._deviated(X, k)
                model = MountModel.from_modes(arrays, *planned)
            stable = np.asarray(model.modal.stable).copy()
            random = harmonic = None
            if self.needs_random:
                assert p.random is not None  # needs_random says so
                if grid is None:
                    grid = self._batch_grid(model, X.shape[0], density)
                    if grid is None:
                        return self._split(X, model, k, density)
                if model.direct is None and not isolators:
                    # the Monte Carlo engine's partial fractions: the same quadrature, several times faster
                    random = batch_random_response(model, points, p.random, grid,
                                                   with_psd=p.limits.psd_envelope is not None)
                else:
                    random = model.random(points, p.random, grid, isolators=isolators)
            if self.needs_harmonic:
                harmonic = model.harmonic(points, p.harmonic, isolators=isolators)
            shock = None
            if self.needs_shock:
                shock = model.shock(points, p.shock, p.system.corners_m)
            static = model.static()
            checks = evaluate_limits(p.limits, model.modal, static, harmonic, random, shock=shock,
                                     ratings=arrays.ratings, temperature_c=p.temperatures_c[k], gradual=True)
            objective = self._objective(random, harmonic, shock)
        grid_size = 0 if grid is None else len(grid)
        if robust is None:
            return self._score(X, objective, checks, stable, grid_size)
        return self._robust_score(X, objective, checks, stable, grid_size)

    def _deviated(self, X, k):
        """(arrays, points) of designs X at temperature k; robust: every design at the same samples,
        one flat batch (S * M)."""
        p = self.problem
        arrays = p.decode(X, temperature=k)
        if self.robust is None:
            return arrays, p.point_positions_m
        return self.robust.deviate(arrays, p.point_positions_m, *self.samples)

    def _robust_score(self, X, objective, checks, stable, grid_size) -> Evaluation:
        """Statistic, quantile margins and violation probabilities over the samples of each design."""
        robust = self.robust
        assert robust is not None
        S = X.shape[0]
        M = self.samples[1] - self.samples[0]
        k = min(robust.allowed_violations, M - 1)
        probability = np.stack([violation_probability(np.asarray(c.margin).reshape(S, M), FEASIBILITY_TOLERANCE)
                                for c in checks], axis=1) if checks else np.zeros((S, 0))
        stable = np.asarray(stable).reshape(S, M).all(axis=1)
        value = statistic_of(np.asarray(objective).reshape(S, M), robust.statistic)
        ev = self._score(X, value, quantile_checks(checks, S, M, k), stable, grid_size)
        ev.violation_probability = probability
        return ev

    @property
    def systems_per_design(self) -> int:
        """Mount systems one design's evaluation analyses (robust: its samples); sizes the chunks."""
        return 1 if self.robust is None else self.samples[1] - self.samples[0]

    def _batch_model(self, X, k, receptance=True):
        """(arrays, points, MountModel) of designs X at temperature k: what one evaluation
        analyses (one evaluation here and the planned chunks both ask it; robust: every design
        at the same samples); ``receptance=False``: the modes only (what plans a grid)."""
        arrays, points = self._deviated(X, k)
        return arrays, points, MountModel.build(arrays, receptance=receptance)

    def _batch_grid(self, model, size, density):
        """The random-analysis grid of a batch of ``size`` designs (``model``), or None when the
        batch is to be split into groups of similar natural frequencies (:meth:`_split`).

        The one place that decides a batch's grid: one evaluation here and the planned chunks
        on an executor (:meth:`_leaves`) both ask it."""
        p = self.problem
        assert p.random is not None  # needs_random
        f = model.modal.frequencies_hz[np.asarray(model.modal.stable)]
        loss = self._loss_min(model)
        grid = random_grid(p.random, f, loss, density=density)
        limit = self.max_grid or 2 * random_grid(p.random, f[:1] if f.size else f, loss, density=density).size
        if grid.size > limit and size > 8:
            return None
        return grid

    def _split(self, X, model, k, density):
        """Evaluate groups of similar natural frequencies, each on its own (short) grid."""
        order, halves = _halves(model, X.shape[0])
        parts = [self._evaluate_at(X[idx], k, None, density) for idx in halves]
        ev = _concatenate(X[order], parts)
        inverse = np.empty_like(order)
        inverse[order] = np.arange(order.size)
        return _take(ev, inverse)

    def _objective(self, random, harmonic, shock=None):
        return self.problem.objective(random, harmonic, shock)

    def _score(self, X, objective, checks, stable, grid_size) -> Evaluation:
        S = X.shape[0]
        L = len(checks)
        penalties = np.zeros((S, L))
        violation = np.zeros((S, L))
        finite = np.isfinite(objective)
        for i, c in enumerate(checks):
            margin = np.asarray(c.margin, dtype=float)
            finite &= np.isfinite(margin)
            v = np.where(margin < -FEASIBILITY_TOLERANCE, -margin, 0.0)
            v = np.where(np.isfinite(v), v, 0.0)
            violation[:, i] = v
            gradual = v if c.gradual is None else c.gradual
            penalties[:, i] = np.where(v > 0, self.penalty_scale * (1.0 + gradual), 0.0)
        stable = stable & finite
        objective = np.where(stable, objective, np.inf)
        score = np.where(stable, objective + penalties.sum(axis=1), self.penalty_scale * (L + 2))
        return Evaluation(X, objective, checks, stable, penalties, violation, score, grid_size)


def _halves(model, size):
    """(order, its two halves): a batch's ``size`` designs by mean natural frequency (robust: over
    their samples too), split in two groups."""
    f = model.modal.frequencies_hz
    key = np.where(np.isfinite(f), f, 0.0).reshape(size, -1).mean(axis=-1)
    order = np.argsort(key, kind="stable")
    return order, np.array_split(order, 2)


def _evaluate_chunk(evaluator: Evaluator, item) -> Evaluation:
    """One chunk (temperature index, designs, grid, density, planned matrices and modes or None) of a
    planned batch (the executor's block function)."""
    k, X, grid, density, planned = item
    return evaluator._evaluate_at(X, k, grid, density, planned)


def _worst_over(evaluator, X, parts) -> Evaluation:
    """One Evaluation of the same designs at several temperatures: the worst of each limit and objective."""
    names = [c.name for c in parts[0].checks]
    checks = []
    for i, c in enumerate(parts[0].checks):
        stack = np.stack([p.checks[i].value for p in parts])
        value = stack.max(axis=0) if c.sense == "max" else stack.min(axis=0)
        entries = np.concatenate([p.checks[i].entries if p.checks[i].entries is not None else p.checks[i].value[:, None]
                                  for p in parts], axis=-1)
        gradual = None if c.gradual is None else np.stack([p.checks[i].gradual for p in parts]).max(axis=0)
        checks.append(c.with_values(value, entries, gradual=gradual))
    assert all([c.name for c in p.checks] == names for p in parts)
    objective = np.stack([p.objective for p in parts]).max(axis=0)
    stable = np.logical_and.reduce([p.stable for p in parts])
    ev = evaluator._score(X, objective, checks, stable, max(p.grid_size for p in parts))
    if parts[0].violation_probability is not None:  # robust: the worst temperature's probability
        ev.violation_probability = np.stack([p.violation_probability for p in parts]).max(axis=0)
    return ev


def _concatenate(X, parts) -> Evaluation:
    """One Evaluation from evaluations of consecutive slices of X."""
    checks = []
    for i, c in enumerate(parts[0].checks):
        values = np.concatenate([p.checks[i].value for p in parts])
        entries = [p.checks[i].entries for p in parts]
        same = all(e is not None and e.shape[1:] == entries[0].shape[1:] for e in entries)
        gradual = None if c.gradual is None else np.concatenate([p.checks[i].gradual for p in parts])
        checks.append(c.with_values(values, np.concatenate(entries) if same else values[:, None], gradual=gradual))
    return Evaluation(
        X=X,
        objective=np.concatenate([p.objective for p in parts]),
        checks=checks,
        stable=np.concatenate([p.stable for p in parts]),
        penalties=np.concatenate([p.penalties for p in parts]),
        violation=np.concatenate([p.violation for p in parts]),
        score=np.concatenate([p.score for p in parts]),
        grid_size=max(p.grid_size for p in parts),
        violation_probability=(None if parts[0].violation_probability is None
                               else np.concatenate([p.violation_probability for p in parts])),
    )


def _take(ev: Evaluation, idx) -> Evaluation:
    checks = [c.with_values(c.value[idx], None if c.entries is None else c.entries[idx],
                            gradual=None if c.gradual is None else c.gradual[idx]) for c in ev.checks]
    return Evaluation(ev.X[idx], ev.objective[idx], checks, ev.stable[idx], ev.penalties[idx],
                      ev.violation[idx], ev.score[idx], ev.grid_size,
                      None if ev.violation_probability is None else ev.violation_probability[idx])
