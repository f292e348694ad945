"""Trade-off fronts (SPEC §10, issue 14 item 3): epsilon constraints against a brute-force grid front."""

import numpy as np
import pytest

from isolab.core.errors import ModelError
from isolab.io import EXAMPLES_DIR, load_project
from isolab.optim import OptimizationProblem, SolverSettings
from isolab.optim.objective import Evaluator
from isolab.optim.pareto import ParetoSettings, non_dominated, pareto_front


def test_non_dominated_points():
    f = [1.0, 2.0, 1.5, 3.0, np.inf, 1.0]
    q = [3.0, 1.0, 2.0, 0.5, 0.1, 4.0]
    assert non_dominated(f, q).tolist() == [True, True, True, True, False, False]


def test_a_two_variable_front_agrees_with_a_brute_force_grid():
    project = load_project(EXAMPLES_DIR / "thesis_case1_single_fixed.isoproj")
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["variables"]["axial_to_radial"] = [1.0, 2.0]
    data["optimization"]["pareto"] = {"second": "static_deflection_mm", "points": 6}
    project = project.with_model(type(project.model).model_validate(data))
    problem = OptimizationProblem.from_project(project)
    assert problem.size == 2
    front = pareto_front(problem, SolverSettings(seed=1, population=12, generations=60, stall_generations=12,
                                                 time_limit_s=60, polish_starts=2),
                         ParetoSettings.from_project(project))
    assert len(front.points) >= 5 and all(p.feasible for p in front.points)
    second = np.array([p.second for p in front.points])
    objective = np.array([p.objective for p in front.points])
    assert np.all(np.diff(second) > 0) and np.all(np.diff(objective) < 0)  # a trade-off
    assert second[-1] == pytest.approx(1.5, rel=1e-4)  # the objective end sits on the project's sag limit
    # brute force: a 81 x 41 grid of (stiffness, ratio), every design analysed
    k = np.linspace(problem.lower[0], problem.upper[0], 81)
    r = np.linspace(problem.lower[1], problem.upper[1], 41)
    X = np.array(np.meshgrid(k, r, indexing="ij")).reshape(2, -1).T
    ev = Evaluator(problem).evaluate(X, density=1.0)
    sag = np.asarray(ev.checks[ev.limit_names.index("static_deflection_mm")].display_value)
    grid_front = non_dominated(np.where(ev.feasible, ev.objective, np.inf), sag)
    assert grid_front.sum() > 10
    for q, f in zip(second, objective):
        reach = ev.feasible & (sag <= q * (1 + 1e-9))
        best = ev.objective[reach].min()
        assert f <= best * (1 + 2e-4)  # no grid design beats a front point at its own sag
        assert best <= f * (1 + 1e-2)  # and the grid comes close to it
    # the dense grid front through the same sag values: the optimised points lie on it
    gq, gf = sag[grid_front], ev.objective[grid_front]
    order = np.argsort(gq)
    inside = (second >= gq.min()) & (second <= gq.max())
    assert np.allclose(np.interp(second[inside], gq[order], gf[order]), objective[inside], rtol=1e-2)
    doc = front.to_dict()
    assert doc["second"] == "static_deflection_mm" and doc["second_unit"] == "mm" and len(doc["points"]) == len(second)


def test_a_front_needs_an_upper_bounded_quantity():
    with pytest.raises(ModelError, match=r"optimization\.pareto\.second"):
        ParetoSettings("stability_min_hz")
