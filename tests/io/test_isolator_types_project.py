"""Isolator types, operating temperatures and rating checks in projects (SPEC §8, issue 12)."""

import json

import numpy as np
import pytest

from isolab.cli import main
from isolab.core import analyze
from isolab.io import EXAMPLES_DIR, ProjectError, load_project, loads_project
from isolab.io.project import dumps_project
from isolab.report.tables import analysis_tables

RATED = EXAMPLES_DIR / "oh6a_neoprene_temperatures.isoproj"
PLAIN = EXAMPLES_DIR / "oh6a_instrument_panel.isoproj"


@pytest.fixture(scope="module")
def project():
    return load_project(RATED)


@pytest.fixture(scope="module")
def result(project):
    return project.analyze()


def test_every_temperature_is_analysed_and_the_first_is_on_top(project, result):
    assert [r.temperature_c for r in result.by_temperature] == [-40.0, 23.0, 71.0]
    assert result.temperature_c == -40.0
    for r, t in zip(result.by_temperature, (-40.0, 23.0, 71.0)):
        alone = analyze(project.system().at_temperature(t), project.harmonic(), project.random())
        np.testing.assert_allclose(r.modal.frequencies_hz, alone.modal.frequencies_hz, rtol=1e-12)
        np.testing.assert_allclose(r.harmonic.acceleration_g, alone.harmonic.acceleration_g, rtol=1e-12)
    # the part is stiffer cold: static sag and frequencies follow the static factor 2.0 / 1.0 / 0.9
    sag = [np.abs(r.static.isolator_deflection_m).max() for r in result.by_temperature]
    assert sag[0] == pytest.approx(sag[1] / 2.0) and sag[2] == pytest.approx(sag[1] / 0.9)
    f_static = [r.modal.static_stiffness_frequencies_hz[0] for r in result.by_temperature]
    assert f_static[0] == pytest.approx(f_static[1] * np.sqrt(2.0)) and f_static[2] == pytest.approx(
        f_static[1] * np.sqrt(0.9))


def test_limits_hold_only_if_they_hold_at_every_temperature(project, result):
    by = {c.name: c for c in result.checks}
    per_t = [{c.name: c for c in r.check(project.limits())} for r in result.by_temperature]
    for name, check in by.items():
        values = [float(p[name].value) for p in per_t if name in p]
        worst = max(values) if check.sense == "max" else min(values)
        assert float(check.value) == worst
        t = (-40.0, 23.0, 71.0)[values.index(worst)]
        assert check.where.endswith(f"at {t:g} °C")
    assert by["static_deflection_mm"].where.endswith("at 71 °C")  # the soft, hot part sags most
    assert by["harmonic_acceleration_g"].where.endswith("at -40 °C")  # cold: the 32.4 Hz tone resonates


def test_rating_checks_are_on_by_default_and_measure_the_utilisation(project, result):
    by = {c.name: c for c in result.checks}
    hot = result.by_temperature[2]
    f_axial = np.abs(hot.static.isolator_force_local_n[:, 1])  # axial axis q
    assert by["rating_axial_load"].value == pytest.approx(f_axial.max() / 40.0 * 100)
    assert by["rating_temperature"].value == pytest.approx(abs(-40 - 15.5) / 69.5 * 100)  # range -54..85 °C
    # static + 3 sigma random (none here) + sum of tones along q, against 6 mm
    defl = [np.abs(r.static.isolator_deflection_local_m) + r.harmonic.isolator_deflection_local_m.sum(axis=0)
            for r in result.by_temperature]
    assert by["rating_deflection"].value == pytest.approx(max(d.max() for d in defl) / 6e-3 * 100)
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["limits"]["rating_deflection"] = False
    off = project.with_model(type(project.model).model_validate(data)).limits()
    assert "rating_deflection" not in [s.key for s in off.specs()]
    assert "rating_axial_load" in [s.key for s in off.specs()]


def test_a_load_below_the_rated_minimum_fails():
    text = RATED.read_text().replace("axial_load_n: [5.0, 40.0]", "axial_load_n: [15.0, 40.0]")
    result = loads_project(text).analyze()
    check = next(c for c in result.checks if c.name == "rating_axial_load")
    # I3 carries 11.93 N (the static load does not depend on the temperature), below 15 N: 126 %
    f3 = abs(result.static.isolator_force_local_n[2, 1])
    assert f3 == pytest.approx(11.927, abs=1e-3)
    assert not check.ok and "I3" in check.where and "below the rated minimum" in check.where
    assert check.value == pytest.approx(100 * 15 / f3)


def test_json_by_temperature_and_static_stiffness_frequencies(tmp_path, result):
    out = tmp_path / "r.json"
    assert main(["analyze", str(RATED), "--json", str(out), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    assert doc["temperature_c"] == -40.0
    assert [b["temperature_c"] for b in doc["by_temperature"]] == [-40.0, 23.0, 71.0]
    np.testing.assert_allclose(doc["by_temperature"][1]["modal"]["frequencies_hz"],
                               result.by_temperature[1].modal.frequencies_hz)
    np.testing.assert_allclose(doc["modal"]["static_stiffness_frequencies_hz"],
                               result.modal.static_stiffness_frequencies_hz)
    assert doc["modal"]["frequencies_hz"] == doc["by_temperature"][0]["modal"]["frequencies_hz"]
    names = [lim["name"] for lim in doc["limits"]]
    assert "rating_deflection" in names and "static_deflection_mm" in names


def test_report_tables_name_the_types_and_temperatures(project, result):
    tables = analysis_tables(project, result)
    types = tables["isolator_types"]
    assert types.rows[0][0] == "NE-10 neoprene (typical)" and types.column("used by") == ["I1, I2, I3, I4"]
    assert types.column("part number") == [""]  # a typical part has none
    assert tables["isolators"].column("type")[0] == "NE-10 neoprene (typical)"
    assert tables["temperatures"].column("temperature [degC]") == [-40.0, 23.0, 71.0]
    assert "modal_frequency_dependence" in tables


def test_the_types_table_names_the_part_number_one_buys(project, result):
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["isolator_types"][0]["part_number"] = "ACME 1234-56"
    numbered = project.with_model(type(project.model).model_validate(data))
    assert analysis_tables(numbered, result)["isolator_types"].column("part number") == ["ACME 1234-56"]


def _with_types(types_yaml, isolator_line):
    text = dumps_project(load_project(PLAIN).model)
    text = text.replace("isolators:\n", "isolator_types:\n" + types_yaml + "isolators:\n", 1)
    return text.replace("- name: I1\n", isolator_line, 1) if isolator_line else text


GOOD_TYPE = ("- name: T\n  static_stiffness_n_per_m: [10000, 10000, 10000]\n  dynamic:\n    table:\n"
             "    - {frequency_hz: 1, stiffness_ratio: 1.2, loss_factor: 0.1}\n"
             "    - {frequency_hz: 100, stiffness_ratio: 1.5, loss_factor: 0.15}\n")


@pytest.mark.parametrize("types, message", [
    (GOOD_TYPE.replace("frequency_hz: 100", "frequency_hz: 1"), r"isolator_types\[0\]\.dynamic\.table\[1\]\.frequency_hz"),
    (GOOD_TYPE.replace("stiffness_ratio: 1.5", "stiffness_ratio: -1.5"), r"isolator_types\[0\]\.dynamic\.table\[1\]\.stiffness_ratio"),
    (GOOD_TYPE.split("    - {frequency_hz: 100")[0], r"isolator_types\[0\]\.dynamic\.table: expected at least 2"),
    (GOOD_TYPE + "  temperature_shift: {table: [[-40, 2.5], [-50, 0]]}\n", r"isolator_types\[0\]\.temperature_shift"),
    (GOOD_TYPE + "  temperature_shift: {table: [[-40, 2.5], [23, 0]], wlf: {c1: 8.86, c2_k: 101.6}}\n",
     r"isolator_types\[0\]\.temperature_shift"),
    (GOOD_TYPE + "  rating: {axial_load_n: [40, 5]}\n", r"isolator_types\[0\]\.rating\.axial_load_n"),
])
def test_bad_types_are_named_by_key_path(types, message):
    with pytest.raises(ProjectError, match=message):
        loads_project(_with_types(types, None))


def test_an_unknown_type_name_is_refused():
    text = _with_types(GOOD_TYPE, "- name: I1\n  type: NR-99\n")
    with pytest.raises(ProjectError, match=r"isolators\[0\]\.type: unknown isolator type 'NR-99'; the project's types: 'T'"):
        loads_project(text)


def test_a_temperature_outside_the_wlf_range_is_named():
    text = RATED.read_text().replace("temperature_shift: {table: [[-40.0, 2.5], [23.0, 0.0], [71.0, -1.1]]}",
                                     "temperature_shift: {wlf: {c1: 8.86, c2_k: 50.0}}").replace(
        "temperature_c: [-54.0, 85.0]", "temperature_c: [-20.0, 85.0]").replace(
        "temperatures_c: [-40.0, 23.0, 71.0]", "temperatures_c: [-30.0, 23.0, 71.0]")
    with pytest.raises(ProjectError, match=r"analysis\.temperatures_c\[0\]"):
        loads_project(text)


def test_shock_with_frequency_dependent_types_uses_each_modes_own_stiffness():
    from isolab.core.analysis import MountModel
    from isolab.core.shock import ShockModes

    shock = load_project(EXAMPLES_DIR / "oh6a_shock.isoproj").shock().peaks_only()
    project = load_project(RATED)
    result = analyze(project.system().at_temperature(23.0), None, None, None, shock)
    model = result.model
    modes = ShockModes.from_loss_factors(model.modal.frequencies_hz, model.modal.loss_factor, model.modal.shapes,
                                         model.matrices.mass, model.modal.stable)
    np.testing.assert_allclose(modes.frequencies_hz, result.modal.frequencies_hz)
    np.testing.assert_allclose(modes.damping_ratio, 0.5 * result.modal.loss_factor)
    # a stiffer mount (dynamic ratio > 1) travels less than one with the static stiffness alone
    static_only = analyze(load_project(EXAMPLES_DIR / "oh6a_shock.isoproj").system(), None, None, None, shock)
    assert result.shock.clearance_m.max() < static_only.shock.clearance_m.max()
    assert isinstance(model, MountModel) and model.direct is not None
