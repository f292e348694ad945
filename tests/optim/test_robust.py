"""Robust optimization (SPEC §10, issue 14 item 2): statistics over common Monte Carlo samples, chance constraints."""

import numpy as np
import pytest

from isolab.core.montecarlo import MonteCarloSettings, sample_designs
from isolab.io import EXAMPLES_DIR, load_project
from isolab.optim import OptimizationProblem, optimize_project
from isolab.optim.objective import Evaluator
from isolab.optim.robust import RobustSettings, quantile_checks, statistic_of
from isolab.optim.solver import robust_summary

CASE1 = EXAMPLES_DIR / "thesis_case1_single_fixed.isoproj"


def _robust(project, limits=None, **robust):
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["robust"] = {"samples": 40, "statistic": "mean_plus_3sigma", "max_violation_probability": 0.05,
                                      "check_samples": 600, **robust}
    if limits is not None:
        data["optimization"]["limits"] = limits
    return project.with_model(type(project.model).model_validate(data))


def test_a_design_is_scored_over_the_monte_carlo_samples_of_the_project():
    project = _robust(load_project(CASE1))
    problem = OptimizationProblem.from_project(project)
    rs = problem.robust
    assert rs.samples == 40 and rs.montecarlo == project.montecarlo_settings()
    X = np.array([[12000.0], [15000.0]])
    ev = Evaluator(problem).evaluate(X, density=1.0)
    # the same deviates as the Monte Carlo run of each design (common random numbers)
    nominal = Evaluator(problem, robust=False)
    for s, x in enumerate(X):
        system = problem.system_for(x)
        settings = MonteCarloSettings(**{**rs.montecarlo.__dict__, "samples": rs.samples})
        arrays, points = sample_designs(system, settings)
        mine, mine_pts = rs.deviate(problem.decode(x[None, :]), problem.point_positions_m)
        assert np.allclose(mine.stiffness_n_per_m, arrays.stiffness_n_per_m, rtol=1e-14)
        assert np.allclose(mine.positions_m, arrays.positions_m, rtol=1e-14)
        assert np.allclose(mine_pts, points)
        sampled, margins = Evaluator(problem, samples=(0, rs.samples)).sampled(x[None, :])
        value = statistic_of(sampled[None, :], "mean_plus_3sigma")[0]
        assert ev.objective[s] == pytest.approx(value, rel=2e-4)  # the search's grid vs each sample's own
        p_static = np.mean(margins[:, ev.limit_names.index("static_deflection_mm")] < -1e-9)
        assert ev.violation_probability[s, ev.limit_names.index("static_deflection_mm")] == pytest.approx(p_static)
        assert nominal.evaluate(x[None, :]).objective[0] < ev.objective[s]


def test_quantile_margins_are_the_order_statistic_of_the_samples():
    project = _robust(load_project(CASE1))
    problem = OptimizationProblem.from_project(project)
    ev = Evaluator(problem, robust=False)
    base = ev.evaluate(np.linspace(11000, 16000, 12)[:, None], density=1.0)
    checks = quantile_checks(base.checks, 3, 4, 1)
    for c, q in zip(base.checks, checks):
        m = np.asarray(c.margin).reshape(3, 4)
        assert np.allclose(q.margin, np.sort(m, axis=1)[:, 1])


def test_the_robust_optimum_meets_the_chance_constraints_on_fresh_samples_where_the_nominal_does_not():
    """Case 1: the nominal optimum sits on the static-deflection limit, so about half of the
    parts' scatter violates it; the robust design keeps the violation probability below 5 %."""
    project = load_project(CASE1)
    nominal = optimize_project(project, time_limit_s=20)
    assert nominal.feasible and "static_deflection_mm" in nominal.active
    rp = _robust(project)
    robust = optimize_project(rp, time_limit_s=40)
    assert robust.feasible, robust.message
    rb = robust.robust
    assert rb["fresh_feasible"] and rb["check_samples"] == 600
    fresh = {lim["name"]: lim for lim in rb["limits"]}
    assert fresh["static_deflection_mm"]["fresh_probability"] <= 0.05
    # the nominal optimum checked on the same fresh samples
    problem = OptimizationProblem.from_project(rp)
    check = robust_summary(problem, nominal.x, nominal.objective, nominal.limits)
    p_nominal = {lim["name"]: lim["fresh_probability"] for lim in check["limits"]}
    assert p_nominal["static_deflection_mm"] > 0.3
    # the price: stiffer isolators, a higher statistic (the limit, not the objective, sets the design)
    assert robust.x[0] > nominal.x[0]
    assert rb["objective_fresh"] > check["objective_fresh"]
    # reported side by side
    doc = robust.to_dict()["robust"]
    assert doc["objective_nominal"] == pytest.approx(robust.objective)
    assert {"nominal", "quantile", "probability", "fresh_probability"} <= set(doc["limits"][0])


def test_without_a_binding_limit_the_robust_statistic_is_no_worse_than_the_nominal_optimum():
    project = load_project(CASE1)
    limits = {"random_acceleration_grms": 0.8, "stability_min_hz": 5.0}
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["limits"] = limits
    free = project.with_model(type(project.model).model_validate(data))
    nominal = optimize_project(free, time_limit_s=10)
    rp = _robust(project, limits, statistic="p99")
    robust = optimize_project(rp, time_limit_s=20)
    problem = OptimizationProblem.from_project(rp)
    check = robust_summary(problem, nominal.x, nominal.objective, nominal.limits)
    assert robust.robust["objective_fresh"] <= check["objective_fresh"] * (1 + 1e-6)
