"""The limit registry (core.limits.LIMITS) is the one description every consumer reads."""

import numpy as np
import pytest

from isolab.core import Limits, analyze
from isolab.core.limits import LIMIT_SPECS, LIMITS, LimitInputs
from isolab.core.units import UNIT_FACTORS
from isolab.io import EXAMPLES_DIR, load_project
from isolab.io.schema import LimitsModel

C130 = EXAMPLES_DIR / "c130b_propeller.isoproj"
HELI = EXAMPLES_DIR / "oh6a_helicopter_sine_on_random.isoproj"

#: a file value for each limit, in its file unit
FILE_VALUES = {
    "random_acceleration_grms": 0.5, "random_displacement_mm_rms": 0.2, "harmonic_acceleration_g": 0.4,
    "harmonic_displacement_mm": 1.5, "static_deflection_mm": 1.5, "static_rotation_deg": 0.1,
    "psd_envelope_g2_per_hz": [[20.0, 0.01], [2000.0, 0.01]], "alignment_min_hz": 5.0, "stability_min_hz": 11.0,
    "shock_acceleration_g": 10.0, "shock_isolator_deflection_mm": 12.0, "shock_clearance_mm": 20.0,
    "rating_axial_load": True, "rating_radial_load": True, "rating_deflection": True, "rating_temperature": True,
}
RATED = EXAMPLES_DIR / "oh6a_neoprene_temperatures.isoproj"
SHOCK = EXAMPLES_DIR / "oh6a_shock.isoproj"


def test_every_limit_has_a_file_key_a_unit_and_a_test_value():
    assert set(LimitsModel.model_fields) == set(LIMIT_SPECS) == set(FILE_VALUES)
    for spec in LIMITS:
        assert spec.unit in UNIT_FACTORS and (spec.check_unit or spec.unit) in UNIT_FACTORS
        assert spec.sense in ("max", "min") and spec.needs in (None, "random", "harmonic", "shock")


@pytest.mark.parametrize("key", sorted(FILE_VALUES))
def test_file_value_round_trips_through_si(key):
    spec = LIMIT_SPECS[key]
    si = spec.to_si(FILE_VALUES[key])
    if spec.value_kind == "switch":
        assert si == 100.0 and spec.to_file(si) is True
    else:
        np.testing.assert_allclose(spec.to_file(si), FILE_VALUES[key], rtol=1e-15)
    limits = Limits.from_file({key: FILE_VALUES[key]}, defaults=False)
    assert [s.key for s in limits.specs()] == [key]


def test_the_schema_rejects_bad_values_by_key():
    with pytest.raises(ValueError, match="static_deflection_mm"):
        LimitsModel.model_validate({"static_deflection_mm": -1})
    LimitsModel.model_validate({"alignment_min_hz": 0})  # a lower frequency bound may be 0
    with pytest.raises(ValueError, match="static_deflection_mm"):
        LimitsModel.model_validate({"static_deflection_mm": 0})


def test_every_limit_is_checked_and_its_worst_value_is_the_largest_entry():
    heli = load_project(HELI)
    project = load_project(RATED)  # neoprene types with ratings, at -40, 23, 71 °C
    limits = Limits.from_file(FILE_VALUES)
    result = analyze(project.system(), heli.harmonic(), heli.random(), limits,
                     load_project(SHOCK).shock().peaks_only(), temperatures_c=[23.0])
    assert [c.name for c in result.checks] == [s.key for s in LIMITS]
    for c in result.checks:
        if c.sense == "max":
            np.testing.assert_allclose(c.value, np.max(c.entries))
        assert c.where  # an unbatched result names its worst entry
    by = {c.name: c for c in result.checks}
    assert by["static_deflection_mm"].value == pytest.approx(np.abs(result.static.isolator_deflection_m).max())
    assert by["stability_min_hz"].value == pytest.approx(result.modal.frequencies_hz[0])
    assert by["random_displacement_mm_rms"].display_value == pytest.approx(
        1e3 * result.random.displacement_rms_m.max())
    assert by["shock_acceleration_g"].value == pytest.approx(result.shock.acceleration_g.max())
    assert by["shock_isolator_deflection_mm"].display_value == pytest.approx(
        1e3 * result.shock.isolator_deflection_m.max())
    assert by["shock_clearance_mm"].value == pytest.approx(result.shock.clearance_m.max())


def test_a_limit_whose_excitation_is_missing_is_skipped():
    project = load_project(C130)  # random only
    limits = Limits.from_file(FILE_VALUES)
    result = analyze(project.system(), None, project.random(), limits)
    checked = {c.name for c in result.checks}
    # no harmonic or shock excitation, and no rated isolator
    assert checked == {s.key for s in LIMITS if s.needs not in ("harmonic", "shock") and s.value_kind != "switch"}
    inputs = LimitInputs(result.modal, result.static, None, result.random)
    assert LIMIT_SPECS["harmonic_acceleration_g"].measure(inputs, 1.0) is None
    assert limits.needs("random") and limits.needs("harmonic")


def test_unknown_limits_are_refused():
    with pytest.raises(TypeError, match="unknown limit"):
        Limits(static_deflection_mm=1.5)  # the SI field is static_deflection_m
    with pytest.raises(ValueError, match="optimization.limits.bogus"):
        Limits.from_file({"bogus": 1.0})
