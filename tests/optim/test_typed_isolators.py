"""The optimizer with isolator types at several operating temperatures (issue 12)."""

import numpy as np
import pytest

from isolab.io import EXAMPLES_DIR, load_project
from isolab.optim import OptimizationProblem, objective_of, optimize
from isolab.optim.objective import Evaluator
from isolab.optim.solver import SolverSettings

RATED = EXAMPLES_DIR / "oh6a_neoprene_temperatures.isoproj"


def _problem(limits=None):
    project = load_project(RATED)
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["variables"] = {"isolator_type": "single", "axial_axis": "q",
                                         "axial_stiffness_n_per_m": [3000.0, 20000.0]}
    if limits is not None:
        data["optimization"]["limits"] = limits
    project = project.with_model(type(project.model).model_validate(data))
    return project, OptimizationProblem.from_project(project)


def test_a_design_scores_its_worst_temperature_like_the_analysis():
    project, problem = _problem()
    assert problem.temperatures_c == [-40.0, 23.0, 71.0]
    ev = Evaluator(problem)
    X = np.array([[4000.0], [10000.0], [18000.0]])
    batch = ev.evaluate(X, density=1.0)
    for j, x in enumerate(X):
        system = problem.system_for(x)
        assert system.isolators[0].isolator_type is not None  # the design keeps its part
        from isolab.core import analyze

        analysis = analyze(system, problem.harmonic, problem.random, problem.limits, problem.shock,
                           temperatures_c=problem.temperatures_c)
        assert batch.objective[j] == pytest.approx(objective_of(problem, analysis), rel=1e-9)
        by = {c.name: float(c.value) for c in analysis.checks}
        for c in batch.checks:
            assert c.value[j] == pytest.approx(by[c.name], rel=1e-9), c.name


def test_the_optimum_meets_every_limit_at_every_temperature():
    project, problem = _problem({"static_deflection_mm": 2.0, "stability_min_hz": 5.0})
    result = optimize(problem, SolverSettings(seed=1, population=12, generations=40, stall_generations=8,
                                              time_limit_s=60, polish_starts=1))
    assert result.feasible
    # the hot part sags most: the static limit is active at 71 °C
    static = next(s for s in result.limits if s["name"] == "static_deflection_mm")
    assert static["active"] and static["where"].endswith("at 71 °C")
    assert result.design[0]["type"] == "NE-10 neoprene (typical)" and "stiffness_n_per_m" in result.design[0]
    again = project.with_model(result.apply_to(project.model)).analyze()
    assert max(float(c.value) for c in again.checks if c.name == "static_deflection_mm") == pytest.approx(
        2e-3, rel=1e-3)
