"""The continuous relaxation of grid location problems, the roundings of its designs to the grid,
and the first-order merit of a neighbour (isolab.optim.relaxation, solver._Merit)."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isolab.optim import OptimizationProblem, SolverSettings, optimize
from isolab.optim.objective import Evaluator
from isolab.optim.relaxation import roundings

from .conftest import SCENARIOS, variant

GRID_MM = 10.0


@pytest.fixture(scope="module")
def grid_problem():
    return OptimizationProblem.from_project(variant(variables=SCENARIOS["discrete-free"][0]))


def test_only_grid_problems_have_a_relaxation_and_it_keeps_every_column(grid_problem):
    for name in ("continuous-free", "candidates-free", "individual-free"):
        assert OptimizationProblem.from_project(variant(variables=SCENARIOS[name][0])).relaxed() is None
    relaxed = grid_problem.relaxed()
    assert relaxed.location.kind == "continuous" and relaxed.size == grid_problem.size
    loc = set(np.concatenate([grid_problem.layout.loc_cols.ravel()]).tolist())
    for j, (a, b) in enumerate(zip(grid_problem.variables, relaxed.variables)):
        if j in loc:  # grid index -> fraction of the region
            assert a.integer and not b.integer and (b.lower, b.upper) == (0.0, 1.0)
        else:
            assert (a.name, a.lower, a.upper, a.integer) == (b.name, b.lower, b.upper, b.integer)
    # the relaxation's boxes are the grid's: a design on grid points means the same layout in both
    x = grid_problem.encode(grid_problem.system.isolators)
    xr = relaxed.encode(grid_problem.isolator_dicts(x))
    assert np.allclose(relaxed.decode(xr).positions_m, grid_problem.decode(x).positions_m, atol=1e-12)
    assert np.allclose(relaxed.decode(xr).stiffness_n_per_m, grid_problem.decode(x).stiffness_n_per_m)


def _positions(problem, X):
    return problem.decode(np.atleast_2d(X)).positions_m


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_roundings_put_every_isolator_on_a_grid_point_next_to_its_relaxed_position(grid_problem, data):
    relaxed = grid_problem.relaxed()
    u = np.array(data.draw(st.lists(st.floats(0, 1), min_size=relaxed.size, max_size=relaxed.size)))
    x = relaxed.round_integers(relaxed.lower + u * (relaxed.upper - relaxed.lower))
    X = roundings(grid_problem, relaxed, x)
    p_relaxed = _positions(relaxed, x)[0]
    P = _positions(grid_problem, X)  # (N, n, 3)
    step = GRID_MM * 1e-3
    free = np.all(np.abs(P - p_relaxed) <= step * (1 + 1e-9), axis=(1, 2))
    gaps = [np.max(np.abs(a - b)) for a, b in itertools.combinations(p_relaxed, 2)]
    if min(gaps) > 2 * step:
        # isolators apart: every rounding brackets each relaxed position along every axis
        assert np.all(free)
        # all combinations of the brackets: 2 per isolator and axis between grid points
        lo, hi = relaxed.location.boxes[0]
        between = [np.sum([(lo[a] + 1e-9 < p[a] < hi[a] - 1e-9) and abs(p[a] - step * round(p[a] / step)) > 1e-9
                           for a in range(3)]) for p in p_relaxed]
        assert X.shape[0] == 2 ** int(np.sum(between))
    assert X.shape[0] <= 2 ** (2 * grid_problem.n_isolators)
    keys = {grid_problem.discrete_key(y) for y in X}
    assert len(keys) == X.shape[0]  # no design twice
    for y in X:  # no grid point twice, continuous columns untouched
        assert len({tuple(np.round(p, 9)) for p in _positions(grid_problem, y)[0]}) == grid_problem.n_isolators
        assert np.array_equal(y[grid_problem.continuous], x[grid_problem.continuous])
    # the first one is the nearest rounding (when no isolators met)
    if min(gaps) > 2 * step:
        assert np.all(np.abs(P[0] - p_relaxed) <= step / 2 * (1 + 1e-9))


def test_all_brackets_of_positions_between_grid_points():
    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS["discrete-fixed"][0]))
    relaxed = problem.relaxed()
    x = relaxed.encode(problem.system.isolators)
    lay = relaxed.layout
    # every isolator between grid points on both axes (distinct corners): 4 brackets each
    for i, (fx, fy) in enumerate([(0.11, 0.13), (0.52, 0.35), (0.23, 0.71), (0.84, 0.57)]):
        x[lay.region_cols[i]] = i % 2
        x[lay.loc_cols[i]] = [fx, fy]
    X = roundings(problem, relaxed, x)
    assert X.shape[0] == 4 ** 4
    P = _positions(problem, X)
    p = _positions(relaxed, x)[0]
    for i in range(4):
        corners = {tuple(np.round(q, 9)) for q in P[:, i]}
        assert len(corners) == 4
        xs = sorted({c[0] for c in corners})
        ys = sorted({c[1] for c in corners})
        assert xs[0] < p[i, 0] < xs[1] and xs[1] - xs[0] == pytest.approx(0.01)
        assert ys[0] < p[i, 1] < ys[1] and ys[1] - ys[0] == pytest.approx(0.01)
    # the sample beyond the limit keeps the nearest rounding first
    few = roundings(problem, relaxed, x, limit=10)
    assert few.shape[0] <= 10 and np.array_equal(few[0], X[0])


def test_the_merit_multipliers_meet_the_kkt_conditions_of_a_polished_design(grid_problem):
    import time

    from isolab.optim import solver

    ev = Evaluator(grid_problem, density=0.5)
    tracker = solver._Tracker(grid_problem, ev, SolverSettings(time_limit_s=1e9), None, None, time.perf_counter())
    polish = solver._Polisher(tracker, grid_problem, ev)
    x = polish(grid_problem.encode(grid_problem.system.isolators))
    merit = solver._Merit(tracker, grid_problem, polish, x)
    active = [(i, e, lam) for i, (entries, lams) in enumerate(merit.active) for e, lam in zip(entries, lams)]
    assert active and all(lam >= 0 for _, _, lam in active)  # the static deflections hold the stiffness
    # at the design itself, the merit is its objective; a neighbour slightly violating an active
    # limit costs about lambda times the violation, far less than the search's penalty
    at = tracker.evaluate(x[None, :])
    assert merit.of(at)[0] == pytest.approx(at.objective[0], rel=1e-6)
    z = (x[polish.cont] - polish.lo) / polish.span
    free = (z > 1e-6) & (z < 1 - 1e-6)
    assert np.any(free)
    y = x.copy()
    y[polish.cont[free]] -= 1e-3 * polish.span[free]  # the free stiffnesses a little softer: the sags exceed
    ev_y = tracker.evaluate(y[None, :])
    m_y = merit.of(ev_y)[0]
    penalty = ev_y.objective[0] + ev.penalty_scale * ev_y.violation[0].sum()
    assert ev_y.violation[0].sum() > 0
    # first order: the softer design's objective is lower by about grad f . dy and its margins by
    # grad m . dy; with grad f = sum(lambda grad m) the merit stays at the design's objective
    assert abs(m_y - at.objective[0]) < 0.1 * abs(penalty - at.objective[0])


def test_the_grid_optimum_is_within_a_tenth_of_a_percent_of_the_relaxation_bound():
    """Thesis Case 6 layout (432 grid points, free stiffness): the relaxation's optimum bounds the
    grid's from below; the grid search from its roundings lands within 0.1 % of it."""
    from isolab.optim import solver

    project = variant(variables=SCENARIOS["discrete-free"][0])
    problem = OptimizationProblem.from_project(project)
    settings_ = SolverSettings(seed=1, population=16, generations=30, stall_generations=10, time_limit_s=60,
                               polish_starts=1, rounds=0)
    relaxed = optimize(problem.relaxed(), settings_)
    messages = []
    grid = optimize(problem, settings_, progress=lambda fraction, message: messages.append((fraction, message)))
    assert relaxed.feasible and grid.feasible
    assert relaxed.objective <= grid.objective * (1 + 1e-6)
    assert grid.objective <= relaxed.objective * 1.001
    # the relaxation comes first, within its share of the progress bar; the bar never goes back
    first_grid = next(i for i, (_, m) in enumerate(messages) if not m.startswith("relaxation, "))
    assert first_grid > 0 and messages[first_grid - 1][1].startswith("relaxation, rounding: best")
    assert all(f <= solver._RELAXATION_SHARE + 1e-12 for f, _ in messages[:first_grid])
    fractions = [f for f, _ in messages]
    assert fractions == sorted(fractions)
    assert {h["phase"] for h in grid.history} == {"global", "polish", "neighbourhood"}


def test_stopped_during_the_relaxation_the_nearest_grid_design_of_its_best_is_kept():
    from isolab.core import CancelToken

    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS["discrete-free"][0]))
    token = CancelToken()
    snaps = []

    def progress(fraction, message):  # Stop after a few generations of the relaxation
        if message.startswith("relaxation, generation 5"):
            token.cancel()

    settings_ = SolverSettings(seed=1, population=16, generations=200, stall_generations=200, time_limit_s=60)
    r = optimize(problem, settings_, progress=progress, cancel=token, on_best=snaps.append)
    assert token.cancelled and r.cancelled
    own = problem.encode(problem.system.isolators)
    assert problem.discrete_key(r.x) != problem.discrete_key(own)  # not the project's own design
    points = problem.location.points
    for d in r.design:  # on the grid, every point used once
        assert np.min(np.linalg.norm(points - np.array(d["position_mm"]) * 1e-3, axis=1)) < 1e-9
    assert len({tuple(d["position_mm"]) for d in r.design}) == problem.n_isolators
    assert snaps and snaps[-1].design == r.design
    assert snaps[-1].objective == pytest.approx(r.objective, rel=1e-9)
