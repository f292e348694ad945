"""``excitation.profile`` in project files: kind-tagged records, regeneration, validation."""

import pytest

from isolab.core.profiles import HelicopterProfile, JetProfile, PropellerProfile
from isolab.io import EXAMPLES_DIR, ProjectError, dumps_project, load_project, loads_project
from isolab.io.profiles import (
    generate_profile,
    model_from_generator,
    profile_differences,
    regenerate_excitation,
    regenerate_project,
)

HELI = EXAMPLES_DIR / "oh6a_helicopter_sine_on_random.isoproj"


@pytest.mark.parametrize("gen", [HelicopterProfile(), HelicopterProfile(tail_rotor_hz=None), PropellerProfile(),
                                 JetProfile()], ids=["helicopter", "no tail", "propeller", "jet"])
def test_record_round_trip(gen):
    record = model_from_generator(gen)
    again = record.generator()
    assert model_from_generator(again) == record
    a, b = gen.generate(), generate_profile(record)
    assert a.frequencies_hz.tolist() == b.frequencies_hz.tolist()
    assert (a.psd is None) == (b.psd is None)


PROFILED = [p for p in sorted(EXAMPLES_DIR.glob("*.isoproj")) if load_project(p).model.excitation.profile]


def test_the_generator_examples_are_there():
    assert {p.name for p in PROFILED} >= {HELI.name, "jet_equipment_bay_typical.isoproj"}


@pytest.mark.parametrize("path", PROFILED, ids=lambda p: p.name)
def test_examples_with_a_profile_are_reproducible(path):
    project = load_project(path)
    profile = project.model.excitation.profile
    assert "typical" in profile.note
    assert profile_differences(project.model.excitation) == []
    again = regenerate_project(project.model)
    assert again.excitation == project.model.excitation
    # and the record survives a save / load cycle
    assert loads_project(dumps_project(project.model)).model.excitation == project.model.excitation


def test_helicopter_example_is_sine_on_random():
    project = load_project(HELI)
    assert project.model.excitation.profile.kind == "helicopter"
    assert project.harmonic().frequencies_hz.tolist() == [8.1, 32.4, 51.8, 64.8, 97.2, 103.6, 207.2, 310.8]
    assert project.random().psd.grms() == pytest.approx((0.0016 * 1990) ** 0.5, rel=1e-14)


def test_regeneration_keeps_axes_and_hand_made_sections():
    model = load_project(HELI).model
    exc = model.excitation.model_copy(update={
        "random": model.excitation.random.model_copy(update={"axes": ["y"], "correlation": "coherent"})})
    jet = regenerate_excitation(exc, JetProfile())
    assert jet.profile.kind == "jet"
    assert jet.random.axes == ["y"] and jet.random.correlation == "coherent"
    assert jet.random.psd_g2_per_hz == JetProfile().psd().as_pairs()
    assert jet.harmonic == model.excitation.harmonic  # a jet profile has no tones: the tones stay


def test_hand_edits_are_reported():
    model = load_project(HELI).model
    tones = list(model.excitation.harmonic.tones)
    tones[2] = tones[2].model_copy(update={"acceleration_g": 2.0})
    exc = model.excitation.model_copy(update={
        "harmonic": model.excitation.harmonic.model_copy(update={"tones": tones})})
    problems = profile_differences(exc)
    assert problems == ["excitation.harmonic.tones[2]: differs from the profile (51.8 Hz, 1.05 g)"]


BAD = [
    ("{kind: helicopter, main_rotor_hz: 8.1, main_rotor_blades: 4, main_amplitudes_g: [1, 2]}",
     "excitation.profile.helicopter.main_amplitudes_g: expected 4 amplitudes"),
    ("{kind: helicopter, main_rotor_hz: -1, main_rotor_blades: 4, main_amplitudes_g: [1, 2, 3, 4]}",
     "excitation.profile.helicopter.main_rotor_hz"),
    ("{kind: helicopter, main_rotor_hz: 8, main_rotor_blades: 4, main_amplitudes_g: [1, 2, 3, 4], tail_rotor_hz: 50}",
     "tail_amplitudes_g: required with tail_rotor_hz"),
    ("{kind: propeller, blades: 4, shaft_rpm: 1020, broadband_g2_per_hz: 0.003, range_hz: [15, 100],"
     " peak_levels_g2_per_hz: [0.3, 0.15]}", r"the peak at 136 Hz"),
    ("{kind: jet, psd_g2_per_hz: [[10, 0.01], [5, 0.01]]}", "excitation.profile.jet.psd_g2_per_hz: row 1"),
    ("{kind: turbofan}", "excitation.profile: .*'turbofan'"),
    ("{kind: jet, psd_g2_per_hz: [[10, 0.01], [50, 0.01]], colour: red}", "excitation.profile.jet.colour: unknown key"),
]


@pytest.mark.parametrize("record, match", BAD, ids=range(len(BAD)))
def test_bad_records_are_reported_by_key_path(record, match):
    text = HELI.read_text()
    start = text.index("  profile:")
    end = text.index("analysis:")
    text = text[:start] + f"  profile: {record}\n" + text[end:]
    with pytest.raises(ProjectError, match=match):
        loads_project(text)
