"""Objective (Eq. 70/71), limits, penalties and constraints of a whole population."""

import numpy as np
import pytest

from isolab.core import analyze, evaluate_limits, psd_envelope_excess, random_grid
from isolab.io import load_project
from isolab.optim import Evaluator, OptimizationProblem, objective_of

from .conftest import HELICOPTER, SCENARIOS, variant


def _designs(problem, n, seed=0):
    rng = np.random.default_rng(seed)
    return problem.repair(problem.lower + rng.random((n, problem.size)) * (problem.upper - problem.lower))


def test_random_objective_is_eq70_of_the_analysis():
    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS["individual-free"][0]))
    ev = Evaluator(problem)
    X = _designs(problem, 6)
    for x in X:
        result = analyze(problem.system_for(x), problem.harmonic, problem.random)
        a = result.random.acceleration_grms  # (CG, Lens) x (x, y, z)
        expected = 0.5 * (a[0].sum() + a[1].sum())
        assert objective_of(problem, result) == pytest.approx(expected, rel=1e-12)
        # one design on its own density-1 grid is exactly what analyze computes
        assert ev.evaluate(x, density=1.0).objective[0] == pytest.approx(expected, rel=1e-10)
    # the search's coarser grid stays within 0.3 %
    assert ev.evaluate(X).objective == pytest.approx(
        [objective_of(problem, analyze(problem.system_for(x), None, problem.random)) for x in X], rel=3e-3)


def test_the_rms_of_analyze_is_converged_to_a_tenth_of_a_percent():
    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS["individual-free"][0]))
    ev = Evaluator(problem)
    for x in _designs(problem, 4, seed=3):
        fine = ev.evaluate(x, grid=ev.grid_for(x, density=8.0)).objective[0]
        assert ev.evaluate(x, density=1.0).objective[0] == pytest.approx(fine, rel=1e-3)


def test_harmonic_objective_sums_tones_and_limits_check_every_tone():
    problem = OptimizationProblem.from_project(load_project(HELICOPTER))
    ev = Evaluator(problem)
    X = _designs(problem, 5)
    e = ev.evaluate(X)
    for i, x in enumerate(X):
        h = analyze(problem.system_for(x), problem.harmonic, None).harmonic
        assert e.objective[i] == pytest.approx(0.5 * h.acceleration_g.sum(axis=(0, 2)).sum(), rel=1e-10)
        (acc,) = [c for c in e.checks if c.name == "harmonic_acceleration_g"]
        # the limit is on the worst single tone, not on the sum over tones
        assert acc.value[i] == pytest.approx(h.acceleration_g.max(), rel=1e-10)
        assert acc.value[i] < h.acceleration_sum_g.max()


def test_displacement_objective_is_eq71_in_mm():
    project = variant(variables=SCENARIOS["single-fixed"][0],
                      objective={"quantity": "displacement", "excitation": "random"})
    problem = OptimizationProblem.from_project(project)
    assert problem.objective_unit == "mm-rms"
    x = np.array([15000.0])
    result = analyze(problem.system_for(x), None, problem.random)
    d = result.random.displacement_rms_m * 1e3
    assert Evaluator(problem).evaluate(x, density=1.0).objective[0] == pytest.approx(0.5 * d.sum(), rel=1e-10)


def _limits_straddling(problem):
    """Limits set so that some random designs meet each and others do not."""
    return {
        "random_acceleration_grms": 0.4, "random_displacement_mm_rms": 0.35, "static_deflection_mm": 1.5,
        "static_rotation_deg": 0.13, "alignment_min_hz": 12.6, "stability_min_hz": 12.9,
        "psd_envelope_g2_per_hz": [[15, 0.08], [2000, 0.08]],
    }


def test_each_penalty_and_constraint_is_zero_exactly_when_its_limit_holds():
    project = variant(variables=SCENARIOS["individual-free"][0], limits=_limits_straddling(None))
    problem = OptimizationProblem.from_project(project)
    ev = Evaluator(problem)
    e = ev.evaluate(_designs(problem, 300, seed=7))
    assert set(e.limit_names) == set(_limits_straddling(None))
    for i, c in enumerate(e.checks):
        ok = c.ok
        assert 0 < ok.sum() < ok.size, c.name  # the population straddles the limit
        assert np.array_equal(e.penalties[:, i] == 0, ok), c.name
        assert np.array_equal(e.violation[:, i] == 0, ok), c.name
        worst_entry = c.entry_margins.min(axis=1)  # what SLSQP constrains (>= 0)
        assert np.array_equal(worst_entry >= -1e-9, ok), c.name
        assert np.all(e.penalties[~ok, i] >= ev.penalty_scale)  # a constant per violated limit ...
    assert np.array_equal(e.feasible, np.all([c.ok for c in e.checks], axis=0))
    assert e.score == pytest.approx(e.objective + e.penalties.sum(axis=1))


def test_penalties_are_zero_for_a_feasible_design_and_grow_with_the_violation():
    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS["single-fixed"][0]))
    ev = Evaluator(problem)
    e = ev.evaluate(np.array([[10000.0], [11000.0], [12000.0], [14000.0]]))
    assert e.feasible.tolist() == [False, False, False, True]
    assert e.score[3] == e.objective[3]
    static = e.limit_names.index("static_deflection_mm")
    p = e.penalties[:3, static]
    assert p[0] > p[1] > p[2] > ev.penalty_scale  # ... plus the relative violation
    # the penalty scale is the unisolated body's objective: 3 axes x 2.7443 g-rms
    assert ev.penalty_scale == pytest.approx(3 * problem.random.psd.grms())
    assert problem.random.psd.grms() == pytest.approx(2.7443, abs=1e-3)


def test_psd_envelope_penalty_is_the_gradual_eq73_excess():
    limits = {"psd_envelope_g2_per_hz": [[15, 0.0005], [2000, 0.0005]]}
    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS["single-fixed"][0], limits=limits))
    ev = Evaluator(problem)
    X = np.array([[11000.0], [14000.0], [17000.0], [20000.0]])
    e = ev.evaluate(X, density=1.0)
    assert not np.any(e.feasible)
    pen = e.penalties[:, 0]
    assert np.all(np.diff(pen) > 0)  # stiffer: more response above the envelope
    # compare with the core's Eq. 73 excess, integrated over frequency
    for i, x in enumerate(X):
        r = analyze(problem.system_for(x), None, problem.random).random
        area = psd_envelope_excess(problem.limits.psd_envelope, r, integrate=True)
        f = r.frequencies_hz
        excess = np.maximum(r.acceleration_psd_g2_per_hz - problem.limits.psd_envelope(f)[:, None, None], 0).sum((1, 2))
        assert area == pytest.approx(np.trapezoid(excess, f), rel=1e-12)
        env_area = problem.limits.psd_envelope.mean_square_g2()
        single = ev.evaluate(x, density=1.0).penalties[0, 0]  # on analyze's own grid
        assert single == pytest.approx(ev.penalty_scale * (1 + area / env_area), rel=1e-9)
        assert pen[i] == pytest.approx(single, rel=1e-3)


def test_a_layout_with_a_rigid_body_mode_scores_worst():
    # four candidate points on one line: the body turns freely about it
    cands = [[-100, 0, 0], [0, 0, 0], [100, 0, 0], [130, 0, 0], [-100, 30, 121.5]]
    variables = {"axial_stiffness_n_per_m": 11000, "location": {"kind": "candidates", "candidates_mm": cands}}
    problem = OptimizationProblem.from_project(variant(variables=variables))
    ev = Evaluator(problem)
    e = ev.evaluate(np.array([[0.0, 1, 2, 3], [0, 1, 2, 4]]))
    assert e.stable.tolist() == [False, True]
    assert np.isinf(e.objective[0]) and e.score[0] == ev.unstable_score > e.score[1]
    assert e.n_violated[0] == len(e.checks)


def test_wide_populations_of_lightly_damped_designs_are_split_onto_short_grids():
    # loss factor 0.005: each resonance needs a dense band, and a spread population
    # would make one common grid dense over the whole spread
    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS["individual-free"][0], loss_factor=0.005))
    X = _designs(problem, 64, seed=11)
    whole = Evaluator(problem, max_grid=10**9).evaluate(X)
    split = Evaluator(problem).evaluate(X)
    assert split.grid_size < 0.7 * whole.grid_size
    assert np.array_equal(split.X, whole.X)
    assert split.objective == pytest.approx(whole.objective, rel=2e-3)
    exact = [objective_of(problem, analyze(problem.system_for(x), None, problem.random)) for x in X[:8]]
    assert split.objective[:8] == pytest.approx(exact, rel=5e-3)


def test_batched_limits_match_the_single_design_analysis():
    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS["discrete-free"][0]))
    ev = Evaluator(problem)
    X = _designs(problem, 8, seed=5)
    e = ev.evaluate(X)
    for i, x in enumerate(X):
        r = analyze(problem.system_for(x), None, problem.random)
        grid = random_grid(problem.random, r.modal.frequencies_hz, 0.2, density=0.5)
        assert grid.size > 0
        checks = evaluate_limits(problem.limits, r.modal, r.static, None, r.random)
        for c, cb in zip(checks, e.checks):
            assert c.name == cb.name
            rel = 3e-3 if c.name.startswith("random") else 1e-9
            assert cb.value[i] == pytest.approx(float(c.value), rel=rel)
