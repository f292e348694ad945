"""The hybrid solver on the thesis' cases: known optima, determinism, cancel, infeasibility."""

import numpy as np
import pytest

from isolab.core import CancelToken, analyze
from isolab.io import load_project
from isolab.optim import (Evaluator, OptimizationProblem, OptimizationResult, SolverSettings, objective_of, optimize,
                          optimize_project)

from .conftest import CANDIDATES, HELICOPTER, SCENARIOS, variant

QUICK = dict(population=12, generations=25, stall_generations=10, polish_starts=2, time_limit_s=60)


def test_case1_optimum_is_where_the_static_limit_binds(case1):
    # deflection scales as 1/k: the limit binds at k = 10 kN/m x d(10 kN/m) / 1.5 mm
    sag = analyze(case1.system(), None, None).static.isolator_deflection_m
    k_star = 10000.0 * np.abs(sag).max() / 1.5e-3
    assert k_star == pytest.approx(12976.6, abs=0.1)
    r = optimize_project(case1, **QUICK)
    assert isinstance(r, OptimizationResult) and r.success and r.feasible and r.status == 0
    assert r.x[0] == pytest.approx(k_star, rel=1e-3)
    assert r.design[0]["stiffness_n_per_m"] == pytest.approx([r.x[0]] * 3)
    assert r.active == ["static_deflection_mm"]
    (static,) = [s for s in r.limits if s["name"] == "static_deflection_mm"]
    assert static["value"] == pytest.approx(1.5, rel=1e-6) and static["where"] == "I1, y"
    assert not r.violations
    # stiffer than the optimum is worse: the objective grows with k on [10, 20] kN/m
    problem = r.problem
    worse = objective_of(problem, analyze(problem.system_for([k_star * 1.05]), None, problem.random))
    assert worse > r.objective
    # the reported objective is the analysis of the returned design
    again = case1.with_model(r.apply_to(case1.model))
    assert objective_of(problem, analyze(again.system(), None, again.random())) == pytest.approx(r.objective, rel=1e-12)
    assert r.evaluations > 0 and r.nit >= 1 and r.elapsed_s > 0
    assert [h["phase"] for h in r.history][0] == "global"


def test_same_seed_same_result():
    # every phase: global search with integers, polish, neighbourhood (harmonic: quick)
    variables = dict(SCENARIOS["discrete-free"][0], axial_to_radial=1.0)
    project = variant(base=HELICOPTER, variables=variables, settings=QUICK)
    a = optimize_project(project, seed=3)
    b = optimize_project(project, seed=3)
    assert np.array_equal(a.x, b.x) and a.objective == b.objective and a.design == b.design
    assert [h["best_score"] for h in a.history] == [h["best_score"] for h in b.history]
    assert a.evaluations == b.evaluations
    assert {h["phase"] for h in a.history} == {"global", "polish", "neighbourhood"}
    c = optimize_project(project, seed=4)
    assert [h["best_score"] for h in c.history] != [h["best_score"] for h in a.history]


def test_cancel_returns_the_best_design_so_far():
    project = variant(variables=SCENARIOS["individual-free"][0])
    problem = OptimizationProblem.from_project(project)
    token = CancelToken()
    seen = []

    def progress(fraction, message):
        seen.append((fraction, message))
        if message.startswith("generation 1:"):
            token.cancel()  # as a Stop button would, from the progress report

    settings = SolverSettings(population=20, generations=500, stall_generations=500, time_limit_s=60)
    r = optimize(problem, settings, progress=progress, cancel=token)
    assert r.cancelled and r.status == 2 and not r.success
    assert r.nit == 1 and r.message.startswith("cancelled")
    assert all(0 <= f <= 1 for f, _ in seen) and "limit(s) violated" in seen[0][1]
    best = [h for h in r.history if h["phase"] == "global"][-1]
    assert r.x == pytest.approx(r.problem.repair(r.x))
    # the design returned is the best one scored so far (analyze's grid vs the search's: 0.3 %)
    assert r.objective == pytest.approx(best["best_objective"], rel=3e-3)
    assert r.feasible == (best["violated"] == 0)

    token = CancelToken()
    token.cancel()
    r = optimize(problem, settings, cancel=token)  # cancelled before the first generation
    assert r.cancelled and r.nit == 0
    assert r.design == problem.isolator_dicts(problem.encode(project.system().isolators))


def test_an_impossible_problem_says_so_and_names_the_limits():
    limits = {"static_deflection_mm": 0.5, "stability_min_hz": 10.0, "random_acceleration_grms": 0.8}
    project = variant(variables=SCENARIOS["single-fixed"][0], limits=limits, settings=QUICK)
    r = optimize_project(project)
    assert not r.feasible and not r.success and r.status == 1
    assert [v["name"] for v in r.violations] == ["static_deflection_mm"]
    assert r.never_met == ["static_deflection_mm"]
    assert "no feasible design found" in r.message and "static_deflection_mm" in r.message
    # the least violating design: the stiffest isolators
    assert r.x[0] == pytest.approx(20000.0)


def test_richer_cases_start_from_poorer_optima_and_never_end_worse():
    case1 = optimize_project(variant(variables=SCENARIOS["single-fixed"][0], settings=QUICK))
    tiny = dict(QUICK, population=6, generations=3)
    case3 = optimize_project(variant(variables=SCENARIOS["individual-fixed"][0], settings=tiny), initial=[case1])
    assert case3.objective <= case1.objective
    case5 = optimize_project(variant(variables=SCENARIOS["discrete-fixed"][0], settings=QUICK))
    case6 = optimize_project(variant(variables=SCENARIOS["discrete-free"][0], settings=tiny), initial=[case5])
    assert case6.feasible and case6.objective <= case5.objective


def test_time_limit_is_kept():
    project = variant(variables=SCENARIOS["individual-free"][0],
                      settings=dict(population=40, generations=100000, stall_generations=100000, time_limit_s=2.0))
    r = optimize_project(project)
    assert r.timed_out and r.elapsed_s < 2.0 + 1.0
    assert r.feasible


def test_apply_to_writes_the_design_into_a_project(tmp_path):
    from isolab.io import save_project

    project = variant(variables=SCENARIOS["continuous-fixed"][0], settings=QUICK)
    r = optimize_project(project)
    model = r.apply_to(project.model)
    assert [i.name for i in model.isolators] == ["I1", "I2", "I3", "I4"]
    assert model.body == project.model.body and model.optimization == project.model.optimization
    path = save_project(model, tmp_path / "opt.isoproj")
    again = load_project(path)
    result = analyze(again.system(), again.harmonic(), again.random())
    assert objective_of(r.problem, result) == pytest.approx(r.objective, rel=1e-9)
    assert [m.position_mm for m in r.isolator_models()] == [i.position_mm for i in again.model.isolators]


def test_section_5_4_helicopter_beats_the_thesis_within_two_minutes():
    """§5.4: parameter + discrete location (9512 grid points), harmonic; thesis best 2.78 g."""
    project = load_project(HELICOPTER)
    r = optimize_project(project)  # the example's own settings (time limit 110 s)
    assert r.feasible and r.objective <= 2.78
    assert r.elapsed_s < 120
    # the objective is what `isolab analyze` computes for the saved design
    again = project.with_model(r.apply_to(project.model))
    result = analyze(again.system(), again.harmonic(), again.random())
    assert objective_of(r.problem, result) == pytest.approx(r.objective, rel=1e-12)
    h = result.harmonic
    assert h.acceleration_g.max() <= 0.8 and h.displacement_m.max() <= 2e-3
    assert np.abs(result.static.isolator_deflection_m).max() <= 1.5e-3 * (1 + 1e-9)
    assert result.modal.frequencies_hz[0] >= 10.0
    pts = r.problem.location.points
    for d in r.design:  # every isolator on a grid point, none shared
        assert np.min(np.linalg.norm(pts - np.array(d["position_mm"]) * 1e-3, axis=1)) < 1e-9
    assert len({tuple(d["position_mm"]) for d in r.design}) == 4


def test_candidate_points_are_each_used_once():
    project = variant(variables=SCENARIOS["candidates-free"][0], settings=QUICK)
    r = optimize_project(project)
    assert r.feasible
    chosen = [tuple(d["position_mm"]) for d in r.design]
    assert len(set(chosen)) == 4
    assert set(chosen) <= {tuple(c) for c in CANDIDATES}


def test_a_psd_envelope_limit_binds_against_the_objective():
    # a 5 Hz tone (below every resonance) favours stiff isolators; the response PSD
    # under the C-130B profile grows with stiffness, so the envelope caps it
    envelope = [[15, 0.09], [60, 0.09], [70, 0.027], [2000, 0.027]]
    project = variant(variables=SCENARIOS["single-fixed"][0], settings=QUICK,
                      excitation={"harmonic": {"axes": ["x", "y", "z"], "tones": [{"frequency_hz": 5.0,
                                                                                   "acceleration_g": 0.5}]}},
                      objective={"quantity": "acceleration", "excitation": "harmonic"},
                      limits={"static_deflection_mm": 1.5, "psd_envelope_g2_per_hz": envelope})
    r = optimize_project(project)
    assert r.feasible and r.active == ["psd_envelope_g2_per_hz"]
    (env,) = [s for s in r.limits if s["name"] == "psd_envelope_g2_per_hz"]
    assert 1 - 1e-3 <= env["value"] <= 1.0
    # just stiffer violates the envelope; the optimum is the stiffest design under it
    ev = Evaluator(r.problem).evaluate(np.array([[r.x[0] * 1.002]]), density=1.0)
    assert not ev.feasible[0]
    assert 13000 < r.x[0] < 20000


def test_threads_score_like_one_worker():
    problem = OptimizationProblem.from_project(load_project(HELICOPTER))
    rng = np.random.default_rng(2)
    X = problem.repair(problem.lower + rng.random((40, problem.size)) * (problem.upper - problem.lower))
    one, two = Evaluator(problem), Evaluator(problem, workers=2)
    try:
        a, b = one.evaluate(X), two.evaluate(X)
    finally:
        two.close()
    assert np.array_equal(a.score, b.score) and np.array_equal(a.X, b.X)


def test_further_rounds_spend_the_time_left_on_discrete_locations_and_never_end_worse():
    project = variant(variables=SCENARIOS["candidates-free"][0])
    problem = OptimizationProblem.from_project(project)
    base = dict(seed=3, population=8, generations=6, stall_generations=3, time_limit_s=60, polish_starts=1)
    one = optimize(problem, SolverSettings(**base))
    messages = []
    more = optimize(problem, SolverSettings(**base, rounds=2), progress=lambda f, m: messages.append((f, m)))
    phases = [h["phase"] for h in more.history]
    starts = [i for i in range(1, len(phases)) if phases[i] == "global" and phases[i - 1] != "global"]
    assert len(starts) == 2  # two further global runs, each followed by its own local phase
    assert more.feasible and more.objective <= one.objective * (1 + 1e-9)
    assert [h["phase"] for h in one.history].count("global") == len(
        [h for h in more.history[: starts[0]] if h["phase"] == "global"])  # the first round is the same run
    # the progress bar never goes back: the first pass fills it up to _ROUNDS_PROGRESS, the rounds the rest
    from isolab.optim import solver

    fractions = [f for f, _ in messages]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    rounds = [(f, m) for f, m in messages[:-1] if m.startswith("round ")]
    assert {m.split(",")[0] for _, m in rounds} == {"round 1", "round 2"}
    assert all(f >= solver._ROUNDS_PROGRESS for f, _ in rounds)
    assert all(f <= solver._ROUNDS_PROGRESS for f, m in messages[:-1] if not m.startswith("round "))


def test_neighbours_relocate_each_isolator_to_every_free_grid_point():
    from isolab.optim.solver import _neighbours, _occupied

    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS["discrete-fixed"][0]))
    x = problem.encode(problem.system.isolators)
    used = set(_occupied(problem, x).tolist())
    cand = _neighbours(problem, x)
    moved = [np.flatnonzero(_occupied(problem, y) != _occupied(problem, x)) for y in cand]
    for i in range(problem.n_isolators):
        reached = {int(_occupied(problem, y)[i]) for y, m in zip(cand, moved) if m.tolist() == [i]}
        # every free point, by a relocation (or already by a small step)
        assert reached == set(range(problem.location.n_points)) - used
    assert len({problem.discrete_key(y) for y in cand}) == len(cand)  # no design twice


def test_descents_from_several_polished_designs_never_end_worse_than_from_the_best():
    from isolab.optim import solver

    project = variant(variables=SCENARIOS["discrete-fixed"][0])
    problem = OptimizationProblem.from_project(project)
    settings = SolverSettings(seed=2, population=6, generations=4, stall_generations=2, time_limit_s=60,
                              polish_starts=2)
    several = optimize(problem, settings)
    default = solver._DESCENTS
    solver._DESCENTS = 1
    try:
        one = optimize(problem, settings)
    finally:
        solver._DESCENTS = default
    assert several.feasible and several.objective <= one.objective * (1 + 1e-12)
