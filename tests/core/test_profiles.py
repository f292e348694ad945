"""Vibration profiles: grms of known spectra, tone conversions, the parametric generators."""

import math

import numpy as np
import pytest

from isolab.core import AccelerationPsd, ModelError, Tone
from isolab.core.model import STANDARD_GRAVITY
from isolab.core.profiles import (
    TYPICAL_NOTE,
    HelicopterProfile,
    JetProfile,
    PropellerProfile,
    SineOnRandom,
    psd_from_db_per_octave,
    tone_table,
    tones_from_acceleration,
    tones_from_displacement,
)
from isolab.io import EXAMPLES_DIR, load_project


# --------------------------------------------------------------------------- grms of known spectra


def test_flat_psd_grms_is_sqrt_level_times_bandwidth():
    psd = AccelerationPsd([10.0, 50.0], [0.05, 0.05])
    assert psd.mean_square_g2() == pytest.approx(0.05 * 40.0, rel=1e-14)
    assert psd.grms() == pytest.approx(math.sqrt(2.0), rel=1e-14)


@pytest.mark.parametrize("slope_db", [3.0, 6.0, -6.0, -12.0])
def test_sloped_psd_matches_the_hand_integral(slope_db):
    # S = S1 (f/f1)^b with b = slope / (10 log10 2); integral = S1 f1 [(f2/f1)^(b+1) - 1] / (b + 1)
    f1, f2, s1 = 20.0, 80.0, 0.01
    psd = psd_from_db_per_octave(f1, s1, [(f2, slope_db)])
    b = slope_db / (10 * math.log10(2))
    assert psd.levels_g2_per_hz[-1] == pytest.approx(s1 * 4.0**b, rel=1e-13)
    hand = s1 * f1 * ((f2 / f1) ** (b + 1) - 1) / (b + 1)
    assert psd.mean_square_g2() == pytest.approx(hand, rel=1e-12)


def test_minus_one_power_law_integrates_to_a_logarithm():
    # b = -1 exactly (the level halves per octave): integral = S1 f1 ln(f2/f1)
    psd = AccelerationPsd([100.0, 400.0], [0.04, 0.01])
    assert psd.mean_square_g2() == pytest.approx(0.04 * 100.0 * math.log(4.0), rel=1e-12)


def test_c130b_reconstruction_gives_2_744_grms_and_the_example_table():
    gen = PropellerProfile()  # defaults: the SPEC §3 reconstruction
    assert gen.blades == 4 and gen.shaft_rpm == 1020.0
    assert gen.blade_passage_hz == 68.0
    assert gen.peak_frequencies_hz.tolist() == [68.0, 136.0, 204.0, 272.0]
    psd = gen.psd()
    assert round(psd.grms(), 3) == 2.744
    # the thesis' overall figure (2.7443) within its rounding of the peak table
    assert psd.grms() == pytest.approx(2.7443, abs=6e-4)
    example = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj").random().psd
    assert psd.as_pairs() == example.as_pairs()


def test_c130b_grms_by_hand():
    # the same number from the pieces: flat floor plus, for each peak, two power-law flanks
    floor = 0.003 * (2000 - 15)
    extra = 0.0
    for f, s in zip((68, 136, 204, 272), (0.30, 0.15, 0.075, 0.0375)):
        for lo, hi, s_lo, s_hi in ((0.95 * f, f, 0.003, s), (f, 1.05 * f, s, 0.003)):
            b = math.log(s_hi / s_lo) / math.log(hi / lo)
            extra += s_lo * lo * ((hi / lo) ** (b + 1) - 1) / (b + 1) - 0.003 * (hi - lo)
    assert PropellerProfile().psd().grms() == pytest.approx(math.sqrt(floor + extra), rel=1e-12)


# --------------------------------------------------------------------------- tones


def test_tone_conversions_acceleration_displacement():
    # 1 g at 10 Hz: d = g0 / (2 pi 10)^2 = 2.4841 mm
    (t,) = tones_from_acceleration([10.0], 1.0)
    assert t.displacement_m == pytest.approx(STANDARD_GRAVITY / (2 * math.pi * 10) ** 2, rel=1e-15)
    assert t.displacement_m * 1e3 == pytest.approx(2.4841, abs=1e-4)
    # thesis Table 5.2: 0.27 g at 8.1 Hz is about 1.02 mm
    (d,) = tones_from_displacement([8.1], [1.0236e-3])
    assert d.acceleration_g == pytest.approx(0.27, rel=2e-3) and d.given_as == "displacement"
    table = tone_table(tones_from_acceleration([8.1, 32.4], [0.27, 1.75]))
    back = tones_from_displacement(table["frequency_hz"], table["displacement_m"])
    assert [x.acceleration_g for x in back] == pytest.approx([0.27, 1.75], rel=1e-14)


@pytest.mark.parametrize(
    "freqs, amps, match",
    [([0.0], [1.0], r"tones.frequency_hz\[0\]: expected a positive frequency"),
     ([5.0, -1.0], [1.0, 1.0], r"tones.frequency_hz\[1\]"),
     ([5.0, 6.0], [1.0, -2.0], r"tones.acceleration_g\[1\]: expected a non-negative amplitude"),
     ([5.0], [math.nan], r"tones.acceleration_g\[0\]")],
)
def test_bad_tones_name_the_entry(freqs, amps, match):
    with pytest.raises(ModelError, match=match):
        tones_from_acceleration(freqs, amps)


def test_sine_on_random_holds_tones_and_psd():
    psd = AccelerationPsd([10.0, 100.0], [0.01, 0.01])
    prof = SineOnRandom(tones_from_acceleration([20.0, 40.0], [1.0, 2.0]), psd, ("a", "b"))
    assert prof.grms() == pytest.approx(math.sqrt(0.9), rel=1e-14)
    assert prof.sine_rms_g() == pytest.approx(math.sqrt((1 + 4) / 2), rel=1e-14)
    h, r = prof.harmonic(("y",)), prof.random(("x", "z"), "coherent")
    assert h.frequencies_hz.tolist() == [20.0, 40.0] and h.axes == ("y",)
    assert r.psd is psd and r.correlation == "coherent"
    assert SineOnRandom(psd=psd).harmonic() is None
    with pytest.raises(ModelError, match="expected sine tones, a PSD, or both"):
        SineOnRandom()
    with pytest.raises(ModelError, match="one label per tone"):
        SineOnRandom(tones_from_acceleration([20.0], [1.0]), labels=("a", "b"))


# --------------------------------------------------------------------------- generators


def test_helicopter_oh6a_gives_exactly_the_table_5_2_frequencies():
    gen = HelicopterProfile(main_rotor_hz=8.1, main_rotor_blades=4, tail_rotor_hz=51.8, tail_rotor_blades=2)
    main = [f for f, _, lab in gen.tone_rows() if lab.startswith("main")]
    tail = [f for f, _, lab in gen.tone_rows() if lab.startswith("tail")]
    assert main == [8.1, 32.4, 64.8, 97.2]
    assert tail == [51.8, 103.6, 207.2, 310.8]
    prof = gen.generate()
    assert prof.frequencies_hz.tolist() == [8.1, 32.4, 51.8, 64.8, 97.2, 103.6, 207.2, 310.8]
    assert prof.labels[:3] == ("main rotor 1P", "main rotor 4P", "tail rotor 1P")
    assert prof.psd is None and "typical" in prof.note and prof.note == TYPICAL_NOTE


def test_helicopter_defaults_reproduce_the_oh6a_example_tones():
    tones = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj").model.excitation.harmonic.tones
    prof = HelicopterProfile().generate()
    assert [(t.frequency_hz, t.acceleration_g, t.label) for t in tones] == [
        (t.frequency_hz, t.acceleration_g, lab) for t, lab in zip(prof.tones, prof.labels)]


def test_helicopter_parameters_are_used():
    gen = HelicopterProfile(main_rotor_hz=5.0, main_rotor_blades=3, main_amplitudes_g=(0.1, 0.2, 0.3, 0.4),
                            tail_rotor_hz=None, broadband=AccelerationPsd([5.0, 500.0], [0.002, 0.002]))
    prof = gen.generate()
    assert prof.frequencies_hz.tolist() == [5.0, 15.0, 30.0, 45.0]
    assert prof.amplitudes_g.tolist() == [0.1, 0.2, 0.3, 0.4]
    assert prof.grms() == pytest.approx(math.sqrt(0.002 * 495), rel=1e-14)


@pytest.mark.parametrize(
    "kwargs, match",
    [(dict(main_rotor_hz=0), "profile.main_rotor_hz: expected a positive number"),
     (dict(main_rotor_blades=0), "profile.main_rotor_blades: expected a whole number"),
     (dict(main_rotor_blades=2.5), "profile.main_rotor_blades"),
     (dict(main_amplitudes_g=(1, 2, 3)), r"profile.main_amplitudes_g: expected 4 amplitudes"),
     (dict(tail_amplitudes_g=(1, 2, -3, 4)), r"profile.tail_amplitudes_g\[2\]")],
)
def test_helicopter_bad_parameters(kwargs, match):
    with pytest.raises(ModelError, match=match):
        HelicopterProfile(**kwargs)


def test_propeller_parameters_are_used():
    gen = PropellerProfile(blades=6, shaft_rpm=1000.0, broadband_g2_per_hz=0.001, range_hz=(20.0, 1000.0),
                           peak_levels_g2_per_hz=(0.1, 0.05), peak_halfwidth_pct=10.0)
    assert gen.blade_passage_hz == 100.0
    f = gen.psd().frequencies_hz
    assert f.tolist() == [20.0, 90.0, 100.0, 110.0, 180.0, 200.0, 220.0, 1000.0]
    assert gen.psd()(100.0) == pytest.approx(0.1) and gen.psd()(500.0) == pytest.approx(0.001)


@pytest.mark.parametrize(
    "kwargs, match",
    [(dict(peak_halfwidth_pct=40.0), r"profile.peak_levels_g2_per_hz\[1\]: the peak at 136 Hz"),
     (dict(range_hz=(15.0, 250.0)), r"peak_levels_g2_per_hz\[3\]: the peak at 272 Hz"),
     (dict(range_hz=(100.0, 2000.0)), r"peak_levels_g2_per_hz\[0\]: the peak at 68 Hz"),
     (dict(blades=0), "profile.blades"),
     (dict(shaft_rpm=-5), "profile.shaft_rpm"),
     (dict(peak_levels_g2_per_hz=(0.3, 0.0)), r"profile.peak_levels_g2_per_hz\[1\]: expected a positive"),
     (dict(range_hz=(50.0, 20.0)), "profile.range_hz")],
)
def test_propeller_bad_parameters(kwargs, match):
    with pytest.raises(ModelError, match=match):
        PropellerProfile(**kwargs)


def test_jet_typical_shape_and_hand_grms():
    gen = JetProfile()
    psd = gen.psd()
    assert psd.as_pairs() == [[15.0, 0.0015], [100.0, 0.01], [1000.0, 0.01], [2000.0, 0.005]]
    # +1 power law, flat, -1 power law
    hand = 0.0015 * 15 / 2 * ((100 / 15) ** 2 - 1) + 0.01 * 900 + 0.01 * 1000 * math.log(2)
    assert psd.mean_square_g2() == pytest.approx(hand, rel=1e-12)
    assert "typical" in gen.note
    scaled = JetProfile(breakpoints=[[10, 0.02], [2000, 0.02]], scale=0.5).generate()
    assert scaled.grms() == pytest.approx(math.sqrt(0.01 * 1990), rel=1e-14)
    with pytest.raises(ModelError, match=r"profile.psd_g2_per_hz\[1\]: frequencies must increase"):
        JetProfile(breakpoints=[[10, 0.02], [5, 0.02]])


def test_built_in_notes_never_claim_to_quote_the_standard():
    for gen in (HelicopterProfile(), PropellerProfile(), JetProfile()):
        note = gen.generate().note.lower()
        assert "typical" in note and "not quoted" in note


def test_tone_is_the_core_tone():
    assert all(isinstance(t, Tone) for t in HelicopterProfile().generate().tones)
    assert np.all(np.diff(HelicopterProfile().generate().frequencies_hz) > 0)
