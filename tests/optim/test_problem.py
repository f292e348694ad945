"""Design variables of every thesis Table 2.1 scenario: encoding, decoding, bad settings."""

import numpy as np
import pytest

from isolab.core import ModelError
from isolab.io import EXAMPLES_DIR, load_project
from isolab.optim import OptimizationProblem

from .conftest import CANDIDATES, FACES, HELICOPTER, SCENARIOS, variant


def _random_designs(problem, n, seed=0):
    rng = np.random.default_rng(seed)
    x = problem.lower + rng.random((n, problem.size)) * (problem.upper - problem.lower)
    return problem.repair(x)


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_every_scenario_round_trips_through_a_design(name):
    variables, n_vars = SCENARIOS[name]
    problem = OptimizationProblem.from_project(variant(variables=variables))
    assert problem.size == n_vars
    kind = name.split("-")[0]
    assert problem.scenario.startswith({"single": "parameters, single", "individual": "parameters, individual",
                                        "continuous": "continuous location", "discrete": "discrete location",
                                        "candidates": "candidate points"}[kind])
    for x in _random_designs(problem, 25, seed=len(name)):
        design = problem.isolator_dicts(x)
        x2 = problem.encode(design)
        for d1, d2 in zip(design, problem.isolator_dicts(x2)):
            assert d1["name"] == d2["name"]
            assert d2["position_mm"] == pytest.approx(d1["position_mm"], abs=1e-6)
            assert d2["stiffness_n_per_m"] == pytest.approx(d1["stiffness_n_per_m"], rel=1e-9)
            assert d2["orientation_deg"] == pytest.approx(d1["orientation_deg"], abs=1e-9)
        ii = problem.integrality
        assert np.array_equal(x2[ii], x[ii])
        assert x2[~ii] == pytest.approx(x[~ii], rel=1e-9, abs=1e-9)


def test_decoded_stiffness_is_axial_over_ratio_along_the_axial_axis():
    for axis, index in (("p", 0), ("q", 1), ("r", 2)):
        problem = OptimizationProblem.from_project(variant(variables={
            "isolator_type": "individual", "axial_axis": axis, "axial_stiffness_n_per_m": [10000, 20000],
            "axial_to_radial": [1.0, 1.2]}))
        x = np.array([12000, 1.2, 15000, 1.0, 18000, 1.1, 20000, 1.05])
        k = problem.decode(x[None, :]).stiffness_n_per_m[0]
        axial = x[0::2]
        radial = axial / x[1::2]
        assert k[:, index] == pytest.approx(axial)
        for other in {0, 1, 2} - {index}:
            assert k[:, other] == pytest.approx(radial)


def test_fixed_parameters_and_orientation_come_from_the_settings_or_the_project():
    problem = OptimizationProblem.from_project(variant(variables={
        "axial_stiffness_n_per_m": 11000, "axial_to_radial": 1.1,
        "location": {"kind": "continuous", "regions": FACES}}))
    arrays = problem.decode(np.full((1, problem.size), 0.5))
    assert arrays.stiffness_n_per_m[0] == pytest.approx(np.tile([10000, 11000, 10000], (4, 1)))
    assert np.all(arrays.orientation_rad == 0)
    assert np.all(np.isin(np.round(arrays.positions_m[0, :, 2], 6), [0.1215, -0.1285]))
    # orientation only: stiffness and positions stay the project's
    problem = OptimizationProblem.from_project(variant(variables={"orientation_deg": [-30, 30]}))
    assert problem.size == 12
    arrays = problem.decode(np.full((1, 12), 30.0))
    base = problem.system.arrays()
    assert np.array_equal(arrays.stiffness_n_per_m[0], base.stiffness_n_per_m)
    assert np.array_equal(arrays.positions_m[0], base.positions_m)
    assert np.degrees(arrays.orientation_rad[0]) == pytest.approx(np.full((4, 3), 30.0))


def test_grids_have_the_thesis_point_counts():
    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS["discrete-fixed"][0]))
    assert problem.location.n_points == 432  # §5.3.2: 216 per face
    heli = OptimizationProblem.from_project(load_project(HELICOPTER))
    assert heli.location.n_points == 9512  # §5.4: 4756 per face
    pts = heli.location.points
    assert pts[:, 0].min() == pytest.approx(-0.1) and pts[:, 0].max() == pytest.approx(0.13)
    assert len(np.unique(np.round(pts[:, 0], 9))) == 116 and len(np.unique(np.round(pts[:, 1], 9))) == 41


def test_a_grid_whose_step_does_not_divide_the_region_keeps_both_ends():
    problem = OptimizationProblem.from_project(variant(variables={
        "axial_stiffness_n_per_m": 11000,
        "location": {"kind": "discrete", "grid_mm": 30,
                     "regions": [{"x_mm": [-100, 130], "y_mm": [-50, 30], "z_mm": [121.5, 121.5]},
                                 {"x_mm": [-100, 0], "y_mm": [-50, 30], "z_mm": [-128.5, -128.5]}]}}))
    loc = problem.location
    x0 = np.unique(np.round(loc.points[loc.points[:, 2] > 0][:, 0] * 1e3, 6))
    assert x0[0] == -100 and x0[-1] == 130 and np.allclose(np.diff(x0)[:-1], 30)
    # the smaller face has fewer points along x; the shared index is scaled onto it
    for x in _random_designs(problem, 40):
        for d in problem.isolator_dicts(x):
            p = np.array(d["position_mm"]) * 1e-3
            assert np.min(np.linalg.norm(loc.points - p, axis=1)) < 1e-12


@pytest.mark.parametrize("name", ["candidates-fixed", "discrete-fixed"])
def test_a_location_is_used_at_most_once(name):
    problem = OptimizationProblem.from_project(variant(variables=SCENARIOS[name][0]))
    x = np.zeros((50, problem.size))
    x[:] = problem.lower  # every isolator asks for the same point
    x[1:] = _random_designs(problem, 49)
    lay = problem.layout
    x[10:, lay.loc_cols[1]] = x[10:, lay.loc_cols[0]]  # and isolator 2 asks for isolator 1's point
    if lay.region_cols[1] >= 0:
        x[10:, lay.region_cols[1]] = x[10:, lay.region_cols[0]]
    positions = problem.decode(x).positions_m
    for p in positions:
        assert len(np.unique(np.round(p, 9), axis=0)) == 4
    if name == "candidates-fixed":
        cands = np.array(CANDIDATES) * 1e-3
        assert all(np.min(np.linalg.norm(cands - q, axis=1)) < 1e-12 for q in positions.reshape(-1, 3))


def test_the_example_projects_define_the_thesis_cases():
    sizes = {1: 1, 2: 13, 3: 8, 4: 20, 5: 12, 6: 20, 7: 12, 8: 20}
    for n, size in sizes.items():
        (path,) = EXAMPLES_DIR.glob(f"thesis_case{n}_*.isoproj")
        problem = OptimizationProblem.from_project(load_project(path))
        assert problem.size == size, path.name
        assert problem.objective_unit == "g-rms"
        assert list(problem.point_names) == ["CG", "Lens"]
    heli = OptimizationProblem.from_project(load_project(HELICOPTER))
    assert heli.size == 16 and heli.objective_unit == "g" and heli.scenario == "discrete location, free parameters"


BAD = [
    ({"variables": {"axial_to_radial": [1.0, 1.2]}}, r"optimization\.variables\.axial_to_radial: .*needs"),
    ({"variables": {"axial_stiffness_n_per_m": 12000}}, r"optimization\.variables: nothing to optimise"),
    ({"variables": {"axial_stiffness_n_per_m": 11000, "location": {"kind": "candidates",
                                                                   "candidates_mm": CANDIDATES[:3]}}},
     r"location\.candidates_mm: 3 candidate points for 4 isolators"),
    ({"variables": {"axial_stiffness_n_per_m": 11000, "location": {"kind": "candidates",
                                                                   "candidates_mm": CANDIDATES[:4] + CANDIDATES[:1]}}},
     r"location\.candidates_mm\[4\]: the same point is listed twice"),
    ({"variables": {"axial_stiffness_n_per_m": 11000, "location": {"kind": "candidates", "regions": FACES,
                                                                   "candidates_mm": CANDIDATES}}},
     r"location\.regions: not used with kind candidates"),
    ({"variables": {"axial_stiffness_n_per_m": 11000, "location": {"kind": "continuous", "regions": FACES,
                                                                   "grid_mm": 10}}},
     r"location\.grid_mm: only used with kind discrete"),
    ({"variables": {"axial_stiffness_n_per_m": 11000, "location": {"kind": "discrete", "regions": FACES,
                                                                   "grid_mm": 10, "candidates_mm": CANDIDATES}}},
     r"location\.candidates_mm: only used with kind candidates"),
    ({"variables": {"axial_stiffness_n_per_m": 11000, "location": {
        "kind": "discrete", "grid_mm": 10, "regions": [{"x_mm": [0, 0], "y_mm": [0, 0], "z_mm": [121.5, 121.5]}]}}},
     r"location\.grid_mm: the grid has 1 points for 4 isolators"),
    ({"variables": {"orientation_deg": [-200, 45]}}, r"optimization\.variables\.orientation_deg: expected bounds"),
    ({"objective": {"excitation": "harmonic"}}, r"optimization\.objective\.excitation: 'harmonic' needs"),
    ({"objective": {"weights": {"CG": 1, "Camera": 2}}}, r"optimization\.objective\.weights\.Camera: no such point"),
    ({"objective": {"weights": {"CG": 0, "Lens": 0}}}, r"optimization\.objective\.weights: at least one"),
    ({"limits": {"harmonic_acceleration_g": 0.8}}, r"optimization\.limits\.harmonic_acceleration_g: .*excitation"),
]


@pytest.mark.parametrize("change, message", BAD, ids=[m for _, m in BAD])
def test_invalid_settings_are_named_before_anything_runs(change, message):
    variables = change.get("variables", SCENARIOS["single-fixed"][0])
    project = variant(variables=variables, objective=change.get("objective"), limits=change.get("limits"))
    with pytest.raises(ModelError, match=message):
        OptimizationProblem.from_project(project)


def test_a_project_without_an_optimization_section_is_refused():
    project = variant(drop=["optimization"])
    with pytest.raises(ModelError, match=r"^optimization: the project has no optimization section"):
        OptimizationProblem.from_project(project)
