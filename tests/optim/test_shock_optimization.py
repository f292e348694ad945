"""The optimizer with shock limits and a shock objective (issue 13): the sway space binds."""

import numpy as np
import pytest

from isolab.io import EXAMPLES_DIR, load_project
from isolab.optim import OptimizationProblem, optimize_project
from isolab.optim.objective import Evaluator

SHOCK = EXAMPLES_DIR / "oh6a_shock.isoproj"


def _without_clearance_limit(project):
    data = project.model.model_dump(mode="python", exclude_none=True)
    del data["optimization"]["limits"]["shock_clearance_mm"]
    return project.with_model(type(project.model).model_validate(data))


@pytest.mark.slow
def test_the_sway_space_limit_is_met_and_active_and_without_it_the_design_is_softer():
    project = load_project(SHOCK)
    limited = optimize_project(project, time_limit_s=60)
    assert limited.feasible
    assert limited.active == ["shock_clearance_mm"]
    clearance = next(s for s in limited.limits if s["name"] == "shock_clearance_mm")
    assert clearance["value"] == pytest.approx(25.0, rel=1e-4)
    free = optimize_project(_without_clearance_limit(project), time_limit_s=60)
    assert free.feasible and not free.active
    k_limited = limited.design[0]["stiffness_n_per_m"][1]
    k_free = free.design[0]["stiffness_n_per_m"][1]
    assert k_free < 0.8 * k_limited  # the vibration objective alone wants softer mounts
    assert free.objective < limited.objective
    # the analysis of the saved design agrees with the optimizer
    analysis = project.with_model(limited.apply_to(project.model)).analyze()
    worst = 1e3 * analysis.shock.corner_excursion_m.max()
    assert worst == pytest.approx(25.0, rel=1e-4) and worst <= 25.0 * (1 + 1e-9)


def test_a_batched_population_scores_shock_limits_like_single_designs():
    problem = OptimizationProblem.from_project(load_project(SHOCK))
    ev = Evaluator(problem)
    X = np.linspace(problem.lower, problem.upper, 5)
    batch = ev.evaluate(X)
    one = [ev.evaluate(x[None, :]) for x in X]
    i = batch.limit_names.index("shock_clearance_mm")
    np.testing.assert_allclose(batch.checks[i].value, [e.checks[i].value[0] for e in one], rtol=1e-12)
    # stiffer mounts need less sway space
    assert np.all(np.diff(batch.checks[i].value) < 0)


def test_a_shock_objective_is_the_worst_peak_acceleration():
    project = load_project(SHOCK)
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["objective"]["excitation"] = "shock"
    problem = OptimizationProblem.from_project(project.with_model(type(project.model).model_validate(data)))
    assert problem.objective_unit == "g"
    assert problem.unisolated_objective() == pytest.approx(3 * 40.0)  # the rigid body feels the largest pulse
    result = problem.system_for(problem.encode(project.system().isolators))
    from isolab.core import analyze

    analysis = analyze(result, None, None, None, problem.shock)
    expected = analysis.shock.acceleration_g.max(axis=0).sum(axis=-1).mean()  # weights CG 1, Lens 1
    assert problem.objective(None, None, analysis.shock) == pytest.approx(expected)
    data["optimization"]["objective"]["quantity"] = "displacement"
    with pytest.raises(ValueError, match="optimization.objective.quantity"):
        OptimizationProblem.from_project(project.with_model(type(project.model).model_validate(data)))
