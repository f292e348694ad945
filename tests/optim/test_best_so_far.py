"""``optimize(..., on_best=)``: live snapshots of the design the optimizer would return now.

Relation to the result, exactly: the last snapshot's design *is* the result's design
(``snapshot.design == result.design``), also when stopped; its objective is the
optimizer's own score of it, which in the polish / neighbourhood phases is computed as
:func:`isolab.core.analyze` does (so equal to the result's objective to ~1e-12), and in
the global phase on the search's coarser random-response grid.

Order: within the global phase the score (objective + penalties) strictly decreases;
within the local phases the solver's ranking improves (feasible beats infeasible, then
the objective). Entering the polish, the best design is re-scored on its own finer grid,
which can move its objective by the search grid's error (random excitation only).
"""

import dataclasses

import numpy as np
import pytest

from isolab.core import CancelToken, analyze
from isolab.io import load_project
from isolab.optim import (BestSoFar, OptimizationProblem, SolverSettings, apply_design, objective_of, optimize,
                          optimize_project)
from isolab.optim import solver as solver_module

from .conftest import CASE1, HELICOPTER, SCENARIOS, variant

QUICK = dict(population=12, generations=25, stall_generations=10, polish_starts=2, time_limit_s=60)
ORDER = {"global": 0, "polish": 1, "neighbourhood": 2}


def heli_discrete():
    """Harmonic, parameters + discrete locations: every phase, no frequency grid (and no relaxation,
    whose roundings would be the optimum from the first generation on: nothing left to report)."""
    variables = dict(SCENARIOS["discrete-free"][0], axial_to_radial=1.0)
    return variant(base=HELICOPTER, variables=variables, settings=dict(QUICK, relaxation=False))


def run(project, interval, monkeypatch, **kw):
    monkeypatch.setattr(solver_module, "_REPORT_INTERVAL_S", interval)
    snaps = []
    r = optimize_project(project, on_best=snaps.append, **kw)
    return r, snaps


@pytest.fixture(scope="module")
def unthrottled():
    """``heli_discrete()`` and its run with every change of the best reported (no throttling), run once for
    the tests that only read it."""
    project = heli_discrete()
    with pytest.MonkeyPatch.context() as monkeypatch:
        r, snaps = run(project, 0.0, monkeypatch)
    return project, r, snaps


def key(s):
    return (s.phase, s.score, s.objective, s.evaluations, repr(s.design))


def assert_improving(snaps, grid_tolerance=0.0):
    for a, b in zip(snaps, snaps[1:]):
        assert ORDER[b.phase] >= ORDER[a.phase]
        assert b.evaluations >= a.evaluations and b.elapsed_s >= a.elapsed_s
        if a.phase == b.phase == "global":
            assert b.score < a.score
        elif a.phase == "global":  # re-scored on the design's own grid
            assert b.feasible or not a.feasible
            if a.feasible:
                assert b.objective <= a.objective * (1 + grid_tolerance)
        else:
            assert b.feasible or not a.feasible
            if a.feasible and b.feasible:
                assert b.objective < a.objective
            elif not a.feasible and not b.feasible:
                assert b.score < a.score


def test_every_improvement_is_reported_and_the_last_is_the_result(unthrottled):
    project, r, snaps = unthrottled  # no throttling: every change of the best
    assert r.feasible and len(snaps) >= 4
    assert all(isinstance(s, BestSoFar) for s in snaps)
    assert [s.phase for s in snaps][0] == "global" and {s.phase for s in snaps} == set(ORDER)
    assert_improving(snaps)
    # harmonic: no grid, so the feasible objectives never increase, across the phases too
    feasible = [s.objective for s in snaps if s.feasible]
    assert feasible and all(b <= a for a, b in zip(feasible, feasible[1:]))
    # the first population holds infeasible designs that score better than feasible ones
    assert not snaps[0].feasible and snaps[0].n_violated >= 1
    assert snaps[0].score > snaps[0].objective + r.problem.unisolated_objective() * 0.99
    last = snaps[-1]
    assert last.design == r.design
    assert last.objective == pytest.approx(r.objective, rel=1e-12)
    assert last.feasible == r.feasible and last.n_violated == len(r.violations) == 0
    assert last.objective_unit == r.objective_unit == "g"
    assert last.evaluations <= r.evaluations and last.elapsed_s <= r.elapsed_s
    # every snapshot's numbers are those of its own design (what `isolab analyze` says)
    for s in snaps[:: max(1, len(snaps) // 4)] + [last]:
        again = project.with_model(apply_design(project.model, s))
        res = analyze(again.system(), again.harmonic(), again.random())
        assert objective_of(r.problem, res) == pytest.approx(s.objective, rel=1e-9)
    with pytest.raises(dataclasses.FrozenInstanceError):
        last.objective = 0.0


def test_random_excitation_snapshots_and_the_polish_grid(monkeypatch):
    project = load_project(CASE1)  # random: the global phase scores on a coarser grid
    r, snaps = run(project, 0.0, monkeypatch, **QUICK)
    assert r.feasible and {s.phase for s in snaps} == {"global", "polish"}
    assert_improving(snaps, grid_tolerance=3e-3)
    assert snaps[-1].design == r.design and snaps[-1].phase == "polish"
    assert snaps[-1].objective == pytest.approx(r.objective, rel=1e-10)
    k = [s.design[0]["stiffness_n_per_m"][0] for s in snaps]
    assert k[-1] == pytest.approx(r.x[0])  # the 1-variable stiffness, as the result's


def test_throttled_to_ten_a_second_but_every_phase_end_is_reported(unthrottled, monkeypatch):
    project, r_all, every = unthrottled
    # a huge interval: only the first snapshot and those forced at the end of a phase
    r_few, few = run(project, 1e9, monkeypatch)
    assert r_few.design == r_all.design  # the same seeded run
    assert 2 <= len(few) <= 1 + 3 < len(every)  # ends: global search, polish, neighbourhood
    assert few[-1].design == r_few.design
    keys = [key(s) for s in every]
    assert key(few[0]) == keys[0]
    positions = [keys.index(key(s)) for s in few]  # each one of the unthrottled snapshots, in order
    assert positions == sorted(positions)
    last_global = [s for s in every if s.phase == "global"][-1]
    assert key(last_global) in [key(s) for s in few]
    # the default: at most about ten a second besides the phase ends
    r, snaps = run(project, solver_module._REPORT_INTERVAL_S, monkeypatch)
    assert snaps[-1].design == r.design
    assert len(snaps) <= 1 + 3 + 10 * r.elapsed_s + 1


def test_stop_from_the_callback_returns_the_last_snapshot():
    project = variant(variables=SCENARIOS["individual-free"][0])
    problem = OptimizationProblem.from_project(project)
    token = CancelToken()
    snaps = []

    def on_best(snapshot):  # as a GUI's Stop button would, on seeing a design
        snaps.append(snapshot)
        token.cancel()

    settings = SolverSettings(population=20, generations=500, stall_generations=500, time_limit_s=60)
    r = optimize(problem, settings, cancel=token, on_best=on_best)
    assert r.cancelled and r.nit <= 1 and snaps
    assert snaps[-1].design == r.design
    assert snaps[-1].objective == pytest.approx(r.objective, rel=3e-3)  # search grid vs analyze's

    token, snaps = CancelToken(), []
    token.cancel()
    r = optimize(problem, settings, cancel=token, on_best=snaps.append)
    assert r.cancelled and snaps == []  # nothing evaluated, nothing to report


def test_reporting_does_not_change_the_search(unthrottled):
    project, r_with, _ = unthrottled
    r_without = optimize_project(project)
    assert np.array_equal(r_with.x, r_without.x) and r_with.design == r_without.design
    assert [h["best_score"] for h in r_with.history] == [h["best_score"] for h in r_without.history]
    assert r_with.evaluations == r_without.evaluations
