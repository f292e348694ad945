"""The hybrid solver: differential evolution, then SLSQP with the limits as constraints.

0. **Relaxation** — for a grid (``discrete``) location problem, the same problem with the
   isolators anywhere in the grid's boxes is solved first (steps 1 and 2); the roundings
   of its optimum to the grid (:mod:`isolab.optim.relaxation`), the most promising
   polished, become starting designs of the grid search.
1. **Global search** — :func:`scipy.optimize.differential_evolution` with
   ``vectorized=True``: each generation, the whole population is one batched
   :class:`~isolab.core.analysis.MountModel` evaluation. Grid indices, regions and
   candidate choices are integer variables; a location already taken is repaired
   to the nearest free one. Limits are penalties (:mod:`isolab.optim.objective`).
   The project's own design and any ``initial`` designs are members of the first
   population, so the search never ends worse than they are.
2. **Polish** — from the best few distinct designs, SLSQP on the continuous
   variables (discrete ones held) minimises the objective with every limit entry
   as a real inequality constraint; gradients are central differences computed as
   one batch.
3. **Neighbourhood search** — for discrete locations: moves of one isolator by 1, 2
   or 4 grid steps, of two isolators by a step each, to another region or candidate,
   and swaps of two isolators, screened as one batch; the most promising are
   polished, until no move improves.
4. The design is re-analysed with :func:`isolab.core.analyze`; the objective and
   limits reported are that analysis's.

With the same settings and seed the result is the same, unless the time limit
cuts a phase short.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields

import numpy as np
from scipy.optimize import differential_evolution, minimize, nnls
from scipy.stats import qmc

from ..core.analysis import analyze
from ..core.cancel import report_progress
from ..core.errors import ModelError
from ..core.executor import Executor, executor_for
from .objective import FEASIBILITY_TOLERANCE, Evaluator
from .robust import statistic_of, violation_probability
from .problem import OptimizationProblem
from .result import BestSoFar, OptimizationResult, limit_status
from .relaxation import roundings
from .variables import Location, Part

__all__ = ["SolverSettings", "optimize", "optimize_project", "objective_of"]

#: share of the time limit for the global search when a polish follows
_GLOBAL_SHARE = 0.7
#: SLSQP keeps each limit entry this far inside (relative); random-response limits
#: a little more, for the difference between the polish grid and analyze's
_CONSTRAINT_MARGIN = 1e-7
_RANDOM_CONSTRAINT_MARGIN = 5e-4
#: progress reports and best-so-far snapshots: at most one per this interval [s] within
#: a phase (a GUI redraws on each); the end of a phase always reports
_REPORT_INTERVAL_S = 0.1


@dataclass(frozen=True)
class SolverSettings:
    """Settings of :func:`optimize` (``optimization.settings`` of a project).

    Attributes
    ----------
    seed : int — seeds the initial population and the search
    population : int — members of the differential-evolution population (at least 5)
    generations : int — at most this many generations per run
    stall_generations : int — stop a run when the best score improved by less than
        1e-6 (relative) over this many generations
    time_limit_s : float [s] — for the whole optimization; the global search stops at
        70 % of it when a polish follows
    mutation : float or (min, max) — differential weight (dithered when a range)
    crossover : float — crossover probability
    workers : int — threads evaluating slices of each population
    polish : bool — run the SLSQP polish and neighbourhood search
    restarts : int — further global runs, each with its own random stream from the seed;
        their best designs all compete in the polish
    rounds : int — location variables: at most this many further rounds (a fresh global run
        and its own local phase) while a quarter of the time limit remains
    polish_starts : int — distinct designs the polish starts from (multistart)
    relaxation : bool — grid (discrete) locations, with ``polish``: first solve the continuous
        relaxation (within 35 % of the time limit) and start the grid search from the best
        of its roundings to the grid, polished
    scheduler : str or None — address of a Dask scheduler (``tcp://host:8786``): the
        populations are evaluated in chunks on its cluster (same result as in-process);
        None: in this process (with ``workers`` threads)
    """

    seed: int = 1
    population: int = 30
    generations: int = 300
    stall_generations: int = 30
    time_limit_s: float = 120.0
    mutation: float | tuple = (0.5, 1.0)
    crossover: float = 0.7
    workers: int = 1
    polish: bool = True
    restarts: int = 0
    polish_starts: int = 4
    rounds: int = 0
    relaxation: bool = True
    scheduler: str | None = None

    @classmethod
    def from_model(cls, model, **overrides) -> "SolverSettings":
        """From a :class:`~isolab.io.schema.SettingsModel`; ``overrides`` that are None are ignored."""
        values = {}
        names = {f.name for f in fields(cls)}
        if model is not None:
            for name in names:
                if hasattr(model, name):
                    values[name] = getattr(model, name)
        for k, v in overrides.items():
            if v is not None:
                if k not in names:
                    raise TypeError(f"unknown setting {k!r}")
                values[k] = v
        if isinstance(values.get("mutation"), list):
            values["mutation"] = tuple(values["mutation"])
        return cls(**values)


class _Stop(Exception):
    """Internal: the time limit or the cancel token stopped a phase."""


class _Tracker:
    """Bookkeeping across phases: best designs, limit history, evaluations, progress."""

    def __init__(self, problem, evaluator, settings, progress, cancel, t0, on_best=None):
        self.problem = problem
        self.evaluator = evaluator
        self.settings = settings
        self.progress = progress
        self.cancel = cancel
        self.t0 = t0
        self.deadline = t0 + settings.time_limit_s
        self.phase_deadline = self.deadline
        self.history = []
        self.generations = 0
        self.cancelled = False
        self.timed_out = False
        self.archive_x = np.zeros((0, problem.size))
        self.archive_score = np.zeros(0)
        self.best = None  # (score, x, objective, n_violated, feasible), lowest score evaluated
        self.local = None  # the _LocalState once the local phase has offered a design
        self.phase = "global"
        self.on_best = on_best
        self._best_key = None  # (x, score) of the design last seen by report_best
        self._best_found = None  # (elapsed_s, evaluations, phase) when it became the best
        self._best_pending = False
        self._last_best = -np.inf
        self.ever_ok = {}
        self.archive_size = max(64, 8 * settings.polish_starts)
        self._last_report = -np.inf
        self._last_phase = None

    def elapsed(self):
        return time.perf_counter() - self.t0

    def check(self):
        if self.cancel is not None and self.cancel.cancelled:
            self.cancelled = True
            raise _Stop()
        if time.perf_counter() > self.phase_deadline:
            self.timed_out = True
            raise _Stop()

    def evaluate(self, X, **kw):
        self.check()
        ev = self.evaluator.evaluate(X, **kw)
        self.record(ev)
        self.report_best()
        return ev

    def current(self):
        """(x, score, objective, n_violated, feasible) of the design :func:`optimize` would
        return now: the local phase's best once it has one, else the lowest score; or None."""
        if self.local is not None and self.local.x is not None:
            return self.local.values
        return self.best

    def report_best(self, force=False):
        """Send ``on_best`` a :class:`BestSoFar` when the current design has changed.

        At most one per ``_REPORT_INTERVAL_S``; a change held back is sent by a later
        call (every evaluation makes one) or by ``force`` (the end of a phase).
        """
        if self.on_best is None:
            return
        cur = self.current()
        if cur is None:
            return
        key = (cur[1].tobytes(), cur[0])
        if key != self._best_key:
            self._best_key = key
            self._best_found = (self.elapsed(), int(self.evaluator.designs_evaluated), self.phase)
            self._best_pending = True
        now = time.perf_counter()
        if not self._best_pending or (not force and now - self._last_best < _REPORT_INTERVAL_S):
            return
        self._best_pending, self._last_best = False, now
        score, x, objective, violated, feasible = cur
        elapsed, evaluations, phase = self._best_found
        self.on_best(BestSoFar(
            objective=objective, objective_unit=self.problem.objective_unit, score=score, n_violated=violated,
            feasible=feasible, elapsed_s=elapsed, evaluations=evaluations, phase=phase,
            design=self.problem.isolator_dicts(self.problem.repair(x)),
            part_types=tuple(self.problem.type_records()),
        ))

    def record(self, ev):
        for i, name in enumerate(ev.limit_names):
            self.ever_ok[name] = self.ever_ok.get(name, False) or bool(np.any(ev.stable & (ev.violation[:, i] == 0)))
        i = int(np.argmin(ev.score))
        if self.best is None or ev.score[i] < self.best[0]:
            self.best = (float(ev.score[i]), ev.X[i].copy(), float(ev.objective[i]), int(ev.n_violated[i]),
                         bool(ev.feasible[i]))
        x = np.concatenate([self.archive_x, ev.X])
        s = np.concatenate([self.archive_score, ev.score])
        order = np.argsort(s, kind="stable")
        keep = []
        seen = set()
        for j in order:
            key = np.round(x[j], 9).tobytes()
            if key in seen:
                continue
            seen.add(key)
            keep.append(j)
            if len(keep) >= self.archive_size:
                break
        self.archive_x, self.archive_score = x[keep], s[keep]

    def log(self, phase, fraction, generation=None):
        score, _, objective, violated, _ = self.best
        entry = {
            "phase": phase,
            "generation": generation,
            "evaluations": int(self.evaluator.designs_evaluated),
            "elapsed_s": round(self.elapsed(), 4),
            "best_score": score,
            "best_objective": objective,
            "violated": violated,
        }
        self.history.append(entry)
        now = time.perf_counter()
        # at most ten reports a second (a GUI redraws on each), but every phase change
        if self.progress is None or (now - self._last_report < _REPORT_INTERVAL_S and phase == self._last_phase):
            return
        self._last_report, self._last_phase = now, phase
        unit = self.problem.objective_unit
        gen = f"generation {generation}" if generation is not None else phase
        report_progress(self.progress, min(max(fraction, 0.0), 1.0),
                        f"{gen}: best {objective:.5g} {unit}, {violated} limit(s) violated")


def _initial_population(problem, n, rng, seeds):
    """Latin hypercube over the bounds, with the seed designs as the first members."""
    sampler = qmc.LatinHypercube(d=problem.size, rng=rng)
    u = sampler.random(n)
    lo, hi = problem.lower.astype(float), problem.upper.astype(float)
    ii = problem.integrality
    lo_w, hi_w = lo.copy(), hi.copy()
    lo_w[ii] -= 0.5 - 1e-9  # integers: every value equally likely
    hi_w[ii] += 0.5 - 1e-9
    pop = lo_w + u * (hi_w - lo_w)
    pop[:, ii] = np.clip(np.rint(pop[:, ii]), lo[ii], hi[ii])
    for i, s in enumerate(seeds[:n]):
        pop[i] = s
    return pop


def _global_search(tracker, problem, settings, seeds, run, budget_end, n_runs):
    """One differential-evolution run; returns when done, stalled, out of time or cancelled."""
    rng = np.random.default_rng([settings.seed, run])
    pop = _initial_population(problem, max(5, settings.population), rng, seeds)
    best_hist = []
    t_start = time.perf_counter()
    tracker.phase_deadline = budget_end
    tracker.phase = "global"
    G = settings.generations

    def func(xt):
        ev = tracker.evaluate(xt.T)
        return ev.score

    def callback(intermediate_result):
        tracker.generations += 1
        best_hist.append(float(intermediate_result.fun))
        g = len(best_hist)
        span = max(budget_end - t_start, 1e-9)
        frac_run = max(g / G, (time.perf_counter() - t_start) / span)
        share = _GLOBAL_SHARE if settings.polish else 1.0
        tracker.log("global", share * (run + min(frac_run, 1.0)) / n_runs, generation=tracker.generations)
        if tracker.cancel is not None and tracker.cancel.cancelled:
            tracker.cancelled = True
            return True
        if time.perf_counter() > budget_end:
            tracker.timed_out = True
            return True
        k = settings.stall_generations
        if g > k and best_hist[-k - 1] - best_hist[-1] <= 1e-6 * max(abs(best_hist[-1]), 1e-12):
            return True
        return False

    mutation = settings.mutation
    if isinstance(mutation, (list, tuple)):
        mutation = tuple(float(m) for m in mutation)
        if mutation[0] == mutation[1]:
            mutation = mutation[0]
    try:
        differential_evolution(
            func,
            problem.bounds,
            maxiter=G,
            popsize=1,
            tol=0.0,
            atol=0.0,
            mutation=mutation,
            recombination=settings.crossover,
            rng=rng,
            callback=callback,
            polish=False,
            init=pop,
            updating="deferred",
            vectorized=True,
            integrality=problem.integrality if np.any(problem.integrality) else None,
        )
    except _Stop:
        pass


class _Polisher:
    """SLSQP on the continuous variables of a design, discrete ones held."""

    def __init__(self, tracker, problem, evaluator):
        self.tracker = tracker
        self.problem = problem
        self.evaluator = evaluator
        self.cont = np.flatnonzero(problem.continuous)
        lo, hi = problem.lower[self.cont], problem.upper[self.cont]
        self.lo, self.span = lo, hi - lo

    def __call__(self, x0, rounds=2):
        if self.cont.size == 0:
            return x0
        x = np.array(x0, dtype=float)
        for _ in range(rounds):
            x_new = self._run(x)
            moved = np.max(np.abs((x_new - x)[self.cont] / self.span)) if self.cont.size else 0
            x = x_new
            if moved < 1e-6 or not self.evaluator.needs_random:
                break  # the grid (built around the start) is only rebuilt for random
        return x

    def _run(self, x0):
        ev_ = self.evaluator
        grid = ev_.grid_for(x0, density=1.0) if ev_.needs_random else None
        n = self.cont.size
        h = 1e-6
        values, grads = {}, {}

        def designs(Z):
            X = np.repeat(x0[None, :], Z.shape[0], axis=0)
            X[:, self.cont] = self.lo + Z * self.span
            return X

        def measure(Z):
            ev = self.tracker.evaluate(designs(Z), grid=grid)
            f = ev.objective / f_scale
            margins = []
            for c in ev.checks:
                eps = _RANDOM_CONSTRAINT_MARGIN if c.spec.needs == "random" else _CONSTRAINT_MARGIN
                margins.append(c.entry_margins - eps)
            cons = np.concatenate(margins, axis=1) if margins else np.zeros((Z.shape[0], 0))
            bad = ~ev.stable
            f = np.where(bad, 1e6, f)
            cons = np.where(bad[:, None], -1.0, cons)
            return f, np.nan_to_num(cons, nan=-1.0, posinf=1e6, neginf=-1e6)

        def value(z):
            key = z.tobytes()
            if key not in values:
                f, c = measure(z[None, :])
                values.clear()
                values[key] = (f[0], c[0])
            return values[key]

        def gradient(z):
            # central differences of the objective and every constraint, one batch
            key = z.tobytes()
            if key not in grads:
                Z = np.repeat(z[None, :], 2 * n, axis=0)
                Z[:n] += h * np.eye(n)
                Z[n:] -= h * np.eye(n)
                f, c = measure(Z)
                grads.clear()
                grads[key] = ((f[:n] - f[n:]) / (2 * h), ((c[:n] - c[n:]) / (2 * h)).T)
            return grads[key]

        ev0 = self.tracker.evaluate(x0[None, :], grid=grid)
        f_scale = float(ev0.objective[0]) if np.isfinite(ev0.objective[0]) and ev0.objective[0] > 0 else 1.0
        z0 = np.clip((x0[self.cont] - self.lo) / self.span, 0.0, 1.0)
        constraints = []
        if ev0.checks:
            constraints = [{"type": "ineq", "fun": lambda z: value(z)[1], "jac": lambda z: gradient(z)[1]}]
        res = minimize(
            lambda z: value(z)[0],
            z0,
            jac=lambda z: gradient(z)[0],
            method="SLSQP",
            bounds=[(0.0, 1.0)] * n,
            constraints=constraints,
            options={"maxiter": 100, "ftol": 1e-12},
        )
        x = np.array(x0, dtype=float)
        x[self.cont] = self.lo + np.clip(res.x, 0.0, 1.0) * self.span
        return x


def _better(a, b):
    """Is evaluation row a better than b? Feasible beats infeasible, then objective, else score."""
    fa, fb = a[0], b[0]
    if fa != fb:
        return fa
    return a[1] < b[1] - 1e-12 * max(abs(b[1]), 1.0)


def _rank(ev, i):
    """(feasible, objective or score) of evaluation row i."""
    feas = bool(ev.feasible[i])
    return (feas, float(ev.objective[i]) if feas else float(ev.score[i]))


def _distinct_starts(problem, xs, scores, k):
    """Up to k designs, best first, that differ in their discrete part or by > 5 % of the box."""
    chosen = []
    span = np.where(problem.upper > problem.lower, problem.upper - problem.lower, 1.0)
    for x in xs[np.argsort(scores, kind="stable")]:
        key = problem.discrete_key(x)
        far = True
        for c in chosen:
            if problem.discrete_key(c) == key and np.max(np.abs((x - c) / span)[problem.continuous], initial=0) < 0.05:
                far = False
                break
        if far:
            chosen.append(x)
        if len(chosen) >= k:
            break
    return chosen


def _occupied(problem, x):
    """(n,) the grid point / candidate number each isolator of design x occupies."""
    region, values = problem.kind(Location).choice(np.asarray(x, dtype=float)[None, :])
    return problem.location.flat_index(region, values)[0]


def _neighbours(problem, x, relocate=True):
    """Designs one move away from x on the discrete locations.

    Moves: one isolator by one grid step (diagonals included) or by 2 or 4 steps
    along an axis; two isolators by one step each; an isolator to another region;
    ``relocate``: an isolator to any free grid point or candidate (different seeds end in
    different arrangements, and one isolator at a time is how one reaches another);
    two isolators swapping places (which matters when their stiffness differs).
    """
    lay = problem.layout
    loc = problem.location
    n = problem.n_isolators
    x = problem.repair(x)
    moves = []  # arrays of new designs
    if loc is None:
        return np.zeros((0, problem.size))
    A = lay.loc_cols.shape[1]
    if loc.kind == "discrete" and A:
        unit = np.array(np.meshgrid(*[[-1, 0, 1]] * A, indexing="ij")).reshape(A, -1).T
        unit = unit[np.any(unit != 0, axis=1)]
        far = np.concatenate([s * k * np.eye(A, dtype=int) for k in (2, 4) for s in (-1, 1)])
        for i in range(n):
            for d in np.concatenate([unit, far]):
                y = x.copy()
                y[lay.loc_cols[i]] += d
                moves.append(y)
        for i in range(n):
            for j in range(i + 1, n):
                for di in unit:
                    for dj in unit:
                        y = x.copy()
                        y[lay.loc_cols[i]] += di
                        y[lay.loc_cols[j]] += dj
                        moves.append(y)
    for i in range(n):
        if lay.region_cols[i] >= 0:
            for r in range(loc.n_regions):
                if r != int(x[lay.region_cols[i]]):
                    y = x.copy()
                    y[lay.region_cols[i]] = r
                    moves.append(y)
    if relocate:  # one isolator to any point the others leave free (jumps between basins)
        regions, values = loc.encoded_points()
        used = _occupied(problem, x)
        free = np.setdiff1d(np.arange(loc.n_points), used)
        for i in range(n):
            y = np.repeat(x[None, :], free.size, axis=0)
            if lay.region_cols[i] >= 0:
                y[:, lay.region_cols[i]] = regions[free]
            y[:, lay.loc_cols[i]] = values[free]
            moves.extend(y)
    cols = [np.concatenate(([lay.region_cols[i]] if lay.region_cols[i] >= 0 else [], lay.loc_cols[i])).astype(int)
            for i in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            y = x.copy()
            y[cols[i]], y[cols[j]] = x[cols[j]], x[cols[i]]
            moves.append(y)
    if not moves:
        return np.zeros((0, problem.size))
    out = np.array(moves)
    ii = problem.integrality
    inside = np.all((out[:, ii] >= problem.lower[ii]) & (out[:, ii] <= problem.upper[ii]), axis=1)
    out = problem.repair(out[inside])
    keys = {tuple(np.rint(x[ii]).astype(int))}
    uniq = []
    for y in out:
        k = tuple(np.rint(y[ii]).astype(int))
        if k not in keys:
            keys.add(k)
            uniq.append(y)
    return np.array(uniq).reshape(-1, problem.size)


class _LocalState:
    """Best design of the local phase (kept when the time limit interrupts it)."""

    def __init__(self, tracker=None):
        self.tracker = tracker
        self.x = None
        self.rank = None
        self.values = None  # (score, x, objective, n_violated, feasible), as _Tracker.best

    def offer(self, ev, i=0):
        r = _rank(ev, i)
        if self.rank is None or _better(r, self.rank):
            self.x, self.rank = ev.X[i].copy(), r
            self.values = (float(ev.score[i]), self.x, float(ev.objective[i]), int(ev.n_violated[i]),
                           bool(ev.feasible[i]))
            if self.tracker is not None:
                self.tracker.local = self
                self.tracker.report_best()
            return True
        return False


def _local_phase(tracker, problem, evaluator, settings, seeds, state):
    """Multistart polish, then the neighbourhood search on discrete locations.

    Designs are compared as :func:`isolab.core.analyze` evaluates them (random
    response on the design's own density-1 grid), so that the seeds and every
    start can only be improved on.
    """
    polish = _Polisher(tracker, problem, evaluator)
    tracker.phase = "polish"
    starts = _distinct_starts(problem, tracker.archive_x, tracker.archive_score, settings.polish_starts)
    keys = [np.round(x, 9).tobytes() for x in starts]
    for s in seeds:
        if np.round(s, 9).tobytes() not in keys:
            starts.append(problem.repair(s))
    polished = []  # (rank, x) of every polished start
    for i, x0 in enumerate(starts):
        state.offer(tracker.evaluate(x0[None, :], density=1.0))
        x1 = polish(x0)
        ev1 = tracker.evaluate(x1[None, :], density=1.0)
        state.offer(ev1)
        polished.append((_rank(ev1, 0), ev1.X[0].copy()))
        tracker.log("polish", _GLOBAL_SHARE + (1 - _GLOBAL_SHARE) * 0.5 * (i + 1) / len(starts))
    tracker.report_best(force=True)
    if not problem.has_discrete_location:
        return state.x
    tracker.phase = "neighbourhood"
    # a descent from each of the best few distinct polished designs, not only from the best:
    # neighbouring arrangements of the grid sit in different basins
    order = sorted(range(len(polished)), key=lambda k: (not polished[k][0][0], polished[k][0][1]))
    keys: set = set()
    descents = 0
    for k in order:
        x = polished[k][1]
        key = problem.discrete_key(x)
        if key in keys:
            continue
        keys.add(key)
        # the progress bar's last half of the local phase, a slice per descent
        span = tuple(_GLOBAL_SHARE + (1 - _GLOBAL_SHARE) * (0.5 + 0.5 * (descents + e) / _DESCENTS) for e in (0, 1))
        _descend(tracker, problem, evaluator, polish, state, x, polished[k][0], span)
        descents += 1
        if descents >= _DESCENTS:
            break
    return state.x


#: neighbourhood descents from this many of the best distinct polished designs
_DESCENTS = 3
#: without continuous variables, this many of the best neighbours are scored again (density 1) per sweep
_RESCORED = 64
#: with continuous variables, up to this many of the best neighbours are polished per sweep (a move
#: changes the loads, so the neighbours' order before the polish is only a rough guide)
_POLISHED = 4
#: a neighbour whose merit exceeds the current objective by this fraction is not polished
_MERIT_MARGIN = 0.01


class _Merit:
    """How good a neighbour may become once polished: its objective plus the first-order cost of
    restoring the limits that are active at the current design.

    A move changes the isolators' loads, so the limits that the polish holds exactly (a static
    deflection at its maximum, say) are slightly violated or slack at every neighbour before it
    is polished. The global search's penalty ``P (1 + v)`` would put a neighbour that a 0.1 %
    stiffer isolator makes feasible behind every feasible one. Here such entries cost their
    Lagrange multiplier times the margin, ``f - sum(lambda_e m_e)`` (the first-order change of
    the polished objective, the multipliers from the KKT conditions at the current design);
    limits not active there keep the penalty ``P v``.
    """

    #: an entry is active when its relative margin at the current design is within this
    ACTIVE = 1e-3
    #: finite-difference step, as a fraction of each continuous variable's range
    STEP = 1e-6

    def __init__(self, tracker, problem, polish, x):
        self.penalty = tracker.evaluator.penalty_scale
        self.active: list = []  # per limit: (entry indices, multipliers) active at x
        cont = polish.cont
        n = cont.size
        if n == 0:
            return
        h = self.STEP * polish.span
        X = np.repeat(np.asarray(x, dtype=float)[None, :], 2 * n + 1, axis=0)
        X[1:n + 1, cont] += np.diag(h)
        X[n + 1:, cont] -= np.diag(h)
        ev = tracker.evaluate(X)
        if not np.all(ev.stable):
            self.active = [(np.zeros(0, dtype=int), np.zeros(0)) for _ in ev.checks]
            return
        z = (np.asarray(x, dtype=float)[cont] - polish.lo) / polish.span
        free = (z > 1e-6) & (z < 1 - 1e-6)  # at a bound the bound's own multiplier takes the slack
        grad_f = (ev.objective[1:n + 1] - ev.objective[n + 1:]) / (2 * h)
        columns, where = [], []
        for i, c in enumerate(ev.checks):
            m = np.asarray(c.entry_margins, dtype=float)
            act = np.flatnonzero(np.abs(m[0]) <= self.ACTIVE)
            for e in act:
                columns.append((m[1:n + 1, e] - m[n + 1:, e]) / (2 * h))
                where.append((i, e))
        lam = np.zeros(len(columns))
        if columns and np.any(free):
            A = np.array(columns).T[free]
            if np.all(np.isfinite(A)) and np.all(np.isfinite(grad_f[free])):
                lam = nnls(A, grad_f[free])[0]  # grad f = sum(lambda_e grad m_e), lambda >= 0
        self.active = [(np.array([e for (j, e) in where if j == i], dtype=int),
                        np.array([lam[k] for k, (j, _) in enumerate(where) if j == i]))
                       for i in range(len(ev.checks))]

    def of(self, ev) -> np.ndarray:
        """(S,) the merit of every design of Evaluation ``ev`` (inf for an unstable layout)."""
        merit = np.array(ev.objective, dtype=float)
        for i, c in enumerate(ev.checks):
            entries, lam = self.active[i] if i < len(self.active) else (np.zeros(0, dtype=int), np.zeros(0))
            if entries.size == 0:
                merit = merit + self.penalty * ev.violation[:, i]
                continue
            m = np.asarray(c.entry_margins, dtype=float)
            rest = np.delete(m, entries, axis=1)
            others = np.maximum(0.0, -rest.min(axis=1)) if rest.shape[1] else 0.0
            merit = merit - m[:, entries] @ lam + self.penalty * others
        return np.where(ev.stable & np.isfinite(merit), merit, np.inf)


def _descend(tracker, problem, evaluator, polish, state, x, rank, span=(0.85, 1.0)):
    """Neighbourhood descent on the discrete locations from design x (of rank ``rank``): move to
    the first of the most promising neighbours (:class:`_Merit`) that, polished, beats the
    current design, until none does. Every design it reaches is offered to ``state`` (the best
    of the phase). Progress goes from ``span[0]`` towards ``span[1]`` with every sweep."""
    P = evaluator.penalty_scale
    sweep = 0
    relocate = False  # the small moves first; the relocations where they no longer improve
    merit = _Merit(tracker, problem, polish, x)
    while True:
        sweep += 1
        cand = _neighbours(problem, x, relocate=relocate)
        if cand.shape[0] == 0:
            break
        ev = tracker.evaluate(cand)
        improved = False
        if polish.cont.size == 0:
            # nothing to polish: the best neighbours scored again as analyze() does, in one batch
            soft = np.where(ev.stable, ev.objective + P * ev.violation.sum(axis=1), np.inf)
            order = np.argsort(soft, kind="stable")
            top = order[:_RESCORED][np.isfinite(soft[order[:_RESCORED]])]
            if top.size:
                ev_y = tracker.evaluate(ev.X[top], density=1.0)
                best = min(range(top.size), key=lambda i: (not ev_y.feasible[i], _rank(ev_y, i)[1]))
                r = _rank(ev_y, best)
                if _better(r, rank):
                    x, rank = ev_y.X[best].copy(), r
                    state.offer(ev_y, best)
                    improved = True
        else:
            soft = merit.of(ev)
            order = np.argsort(soft, kind="stable")
            for j in order[:_POLISHED]:
                if not np.isfinite(soft[j]):
                    break
                if rank[0] and soft[j] >= rank[1] + _MERIT_MARGIN * abs(rank[1]):
                    break  # polishing cannot bring it back below the current design
                y = polish(ev.X[j])
                ev_y = tracker.evaluate(y[None, :], density=1.0)
                r = _rank(ev_y, 0)
                if _better(r, rank):
                    x, rank = ev_y.X[0].copy(), r
                    state.offer(ev_y)
                    improved = True
                    merit = _Merit(tracker, problem, polish, x)
                    break
        tracker.log("neighbourhood", span[0] + (span[1] - span[0]) * (1 - 0.8 ** sweep))
        if not improved:
            if relocate:
                break
            relocate = True
        else:
            relocate = False


#: a further round starts only while at least this share of the time limit remains
_ROUND_MIN_SHARE = 0.25
#: with further rounds the first global search and local phase fill the progress bar up to this
#: fraction; the rounds, bounded by the time limit only, fill the rest by time (the bar never goes back)
_ROUNDS_PROGRESS = 0.7


def _further_rounds(tracker, problem, evaluator, settings, seeds, state, n_runs, progress=None):
    """Location variables: spend the time left on fresh rounds (a global run with its own stream,
    then the local phase from its own best designs), keeping the best design of all.

    Different seeds tend to end in different basins (of the grid, or of the continuous
    regions: which isolator takes which corner); independent rounds make every seed visit
    several, so that the results agree. A round starts only while a
    quarter of the time limit remains; at most ``settings.rounds`` of them. ``progress`` (the
    run's own callback) then shows the time from the first round's start to the deadline on
    the last part of the bar (:data:`_ROUNDS_PROGRESS` to 1).
    """
    if not _has_rounds(problem, settings):
        return
    begin = time.perf_counter()
    for r in range(settings.rounds):
        remaining = tracker.deadline - time.perf_counter()
        if tracker.cancelled or remaining < _ROUND_MIN_SHARE * settings.time_limit_s:
            return
        if progress is not None:
            tracker.progress = _by_time(progress, _ROUNDS_PROGRESS, 1.0, begin, tracker.deadline, f"round {r + 1}, ")
        tracker.archive_x, tracker.archive_score = np.zeros((0, problem.size)), np.zeros(0)  # this round's own
        tracker.timed_out = False
        _global_search(tracker, problem, settings, seeds[:1], n_runs + r, time.perf_counter() + 0.5 * remaining,
                       n_runs)
        if tracker.cancelled:
            return
        tracker.phase_deadline = tracker.deadline
        local = _LocalState()
        try:
            _local_phase(tracker, problem, evaluator, settings, [], local)
        except _Stop:
            pass
        finally:
            if local.x is not None:
                tracker.phase_deadline = np.inf  # one more evaluation to offer the round's best
                state.offer(tracker.evaluate(local.x[None, :], density=1.0))
                tracker.phase_deadline = tracker.deadline
        tracker.report_best(force=True)


#: share of the time limit the continuous relaxation of a grid location problem may use
_RELAXATION_SHARE = 0.35
#: the roundings of the relaxed optimum polished, the most promising first (:class:`_Merit`)
_ROUNDINGS_POLISHED = 8
#: the best polished roundings that become starting designs of the grid search
_ROUNDING_STARTS = 3


def _has_rounds(problem, settings) -> bool:
    """Whether the run may spend its time left on further rounds (:func:`_further_rounds`)."""
    return problem.location is not None and settings.polish and settings.rounds > 0


def _by_time(progress, start, stop, t_begin, t_end, prefix=""):
    """A progress callback for phases bounded by time only: the share of the time from ``t_begin`` to
    ``t_end`` gone, mapped onto ``start..stop`` whatever fraction the phase reports (monotone)."""
    def report(fraction, message):
        gone = (time.perf_counter() - t_begin) / max(t_end - t_begin, 1e-9)
        progress(start + (stop - start) * min(max(gone, 0.0), 1.0), prefix + message)
    return report


def _scaled(progress, start, stop, prefix=""):
    """A progress callback that maps a phase's fractions 0..1 onto ``start..stop`` of the whole run
    (and puts ``prefix`` before its messages)."""
    if progress is None or ((start, stop) == (0.0, 1.0) and not prefix):
        return progress
    return lambda fraction, message: progress(start + (stop - start) * fraction, prefix + message)


def _relaxation_starts(tracker, problem, relaxed, settings, initial, executor, progress) -> list:
    """Grid designs around the optimum of the continuous relaxation ``relaxed`` of ``problem``.

    The relaxation is searched and polished (phases 1-2, within :data:`_RELAXATION_SHARE` of
    the time limit); every rounding of its optimum to the grid is scored as one batch and the
    most promising ones (:class:`_Merit`, the relaxed optimum's multipliers) are polished on
    the grid. The best few polished roundings are returned: starting designs of the grid search
    (members of its first population, so that it never ends worse than they are).
    """
    t_end = tracker.t0 + _RELAXATION_SHARE * settings.time_limit_s
    ev_r = Evaluator(relaxed, density=0.5, workers=settings.workers, executor=executor)
    sub = _Tracker(relaxed, ev_r, settings, progress, tracker.cancel, tracker.t0)
    sub.deadline = t_end
    local = _LocalState()

    def relaxed_best():  # the relaxation's design so far: its polished best, else its search's
        return local.x if local.x is not None else (sub.best[1] if sub.best is not None else None)

    try:
        seeds = _seed_designs(relaxed, initial)
        _global_search(sub, relaxed, settings, seeds, 0, tracker.t0 + _GLOBAL_SHARE * (t_end - tracker.t0), 1)
        if not sub.cancelled and sub.best is not None:
            sub.phase_deadline = t_end
            try:
                _local_phase(sub, relaxed, ev_r, settings, seeds, local)
            except _Stop:
                pass
        tracker.cancelled = sub.cancelled
        x_r = relaxed_best()
        if x_r is None or sub.cancelled:
            _stopped(tracker, problem, relaxed, x_r)
            return []
        sub.phase_deadline = tracker.deadline  # the multipliers below are part of this phase
        merit = _Merit(sub, relaxed, _Polisher(sub, relaxed, ev_r), x_r)
    except _Stop:
        tracker.cancelled = sub.cancelled
        _stopped(tracker, problem, relaxed, relaxed_best())
        return []
    finally:
        tracker.evaluator.designs_evaluated += ev_r.designs_evaluated
        ev_r.close()
    # the roundings are scored on the grid problem's evaluator, but by a tracker of their own: like
    # ``initial`` designs they are starting points, and the run's history and snapshots begin
    # with its global search
    grid = _Tracker(problem, tracker.evaluator, settings, None, tracker.cancel, tracker.t0)
    polish = _Polisher(grid, problem, tracker.evaluator)
    X = roundings(problem, relaxed, x_r, rng=np.random.default_rng([settings.seed, 1]))
    try:
        ev = grid.evaluate(X)
        score = merit.of(ev)
        top = np.argsort(score, kind="stable")[:_ROUNDINGS_POLISHED]
        top = top[np.isfinite(score[top])]
        if top.size == 0:
            return []
        if polish.cont.size:
            designs = [polish(ev.X[j]) for j in top]
        else:
            designs = list(ev.X[top])
        ev_y = grid.evaluate(np.array(designs), density=1.0)
    except _Stop:
        tracker.cancelled = grid.cancelled
        return []
    ranks = [_rank(ev_y, i) for i in range(ev_y.X.shape[0])]
    order = sorted(range(len(ranks)), key=lambda i: (not ranks[i][0], ranks[i][1]))
    b = order[0]
    report_progress(progress, 1.0, f"rounding: best {ev_y.objective[b]:.5g} {problem.objective_unit}, "
                                   f"{int(ev_y.n_violated[b])} limit(s) violated")
    return [ev_y.X[i].copy() for i in order[:_ROUNDING_STARTS]]


def _stopped(tracker, problem, relaxed, x_r) -> None:
    """Stopped during the relaxation: the nearest rounding of its best design so far becomes the run's
    best design (scored as ``analyze`` does, and reported), so that Stop keeps the best found so far."""
    if not tracker.cancelled or x_r is None:
        return
    x = roundings(problem, relaxed, x_r, limit=1)[:1]
    tracker.record(tracker.evaluator.evaluate(x, density=1.0))
    tracker.report_best(force=True)


def objective_of(problem: OptimizationProblem, result) -> float:
    """Eq. 70/71 from an :class:`~isolab.core.analysis.AnalysisResult` (CG first); with several
    operating temperatures the worst of them, as the optimizer scores it."""
    results = result.by_temperature or (result,)
    return max(float(problem.objective(r.random, r.harmonic, r.shock)) for r in results)


def _system_from_design(problem, design):
    from ..io.records import isolator_from_record

    types = {iso.isolator_type.name: iso.isolator_type for iso in problem.system.isolators
             if iso.isolator_type is not None}
    part = problem.kind(Part)
    if part is not None:
        types.update(zip(part.names, part.types))
    return problem.system.with_isolators([isolator_from_record(d, f"design[{i}]", types) for i, d in enumerate(design)])


def _seed_designs(problem, initial):
    seeds = []
    try:
        seeds.append(problem.encode(problem.system.isolators))
    except ModelError:
        pass
    for d in initial or ():
        if isinstance(d, OptimizationResult):
            d = d.design
        seeds.append(problem.encode(d))
    return seeds


def optimize(problem: OptimizationProblem, settings: SolverSettings | None = None, *, initial=(),
             progress=None, cancel=None, on_best=None, executor: Executor | None = None,
             scheduler_key: str = "optimization.settings.scheduler") -> OptimizationResult:
    """Minimise Eq. 70/71 subject to the limits; the hybrid method of the module docstring.

    Parameters
    ----------
    problem : OptimizationProblem
    settings : SolverSettings — defaults when None
    initial : sequence of designs (lists of isolators as in :meth:`OptimizationProblem.encode`,
        or OptimizationResults) — put into the first population, e.g. the optimum of a
        case with less freedom
    progress : callable ``progress(fraction, message)``, optional
    cancel : :class:`~isolab.core.cancel.CancelToken`, optional — when cancelled, the
        search stops and the best design so far is returned (``result.cancelled``)
    on_best : callable ``on_best(snapshot)``, optional — called on this (the optimizer's)
        thread with a :class:`~isolab.optim.result.BestSoFar` whenever the design that
        would be returned now improves: at most ten a second, and always at the end of
        each phase. The last snapshot's design is the result's design. (Nothing is sent
        when no design was evaluated, e.g. cancelled before the first generation.)
    executor : :class:`~isolab.core.executor.Executor`, optional — where the populations'
        chunks are evaluated (the caller closes it); default: a Dask cluster when
        ``settings.scheduler`` is set (connected here, closed at the end; an unusable
        address raises :class:`~isolab.core.executor.ClusterError` naming
        ``scheduler_key``), else this process with ``settings.workers`` threads

    Returns
    -------
    OptimizationResult
    """
    settings = settings or SolverSettings()
    t0 = time.perf_counter()
    own = None
    if executor is None and settings.scheduler is not None:
        executor = own = executor_for(settings.scheduler, where=scheduler_key)
    evaluator = Evaluator(problem, density=0.5, workers=settings.workers, executor=executor)
    relaxed = problem.relaxed() if settings.polish and settings.relaxation else None
    main_stop = _ROUNDS_PROGRESS if _has_rounds(problem, settings) else 1.0
    main_start = _RELAXATION_SHARE * main_stop if relaxed else 0.0
    tracker = _Tracker(problem, evaluator, settings, _scaled(progress, main_start, main_stop), cancel, t0,
                       on_best=on_best)
    seeds = _seed_designs(problem, initial)
    state = _LocalState(tracker)
    try:
        if relaxed is not None:
            seeds = seeds + _relaxation_starts(tracker, problem, relaxed, settings, initial, executor,
                                               _scaled(progress, 0.0, main_start, "relaxation, "))
        n_runs = 1 + settings.restarts
        share = _GLOBAL_SHARE if settings.polish else 1.0
        for run in range(n_runs):
            if tracker.cancelled:
                break
            end = t0 + settings.time_limit_s * share * (run + 1) / n_runs
            _global_search(tracker, problem, settings, seeds, run, end, n_runs)
            tracker.report_best(force=True)
        if settings.polish and not tracker.cancelled and tracker.best is not None:
            tracker.phase_deadline = tracker.deadline
            try:
                _local_phase(tracker, problem, evaluator, settings, seeds, state)
            except _Stop:
                pass
            tracker.report_best(force=True)
            _further_rounds(tracker, problem, evaluator, settings, seeds, state, n_runs, progress)
    finally:
        evaluator.close()
        if own is not None:
            own.close()
    current = tracker.current()
    if current is not None:
        x_best = current[1]
    else:
        x_best = seeds[0] if seeds else 0.5 * (problem.lower + problem.upper)
    tracker.progress = progress  # the final report: the whole bar
    return _finish(problem, tracker, evaluator, x_best, settings, t0)


def _finish(problem, tracker, evaluator, x, settings, t0) -> OptimizationResult:
    x = problem.repair(np.asarray(x, dtype=float))
    design = problem.isolator_dicts(x)
    system = _system_from_design(problem, design)
    try:
        analysis = analyze(system, problem.harmonic, problem.random, problem.limits, problem.shock,
                           temperatures_c=[t for t in problem.temperatures_c if t is not None] or None)
    except ModelError:
        analysis = None
    if analysis is None:
        objective, limits = float("inf"), []
        feasible = False
    else:
        objective = objective_of(problem, analysis)
        limits = [limit_status(c) for c in analysis.checks]
        feasible = all(not s["violated"] for s in limits)
    robust = None
    if problem.robust is not None and analysis is not None:
        robust = robust_summary(problem, x, objective, limits, workers=settings.workers)
        feasible = robust["feasible"]
    violations = [s for s in limits if s["violated"]]
    active = [s["name"] for s in limits if s["active"]]
    unit = problem.objective_unit
    if tracker.cancelled:
        status, message = 2, "cancelled: the best design found so far"
    elif robust is not None and feasible:
        status = 0
        message = (f"robust design: {robust['label']} {robust['objective_robust']:.5g} {unit} over "
                   f"{robust['samples']} samples ({objective:.5g} {unit} nominal); every limit violated by at most "
                   f"{robust['max_violation_probability']:.3g} of the samples")
    elif robust is not None:
        status = 1
        worst = [f"{lim['name']} ({lim['probability']:.3g})" for lim in robust["limits"] if not lim["ok"]]
        message = ("no robust design found: violated by more than "
                   f"{robust['max_violation_probability']:.3g} of the samples: {', '.join(worst)}")
    elif feasible:
        status, message = 0, f"feasible design, objective {objective:.5g} {unit}"
    else:
        status = 1
        never = [name for name, ok in tracker.ever_ok.items() if not ok]
        parts = ["no feasible design found"]
        if analysis is None:
            parts.append("the best design found has a rigid-body mode (unstable layout)")
        if never:
            parts.append(f"no design evaluated meets: {', '.join(never)}")
        if violations:
            parts.append("the best design violates: " + "; ".join(
                f"{v['name']} ({v['value']:.4g} {v['unit']} vs limit {v['limit']:.4g} {v['unit']})" for v in violations))
        message = "; ".join(parts)
    elapsed = time.perf_counter() - t0
    report_progress(tracker.progress, 1.0, message)
    return OptimizationResult(
        x=x,
        fun=objective,
        objective=objective,
        objective_unit=unit,
        feasible=feasible,
        success=bool(feasible and not tracker.cancelled),
        cancelled=tracker.cancelled,
        timed_out=tracker.timed_out,
        status=status,
        message=message,
        limits=limits,
        violations=violations,
        active=active,
        never_met=[name for name, ok in tracker.ever_ok.items() if not ok],
        design=design,
        history=tracker.history,
        evaluations=int(evaluator.designs_evaluated),
        nfev=int(evaluator.designs_evaluated),
        nit=tracker.generations,
        elapsed_s=elapsed,
        seed=settings.seed,
        settings=settings,
        analysis=analysis,
        problem=problem,
        robust=robust,
    )


#: fresh samples of the final robust check per batch (bounds the memory of a long check)
_CHECK_BLOCK = 256


def robust_summary(problem: OptimizationProblem, x, nominal_objective, nominal_limits, workers=1) -> dict:
    """Nominal and robust values of one design side by side, and the Monte Carlo check on fresh samples.

    ``nominal_objective`` and ``nominal_limits`` are the nominal analysis' (:func:`limit_status`).
    The robust values are those the optimizer scored (the fixed sample); the check runs the
    design at the fresh samples ``M..M+check_samples-1`` (blocks of ``_CHECK_BLOCK``).
    """
    rs = problem.robust
    x = problem.repair(np.asarray(x, dtype=float))[None, :]
    fixed = Evaluator(problem, density=1.0, workers=workers)
    try:
        ev = fixed.evaluate(x, density=1.0)
    finally:
        fixed.close()
    start, stop = rs.fresh
    values, margins = [], []
    for a in range(start, stop, _CHECK_BLOCK):
        b = min(a + _CHECK_BLOCK, stop)
        per = Evaluator(problem, density=1.0, robust=True, samples=(a, b))
        sampled = per.sampled(x)
        values.append(sampled[0])
        margins.append(sampled[1])
    objective_samples = np.concatenate(values)
    margin_samples = np.concatenate(margins, axis=0)  # (N, L)
    n = objective_samples.size
    fresh_p = violation_probability(margin_samples.T, FEASIBILITY_TOLERANCE)
    nominal = {s["name"]: s for s in nominal_limits}
    alpha = rs.max_violation_probability
    limits = []
    probability = ev.violation_probability
    assert probability is not None
    for i, c in enumerate(ev.checks):
        p_fixed = float(probability[0, i])
        p = float(fresh_p[i])
        limits.append({
            "name": c.name, "label": c.label, "unit": c.unit, "sense": c.sense, "limit": float(c.display_limit),
            "nominal": float(nominal[c.name]["value"]) if c.name in nominal else None,
            "quantile": float(np.asarray(c.display_value).reshape(-1)[0]),
            "probability": p_fixed, "fresh_probability": p,
            "fresh_standard_error": float(np.sqrt(max(p * (1 - p), 1.0 / n) / n)),
            "ok": p_fixed <= alpha + 1e-12,
        })
    finite = objective_samples[np.isfinite(objective_samples)]
    return {
        "statistic": rs.statistic, "label": rs.label, "samples": rs.samples, "check_samples": n,
        "max_violation_probability": alpha, "seed": rs.montecarlo.seed,
        "objective_nominal": float(nominal_objective), "objective_robust": float(ev.objective[0]),
        "objective_fresh": float(statistic_of(objective_samples[None, :], rs.statistic)[0]),
        "fresh_mean": float(finite.mean()) if finite.size else float("inf"),
        "fresh_std": float(finite.std(ddof=1)) if finite.size > 1 else 0.0,
        "fresh_unstable": int(n - finite.size),
        "feasible": bool(ev.stable[0]) and all(lim["ok"] for lim in limits),
        "fresh_feasible": bool(finite.size == n) and all(lim["fresh_probability"] <= alpha for lim in limits),
        "limits": limits,
    }


def optimize_project(project, *, seed=None, time_limit_s=None, initial=(), progress=None, cancel=None,
                     on_best=None, **overrides) -> OptimizationResult:
    """Optimise an :class:`isolab.io.Project` with its ``optimization:`` section.

    ``seed``, ``time_limit_s`` and other :class:`SolverSettings` fields given here
    override the project's settings; ``progress``, ``cancel`` and ``on_best`` are those
    of :func:`optimize`. With ``optimization.pareto`` the result also carries the
    trade-off front (``result.pareto``, :func:`isolab.optim.pareto.pareto_front`; its
    objective end is this result).
    """
    from .pareto import ParetoSettings, pareto_front

    problem = OptimizationProblem.from_project(project)
    settings = SolverSettings.from_model(project.model.optimization.settings, seed=seed,
                                         time_limit_s=time_limit_s, **overrides)
    result = optimize(problem, settings, initial=initial, progress=progress, cancel=cancel, on_best=on_best)
    front = ParetoSettings.from_project(project)
    if front is not None and not result.cancelled:
        result["pareto"] = pareto_front(problem, settings, front, first=result, progress=progress, cancel=cancel)
    return result
