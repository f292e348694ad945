"""Catalog part choice (SPEC §10, issue 14 item 1): an integer design variable picks the isolator type."""

import itertools

import numpy as np
import pytest

from isolab.core import analyze
from isolab.core.errors import ModelError
from isolab.io import EXAMPLES_DIR, load_project
from isolab.io.catalog import BUNDLED_CATALOG, Catalog, dumps_catalog, load_catalog
from isolab.optim import OptimizationProblem, objective_of, optimize
from isolab.optim.objective import Evaluator
from isolab.optim.solver import SolverSettings

PARTS = ["NE-05 neoprene (typical)", "SI-10 silicone (typical)", "NE-10 neoprene (typical)",
         "NR-10 natural rubber (typical)"]
CANDIDATES = [[-78.0, 0.0, 121.5], [120.0, 0.0, 121.5], [120.0, 0.0, -128.5], [-78.0, 0.0, -128.5],
              [20.0, -40.0, 121.5], [20.0, -40.0, -128.5]]


@pytest.fixture(scope="module")
def small_catalog(tmp_path_factory):
    bundled = load_catalog(BUNDLED_CATALOG)
    path = tmp_path_factory.mktemp("catalog") / "small.yaml"
    path.write_text(dumps_catalog(Catalog("small", tuple(bundled.get(n) for n in PARTS))), encoding="utf-8")
    return path


def _project(catalog, choose="single", location=True):
    project = load_project(EXAMPLES_DIR / "jet_equipment_bay_typical.isoproj")
    data = project.model.model_dump(mode="python", exclude_none=True)
    variables = {"part": {"types": [str(catalog)], "choose": choose}}
    if location:
        variables["location"] = {"kind": "candidates", "candidates_mm": CANDIDATES}
    data["optimization"]["variables"] = variables
    data["optimization"]["limits"] = {"random_acceleration_grms": 0.6, "static_deflection_mm": 2.5,
                                      "stability_min_hz": 8.0}
    return project.with_model(type(project.model).model_validate(data))


def test_a_mixed_design_scores_like_the_analysis_of_its_parts(small_catalog):
    problem = OptimizationProblem.from_project(_project(small_catalog, "individual", location=False))
    assert [v.name for v in problem.variables] == ["part[I1]", "part[I2]", "part[I3]", "part[I4]"]
    X = np.array([[0, 1, 2, 3], [3, 3, 1, 1], [2, 2, 2, 2]], dtype=float)
    ev = Evaluator(problem)
    batch = ev.evaluate(X, density=1.0)
    assert {"rating_axial_load", "rating_deflection"} <= set(batch.limit_names)
    for j, x in enumerate(X):
        alone = ev.evaluate(x[None, :], density=1.0)  # on its own grid, as analyze
        for c, d in zip(batch.checks, alone.checks):  # the batch's common grid differs by < 1e-4
            assert c.value[j] == pytest.approx(d.value[0], rel=1e-4, abs=1e-9), c.name
        system = problem.system_for(x)
        assert [iso.isolator_type.name for iso in system.isolators] == [PARTS[int(k)] for k in x]
        assert problem.part_names(x) == [PARTS[int(k)] for k in x]
        analysis = analyze(system, problem.harmonic, problem.random, problem.limits, problem.shock)
        assert alone.objective[0] == pytest.approx(objective_of(problem, analysis), rel=1e-9)
        by = {c.name: float(c.value) for c in analysis.checks}
        for c in alone.checks:
            assert c.value[0] == pytest.approx(by[c.name], rel=1e-9, abs=1e-12), c.name


def test_the_chosen_part_beats_every_other_part_at_its_own_best_placement(small_catalog):
    project = _project(small_catalog)
    problem = OptimizationProblem.from_project(project)
    assert problem.scenario.endswith("part choice (one part of 4)")
    result = optimize(problem, SolverSettings(seed=1, population=20, generations=60, stall_generations=15,
                                              time_limit_s=60, polish_starts=2))
    assert result.feasible, result.message
    assert any(s["name"] == "rating_deflection" for s in result.limits)  # rated
    parts = result.parts
    assert len(set(parts)) == 1 and parts[0] in PARTS
    # exhaustive: every part at every placement (the isolators of one part are alike: combinations)
    ev = Evaluator(problem)
    part_col = [v.name for v in problem.variables].index("part")
    rows = []
    for k in range(len(PARTS)):
        for combo in itertools.combinations(range(len(CANDIDATES)), 4):
            x = np.zeros(problem.size)
            x[part_col] = k
            x[[i for i in range(problem.size) if i != part_col]] = combo
            rows.append(x)
    full = ev.evaluate(np.array(rows), density=1.0)
    best_of = {}
    for k in range(len(PARTS)):
        sl = slice(k * 15, (k + 1) * 15)
        feasible = full.feasible[sl]
        best_of[PARTS[k]] = float(np.min(np.where(feasible, full.objective[sl], np.inf)))
    assert best_of["NE-05 neoprene (typical)"] == np.inf  # 3.9 mm sag: never meets 2.5 mm
    for name, value in best_of.items():  # (the batch's common grid: within 1e-4)
        assert result.objective <= value * (1 + 2e-4), name
    best = int(np.argmin(np.where(full.feasible, full.objective, np.inf)))
    assert PARTS[best // 15] == parts[0]
    alone = ev.evaluate(full.X[best][None, :], density=1.0)  # on its own grid, as analyze
    assert result.objective == pytest.approx(float(alone.objective[0]), rel=1e-6)
    # the saved design names the part and carries it into the project
    model = result.apply_to(project.model)
    assert [t.name for t in model.isolator_types] == [parts[0]]
    assert all(iso.type == parts[0] for iso in model.isolators)
    assert result.to_dict()["parts"] == {f"I{i + 1}": parts[0] for i in range(4)}
    again = project.with_model(model).analyze()
    assert objective_of(problem, again) == pytest.approx(result.objective, rel=1e-9)


def test_bad_part_settings_name_the_key(small_catalog, tmp_path):
    project = _project(small_catalog)
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["variables"]["part"]["types"] = ["no such part"]
    with pytest.raises(ModelError, match=r"optimization\.variables\.part\.types\[0\]: 'no such part' is neither"):
        OptimizationProblem.from_project(project.with_model(type(project.model).model_validate(data)))
    data["optimization"]["variables"]["part"]["types"] = [str(small_catalog)]
    data["optimization"]["variables"]["axial_stiffness_n_per_m"] = [1000.0, 2000.0]
    with pytest.raises(ModelError, match=r"optimization\.variables\.axial_stiffness_n_per_m: a part choice"):
        OptimizationProblem.from_project(project.with_model(type(project.model).model_validate(data)))


def test_a_catalog_entry_is_relative_to_the_project_file(small_catalog, tmp_path):
    from isolab.io.project import save_project

    data = _project(small_catalog, location=False).model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["variables"]["part"]["types"] = ["parts/small.yaml"]
    target = tmp_path / "project" / "p.isoproj"
    (tmp_path / "project").mkdir()
    save_project(type(_project(small_catalog).model).model_validate(data), target)
    with pytest.raises(ModelError, match=r"part\.types\[0\]: 'parts/small.yaml' is neither"):
        load_project(target).part_types()
    (target.parent / "parts").mkdir()
    (target.parent / "parts" / "small.yaml").write_text(small_catalog.read_text(encoding="utf-8"), encoding="utf-8")
    project = load_project(target)
    assert project.catalog_path("parts/small.yaml") == target.parent / "parts" / "small.yaml"
    assert project.catalog_path("bundled") == BUNDLED_CATALOG
    assert [rec.name for rec, _ in project.part_types()] == PARTS
