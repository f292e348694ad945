"""Project variants for the optimizer tests: the thesis' Table 2.1 scenarios on the §5.3 unit."""

import copy

import pytest

from isolab.io import EXAMPLES_DIR, load_project, parse_project

CASE1 = EXAMPLES_DIR / "thesis_case1_single_fixed.isoproj"
HELICOPTER = EXAMPLES_DIR / "oh6a_optimization.isoproj"

FACES = [
    {"x_mm": [-100.0, 130.0], "y_mm": [-50.0, 30.0], "z_mm": [121.5, 121.5]},
    {"x_mm": [-100.0, 130.0], "y_mm": [-50.0, 30.0], "z_mm": [-128.5, -128.5]},
]
CANDIDATES = [[-100.0, 30.0, 121.5], [130.0, 30.0, 121.5], [-100.0, -50.0, -128.5], [130.0, -50.0, -128.5],
              [0.0, 0.0, 121.5], [0.0, 0.0, -128.5]]

#: variables of every row of thesis Table 2.1 (and the number of design variables they make)
SCENARIOS = {
    "single-fixed": ({"isolator_type": "single", "axial_stiffness_n_per_m": [10000, 20000]}, 1),
    "single-free": ({"isolator_type": "single", "axial_stiffness_n_per_m": [10000, 20000], "axial_to_radial": 1.2,
                     "orientation_deg": [-45, 45]}, 13),
    "individual-fixed": ({"isolator_type": "individual", "axial_stiffness_n_per_m": [10000, 20000],
                          "axial_to_radial": [1.0, 1.2]}, 8),
    "individual-free": ({"isolator_type": "individual", "axial_stiffness_n_per_m": [10000, 20000],
                         "axial_to_radial": [1.0, 1.2], "orientation_deg": [-45, 45]}, 20),
    "continuous-fixed": ({"axial_stiffness_n_per_m": 11000, "location": {"kind": "continuous", "regions": FACES}}, 12),
    "continuous-free": ({"isolator_type": "individual", "axial_stiffness_n_per_m": [10000, 20000],
                         "axial_to_radial": [1.0, 1.2], "location": {"kind": "continuous", "regions": FACES}}, 20),
    "discrete-fixed": ({"axial_stiffness_n_per_m": 11000,
                        "location": {"kind": "discrete", "regions": FACES, "grid_mm": 10}}, 12),
    "discrete-free": ({"isolator_type": "individual", "axial_stiffness_n_per_m": [10000, 20000],
                       "axial_to_radial": [1.0, 1.2],
                       "location": {"kind": "discrete", "regions": FACES, "grid_mm": 10}}, 20),
    "candidates-fixed": ({"axial_stiffness_n_per_m": 11000,
                          "location": {"kind": "candidates", "candidates_mm": CANDIDATES}}, 4),
    "candidates-free": ({"isolator_type": "individual", "axial_stiffness_n_per_m": [10000, 20000],
                         "axial_to_radial": [1.0, 1.2],
                         "location": {"kind": "candidates", "candidates_mm": CANDIDATES}}, 12),
}


def variant(base=CASE1, variables=None, limits=None, settings=None, objective=None, drop=None, loss_factor=None,
            excitation=None):
    """A copy of an example project with parts of its optimization section replaced."""
    data = load_project(base).model.model_dump(mode="python", exclude_none=True)
    data = copy.deepcopy(data)
    if excitation is not None:
        data["excitation"].update(excitation)
    if loss_factor is not None:
        for iso in data["isolators"]:
            iso["loss_factor"] = loss_factor
    opt = data["optimization"]
    if variables is not None:
        opt["variables"] = {"axial_axis": "q", **variables}
    if limits is not None:
        opt["limits"] = limits
    if settings is not None:
        opt["settings"] = {**opt.get("settings", {}), **settings}
    if objective is not None:
        opt["objective"] = objective
    for key in drop or ():
        data.pop(key, None)
    return parse_project(data)


@pytest.fixture
def case1():
    return load_project(CASE1)
