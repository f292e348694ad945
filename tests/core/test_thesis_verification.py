"""SPEC §7 (thesis chapter 3, ANSYS-checked) and thesis Tables 5.5, 5.6, 5.8, 5.9."""

import numpy as np
import pytest

from isolab.core import (
    AccelerationPsd,
    HarmonicExcitation,
    RandomExcitation,
    Tone,
    analyze,
    rotation_matrix,
)

from .conftest import chapter3_system, optomechanical_system

MM = 1e-3

CH3 = {
    False: dict(
        freq=[15.0500, 16.4231, 16.4713, 21.0105, 22.4706, 30.0476],
        static_y=[1.4027, 1.3281, 0.6122, 0.7531],
        random_cg=[0.089, 2.14, 0.361],
        random_corner=[0.147, 2.161, 0.739],
        harmonic_corner=[0.31457, 3.5319, 1.4264],
    ),
    True: dict(
        freq=[15.1251, 16.4021, 16.4659, 20.5758, 22.8393, 29.9562],
        static_y=[1.3753, 1.3066, 0.6393, 0.7690],
        random_cg=[0.087, 2.159, 0.302],
        random_corner=[0.098, 2.162, 0.628],
        harmonic_corner=[0.20624, 3.6937, 0.43393],
    ),
}


def _ch3(inclined):
    system = chapter3_system(inclined)
    return system, analyze(
        system,
        HarmonicExcitation((Tone(15.0, 0.9),), ("y",)),
        RandomExcitation(AccelerationPsd.from_pairs([[10, 0.05], [50, 0.05]]), ("y",)),
    )


@pytest.mark.parametrize("inclined", [False, True], ids=["orthogonal", "inclined"])
def test_natural_frequencies_to_printed_digits(inclined):
    _, r = _ch3(inclined)
    assert np.round(r.modal.frequencies_hz, 4) == pytest.approx(CH3[inclined]["freq"], abs=1e-12)


@pytest.mark.parametrize("inclined", [False, True], ids=["orthogonal", "inclined"])
def test_static_deflection_thesis_eq52_to_printed_digits(inclined):
    """The thesis moves the isolator points with the finite rotation of Eq. 52/53.

    Applied to our static solution q_s, that reproduces Tables 3.6/3.7 to every
    printed digit, which verifies K, F_s and q_s exactly.
    """
    system, r = _ch3(inclined)
    q = r.static.q
    positions = system.arrays().positions_m
    u = (rotation_matrix(q[3:]) @ positions.T).T - positions + q[:3]
    assert np.round(-u[:, 1] / MM, 4) == pytest.approx(CH3[inclined]["static_y"], abs=1e-12)


@pytest.mark.parametrize("inclined", [False, True], ids=["orthogonal", "inclined"])
def test_static_deflection_linear_map_within_second_order_term(inclined):
    """isolab uses the linear map u = T(a) q (SPEC §1). It differs from Eq. 52 only by
    the second-order rotation term (rotation 0.36 deg here), about 1e-4 mm: one unit
    in the thesis' last printed digit."""
    system, r = _ch3(inclined)
    got = -r.static.isolator_deflection_m[:, 1] / MM
    q = r.static.q
    positions = system.arrays().positions_m
    finite = -((rotation_matrix(q[3:]) @ positions.T).T - positions + q[:3])[:, 1] / MM
    second_order = np.abs(got - finite)
    assert np.all(second_order < 1.2e-4)
    assert got == pytest.approx(CH3[inclined]["static_y"], abs=0.5e-4 + second_order.max())


@pytest.mark.parametrize("inclined", [False, True], ids=["orthogonal", "inclined"])
def test_random_rms_within_two_percent(inclined):
    _, r = _ch3(inclined)
    rms = r.random.acceleration_grms
    assert rms[0] == pytest.approx(CH3[inclined]["random_cg"], rel=0.02)
    assert rms[1] == pytest.approx(CH3[inclined]["random_corner"], rel=0.02)


@pytest.mark.parametrize("inclined", [False, True], ids=["orthogonal", "inclined"])
def test_harmonic_corner_displacement_within_one_percent(inclined):
    _, r = _ch3(inclined)
    corner = r.harmonic.displacement_m[0, 1] / MM
    assert corner == pytest.approx(CH3[inclined]["harmonic_corner"], rel=0.01)


OH6A_TONES = [(8.1, 0.27), (32.4, 1.75), (51.8, 1.05), (64.8, 1.05), (97.2, 1.05), (103.6, 1.05), (207.2, 1.05),
              (310.8, 1.05)]

# Table 5.8: acceleration amplitude [g], CG x y z, lens x y z
TABLE_5_8 = [
    [0.446, 0.467, 0.452, 0.398, 0.519, 0.471],
    [0.317, 0.320, 0.320, 0.401, 0.288, 0.230],
    [0.067, 0.067, 0.067, 0.082, 0.060, 0.053],
    [0.042, 0.042, 0.042, 0.051, 0.037, 0.033],
    [0.018, 0.018, 0.018, 0.022, 0.016, 0.015],
    [0.016, 0.016, 0.016, 0.019, 0.014, 0.013],
    [0.004, 0.004, 0.004, 0.005, 0.004, 0.003],
    [0.002, 0.002, 0.002, 0.002, 0.002, 0.001],
]
# Table 5.9: displacement amplitude [mm] ("≈0" entries as 0)
TABLE_5_9 = [
    [1.690, 1.770, 1.712, 1.509, 1.965, 1.785],
    [0.075, 0.076, 0.076, 0.095, 0.068, 0.054],
    [0.006, 0.006, 0.006, 0.008, 0.006, 0.005],
    [0.002, 0.002, 0.002, 0.003, 0.002, 0.002],
    [0.000, 0.000, 0.000, 0.001, 0.000, 0.000],
]


@pytest.fixture(scope="module")
def oh6a():
    system = optomechanical_system()
    return analyze(system, HarmonicExcitation(tuple(Tone(f, a) for f, a in OH6A_TONES)))


def test_table_5_5_natural_frequencies(oh6a):
    assert np.round(oh6a.modal.frequencies_hz, 1) == pytest.approx([11.0, 12.4, 12.6, 13.6, 17.8, 22.2], abs=1e-12)


def test_table_5_6_static_deflection(oh6a):
    """The thesis rounds its 4-decimal output (1.9465) once more to 3 decimals (1.947):
    allow the printed half-unit plus the earlier rounding's half-unit."""
    d = oh6a.static.isolator_deflection_m / MM
    assert -d[:, 1] == pytest.approx([1.947, 1.281, 1.193, 1.859], abs=0.5e-3 + 0.5e-4)
    assert np.abs(d[:, [0, 2]]).max() < 1e-9  # "≈ 0" in x and z


def test_table_5_8_harmonic_acceleration(oh6a):
    got = oh6a.harmonic.acceleration_g.reshape(8, 6)
    assert np.round(got, 3) == pytest.approx(np.array(TABLE_5_8), abs=1e-12)


def test_table_5_9_harmonic_displacement(oh6a):
    """The thesis converts g to m/s² with its gravity, 9.81; isolab uses 1 g = 9.80665
    (SPEC §1). With the thesis' constant every printed digit is reproduced; ours is
    0.034 % smaller, the ratio of the two constants."""
    got_mm = oh6a.harmonic.displacement_m.reshape(8, 6)[:5] / MM
    thesis_constant = got_mm * 9.81 / 9.80665
    assert np.round(thesis_constant, 3) == pytest.approx(np.array(TABLE_5_9), abs=1e-12)
    big = np.array(TABLE_5_9)[:2]
    assert got_mm[:2] == pytest.approx(big, rel=2e-3, abs=0.5e-3)
