"""Isolator types (SPEC §8): interpolation, temperature models, ratings, bad input."""

import math

import numpy as np
import pytest

from isolab.core import ModelError
from isolab.core.frequency_dependence import FrequencyDependence, interpolate_log
from isolab.core.isolator_types import IsolatorType, Rating
from isolab.core.typical_isolators import (
    NEOPRENE_DYNAMIC_TABLE,
    NEOPRENE_SHIFT_TABLE,
    NEOPRENE_STATIC_FACTOR,
    UNIVERSAL_WLF,
    typical_neoprene,
)

TABLE = ((1.0, 1.2, 0.10), (10.0, 1.4, 0.12), (100.0, 1.5, 0.16), (1000.0, 1.8, 0.20))


def make(**kw):
    base = dict(name="T1", stiffness_n_per_m=(1e4, 2e4, 3e4), dynamic_table=TABLE, where="isolator_types[1]")
    base.update(kw)
    return IsolatorType(**base)


def test_table_is_linear_in_log_frequency_and_held_beyond_the_ends():
    t = make()
    f = np.array([1.0, 10.0, 100.0, 1000.0])
    ratio, eta = t.stiffness_ratio_and_loss(f)
    assert ratio == pytest.approx([1.2, 1.4, 1.5, 1.8], rel=1e-15)
    assert eta == pytest.approx([0.10, 0.12, 0.16, 0.20], rel=1e-15)
    # geometric midpoint of 10 and 100 Hz is the arithmetic midpoint of the values
    ratio, eta = t.stiffness_ratio_and_loss(math.sqrt(10 * 100))
    assert ratio == pytest.approx(1.45, rel=1e-14) and eta == pytest.approx(0.14, rel=1e-14)
    # a quarter of the way in log f from 100 to 1000 Hz
    ratio, _ = t.stiffness_ratio_and_loss(100 * 10**0.25)
    assert ratio == pytest.approx(1.5 + 0.25 * 0.3, rel=1e-14)
    ratio, eta = t.stiffness_ratio_and_loss(np.array([0.01, 0.5, 2000.0, 1e6]))
    assert ratio == pytest.approx([1.2, 1.2, 1.8, 1.8]) and eta == pytest.approx([0.1, 0.1, 0.2, 0.2])


def test_complex_factor_and_complex_stiffness():
    t = make()
    f = np.geomspace(0.5, 3000, 17)
    ratio, eta = t.stiffness_ratio_and_loss(f)
    assert t.complex_factor(f) == pytest.approx(ratio * (1 + 1j * eta), rel=1e-15)
    k = t.complex_stiffness_n_per_m(f)
    assert k.shape == (17, 3)
    assert k == pytest.approx(np.array([1e4, 2e4, 3e4]) * (ratio * (1 + 1j * eta))[:, None], rel=1e-15)


def test_wlf_shift_and_reduced_frequency():
    c1, c2 = UNIVERSAL_WLF
    t = make(wlf=(c1, c2), reference_temperature_c=20.0)
    temps = np.array([-20.0, 0.0, 20.0, 50.0, 90.0])
    dt = temps - 20.0
    assert t.log10_shift(temps) == pytest.approx(-c1 * dt / (c2 + dt), rel=1e-15)
    assert t.log10_shift() == 0.0
    # the property at f and T is the reference property at the reduced frequency f a_T
    f = np.geomspace(0.1, 50, 9)
    for temp in temps:
        a = 10 ** t.log10_shift(temp)
        got = t.stiffness_ratio_and_loss(f, temp)
        ref = t.stiffness_ratio_and_loss(f * a)
        assert got[0] == pytest.approx(ref[0], rel=1e-13) and got[1] == pytest.approx(ref[1], rel=1e-13)
    assert t.wlf_pole_c == pytest.approx(20.0 - c2)


def test_shift_table_and_static_factor_linear_in_temperature_held_at_the_ends():
    t = make(shift_table=NEOPRENE_SHIFT_TABLE, static_factor=NEOPRENE_STATIC_FACTOR)
    assert t.log10_shift([-60, -40, -8.5, 23, 47, 71, 100]) == pytest.approx(
        [2.5, 2.5, 1.25, 0.0, -0.55, -1.1, -1.1], rel=1e-14, abs=1e-15)
    assert t.static_stiffness_factor([-60, -8.5, 23, 47, 90]) == pytest.approx([2.0, 1.5, 1.0, 0.95, 0.9], rel=1e-14)
    k = t.static_stiffness_n_per_m([-40, 71])
    assert k == pytest.approx(np.array([[2e4, 4e4, 6e4], [0.9e4, 1.8e4, 2.7e4]]), rel=1e-14)
    # broadcasting: frequencies (F, 1) against temperatures (T,)
    ratio, eta = t.stiffness_ratio_and_loss(np.array([[1.0], [10.0]]), np.array([-40.0, 23.0, 71.0]))
    assert ratio.shape == (2, 3)
    assert ratio[1, 1] == pytest.approx(1.4)
    assert ratio[0, 0] == pytest.approx(np.interp(2.5, [0, 1, 2, 3], [1.2, 1.4, 1.5, 1.8]))


def test_table_at_temperature_divides_the_frequencies_by_the_shift():
    t = make(shift_table=NEOPRENE_SHIFT_TABLE)
    nodes, ratio, eta = t.table_at(-40.0)
    assert nodes == pytest.approx(np.log10([1.0, 10.0, 100.0, 1000.0]) - 2.5, abs=1e-15)
    assert ratio.tolist() == [1.2, 1.4, 1.5, 1.8] and eta.tolist() == [0.10, 0.12, 0.16, 0.20]
    constant = IsolatorType("C", (1, 1, 1), loss_factor=0.3)
    assert [a.tolist() for a in constant.table_at()] == [[0.0], [1.0], [0.3]]


def test_axial_form_and_rating_axis_from_the_type():
    t = IsolatorType("A", axial_n_per_m=9000.0, axial_to_radial=3.0, axial_axis="Q",
                     rating=Rating(axial_load_n=(5, 40), radial_load_n=15, max_deflection_m=(0.003, 0.004)))
    assert t.stiffness_n_per_m == (3000.0, 9000.0, 3000.0)
    assert t.rating.axial_axis == "q" and t.rating.axial_index == 1 and t.rating.radial_indices == (0, 2)
    assert t.nominal_loss_factor == 0.0
    assert not t.frequency_dependent


def test_types_are_values_hashable_and_comparable():
    a, b = typical_neoprene([1e4] * 3), typical_neoprene([1e4] * 3)
    assert a == b and hash(a) == hash(b)
    assert a != typical_neoprene([2e4] * 3)
    assert len({a, b}) == 1
    assert a.nominal_loss_factor == max(r[2] for r in NEOPRENE_DYNAMIC_TABLE)


def test_check_temperature_rejects_the_wlf_pole_and_absolute_zero():
    t = make(wlf=(8.86, 101.6), reference_temperature_c=23.0)
    t.check_temperature([-40, 23, 71])
    with pytest.raises(ModelError, match=r"analysis.temperatures_c: -80 °C is at or below the pole of the WLF shift "
                                         r"of isolator type 'T1' \(isolator_types\[1\].temperature_shift.wlf"):
        t.check_temperature([-80, 23], where="analysis.temperatures_c")
    with pytest.raises(ModelError, match="above absolute zero"):
        make().check_temperature(-300)
    with pytest.raises(ModelError, match="at or below the pole"):
        t.stiffness_ratio_and_loss(10.0, -90.0)


BAD_TABLES = [
    (dict(dynamic_table=((1, 1.2, 0.1), (100, 1.3, 0.1), (100, 1.4, 0.1))),
     r"isolator_types\[1\].dynamic.table\[2\].frequency_hz: frequencies must increase, got 100 Hz after 100 Hz"),
    (dict(dynamic_table=((10, 1.2, 0.1), (5, 1.3, 0.1))),
     r"isolator_types\[1\].dynamic.table\[1\].frequency_hz: frequencies must increase, got 5 Hz after 10 Hz"),
    (dict(dynamic_table=((1, 1.2, 0.1),)), r"isolator_types\[1\].dynamic.table: expected at least 2 rows, got 1"),
    (dict(dynamic_table=()), r"isolator_types\[1\].dynamic.table: expected at least 2 rows, got 0"),
    (dict(dynamic_table=((0, 1.2, 0.1), (5, 1.3, 0.1))),
     r"dynamic.table\[0\].frequency_hz: expected a positive frequency, got 0 Hz"),
    (dict(dynamic_table=((1, 1.2, 0.1), (5, -1.3, 0.1))),
     r"dynamic.table\[1\].stiffness_ratio: expected a positive number, got -1.3"),
    (dict(dynamic_table=((1, 1.2, 0.1), (5, 0.0, 0.1))), r"dynamic.table\[1\].stiffness_ratio: expected a positive"),
    (dict(dynamic_table=((1, 1.2, -0.1), (5, 1.3, 0.1))),
     r"dynamic.table\[0\].loss_factor: expected a value between 0 and 2, got -0.1"),
    (dict(dynamic_table=((1, 1.2, 0.1), (5, 1.3, 2.5))), r"dynamic.table\[1\].loss_factor: expected a value between"),
    (dict(dynamic_table=((1, 1.2, 0.1), (5, float("nan"), 0.1))),
     r"dynamic.table\[1\].stiffness_ratio: expected a finite number, got nan"),
    (dict(dynamic_table=((1, 1.2, 0.1), (float("inf"), 1.3, 0.1))), r"dynamic.table\[1\].frequency_hz: expected a finite"),
    (dict(dynamic_table=((1, 1.2, 0.1), (5, "stiff", 0.1))), r"dynamic.table\[1\].stiffness_ratio: expected a number"),
    (dict(dynamic_table=((1, 1.2), (5, 1.3))), r"dynamic.table\[0\]: expected 3 numbers .* got 2"),
    (dict(dynamic_table=({"frequency_hz": 1, "stiffness_ratio": 1.2, "loss": 0.1}, (5, 1.3, 0.1))),
     r"dynamic.table\[0\]: expected the keys frequency_hz, stiffness_ratio, loss_factor"),
    (dict(dynamic_table=((100, 1.0, 0.1), (110, 1.25, 0.1))),
     r"dynamic.table\[1\].stiffness_ratio: the stiffness ratio rises from 1 to 1.25 between 100 and 110 Hz"),
    (dict(loss_factor=0.1), r"isolator_types\[1\].loss_factor: a type with a dynamic table takes its loss factor"),
    (dict(dynamic_table=None, loss_factor=3.0), r"isolator_types\[1\].loss_factor: expected a value between 0 and 2"),
    (dict(wlf=(8.86, 101.6), shift_table=NEOPRENE_SHIFT_TABLE),
     r"temperature_shift: give wlf or table, not both"),
    (dict(wlf=(-8.86, 101.6)), r"temperature_shift.wlf.c1: expected a positive number, got -8.86"),
    (dict(wlf=(8.86, 0.0)), r"temperature_shift.wlf.c2_k: expected a positive number, got 0"),
    (dict(wlf=(8.86,)), r"temperature_shift.wlf: expected the two constants c1 and c2_k"),
    (dict(wlf=(8.86, 50.0), rating=Rating(temperature_c=(-54, 71))),
     r"isolator_types\[1\].temperature_shift.wlf: the WLF denominator C2 \+ T - T_ref crosses zero "
     r"at T = -27 °C, inside the operating range isolator_types\[1\].rating.temperature_c \[-54, 71\] °C"),
    (dict(shift_table=((-40, 2.5), (-40, 0.0), (71, -1.1))),
     r"temperature_shift.table\[1\].temperature_c: temperatures must increase, got -40 °C after -40 °C"),
    (dict(shift_table=((-40, 2.5),)), r"temperature_shift.table: expected at least 2 rows, got 1"),
    (dict(shift_table=((-40, 2.5), (71, -1.1))),
     r"temperature_shift.table: expected log10_shift 0 at the reference temperature 23 °C"),
    (dict(shift_table=((-300, 2.5), (23, 0.0))), r"temperature_shift.table\[0\].temperature_c: expected a temperature "
                                                 r"above absolute zero"),
    (dict(static_factor=((-40, 2.0), (71, 0.9))),
     r"static_factor: expected factor 1 at the reference temperature 23 °C"),
    (dict(static_factor=((-40, -2.0), (23, 1.0))), r"static_factor\[0\].factor: expected a positive number"),
    (dict(static_factor=((23, 1.0), (-40, 2.0))),
     r"static_factor\[1\].temperature_c: temperatures must increase, got -40 °C after 23 °C"),
    (dict(reference_temperature_c=float("nan")), r"dynamic.reference_temperature_c: expected a finite number"),
    (dict(name=""), r"isolator_types\[1\].name: expected a non-empty name"),
    (dict(stiffness_n_per_m=(1, 0, 1)), r"isolator_types\[1\].static_stiffness_n_per_m: expected 3 positive numbers"),
    (dict(stiffness_n_per_m=(1, 1)), r"isolator_types\[1\].static_stiffness_n_per_m: expected 3 numbers, got 2"),
    (dict(stiffness_n_per_m=None), r"isolator_types\[1\].static_stiffness_n_per_m: expected \[kp, kq, kr\], or "
                                   r"axial_n_per_m"),
    (dict(axial_n_per_m=100.0, axial_to_radial=2.0, axial_axis="p"),
     r"isolator_types\[1\]: give static_stiffness_n_per_m or axial_n_per_m with axial_to_radial, not both"),
    (dict(stiffness_n_per_m=None, axial_n_per_m=100.0, axial_to_radial=2.0, axial_axis="x"),
     r"isolator_types\[1\].axial_axis: expected one of p, q, r, got 'x'"),
    (dict(stiffness_n_per_m=None, axial_n_per_m=-1.0, axial_to_radial=2.0, axial_axis="p"),
     r"isolator_types\[1\].axial_n_per_m: expected a positive number"),
    (dict(rating=Rating(axial_load_n=(5, 40), where="isolator_types[1].rating")),
     r"isolator_types\[1\].rating.axial_axis: expected one of p, q, r"),
    (dict(rating="rated"), r"isolator_types\[1\].rating: expected a Rating"),
]


@pytest.mark.parametrize("changes, message", BAD_TABLES)
def test_bad_type_names_the_field(changes, message):
    with pytest.raises(ModelError, match=message):
        make(**changes)


@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(axial_axis="w"), r"rating.axial_axis: expected one of p, q, r, got 'w'"),
        (dict(axial_load_n=(40, 5)), r"rating.axial_load_n: expected \[min, max\] with 0 <= min <= max"),
        (dict(axial_load_n=(-1, 5)), r"rating.axial_load_n: expected \[min, max\] with 0 <= min <= max"),
        (dict(axial_load_n=5), r"rating.axial_load_n: expected \[min, max\] loads"),
        (dict(radial_load_n=0), r"rating.radial_load_n: expected a positive number"),
        (dict(max_deflection_m=(0.003,)), r"rating.max_deflection: expected \[axial, radial\]"),
        (dict(max_deflection_m=(0.003, -1)), r"rating.max_deflection: expected two positive deflections"),
        (dict(temperature_c=(71, -54)), r"rating.temperature_c: expected \[min, max\] with min <= max"),
        (dict(temperature_c=(-400, 54)), r"rating.temperature_c\[0\]: expected a temperature above absolute zero"),
    ],
)
def test_bad_rating_names_the_field(kw, message):
    with pytest.raises(ModelError, match=message):
        Rating(**kw)


def test_interpolate_log_equals_numpy_interp_per_isolator_with_padded_tables():
    rng = np.random.default_rng(3)
    lengths = [1, 2, 4, 7]
    types_nodes = [np.sort(rng.uniform(-1, 3, k)) for k in lengths]
    types_values = [rng.uniform(0.5, 2, k) for k in lengths]
    width = max(lengths)
    nodes = np.array([np.concatenate([x, np.full(width - x.size, x[-1])]) for x in types_nodes])
    values = np.array([np.concatenate([v, np.full(width - v.size, v[-1])]) for v in types_values])
    q = np.linspace(-2, 4, 301)
    got = interpolate_log(nodes, values, q)
    for i in range(len(lengths)):
        assert got[i] == pytest.approx(np.interp(q, types_nodes[i], types_values[i]), rel=1e-13, abs=1e-14)


def test_frequency_dependence_of_types_pads_and_normalises_the_loss():
    neo = typical_neoprene([1e4] * 3)
    plain = IsolatorType("flat", (1, 1, 1), loss_factor=0.25)
    dep = FrequencyDependence.of_types([neo, None, plain], temperature_c=71.0)
    assert dep.log10_frequency_hz.shape == (3, 4)
    f = np.geomspace(0.3, 5000, 41)
    ratio, shape = dep.ratio_and_loss_shape(f)
    r_ref, eta_ref = neo.stiffness_ratio_and_loss(f, 71.0)
    assert ratio[0] == pytest.approx(r_ref, rel=1e-13)
    assert shape[0] * neo.nominal_loss_factor == pytest.approx(eta_ref, rel=1e-13)
    assert np.all(ratio[1:] == 1.0) and np.all(shape[1:] == 1.0)
    c = dep.complex_factors([neo.nominal_loss_factor, 0.2, 0.25], f)
    assert c[0] == pytest.approx(neo.complex_factor(f, 71.0), rel=1e-13)
    assert np.all(c[1] == 1 + 0.2j) and np.all(c[2] == 1 + 0.25j)
    assert not dep.common_ratio
    assert FrequencyDependence.of_types([neo, neo]).common_ratio
    assert FrequencyDependence.constant(4).common_ratio
    assert dep.min_loss_factor([0.18, 0.2, 0.25]) == pytest.approx(0.10)


def test_bad_frequency_dependence_arrays():
    with pytest.raises(ModelError, match="non-decreasing nodes"):
        FrequencyDependence(np.array([[1.0, 0.0]]), np.ones((1, 2)), np.ones((1, 2)))
    with pytest.raises(ModelError, match="positive ratios"):
        FrequencyDependence(np.zeros((1, 1)), np.zeros((1, 1)), np.ones((1, 1)))
    with pytest.raises(ModelError, match="shapes"):
        FrequencyDependence(np.zeros((2, 3)), np.ones((2, 2)), np.ones((2, 3)))
