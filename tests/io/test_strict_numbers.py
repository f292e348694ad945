"""One number rule for every number of the project file: finite reals, named by key path when not."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from isolab.io import EXAMPLES_DIR
from isolab.io.project import ProjectError, parse_project
from isolab.io.schema import MAX_MAGNITUDE, integer, real, shown

BASE = yaml.safe_load((EXAMPLES_DIR / "oh6a_shock.isoproj").read_text(encoding="utf-8"))

BAD = [
    (True, "expected a number, got True"),
    (None, "expected a number, got None"),
    ([1.0], r"expected a number, got a list \(\[1.0\]\)"),
    ({"a": 1}, r"expected a number, got a mapping \(\{'a': 1\}\)"),
    (10**400, r"expected a number, got an integer of about 401 digits \(too large\)"),
    (float("nan"), "expected a finite number, got nan"),
    (float("-inf"), "expected a finite number, got -inf"),
    ("inf", "expected a finite number, got 'inf'"),
    ("heavy", "expected a number, got 'heavy'"),
    (1e300, r"expected a number of magnitude at most 1e\+15, got 1e\+300"),
]


@pytest.mark.parametrize("value, message", BAD)
def test_real_refuses(value, message):
    with pytest.raises(ValueError, match=message):
        real(value)


def test_real_accepts_numbers_and_number_texts():
    assert real(3) == 3.0 and real(np.float32(0.5)) == 0.5 and real(np.int64(-2)) == -2.0
    assert real("2.5e5") == 250000.0 and real(" 1_000 ") == 1000.0 and real(-MAX_MAGNITUDE) == -MAX_MAGNITUDE
    assert integer(7) == 7 and integer(3.0) == 3 and integer("12") == 12
    for bad in (True, 2.5, None, "x"):
        with pytest.raises(ValueError):
            integer(bad)


def test_shown_is_short_for_any_value():
    assert shown(list(range(10**6))) == "a list of 1000000 items"
    assert shown({f"k{i}": i for i in range(100)}) == "a mapping of 100 keys"
    nested = [1]
    for _ in range(100):
        nested = [nested]
    assert len(shown(nested)) <= 60 and len(shown("x" * 10**6)) <= 60
    assert shown(10**5000) == "an integer of about 5001 digits"


#: number fields of every kind: scalars, vector items, range items, table cells, integers, list items
PATHS = [
    ("body", "mass_kg"), ("body", "inertia_kgm2", "xy"), ("isolators", 0, "position_mm", 1),
    ("isolators", 2, "stiffness_n_per_m", 0), ("isolators", 1, "loss_factor"),
    ("excitation", "harmonic", "tones", 2, "frequency_hz"), ("excitation", "shock", 1, "peak_g"),
    ("analysis", "frequency_range_hz", 0), ("analysis", "srs_q"), ("montecarlo", "samples"),
    ("montecarlo", "stiffness_pct"), ("optimization", "limits", "shock_clearance_mm"),
    ("optimization", "variables", "axial_stiffness_n_per_m", 1), ("optimization", "objective", "weights", "Lens"),
    ("optimization", "settings", "population"), ("gravity_ms2", 2), ("points", 0, "position_mm", 0),
]


def _key(path):
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else ("." if out else "") + part
    return out


#: optional keys: None there means "not given" (a missing loss factor is its own message)
OPTIONAL = {("isolators", 1, "loss_factor"), ("excitation", "shock", 1, "peak_g"),
            ("optimization", "limits", "shock_clearance_mm")}
CASES = [(path, value, message) for path in PATHS for value, message in BAD if not (value is None and path in OPTIONAL)]


@pytest.mark.parametrize("path, value, message", CASES,
                         ids=[f"{_key(p)}={shown(v)[:12]}" for p, v, _ in CASES])
def test_every_number_field_names_its_key_path(path, value, message):
    data = copy.deepcopy(BASE)
    node = data
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
    with pytest.raises(ProjectError) as info:
        parse_project(data)
    problems = info.value.problems
    assert len(problems) == 1, problems
    head, _, text = problems[0].partition(": ")
    assert head == _key(path), problems
    if "samples" in head or "population" in head:  # whole numbers: the same refusals in their words
        assert text.startswith(("expected a whole number", "expected a finite number", "expected a number",
                                "Input should be")), problems
    else:
        import re

        assert re.match(message, text), problems


def test_lists_hold_what_they_claim():
    cases = [
        (("excitation", "harmonic", "axes"), [["x"]], r"excitation.harmonic.axes: expected axes from x, y, z, got a list"),
        (("excitation", "harmonic", "tones"), [1.0], r"excitation.harmonic.tones\[0\]: expected a mapping of keys, got 1.0"),
        (("isolators",), {"I1": 1}, r"isolators: expected a list, got \{'I1': 1\}"),
        (("analysis", "temperatures_c"), [20, None], r"analysis.temperatures_c\[1\]: expected a number, got None"),
        (("format",), ["isolab-project/1"], r"format: unknown format \['isolab-project/1'\]"),
        (("optimization", "settings", "polish"), 1, "optimization.settings.polish: expected true or false, got 1"),
        (("name",), 12, "name: expected a text, got 12"),
    ]
    for path, value, message in cases:
        data = copy.deepcopy(BASE)
        node = data
        for part in path[:-1]:
            node = node[part]
        node[path[-1]] = value
        with pytest.raises(ProjectError, match=message):
            parse_project(data)


def test_many_problems_are_capped():
    data = copy.deepcopy(BASE)
    data["body"].update({f"extra{i}": i for i in range(5000)})
    with pytest.raises(ProjectError) as info:
        parse_project(data)
    assert len(info.value.problems) == 51 and info.value.problems[-1] == "(and 4950 more problems)"
